"""Robust reaching law of Lemma 1 (fixed-time, nonlinear saturation) and its gain condition.

    u_rob = k |s|^(λ s² / (1 + μ s²)) sat(s / ϵ),   sat(x) = clip(x, -1, 1)   (elementwise)

Lemma 1 (x' = -k sig(x)^(λx²/(1+μx²)) + d, |d| ≤ δ) needs χ = λ / (1 + μ) > 1 and
k > δ e^(λ / (2e)).
"""

from __future__ import annotations

import math

import numpy as np


def reaching_law(
    s: np.ndarray, k: np.ndarray | float, lam: np.ndarray | float, mu: np.ndarray | float,
    eps: np.ndarray | float,
) -> np.ndarray:
    """u_rob = k |s|^(λ s²/(1+μ s²)) sat(s/ϵ), elementwise over joints."""
    s2 = s * s
    exponent = lam * s2 / (1.0 + mu * s2)
    return k * np.abs(s) ** exponent * np.clip(s / eps, -1.0, 1.0)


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
