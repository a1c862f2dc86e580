"""Small compiled helpers shared by the kernels (numba, ``cache=True``).

Differences from the numpy reference: sums are plain loops in joint/weight order, not numpy's
pairwise order, and exp is :func:`exp_nonpositive` (within 1 ulp of numpy's and libm's exp);
both change only the last bits. ``tests/test_kernels.py`` bounds the effect on the torque at
1e-12 of its peak.

Two speed devices are kept because they pay, and live only here:

- hot loops index with unsigned integers (``U``): numba tests a signed index for negative
  wraparound on every access, which costs a large part of a step and blocks vectorisation;
- :func:`exp_nonpositive`, a branch-free exp that LLVM vectorises (2^k is built from its
  IEEE-754 exponent bits with a register bit-cast, :func:`_bits_to_float`). With libm's
  ``math.exp`` instead, the control step was 13 % (Panda) and 17 % (chain:16) slower in
  ``ptc-ndof bench`` (a loop of ≈ 10 ns calls, slower still where results underflow).
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

U = np.uint64
"""Unsigned index type for hot loops (no negative-wraparound test)."""


@njit(cache=True)
def clip_unit(x: float) -> float:
    """sat(x) = clip(x, -1, 1)."""
    return min(max(x, -1.0), 1.0)


@njit(cache=True)
def sign(x: float) -> float:
    """sign(x) with sign(0) = 0 (numpy's convention)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 * x  # 0 for ±0, NaN for NaN


@njit(cache=True, inline="always")
def project(fw: np.ndarray, lo: int, m: int, bound: float, norm: float) -> None:
    """Norm projection in place: w ← w · W̄ / ‖w‖ for w = fw[lo : lo + m] when its norm
    ``norm`` exceeds the bound W̄."""
    if norm > bound:
        scale = bound / norm
        for c in range(lo, lo + m):
            fw[U(c)] = fw[U(c)] * scale


@intrinsic
def _bits_to_float(typingctx: object, bits: types.Type) -> tuple | None:
    """The float64 whose IEEE-754 bit pattern is the int64 ``bits`` (a register bit-cast)."""
    if not isinstance(bits, types.Integer):
        return None

    def codegen(context: object, builder: object, signature: object, args: tuple) -> object:
        return builder.bitcast(args[0], ir.DoubleType())  # type: ignore[attr-defined]

    return types.float64(types.int64), codegen


_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # fdlibm's split of ln 2: k · _LN2_HI is exact
_LN2_LO = 1.90821492927058770002e-10
_EXP_MIN = -708.3964185322641  # exp(_EXP_MIN) = 2.2250738585072014e-308, the smallest normal
_INV_FACT = tuple(1.0 / math.factorial(k) for k in range(14))


@njit(cache=True, error_model="numpy")
def exp_nonpositive(fw: np.ndarray, lo: int, m: int) -> None:
    """In place: fw[lo : lo + m] ← exp(fw[lo : lo + m]) for arguments x ≤ 0.

    x = k ln2 + r (Cody-Waite, |r| ≤ ln2 / 2), exp(r) by its degree-13 Taylor polynomial
    (truncation < 1e-17), times 2^k built from its IEEE exponent bits. Branch-free, so the
    loop vectorises (≈ 3 ns a value against ≈ 10 ns for a libm call), within 1 ulp of numpy's
    and of libm's exp (which are themselves 1 ulp apart). Below the smallest normal result
    (x < -708.396) it returns 0 instead of a subnormal (< 2.3e-308); NaN stays NaN.
    """
    c = _INV_FACT
    for j in range(m):
        i = U(lo + j)
        x = fw[i]
        xc = _EXP_MIN if x < _EXP_MIN else x
        k = np.floor(xc * _LOG2E + 0.5)
        r = (xc - k * _LN2_HI) - k * _LN2_LO
        p = c[13]
        p = p * r + c[12]
        p = p * r + c[11]
        p = p * r + c[10]
        p = p * r + c[9]
        p = p * r + c[8]
        p = p * r + c[7]
        p = p * r + c[6]
        p = p * r + c[5]
        p = p * r + c[4]
        p = p * r + c[3]
        p = p * r + c[2]
        p = p * r + c[1]
        p = p * r + c[0]
        scale: float = _bits_to_float((np.int64(k) + 1023) << 52)  # type: ignore[call-arg]
        fw[i] = 0.0 if x < _EXP_MIN else p * scale
