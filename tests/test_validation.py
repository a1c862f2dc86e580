"""validation.py is the one place of the number checks; traits come from the objects."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ptc_ndof.errors import ParameterError
from ptc_ndof.support import validation


@pytest.mark.parametrize("value", [0, 3, np.int64(7)])
def test_seed_accepts_integers_at_least_zero(value):
    assert validation.seed(value) == int(value)


@pytest.mark.parametrize("value", [-1, 1.5, 2.0, True, "3", None])
def test_seed_rejects_everything_else(value):
    with pytest.raises(ParameterError, match="seed must be an integer ≥ 0"):
        validation.seed(value)


def test_integer_with_integral_floats_and_minimum():
    assert validation.integer("delay_steps", 2.0, 0, integral_floats=True) == 2
    with pytest.raises(ParameterError, match=r"average must be an integer ≥ 1 \(steps\)"):
        validation.integer("average", 0, 1, "(steps)")


@pytest.mark.parametrize(
    ("fn", "good", "bad"),
    [
        (validation.positive_scalar, [1e-9, 4.5], [0.0, -1.0, math.inf, math.nan]),
        (validation.nonnegative_scalar, [0.0, 2.0], [-1e-9, math.inf, math.nan]),
        (validation.finite_scalar, [-3.0, 0.0, 2.5], [math.inf, -math.inf, math.nan]),
        (validation.positive_bound, [1e-9, math.inf], [0.0, -1.0, math.nan]),
    ],
)
def test_scalar_checks_accept_their_range_only(fn, good, bad):
    for value in good:
        assert fn("x", value) == pytest.approx(value)
    for value in [*bad, "1.0", True, None, [1.0]]:
        with pytest.raises(ParameterError, match="x must be"):
            fn("x", value)


def test_nonnegative_values_and_finite_or_none():
    np.testing.assert_array_equal(validation.nonnegative_values("noise", [0.0, 1e-3]), [0.0, 1e-3])
    with pytest.raises(ParameterError, match="noise must be finite and ≥ 0"):
        validation.nonnegative_values("noise", [0.1, -0.1])
    assert validation.finite_or_none("2") is None and validation.finite_or_none(math.inf) is None
    assert validation.finite_or_none(np.float32(0.5)) == 0.5


def test_the_plant_scenario_and_guard_share_the_seed_and_bound_checks():
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.loop import DivergenceGuard

    with pytest.raises(ParameterError, match=r"seed must be an integer ≥ 0, got 1\.5"):
        Scenario(seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="guard max_error must be a number > 0"):
        DivergenceGuard(max_error=math.nan)
    assert DivergenceGuard(max_velocity=math.inf).max_velocity == math.inf


def test_traits_decide_tc_and_default_gains_not_names(monkeypatch):
    """A controller that takes Tc gets the scenario's Tc; one whose defaults switch the Actor
    off gets the suggested k, ϵ, λ without η_a and W̄; the paper's case keeps Table 1."""
    from ptc_ndof.controllers import CONTROLLERS, controller_class
    from ptc_ndof.design.gains import default_gains
    from ptc_ndof.model.loading import load_robot
    from ptc_ndof.scenario import Scenario

    chain = load_robot("chain:2")
    learning = default_gains(chain, "ptc-rlc")
    plain = default_gains(chain, "baseline")
    assert {"eta_a", "W_bar"} <= set(learning) and not {"eta_a", "W_bar"} & set(plain)
    np.testing.assert_allclose(plain["k"], learning["k"])
    assert default_gains(load_robot("two-link"), "ptc-rlc") == {}
    assert default_gains(chain, "ntsmc") == {}
    built = Scenario(controller="baseline", Tc=3.0, duration=0.01).build()
    assert built.controller.params.Tc == 3.0 and built.controller.params.actor is False
    # switch a trait off on the class: the scenario stops passing Tc, whatever the name
    monkeypatch.setattr(controller_class("baseline"), "takes_Tc", False)
    built = Scenario(controller="baseline", Tc=3.0, duration=0.01).build()
    assert (
        built.controller.params.Tc == dataclasses.fields(CONTROLLERS["baseline"].Params)[0].default
    )
    # and the Actor's gains follow the default parameters, not the name
    monkeypatch.setattr(controller_class("baseline"), "defaults", {})
    assert {"eta_a", "W_bar"} <= set(default_gains(chain, "baseline"))
