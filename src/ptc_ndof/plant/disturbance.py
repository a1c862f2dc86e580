"""The user's own disturbance: a callable f(t, q, v) -> generalised force (nv,), N·m.

``Scenario(disturbance=f)`` (CLI ``--disturbance FILE.py:NAME``) adds f to the true plant's
own terms (friction and sinusoid of :class:`~ptc_ndof.plant.PlantParams`; set those to zero to
use only yours), on both engines:

    M(q) q'' + C(q, v) v + G(q) = τ_applied + d(t, v) + f(t, q, v)

f sees the true state (not the measured one) in Pinocchio's layout: q (nq,) configuration,
v (nv,) rad/s (m/s for prismatic joints), as fresh copies: writing into them (``v[:] = 0``)
cannot change the plant's state. It is called at every integration stage (once a step
with Euler, four times with RK4, at t, t + dt/2, t + dt/2, t + dt). :class:`Disturbance`
checks every call: an exception, a result that is not nv real numbers (text, booleans, complex
numbers, another shape), or NaN/inf raise :class:`~ptc_ndof.errors.DisturbanceError` naming
the time, in one short line (a huge returned value is quoted in a few words);
:meth:`Disturbance.check` is the same check at the initial state, run by the plant's reset so
a broken f fails before step 0.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ptc_ndof.errors import DisturbanceError
from ptc_ndof.support.validation import real_array, short

DisturbanceFn = Callable[[float, np.ndarray, np.ndarray], Any]

__all__ = ["Disturbance", "DisturbanceFn", "describe"]


def describe(fn: Any) -> str | None:
    """A JSON-able label of a disturbance callable (its qualified name), None for none."""
    if fn is None:
        return None
    if isinstance(fn, Disturbance):
        fn = fn.fn
    module = getattr(fn, "__module__", None)
    name = getattr(fn, "__qualname__", None) or type(fn).__name__
    return f"{module}.{name}" if module and not module.startswith("_ptc_ndof_") else name


class Disturbance:
    """f(t, q, v) checked at every call (module docstring).

    Args:
        fn: The callable f(t, q, v) -> (nv,) N·m.
        nv: Number of joint velocities of the true arm.

    Raises:
        DisturbanceError: ``fn`` is not callable.
    """

    def __init__(self, fn: DisturbanceFn, nv: int) -> None:
        if not callable(fn):
            raise DisturbanceError(
                f"disturbance must be a callable f(t, q, v) -> (nv,) generalised force in N·m, "
                f"got {fn!r}"
            )
        self.fn, self.nv = fn, int(nv)
        self.name = short(describe(fn), 120).strip("'")

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """f(t, q, v) as a fresh (nv,) float array (f gets copies of q and v)."""
        name = self.name
        try:
            out = self.fn(t, np.array(q, dtype=float), np.array(v, dtype=float))
        except Exception as exc:
            raise DisturbanceError(
                f"the disturbance {name} raised at t = {t:.6g} s: "
                f"{type(exc).__name__}: {short(exc, 300)}"
            ) from exc
        arr = real_array(out)
        if isinstance(arr, str):
            raise DisturbanceError(
                f"the disturbance {name} returned {short(out)} at t = {t:.6g} s: {arr}; it "
                f"must return {self.nv} real numbers (N·m, one per joint velocity)"
            )
        if arr.shape != (self.nv,):
            raise DisturbanceError(
                f"the disturbance {name} returned shape {arr.shape} at "
                f"t = {t:.6g} s; expected ({self.nv},): one generalised force (N·m) per joint"
            )
        if not np.isfinite(arr).all():
            raise DisturbanceError(
                f"the disturbance {name} returned NaN/inf at t = {t:.6g} s: {short(arr.tolist())}"
            )
        return arr

    def check(self, t: float, q: np.ndarray, v: np.ndarray) -> None:
        """One checked call at (t, q, v) (the plant's reset: before the first step)."""
        self(t, np.array(q, dtype=float), np.array(v, dtype=float))
