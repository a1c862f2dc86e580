"""Timing primitives: interleaved CPU-time blocks, recorded inputs, machine facts."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import ParameterError

Inputs = list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]
PAPER_US_PER_STEP = 14.3  # µs per control step, 2 DOF, MATLAB on an i5-14600KF (the paper)


def interleaved(
    blocks: Mapping[str, Callable[[], int]],
    rounds: int,
    clock: Callable[[], float] = time.thread_time,
) -> dict[str, np.ndarray]:
    """Time each block function ``rounds`` times, interleaved; µs per call of every round.

    Args:
        blocks: name → function that runs one block and returns its number of calls.
        rounds: blocks of each function to time.
        clock: seconds; thread CPU time by default (``time.perf_counter`` for wall time).

    Returns:
        name → (rounds,) µs per call in each round (round i of all names ran back to back).
    """
    out = {name: np.empty(rounds) for name in blocks}
    for fn in blocks.values():  # warm caches and lazy initialisation
        fn()
    for i in range(rounds):
        for name, fn in blocks.items():
            start = clock()
            calls = fn()
            out[name][i] = (clock() - start) / calls * 1e6
    return out


def machine() -> dict[str, Any]:
    """CPU model, core count, Python / numpy / numba / Pinocchio versions."""
    import numba

    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "nproc": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "pinocchio": pin.__version__,
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def record_inputs(robot_spec: str, steps: int = 200, robot: Any = None) -> tuple[Any, Inputs]:
    """A built scenario on ``robot_spec`` and the controller inputs of its first ``steps``.

    The states come from the closed loop; if that run diverges (long generated chains under
    the default plant can), from the reference itself, offset by 0.05 rad, which is just as
    good for timing.
    """
    from ptc_ndof.errors import SimulationDiverged
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.loop import simulate

    scenario = Scenario(robot=robot_spec, duration=steps * 1e-3)
    built = scenario.build(robot)
    t = np.arange(steps) * 1e-3
    q_ref, v_ref, a_ref = built.reference.sample(t)
    try:
        result = simulate(
            built.controller,
            built.plant,
            built.reference,
            duration=scenario.duration,
            q0=built.q0,
            v0=built.v0,
        )
        q, v = result.q_config, result.v
    except SimulationDiverged:
        angles = q_ref + 0.05
        q = angles if built.robot.is_euclidean else built.robot.angles_to_q(angles)
        v = v_ref * 0.9
    q_cfg = q_ref if built.robot.is_euclidean else built.robot.angles_to_q(q_ref)
    inputs = [
        (
            float(t[k]),
            np.array(q[k]),
            np.array(v[k]),
            q_cfg[k].copy(),
            v_ref[k].copy(),
            a_ref[k].copy(),
        )
        for k in range(steps)
    ]
    return built, inputs


def control_block(controller: Any, inputs: Inputs, reset: bool = False) -> Callable[[], int]:
    """A block replaying ``inputs`` through the law as simulate() calls it (without the input
    checks of ``Controller.step``), from a ``reset()`` first when ``reset``."""
    step = getattr(controller, "step_unchecked", controller.step)
    restart = controller.reset if reset else None

    def block() -> int:
        if restart is not None:
            restart()
        for t, q, v, qr, vr, ar in inputs:
            step(t, q, v, qr, vr, ar)
        return len(inputs)

    return block


def checked_block(controller: Any, inputs: Inputs) -> Callable[[], int]:
    """A block replaying ``inputs`` through the public, checked ``Controller.step`` from a
    ``reset()`` (its time check accepts any first t after a reset, then t + dt)."""
    step, restart = controller.step, controller.reset

    def block() -> int:
        restart()
        for t, q, v, qr, vr, ar in inputs:
            step(t, q, v, qr, vr, ar)
        return len(inputs)

    return block


def rnea_block(model: Any, inputs: Inputs) -> Callable[[], int]:
    data, rnea = model.createData(), pin.rnea

    def block() -> int:
        for _t, q, v, _qr, _vr, ar in inputs:
            rnea(model, data, q, v, ar)
        return len(inputs)

    return block


def rnea_aba_block(model: Any, inputs: Inputs) -> Callable[[], int]:
    data, rnea, aba = model.createData(), pin.rnea, pin.aba

    def block() -> int:
        for _t, q, v, _qr, _vr, ar in inputs:
            aba(model, data, q, v, rnea(model, data, q, v, ar))
        return len(inputs)

    return block


def naive_block(controller: Any, inputs: Inputs) -> Callable[[], int]:
    """The same control law with τ = M0 u + nle0 from an explicit CRBA (O(n²) memory, O(n²)
    product; CRBA itself O(n²) on a chain) instead of one RNEA call (O(n))."""
    from ptc_ndof.controllers import kernels

    work = getattr(getattr(controller, "stepper", None), "work", None)
    if work is None or not controller.params.critic:
        raise ParameterError(
            "the naive alternative is defined for the compiled ptc-rlc with its Critic"
        )
    model, data = controller.nominal.model, controller.nominal.model.createData()
    fw, u = work.fw, work.u
    control, critic = kernels.ptc_control, kernels.ptc_critic
    crba, nle = pin.crba, pin.nonLinearEffects

    def block() -> int:
        for t, q, v, qr, vr, ar in inputs:
            control(t, q, v, qr, vr, ar, fw)
            tau = crba(model, data, q) @ u + nle(model, data, q, v)
            critic(tau, fw)
        return len(inputs)

    return block


def median_of_runs(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Field-wise median of numeric fields over repeated runs (other fields from the first)."""
    out = dict(runs[0])
    for key, value in runs[0].items():
        if isinstance(value, float):
            out[key] = float(np.median([r[key] for r in runs]))
        elif isinstance(value, list) and value and isinstance(value[0], float):
            out[key] = [float(x) for x in np.median([r[key] for r in runs], axis=0)]
    return out
