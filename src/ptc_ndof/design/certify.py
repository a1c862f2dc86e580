"""Empirical gain certificate: does a run's robust gain satisfy Lemma 1 for what it met?

With τ = rnea0(q, v, u_eq + u_rob - l̂) the sliding variable obeys (docs/algorithm.md §2)

    s' = -u_rob - (l - l̂)    ⇒    l - l̂ = -s' - u_rob,

so the residual uncertainty the reaching law had to beat can be read back from a logged run:
s' by a forward difference of the logged s (the control step holds the command over
[t_k, t_k + dt], so the forward difference is the one the loop integrates), and u_rob
recomputed from the logged s with the run's gains (``result.meta["params"]``). The estimate of
the bound is δ_i = max over the window of |l_i - l̂_i|, and Lemma 1 asks

    χ_i = λ_i / (1 + μ_i) > 1   and   k_i > δ_i e^(λ_i / (2e)).

This is a measurement, not a proof: δ is the largest residual *seen in this run* (one reference,
one disturbance realisation, one initial state). A larger disturbance, another reference or a
state the run never visited can exceed it; and finite differences of a noisy s (sensor noise)
inflate δ. :mod:`ptc_ndof.gains` gives a model-based, sampled bound instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.laws.reaching import chi, gain_threshold, reaching_law
from ptc_ndof.simulation.metrics import SS_START
from ptc_ndof.simulation.result import Result
from ptc_ndof.support import validation


def certifiable() -> list[str]:
    """Registry names of the controllers whose class has ``uses_reaching_law`` (Lemma 1)."""
    from ptc_ndof.controllers import CONTROLLERS

    return [name for name, cls in CONTROLLERS.items() if cls.uses_reaching_law]


def _uses_reaching_law(name: str) -> bool:
    from ptc_ndof.controllers import controller_class

    try:
        return controller_class(name).uses_reaching_law
    except UnknownNameError:
        return False


@dataclass(frozen=True)
class Certificate:
    """Per-joint verdict of Lemma 1's gain condition on one run.

    Attributes:
        controller: Controller name of the run (a reaching-law controller, see
            :func:`certifiable`).
        joint_names: One name per joint.
        window: (t_start, t_end) s, the samples δ is taken over.
        samples: Number of finite-difference samples in the window.
        average: Steps the finite difference spans (1 = plain forward difference).
        k: (n,) rad/s², the run's robust gain.
        lam: (n,) -, λ of the reaching law.
        chi: (n,) -, χ = λ / (1 + μ); Lemma 1 needs χ > 1.
        delta: (n,) rad/s², max |l - l̂| over the window (the empirical bound δ).
        delta_run: (n,) rad/s², the same over the whole run (transient included).
        threshold: (n,) rad/s², δ e^(λ / (2e)), the smallest gain Lemma 1 admits.
        status: The run's status ("complete", "diverged", "interrupted").
    """

    controller: str
    joint_names: list[str]
    window: tuple[float, float]
    samples: int
    average: int
    k: np.ndarray
    lam: np.ndarray
    chi: np.ndarray
    delta: np.ndarray
    delta_run: np.ndarray
    threshold: np.ndarray
    status: str = "complete"

    @property
    def margin(self) -> np.ndarray:
        """(n,) rad/s², k - δ e^(λ/(2e)): positive where the gain condition holds."""
        return self.k - self.threshold

    @property
    def ratio(self) -> np.ndarray:
        """(n,) -, k / (δ e^(λ/(2e))): the safety factor of the gain (inf when δ = 0)."""
        with np.errstate(divide="ignore"):
            return np.where(self.threshold > 0, self.k / np.maximum(self.threshold, 1e-300), np.inf)

    @property
    def satisfied(self) -> np.ndarray:
        """(n,) bool, k_i > δ_i e^(λ_i/(2e)) and χ_i > 1 (Lemma 1's two conditions)."""
        return (self.k > self.threshold) & (self.chi > 1.0)

    @property
    def holds(self) -> bool:
        """True when every joint satisfies Lemma 1's conditions for the measured δ."""
        return bool(np.all(self.satisfied))

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary (lists per joint)."""
        return {
            "controller": self.controller,
            "joint_names": list(self.joint_names),
            "window": list(self.window),
            "samples": self.samples,
            "average": self.average,
            "k": self.k.tolist(),
            "lam": self.lam.tolist(),
            "chi": self.chi.tolist(),
            "delta": self.delta.tolist(),
            "delta_run": self.delta_run.tolist(),
            "threshold": self.threshold.tolist(),
            "margin": self.margin.tolist(),
            "satisfied": self.satisfied.tolist(),
            "holds": self.holds,
            "status": self.status,
        }

    def __str__(self) -> str:
        t0, t1 = self.window
        head = (
            f"Lemma 1 gain certificate ({self.controller}, window {t0:g}-{t1:g} s, "
            f"{self.samples} samples{'' if self.status == 'complete' else ', ' + self.status}"
            f"): k > δ e^(λ/2e) and χ > 1"
        )
        cols = ("joint", "k", "δ window", "δ run", "δ e^(λ/2e)", "margin", "ratio", "χ", "holds")
        width = max(8, *(len(n) for n in self.joint_names)) + 1
        lines = [head, cols[0].ljust(width) + "".join(c.rjust(11) for c in cols[1:])]
        for i, name in enumerate(self.joint_names):
            values = (
                self.k[i],
                self.delta[i],
                self.delta_run[i],
                self.threshold[i],
                self.margin[i],
                self.ratio[i],
                self.chi[i],
            )
            lines.append(
                name.ljust(width)
                + "".join(_num(x).rjust(11) for x in values)
                + ("yes" if self.satisfied[i] else "NO").rjust(11)
            )
        failing = [self.joint_names[i] for i in np.flatnonzero(~self.satisfied)]
        verdict = (
            "every joint satisfies the condition"
            if self.holds
            else f"NOT satisfied on {', '.join(failing)}"
        )
        lines.append(
            f"{verdict} for the δ measured in this run (rad/s²). Empirical: δ is the "
            "largest |l - l̂| seen here, not a bound on other references, "
            "disturbances or states."
        )
        return "\n".join(lines)


def certify(
    result: Result,
    *,
    t_start: float | None = None,
    average: int = 1,
    params: dict[str, Any] | None = None,
) -> Certificate:
    """Estimate δ_i = max |l_i - l̂_i| from a PTC-RLC/Baseline run and check Lemma 1.

    Args:
        result: A run of ``ptc-rlc`` or ``baseline`` (its ``meta["params"]`` holds the gains).
        t_start: s, start of the window (None: 10 s, or the second half of a shorter run).
        average: Steps m of the difference s' ≈ (s_{k+m} - s_k) / (m dt), u_rob averaged over
            the same steps; m > 1 smooths sensor noise at the price of time resolution.
        params: Gains to use instead of ``result.meta["params"]`` (keys k, lam, mu, eps).

    Returns:
        The :class:`Certificate`.

    Raises:
        ParameterError: the run is not a PTC-RLC/Baseline run, has no gains in its metadata,
            is too short, or ``t_start``/``average`` are impossible.
    """
    gains = _gains(result, params)
    t, residual = _residual(result, gains, average)
    residual = np.abs(residual)
    mask = _window(t, t_start)
    lam = gains["lam"]
    delta = np.max(residual[mask], axis=0)
    n = result.n
    return Certificate(
        controller=gains["controller"],
        joint_names=list(result.meta.get("joint_names") or [f"joint{i}" for i in range(n)]),
        window=(float(t[mask][0]), float(t[mask][-1])),
        samples=int(mask.sum()),
        average=int(average),
        k=gains["k"],
        lam=lam,
        chi=chi(lam, gains["mu"]),
        delta=delta,
        delta_run=np.max(residual, axis=0),
        threshold=gain_threshold(delta, lam),
        status=str(result.meta.get("status", "complete")),
    )


def uncertainty_residual(
    result: Result, *, average: int = 1, params: dict[str, Any] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The residual uncertainty l - l̂ = -s' - u_rob reconstructed at every logged step.

    Args:
        result: A run of ``ptc-rlc`` or ``baseline``.
        average: Steps m of the forward difference (see :func:`certify`).
        params: Gains instead of ``result.meta["params"]``.

    Returns:
        (t, l - l̂): times (T - m,) s and the signed residual (T - m, n), rad/s².
    """
    return _residual(result, _gains(result, params), average)


def _residual(result: Result, gains: dict[str, Any], average: int) -> tuple[np.ndarray, np.ndarray]:
    m = validation.integer("average", average, 1, "(steps)")
    T = result.t.size
    if T < m + 2:
        raise ParameterError(
            f"the run has {T} samples; certify needs at least {m + 2} (a longer run)"
        )
    s = result.s
    u_rob = reaching_law(s, gains["k"], gains["lam"], gains["mu"], gains["eps"])
    s_dot = (s[m:] - s[:-m]) / (m * result.sample_dt)
    if m > 1:  # mean of u_rob over the m steps each difference spans
        csum = np.cumsum(np.vstack([np.zeros((1, result.n)), u_rob]), axis=0)
        u_rob = (csum[m:] - csum[:-m]) / m
    return result.t[: T - m], -s_dot - u_rob[: T - m]


def _gains(result: Result, params: dict[str, Any] | None) -> dict[str, Any]:
    """k, lam, mu, eps as (n,) arrays and the controller name, from the run or ``params``."""
    from ptc_ndof.support.validation import per_joint

    meta_params = result.meta.get("params")
    if params is None:
        if not isinstance(meta_params, dict):
            raise ParameterError(
                "this Result has no meta['params'] (it was not made by Scenario.run); pass the "
                "gains explicitly: certify(result, params={'k': ..., 'lam': ..., 'mu': ..., "
                "'eps': ...})"
            )
        name = str(meta_params.get("controller", result.meta.get("controller", "")))
        if not _uses_reaching_law(name):
            raise ParameterError(
                f"certify needs a run of {' or '.join(certifiable())} (Lemma 1's reaching law); "
                f"this one is {name!r}"
            )
        params = meta_params
    else:
        name = str(params.get("controller") or result.meta.get("controller") or "given gains")
    missing = [key for key in ("k", "lam", "mu", "eps") if key not in params]
    if missing:
        raise ParameterError(f"certify needs the gains {missing} (k, lam, mu, eps)")
    n = result.n
    return {
        "controller": name,
        "k": per_joint("k", params["k"], n),
        "lam": per_joint("lam", params["lam"], n),
        "mu": per_joint("mu", params["mu"], n, allow_zero=True),
        "eps": per_joint("eps", params["eps"], n),
    }


def _window(t: np.ndarray, t_start: float | None) -> np.ndarray:
    if t_start is not None:
        validation.finite_scalar("t_start", t_start, "s")
        mask = t >= t_start
        if not mask.any():
            raise ParameterError(
                f"t_start = {t_start} s is after the run's last sample ({t[-1]:g} s)"
            )
        return mask
    mask = t >= SS_START
    return mask if mask.any() else t >= 0.5 * t[-1]


def _num(x: float) -> str:
    if not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
    return f"{x:.3g}" if abs(x) >= 1e-2 or x == 0 else f"{x:.2e}"
