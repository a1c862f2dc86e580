"""The compiled fast path (ptc_ndof.kernels, backend="numba") against the numpy reference.

Tolerance, per joint over the whole run: max_t |x_fast - x_ref| <= 1e-12 · max(1, max_t |x_ref|)
for the torque and every logged diagnostic, i.e. relative to that joint's peak value over the
run (absolute below 1). Peak-relative, not pointwise: τ = M0 u + C0 v + G0 sums terms of
~100 N·m on the Panda, so where τ crosses zero a 1e-14 relative difference of the terms is a
large fraction of τ itself. The two paths differ only in the last bits of exp/pow (numpy's
SIMD routines vs libm's) and of the sums (numpy's pairwise order vs loop order); the measured
differences are ~1e-14.

Two kinds of comparison:
- closed loop: simulate() with each backend on its own plant; small differences feed back,
  so this is the strict "same run" test (PTC-RLC and Baseline on two-link and Panda, NTSMC on
  two-link);
- lockstep: both controllers get the same measured state at every step (the reference's
  plant). NTSMC's sig(e2)^(1/3) has an infinite slope at e2 = 0 and sign(s) switches, so on
  the Panda a 1-ulp difference grows into a different (equally valid) chattering trajectory
  within 2 s; lockstep compares its arithmetic exactly all the same.
Tc = 1.5 s (h/dt = 500, the (2h, 3h) window at 1-1.5 s) and Tc = 1 s (h/dt = 333.3,
interpolated delay, window at 0.67-1 s) both cross the forced-convergence window in 2 s.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof.controllers import kernels, make_controller
from ptc_ndof.controllers.compiled import NumbaNtsmcStepper, NumbaPtcStepper
from ptc_ndof.controllers.ntsmc import NTSMC, NumpyNtsmcStepper
from ptc_ndof.controllers.ptc_rlc import PTCRLC, Baseline, NumpyPtcStepper, PTCParams
from ptc_ndof.errors import ParameterError
from ptc_ndof.plant import Plant
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation import warmup
from ptc_ndof.simulation.loop import simulate

TOL = 1e-12
DURATION = 2.0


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


def _params(controller: str, Tc: float, backend: str, **extra: object) -> dict[str, object]:
    params: dict[str, object] = {"backend": backend, **extra}
    if controller in ("ptc-rlc", "baseline"):
        params["Tc"] = Tc
    return params


def _run(
    robots: dict,
    name: str,
    controller: str,
    Tc: float,
    backend: str,
    duration: float = DURATION,
    **extra: object,
) -> ptc_ndof.Result:
    scenario = Scenario(
        robot=name,
        controller=controller,
        duration=duration,
        Tc=Tc,
        controller_params=_params(controller, Tc, backend, **extra),
    )
    return scenario.run(robot=robots.get(name))


def _lockstep(
    robot: ptc_ndof.Robot, controller: str, Tc: float, duration: float = DURATION, **extra: object
) -> tuple[np.ndarray, np.ndarray]:
    """Fast and reference torques on the reference's trajectory (diagnostics checked here)."""
    spec = robot.spec or "robot"
    scenario = Scenario(
        robot=spec,
        controller=controller,
        duration=duration,
        Tc=Tc,
        controller_params=_params(controller, Tc, "numpy", **extra),
    )
    built = scenario.build(robot)
    ref = built.controller
    fast = make_controller(
        controller, built.nominal, **{**dataclasses.asdict(ref.params), "backend": "numba"}
    )
    assert type(fast.stepper) is not type(ref.stepper)
    plant, dt = built.plant, scenario.dt
    steps = round(duration / dt)
    t = np.arange(steps) * dt
    q_ref, v_ref, a_ref = built.reference.sample(t)
    q_cfg = q_ref if robot.is_euclidean else robot.angles_to_q(q_ref)
    plant.reset(built.q0, built.v0)
    ref.reset()
    fast.reset()
    taus, taus_fast = np.zeros((steps, robot.nv)), np.zeros((steps, robot.nv))
    diag, diag_fast = np.zeros((steps, 4, robot.nv)), np.zeros((steps, 4, robot.nv))
    J, J_fast = np.zeros(steps), np.zeros(steps)
    for k in range(steps):
        q, v = plant.measured()
        taus[k] = ref.step(t[k], q, v, q_cfg[k], v_ref[k], a_ref[k])
        taus_fast[k] = fast.step(t[k], q, v, q_cfg[k], v_ref[k], a_ref[k])
        diag[k], diag_fast[k] = ref.diagnostics, fast.diagnostics
        J[k], J_fast[k] = ref.J_hat, fast.J_hat
        plant.step(taus[k], t[k])
    for row, name in enumerate(("e1", "s", "l_hat", "bellman")):
        assert_close(diag_fast[:, row], diag[:, row], name)
    assert_close(J_fast, J, "J_hat")
    return taus_fast, taus


# --- closed loop -------------------------------------------------------------------------------


@pytest.mark.parametrize("Tc", [1.5, 1.0], ids=["Tc1.5-integer-h", "Tc1-fractional-h"])
@pytest.mark.parametrize("controller", ["ptc-rlc", "baseline"])
@pytest.mark.parametrize("name", ["two-link", "panda"])
def test_closed_loop_matches_reference(robots: dict, name: str, controller: str, Tc: float) -> None:
    ref = _run(robots, name, controller, Tc, "numpy")
    fast = _run(robots, name, controller, Tc, "numba")
    assert ref.meta["status"] == fast.meta["status"] == "complete"
    assert ref.t.size == round(DURATION / 1e-3)
    assert_close(fast.tau, ref.tau, "tau")
    for field in ("q", "v", "e1", "s", "l_hat", "bellman", "J_hat"):
        assert_close(getattr(fast, field), getattr(ref, field), field)
    if controller == "ptc-rlc":
        assert np.any(ref.l_hat != 0)  # the Actor ran
    window = (ref.t > 2 * Tc / 3) & (ref.t < Tc)
    assert window.any()  # the run crossed the forced-convergence window (2h, 3h)


def test_closed_loop_ntsmc_two_link(robots: dict) -> None:
    ref = _run(robots, "two-link", "ntsmc", 4.5, "numpy")
    fast = _run(robots, "two-link", "ntsmc", 4.5, "numba")
    assert_close(fast.tau, ref.tau, "tau")
    assert_close(fast.s, ref.s, "s")


# --- lockstep ----------------------------------------------------------------------------------


@pytest.mark.parametrize("controller", ["ptc-rlc", "baseline", "ntsmc"])
@pytest.mark.parametrize("name", ["two-link", "panda"])
def test_lockstep_matches_reference(robots: dict, name: str, controller: str) -> None:
    fast, ref = _lockstep(robots[name], controller, Tc=1.0)
    assert_close(fast, ref, "tau")


@pytest.mark.parametrize(
    "extra",
    [
        {"actor_input": "state"},
        {"critic_nodes": 7},  # Critic centres differ from the Actor axis: no shared exponentials
        {"critic_nodes": 9, "critic_width": 0.3},  # ≥ 8 centres: numpy sums them pairwise
        {"nodes": 2},  # 4 Actor weights: fewer than 8, summed in order
        {"nodes": 3, "grid_range": 0.5},  # 9 weights, 8 lanes + remainder
        {"critic": False},
        {"W_bar": 0.05},  # the norm projection is active
    ],
    ids=lambda e: ",".join(f"{k}={v}" for k, v in e.items()),
)
def test_lockstep_variants(robots: dict, extra: dict) -> None:
    fast, ref = _lockstep(robots["two-link"], "ptc-rlc", Tc=1.0, duration=1.2, **extra)
    assert_close(fast, ref, "tau")


def test_projection_bound_holds_in_fast_path(robots: dict) -> None:
    built = Scenario(
        controller="ptc-rlc", duration=1.0, controller_params={"W_bar": 0.05, "eta_a": 500.0}
    ).build(robots["two-link"])
    result = simulate(
        built.controller, built.plant, built.reference, duration=1.0, q0=built.q0, v0=built.v0
    )
    assert result.meta["status"] == "complete"
    norms = np.linalg.norm(built.controller.actor.W, axis=1)
    assert np.all(norms <= 0.05 * (1 + 1e-12)) and np.any(norms > 0.04)


def test_lockstep_continuous_joints() -> None:
    robot = ptc_ndof.load_robot("kinova")  # continuous joints: nq = 9, nv = 6
    assert robot.model.nq != robot.model.nv
    for controller in ("ptc-rlc", "ntsmc"):
        fast, ref = _lockstep(robot, controller, Tc=1.0, duration=0.3)
        assert_close(fast, ref, "tau")


# --- building, state, contracts -----------------------------------------------------------------


def test_backend_selection(robots: dict) -> None:
    nominal = robots["panda"].scaled(1.8)

    def kinds(ctrl: object) -> tuple[type, type]:
        return type(ctrl), type(ctrl.stepper)  # type: ignore[attr-defined]

    assert kinds(make_controller("ptc-rlc", nominal)) == (PTCRLC, NumbaPtcStepper)
    assert kinds(make_controller("ptc-rlc", nominal, backend="numpy")) == (PTCRLC, NumpyPtcStepper)
    baseline = make_controller("baseline", nominal)
    assert kinds(baseline) == (Baseline, NumbaPtcStepper) and isinstance(baseline, Baseline)
    assert baseline.name == "baseline" and not baseline.params.actor
    assert kinds(make_controller("baseline", nominal, backend="numpy")) == (
        Baseline,
        NumpyPtcStepper,
    )
    assert kinds(make_controller("ntsmc", nominal)) == (NTSMC, NumbaNtsmcStepper)
    assert kinds(make_controller("ntsmc", nominal, backend="numpy")) == (NTSMC, NumpyNtsmcStepper)
    assert make_controller("ptc-rlc", nominal).describe()["backend"] == "numba"
    # a callable input map can only run in Python: the reference path
    ctrl = make_controller("ptc-rlc", nominal, actor_input=lambda e1, e2, q, v: np.c_[e1, e2])
    assert kinds(ctrl) == (PTCRLC, NumpyPtcStepper)
    for bad in ("cuda", "", None, 1):
        with pytest.raises(ParameterError, match="backend"):
            make_controller("ptc-rlc", nominal, backend=bad)
        with pytest.raises(ParameterError, match="backend"):
            make_controller("ntsmc", nominal, backend=bad)


def test_kernels_do_not_allocate() -> None:
    """With NUMBA_NRT_STATS=1 numba counts every allocation. The kernels run from a compiled
    driver (a Python call itself wraps each array argument in a MemInfo): 200 steps allocate
    exactly as much as 10, i.e. nothing per step."""
    probe = """
import numpy as np, ptc_ndof
from numba import njit
from numba.core.runtime import rtsys
from ptc_ndof.controllers import kernels
from ptc_ndof.scenario import Scenario

@njit
def drive(steps, q, v, qr, vr, ar, fw, tau, fw_nt):
    for k in range(steps):
        t = 0.67 + 1e-3 * k  # through the (2h, 3h) window too
        kernels.ptc_control(t, q, v, qr, vr, ar, fw)
        kernels.ptc_critic(tau, fw)
        kernels.ntsmc_control(t, q, v, qr, vr, ar, fw_nt)

built = Scenario(robot="chain:5", duration=0.2, Tc=1.0).build()
nt = ptc_ndof.make_controller("ntsmc", built.nominal)
args = (built.q0, np.zeros(5), *built.reference(0.0), built.controller.stepper.work.fw,
        np.ones(5), nt.stepper.work.fw)
drive(1, *args)
counts = []
for steps in (10, 200):
    before = rtsys.get_allocation_stats()
    drive(steps, *args)
    after = rtsys.get_allocation_stats()
    counts.append(after.alloc - before.alloc + after.mi_alloc - before.mi_alloc)
print(counts[1] - counts[0])
"""
    env = {**os.environ, "NUMBA_NRT_STATS": "1"}
    out = subprocess.run(
        [sys.executable, "-c", probe], check=True, capture_output=True, text=True, env=env
    ).stdout
    assert out.split()[-1] == "0", out


def test_diagnostics_are_views_of_the_workspace(robots: dict) -> None:
    ctrl = make_controller("ptc-rlc", robots["two-link"].scaled(1.8))
    fw = ctrl.stepper.work.fw
    for name in ("e1", "s", "l_hat", "bellman"):
        assert np.shares_memory(getattr(ctrl, name), fw)
    assert np.shares_memory(ctrl.actor.W, fw)
    assert np.shares_memory(ctrl.critic.w, fw)
    assert np.shares_memory(ctrl.diagnostics, fw)


def test_reset_gives_a_fresh_run(robots: dict) -> None:
    built = Scenario(duration=0.8, Tc=1.0).build(robots["two-link"])
    runs = [
        simulate(
            built.controller, built.plant, built.reference, duration=0.8, q0=built.q0, v0=built.v0
        )
        for _ in range(2)
    ]
    assert runs[0].equals(runs[1])


def test_pickle_round_trip(robots: dict) -> None:
    built = Scenario(duration=0.3, Tc=1.0).build(robots["two-link"])
    ctrl = built.controller
    for k in range(50):
        ctrl.step(k * 1e-3, built.q0, built.v0, *built.reference(k * 1e-3))
    copy = pickle.loads(pickle.dumps(ctrl))
    args = (0.05, built.q0, built.v0, *built.reference(0.05))
    assert np.array_equal(ctrl.step(*args), copy.step(*args))
    assert np.array_equal(ctrl.actor.W, copy.actor.W)
    assert np.shares_memory(copy.e1, copy.stepper.work.fw) and copy.J_hat == ctrl.J_hat


def test_each_law_has_a_stepper_per_backend() -> None:
    from ptc_ndof.controllers.base import BACKENDS

    for law in (PTCRLC, Baseline, NTSMC):
        assert sorted(law.steppers) == sorted(BACKENDS)


def test_baseline_defaults_override_given_params(robots: dict) -> None:
    nominal = robots["two-link"].scaled(1.8)
    given = Baseline.build(nominal, PTCParams(eta_a=3.0))
    assert not given.params.actor and given.params.eta_a == 3.0
    assert Baseline.build(nominal, actor=True).params.actor  # a keyword still wins
    assert PTCRLC.build(nominal).params.actor


def test_workspace_sections_tile_the_buffer(robots: dict) -> None:
    from ptc_ndof.controllers.kernels.layout import PtcSection

    ctrl = make_controller("ptc-rlc", robots["two-link"].scaled(1.8), critic_nodes=7, Tc=1.0)
    work = ctrl.stepper.work
    offsets = [work.offsets[s] for s in PtcSection]
    assert offsets == sorted(offsets) and offsets[-1] == work.fw.size
    assert [int(work.iw[kernels.layout.PtcHeader.OFFSETS + s]) for s in PtcSection] == offsets
    assert work.W.shape == (2, 25) and work.w.shape == (2, 7) and work.ring.shape == (335, 2, 2)
    assert work.diagnostics.shape == (len(kernels.Diag), 2)


def test_ntsmc_pickle_round_trip(robots: dict) -> None:
    built = Scenario(controller="ntsmc", duration=0.3).build(robots["two-link"])
    ctrl = built.controller
    ctrl.step(0.0, built.q0, built.v0, *built.reference(0.0))
    copy = pickle.loads(pickle.dumps(ctrl))
    args = (0.05, built.q0, built.v0, *built.reference(0.05))
    assert np.array_equal(ctrl.step_unchecked(*args), copy.step_unchecked(*args))  # t jumps
    assert np.shares_memory(copy.s, copy.stepper.work.fw) and np.array_equal(copy.s, ctrl.s)


# --- kernel building blocks -------------------------------------------------------------------


def test_exp_nonpositive_within_one_ulp() -> None:
    from ptc_ndof.numerics.fastmath import exp_nonpositive

    rng = np.random.default_rng(0)
    x = np.concatenate([-rng.random(20000), rng.uniform(-708.39, 0.0, 20000), [0.0, -0.0]])
    out = x.copy()
    exp_nonpositive(out, 0, out.size)
    ref = np.exp(x)
    assert np.max(np.abs(out - ref) / np.spacing(ref)) <= 1.0
    edge = np.array([-708.4, -745.0, -1e300, -np.inf, np.nan])
    exp_nonpositive(edge, 0, edge.size)
    assert np.array_equal(edge[:4], np.zeros(4)) and math.isnan(edge[4])


# --- plant and loop ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["two-link", "panda"])
def test_plant_fast_step_matches_numpy_step(robots: dict, name: str) -> None:
    class NumpyPlant(Plant):  # overriding step turns the compiled path off
        def step(self, tau: np.ndarray, t: float) -> None:
            super().step(tau, t)

    built = Scenario(robot=name, duration=0.5).build(robots[name])
    fast, slow = built.plant, NumpyPlant(built.robot, built.plant.params, built.plant.dt)
    fast.reset(built.q0, built.v0)
    slow.reset(built.q0, built.v0)
    assert fast._fast is not None and slow._fast is None
    rng = np.random.default_rng(1)
    for k in range(500):
        tau = rng.normal(0.0, 50.0, fast.n)  # beyond the Panda's limits: saturation too
        fast.step(tau, k * 1e-3)
        slow.step(tau, k * 1e-3)
        assert_close(fast.tau_applied, slow.tau_applied, "tau_applied")
    assert_close(fast.q, slow.q, "q")
    assert_close(fast.v, slow.v, "v")


def test_plant_fast_path_only_when_equivalent(robots: dict) -> None:
    robot = robots["two-link"]
    base = Scenario().plant_params(robot)
    for change in (
        {"integrator": "rk4"},
        {"noise_q": 1e-3},
        {"delay_steps": 2},
        {"velocity_cutoff": 20.0},
    ):
        plant = Plant(robot, dataclasses.replace(base, **change), 1e-3)
        plant.reset(np.array([0.5, 0.5]), np.zeros(2))
        assert plant._fast is None, change

    class Custom(Plant):
        def disturbance(self, t: float, v: np.ndarray) -> np.ndarray:
            return np.zeros_like(v)

    plant = Custom(robot, base, 1e-3)
    plant.reset(np.array([0.5, 0.5]), np.zeros(2))
    assert plant._fast is None

    plant = Plant(robot, base, 1e-3)  # a state set by hand is taken as it is
    plant.reset(np.array([0.5, 0.5]), np.zeros(2))
    plant.q, plant.v = [0.1, 0.2], np.array([0, 1])
    reference = Plant(robot, base, 1e-3)
    reference.reset(np.array([0.1, 0.2]), np.array([0.0, 1.0]))
    plant.step(np.array([1.0, -1.0]), 0.0)
    reference.step(np.array([1.0, -1.0]), 0.0)
    assert np.array_equal(plant.q, reference.q) and np.array_equal(plant.v, reference.v)


def test_simulate_logs_each_step(robots: dict) -> None:
    result = Scenario(duration=0.5).run(robot=robots["two-link"])
    assert np.allclose(result.e1, result.q_ref - result.q, rtol=0, atol=1e-15)
    assert result.e1.flags.c_contiguous and result.bellman.flags.c_contiguous
    assert np.all(result.step_time > 0)
    assert np.any(result.J_hat != 0) and np.any(result.bellman != 0)


# --- compile cache ----------------------------------------------------------------------------


def test_second_process_loads_the_cache() -> None:
    warmup.warm_up_all()  # this process compiled (or loaded) every kernel into the cache
    probe = (
        "import json; from ptc_ndof.simulation import warmup; warmup.warm_up_all(); "
        "print(json.dumps([sum(sum(d.stats.cache_misses.values()) for d in "
        "warmup.dispatchers()), sum(sum(d.stats.cache_hits.values()) for d in "
        "warmup.dispatchers())]))"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe], check=True, capture_output=True, text=True
    ).stdout
    misses, hits = json.loads(out.strip().splitlines()[-1])
    assert misses == 0 and hits == len(warmup.dispatchers())
