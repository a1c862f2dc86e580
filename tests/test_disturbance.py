"""The user's own disturbance f(t, q, v) (Scenario(disturbance=f), --disturbance FILE.py:NAME):
added to the plant's own terms on both engines, checked at every call, in the metadata."""

from __future__ import annotations

import pickle

import numpy as np
import pinocchio as pin
import pytest

from ptc_ndof.errors import DisturbanceError
from ptc_ndof.plant import Plant, PlantParams, make_plant
from ptc_ndof.plant.disturbance import Disturbance, describe
from ptc_ndof.scenario import Scenario

QUIET = {"viscous": 0.0, "coulomb": 0.0, "amplitude": 0.0}
DT = 1e-3


def gravity_compensation_half(t, q, v):
    """-2 v + sin(t) N·m on every joint (module level, so a Scenario holding it pickles)."""
    return -2.0 * v + np.sin(t)


def constant(t, q, v):
    return np.array([1.5, -0.5])


def test_the_plant_adds_f_to_its_own_terms(two_link):
    params = PlantParams(viscous=0.3, coulomb=0.2, amplitude=1.0)
    plant = Plant(two_link, params, DT, disturbance=gravity_compensation_half)
    plain = Plant(two_link, params, DT)
    q, v, t = np.array([0.3, -0.2]), np.array([0.5, 1.0]), 0.7
    np.testing.assert_allclose(
        plant.disturbance(t, v, q),
        plain.disturbance(t, v) - 2.0 * v + np.sin(t),
        rtol=0,
        atol=1e-15,
    )
    tau = np.array([2.0, -1.0])
    expected = pin.aba(
        two_link.model,
        two_link.model.createData(),
        q,
        v,
        tau + plain.disturbance(t, v) - 2.0 * v + np.sin(t),
    )
    np.testing.assert_allclose(plant.acceleration(q, v, tau, t), expected, atol=1e-12)


def test_only_f_when_the_own_terms_are_zero_and_f_sees_the_true_q(two_link):
    seen = []

    def f(t, q, v):
        seen.append(q.copy())
        return np.array([1.5, -0.5])

    plant = Plant(two_link, PlantParams(**QUIET), DT, disturbance=f)
    q0 = np.array([0.4, 0.1])
    plant.reset(q0, np.zeros(2))  # reset checks f once at (0, q0, v0)
    np.testing.assert_array_equal(seen[-1], q0)
    np.testing.assert_allclose(plant.disturbance(0.0, np.zeros(2), q0), [1.5, -0.5], atol=0)
    plant.step(np.zeros(2), 0.0)  # Euler: v1 = dt M^-1 (f - G)
    data = two_link.model.createData()
    a = pin.aba(two_link.model, data, q0, np.zeros(2), np.array([1.5, -0.5]))
    np.testing.assert_allclose(plant.v, DT * a, rtol=1e-12)


def test_fast_path_only_without_f(two_link):
    assert Plant(two_link, PlantParams(), DT)._fast is not None
    assert Plant(two_link, PlantParams(), DT, disturbance=constant)._fast is None


def test_a_zero_f_gives_the_fast_path_closed_loop_bit_for_bit():
    base = Scenario(duration=0.5).run()
    zero = Scenario(duration=0.5, disturbance=_zero).run()
    np.testing.assert_allclose(zero.q, base.q, rtol=0, atol=1e-13)
    np.testing.assert_allclose(zero.tau, base.tau, rtol=0, atol=1e-10)


def _zero(t, q, v):
    return np.zeros(2)


def test_f_changes_the_closed_loop_as_a_torque_would():
    """f = [0, 3] N·m is the plant's own sinusoid with A = 3, ω = 0: A sin(0 t + i π/2)."""
    push = Scenario(duration=1.0, plant={**QUIET}, disturbance=_push_joint2).run()
    same = Scenario(duration=1.0, plant={**QUIET, "amplitude": 3.0, "omega": 0.0}).run()
    np.testing.assert_allclose(push.q, same.q, rtol=0, atol=1e-12)
    assert np.max(np.abs(push.q - Scenario(duration=1.0, plant=QUIET).run().q)) > 1e-4


def _push_joint2(t, q, v):
    return np.array([0.0, 3.0])  # = 3 sin(0 t + [0, π/2])


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_mujoco_engine_applies_the_same_f(integrator):
    pytest.importorskip("mujoco")
    plant = {**QUIET, "integrator": integrator}
    base = Scenario(duration=0.5, plant=plant, disturbance=gravity_compensation_half).run()
    mj = Scenario(
        duration=0.5, plant={**plant, "engine": "mujoco"}, disturbance=gravity_compensation_half
    ).run()
    assert np.max(np.abs(mj.q - base.q)) < 1e-9
    assert np.max(np.abs(mj.tau - base.tau)) < 1e-6 * np.max(np.abs(base.tau))


def test_rk4_calls_f_at_the_stage_times(two_link):
    times = []

    def f(t, q, v):
        times.append(t)
        return np.zeros(2)

    plant = Plant(two_link, PlantParams(integrator="rk4"), DT, disturbance=f)
    plant.reset(two_link.q_home, np.zeros(2))
    times.clear()
    plant.step(np.zeros(2), 0.25)
    assert times == pytest.approx([0.25, 0.25 + DT / 2, 0.25 + DT / 2, 0.25 + DT])


def _nan_after_half(t, q, v):
    return np.full(2, np.nan if t > 0.5 else 0.0)


def _raises(t, q, v):
    raise RuntimeError("sensor offline")


def _three(t, q, v):
    return np.ones(3)


def _text(t, q, v):
    return "strong"


@pytest.mark.parametrize(
    ("fn", "pattern"),
    [
        (_raises, r"_raises raised at t = 0 s: RuntimeError: sensor offline"),
        (_three, r"returned shape \(3,\) at t = 0 s; expected \(2,\)"),
        (_text, r"returned 'strong' at t = 0 s: text, not numbers; it must return 2 real"),
        (_nan_after_half, r"returned NaN/inf at t = 0.501 s"),
    ],
)
def test_bad_f_raises_with_the_time(fn, pattern):
    with pytest.raises(DisturbanceError, match=pattern):
        Scenario(duration=1.0, disturbance=fn).run()


def test_a_broken_f_fails_at_reset_before_any_step(two_link):
    plant = make_plant(two_link, PlantParams(), DT, disturbance=_three)
    with pytest.raises(DisturbanceError, match=r"t = 0 s"):
        plant.reset(two_link.q_home, np.zeros(2))


def test_not_callable_is_rejected_at_construction():
    with pytest.raises(DisturbanceError, match="must be a callable f"):
        Scenario(disturbance=3.0)
    with pytest.raises(DisturbanceError, match="must be a callable f"):
        Disturbance("push", 2)


def test_scenario_with_f_pickles_and_describes_it():
    scn = Scenario(duration=0.2, disturbance=gravity_compensation_half)
    again = pickle.loads(pickle.dumps(scn))
    assert again.disturbance is gravity_compensation_half
    result = scn.run()
    assert result.meta["disturbance"] == f"{__name__}.gravity_compensation_half"
    assert Scenario().describe()["disturbance"] is None
    assert describe(None) is None
