"""The gain designer on the scenario's own plant: uncertainty_bound(scenario),
acceleration_ratio, suggest_gains(scenario=..., delta=...), and the plant's torque limit
reaching the controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof import Scenario, metrics
from ptc_ndof.design.gains import (
    acceleration_ratio,
    default_gains,
    suggest_gains,
    uncertainty_bound,
)
from ptc_ndof.errors import ParameterError
from ptc_ndof.laws.reaching import gain_threshold

SHORT = 2 * math.pi


def pump(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Energy-injecting disturbance +5 v."""
    return 5.0 * np.asarray(v)


def test_scenario_bound_equals_the_robot_bound_on_the_default_plant() -> None:
    robot = ptc_ndof.load_robot("two-link")
    np.testing.assert_allclose(
        uncertainty_bound(Scenario(duration=SHORT)), uncertainty_bound(robot), rtol=1e-9
    )
    assert acceleration_ratio(Scenario(duration=SHORT)) == pytest.approx(1.8, rel=1e-9)
    # the Panda: |model + disturbance| ≤ |model| + |disturbance| per sample
    panda = uncertainty_bound(Scenario(robot="panda", duration=SHORT), samples=30)
    old = uncertainty_bound(ptc_ndof.load_robot("panda"), samples=30)
    assert np.all(panda <= old + 1e-9) and np.all(panda >= 0.5 * old)


def test_the_bound_sees_what_the_plant_adds() -> None:
    base = uncertainty_bound(Scenario(duration=SHORT))
    pumped = uncertainty_bound(Scenario(duration=SHORT, disturbance=pump))
    assert np.all(pumped > base)
    model, dist = uncertainty_bound(Scenario(duration=SHORT, disturbance=pump), parts=True)
    np.testing.assert_allclose(
        model, uncertainty_bound(Scenario(duration=SHORT), parts=True)[0], rtol=1e-9
    )
    assert np.all(dist > 0)
    other = Scenario(duration=SHORT, true_robot="two-link-point")
    assert abs(acceleration_ratio(other) - 1.8) > 1e-3  # another true arm: measured 1.794
    assert not np.allclose(uncertainty_bound(other), base, rtol=1e-3)


def test_mujoco_damping_raises_the_bound() -> None:
    plain = uncertainty_bound(Scenario(duration=SHORT, plant={"engine": "mujoco"}))
    damped = uncertainty_bound(Scenario(duration=SHORT, plant={"engine": "mujoco", "damping": 3.0}))
    np.testing.assert_allclose(plain, uncertainty_bound(Scenario(duration=SHORT)), rtol=1e-6)
    assert np.all(damped > plain)


def test_suggest_gains_for_a_scenario_and_for_a_known_bound() -> None:
    g = suggest_gains(scenario=Scenario(duration=SHORT, plant={"torque_limit": 15.0}))
    assert g["reach_slope"] == pytest.approx(1 / 1.8e-3, rel=1e-9)
    np.testing.assert_array_equal(g["torque_limit"], [15.0, 15.0])
    robot = ptc_ndof.load_robot("two-link")
    known = suggest_gains(robot, delta=[5.0, 3.0])
    np.testing.assert_allclose(known.delta, [5.0, 3.0])
    expected = np.minimum(1.2 * gain_threshold(np.array([5.0, 3.0]), 3.0), 0.5 * 0.05 / 1.8e-3)
    np.testing.assert_allclose(known["k"], expected)
    assert "reach_slope" not in known  # the old call's keys are unchanged
    with pytest.raises(ParameterError):
        suggest_gains(robot, delta=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError):
        suggest_gains()


def test_defaults_stay_the_papers_law() -> None:
    """The guards are opt-in: default_gains adds no torque limit or cap, saturating or not."""
    params = ptc_ndof.PlantParams.paper()
    limited = ptc_ndof.PlantParams(**{**params.__dict__, "torque_limit": 15.0})
    robot = ptc_ndof.load_robot("two-link")
    assert default_gains(robot, "ptc-rlc", plant_params=limited) == {}
    assert not {"torque_limit", "reach_slope"} & set(
        default_gains(ptc_ndof.load_robot("panda"), "ptc-rlc")
    )


def test_panda_below_its_limits_keeps_tracking() -> None:
    """0.25 × the Panda's effort limits, below what the task needs: the paper's law winds up
    (measured ss RMS 3.6 rad over 10 s); with the limit in the controller and the Actor's
    anti-windup it stays below 1 rad (0.80; exact-model computed torque: 1.18)."""
    limit = tuple(0.25 * ptc_ndof.load_robot("panda").effort_limit)
    scn = Scenario(robot="panda", duration=4.0, plant={"torque_limit": limit})
    wound = scn.run()
    kept = scn.with_params(torque_limit=list(limit)).run()
    assert kept.meta["params"]["torque_limit"] is not None
    assert metrics.ss_rms(kept, 2.0) < 0.5 * metrics.ss_rms(wound, 2.0)
    assert metrics.peak_torque(kept) <= max(limit) + 1e-9 < metrics.peak_torque(wound)
