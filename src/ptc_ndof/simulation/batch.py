"""Many variants of one world stepped in lockstep: :func:`simulate_batch` and its
:class:`BatchResult`.

The world (robot, nominal model, reference, timing) is shared; each variant (a
:class:`~ptc_ndof.simulation.batch_engine.Lane`) has its own controller, true plant and initial
state. The loop is :class:`~ptc_ndof.simulation.batch_engine.Lockstep`: the nominal RNEA of the
whole batch in one ``pin.rneaInParallel`` call, the true plant in one ``pin.abaInParallel``,
the laws and the plant's update in compiled kernels over the batch (a controller or plant
without a batched path is stepped per variant, with the same numbers). Per-variant metrics
accumulate as the run goes: the summary of each variant is what
:func:`ptc_ndof.simulation.metrics.summary` gives for its single run (to round-off), without
keeping B × steps × n logs unless asked for. The public entry point is
:func:`ptc_ndof.run_batch` (a Scenario and a list of variants).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.controllers.base import DIAGNOSTICS
from ptc_ndof.errors import MissingDependencyError, ParameterError
from ptc_ndof.simulation import batch_kernels as bk
from ptc_ndof.simulation.batch_engine import (
    Lane,
    Lockstep,
    LockstepOutcome,
    bad_sample,
    path_of,
)
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.metrics import METRICS
from ptc_ndof.simulation.result import Result
from ptc_ndof.support import validation

if TYPE_CHECKING:
    from ptc_ndof.model.robot import Robot
    from ptc_ndof.simulation.world import World

__all__ = ["DEFAULT_THREADS", "KEEP", "BatchResult", "Lane", "simulate_batch"]

KEEP = ("metrics", "all")
"""What a batch keeps: the metrics of every variant, or also every variant's logs."""


@dataclass
class BatchResult:
    """What :func:`simulate_batch` (and :func:`ptc_ndof.run_batch`) returns.

    Attributes:
        variants: The variants, in order (as given).
        summaries: One dict per variant with the keys of
            :func:`ptc_ndof.simulation.metrics.summary` (nan for a run that did not complete).
        status: "complete", "diverged" or "interrupted", per variant.
        errors: Why a variant stopped (the single run's divergence message), or None.
        t_end: s, simulated time each variant reached.
        extras: Per variant: ``ss_rms_window`` / ``ss_max_window`` (the extra window's RMS and
            max of ‖e1‖, rad), ``peak_per_joint`` (max |τ_i|, N·m), ``effort_limit`` (the
            plant's, N·m) and ``plant_clips`` (the plant saturates at those limits).
        meta: The batch: size, threads, paths taken, steps, wall and control time (s).
    """

    variants: list[dict[str, Any]]
    summaries: list[dict[str, Any]]
    status: list[str]
    errors: list[str | None]
    t_end: list[float]
    extras: list[dict[str, Any]]
    meta: dict[str, Any] = field(default_factory=dict)
    results: list[Result | None] = field(default_factory=list, repr=False)

    def __len__(self) -> int:
        return len(self.summaries)

    def result(self, i: int) -> Result:
        """The Result of variant ``i`` (only when the batch kept its logs: ``keep="all"``)."""
        if not self.results or self.results[i] is None:
            raise ParameterError(
                "this batch kept metrics only; run it with keep='all' (and log_every=k to "
                "decimate) to get each variant's Result"
            )
        result = self.results[i]
        assert result is not None
        return result

    def to_pandas(self) -> Any:
        """One row per variant: its variant values (``controller_params`` and ``plant``
        entries by name), status, t_end and every summary metric (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise MissingDependencyError(
                'BatchResult.to_pandas needs pandas: pip install "ptc-ndof[pandas]"'
            ) from exc
        rows = []
        for i, variant in enumerate(self.variants):
            row: dict[str, Any] = {"variant": i}
            for key, value in variant.items():
                if isinstance(value, dict):
                    row.update({f"{key}.{k}" if key == "plant" else k: v for k, v in value.items()})
                else:
                    row[key] = value
            row.update(status=self.status[i], t_end=self.t_end[i], **self.summaries[i])
            rows.append(row)
        return pd.DataFrame(rows)


DEFAULT_THREADS = 1
"""Threads of the batched Pinocchio calls by default: one.

Each lockstep step makes two short parallel calls (a few µs of work per variant); on a machine
whose cores are busy with anything else, a thread preempted at their barrier stalls the whole
step (measured: 25 µs a Panda state-step instead of 5 with 2 threads on 2 loaded cores). Pass
``threads=`` (``--threads``) on an otherwise idle machine."""


def simulate_batch(
    world: World,
    lanes: Sequence[Lane],
    *,
    variants: Sequence[dict[str, Any]] | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    log_every: int = 1,
    threads: int | None = None,
    keep: str = "metrics",
    feasible: Sequence[float] | None = None,
    result_meta: Callable[[int], dict[str, Any]] | None = None,
) -> BatchResult:
    """Run every lane on ``world`` in lockstep (module docstring).

    Args:
        world: The shared world.
        lanes: One per variant: controller, plant, initial state, Tc and extra window.
        variants: What each lane is (kept in the BatchResult; default: empty dicts).
        guard: Divergence bounds of every variant.
        log_every: Metrics (and kept logs) use steps 0, k, 2k... as a single run with
            ``log_every=k`` would.
        threads: Threads of Pinocchio's batched calls (default :data:`DEFAULT_THREADS`).
        keep: "metrics" or "all" (also each variant's Result, :meth:`BatchResult.result`).
        feasible: The ``feasible`` metric per lane (the pre-run check; nan: unchecked).
        result_meta: meta of variant i's Result (with keep="all").

    Raises:
        ParameterError: no lanes, a bad ``keep``, ``threads`` or ``log_every``.
        TrajectoryError: the shared reference cannot be sampled.
    """
    if not lanes:
        raise ParameterError("run_batch needs at least one variant")
    if keep not in KEEP:
        raise ParameterError(f"keep must be one of {KEEP}, got {keep!r}")
    log_every = validation.integer("log_every", log_every, 1, "(keep every k-th step)")
    threads = DEFAULT_THREADS if threads is None else threads
    threads = validation.integer("threads", threads, 1, "(threads of the batched calls)")
    groups: dict[tuple[bool, bool], list[int]] = {}
    for i, lane in enumerate(lanes):  # a variant off the compiled path keeps the rest on it
        groups.setdefault(path_of(lane, lanes[0]), []).append(i)
    placed: dict[int, tuple[LockstepOutcome, int]] = {}
    metas = []
    for members in groups.values():
        engine = Lockstep(
            world, [lanes[i] for i in members], guard, log_every, threads, keep == "all"
        )
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            outcome = engine.run()
        metas.append(_batch_meta(engine, outcome))
        placed.update({i: (outcome, b) for b, i in enumerate(members)})
    variants = [dict(v) for v in variants] if variants is not None else [{} for _ in lanes]
    feasible = list(feasible) if feasible is not None else [math.nan] * len(lanes)
    batch = BatchResult(variants, [], [], [], [], [], meta=_merged_meta(metas))
    for i, lane in enumerate(lanes):
        out, b = placed[i]
        status, error, t_end = _status(out, b, world.dt)
        summary = _summary(out, b, feasible[b])
        if status != "complete":
            summary = dict.fromkeys(summary, math.nan)
        batch.summaries.append(summary)
        batch.status.append(status)
        batch.errors.append(error)
        batch.t_end.append(t_end)
        params = lane.plant.params
        batch.extras.append(
            {
                **_extras(out, b, status),
                "effort_limit": lane.plant.effort.copy(),
                "plant_clips": bool(params.saturate or params.torque_limit is not None),
            }
        )
        if keep == "all":
            meta = result_meta(i) if result_meta is not None else {}
            batch.results.append(
                _result(out, b, meta, status, log_every, t_end, world.dt, world.robot)
            )
    return batch


def _merged_meta(metas: list[dict[str, Any]]) -> dict[str, Any]:
    """One meta for the batch: sizes and times summed, the paths of its groups."""
    if len(metas) == 1:
        return metas[0]
    out = dict(metas[0])
    for key in ("batch", "wall_time", "control_time"):
        out[key] = sum(m[key] for m in metas)
    for key in ("laws", "plant"):
        out[key] = "+".join(sorted({m[key] for m in metas}))
    states = sum(m["batch"] * m["steps"] for m in metas)
    out["us_per_state_step"] = 1e6 * out["wall_time"] / max(states, 1)
    out["groups"] = len(metas)
    return out


def _batch_meta(engine: Lockstep, out: LockstepOutcome) -> dict[str, Any]:
    return {
        "batch": engine.B,
        "threads": engine.threads,
        "laws": out.paths[0],
        "plant": out.paths[1],
        "steps": engine.steps,
        "wall_time": out.wall_time,
        "control_time": out.control_time,
        "us_per_state_step": 1e6 * out.wall_time / max(engine.B * out.steps_done, 1),
    }


def _status(out: LockstepOutcome, b: int, dt: float) -> tuple[str, str | None, float]:
    bad = bad_sample(out.acc[b])
    if bad is not None:
        step, what, joint, value = bad
        t = step * dt
        message = (
            f"simulation diverged at t = {t:.4f} s: {what} of joint {joint} is {value!r}; "
            "lower the gains, shorten dt, or check the model"
        )
        return "diverged", message, t
    if out.interrupted:
        return "interrupted", "interrupted (Ctrl-C)", out.steps_done * dt
    return "complete", None, float(out.times[-1] + dt) if out.times.size else 0.0


def _summary(out: LockstepOutcome, b: int, feasible: float) -> dict[str, Any]:
    """The keys of metrics.summary from variant b's accumulators (see batch_kernels)."""
    acc, accj, times = out.acc[b], out.accj[b], out.times
    A, J = bk.Acc, bk.Joint
    rows = int(acc[A.ROWS])
    n = accj.shape[1]
    values: dict[str, Any] = {
        "ss_start": float(out.ss_start) if rows else math.nan,
        "peak_torque_applied": float(acc[A.PEAK_APPLIED]) if rows else 0.0,
        "ss_rms": math.sqrt(acc[A.SS_SUM] / acc[A.SS_COUNT]) if acc[A.SS_COUNT] else math.nan,
        "ss_max": float(acc[A.SS_MAX]) if acc[A.SS_COUNT] else math.nan,
        "e_max_after_Tc": float(acc[A.AFTER_TC_MAX]) if acc[A.AFTER_TC_COUNT] else math.nan,
        "e_at_Tc": float(acc[A.E_AT_TC]) if out.e_at_rows[b] >= 0 else math.nan,
        "settle_time": _settle(acc, rows, times),
        "overshoot": max(0.0, float(acc[A.OVERSHOOT])) if acc[A.OVERSHOOT_COUNT] else 0.0,
        "torque_tv": float(np.max(accj[J.TV]) / (times[rows - 1] - times[0])) if rows >= 2 else 0.0,
        "chatter_index": _chatter(out, b),
        "peak_torque": float(acc[A.PEAK]) if rows else 0.0,
        "us_per_step": 1e6 * out.control_time / max(out.steps_done * len(out.acc), 1),
        "saturation": float(acc[A.SATURATED] / (rows * n)) if rows else 0.0,
        "limit_violations": int(acc[A.VIOLATIONS]),
        "feasible": feasible,
    }
    return {name: values[name] for name in METRICS}


def _settle(acc: np.ndarray, rows: int, times: np.ndarray) -> float:
    last = int(acc[bk.Acc.LAST_OUTSIDE])
    if last < 0:
        return 0.0
    if last == rows - 1:
        return math.nan
    return float(times[last + 1])


def _chatter(out: LockstepOutcome, b: int) -> float:
    """Share of torque power above the cutoff over the steady-state window (Parseval for
    the total, the accumulated low bins for what lies at or below the cutoff)."""
    size = out.window_rows
    if size < 4:
        return math.nan
    accj = out.accj[b]
    m2 = accj[bk.Joint.M2]
    if size % 2 == 0:
        total = 0.5 * (size * m2 + accj[bk.Joint.NYQUIST] ** 2)
    else:
        total = 0.5 * size * m2
    high_bins = size // 2 - out.bins
    low = np.sum(out.dft_re[b] ** 2 + out.dft_im[b] ** 2, axis=1)
    high = np.maximum(total - low, 0.0) if high_bins > 0 else np.zeros_like(total)
    whole = float(np.sum(total))
    return float(np.sum(high) / whole) if whole > 0 else 0.0


def _extras(out: LockstepOutcome, b: int, status: str) -> dict[str, Any]:
    acc = out.acc[b]
    if status != "complete" or not acc[bk.Acc.WIN_COUNT]:
        return {"ss_rms_window": math.nan, "ss_max_window": math.nan, "peak_per_joint": None}
    return {
        "ss_rms_window": math.sqrt(acc[bk.Acc.WIN_SUM] / acc[bk.Acc.WIN_COUNT]),
        "ss_max_window": float(acc[bk.Acc.WIN_MAX]),
        "peak_per_joint": out.accj[b, bk.Joint.PEAK].copy(),
    }


def _result(
    out: LockstepOutcome,
    b: int,
    meta: dict[str, Any],
    status: str,
    log_every: int,
    t_end: float,
    dt: float,
    robot: Robot,
) -> Result:
    logs = out.logs
    rows = int(out.acc[b, bk.Acc.ROWS])
    if status == "diverged":
        rows = -(-int(out.acc[b, bk.Acc.BAD_ROW]) // log_every)
    meta = {**meta, "status": status, "steps": round(t_end / dt)}
    if log_every != 1:
        meta["log_every"] = log_every
    diag = {
        name: np.ascontiguousarray(logs["diag"][b, :rows, r]) for r, name in enumerate(DIAGNOSTICS)
    }
    return Result.from_logs(
        t=out.times[:rows].copy(),
        q_config=logs["q"][b, :rows].copy(),
        v=logs["v"][b, :rows].copy(),
        tau=logs["tau"][b, :rows].copy(),
        tau_applied=logs["tau_applied"][b, :rows].copy(),
        q_ref=logs["q_ref"][:rows].copy(),
        v_ref=logs["v_ref"][:rows].copy(),
        J_hat=logs["J_hat"][b, :rows].copy(),
        step_time=logs["step_time"][b, :rows].copy(),
        meta=meta,
        robot=robot,
        **diag,
    )
