"""MuJoCo as the true plant (PlantParams(engine="mujoco")): the same closed loop as the Pinocchio
engine to round-off when the physics is identical, and MuJoCo's joint physics when asked."""

from __future__ import annotations

import json
import math
import sys
import warnings

import numpy as np
import pinocchio as pin
import pytest

pytest.importorskip("mujoco")

from ptc_ndof import metrics
from ptc_ndof.cli import JSON_KEYS, main
from ptc_ndof.errors import (
    FloatingBaseError,
    JointMismatchError,
    MissingDependencyError,
    NoURDFError,
    ParameterError,
    PtcError,
    ShapeError,
    UnknownNameError,
)
from ptc_ndof.model.loading import load_robot
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant import ENGINES, Plant, PlantParams, make_plant
from ptc_ndof.plant.mujoco import MujocoPlant
from ptc_ndof.scenario import Scenario

DT = 1e-3
QUIET = {"viscous": 0.0, "coulomb": 0.0, "amplitude": 0.0}  # no disturbance, no friction
TIMING = {"us_per_step"}  # wall-clock, not a property of the motion


def _relative(a: float | None, b: float | None) -> float:
    if a is None or b is None or math.isnan(a) or math.isnan(b):  # e.g. not settled yet
        return 0.0 if (a is None and b is None) or (a != a and b != b) else math.inf
    return abs(a - b) / max(abs(a), abs(b), 1e-12)


def _runs(robot: str, duration: float, **plant: object) -> tuple:
    base = Scenario(robot=robot, duration=duration, plant=dict(plant) or None).run()
    mj = Scenario(robot=robot, duration=duration, plant={**plant, "engine": "mujoco"}).run()
    return base, mj


@pytest.mark.parametrize("robot", ["two-link", "panda"])
def test_identical_physics_gives_the_pinocchio_closed_loop_to_round_off(robot):
    base, mj = _runs(robot, 0.5)
    for name in ("q", "v", "tau"):
        a, b = getattr(base, name), getattr(mj, name)
        assert np.max(np.abs(a - b)) <= 1e-9 * max(1.0, float(np.max(np.abs(a)))), name
    sa, sb = metrics.summary(base), metrics.summary(mj)
    for key in set(sa) - TIMING:
        assert _relative(sa[key], sb[key]) <= 1e-6, (key, sa[key], sb[key])


@pytest.mark.parametrize("robot", ["two-link", "panda"])
def test_cli_run_json_agrees_on_every_metric(robot, capsys):
    out = {}
    for engine in ("pinocchio", "mujoco"):
        assert (
            main(
                [
                    "run",
                    "--robot",
                    robot,
                    "--duration",
                    "0.5",
                    "--json",
                    "--quiet",
                    "--plant",
                    f"engine={engine}",
                ]
            )
            == 0
        )
        out[engine] = json.loads(capsys.readouterr().out)
    assert out["pinocchio"]["nan_reasons"] == out["mujoco"]["nan_reasons"]
    for key in set(JSON_KEYS) - TIMING:
        assert _relative(out["pinocchio"][key], out["mujoco"][key]) <= 1e-6, key


def test_sensors_delay_saturation_and_payload_behave_as_with_pinocchio():
    plant = {
        "noise_q": 1e-3,
        "noise_v": 1e-2,
        "velocity_cutoff": 80.0,
        "delay_steps": 2,
        "torque_limit": 25.0,
        "payload": 0.7,
    }
    base, mj = _runs("two-link", 0.4, **plant)
    assert np.max(np.abs(base.q - mj.q)) < 1e-9 and np.max(np.abs(base.tau - mj.tau)) < 1e-7
    assert np.max(np.abs(mj.tau)) > 25.0  # the commanded torque was clipped: it mattered


def test_rk4_matches_pinocchio_rk4():
    robot = load_robot("panda")
    a, b = (
        make_plant(robot, PlantParams(integrator="rk4", engine=e), DT)
        for e in ("pinocchio", "mujoco")
    )
    rng = np.random.default_rng(3)
    for plant in (a, b):
        plant.reset(robot.q_home, np.zeros(robot.nv))
    for k in range(200):
        tau = 5.0 * rng.standard_normal(robot.nv)
        a.step(tau, k * DT)
        b.step(tau, k * DT)
    assert np.max(np.abs(a.q - b.q)) < 1e-11 and np.max(np.abs(a.v - b.v)) < 1e-9


def _single_link(tmp_path, *, joint="revolute", dynamics="", limit="-3 3", axis="0 0 1"):
    """A rod turning about the vertical axis (gravity has no torque) or a horizontal one."""
    lo, hi = limit.split()
    urdf = f"""<?xml version="1.0"?>
<robot name="rod">
  <link name="base"/>
  <joint name="j1" type="{joint}">
    <parent link="base"/><child link="rod"/><axis xyz="{axis}"/>
    <limit lower="{lo}" upper="{hi}" effort="50" velocity="10"/>{dynamics}
  </joint>
  <link name="rod">
    <inertial><origin xyz="0.25 0 0"/><mass value="2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/></inertial>
    <visual><geometry><mesh filename="package://nowhere/rod.dae"/></geometry></visual>
  </link>
</robot>"""
    path = tmp_path / "rod.urdf"
    path.write_text(urdf)
    with warnings.catch_warnings():  # the mesh is missing on purpose: MuJoCo must not load it
        warnings.simplefilter("ignore")
        return Robot.from_urdf(path, check=False)


IZZ = 0.04 + 2.0 * 0.25**2  # about the joint axis


def _spin(robot, steps, v0=2.0, tau=0.0, **params):
    plant = make_plant(robot, PlantParams(engine="mujoco", **QUIET, **params), DT)
    q0 = robot.angles_to_q(np.zeros(1))
    plant.reset(q0, np.array([v0]))
    energy = [plant.energy()]
    for k in range(steps):
        plant.step(np.array([tau]), k * DT)
        energy.append(plant.energy())
    return plant, np.array(energy)


def test_damping_and_armature_give_the_closed_form_decay(tmp_path):
    robot = _single_link(tmp_path)
    c, arm, steps = 0.3, 0.05, 1000
    plant, energy = _spin(robot, steps, damping=c, armature=arm)
    # MuJoCo's Euler takes damping implicitly: v_k = v0 / (1 + dt c / I)^k exactly
    inertia = IZZ + arm
    assert plant.v[0] == pytest.approx(2.0 / (1 + DT * c / inertia) ** steps, rel=1e-12)
    assert plant.v[0] == pytest.approx(2.0 * math.exp(-c * steps * DT / inertia), rel=1e-3)
    assert np.all(np.diff(energy) < 0)  # damping only dissipates
    assert energy[0] == pytest.approx(0.5 * inertia * 4.0, rel=1e-12)  # armature in T


def test_armature_raises_the_effective_inertia_on_the_panda():
    robot = load_robot("panda")
    arm = np.linspace(0.1, 0.4, robot.nv)
    plant = make_plant(robot, PlantParams(engine="mujoco", armature=arm.tolist()), DT)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(3):
        q = robot.q_home + 0.3 * rng.standard_normal(robot.nq)
        v, tau = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        force = tau + plant.disturbance(0.2, v) - pin.rnea(model, data, q, v, np.zeros(robot.nv))
        expected = np.linalg.solve(robot.mass_matrix(q) + np.diag(arm), force)
        assert np.allclose(plant.acceleration(q, v, tau, 0.2), expected, rtol=1e-9, atol=1e-9)


def test_per_joint_damping_is_explicit_in_the_acceleration():
    robot = load_robot("two-link")
    c = np.array([0.8, 0.0])
    plant = make_plant(robot, PlantParams(engine="mujoco", damping=c.tolist()), DT)
    base = Plant(robot, PlantParams(), DT)
    q, v, tau = np.array([0.3, -0.4]), np.array([1.5, -2.0]), np.array([1.0, 2.0])
    assert np.allclose(
        plant.acceleration(q, v, tau, 0.1),
        base.acceleration(q, v, tau - c * v, 0.1),
        rtol=1e-12,
        atol=1e-12,
    )
    assert plant.mj_model.dof_damping.tolist() == [0.8, 0.0]


def test_friction_loss_brakes_the_spin_and_holds_a_small_torque(tmp_path):
    robot = _single_link(tmp_path)
    f, steps = 0.2, 500
    plant, energy = _spin(robot, steps, friction_loss=f)
    # dry friction decelerates at f / I (MuJoCo's soft constraint: within a few per cent)
    expected = 2.0 - f / IZZ * steps * DT
    assert plant.v[0] == pytest.approx(expected, rel=0.02)
    assert np.all(np.diff(energy) <= 1e-12)
    held, _ = _spin(robot, 500, v0=0.0, tau=0.5 * f, friction_loss=f)
    free, _ = _spin(robot, 500, v0=0.0, tau=0.5 * f)
    assert abs(held.q[0]) < 0.05 * abs(free.q[0])  # static friction holds it (almost)


def test_joint_limits_stop_the_joint_only_when_asked(tmp_path):
    robot = _single_link(tmp_path, limit="-0.3 0.3")
    free, _ = _spin(robot, 1000, v0=0.0, tau=1.0)
    held, _ = _spin(robot, 1000, v0=0.0, tau=1.0, joint_limits=True)
    assert free.q[0] > 1.0  # tau / I t² / 2 ≈ 1.5 rad: the default ignores the limit
    assert 0.25 < held.q[0] < 0.33 and abs(held.v[0]) < 0.05


def test_joint_limits_per_joint(tmp_path):
    robot = load_robot("panda")
    plant = make_plant(robot, PlantParams(engine="mujoco", joint_limits=[1, 0, 1, 0, 0, 0, 1]), DT)
    names = robot.joint_names
    limited = {
        plant.mj_model.joint(i).name: bool(plant.mj_model.jnt_limited[i])
        for i in range(plant.mj_model.njnt)
    }
    assert [limited[n] for n in names] == [True, False, True, False, False, False, True]


def test_urdf_dynamics_reads_the_urdf_damping_and_friction(tmp_path):
    robot = _single_link(tmp_path, dynamics='\n    <dynamics damping="0.7" friction="0.25"/>')
    off = make_plant(robot, PlantParams(engine="mujoco"), DT).mj_model
    on = make_plant(robot, PlantParams(engine="mujoco", urdf_dynamics=True), DT).mj_model
    both = make_plant(
        robot, PlantParams(engine="mujoco", urdf_dynamics=True, damping=0.1, friction_loss=0.05), DT
    ).mj_model
    assert (off.dof_damping[0], off.dof_frictionloss[0]) == (0.0, 0.0)
    assert (on.dof_damping[0], on.dof_frictionloss[0]) == (0.7, 0.25)
    assert both.dof_damping[0] == pytest.approx(0.8) and both.dof_frictionloss[0] == 0.3


def test_continuous_joints_are_angles_and_match_pinocchio(tmp_path):
    robot = _single_link(tmp_path, joint="continuous", axis="0 1 0")
    assert robot.nq == 2 and robot.nv == 1
    a = make_plant(robot, PlantParams(**QUIET), DT)
    b = make_plant(robot, PlantParams(engine="mujoco", **QUIET), DT)
    for plant in (a, b):
        plant.reset(robot.angles_to_q(np.array([0.1])), np.array([3.0]))
        for k in range(1500):  # swings over the top: the angle wraps
            plant.step(np.array([2.0]), k * DT)
    assert np.max(np.abs(a.q - b.q)) < 1e-10 and abs(a.v[0] - b.v[0]) < 1e-9
    assert a.energy() == pytest.approx(b.energy(), rel=1e-10)


def test_locked_joints_carry_their_mass_at_the_lock_value():
    full = load_robot("panda", lock=[])
    q = full.q_home.copy()
    q[6], q[7], q[8] = 0.5, 0.04, 0.03  # a revolute and the two prismatic fingers
    robot = full.locked(["panda_joint7", "panda_finger_joint1", "panda_finger_joint2"], q)
    assert robot.lock_values["panda_joint7"] == (0.5,)
    a = Plant(robot, PlantParams(), DT)
    b = make_plant(robot, PlantParams(engine="mujoco"), DT)  # builds: M and G are checked equal
    x, v, tau = robot.q_home + 0.2, np.full(robot.nv, 0.5), np.ones(robot.nv)
    assert np.allclose(
        a.acceleration(x, v, tau, 0.0), b.acceleration(x, v, tau, 0.0), rtol=1e-10, atol=1e-10
    )


def test_registry_and_defaults():
    assert set(ENGINES) == {"pinocchio", "mujoco"}
    assert PlantParams().engine == "pinocchio"
    assert type(make_plant(load_robot("two-link"), PlantParams(), DT)) is Plant
    plant = make_plant(load_robot("two-link"), PlantParams(engine="mujoco"), DT)
    assert isinstance(plant, MujocoPlant)
    assert not plant.mj_model.jnt_limited.any() and not plant.mj_model.dof_damping.any()
    assert plant.mj_model.opt.disableflags & 1 << 4  # contacts (mjDSBL_CONTACT)


@pytest.mark.parametrize(
    ("overrides", "error"),
    [
        ({"engine": "bullet"}, UnknownNameError),
        ({"engine": "mujoco", "damping": -0.1}, ParameterError),
        ({"engine": "mujoco", "armature": "0.1"}, ParameterError),
        ({"engine": "mujoco", "friction_loss": [0.1, -1.0]}, ParameterError),
        ({"engine": "mujoco", "joint_limits": "yes"}, ParameterError),
        ({"engine": "mujoco", "joint_limits": [True, 2]}, ParameterError),
        ({"engine": "mujoco", "urdf_dynamics": 1}, ParameterError),
        ({"damping": 0.1}, ParameterError),  # a MuJoCo option on the Pinocchio engine
        ({"joint_limits": True}, ParameterError),
    ],
)
def test_bad_parameters(overrides, error):
    with pytest.raises(error) as info:
        PlantParams(**overrides)
    if error is UnknownNameError:
        assert "pinocchio" in str(info.value) and "mujoco" in str(info.value)


def test_wrong_number_of_per_joint_values():
    robot = load_robot("two-link")
    with pytest.raises(ShapeError, match="2 joints"):
        make_plant(robot, PlantParams(engine="mujoco", damping=[0.1, 0.2, 0.3]), DT)
    with pytest.raises(ShapeError, match="joint_limits"):
        make_plant(robot, PlantParams(engine="mujoco", joint_limits=[True]), DT)


def test_robot_built_in_code_has_no_urdf():
    robot = Robot.from_model(pin.buildSampleModelManipulator())
    with pytest.raises(NoURDFError, match="no URDF file"):
        make_plant(robot, PlantParams(engine="mujoco"), DT)


def test_a_joint_missing_in_mujoco_is_named():
    robot = load_robot("two-link")
    model = robot.model.copy()
    model.names[2] = "elbow_renamed"
    renamed = Robot(model=model, name="two-link", urdf_path=robot.urdf_path)
    with pytest.raises(JointMismatchError, match="elbow_renamed"):
        make_plant(renamed, PlantParams(engine="mujoco"), DT)


def test_missing_mujoco_is_one_line_with_the_install_command(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # `import mujoco` raises ImportError
    with pytest.raises(MissingDependencyError) as info:
        make_plant(load_robot("two-link"), PlantParams(engine="mujoco"), DT)
    message = str(info.value)
    assert 'pip install "ptc-ndof[mujoco]"' in message and "\n" not in message
    assert isinstance(info.value, PtcError)
    PlantParams(engine="mujoco", damping=0.1)  # validating params never needs mujoco


def test_a_floating_base_is_refused():
    robot = load_robot("two-link")
    model = pin.buildModelFromUrdf(str(robot.urdf_path), pin.JointModelFreeFlyer())
    floating = Robot(model=model, name="flying", urdf_path=robot.urdf_path)
    with pytest.raises(FloatingBaseError, match="floating base"):
        make_plant(floating, PlantParams(engine="mujoco"), DT)


def test_a_scaled_true_arm_is_scaled_in_mujoco_too():
    robot = load_robot("panda").scaled(1.8)
    a = Plant(robot, PlantParams(), DT)
    b = make_plant(robot, PlantParams(engine="mujoco"), DT)  # M and G checked at build
    q, v, tau = robot.q_home - 0.1, np.full(robot.nv, -0.3), np.full(robot.nv, 2.0)
    assert np.allclose(
        a.acceleration(q, v, tau, 0.5), b.acceleration(q, v, tau, 0.5), rtol=1e-10, atol=1e-10
    )
    assert b.mj_model.body_mass.sum() == pytest.approx(robot.total_mass(), rel=1e-12)
