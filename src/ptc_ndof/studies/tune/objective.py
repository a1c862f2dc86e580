"""What a trial measures and how the tuner scores it.

:func:`evaluate` runs one trial's scenario (in a worker process) and returns its metrics;
it never raises: a diverged or failed run comes back with ``status`` "diverged" or "error".
Besides :func:`ptc_ndof.simulation.metrics.summary` it records, over the *tuning window*
(t ≥ Tc when Tc < 0.8 × duration, else the second half of the run; the same window for every
controller, so every law is scored on the same stretch of the task):

- ``ss_rms``, ``ss_max``: RMS and max of ‖e1‖ over the window, rad (``e_max_after_Tc`` is
  ``ss_max`` under its README name);
- ``peak_ratio``: max over joints of max_t |τ_i| / τ_lim,i for the joints with a finite effort
  limit (the plant's; NaN when none is finite), of the commanded torque;
- ``plant_clips``: whether the plant saturates (a command beyond the limit reaches the arm at
  the limit).

The default objective (``"balanced"``, :class:`Balanced`), with the subscript 0 for the
defaults' run on the same scenario (the yardstick; 1e-2 rad, 100 N·m/s and 100 N·m if the
defaults failed):

    J = ss_rms / ss_rms₀ + 0.05 · TV / TV₀ + 2 · saturation + 0.5 · max(0, P - 1)

with TV the torque total variation per second, ``saturation`` the share of commanded samples
beyond the plant's effort limits, and P = ``peak_ratio`` (or peak τ / peak τ₀ when no limit
is finite). Its terms are ratios to the defaults, so its weights trade error for effort
differently for a law whose defaults are weak (a 0.67 rad default makes any error under
0.01 rad nearly free and any torque variation expensive). ``"trade-off"`` (:class:`TradeOff`)
scores on a log scale instead,

    J = ln(ss_rms / ss_rms₀) + e · ln(TV / TV₀) + 2 · saturation + 0.5 e · max(0, P - 1)

where the defaults only shift J by a constant: every law is scored by the same exchange rate,
a factor 10 in error against a factor 10^(1/e) in torque variation (e = 1: ten for ten). On a
plant that clips, P is taken of the torque the arm receives (so P ≤ 1) and ``saturation``
counts how often a law asked for more: a law that clips its own command (a ``torque_limit``
parameter, which the tuner sets for the laws that have one) and a law the plant clips are
scored alike. The benchmark tunes every controller with it; ``TradeOff(effort=e)`` for
several e traces a Pareto front (:mod:`ptc_ndof.studies.benchmark.pareto`).

"tracking" is ss_rms / ss_rms₀ alone. A callable ``objective(m, m0) -> float`` gets this
trial's metrics m and the defaults' m0 (dicts of the keys above).
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import PtcError, SimulationDiverged, UnknownNameError
from ptc_ndof.simulation import metrics

if TYPE_CHECKING:
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.batch import BatchResult
    from ptc_ndof.simulation.loop import DivergenceGuard
    from ptc_ndof.simulation.result import Result
    from ptc_ndof.simulation.world import World


__all__ = [
    "OBJECTIVES",
    "Balanced",
    "TradeOff",
    "evaluate",
    "evaluate_batch",
    "objective_function",
    "window_start",
]

FALLBACK = {"ss_rms": 1e-2, "torque_tv": 100.0, "peak_torque": 100.0}
"""Yardsticks when the defaults' own run failed."""


def window_start(scenario: Scenario) -> float:
    """Start of the tuning window, s (see the module docstring)."""
    duration = float(scenario.duration)
    Tc = float(scenario.Tc)
    return Tc if Tc < 0.8 * duration else 0.5 * duration


def _peak_ratio(result: Result) -> float:
    limits = result.meta.get("effort_limit") or []
    lim = np.array([math.inf if x is None else x for x in limits], dtype=float)
    peak = np.max(np.abs(result.tau), axis=0) if result.tau.size else None
    return _ratio(peak, lim)


def _ratio(peak: np.ndarray | None, limit: np.ndarray) -> float:
    """max over the joints with a finite effort limit of peak |τ_i| / τ_lim,i (nan: none)."""
    finite = np.isfinite(limit)
    if peak is None or not finite.any():
        return math.nan
    return float(np.max(peak[finite] / limit[finite]))


def _plant_clips(result: Result) -> bool:
    plant = result.meta.get("plant") or {}
    return bool(plant.get("saturate")) or plant.get("torque_limit") is not None


def measure(result: Result, t_start: float) -> dict[str, Any]:
    """The trial metrics of a Result (module docstring)."""
    out = dict(metrics.summary(result))
    out["ss_rms"] = metrics.ss_rms(result, t_start)
    out["ss_max"] = out["e_max_after_Tc"] = metrics.ss_max(result, t_start)
    out["peak_ratio"] = _peak_ratio(result)
    out["plant_clips"] = _plant_clips(result)
    return {k: float(v) if isinstance(v, (int, float, np.floating)) else v for k, v in out.items()}


def evaluate(job: tuple[Any, Any, float]) -> dict[str, Any]:
    """Run one trial ``(scenario, guard, t_start)``; never raises (status says what happened).

    ParameterWarnings (e.g. χ ≤ 1 for a sampled λ, μ) are silenced: the run says the rest.
    """
    scenario, guard, t_start = job
    start = time.perf_counter()
    row: dict[str, Any] = {"status": "complete", "error": None, "t_end": math.nan}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            result = scenario.run(guard=guard)
        row.update(measure(result, t_start))
        row["status"] = str(result.meta.get("status", "complete"))
        row["t_end"] = float(result.t[-1] + result.dt) if result.t.size else 0.0
    except SimulationDiverged as exc:
        row.update(status="diverged", error=str(exc), t_end=float(exc.t))
    except PtcError as exc:
        row.update(status="error", error=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a trial must never take the tuner down
        row.update(status="error", error=f"{type(exc).__name__}: {exc}")
    row["wall_time"] = time.perf_counter() - start
    return row


def evaluate_batch(
    job: tuple[Scenario, list[dict[str, Any]], DivergenceGuard, float],
    world: World | None = None,
) -> list[dict[str, Any]]:
    """Run the trials ``(scenario, variants, guard, t_start)`` as one lockstep batch
    (:func:`ptc_ndof.run_batch`, the scenario's ``world`` reused if given) and return one
    row per variant, as :func:`evaluate` would; never raises. A batch that cannot be built
    (a variant's impossible gains) is run variant by variant, so only that trial fails."""
    from ptc_ndof.scenario import run_batch

    scenario, variants, guard, t_start = job
    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            batch = run_batch(scenario, variants, guard=guard, window_start=t_start, world=world)
    except Exception as exc:
        if len(variants) > 1:
            return [evaluate_batch((scenario, [v], guard, t_start), world)[0] for v in variants]
        return [
            {
                "status": "error",
                "error": f"{type(exc).__name__}: {exc}",
                "t_end": math.nan,
                "wall_time": time.perf_counter() - start,
            }
        ]
    share = (time.perf_counter() - start) / len(variants)
    return [_batch_row(batch, i, share) for i in range(len(batch))]


def _batch_row(batch: BatchResult, i: int, wall_time: float) -> dict[str, Any]:
    """The trial metrics of variant i of a BatchResult (what :func:`measure` reads off a
    Result, from the batch's accumulators)."""
    row: dict[str, Any] = {"status": batch.status[i], "error": batch.errors[i]}
    row["t_end"] = batch.t_end[i]
    if batch.status[i] == "complete":
        extras = batch.extras[i]
        out = dict(batch.summaries[i])
        out["ss_rms"] = extras["ss_rms_window"]
        out["ss_max"] = out["e_max_after_Tc"] = extras["ss_max_window"]
        lim = np.asarray(extras["effort_limit"], dtype=float)
        out["peak_ratio"] = _ratio(extras["peak_per_joint"], lim)
        row.update(
            {k: float(v) if isinstance(v, (int, float, np.floating)) else v for k, v in out.items()}
        )
    row["wall_time"] = wall_time
    return row


def _scale(m0: Mapping[str, Any], key: str) -> float:
    value = m0.get(key, math.nan) if m0.get("status") == "complete" else math.nan
    return (
        float(value)
        if isinstance(value, float) and value > 0 and math.isfinite(value)
        else FALLBACK[key]
    )


def _peak(m: Mapping[str, Any], m0: Mapping[str, Any]) -> float:
    """P: the peak ratio, or the peak over the defaults' when no limit is finite."""
    peak = m["peak_ratio"]
    return peak if math.isfinite(peak) else m["peak_torque"] / _scale(m0, "peak_torque")


@dataclass(frozen=True)
class Balanced:
    """The default objective (module docstring)."""

    tv_weight: float = 0.05
    peak_weight: float = 0.5

    def __call__(self, m: Mapping[str, Any], m0: Mapping[str, Any]) -> float:
        return (
            m["ss_rms"] / _scale(m0, "ss_rms")
            + self.tv_weight * m["torque_tv"] / _scale(m0, "torque_tv")
            + 2.0 * m["saturation"]
            + self.peak_weight * max(0.0, _peak(m, m0) - 1.0)
        )


@dataclass(frozen=True)
class TradeOff:
    """The log-scale objective (module docstring): ``effort`` e is the exchange rate."""

    effort: float = 1.0

    def __call__(self, m: Mapping[str, Any], m0: Mapping[str, Any]) -> float:
        error, tv = m["ss_rms"] / _scale(m0, "ss_rms"), m["torque_tv"] / _scale(m0, "torque_tv")
        if not (error > 0 and tv > 0):
            return math.nan  # a trial without error or torque is not a trial
        peak = min(_peak(m, m0), 1.0) if m.get("plant_clips") else _peak(m, m0)
        return (
            math.log(error)
            + self.effort * math.log(tv)
            + 2.0 * m["saturation"]
            + 0.5 * self.effort * max(0.0, peak - 1.0)
        )


balanced = Balanced()


def tracking(m: Mapping[str, Any], m0: Mapping[str, Any]) -> float:
    """ss_rms / ss_rms₀."""
    return m["ss_rms"] / _scale(m0, "ss_rms")


OBJECTIVES: dict[str, Callable[[Mapping[str, Any], Mapping[str, Any]], float]] = {
    "balanced": balanced,
    "tracking": tracking,
    "trade-off": TradeOff(),
}
"""Named objectives (``tune(objective=...)``, ``ptc-ndof tune --objective``)."""


def objective_function(
    objective: str | Callable[..., float],
) -> Callable[[Mapping[str, Any], Mapping[str, Any]], float]:
    """The objective named (or given) by ``objective``."""
    if callable(objective):
        return objective
    if objective not in OBJECTIVES:
        raise UnknownNameError(
            f"unknown objective {objective!r}; known: "
            f"{', '.join(OBJECTIVES)}, or pass a callable f(m, m0) -> float"
        )
    return OBJECTIVES[objective]
