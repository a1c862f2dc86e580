"""The closed loop: reference → controller (nominal model) → true plant (ABA), logged each step.

Per step k (t = k dt): the controller sees (q, v) and the reference at t and returns τ; the plant
integrates over [t, t + dt]. Logs are pre-allocated after a memory estimate (refused above
:func:`ptc_ndof.support.limits.max_memory`), every ``log_every``-th step is kept; the reference is
sampled 16 384 steps ahead. Every ``check_every`` steps the logged block is checked: a
non-finite value or a state beyond the bounds stops the run with
:class:`~ptc_ndof.errors.SimulationDiverged`, which carries the partial Result. Ctrl-C stops
the run and returns the partial Result with ``meta["status"] = "interrupted"``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ptc_ndof.controllers.base import DIAGNOSTICS, Controller
from ptc_ndof.errors import ParameterError, ResourceLimitError, SimulationDiverged
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant import Plant
from ptc_ndof.simulation.references import Reference
from ptc_ndof.simulation.result import Result
from ptc_ndof.support import validation
from ptc_ndof.support.limits import MEMORY_ENV, format_bytes, require_memory
from ptc_ndof.support.progress import progress_bar
from ptc_ndof.support.validation import short


@dataclass(frozen=True)
class DivergenceGuard:
    """When a run counts as diverged.

    Attributes:
        max_velocity: rad/s, any |v_i| above this stops the run.
        max_error: rad, any |e1_i| above this stops the run.
        check_every: steps between checks (a cheap vectorised test of the logged block).
    """

    max_velocity: float = 1e3
    max_error: float = 1e2
    check_every: int = 100

    def __post_init__(self) -> None:
        validation.positive_bound("guard max_velocity", self.max_velocity, "rad/s")
        validation.positive_bound("guard max_error", self.max_error, "rad")
        validation.integer("guard check_every", self.check_every, 1, "(steps)")


def _steps(duration: float, dt: float) -> int:
    steps = _step_count(duration, dt)
    if steps < 1:
        raise ParameterError(f"duration {duration} s is shorter than one step dt = {dt} s")
    return steps


def _step_count(duration: float, dt: float) -> int:
    """round(duration / dt) (may be 0), or ResourceLimitError when it is astronomically large."""
    duration = validation.positive_scalar("duration", duration, "s")
    ratio = duration / dt
    if not ratio < _MAX_STEPS:
        raise ResourceLimitError(
            f"this run would need {ratio:.3g} steps (duration {duration:g} s / dt {dt:g} s), "
            f"more than any machine can log or simulate (at most {_MAX_STEPS:.0e}); shorten the "
            "duration or use a larger dt"
        )
    return round(ratio)


_MAX_STEPS = 1e15  # beyond this the step count is not even an exact float
_CHUNK = 16_384  # steps whose reference is sampled (and logged at full rate) at once


def log_bytes(steps: int, n: int, nq: int, log_every: int = 1) -> int:
    """Bytes :func:`simulate` allocates for its logs (and the Result's copies).

    Per logged row: q (nq, and its joint angles n), v, tau, tau_applied, q_ref, v_ref (n
    each), the 4 diagnostics (twice: the block and the Result's contiguous copies), t, J_hat
    and step_time; plus one chunk of at most 16 384 full-rate rows (reference and logs,
    ~ 3 nq + 13 n values a row).
    """
    rows = -(-int(steps) // int(log_every))
    per_row = nq + 6 * n + 8 * n + 3
    chunk = min(int(steps), _CHUNK) * (3 * nq + 13 * n + 3)
    return 8 * (rows * per_row + chunk)


def require_log_memory(steps: int, n: int, nq: int, log_every: int = 1) -> None:
    """ResourceLimitError when the logs of a run exceed
    :func:`ptc_ndof.support.limits.max_memory`."""
    require_memory(
        log_bytes(steps, n, nq, log_every),
        "run would need {size} of logs",
        f"shorten it or log every k-th step (--log-every k; now {log_every})",
    )


def require_run_memory(
    *,
    duration: float,
    dt: float,
    n: int,
    nq: int,
    log_every: int = 1,
    delay_steps: int = 0,
    Tc: float | None = None,
) -> None:
    """Refuse, before anything is built, a run whose arrays exceed the memory limit.

    Counts the logs (:func:`log_bytes`), the plant's delay line (``delay_steps`` × n) and, for
    controllers with a predefined time ``Tc``, the delay buffers of e1 and e2 (Tc / (3 dt)
    samples each).

    Raises:
        ResourceLimitError: one line naming what needs the memory and how to need less.
        ParameterError: ``duration`` or ``log_every`` is not a valid value.
    """
    steps = max(_step_count(duration, dt), 1)  # a run shorter than dt is refused later
    log_every = validation.integer("log_every", log_every, 1, "(keep every k-th step)")
    require_log_memory(steps, n, nq, log_every)
    parts = {
        "logs": (log_bytes(steps, n, nq, log_every), "shorten it or log every k-th step"),
        "the plant's delay line": (
            8.0 * delay_steps * n,
            f"use a smaller delay_steps (now {delay_steps})",
        ),
        "the controller's delay buffers": (
            0.0 if Tc is None else 16.0 * n * (Tc / (3.0 * dt) + 2.0),
            f"use a smaller Tc or a larger dt (Tc / (3 dt) = "
            f"{0.0 if Tc is None else Tc / (3.0 * dt):.3g} samples)",
        ),
    }
    total = sum(size for size, _ in parts.values())
    name, (size, fix) = max(parts.items(), key=lambda item: item[1][0])
    require_memory(total, f"run would need {{size}}, {format_bytes(size)} of it for {name}", fix)


def _progress(steps: int, enabled: bool | None) -> Any:
    """The bar of one run's steps (:func:`~ptc_ndof.support.progress.progress_bar`), or None."""
    return progress_bar(steps, enabled, unit="step", leave=False, unit_scale=True, mininterval=0.5)


class _Logs:
    """The run's logs: full-rate rows of the current chunk, and every k-th row kept.

    The loop writes each step into the chunk arrays (row views, no dict look-up); at the end
    of a chunk :meth:`keep` copies the rows whose step index is a multiple of ``every`` into
    the kept arrays, which the Result gets.
    """

    def __init__(self, steps: int, chunk: int, every: int, n: int, nq: int) -> None:
        self.every, self.kept = every, 0
        rows = -(-steps // every)
        self.q, self.v, self.tau = np.zeros((rows, nq)), np.zeros((rows, n)), np.zeros((rows, n))
        self.tau_applied, self.c_tau_applied = np.zeros((rows, n)), np.zeros((chunk, n))
        self.diag = np.zeros((rows, len(DIAGNOSTICS), n))
        self.q_ref, self.v_ref = np.zeros((rows, n)), np.zeros((rows, n))
        self.t, self.J_hat, self.step_time = np.zeros(rows), np.zeros(rows), np.zeros(rows)
        self.c_q, self.c_v, self.c_tau = (
            np.zeros((chunk, nq)),
            np.zeros((chunk, n)),
            np.zeros((chunk, n)),
        )
        self.c_diag = np.zeros((chunk, len(DIAGNOSTICS), n))
        self.c_J_hat, self.c_step_time = np.zeros(chunk), np.zeros(chunk)
        self.block = {
            "v": self.c_v,
            "tau": self.c_tau,
            **{name: self.c_diag[:, row] for row, name in enumerate(DIAGNOSTICS)},
        }

    def keep(self, c0: int, upto: int, t: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray) -> None:
        """Keep the rows [0, upto) of the chunk starting at step c0 whose step is k-th."""
        first = (-c0) % self.every
        pick = slice(first, upto, self.every)
        count = len(range(first, upto, self.every))
        out = slice(self.kept, self.kept + count)
        for dst, src in (
            (self.q, self.c_q),
            (self.v, self.c_v),
            (self.tau, self.c_tau),
            (self.tau_applied, self.c_tau_applied),
            (self.diag, self.c_diag),
            (self.J_hat, self.c_J_hat),
            (self.step_time, self.c_step_time),
            (self.t, t),
            (self.q_ref, q_ref),
            (self.v_ref, v_ref),
        ):
            dst[out] = src[pick]
        self.kept += count

    def result(
        self, meta: dict[str, Any] | None, status: str, done: int, robot: Robot | None
    ) -> Result:
        """The Result of the kept rows (``done`` steps were simulated); ``robot`` converts
        the logged configurations to joint angles."""
        meta = dict(meta or {})
        meta["status"] = status
        meta["steps"] = int(done)
        if self.every != 1:
            meta["log_every"] = self.every
        k = self.kept
        diag = {
            name: np.ascontiguousarray(self.diag[:k, row]) for row, name in enumerate(DIAGNOSTICS)
        }
        return Result.from_logs(
            t=self.t[:k],
            q_config=self.q[:k],
            v=self.v[:k],
            tau=self.tau[:k],
            tau_applied=self.tau_applied[:k],
            q_ref=self.q_ref[:k],
            v_ref=self.v_ref[:k],
            J_hat=self.J_hat[:k],
            step_time=self.step_time[:k],
            meta=meta,
            robot=robot,
            **diag,
        )


# A diverging loop overflows long before the guard's next check: numpy's floating-point warnings
# would flood stderr, while the guard reports the first non-finite value with its step and joint.
@np.errstate(over="ignore", invalid="ignore", divide="ignore")
def simulate(
    controller: Controller,
    plant: Plant,
    reference: Reference,
    *,
    duration: float,
    q0: np.ndarray,
    v0: np.ndarray,
    meta: dict[str, Any] | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    progress: bool | None = False,
    log_every: int = 1,
) -> Result:
    """Run the closed loop for ``duration`` seconds and return the logged :class:`Result`.

    Args:
        controller: Built for the nominal robot; reset before the run.
        plant: The true plant; set to (q0, v0) before the run.
        reference: Joint-angle reference (sampled in chunks of 16 384 steps ahead).
        duration: s, simulated time.
        q0: (nq,) initial configuration. v0: (nv,) initial velocity.
        meta: Metadata stored in the Result (scenario, parameters, seed...).
        guard: Divergence bounds (every step is checked, logged or not).
        progress: True shows a tqdm bar, None shows one only on an interactive terminal.
        log_every: Keep every k-th step in the Result (steps 0, k, 2k...; ``meta["log_every"]``
            records k): an hour at 1 kHz with k = 10 needs a tenth of the memory.

    Raises:
        SimulationDiverged: with ``.result`` holding the run up to the last good step.
        ResourceLimitError: the logs would exceed :func:`ptc_ndof.support.limits.max_memory`.
    """
    dt = float(controller.params.dt)
    if abs(plant.dt - dt) > 1e-15:
        raise ParameterError(f"controller dt = {dt} s and plant dt = {plant.dt} s differ")
    steps = _steps(duration, dt)
    log_every = validation.integer("log_every", log_every, 1, "(keep every k-th step)")
    n, nq = controller.n, plant.model.nq
    require_log_memory(steps, n, nq, log_every)
    every = guard.check_every
    chunk = min(steps, -(-_CHUNK // every) * every)  # a multiple of check_every
    logs = _Logs(steps, chunk, log_every, n, nq)
    robot = getattr(plant, "robot", None)
    controller.reset()
    plant.reset(q0, v0)
    packed = _packs_diagnostics(controller)
    bar = _progress(steps, progress)
    status, done = "complete", steps
    perf = time.perf_counter
    # the law without Controller.step's input checks: this loop builds every input itself
    control = _law(controller)
    measured, advance = plant.measured, plant.step
    log_q, log_v, log_tau, log_diag = logs.c_q, logs.c_v, logs.c_tau, logs.c_diag
    log_applied = logs.c_tau_applied
    J_hat, step_time = logs.c_J_hat, logs.c_step_time
    k = c0 = 0
    t: np.ndarray = np.zeros((0, n))
    q_ref: np.ndarray = t
    v_ref: np.ndarray = t
    try:
        for c0 in range(0, steps, chunk):
            c1, k = min(c0 + chunk, steps), 0
            t = np.arange(c0, c1) * dt
            q_ref, v_ref, a_ref = _sample_reference(reference, t)
            _check_reference(q_ref, v_ref, a_ref, c1 - c0, n, c0)
            q_ref_cfg = q_ref if plant.euclidean else plant.robot.angles_to_q(q_ref)
            rows = zip(t.tolist(), q_ref_cfg, v_ref, a_ref, strict=True)  # row views
            checked, last = 0, c1 - c0 - 1
            for k, (tk, qr, vr, ar) in enumerate(rows):
                q, v = measured()
                log_q[k] = plant.q
                log_v[k] = plant.v
                start = perf()
                tau = control(tk, q, v, qr, vr, ar)
                step_time[k] = perf() - start
                log_tau[k] = tau
                if packed:
                    log_diag[k] = controller.diagnostics
                else:
                    _log_attributes(controller, log_diag[k])
                J_hat[k] = controller.J_hat
                advance(tau, tk)
                log_applied[k] = plant.tau_applied
                if k + 1 - checked >= every or k == last:
                    _check_block(checked, k + 1, log_q, logs.block, guard, plant)
                    if bar is not None:
                        bar.update(k + 1 - checked)
                    checked = k + 1
            logs.keep(c0, c1 - c0, t, q_ref, v_ref)
    except KeyboardInterrupt:
        status, done = "interrupted", c0 + k
        logs.keep(c0, k, t, q_ref, v_ref)
    except _Diverged as div:
        logs.keep(c0, div.k, t, q_ref, v_ref)
        partial = logs.result(meta, "diverged", c0 + div.k, robot)
        prev = div.k - 1 if div.k > 0 or c0 > 0 else 0  # -1: the last row of the last chunk
        raise SimulationDiverged(
            f"simulation diverged at t = {t[div.k]:.4f} s: {div.what} of joint {div.joint} "
            f"is {div.value!r} ({div.why}). Lower the gains, shorten dt, or check the model; "
            "the partial result is in exc.result",
            t=float(t[div.k]),
            joint=div.joint,
            what=div.what,
            state={"q": log_q[prev].copy(), "v": log_v[prev].copy()},
            result=partial,
        ) from None
    finally:
        if bar is not None:
            bar.close()
    return logs.result(meta, status, done, robot)


def _law(controller: Controller) -> Any:
    """The step the loop calls: the law without Controller.step's input checks, unless
    ``step`` was replaced on the instance or the object only wraps a controller (a test's
    hook, a checkpointing wrapper): then that ``step``, which must see every call."""
    unchecked = getattr(type(controller), "step_unchecked", None)
    if unchecked is None or "step" in vars(controller):
        return controller.step
    return unchecked.__get__(controller, type(controller))  # bound to this controller


def _packs_diagnostics(controller: Controller) -> bool:
    """True when e1, s, l_hat, bellman are the rows of ``controller.diagnostics`` (the
    :class:`Controller` contract), so one row copy logs them all."""
    diag = getattr(controller, "diagnostics", None)
    if not (isinstance(diag, np.ndarray) and diag.shape == (len(DIAGNOSTICS), controller.n)):
        return False
    return all(
        np.shares_memory(getattr(controller, name), diag[row])
        and getattr(controller, name).shape == diag[row].shape
        for row, name in enumerate(DIAGNOSTICS)
    )


def _log_attributes(controller: Controller, row: np.ndarray) -> None:
    """Log a controller that keeps its diagnostics as separate attributes."""
    for i, name in enumerate(DIAGNOSTICS):
        row[i] = getattr(controller, name)


class _Diverged(Exception):
    def __init__(self, k: int, what: str, joint: int, value: float, why: str) -> None:
        self.k, self.what, self.joint, self.value, self.why = k, what, joint, value, why


def _check_block(
    lo: int,
    hi: int,
    log_q: np.ndarray,
    logs: dict[str, np.ndarray],
    guard: DivergenceGuard,
    plant: Plant,
) -> None:
    """Raise _Diverged at the first bad sample of rows [lo, hi), or if the plant state is bad."""
    # Causal order within a step (state → e1 → l̂ → τ): when several are bad in the same row the
    # cause is reported, e.g. a NaN Actor output on joint 1 rather than the τ it spoils.
    blocks = (
        ("q", log_q[lo:hi], math.inf),
        ("v", logs["v"][lo:hi], guard.max_velocity),
        ("e1", logs["e1"][lo:hi], guard.max_error),
        ("l_hat", logs["l_hat"][lo:hi], math.inf),
        ("tau", logs["tau"][lo:hi], math.inf),
    )
    first: tuple[int, str, int, float, str] | None = None
    for what, block, bound in blocks:
        bad = ~np.isfinite(block) | (np.abs(block) > bound)
        if bad.any():
            row, joint = np.argwhere(bad)[0]
            value = float(block[row, joint])
            why = "not finite" if not math.isfinite(value) else f"beyond the bound {bound:g}"
            if first is None or lo + row < first[0]:
                first = (lo + int(row), what, int(joint), value, why)
    if first is None and not (np.all(np.isfinite(plant.q)) and np.all(np.isfinite(plant.v))):
        first = (
            hi - 1,
            "state after the plant step",
            int(np.argmax(~np.isfinite(plant.v))),
            math.nan,
            "not finite",
        )
    if first is not None:
        raise _Diverged(*first)


def _sample_reference(reference: Reference, t: np.ndarray) -> tuple[np.ndarray, ...]:
    """reference.sample(t) as three float arrays; TrajectoryError if it raises or is malformed."""
    from ptc_ndof.errors import PtcError, TrajectoryError

    grid = t.copy()
    grid.flags.writeable = False  # the loop's own t is not the reference's to change
    try:
        out = reference.sample(grid)
        q, v, a = (_real(name, x) for name, x in zip(("q_ref", "v_ref", "a_ref"), out, strict=True))
    except PtcError:
        raise
    except MemoryError as exc:
        raise ResourceLimitError(
            f"out of memory while sampling the reference on {t.size} steps ({exc}); shorten "
            f"the run or lower {MEMORY_ENV} so the estimate refuses it first"
        ) from exc
    except SystemExit as exc:
        raise TrajectoryError(
            f"the reference {type(reference).__name__}.sample called sys.exit({exc.code!r}); "
            "a reference must return (q_ref, v_ref, a_ref), not exit"
        ) from exc
    except Exception as exc:
        raise TrajectoryError(
            f"the reference {type(reference).__name__}.sample raised {type(exc).__name__}: "
            f"{short(exc, 300)}; it must return (q_ref, v_ref, a_ref), each of shape (len(t), n)"
        ) from exc
    return q, v, a


def _real(name: str, value: Any) -> np.ndarray:
    """A fresh float array of the reference's ``name``, or TrajectoryError."""
    from ptc_ndof.errors import TrajectoryError

    arr = validation.real_array(value)
    if isinstance(arr, str):
        raise TrajectoryError(f"reference {name} is {short(value)}: {arr}")
    return arr


def _check_reference(
    q: np.ndarray, v: np.ndarray, a: np.ndarray, steps: int, n: int, first: int = 0
) -> None:
    """Shapes (steps, n) and finite values of a chunk whose first step is ``first``."""
    from ptc_ndof.errors import TrajectoryError

    for name, arr in (("q_ref", q), ("v_ref", v), ("a_ref", a)):
        if arr.shape != (steps, n):
            raise TrajectoryError(
                f"reference {name} has shape {arr.shape}, expected ({steps}, {n}): one row per "
                "time step, one column per joint"
            )
        if not np.all(np.isfinite(arr)):
            row = int(np.argwhere(~np.isfinite(arr))[0, 0])
            raise TrajectoryError(f"reference {name} is NaN/inf from step {first + row}")
