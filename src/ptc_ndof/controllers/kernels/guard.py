"""The step guard: the checks of ``Controller.step`` compiled into the law's own kernel call.

A guarded control kernel (``ptc_control_checked``, ...) starts with :func:`guard_begin`: it
checks the lengths of the five arrays, that every entry is finite and within ±``LIMIT``, and
that t follows the last accepted t by dt (the rule of
:func:`ptc_ndof.controllers.contract.check_time`, bit for bit), then backs up the law's mutable
words and only then lets the law run. The after-kernel ends with :func:`guard_end`: the torque
and the law's state must be finite, and only then does t become the last accepted t. Types
are checked by numba itself: the guarded kernels have one signature (:func:`one_signature`:
float64 t, writable C-contiguous float64 1-D arrays), so anything else raises TypeError before
any work, and
the Python slow path (:mod:`ptc_ndof.controllers.guarded`) converts or refuses it with the
contract's messages. The guard's slots are :class:`~ptc_ndof.controllers.kernels.layout.Guard`,
at the end of the workspace.

From the checks to the end of the step the guard holds a claim on the workspace (BUSY): a
checked step of another thread meanwhile is refused with Status.BUSY, and waits for the claim
in Python (:func:`ptc_ndof.controllers.guarded.slow_path`). That is the controller's lock,
at no cost when there is one thread.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.layout import GUARD_LEN, U_LIMIT, Guard, Status
from ptc_ndof.numerics.fastmath import U


def one_signature(kernel: Any, n_arrays: int) -> Any:
    """``kernel`` compiled (or loaded from the cache) for a float64 t then ``n_arrays``
    writable C-contiguous float64 1-D arrays, and for nothing else: a call with other types
    raises TypeError before any work (numba would otherwise compile a variant for them).

    The guarded kernels are compiled here, when a controller's checked step is first built
    (a run that never calls ``step`` never compiles them).
    """
    from numba import types

    signature = (types.float64,) + (types.Array(types.float64, 1, "C"),) * n_arrays
    if signature not in kernel.overloads:
        kernel.compile(signature)
    kernel.disable_compile()
    return kernel


_TINY = 5e-324  # math.ulp(0.0), the smallest subnormal
_OK, _SHAPE, _VALUE, _TIME, _RESULT, _BUSY = (
    int(s) for s in (Status.OK, Status.SHAPE, Status.VALUE, Status.TIME, Status.RESULT, Status.BUSY)
)


@njit(cache=True)
def _ulp(x: float) -> float:
    """math.ulp(x) for a finite x ≥ 0."""
    if x == 0.0:
        return _TINY
    e = math.frexp(x)[1]
    u = math.ldexp(1.0, e - 53)
    return u if u > _TINY else _TINY


@njit(cache=True, inline="always")
def guard_begin(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    g: int,
) -> int:
    """Claim the workspace, check the inputs against the guard at fw[g:], back up the law's
    words; a Status (the claim is kept only with Status.OK).

    The claim is atomic: a numba kernel holds the GIL, so no other thread runs between the
    test of BUSY and its setting. Inlined into each guarded kernel (numba's IR inlining): a
    call of a compiled function with seven arrays costs ≈ 0.1 µs of reference counting."""
    gs = fw[g:]  # the guard's slots: constant indices, no negative-index test per access
    if gs[Guard.BUSY] != 0.0:
        return _BUSY
    nq, nv = int(gs[Guard.NQ]), int(gs[Guard.NV])
    if not (
        (q.shape[0] == nq)
        & (q_ref.shape[0] == nq)
        & (v.shape[0] == nv)
        & (v_ref.shape[0] == nv)
        & (a_ref.shape[0] == nv)
    ):
        return _SHAPE
    if not _within(q, v, q_ref, v_ref, a_ref, gs[Guard.LIMIT]):
        return _VALUE
    if not math.isfinite(t):
        return _TIME
    if gs[Guard.STARTED] != 0.0:
        dt = gs[Guard.DT]
        expected = gs[Guard.T_LAST] + dt
        off = abs(t - expected)
        tol = 1e-9 * dt
        # contract.check_time's rule; the ulp term only matters (and is computed) near tol
        if off > tol and off > tol + 8.0 * _ulp(max(abs(t), abs(expected))):
            return _TIME
    _back_up(fw, gs)
    gs[Guard.T_PREV] = gs[Guard.T_LAST]
    gs[Guard.STARTED_PREV] = gs[Guard.STARTED]
    gs[Guard.T_NEXT] = t
    gs[Guard.BUSY] = 1.0
    return _OK


@njit(cache=True, inline="always")
def _within(
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    limit: float,
) -> bool:
    """Every |entry| ≤ limit (False for NaN and ±inf too)."""
    ok = True
    for i in range(U(0), U(v.shape[0])):
        ok &= (abs(v[i]) <= limit) & (abs(v_ref[i]) <= limit) & (abs(a_ref[i]) <= limit)
    for i in range(U(0), U(q.shape[0])):
        ok &= (abs(q[i]) <= limit) & (abs(q_ref[i]) <= limit)
    return ok


@njit(cache=True, inline="always")
def _back_up(fw: np.ndarray, gs: np.ndarray) -> None:
    """Copy fw[A_LO:A_HI] and fw[LO:HI] to BACKUP (``gs``: the guard's slots; unsigned
    indices: a vectorised copy, ≈ 8× faster than with numba's signed ones)."""
    a_lo, a_hi = U(gs[Guard.A_LO]), U(gs[Guard.A_HI])
    lo, hi = U(gs[Guard.LO]), U(gs[Guard.HI])
    b = U(gs[Guard.BACKUP])
    for i in range(U(0), a_hi - a_lo):
        fw[b + i] = fw[a_lo + i]
    b += a_hi - a_lo
    for i in range(U(0), hi - lo):
        fw[b + i] = fw[lo + i]


@njit(cache=True, inline="always")
def guard_commit(fw: np.ndarray, g: int) -> int:
    """Accept the step if the law's state fw[LO:HI] is finite: t becomes the last t; a
    Status. The claim is kept (the caller releases it once it is done with fw)."""
    gs = fw[g:]
    if not _span_finite(fw, U(gs[Guard.LO]), U(gs[Guard.HI])):
        return _RESULT
    gs[Guard.T_LAST] = gs[Guard.T_NEXT]
    gs[Guard.STARTED] = 1.0
    return _OK


@njit(cache=True, inline="always")
def guard_finish(fw: np.ndarray, g: int) -> int:
    """:func:`guard_commit`, then release the claim if the step is accepted; a Status (on
    RESULT the caller rolls back, :func:`rollback`)."""
    status = guard_commit(fw, g)
    if status == _OK:
        fw[g + Guard.BUSY] = 0.0
    return status


@njit(cache=True, inline="always")
def guard_end(tau: np.ndarray, fw: np.ndarray, g: int) -> int:
    """The end of a guarded step in an after-kernel: τ must be finite too, then
    :func:`guard_finish`; a Status."""
    if not tau_finite(tau):
        return _RESULT
    return guard_finish(fw, g)


@njit(cache=True, inline="always")
def guard_commit_u(fw: np.ndarray, g: int, o_u: int, n: int) -> int:
    """:func:`guard_commit` for a law without an after-kernel: u (fw[o_u : o_u + n]) must be
    finite and within ±U_LIMIT too, which keeps the torque ``pin.rnea`` makes of it finite."""
    ok = True
    for i in range(U(o_u), U(o_u + n)):
        ok &= abs(fw[i]) <= U_LIMIT
    if not ok:
        return _RESULT
    return guard_commit(fw, g)


_EXPONENT = np.int64(0x7FF0000000000000)  # the exponent bits: all ones for NaN and ±inf


@njit(cache=True, inline="always")
def _span_finite(x: np.ndarray, lo: int, hi: int) -> bool:
    """Every x[lo:hi] is finite, from the bits: the largest exponent field among them is
    below all ones. An integer max, which LLVM vectorises without fast-math flags (so it can
    be inlined into any kernel, unlike a floating-point reduction)."""
    bits = x.view(np.int64)
    top = np.int64(0)
    for i in range(lo, hi):
        top = max(top, bits[i] & _EXPONENT)
    return top != _EXPONENT


@njit(cache=True, inline="always")
def tau_finite(tau: np.ndarray) -> bool:
    """Every entry of τ is finite (checked before an after-kernel feeds τ to the state)."""
    return _span_finite(tau, U(0), U(tau.shape[0]))


# --- Python side: set up, roll back, reset -----------------------------------------------------


def init_guard(
    fw: np.ndarray,
    g: int,
    *,
    dt: float,
    nq: int,
    nv: int,
    state: tuple[int, int],
    header: tuple[int, int] = (0, 0),
) -> None:
    """Write the guard's constants at fw[g:] (the workspace has ``guard_length`` slots there):
    it backs up fw[header[0]:header[1]] and fw[state[0]:state[1]]."""
    from ptc_ndof.controllers.contract import INPUT_LIMIT

    values = {
        Guard.DT: dt,
        Guard.LIMIT: INPUT_LIMIT,
        Guard.NQ: nq,
        Guard.NV: nv,
        Guard.A_LO: header[0],
        Guard.A_HI: header[1],
        Guard.LO: state[0],
        Guard.HI: state[1],
        Guard.BACKUP: g + GUARD_LEN,
    }
    for slot, value in values.items():
        fw[g + slot] = value
    reset_guard(fw, g)


def reset_guard(fw: np.ndarray, g: int) -> None:
    """A fresh run: any first t, no step in progress."""
    for slot in (Guard.T_LAST, Guard.STARTED, Guard.T_NEXT, Guard.BUSY, Guard.T_PREV):
        fw[g + slot] = 0.0
    fw[g + Guard.STARTED_PREV] = 0.0


def rollback(fw: np.ndarray, g: int) -> None:
    """Undo the step in progress, if any: the law's words from the backup, the last t as it
    was, the claim released."""
    if fw[g + Guard.BUSY] == 0.0:
        return
    load_words(fw, g, _backup(fw, g))
    fw[g + Guard.T_LAST] = fw[g + Guard.T_PREV]
    fw[g + Guard.STARTED] = fw[g + Guard.STARTED_PREV]
    fw[g + Guard.BUSY] = 0.0


def _ranges(fw: np.ndarray, g: int) -> tuple[slice, slice]:
    a_lo, a_hi, lo, hi = (int(fw[g + s]) for s in (Guard.A_LO, Guard.A_HI, Guard.LO, Guard.HI))
    return slice(a_lo, a_hi), slice(lo, hi)


def _backup(fw: np.ndarray, g: int) -> tuple[np.ndarray, np.ndarray]:
    header, state = _ranges(fw, g)
    b = int(fw[g + Guard.BACKUP])
    n_header = header.stop - header.start
    return fw[b : b + n_header], fw[b + n_header : b + n_header + state.stop - state.start]


def save_words(fw: np.ndarray, g: int) -> tuple[np.ndarray, np.ndarray]:
    """Copies of the law's mutable words (the generic checked step's snapshot)."""
    header, state = _ranges(fw, g)
    return fw[header].copy(), fw[state].copy()


def load_words(fw: np.ndarray, g: int, saved: tuple[np.ndarray, np.ndarray]) -> None:
    """Put back what :func:`save_words` copied."""
    header, state = _ranges(fw, g)
    fw[header] = saved[0]
    fw[state] = saved[1]


def words_finite(fw: np.ndarray, g: int) -> bool:
    """The law's state and diagnostics fw[LO:HI] are finite."""
    return bool(np.isfinite(fw[_ranges(fw, g)[1]]).all())


def last_time(fw: np.ndarray, g: int) -> float | None:
    """t of the last accepted checked step (None: a fresh run)."""
    return float(fw[g + Guard.T_LAST]) if fw[g + Guard.STARTED] != 0.0 else None
