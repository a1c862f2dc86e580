"""Compiled fast path (numba, ``cache=True``): the per-joint arithmetic of one control step.

The plain-numpy controllers (:mod:`ptc_ndof.controllers`) are the reference; the kernels here
repeat their equations in compiled loops over the joints, writing into one pre-allocated
workspace, so that a control step costs

    ptc_control  →  one ``pin.rnea`` call  →  ptc_critic   (PTC-RLC, Baseline)
    ntsmc_control  →  one ``pin.rnea`` call               (NTSMC)

and allocates nothing but the torque ``pin.rnea`` returns. The order of floating-point
operations is the reference's, sums included (numpy's pairwise summation, :func:`pairwise_sum`,
:func:`_actor_update`), with two exceptions that round differently in the last bit: exp and
pow (numpy's SIMD routines, libm's ``pow`` and this module's vectorised
:func:`exp_nonpositive` are each within 1 ulp of one another), and the Actor's Gaussian on the
grid (g_j, g_k), computed as exp(-d0²/2ω²)·exp(-d1²/2ω²) (2·nodes exponentials a joint
instead of nodes²) rather than exp(-(d0² + d1²)/2ω²). With the default widths and centres the
Critic's φ(e1) is exactly the Actor's e1-axis row (same formula, same inputs), computed once.
``tests/test_kernels.py`` bounds the resulting torque difference (measured ~1e-14 of the peak
torque).

Workspace. Each compiled controller owns one float64 array ``fw``; its first words are an
int64 header (``iw = fw[:I_LEN].view(np.int64)``: sizes, flags, the step counter, section
offsets), then scalar constants, then the sections of :func:`ptc_layout` (gains, RBF centres,
delay ring buffer, weights, diagnostics, scratch). The Python side exposes named views of it
(:class:`PTCWorkspace`, :class:`NTSMCWorkspace`). One array instead of a dozen keeps numba's
per-call argument handling (≈ 0.1 µs an array) small; kernels index it flat with unsigned
integers (see ``U``).

Also here: the true plant's disturbance and its semi-implicit Euler update
(:func:`plant_forces`, :func:`euler_update`), used by :class:`ptc_ndof.plant.Plant` when no
sensor/actuator option is active.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

# ---------------------------------------------------------------------------------------------
# PTC-RLC / Baseline workspace layout
# ---------------------------------------------------------------------------------------------

# One float64 buffer ``fw`` per controller; its first I_LEN words hold int64 values, read
# through the view ``iw = fw[:I_LEN].view(np.int64)`` (one array to pass, not two).

# Integer slots of iw; from I_OFF on, the offsets of the sections of fw (ptc_layout).
(I_N, I_NODES, I_NA, I_NC, I_SIZE, I_LAG, I_STEP, I_ACTOR, I_CRITIC, I_INPUT,
 I_E1_GIVEN, I_SHARE) = range(12)
I_OFF = 12

# Section order in fw (offsets from ptc_layout).
(O_GAINS, O_AXIS, O_CC, O_RING, O_WA, O_WC, O_TMP_J, O_TMP_A, O_TMP_B, O_EXP, O_OMEGA,
 O_CRIT, O_DIAG, O_E2, O_U, O_END) = range(16)
I_LEN = I_OFF + O_END + 1

# Scalar slots of fw, after the integer header.
(S_A, S_DT, S_H, S_WIN_LO, S_WIN_HI, S_MB, S_LOG_W, S_FRAC, S_ACTOR_DEN, S_CRITIC_W2,
 S_CRITIC_DEN, S_ETA_C, S_GAMMA_D, S_J) = range(I_LEN, I_LEN + 14)
HEADER = I_LEN + 16  # the sections start here

# Rows of the per-joint gain block (n_gains, n).
G_K, G_LAM, G_MU, G_EPS, G_ETA_A, G_WBAR, G_Q, G_R = range(8)
N_GAINS = 8

# Rows of the diagnostics block (4, n): the order Controller.diagnostics uses.
D_E1, D_S, D_LHAT, D_BELLMAN = range(4)

# Actor input maps.
INPUT_ERRORS, INPUT_STATE = 0, 1

# Hot loops index fw with unsigned integers: numba tests a signed index for negative
# wraparound on every access, which costs a third of a step and blocks vectorisation.
U = np.uint64


def ptc_layout(n: int, nodes: int, n_critic: int, size: int) -> tuple[int, ...]:
    """Offsets into fw of each section, in order (last entry: total length).

    Sections: gains (8, n) | Actor grid axis (nodes,) | Critic centres (Nc,)
    | ring (size, 2, n) | Actor weights (n, nodes²) | Critic weights (n, Nc)
    | scratch: Ĵ terms (n Nc,), two rows (max(nodes², Nc),), the step's exponentials
    (n, 2 nodes + Nc), Ω (n, Nc), [wᵀΩ; ΩᵀΩ] (2, n)
    | diagnostics (4, n) | e2 (n,) | u (n,).
    """
    n_actor = nodes * nodes
    row = max(n_actor, n_critic)
    table = n * (2 * nodes + n_critic)
    sizes = (N_GAINS * n, nodes, n_critic, size * 2 * n, n * n_actor, n * n_critic,
             n * n_critic, row, row, table, n * n_critic, 2 * n, 4 * n, n, n)
    offsets = [HEADER]
    for length in sizes:
        offsets.append(offsets[-1] + length)
    return tuple(offsets)


# ---------------------------------------------------------------------------------------------
# Shared helpers
# ---------------------------------------------------------------------------------------------


@njit(cache=True)
def _pairwise_block(a: np.ndarray, lo: int, n: int) -> float:
    """numpy's pairwise-sum leaf: in order below 8 values, else 8 interleaved accumulators
    combined as ((r0+r1)+(r2+r3))+((r4+r5)+(r6+r7)), then the remainder in order."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    stop = n - n % 8
    while i < stop:
        b = lo + i
        r0 += a[b]
        r1 += a[b + 1]
        r2 += a[b + 2]
        r3 += a[b + 3]
        r4 += a[b + 4]
        r5 += a[b + 5]
        r6 += a[b + 6]
        r7 += a[b + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def _split(n: int) -> int:
    """numpy's split point of a pairwise sum over n > 128 values (a multiple of 8)."""
    n2 = n // 2
    return n2 - n2 % 8


# numpy recurses; numba 0.68 segfaults loading a cached recursive function, so the recursion
# is unrolled into four levels: bit-equal to numpy for up to 1928 values (the Critic's Ĵ sums
# n·Nc of them), beyond that the deepest halves use the 8-lane leaf (accurate, not bit-equal).
@njit(cache=True)
def _pairwise_1(a: np.ndarray, lo: int, n: int) -> float:
    if n <= 128:
        return _pairwise_block(a, lo, n)
    n2 = _split(n)
    return _pairwise_block(a, lo, n2) + _pairwise_block(a, lo + n2, n - n2)


@njit(cache=True)
def _pairwise_2(a: np.ndarray, lo: int, n: int) -> float:
    if n <= 128:
        return _pairwise_block(a, lo, n)
    n2 = _split(n)
    return _pairwise_1(a, lo, n2) + _pairwise_1(a, lo + n2, n - n2)


@njit(cache=True)
def _pairwise_3(a: np.ndarray, lo: int, n: int) -> float:
    if n <= 128:
        return _pairwise_block(a, lo, n)
    n2 = _split(n)
    return _pairwise_2(a, lo, n2) + _pairwise_2(a, lo + n2, n - n2)


@njit(cache=True)
def pairwise_sum(a: np.ndarray, lo: int, n: int) -> float:
    """Σ a[lo : lo + n] as numpy's ``add.reduce`` computes it (pairwise summation).

    Blocks of up to 128 values are summed by :func:`_pairwise_block`; longer ranges are split
    at a multiple of 8 near the middle and the halves summed the same way.
    """
    if n <= 128:
        return _pairwise_block(a, lo, n)
    n2 = _split(n)
    return _pairwise_3(a, lo, n2) + _pairwise_3(a, lo + n2, n - n2)


@njit(cache=True)
def _clip_unit(x: float) -> float:
    """sat(x) = clip(x, -1, 1)."""
    return min(max(x, -1.0), 1.0)


@njit(cache=True)
def _sign(x: float) -> float:
    """sign(x) with sign(0) = 0 (numpy's convention)."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 * x  # 0 for ±0, NaN for NaN


@njit(cache=True, error_model="numpy", inline="always")
def _actor_term(fw: np.ndarray, wi: int, pi: int, step: float) -> tuple[float, float]:
    """One weight: w ← w - step ψ; returns (w_old ψ, w_new²) (an l̂ term, a norm² term)."""
    w_old = fw[U(wi)]
    psi = fw[U(pi)]
    w_new = w_old - step * psi
    fw[U(wi)] = w_new
    return w_old * psi, w_new * w_new


@njit(cache=True, error_model="numpy", inline="always")
def _actor_update(fw: np.ndarray, w_row: int, psi_row: int, m: int,
                  step: float) -> tuple[float, float]:
    """W ← W - step ψ over one row of m weights; returns (l̂ = W_oldᵀψ, ‖W_new‖²).

    Both sums are accumulated in registers in numpy's pairwise order (8 lanes, combined as
    ((r0+r1)+(r2+r3))+((r4+r5)+(r6+r7)), then the remainder): bit-equal to ``np.sum`` for
    m ≤ 128, and a third faster than storing the terms and calling :func:`pairwise_sum`.
    """
    stop = m - m % 8
    p0 = p1 = p2 = p3 = p4 = p5 = p6 = p7 = 0.0
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for b in range(0, stop, 8):
        x, y = _actor_term(fw, w_row + b, psi_row + b, step)
        p0 += x
        s0 += y
        x, y = _actor_term(fw, w_row + b + 1, psi_row + b + 1, step)
        p1 += x
        s1 += y
        x, y = _actor_term(fw, w_row + b + 2, psi_row + b + 2, step)
        p2 += x
        s2 += y
        x, y = _actor_term(fw, w_row + b + 3, psi_row + b + 3, step)
        p3 += x
        s3 += y
        x, y = _actor_term(fw, w_row + b + 4, psi_row + b + 4, step)
        p4 += x
        s4 += y
        x, y = _actor_term(fw, w_row + b + 5, psi_row + b + 5, step)
        p5 += x
        s5 += y
        x, y = _actor_term(fw, w_row + b + 6, psi_row + b + 6, step)
        p6 += x
        s6 += y
        x, y = _actor_term(fw, w_row + b + 7, psi_row + b + 7, step)
        p7 += x
        s7 += y
    l_hat = ((p0 + p1) + (p2 + p3)) + ((p4 + p5) + (p6 + p7))
    norm2 = ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))
    for c in range(stop, m):
        x, y = _actor_term(fw, w_row + c, psi_row + c, step)
        l_hat += x
        norm2 += y
    return l_hat, norm2


@njit(cache=True, inline="always")
def _project(fw: np.ndarray, lo: int, m: int, bound: float, norm: float) -> None:
    """In place: w ← w · W̄ / ‖w‖ for w = fw[lo : lo + m] when ‖w‖ = ``norm`` > W̄."""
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
        scale = _bits_to_float((np.int64(k) + 1023) << 52)
        fw[i] = 0.0 if x < _EXP_MIN else p * scale


@njit(cache=True)
def _delay_gain(t: float, fw: np.ndarray) -> tuple:
    """(K0(t), K0'(t)): K0(t) = K(t - h), exactly (0, 0) outside the window (2h, 3h).

    With t' = t - h and g = (t' - h)(2h - t'):
        log K(t') = -Mb / g - a h + log W + 2 a t',
        K'(t') = K(t') (Mb (3h - 2t') / g² + 2a).
    """
    if not (fw[S_WIN_LO] < t < fw[S_WIN_HI]):
        return 0.0, 0.0
    h, a, Mb = fw[S_H], fw[S_A], fw[S_MB]
    tt = t - h
    g = (tt - h) * (2.0 * h - tt)
    if not g > 0.0:
        return 0.0, 0.0
    K = math.exp(-Mb / g - a * h + fw[S_LOG_W] + 2.0 * a * tt)
    return K, K * (Mb * (3.0 * h - 2.0 * tt) / (g * g) + 2.0 * a)


# ---------------------------------------------------------------------------------------------
# PTC-RLC / Baseline
# ---------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def ptc_control(t: float, q: np.ndarray, v: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray,
                a_ref: np.ndarray, fw: np.ndarray) -> None:
    """One PTC-RLC step up to the torque: fills e1, e2, s, l̂ and u = u_eq + u_rob - l̂ in fw.

    Per joint i (ALGORITHM.md §2-3), with e1(t-h), e2(t-h) read from the ring buffer with
    linear interpolation when h/dt = L + f is fractional (zero before t = h):

        e1 = q_ref - q,  e2 = v_ref - v
        s    = e2 + a e1 + K0(t) e1(t-h)
        u_eq = a_ref + a e2 + K0(t) e2(t-h) + K0'(t) e1(t-h)
        u_rob = k |s|^(λ s²/(1+μ s²)) sat(s/ϵ)
        ψ_jk = exp(-‖z - (g_j, g_k)‖² / (2ω²)) = exp(-(z0-g_j)²/(2ω²)) exp(-(z1-g_k)²/(2ω²))
        l̂ = Wᵀψ,  then  W ← W - dt η_a s ψ  and  ‖W‖ ≤ W̄
        u = u_eq + u_rob - l̂       (τ = rnea0(q, v, u) is computed by the caller)

    With the Critic on, it also computes the Critic's τ-free part (:func:`_critic_regressor`,
    Ĵ), leaving :func:`ptc_critic` the update once τ is known.

    z = [e1, e2] (or [q, v]); the centres are the grid (g_j, g_k), so the 2-D Gaussian
    factorises: 2·nodes exponentials per joint instead of nodes², all computed in one pass
    (:func:`exp_nonpositive`). When ``iw[I_E1_GIVEN]`` is set (continuous joints), ``q_ref``
    holds e1 = q_ref ⊖ q already.
    """
    # Flat indexing into fw (row r of a (rows, n) block at base + r·n): numba's reshape costs
    # ~65 ns a view, a sizeable part of a step.
    iw = fw[:I_LEN].view(np.int64)
    n, nodes, nc, size, lag = iw[I_N], iw[I_NODES], iw[I_NC], iw[I_SIZE], iw[I_LAG]
    n_actor = nodes * nodes
    o_gains, o_axis, o_cc = iw[I_OFF + O_GAINS], iw[I_OFF + O_AXIS], iw[I_OFF + O_CC]
    o_ring, o_wa, o_psi = iw[I_OFF + O_RING], iw[I_OFF + O_WA], iw[I_OFF + O_TMP_A]
    o_ex, o_diag = iw[I_OFF + O_EXP], iw[I_OFF + O_DIAG]
    o_e2, o_u = iw[I_OFF + O_E2], iw[I_OFF + O_U]
    g_k, g_lam, g_mu = o_gains + G_K * n, o_gains + G_LAM * n, o_gains + G_MU * n
    g_eps, g_eta, g_wbar = o_gains + G_EPS * n, o_gains + G_ETA_A * n, o_gains + G_WBAR * n

    a, dt, frac = fw[S_A], fw[S_DT], fw[S_FRAC]
    K0, K0_dot = _delay_gain(t, fw)
    k = iw[I_STEP]
    row_now = o_ring + (k % size) * 2 * n  # ring slot (2, n): e1 then e2
    row_a = o_ring + ((k - lag) % size) * 2 * n
    row_b = o_ring + ((k - lag - 1) % size) * 2 * n
    have_a = k >= lag
    have_b = k >= lag + 1
    e1_given = iw[I_E1_GIVEN] != 0
    actor_on = iw[I_ACTOR] != 0
    critic_on = iw[I_CRITIC] != 0
    share = iw[I_SHARE] != 0
    state_input = iw[I_INPUT] == INPUT_STATE
    den, den_c = fw[S_ACTOR_DEN], fw[S_CRITIC_DEN]
    # one joint's row of the exponential table: [Actor e1 axis, e2 axis][Critic, unless shared]
    n_ax = 2 * nodes if actor_on else 0
    stride = n_ax + (nc if critic_on and not share else 0)

    # 1. errors, delayed errors, surface, u_eq + u_rob; the arguments of every exponential
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        e1_a = fw[row_a + i] if have_a else 0.0
        e2_a = fw[row_a + n + i] if have_a else 0.0
        if frac == 0.0:
            e1_d, e2_d = e1_a, e2_a
        else:
            e1_b = fw[row_b + i] if have_b else 0.0
            e2_b = fw[row_b + n + i] if have_b else 0.0
            e1_d = (1.0 - frac) * e1_a + frac * e1_b
            e2_d = (1.0 - frac) * e2_a + frac * e2_b
        fw[row_now + i] = e1
        fw[row_now + n + i] = e2

        s = e2 + a * e1 + K0 * e1_d
        u_eq = a_ref[i] + a * e2 + K0 * e2_d + K0_dot * e1_d
        s2 = s * s
        exponent = fw[g_lam + i] * s2 / (1.0 + fw[g_mu + i] * s2)
        u_rob = fw[g_k + i] * abs(s) ** exponent * _clip_unit(s / fw[g_eps + i])
        fw[o_diag + D_E1 * n + i] = e1
        fw[o_diag + D_S * n + i] = s
        fw[o_e2 + i] = e2
        fw[o_u + i] = u_eq + u_rob

        row = o_ex + i * stride
        if actor_on:
            z0 = q[i] if state_input else e1
            z1 = v[i] if state_input else e2
            for j in range(nodes):
                g = fw[U(o_axis + j)]
                d0 = z0 - g
                d1 = z1 - g
                fw[U(row + j)] = -(d0 * d0) / den
                fw[U(row + nodes + j)] = -(d1 * d1) / den
        if critic_on and not share:
            for j in range(nc):
                d = e1 - fw[U(o_cc + j)]
                fw[U(row + n_ax + j)] = -d * d / den_c

    # 2. all exponentials of the step in one vectorised pass
    exp_nonpositive(fw, o_ex, n * stride)

    # 3. Actor (ψ = outer product of the two axis rows) and the Critic's τ-free part
    for i in range(n):
        row = o_ex + i * stride
        l_hat = 0.0
        if actor_on:
            for j in range(nodes):
                ex0 = fw[U(row + j)]
                for c in range(nodes):
                    fw[U(o_psi + j * nodes + c)] = ex0 * fw[U(row + nodes + c)]
            l_hat, norm2 = _actor_update(fw, o_wa + i * n_actor, o_psi, n_actor,
                                         dt * (fw[g_eta + i] * fw[o_diag + D_S * n + i]))
            _project(fw, o_wa + i * n_actor, n_actor, fw[g_wbar + i], math.sqrt(norm2))
        if critic_on:
            _critic_regressor(fw, iw, i, row if share else row + n_ax)
        fw[o_diag + D_LHAT * n + i] = l_hat
        fw[o_u + i] = fw[o_u + i] - l_hat
    if critic_on:
        fw[S_J] = pairwise_sum(fw, iw[I_OFF + O_TMP_J], n * nc)
    iw[I_STEP] = k + 1


@njit(cache=True, error_model="numpy", inline="always")
def _critic_regressor(fw: np.ndarray, iw: np.ndarray, i: int, phi_lo: int) -> None:
    """Joint i's Critic terms that do not need τ (ALGORITHM.md §4, per-joint decomposition):

        φ_j = exp(-(e1 - c_j)² / (2σ²)),  φ'_j = -(e1 - c_j) / σ² φ_j,  Ω = φ' e2 - φ / γ_d
        stores Ω, wᵀΩ, ΩᵀΩ and the Ĵ terms w_j φ_j (weights before this step's update).

    φ is read at fw[phi_lo...]: the Critic's own exponentials, or, when its centres and width
    equal the Actor's e1 axis (the defaults), the Actor's e1-axis row, which is the same
    numbers.
    """
    n, nc = iw[I_N], iw[I_NC]
    o_cc, o_wc, o_j = iw[I_OFF + O_CC], iw[I_OFF + O_WC], iw[I_OFF + O_TMP_J]
    o_a, o_b = iw[I_OFF + O_TMP_A], iw[I_OFF + O_TMP_B]
    o_om, o_crit, o_diag = iw[I_OFF + O_OMEGA], iw[I_OFF + O_CRIT], iw[I_OFF + O_DIAG]
    w2, gamma_d = fw[S_CRITIC_W2], fw[S_GAMMA_D]
    e1, e2 = fw[o_diag + D_E1 * n + i], fw[iw[I_OFF + O_E2] + i]
    short = nc < 8  # numpy sums fewer than 8 values in order: accumulate them inline
    w_row = o_wc + i * nc
    w_omega = 0.0  # wᵀΩ
    omega2 = 0.0  # ΩᵀΩ
    for j in range(nc):
        d = e1 - fw[U(o_cc + j)]
        phi = fw[U(phi_lo + j)]
        w = fw[U(w_row + j)]
        om = -d / w2 * phi * e2 - phi / gamma_d
        fw[U(o_om + i * nc + j)] = om
        fw[U(o_j + i * nc + j)] = w * phi
        if short:
            w_omega += w * om
            omega2 += om * om
        else:
            fw[U(o_a + j)] = w * om
            fw[U(o_b + j)] = om * om
    if not short:
        w_omega = pairwise_sum(fw, o_a, nc)
        omega2 = pairwise_sum(fw, o_b, nc)
    fw[o_crit + i] = w_omega
    fw[o_crit + n + i] = omega2


@njit(cache=True, error_model="numpy")
def ptc_critic(tau: np.ndarray, fw: np.ndarray) -> None:
    """The Critic update once τ is known (Ω, wᵀΩ, ΩᵀΩ, Ĵ come from :func:`ptc_control`):

        r = Q e1² + R τ²,  ε = r + wᵀΩ  (the Bellman residual),
        w ← w - dt η_c ε Ω / (1 + ΩᵀΩ),  then ‖w‖ ≤ W̄
    """
    iw = fw[:I_LEN].view(np.int64)
    n, nc = iw[I_N], iw[I_NC]
    o_gains, o_wc, o_a = iw[I_OFF + O_GAINS], iw[I_OFF + O_WC], iw[I_OFF + O_TMP_A]
    o_om, o_crit, o_diag = iw[I_OFF + O_OMEGA], iw[I_OFF + O_CRIT], iw[I_OFF + O_DIAG]
    g_q, g_r, g_wbar = o_gains + G_Q * n, o_gains + G_R * n, o_gains + G_WBAR * n
    short = nc < 8
    dt, eta = fw[S_DT], fw[S_ETA_C]
    for i in range(n):
        e1 = fw[o_diag + D_E1 * n + i]
        eps = fw[g_q + i] * e1 * e1 + fw[g_r + i] * tau[i] * tau[i] + fw[o_crit + i]
        step = dt * (eta * eps / (1.0 + fw[o_crit + n + i]))
        w_row, om_row = o_wc + i * nc, o_om + i * nc
        norm2 = 0.0
        for j in range(nc):
            w_new = fw[U(w_row + j)] - step * fw[U(om_row + j)]
            fw[U(w_row + j)] = w_new
            if short:
                norm2 += w_new * w_new
            else:
                fw[U(o_a + j)] = w_new * w_new
        if not short:
            norm2 = pairwise_sum(fw, o_a, nc)
        _project(fw, w_row, nc, fw[g_wbar + i], math.sqrt(norm2))
        fw[o_diag + D_BELLMAN * n + i] = eps


# ---------------------------------------------------------------------------------------------
# NTSMC
# ---------------------------------------------------------------------------------------------

# Integer slots of the int64 header, scalar slots of fw after it, gain rows.
J_N, J_E1_GIVEN = range(2)
J_LEN = 2
T_GAMMA, T_GAMMA2, T_PHI = range(J_LEN, J_LEN + 3)
NT_SCALARS = J_LEN + 4
H_ALPHA, H_BETA, H_K1, H_K2, H_COEF = range(5)
NT_GAINS = 5


def ntsmc_layout(n: int) -> tuple[int, int, int, int]:
    """Offsets into fw of gains (5, n), diagnostics (4, n), u (n,) and the end."""
    o_gains = NT_SCALARS
    o_diag = o_gains + NT_GAINS * n
    o_u = o_diag + 4 * n
    return o_gains, o_diag, o_u, o_u + n


@njit(cache=True, error_model="numpy")
def ntsmc_control(t: float, q: np.ndarray, v: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray,
                  a_ref: np.ndarray, fw: np.ndarray) -> None:
    """NTSMC up to the torque (ALGORITHM.md §6): fills e1, s and u in fw.

    Per joint, sig(x)^p = |x|^p sign(x):
        s = α e1 + β sig(e2)^γ
        u = a_ref + (α/(βγ)) sig(e2)^(2-γ) + k1 s + k2 sw(s),  sw = sign or sat(s/φ)
    """
    iw = fw[:J_LEN].view(np.int64)
    n = iw[J_N]
    o_gains = NT_SCALARS  # the sections of ntsmc_layout
    o_diag = o_gains + NT_GAINS * n
    o_u = o_diag + 4 * n
    gamma, gamma2, phi = fw[T_GAMMA], fw[T_GAMMA2], fw[T_PHI]
    e1_given = iw[J_E1_GIVEN] != 0
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        sign_e2 = _sign(e2)
        s = (fw[o_gains + H_ALPHA * n + i] * e1
             + fw[o_gains + H_BETA * n + i] * (abs(e2) ** gamma * sign_e2))
        switch = _sign(s) if phi == 0.0 else _clip_unit(s / phi)
        fw[o_u + i] = (a_ref[i] + fw[o_gains + H_COEF * n + i] * (abs(e2) ** gamma2 * sign_e2)
                       + fw[o_gains + H_K1 * n + i] * s + fw[o_gains + H_K2 * n + i] * switch)
        fw[o_diag + D_E1 * n + i] = e1
        fw[o_diag + D_S * n + i] = s


# ---------------------------------------------------------------------------------------------
# True plant
# ---------------------------------------------------------------------------------------------

# The plant's buffer pw: scalars, then the coefficient rows (5, n), then the total force (n,).
W_OMEGA, W_SATURATE, W_DT = range(3)
W_HEADER = 4
P_VISCOUS, P_COULOMB, P_AMPLITUDE, P_PHASE, P_EFFORT = range(5)


def plant_buffer(coeffs: np.ndarray, omega: float, saturate: bool, dt: float) -> np.ndarray:
    """pw for :func:`plant_forces` / :func:`euler_update` from the (5, n) coefficient rows."""
    n = coeffs.shape[1]
    pw = np.zeros(W_HEADER + 6 * n)
    pw[W_OMEGA], pw[W_SATURATE], pw[W_DT] = omega, float(saturate), dt
    pw[W_HEADER:W_HEADER + 5 * n] = coeffs.ravel()
    return pw


@njit(cache=True, error_model="numpy")
def plant_forces(t: float, v: np.ndarray, tau: np.ndarray, pw: np.ndarray,
                 applied: np.ndarray) -> None:
    """Applied torque and the generalised force the ABA sees (stored at the end of pw):

        τ_applied = clip(τ, -τ_max, τ_max) (when saturating, else τ)
        d = -b_v v - b_c sign(v) + A sin(ω t + φ_i),   total = τ_applied + d
    """
    n = v.shape[0]
    omega, saturate = pw[W_OMEGA], pw[W_SATURATE] != 0.0
    c, total = W_HEADER, W_HEADER + 5 * n
    for i in range(n):
        x = tau[i]
        if saturate:
            lim = pw[c + P_EFFORT * n + i]
            x = min(max(x, -lim), lim)
        applied[i] = x
        d = (-pw[c + P_VISCOUS * n + i] * v[i] - pw[c + P_COULOMB * n + i] * _sign(v[i])
             + pw[c + P_AMPLITUDE * n + i] * math.sin(omega * t + pw[c + P_PHASE * n + i]))
        pw[total + i] = x + d


@njit(cache=True, error_model="numpy")
def euler_update(q: np.ndarray, v: np.ndarray, a: np.ndarray, pw: np.ndarray, q_out: np.ndarray,
                 v_out: np.ndarray) -> None:
    """Semi-implicit Euler on a Euclidean configuration: v' = v + dt a, q' = q + dt v'."""
    dt = pw[W_DT]
    for i in range(v.shape[0]):
        v_new = v[i] + dt * a[i]
        v_out[i] = v_new
        q_out[i] = q[i] + dt * v_new


# ---------------------------------------------------------------------------------------------
# Python side: workspaces with named views
# ---------------------------------------------------------------------------------------------


class PTCWorkspace:
    """The buffer fw (and its int64 header iw) of one compiled PTC-RLC controller, with named
    views into it.

    Args:
        gains: (8, n) per-joint k, λ, μ, ϵ, η_a, W̄, Q, R (rows ``G_*``).
        actor_axis: (nodes,) the Actor grid axis g: centres (g_j, g_k), index j·nodes + k
            (the order of :func:`ptc_ndof.rbf.grid_centres`).
        critic_centres: (Nc,) Critic RBF centres on e1_i.
        lag: L = floor(h / dt); the ring holds L + 2 samples.
        frac: f = h / dt - L (0 when h / dt is an integer).
        scalars: values of the ``S_*`` slots (a, dt, h, window, Mb, log W, RBF constants...).
        actor: run the Actor (False: l̂ ≡ 0, the Baseline).
        critic: run the Critic.
        input_map: ``INPUT_ERRORS`` (z = [e1, e2]) or ``INPUT_STATE`` (z = [q, v]).
        e1_given: the caller computes e1 = q_ref ⊖ q itself (continuous joints).

    When the Critic's centres and width equal the Actor's e1 axis (the defaults: 5 nodes on
    [-1, 1], width 0.4 for both), the Critic reuses the Actor's exponentials (``I_SHARE``).
    """

    def __init__(self, gains: np.ndarray, actor_axis: np.ndarray, critic_centres: np.ndarray,
                 lag: int, frac: float, scalars: dict[int, float], *, actor: bool, critic: bool,
                 input_map: int, e1_given: bool) -> None:
        n = gains.shape[1]
        nodes, n_critic = actor_axis.shape[0], critic_centres.shape[0]
        share = (actor and critic and input_map == INPUT_ERRORS
                 and np.array_equal(actor_axis, critic_centres)
                 and scalars.get(S_ACTOR_DEN) == scalars.get(S_CRITIC_DEN))
        size = lag + 2
        self.n = n
        self.offsets = ptc_layout(n, nodes, n_critic, size)
        self.fw = np.zeros(self.offsets[O_END])
        self.iw = self.fw[:I_LEN].view(np.int64)
        self.iw[[I_N, I_NODES, I_NA, I_NC, I_SIZE, I_LAG]] = (n, nodes, nodes * nodes, n_critic,
                                                              size, lag)
        self.iw[[I_ACTOR, I_CRITIC, I_INPUT, I_E1_GIVEN, I_SHARE]] = (actor, critic, input_map,
                                                                    e1_given, share)
        self.iw[I_OFF:] = self.offsets
        for slot, value in scalars.items():
            self.fw[slot] = value
        self.fw[S_FRAC] = frac
        self._bind()
        self.gains[:] = gains
        self.actor_axis[:] = actor_axis
        self.critic_centres[:] = critic_centres

    def _bind(self) -> None:
        o, fw, n = self.offsets, self.fw, self.n
        self.iw = fw[:I_LEN].view(np.int64)
        n_actor, n_critic, size = (int(x) for x in self.iw[[I_NA, I_NC, I_SIZE]])
        self.gains = fw[o[O_GAINS]:o[O_AXIS]].reshape(N_GAINS, n)
        self.actor_axis = fw[o[O_AXIS]:o[O_CC]]
        self.critic_centres = fw[o[O_CC]:o[O_RING]]
        self.ring = fw[o[O_RING]:o[O_WA]].reshape(size, 2, n)
        self.W = fw[o[O_WA]:o[O_WC]].reshape(n, n_actor)
        self.w = fw[o[O_WC]:o[O_TMP_J]].reshape(n, n_critic)
        self.diagnostics = fw[o[O_DIAG]:o[O_E2]].reshape(4, n)
        self.e2 = fw[o[O_E2]:o[O_U]]
        self.u = fw[o[O_U]:o[O_END]]

    def __getstate__(self) -> dict[str, object]:
        return {"fw": self.fw, "n": self.n, "offsets": self.offsets}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()  # views do not survive pickling: rebuild them on the new fw

    @property
    def step_count(self) -> int:
        """Steps taken since the last reset (the ring-buffer write position)."""
        return int(self.iw[I_STEP])

    @property
    def J_hat(self) -> float:
        """Critic estimate Ĵ of the last step."""
        return float(self.fw[S_J])

    def reset(self) -> None:
        """Zero the history, weights, diagnostics, scratch and the step counter (fresh run)."""
        self.fw[self.offsets[O_RING]:] = 0.0
        self.fw[S_J] = 0.0
        self.iw[I_STEP] = 0

    def warm_up(self) -> None:
        """Compile (or load from the cache) both kernels on a scratch copy of the workspace."""
        fw = self.fw.copy()
        z = np.zeros(self.n)
        ptc_control(0.0, z, z, z, z, z, fw)
        ptc_critic(z, fw)


class NTSMCWorkspace:
    """The buffer fw (and its int64 header iw) of one compiled NTSMC controller.

    Args:
        gains: (5, n) per-joint α, β, k1, k2 and α / (β γ) (rows ``H_*``).
        gamma: terminal exponent γ.
        boundary_layer: φ of sat(s/φ), 0 for sign switching.
        e1_given: the caller computes e1 = q_ref ⊖ q itself (continuous joints).
    """

    def __init__(self, gains: np.ndarray, gamma: float, boundary_layer: float, *,
                 e1_given: bool) -> None:
        n = gains.shape[1]
        self.n = n
        self.offsets = ntsmc_layout(n)
        self.fw = np.zeros(self.offsets[-1])
        self.iw = self.fw[:J_LEN].view(np.int64)
        self.iw[:] = (n, e1_given)
        self.fw[T_GAMMA], self.fw[T_GAMMA2], self.fw[T_PHI] = gamma, 2.0 - gamma, boundary_layer
        self._bind()
        self.gains[:] = gains

    def _bind(self) -> None:
        o_gains, o_diag, o_u, o_end = self.offsets
        self.iw = self.fw[:J_LEN].view(np.int64)
        self.gains = self.fw[o_gains:o_diag].reshape(NT_GAINS, self.n)
        self.diagnostics = self.fw[o_diag:o_u].reshape(4, self.n)
        self.u = self.fw[o_u:o_end]

    def __getstate__(self) -> dict[str, object]:
        return {"fw": self.fw, "n": self.n, "offsets": self.offsets}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    def reset(self) -> None:
        """Zero the diagnostics and the last u."""
        self.diagnostics[:] = 0.0
        self.u[:] = 0.0

    def warm_up(self) -> None:
        """Compile (or load from the cache) the kernel on a scratch copy of the workspace."""
        z = np.zeros(self.n)
        ntsmc_control(0.0, z, z, z, z, z, self.fw.copy())


def entry_point(kernel: Any, n_arrays: int, n_floats: int = 0) -> Any:
    """The compiled function behind ``kernel`` for float scalars then contiguous 1-D float64
    arrays, called without numba's per-call type dispatch (≈ 0.1 µs an argument).

    Only for call sites whose argument types are guaranteed: e.g. a torque just returned by
    ``pin.rnea`` and a workspace we allocated. The compiled code reads arrays of any other
    dtype or rank wrongly (numba's own unboxing only checks the item size).
    """
    array = types.Array(types.float64, 1, "C")
    signature = (types.float64,) * n_floats + (array,) * n_arrays
    kernel.compile(signature)  # loads it from the cache when it is there
    return kernel.overloads[signature].entry_point


DISPATCHERS = (ptc_control, ptc_critic, ntsmc_control, plant_forces, euler_update)
"""The kernels called from Python (their callees are compiled into them)."""


def warm_up_all() -> None:
    """Compile (or load from numba's cache) every kernel, on a tiny two-joint workspace."""
    gains = np.ones((N_GAINS, 2))
    PTCWorkspace(gains, np.linspace(-1.0, 1.0, 5), np.linspace(-1.0, 1.0, 5), 3, 0.5,
                 {S_A: 1.5, S_DT: 1e-3, S_ACTOR_DEN: 0.32, S_CRITIC_W2: 0.16,
                  S_CRITIC_DEN: 0.32, S_ETA_C: 30.0, S_GAMMA_D: 1.0},
                 actor=True, critic=True, input_map=INPUT_ERRORS, e1_given=False).warm_up()
    NTSMCWorkspace(np.ones((NT_GAINS, 2)), 5.0 / 3.0, 0.0, e1_given=False).warm_up()
    z = np.zeros(2)
    pw = plant_buffer(np.zeros((5, 2)), 1.0, True, 1e-3)
    plant_forces(0.0, z, z, pw, np.zeros(2))
    euler_update(z, z, z, pw, np.zeros(2), np.zeros(2))
