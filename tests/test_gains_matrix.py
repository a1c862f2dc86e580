"""The designer that knows the plant is never worse than the plant-blind defaults: on a matrix
of worlds (robots × extra damping, armature, payload, friction loss, a user disturbance),
``suggest_gains(scenario=...)`` tracks within 5 % of the defaults' steady-state error, or
better, on the very scenario it was designed for; the bound in command units, and what it
returns passes straight to ``controller_params``."""

from __future__ import annotations

import dataclasses
import pickle
import warnings

import numpy as np
import pinocchio as pin
import pytest

from ptc_ndof import Scenario, metrics
from ptc_ndof.design.bound import acceleration_ratio, uncertainty_bound
from ptc_ndof.design.gains import Gains, suggest_gains

DURATION = 8.0  # s; steady state over the second half
MUJOCO = {"engine": "mujoco"}
COMBINED = "damping 0.5, armature 0.05, payload 1 kg"


def push(t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """A user's disturbance: 0.1 N·m at 2 rad/s on every joint."""
    return 0.1 * np.sin(2.0 * t) * np.ones_like(v)


WORLDS = {
    "pinocchio": {},
    "mujoco damping 0.5, armature 0.01": {**MUJOCO, "damping": 0.5, "armature": 0.01},
    "damping 1": {**MUJOCO, "damping": 1.0},
    "armature 0.1": {**MUJOCO, "armature": 0.1},
    "payload 1 kg": {"payload": 1.0},
    "friction loss 0.5": {**MUJOCO, "friction_loss": 0.5},
    COMBINED: {
        **MUJOCO,
        "damping": 0.5,
        "armature": 0.05,
        "payload": 1.0,
    },
    "user disturbance": None,
}
ROBOTS = ("two-link", "panda", "ur5", "z1", "xarm7")


def _scenario(robot: str, world: str) -> Scenario:
    plant = WORLDS[world]
    if plant is None:
        return Scenario(robot=robot, duration=DURATION, disturbance=push)
    return Scenario(robot=robot, duration=DURATION, plant=plant)


def _ss(scenario: Scenario) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # feasibility notes on the light wrists
        return metrics.ss_rms(scenario.run(), DURATION / 2)


@pytest.mark.parametrize("world", list(WORLDS))
@pytest.mark.parametrize("robot", ROBOTS)
def test_the_designer_is_no_worse_than_the_defaults(robot: str, world: str) -> None:
    scenario = _scenario(robot, world)
    gains = suggest_gains(scenario=scenario.world())
    defaults = _ss(scenario)
    designed = _ss(dataclasses.replace(scenario, controller_params=gains))
    assert designed <= 1.05 * defaults, (robot, world, designed, defaults)


def test_the_bound_counts_what_a_weak_joint_needs_in_command_units() -> None:
    """Rotor armature on the z1's near-inertia-free wrist: the wrist answers a commanded
    acceleration by about 1 % (b ≈ 0.01), so the command the Actor must learn is 100× the
    acceleration error. Measured before the fix: δ = 5.6 rad/s² on joint 7, W̄ = 50 on every
    joint, 0.161 rad against the defaults' 0.0134 on 10 s."""
    world = Scenario(robot="z1", duration=2 * np.pi, plant=WORLDS[COMBINED]).world()
    nominal = world.nominal.model
    lumped = 0.0  # max |l| on the wrist along the reference, in acceleration units
    for t in np.linspace(0.0, world.duration, 50):
        q, v, a = world.reference(float(t))
        tau = pin.rnea(nominal, nominal.createData(), q, v, a)
        lumped = max(lumped, abs(world.plant.acceleration(q, v, tau, float(t))[-1] - a[-1]))
    delta = np.asarray(uncertainty_bound(world))
    assert delta[-1] > 30 * lumped
    gains = suggest_gains(scenario=world)
    assert gains["W_bar"][-1] > 4 * 50.0
    assert acceleration_ratio(world) < 1.8  # the armature slows the arm: c = 1.29


def test_the_eigenvalue_not_a_diagonal_entry_sets_c() -> None:
    """A 1 kg payload makes the true arm heavier (every eigenvalue of M_true⁻¹ M0 ≤ 1.8), yet
    the coupling lifts diagonal entries above 1.8 (2.19 on the z1): the eigenvalue stays."""
    c = acceleration_ratio(Scenario(robot="z1", duration=2 * np.pi, plant={"payload": 1.0}))
    assert c <= 1.8 + 1e-9


def test_what_it_returns_is_controller_parameters_only() -> None:
    scenario = Scenario(robot="panda", duration=0.2)
    gains = suggest_gains(scenario=scenario)
    assert isinstance(gains, Gains) and isinstance(gains, dict)
    assert "delta" not in gains and gains.delta.shape == (7,) and gains.c == pytest.approx(1.8)
    Scenario(robot="panda", duration=0.2, controller_params=gains).run()  # no unknown key
    back = pickle.loads(pickle.dumps(gains))
    np.testing.assert_array_equal(back.delta, gains.delta)
    assert back.keys() == gains.keys()
