"""Robust reaching law of Lemma 1 (fixed-time, nonlinear saturation) and its gain condition.

    u_rob = k |s|^(λ s² / (1 + μ s²)) sat(s / ϵ),   sat(x) = clip(x, -1, 1)   (elementwise)

Lemma 1 (x' = -k sig(x)^(λx²/(1+μx²)) + d, |d| ≤ δ) needs χ = λ / (1 + μ) > 1 and
k > δ e^(λ / (2e)).

In a loop sampled at dt the law is applied for a whole step: s moves by about -c dt u_rob
(c: how much of a commanded acceleration reaches the arm), and since u_rob grows like
|s|^(λ/μ) for large |s| a step can overshoot s = 0 by more than it started with, which
diverges within a few steps. :func:`cap_reaching` bounds the law's slope, |u_rob| ≤ κ_max |s|;
κ_max ≤ 1 / (c dt) (:func:`sampled_slope_limit`) rules that out for any k, λ, μ.
"""

from __future__ import annotations

import math

import numpy as np


def reaching_law(
    s: np.ndarray,
    k: np.ndarray | float,
    lam: np.ndarray | float,
    mu: np.ndarray | float,
    eps: np.ndarray | float,
) -> np.ndarray:
    """u_rob = k |s|^(λ s²/(1+μ s²)) sat(s/ϵ), elementwise over joints."""
    s2 = s * s
    exponent = lam * s2 / (1.0 + mu * s2)
    return k * np.abs(s) ** exponent * np.clip(s / eps, -1.0, 1.0)


def cap_reaching(u_rob: np.ndarray, s: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """u_rob with |u_rob_i| ≤ slope_i |s_i| (an inf slope leaves joint i unchanged)."""
    with np.errstate(invalid="ignore"):
        bound = slope * np.abs(s)
        over = np.abs(u_rob) > bound  # False where bound is nan (inf · 0)
    return np.where(over, np.copysign(bound, u_rob), u_rob)


def sampled_slope_limit(dt: float, accel_ratio: float = 1.0, rho: float = 1.0) -> float:
    """κ_max = rho / (c dt): the steepest reaching slope with which one step of the sampled
    law moves s by at most rho |s| (rho = 1: it can reach s = 0, never overshoot it)."""
    return float(rho / (accel_ratio * dt))


def chi(lam: np.ndarray | float, mu: np.ndarray | float) -> np.ndarray:
    """χ = λ / (1 + μ); Lemma 1 asks χ > 1."""
    return np.asarray(lam, dtype=float) / (1.0 + np.asarray(mu, dtype=float))


def gain_threshold(delta: np.ndarray | float, lam: np.ndarray | float) -> np.ndarray:
    """Smallest admissible gain of Lemma 1: δ e^(λ / (2e)), for a disturbance bound δ."""
    return np.asarray(delta, dtype=float) * np.exp(np.asarray(lam, dtype=float) / (2.0 * math.e))


def gain_for_bound(
    delta: np.ndarray | float, lam: np.ndarray | float, margin: float = 1.2
) -> np.ndarray:
    """A gain satisfying Lemma 1 with a safety factor: margin · δ e^(λ/(2e))."""
    return margin * gain_threshold(delta, lam)
