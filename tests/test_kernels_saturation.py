"""The sampled-loop guards of PTC-RLC (reaching cap, own torque limit, Actor anti-windup):
the numba kernel against the numpy reference (as tests/test_kernels.py: 1e-12 of the peak),
and what each guard does."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof import Scenario, metrics
from ptc_ndof.errors import ParameterError, SimulationDiverged
from ptc_ndof.laws.reaching import cap_reaching, reaching_law, sampled_slope_limit

TOL = 1e-12


def _close(fast: np.ndarray, ref: np.ndarray, what: str) -> None:
    fast, ref = fast.reshape(fast.shape[0], -1), ref.reshape(ref.shape[0], -1)
    scale = np.maximum(1.0, np.max(np.abs(ref), axis=0))
    worst = float(np.max(np.max(np.abs(fast - ref), axis=0) / scale))
    assert worst <= TOL, f"{what}: {worst:.3g}"


def _pair(
    robot: str, limit: object, duration: float = 1.5, **extra: object
) -> tuple[ptc_ndof.Result, ...]:
    runs = []
    for backend in ("numpy", "numba"):
        scn = Scenario(
            robot=robot,
            duration=duration,
            Tc=1.5,
            plant={"torque_limit": limit},
            controller_params={"backend": backend, "torque_limit": limit, **extra},
        )
        runs.append(scn.run())
    return tuple(runs)


@pytest.mark.parametrize(
    "extra",
    [
        {},
        {"reach_slope": 200.0},
        {"antiwindup": False},
        {"critic": False, "reach_slope": (50.0, math.inf)},
    ],
    ids=["limit", "limit+cap", "no-antiwindup", "no-critic,cap-joint0"],
)
def test_two_link_guards_match_the_reference(extra: dict) -> None:
    ref, fast = _pair("two-link", 15.0, **extra)
    assert np.max(np.abs(ref.tau)) == pytest.approx(15.0)  # the limit binds
    for field in ("tau", "q", "v", "s", "l_hat", "bellman"):
        _close(getattr(fast, field), getattr(ref, field), field)


def test_panda_guards_match_the_reference() -> None:
    limit = tuple(0.25 * ptc_ndof.load_robot("panda").effort_limit)
    ref, fast = _pair("panda", limit, duration=0.6, reach_slope=300.0)
    assert metrics.saturation_fraction(ref) == 0.0  # the controller clipped first
    assert np.any(np.isclose(np.abs(ref.tau), limit).any(axis=0))
    for field in ("tau", "q", "s", "l_hat"):
        _close(getattr(fast, field), getattr(ref, field), field)


def test_default_law_is_unchanged_without_the_guards() -> None:
    """reach_slope = inf and no torque_limit: the paper's law, bit for bit."""
    plain = Scenario(duration=0.5).run()
    same = Scenario(
        duration=0.5, controller_params={"reach_slope": math.inf, "torque_limit": None}
    ).run()
    assert np.array_equal(plain.tau, same.tau)


def test_cap_bounds_the_slope_and_keeps_the_sign() -> None:
    s = np.array([-3.0, -0.01, 0.0, 0.02, 5.0])
    u = reaching_law(s, 10.0, 3.0, 0.2, 0.05)
    capped = cap_reaching(u, s, np.full(5, 40.0))
    assert np.all(np.abs(capped) <= 40.0 * np.abs(s) + 1e-12)
    assert np.all(np.sign(capped) == np.sign(u))
    assert capped[-1] == pytest.approx(200.0) and u[-1] > 1e5  # |s|^(λ/μ) = 5^15 tamed
    np.testing.assert_array_equal(cap_reaching(u, s, np.full(5, np.inf)), u)
    assert sampled_slope_limit(1e-3, 1.8) == pytest.approx(1 / 1.8e-3)


def test_cap_stops_a_blow_up_within_the_first_steps() -> None:
    """λ/μ = 30: the paper's law diverges at once from 3 rad away; capped at 1/(c dt) it
    does not."""
    hot = {"k": 30.0, "lam": 6.0, "mu": 0.2}
    base = Scenario(duration=0.3, q0=(3.5, -2.5), controller_params=hot)
    with pytest.raises(SimulationDiverged) as info:
        base.run()
    assert info.value.t < 0.05
    capped = base.with_params(reach_slope=sampled_slope_limit(1e-3, 1.8)).run()
    assert capped.meta["status"] == "complete"
    assert np.all(np.isfinite(capped.tau))


def test_antiwindup_keeps_the_actor_from_winding_up() -> None:
    """A limit far below the task (8 N·m, the shoulder needs 19.6): without anti-windup the
    shoulder's Actor weights grow (measured ‖W‖ 9.5 after 3 s); with it they stay ~0 (3e-3),
    since the shoulder is clipped the whole time and s pushes the same way."""
    from ptc_ndof.simulation.loop import simulate

    norms = {}
    for flag in (True, False):
        b = Scenario(
            duration=3.0,
            plant={"torque_limit": 8.0},
            controller_params={"torque_limit": 8.0, "antiwindup": flag},
        ).build()
        simulate(b.controller, b.plant, b.reference, duration=3.0, q0=b.q0, v0=b.v0)
        norms[flag] = np.linalg.norm(b.controller.actor.W, axis=1)
    assert norms[False][0] > 1.0 and norms[True][0] < 0.05 * norms[False][0]


def test_bad_guard_values_raise() -> None:
    nominal = ptc_ndof.load_robot("two-link").scaled(1.8)
    for bad in (
        {"reach_slope": 0.0},
        {"reach_slope": -1.0},
        {"torque_limit": "max"},
        {"torque_limit": (1.0, 2.0, 3.0)},
        {"antiwindup": "yes"},
    ):
        with pytest.raises(ParameterError):
            ptc_ndof.make_controller("ptc-rlc", nominal, **bad)
    urdf = ptc_ndof.make_controller("ptc-rlc", nominal, torque_limit="urdf")
    np.testing.assert_array_equal(urdf.gains.torque_limit, nominal.effort_limit)
