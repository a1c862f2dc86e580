"""The contract of ``Controller.step(t, q, v, q_ref, v_ref, a_ref)`` and its checks.

A controller is called once per control period, in the user's own loop or in
:func:`ptc_ndof.simulation.loop.simulate`:

- ``t``: s, a real number; the first call after construction or ``reset()`` may be at any t
  (K0(t) and the predefined time Tc count from t = 0, so start at 0 for the paper's
  guarantees), every later call at the previous t + ``params.dt`` (within 1e-9 dt plus
  round-off of t; the delay buffers hold one sample per dt).
- ``q``, ``q_ref``: (nq,) numpy float arrays, the configuration in Pinocchio's layout
  (= joint angles, rad / m, for revolute and prismatic arms; (cos θ, sin θ) pairs for
  continuous joints, see :meth:`ptc_ndof.Robot.angles_to_q`).
- ``v``, ``v_ref``: (nv,) rad/s; ``a_ref``: (nv,) rad/s².
- every array entry finite and within ±:data:`INPUT_LIMIT` (1e9: no joint state, reference
  or acceleration comes near it, and it keeps the products the laws form, squared velocities
  in the dynamics and squared torques in the Critic, far from overflow);
- returns τ (nv,) N·m, a fresh array, finite.

:func:`check_inputs` enforces it before the law runs, so a bad call raises
:class:`~ptc_ndof.errors.ControllerInputError` and leaves the controller's state (delay
buffers, weights, integrals, the expected next t) as it was: the next good call gives the
torque a controller that never saw the bad one would give. Integer and float32 arrays are
converted; lists, strings, 2-D arrays, wrong lengths, NaN/inf, magnitudes above the limit
and a t off the grid are errors. If the law itself still overflows (a torque or a state
entry comes out NaN or inf, e.g. an exponential reaching law far from its surface), its state
is restored to what it was before the call and the call raises the same error
(:func:`result_error`).

The checks run compiled, fused with the law's own kernel for the compiled controllers
(:mod:`ptc_ndof.controllers.guarded`); the functions here are the reference and give every
message.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ptc_ndof.errors import ControllerInputError

ARGUMENTS = ("q", "v", "q_ref", "v_ref", "a_ref")
"""The array arguments of ``step``, in order."""

INPUT_LIMIT = 1e9
"""Largest |entry| of q, v, q_ref, v_ref, a_ref that ``Controller.step`` accepts."""

_FIX = "pass np.asarray({name}, dtype=float) of shape ({size},)"


def check_time(t: Any, last: float | None, dt: float) -> float:
    """``t`` as a float, if it is the next sample time after ``last`` (any t when None).

    Raises:
        ControllerInputError: t is not a finite real number or not ``last + dt``.
    """
    if isinstance(t, bool) or not isinstance(t, (int, float, np.integer, np.floating)):
        raise ControllerInputError(f"t must be a real number (s), got {type(t).__name__} {t!r:.60}")
    t = float(t)
    if not math.isfinite(t):
        raise ControllerInputError(f"t must be finite, got {t}")
    if last is not None:
        expected = last + dt
        if abs(t - expected) > 1e-9 * dt + 8.0 * math.ulp(max(abs(t), abs(expected))):
            raise ControllerInputError(
                f"t = {t!r} s does not follow the previous step t = {last!r} s by the "
                f"controller's dt = {dt!r} s (expected {expected!r}); call step once per "
                "control period, or reset() to start a new run"
            )
    return t


def check_inputs(sizes: tuple[int, ...], arrays: tuple[Any, ...]) -> tuple[np.ndarray, ...]:
    """The five arrays as C-contiguous float64, checked against ``sizes`` (nq, nv, nq, nv, nv).

    Raises:
        ControllerInputError: an argument is not a numpy array, has the wrong shape or a
            non-numeric dtype, or holds NaN/inf (naming the argument and the entry).
    """
    out = []
    for name, x, size in zip(ARGUMENTS, arrays, sizes, strict=True):
        if type(x) is not np.ndarray:
            raise ControllerInputError(
                f"{name} must be a numpy array, got {type(x).__name__} {x!r:.60}; "
                + _FIX.format(name=name, size=size)
            )
        if x.shape != (size,):
            raise ControllerInputError(
                f"{name} has shape {x.shape}; expected ({size},): one value per "
                f"{'configuration entry' if name.startswith('q') else 'joint velocity'}"
                + ("" if x.ndim == 1 else f"; {_FIX.format(name=name, size=size)}")
            )
        if x.dtype is not _F64 or not x.flags.c_contiguous:
            if x.dtype.kind not in "iuf":
                raise ControllerInputError(
                    f"{name} has dtype {x.dtype}; " + _FIX.format(name=name, size=size)
                )
            x = np.ascontiguousarray(x, dtype=np.float64)
        out.append(x)
    if not _finite()(*out):  # one compiled pass over the five; the culprit only on failure
        for name, x in zip(ARGUMENTS, out, strict=True):
            if not np.isfinite(x).all():
                bad = int(np.flatnonzero(~np.isfinite(x))[0])
                raise ControllerInputError(
                    f"{name}[{bad}] is {x[bad]} at this step; the controller's state is "
                    "unchanged (filter the measurement, or skip the sample)"
                )
        for name, x in zip(ARGUMENTS, out, strict=True):
            if np.abs(x).max() > INPUT_LIMIT:
                bad = int(np.argmax(np.abs(x)))
                raise ControllerInputError(
                    f"{name}[{bad}] = {x[bad]:.6g} is beyond ±{INPUT_LIMIT:.0e}, far from any "
                    "robot's state; the controller's state is unchanged (check the units, or "
                    "filter the measurement)"
                )
    return tuple(out)


def result_error(arrays: tuple[np.ndarray, ...]) -> ControllerInputError:
    """The error of a step whose law produced a NaN/inf torque or state from finite inputs
    (its state was restored), naming the largest input entry."""
    name, x = max(zip(ARGUMENTS, arrays, strict=True), key=lambda a: float(np.abs(a[1]).max()))
    i = int(np.argmax(np.abs(x)))
    return ControllerInputError(
        f"the control law overflows at these inputs (its torque or state came out NaN or "
        f"inf; the largest input is {name}[{i}] = {x[i]:.6g}); the controller's state is "
        "unchanged (filter the measurement, or lower the gains)"
    )


_F64 = np.dtype(np.float64)
_KERNEL: list[Any] = []
_RESULT_KERNEL: list[Any] = []


def _all_finite(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray, e: np.ndarray) -> bool:
    """True when every entry of the five arrays is finite and within ±INPUT_LIMIT (the
    comparison is False for NaN and ±inf)."""
    ok = True
    for x in (a, b, c, d, e):
        for i in range(x.size):
            ok &= abs(x[i]) <= INPUT_LIMIT
    return ok


def _finite() -> Any:
    """:func:`_all_finite` compiled on first use (numba is imported only then): ≈ 0.3 µs for
    five short arrays, against ≈ 1 µs per array for ``np.isfinite(x).all()``."""
    if not _KERNEL:
        from numba import njit

        _KERNEL.append(njit(cache=True, nogil=True)(_all_finite))
    return _KERNEL[0]


def _step_result_finite(tau: np.ndarray, diagnostics: np.ndarray, J: float) -> bool:
    """τ (n,), the (rows, n) diagnostics and Ĵ are all finite (x · 0 is NaN for NaN and inf)."""
    total = J * 0.0
    for i in range(tau.shape[0]):
        total += tau[i] * 0.0
    for r in range(diagnostics.shape[0]):
        for i in range(diagnostics.shape[1]):
            total += diagnostics[r, i] * 0.0
    return total == 0.0


def result_finite(tau: Any, diagnostics: Any, J: float) -> bool:
    """:func:`_step_result_finite` compiled on first use (float arrays; others: numpy)."""
    if not (
        isinstance(tau, np.ndarray)
        and tau.dtype == _F64
        and tau.ndim == 1
        and isinstance(diagnostics, np.ndarray)
        and diagnostics.dtype == _F64
        and diagnostics.ndim == 2
    ):
        return bool(np.isfinite(tau).all() and np.isfinite(diagnostics).all() and np.isfinite(J))
    if not _RESULT_KERNEL:
        from numba import njit

        _RESULT_KERNEL.append(njit(cache=True, nogil=True)(_step_result_finite))
    return bool(_RESULT_KERNEL[0](tau, diagnostics, float(J)))
