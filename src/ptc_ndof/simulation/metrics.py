"""Metrics: plain functions of a :class:`~ptc_ndof.simulation.result.Result` (SI units: rad,
s, N·m; :data:`UNITS` gives each one's).

``summary(result)`` gathers the scalar ones under the keys the CLI's table and ``--json``
print, and :func:`nan_reasons` says why a metric of it is nan.

The steady-state window: ``ss_rms``, ``ss_max`` and ``chatter_index`` average over
t ≥ ``ss_start`` = :data:`SS_START` (10 s), or over the second half of a run that ends before
10 s (``ss_start`` is then half its length); ``summary`` reports the ``ss_start`` it used.

Torques: ``peak_torque``, ``torque_tv``, ``chatter_index`` and ``saturation`` are of the
torque the controller commanded (``result.tau``: what the law asks for); ``peak_torque_applied``
is of the torque the joints received (``result.tau_applied``: after the actuator delay and the
saturation at the effort limits).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ptc_ndof.simulation.result import Result
from ptc_ndof.support.validation import nonnegative_scalar, positive_scalar

SS_START = 10.0  # s, default start of the steady-state window
CHATTER_CUTOFF = 5.0  # Hz, torque power above this counts as chattering
SETTLE_BAND = 5e-2
"""rad, default band of :func:`settle_time`: the paper's ‖e1(Tc)‖ < 0.05 rad claim at Tc = 1 s.
The flagship run (two-link, sine, Tc = 4.5 s) enters it at 4.9 s and stays; a band below its
steady-state peak (2.3e-2 rad, from the Coulomb flips) would report the time of the last
flip instead, 48.5 s of 50 for 2e-2."""


def ss_start(result: Result, t_start: float = SS_START) -> float:
    """Start of the steady-state window the ``ss_*`` metrics use, s: ``t_start``, or half the
    run's length when the run ends before ``t_start`` (nan for an empty run)."""
    if result.t.size == 0:
        return math.nan
    if float(result.t[-1]) >= t_start:
        return float(t_start)
    return 0.5 * float(result.t[-1])


def _window(result: Result, t_start: float) -> np.ndarray:
    return np.asarray(result.t >= ss_start(result, t_start))


def ss_rms(result: Result, t_start: float = SS_START) -> float:
    """Steady-state RMS of ‖e1‖ over t ≥ :func:`ss_start` (t_start, or the second half of a
    shorter run), rad."""
    e = result.error_norm[_window(result, t_start)]
    return float(np.sqrt(np.mean(e * e))) if e.size else math.nan


def ss_max(result: Result, t_start: float = SS_START) -> float:
    """Steady-state max of ‖e1‖ over t ≥ :func:`ss_start` (t_start, or the second half of a
    shorter run), rad."""
    e = result.error_norm[_window(result, t_start)]
    return float(np.max(e)) if e.size else math.nan


def e_max_after_Tc(result: Result) -> float:
    """max ‖e1‖ over t ≥ Tc, rad (the worst error once the predefined time has passed; nan if
    the run ended before Tc)."""
    after = result.t >= float(result.meta.get("Tc", 4.5))
    return float(np.max(result.error_norm[after])) if after.any() else math.nan


def e_at(result: Result, time: float) -> float:
    """‖e1‖ at the sample nearest to ``time``, rad (nan if the run ended before)."""
    if result.t.size == 0 or time > result.t[-1] + 0.5 * result.sample_dt:
        return math.nan
    return float(result.error_norm[int(np.argmin(np.abs(result.t - time)))])


def e_at_Tc(result: Result) -> float:
    """‖e1(Tc)‖, rad: the predefined-time claim is that this is near 0."""
    return e_at(result, float(result.meta.get("Tc", 4.5)))


def settle_time(result: Result, band: float = SETTLE_BAND, hold: float = 0.0) -> float:
    """First time after which ‖e1‖ stays below ``band`` rad to the end of the run, s.

    The band is absolute (rad on ‖e1‖, all joints together), default :data:`SETTLE_BAND`.
    Choose it above the steady-state peak (:func:`ss_max`) to measure the transient: a band
    that the steady-state ripple still crosses reports the time of the last crossing.

    Args:
        result: The run.
        band: rad, the band on ‖e1‖ (> 0).
        hold: s, the error must stay inside for at least this long (samples inside × dt)
            before the run ends to count as settled (default 0: any final stretch counts).

    Returns:
        The settle time (0.0 if ‖e1‖ starts inside), or nan if the run ends outside the band
        or inside it for less than ``hold`` seconds.

    Raises:
        ParameterError: ``band`` is not a positive number or ``hold`` is negative.
    """
    band = positive_scalar("settle_time band", band, "rad")
    hold = nonnegative_scalar("settle_time hold", hold, "s")
    outside = np.flatnonzero(result.error_norm >= band)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    if last == result.t.size - 1:
        return math.nan
    settled = float(result.t[last + 1])
    inside = float(result.t[-1]) - settled + result.dt  # the samples inside × dt
    return settled if inside >= hold else math.nan


def overshoot(result: Result, t_end: float | None = None) -> float:
    """Largest excursion past the target during the convergence phase t ≤ t_end, rad.

    For joint i with initial error e1_i(0), overshoot_i = max(0, max_t(-sign(e1_i(0)) e1_i(t)))
    over t ≤ t_end (default: the predefined time Tc, the end of the transient by design).
    Meaningful for step references. Later crossings of the target are disturbance-driven
    steady-state ripple, which ss_max reports.
    """
    if t_end is None:
        t_end = float(result.meta.get("Tc", SS_START))
    sign0 = np.sign(result.e1[0])
    moving = sign0 != 0
    if not np.any(moving):
        return 0.0
    window = result.t <= t_end
    past = -sign0[None, moving] * result.e1[window][:, moving]
    return float(max(0.0, np.max(past))) if past.size else 0.0


def torque_tv(result: Result, per_joint: bool = False) -> float | np.ndarray:
    """Total variation per second of the commanded torque, Σ_k |τ_{k+1} − τ_k| / duration,
    N·m/s.

    The maximum over joints (or the (n,) array with ``per_joint``).
    """
    if result.t.size < 2:
        return np.zeros(result.n) if per_joint else 0.0
    tv = np.sum(np.abs(np.diff(result.tau, axis=0)), axis=0) / (result.t[-1] - result.t[0])
    return tv if per_joint else float(np.max(tv))


def chatter_index(
    result: Result, cutoff: float = CHATTER_CUTOFF, t_start: float = SS_START
) -> float:
    """Share of commanded-torque power above ``cutoff`` Hz over t ≥ :func:`ss_start`
    (0 smooth … 1).

    Power spectrum of each joint's torque minus its mean, summed over joints; nan when the
    window holds fewer than 4 samples.
    """
    tau = result.tau[_window(result, t_start)]
    if tau.shape[0] < 4:
        return math.nan
    tau = tau - tau.mean(axis=0)
    power = np.abs(np.fft.rfft(tau, axis=0)) ** 2
    freq = np.fft.rfftfreq(tau.shape[0], d=result.sample_dt)
    total = float(power[1:].sum())
    return float(power[freq > cutoff].sum() / total) if total > 0 else 0.0


def peak_torque(result: Result) -> float:
    """max |τ| of the commanded torque over time and joints, N·m."""
    return float(np.max(np.abs(result.tau))) if result.tau.size else 0.0


def peak_torque_applied(result: Result) -> float:
    """max |τ_applied| of the torque the joints received (after delay and saturation), N·m."""
    return float(np.max(np.abs(result.tau_applied))) if result.tau_applied.size else 0.0


def us_per_step(result: Result) -> float:
    """Mean controller wall time per step, µs (first step excluded: it may compile/warm up)."""
    times = result.step_time[1:] if result.step_time.size > 1 else result.step_time
    return float(np.mean(times) * 1e6) if times.size else math.nan


def saturation_fraction(result: Result) -> float:
    """Fraction of (step, joint) samples whose commanded torque exceeds the effort limit
    (whether or not the plant clips it: ``PlantParams.saturate`` / ``torque_limit``)."""
    limits = result.meta.get("effort_limit")
    if not limits:
        return 0.0
    lim = np.array([np.inf if x is None else x for x in limits], dtype=float)
    return float(np.mean(np.abs(result.tau) > lim[None, :]))


def limit_violations(result: Result) -> int:
    """Number of (step, joint) samples outside the URDF position limits."""
    limits = result.meta.get("position_limits")
    if not limits or result.q_config.shape[1] != result.n:
        return 0  # limits in configuration space: not comparable on continuous joints
    lo = np.array([-np.inf if x is None else x for x in limits[0]], dtype=float)
    hi = np.array([np.inf if x is None else x for x in limits[1]], dtype=float)
    return int(np.sum((result.q_config < lo) | (result.q_config > hi)))


def feasible(result: Result) -> float:
    """1.0 when the pre-run check found the task within the arm's torque and velocity limits,
    0.0 when it did not (:mod:`ptc_ndof.feasibility`), nan when the run was not checked."""
    report = result.meta.get("feasibility")
    if not isinstance(report, dict) or "feasible" not in report:
        return math.nan
    return 1.0 if report["feasible"] else 0.0


METRICS: dict[str, Callable[[Result], Any]] = {
    "ss_start": ss_start,
    "ss_rms": ss_rms,
    "ss_max": ss_max,
    "e_max_after_Tc": e_max_after_Tc,
    "e_at_Tc": e_at_Tc,
    "settle_time": settle_time,
    "overshoot": overshoot,
    "torque_tv": torque_tv,
    "chatter_index": chatter_index,
    "peak_torque": peak_torque,
    "peak_torque_applied": peak_torque_applied,
    "us_per_step": us_per_step,
    "saturation": saturation_fraction,
    "limit_violations": limit_violations,
    "feasible": feasible,
}


UNITS: dict[str, str] = {
    "ss_start": "s",
    "ss_rms": "rad",
    "ss_max": "rad",
    "e_max_after_Tc": "rad",
    "e_at_Tc": "rad",
    "settle_time": "s",
    "overshoot": "rad",
    "torque_tv": "N·m/s",
    "chatter_index": "-",
    "peak_torque": "N·m",
    "peak_torque_applied": "N·m",
    "us_per_step": "µs",
    "saturation": "-",
    "limit_violations": "samples",
    "feasible": "-",
}
"""The unit of every key of :func:`summary` ("-": a ratio or a flag)."""


def summary(result: Result, *, settle_band: float = SETTLE_BAND) -> dict[str, Any]:
    """Every scalar metric by name (the rows of ``ptc-ndof run`` and the keys of its
    ``--json``), units in :data:`UNITS`.

    ``ss_start`` is the start of the steady-state window of ``ss_rms``, ``ss_max`` and
    ``chatter_index`` (10 s, or half a shorter run); :func:`nan_reasons` explains the
    nan values.

    Args:
        result: The run.
        settle_band: rad, the band of ``settle_time`` (see :func:`settle_time`).
    """
    out = {name: fn(result) for name, fn in METRICS.items() if name != "settle_time"}
    out["settle_time"] = settle_time(result, settle_band)
    return {name: out[name] for name in METRICS}


def nan_reasons(
    result: Result, values: dict[str, Any], *, settle_band: float = SETTLE_BAND
) -> dict[str, str]:
    """{metric: why it is nan} for the nan values of ``values`` (a :func:`summary`)."""
    t_end = float(result.t[-1]) if result.t.size else 0.0
    tc = float(result.meta.get("Tc", 4.5))
    why = {
        "settle_time": f"‖e1‖ is still ≥ {settle_band:g} rad at the end of the run "
        f"(t = {t_end:.3g} s); a wider band (settle_band) or a longer run would settle",
        "e_at_Tc": f"the run ended (t = {t_end:.3g} s) before Tc = {tc:g} s",
        "e_max_after_Tc": f"the run ended (t = {t_end:.3g} s) before Tc = {tc:g} s",
        "chatter_index": "fewer than 4 samples in the steady-state window",
        "us_per_step": "no step was timed",
        "feasible": "no pre-run feasibility check is recorded (a Result made outside "
        "Scenario.run, or a reference that could not be sampled before the run)",
    }
    out = {}
    for name, value in values.items():
        if isinstance(value, float) and math.isnan(value):
            out[name] = why.get(name, "the run has no samples to compute it from")
    return out
