"""controllers/: the registry, make_controller and the parameters every controller shares."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from helpers import robot

import ptc_ndof
from ptc_ndof.controllers import ParameterWarning, make_controller
from ptc_ndof.errors import ShapeError


def test_chi_below_one_warns_but_runs(two_link):
    with pytest.warns(ParameterWarning, match=r"χ = λ/\(1\+μ\) ≤ 1 on joints \[0, 1\]"):
        controller = make_controller("ptc-rlc", two_link.scaled(1.8), lam=2.0, mu=1.2)
    assert controller.n == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error", ParameterWarning)
        make_controller("ptc-rlc", two_link.scaled(1.8), lam=3.0, mu=1.2)  # χ = 1.36: silent


@pytest.mark.parametrize(
    ("controller", "gains"),
    [
        ("ptc-rlc", ("k", "lam", "mu", "eps", "eta_a", "W_bar", "Q", "R")),
        ("baseline", ("k", "lam", "mu", "eps")),
        ("ntsmc", ("alpha", "beta", "k1", "k2")),
        ("ctpd", ("kp", "kd")),
    ],
)
def test_every_gain_is_scalar_or_per_joint(controller: str, gains: tuple[str, ...]) -> None:
    nominal = robot("panda").scaled(1.8)
    n = nominal.nv
    scalar = make_controller(controller, nominal)
    defaults = scalar.params
    per_joint = make_controller(
        controller, nominal, **{g: np.full(n, float(getattr(defaults, g))) for g in gains}
    )
    q = nominal.q_home + 0.05
    v = 0.1 * np.ones(n)
    q_ref, v_ref, a_ref = nominal.q_home, np.zeros(n), np.zeros(n)
    np.testing.assert_allclose(
        per_joint.step(0.0, q, v, q_ref, v_ref, a_ref),
        scalar.step(0.0, q, v, q_ref, v_ref, a_ref),
        rtol=1e-12,
    )
    for g in gains:
        with pytest.raises(ShapeError, match=str(n)):
            make_controller(controller, nominal, **{g: np.ones(n - 1)})


@pytest.mark.parametrize("name", sorted(ptc_ndof.CONTROLLERS))
def test_a_controller_prints_its_law_robot_and_gains(name: str) -> None:
    text = repr(ptc_ndof.make_controller(name, ptc_ndof.load_robot("panda")))
    assert text.startswith(
        type(ptc_ndof.make_controller(name, ptc_ndof.load_robot("two-link"))).__name__
    )
    assert f"'{name}' on panda" in text and "n=7" in text and "object at 0x" not in text
