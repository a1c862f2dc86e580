"""The rivals' compiled steps (CT-PID, CT-PD, PT-SMC, Slotine–Li, backend="numba") against
their numpy references, as tests/test_kernels.py does for PTC-RLC and NTSMC.

Tolerance, per joint over the whole run: max_t |x_fast - x_ref| <= 1e-12 · max(1, max_t |x_ref|)
(peak-relative: see tests/test_kernels.py). Closed loop: each backend on its own plant, a few
seconds; lockstep (both on the reference's measured states) for continuous joints and for the
variants. Slotine–Li's kernel never forms the regressor: its torque and Yᵀ s are also checked
against the regressor on a model with every joint kind it handles.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pinocchio as pin
import pytest

import ptc_ndof
from ptc_ndof.controllers import make_controller
from ptc_ndof.controllers.compiled_rivals import (
    NumbaCtpdStepper,
    NumbaCtpidStepper,
    NumbaPtsmcStepper,
    NumbaSlotineLiStepper,
)
from ptc_ndof.controllers.ctpd import NumpyCtpdStepper
from ptc_ndof.controllers.ctpid import NumpyCtpidStepper
from ptc_ndof.controllers.ptsmc import NumpyPtsmcStepper
from ptc_ndof.controllers.slotine_li import NumpySlotineLiStepper
from ptc_ndof.errors import ParameterError
from ptc_ndof.laws.regressor import SlotineLiRegressor, inertial_parameters
from ptc_ndof.scenario import Scenario

TOL = 1e-12
RIVALS = ("slotine-li", "ctpid", "ptsmc", "ctpd")


@pytest.fixture(scope="module")
def robots() -> dict[str, ptc_ndof.Robot]:
    return {name: ptc_ndof.load_robot(name) for name in ("two-link", "panda")}


def assert_close(fast: np.ndarray, ref: np.ndarray, what: str) -> None:
    """Per column (joint): max |fast - ref| <= TOL · max(1, max |ref|) over the rows (time)."""
    fast, ref = np.atleast_1d(np.asarray(fast, float)), np.atleast_1d(np.asarray(ref, float))
    fast, ref = fast.reshape(fast.shape[0], -1), ref.reshape(ref.shape[0], -1)
    scale = np.maximum(1.0, np.max(np.abs(ref), axis=0))
    worst = float(np.max(np.max(np.abs(fast - ref), axis=0) / scale))
    assert worst <= TOL, f"{what}: worst peak-relative difference {worst:.3g} > {TOL}"


def _run(robot: ptc_ndof.Robot, controller: str, backend: str, duration: float, **extra: object):
    scenario = Scenario(
        robot=robot.spec or "robot",
        controller=controller,
        duration=duration,
        Tc=1.5,
        controller_params={"backend": backend, **extra},
    )
    built = scenario.build(robot)
    result = ptc_ndof.simulate(
        built.controller,
        built.plant,
        built.reference,
        duration=duration,
        q0=built.q0,
        v0=built.v0,
    )
    return result, built.controller


@pytest.mark.parametrize("controller", RIVALS)
@pytest.mark.parametrize("name", ["two-link", "panda"])
def test_closed_loop_matches_reference(robots: dict, name: str, controller: str) -> None:
    ref, ref_ctrl = _run(robots[name], controller, "numpy", 3.0)
    fast, fast_ctrl = _run(robots[name], controller, "numba", 3.0)
    assert type(fast_ctrl.stepper) is not type(ref_ctrl.stepper)
    assert ref.meta["status"] == fast.meta["status"] == "complete"
    assert np.abs(ref.tau).max() > 1.0  # a run that does something
    assert_close(fast.tau, ref.tau, "tau")
    for field in ("q", "v", "e1", "s"):
        assert_close(getattr(fast, field), getattr(ref, field), field)
    if controller == "slotine-li":
        assert not np.allclose(ref_ctrl.theta_hat, ref_ctrl.theta0)  # it adapted
        assert_close(fast_ctrl.theta_hat[None], ref_ctrl.theta_hat[None], "theta_hat")
    if controller == "ctpid":
        assert np.any(ref_ctrl.z != 0.0)
        assert_close(fast_ctrl.z[None], ref_ctrl.z[None], "z")


def _lockstep(robot: ptc_ndof.Robot, controller: str, duration: float, **extra: object):
    """Fast and reference torques, diagnostics and final controllers on the reference's
    trajectory."""
    scenario = Scenario(
        robot=robot.spec or "robot",
        controller=controller,
        duration=duration,
        Tc=1.5,
        controller_params={"backend": "numpy", **extra},
    )
    built = scenario.build(robot)
    ref = built.controller
    fast = make_controller(
        controller, built.nominal, **{**dataclasses.asdict(ref.params), "backend": "numba"}
    )
    assert type(fast.stepper) is not type(ref.stepper)
    plant, steps = built.plant, round(duration / scenario.dt)
    plant.reset(built.q0, built.v0)
    taus, taus_fast = np.zeros((steps, robot.nv)), np.zeros((steps, robot.nv))
    diag, diag_fast = np.zeros((steps, 4, robot.nv)), np.zeros((steps, 4, robot.nv))
    for k in range(steps):
        t = k * scenario.dt
        q, v = plant.measured()
        q_ref, v_ref, a_ref = built.reference(t)
        q_ref = q_ref if robot.is_euclidean else robot.angles_to_q(q_ref)
        taus[k] = ref.step(t, q, v, q_ref, v_ref, a_ref)
        taus_fast[k] = fast.step(t, q, v, q_ref, v_ref, a_ref)
        diag[k], diag_fast[k] = ref.diagnostics, fast.diagnostics
        plant.step(taus[k], t)
    assert_close(taus_fast, taus, "tau")
    for row, name in ((0, "e1"), (1, "s")):
        assert_close(diag_fast[:, row], diag[:, row], name)
    return ref, fast


@pytest.mark.parametrize(
    ("controller", "extra"),
    [
        ("slotine-li", {"friction": True}),
        ("slotine-li", {"projection": "norm", "norm_bound": 0.02, "gamma": 50.0}),
        ("slotine-li", {"projection": "consistent", "gamma": 50.0, "friction": True}),
        ("slotine-li", {"gamma": 0.0}),  # frozen θ̂: the reference's two-RNEA path
        ("slotine-li", {"kd_units": "torque", "lam": [3.0, 7.0], "gamma_scaling": "none"}),
        ("ctpid", {"torque_limit": [5.0, 2.0], "integral_limit": 0.05}),
        ("ctpid", {"integral_limit": np.inf, "ki": [100.0, 300.0]}),
        ("ptsmc", {"boundary_layer": 0.0}),
        ("ptsmc", {"p": 1.0, "k": 0.0}),
    ],
    ids=lambda e: e if isinstance(e, str) else ",".join(f"{k}={v}" for k, v in e.items()),
)
def test_lockstep_variants(robots: dict, controller: str, extra: dict) -> None:
    ref, fast = _lockstep(robots["two-link"], controller, 1.5, **extra)
    if controller == "slotine-li":
        assert_close(fast.theta_hat[None], ref.theta_hat[None], "theta_hat")
        if extra.get("projection") == "norm":
            radius = extra["norm_bound"] * np.linalg.norm(ref.theta0)
            assert np.linalg.norm(fast.theta_hat - fast.theta0) <= radius * (1 + 1e-12)


@pytest.mark.parametrize("controller", RIVALS)
def test_lockstep_continuous_joints(controller: str) -> None:
    robot = ptc_ndof.load_robot("kinova")  # continuous joints: nq = 9, nv = 6
    assert robot.model.nq != robot.model.nv
    _lockstep(robot, controller, 0.3)


def _every_joint_kind() -> ptc_ndof.Robot:
    """A tree of revolute and prismatic joints on unaligned axes, continuous ones, a branch."""
    model = pin.Model()
    rng = np.random.default_rng(5)
    joints = [
        pin.JointModelRevoluteUnaligned(np.array([0.0, 0.6, 0.8])),
        pin.JointModelPrismaticUnaligned(np.array([0.6, 0.0, 0.8])),
        pin.JointModelRUBY(),
        pin.JointModelPX(),
        pin.JointModelRX(),
        pin.JointModelRUBZ(),
    ]
    parent = 0
    for i, joint in enumerate(joints):
        placement = pin.SE3(pin.exp3(rng.standard_normal(3)), rng.standard_normal(3) * 0.3)
        parent = model.addJoint(parent, joint, placement, f"j{i}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    branch = model.addJoint(2, pin.JointModelRZ(), pin.SE3.Random(), "branch")
    model.appendBodyToJoint(branch, pin.Inertia.Random(), pin.SE3.Identity())
    model.lowerPositionLimit, model.upperPositionLimit = -np.ones(model.nq), np.ones(model.nq)
    return ptc_ndof.Robot.from_model(model)


@pytest.mark.parametrize("friction", [False, True])
@pytest.mark.parametrize("name", ["panda", "every-joint-kind"])
def test_kernel_is_Y_theta_and_Yt_s_without_forming_Y(robots: dict, name: str, friction: bool):
    """One step with Γ = 1, dt = 1 from a perturbed θ̂: τ = Y θ̂ + K_D s and θ̂' - θ̂ = Yᵀ s."""
    from ptc_ndof.controllers.kernels.slotine_li import SlWorkspace, joint_table, sl_control

    robot = robots["panda"] if name == "panda" else _every_joint_kind()
    model, n, rng = robot.model, robot.nv, np.random.default_rng(1)
    reg = SlotineLiRegressor(robot, friction=friction, friction_eps=0.1)
    theta = np.concatenate([inertial_parameters(robot), np.zeros(reg.n_params - reg.n_inertial)])
    theta = theta * (1 + 0.3 * rng.standard_normal(theta.size)) + 0.1 * friction
    lam, kd = rng.uniform(1, 5, n), rng.uniform(0, 3, n)
    for _ in range(4):
        work = SlWorkspace(
            joint_table(model),
            model.gravity,
            lam,
            kd,
            theta,
            np.ones(theta.size),
            friction=friction,
            friction_eps=0.1,
            dt=1.0,
            radius=None,
            e1_given=not robot.is_euclidean,
            nq=robot.nq,
        )
        q, q_ref = pin.randomConfiguration(model), pin.randomConfiguration(model)
        v, v_ref, a_ref = (rng.standard_normal(n) for _ in range(3))
        e1 = pin.difference(model, q, q_ref)
        s = v_ref - v + lam * e1
        Y = reg(q, v, v_ref + lam * e1, a_ref + lam * (v_ref - v))
        tau = np.empty(n)
        sl_control(0.0, q, v, e1 if not robot.is_euclidean else q_ref, v_ref, a_ref, work.fw, tau)
        expected = Y @ theta + kd * s
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
        step = Y.T @ s
        np.testing.assert_allclose(
            work.theta - theta, step, rtol=0, atol=1e-12 * np.abs(step).max()
        )


def test_backend_selection(robots: dict) -> None:
    nominal = robots["panda"].scaled(1.8)
    pairs = {
        "slotine-li": (NumbaSlotineLiStepper, NumpySlotineLiStepper),
        "ctpid": (NumbaCtpidStepper, NumpyCtpidStepper),
        "ptsmc": (NumbaPtsmcStepper, NumpyPtsmcStepper),
        "ctpd": (NumbaCtpdStepper, NumpyCtpdStepper),
    }
    for name, (fast, ref) in pairs.items():
        assert type(make_controller(name, nominal).stepper) is fast
        assert type(make_controller(name, nominal, backend="numpy").stepper) is ref
        assert make_controller(name, nominal).describe()["backend"] == "numba"
        with pytest.raises(ParameterError, match="backend"):
            make_controller(name, nominal, backend="cuda")
    # joints the kernel does not know run the reference
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(joint, pin.Inertia.Random(), pin.SE3.Identity())
    assert not NumbaSlotineLiStepper.handles(ptc_ndof.Robot.from_model(model))
    # a replaced regressor is called by the reference only: the controller switches to it
    c = make_controller("slotine-li", nominal)
    c.step(0.0, nominal.q_home, np.zeros(7), nominal.q_home + 0.1, np.zeros(7), np.zeros(7))
    theta = c.theta_hat.copy()
    calls = []
    regressor = c.regressor

    def counting(*args):
        calls.append(1)
        return regressor(*args)

    c.regressor = counting
    assert type(c.stepper) is NumpySlotineLiStepper and c.backend == "numpy"
    np.testing.assert_array_equal(c.theta_hat, theta)
    c.step(1e-3, nominal.q_home, np.zeros(7), nominal.q_home + 0.1, np.zeros(7), np.zeros(7))
    assert calls == [1]


@pytest.mark.parametrize("controller", RIVALS)
def test_pickle_round_trip(robots: dict, controller: str) -> None:
    built = Scenario(controller=controller, duration=0.3, Tc=1.5).build(robots["two-link"])
    ctrl = built.controller
    for k in range(3):
        ctrl.step(k * 1e-3, built.q0, built.v0, *built.reference(k * 1e-3))
    copy = pickle.loads(pickle.dumps(ctrl))
    args = (3e-3, built.q0, built.v0, *built.reference(3e-3))
    np.testing.assert_array_equal(copy.step(*args), ctrl.step(*args))
    assert np.shares_memory(copy.s, copy.stepper.work.fw) and np.array_equal(copy.s, ctrl.s)


def test_rival_and_guarded_kernels_do_not_allocate() -> None:
    """As tests/test_kernels.py checks for PTC-RLC and NTSMC (NUMBA_NRT_STATS=1, driven from a
    compiled loop): 200 steps allocate as much as 10, for the rivals' kernels and for the
    guarded kernels of the checked step."""
    probe = """
import numpy as np, ptc_ndof
from numba import njit
from numba.core.runtime import rtsys
from ptc_ndof.controllers.kernels import ctpid, ptsmc, slotine_li, ptc_guarded
from ptc_ndof.controllers.kernels.layout import Guard
from ptc_ndof.scenario import Scenario

@njit
def drive(steps, q, v, qr, vr, ar, tau, fw_pid, fw_smc, fw_sl, fw_ptc, fw_sl2):
    for k in range(steps):
        t = 0.67 + 1e-3 * k
        ctpid.ctpid_control(t, q, v, qr, vr, ar, fw_pid)
        ctpid.ctpid_integrate(tau, fw_pid)
        ptsmc.ptsmc_control(t, q, v, qr, vr, ar, fw_smc)
        slotine_li.sl_control(t, q, v, qr, vr, ar, fw_sl, tau)
        ptc_guarded.ptc_control_checked(t, q, v, qr, vr, ar, fw_ptc)
        ptc_guarded.ptc_after_checked(tau, fw_ptc)
        slotine_li.sl_control_checked(t, q, v, qr, vr, ar, fw_sl2, tau)

built = Scenario(robot="chain:5", duration=0.2, Tc=1.0).build()
work = {name: ptc_ndof.make_controller(name, built.nominal).stepper.work.fw
        for name in ("ctpid", "ptsmc", "slotine-li")}
guarded = (built.controller, ptc_ndof.make_controller("slotine-li", built.nominal))
args = (built.q0, np.zeros(5), *built.reference(0.0), np.ones(5), work["ctpid"], work["ptsmc"],
        work["slotine-li"], *(c.stepper.work.fw for c in guarded))
drive(1, *args)
counts = []
for steps in (10, 200):
    for c in guarded:  # a fresh run: the step guard takes any first t
        c.reset()
    before = rtsys.get_allocation_stats()
    drive(steps, *args)
    after = rtsys.get_allocation_stats()
    counts.append(after.alloc - before.alloc + after.mi_alloc - before.mi_alloc)
assert all(c.stepper.work.fw[c.stepper.work.guard + Guard.STARTED] == 1.0 for c in guarded)
print(counts[1] - counts[0])
"""
    import os
    import subprocess
    import sys

    env = {**os.environ, "NUMBA_NRT_STATS": "1"}
    out = subprocess.run(
        [sys.executable, "-c", probe], check=True, capture_output=True, text=True, env=env
    ).stdout
    assert out.split()[-1] == "0", out
