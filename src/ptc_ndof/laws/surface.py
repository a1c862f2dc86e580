"""Predefined-time delayed sliding surface (paper Lemma 2 and Eqs. (11)-(13)).

Time is split at h = Tc / 3 into reaching [0, h], exponential decay [h, 2h] and forced
convergence [2h, 3h]. The bump

    g(t) = (t - h)(2h - t),   R(t) = exp(-Mb / g(t)) on (h, 2h), 0 elsewhere,

gives the gain K(t) = R(t) e^(-a h) W e^(2 a t) with W = 1 / int_h^2h R(θ) e^(2 a θ) dθ, and its
delayed copy K0(t) = K(t - h) is active on (2h, 3h) only. Per joint (vectorised over n):

    s    = e2 + a e1 + K0(t) e1(t - h)
    u_eq = a_ref + a e2 + K0(t) e2(t - h) + K0'(t) e1(t - h)

On s = 0 the error obeys e1' = -a e1 - K0(t) e1(t - h), whose exact solution is e1(3h) = 0.

Delayed samples come from a ring buffer. When h / dt is not an integer the buffer is read with
linear interpolation between the two samples around t - h (exact when h / dt is an integer).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ptc_ndof.errors import ParameterError
from ptc_ndof.support.limits import require_memory

_QUAD_NODES = 200  # Gauss-Legendre nodes for W: rel. error < 1e-9 up to Tc = 30 s (a = 1.5)


@dataclass(frozen=True)
class DelayGain:
    """The bump-shaped delayed gain K0(t) of Lemma 2.

    Attributes:
        Tc: s, predefined convergence time (h = Tc / 3).
        a: 1/s, exponential rate of the surface (a > 0).
        Mb: -, bump sharpness constant M of R_h (the paper says M > 1; 1 works best).
    """

    Tc: float
    a: float
    Mb: float = 1.0

    def __post_init__(self) -> None:
        for name, value in (("Tc", self.Tc), ("a", self.a), ("Mb", self.Mb)):
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(f"{name} must be finite and > 0, got {value!r}")
        object.__setattr__(self, "_log_W", _log_w(self.h, self.a, self.Mb))

    @property
    def h(self) -> float:
        """s, the artificial delay h = Tc / 3."""
        return self.Tc / 3.0

    @property
    def log_W(self) -> float:
        """log W, W = 1 / int_h^2h R(θ) e^(2 a θ) dθ (Gauss-Legendre, independent of dt)."""
        return self._log_W  # type: ignore[attr-defined]

    def log_K(self, t: np.ndarray | float) -> np.ndarray:
        """log K(t) on (h, 2h); -inf elsewhere (computed in log space: e^(2at) can overflow)."""
        t = np.asarray(t, dtype=float)
        h, a = self.h, self.a
        g = (t - h) * (2.0 * h - t)
        inside = g > 0
        safe_g = np.where(inside, g, 1.0)
        out = -self.Mb / safe_g - a * h + self.log_W + 2.0 * a * t
        return np.where(inside, out, -np.inf)

    def K(self, t: np.ndarray | float) -> np.ndarray:
        """K(t) = R(t) e^(-a h) W e^(2 a t)."""
        return np.exp(self.log_K(t))

    def K_dot(self, t: np.ndarray | float) -> np.ndarray:
        """dK/dt = (R' + 2 a R) e^(-a h) W e^(2 a t), with R' = R Mb (3h - 2t) / g^2."""
        t = np.asarray(t, dtype=float)
        h = self.h
        g = (t - h) * (2.0 * h - t)
        safe_g = np.where(g > 0, g, 1.0)
        return self.K(t) * (self.Mb * (3.0 * h - 2.0 * t) / safe_g**2 + 2.0 * self.a)

    def K0(self, t: np.ndarray | float) -> np.ndarray:
        """Delayed gain K0(t) = K(t - h), nonzero on (2h, 3h)."""
        return self.K(np.asarray(t, dtype=float) - self.h)

    def K0_dot(self, t: np.ndarray | float) -> np.ndarray:
        """dK0/dt = K'(t - h)."""
        return self.K_dot(np.asarray(t, dtype=float) - self.h)

    def K0_and_dot(self, t: float) -> tuple[float, float]:
        """(K0(t), K0'(t)) as Python floats, for the control step."""
        return float(self.K0(t)), float(self.K0_dot(t))


@functools.lru_cache(maxsize=1)
def _gauss_legendre() -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights on [-1, 1] (an eigenvalue problem: compute them once)."""
    return np.polynomial.legendre.leggauss(_QUAD_NODES)


def _log_w(h: float, a: float, Mb: float) -> float:
    x, w = _gauss_legendre()
    with np.errstate(over="ignore", invalid="ignore", under="ignore", divide="ignore"):
        theta = 1.5 * h + 0.5 * h * x  # map [-1, 1] -> [h, 2h]
        g = (theta - h) * (2.0 * h - theta)
        shift = 4.0 * a * h  # factor e^(2a·2h) out of the integrand to avoid overflow
        integrand = np.exp(-Mb / g + 2.0 * a * theta - shift)
        integral = 0.5 * h * float(np.dot(w, integrand))
    if not (math.isfinite(integral) and integral > 0 and math.isfinite(shift)):
        # a short h makes the bump e^(-Mb/g) vanish; a long one (a h >> 1) leaves the bump
        # narrower than the quadrature nodes near 2h: the fix goes the other way.
        fix = (
            "use a smaller Mb or a larger Tc"
            if a * h < 1.0
            else "use a smaller Tc (or a smaller a)"
        )
        raise ParameterError(
            f"the bump integral underflowed (Tc = {3 * h:g}, a = {a}, Mb = {Mb}); {fix}"
        )
    return -(math.log(integral) + shift)


class DelayBuffer:
    """Ring buffer of past (n,) samples that returns x(t - h) at the current step.

    ``push(x)`` stores the sample of the current step k; ``delayed()`` (called before
    ``push`` at step k) returns x at time k·dt - h, linearly interpolated between
    samples k - L and k - L - 1 where h / dt = L + f, f in [0, 1). Samples before t = 0 are 0.
    """

    def __init__(self, n: int, h: float, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt must be finite and > 0, got {dt!r}")
        if dt >= h:
            raise ParameterError(
                f"dt = {dt} s must be smaller than the delay h = Tc/3 = {h:.6g} s; "
                "use a smaller dt or a larger Tc"
            )
        ratio = h / dt
        require_memory(
            16.0 * max(n, 1) * (ratio + 2.0),
            f"controller would need {{size}} of delay buffers (h / dt = {ratio:.3g} "
            "samples of e1 and e2)",
            "use a smaller Tc or a larger dt",
        )
        self.lag = math.floor(ratio + 1e-9)
        frac = ratio - self.lag
        self.frac = 0.0 if abs(frac) < 1e-9 else frac
        self.size = self.lag + 2
        self.buf = np.zeros((self.size, n))
        self.k = 0

    def reset(self) -> None:
        """Forget the history (fresh run)."""
        self.buf[:] = 0.0
        self.k = 0

    def delayed(self) -> np.ndarray:
        """x(t_k - h): a new array (the reference path allocates; the fast path does not)."""
        k, lag = self.k, self.lag
        a = self.buf[(k - lag) % self.size] if k >= lag else np.zeros(self.buf.shape[1])
        if self.frac == 0.0:
            return a.copy()
        b = self.buf[(k - lag - 1) % self.size] if k >= lag + 1 else np.zeros(self.buf.shape[1])
        return (1.0 - self.frac) * a + self.frac * b

    def push(self, x: np.ndarray) -> None:
        """Store the current step's sample and advance one step."""
        self.buf[self.k % self.size] = x
        self.k += 1


def sliding_surface(
    e1: np.ndarray, e2: np.ndarray, e1_delayed: np.ndarray, a: np.ndarray | float, K0: float
) -> np.ndarray:
    """s = e2 + a e1 + K0(t) e1(t - h)   (paper Eq. (11), signs restored)."""
    return e2 + a * e1 + K0 * e1_delayed


def equivalent_control(
    a_ref: np.ndarray,
    e2: np.ndarray,
    e1_delayed: np.ndarray,
    e2_delayed: np.ndarray,
    a: np.ndarray | float,
    K0: float,
    K0_dot: float,
) -> np.ndarray:
    """u_eq = a_ref + a e2 + K0(t) e2(t - h) + K0'(t) e1(t - h)   (paper Eq. (14))."""
    return a_ref + a * e2 + K0 * e2_delayed + K0_dot * e1_delayed
