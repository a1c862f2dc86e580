"""Compiled kernels of the batched loop (numba, ``cache=True``): B variants of one world
stepped in lockstep, one row of each (B, ...) array per variant.

A lockstep step of the compiled path is two kernel calls around Pinocchio's two batched
calls::

    lockstep_pre   Euler update of the last step (v += dt a, q += dt v), then each variant's
                   law up to the torque (ptc_control / ntsmc_control: u in its workspace)
    rneaInParallel τ = rnea0(q, v, u) for the whole batch
    lockstep_mid   each law's after-kernel (Critic, own torque limit), the divergence checks
                   and metrics of the step (:func:`observe`), the plant's forces
                   (plant_forces: τ_applied + d(t, v))
    abaInParallel  a = ABA_true(q, v, τ_applied + d) for the whole batch

The per-variant arithmetic is the single-run kernels' own (the same functions are called);
the one difference from :func:`ptc_ndof.simulation.loop.simulate` is ``pin.abaInParallel``'s
WORLD-frame ABA against the single plant's LOCAL one, which agree to about 1e-14, so a batched
variant matches its single run to round-off.

Metrics accumulate as the run goes (no B × steps × n log): :func:`observe` updates, per
variant, the sums, maxima, counts and the few low-frequency DFT bins that
:func:`ptc_ndof.simulation.metrics.summary` needs; :mod:`ptc_ndof.simulation.batch_metrics`
turns them into the summary.
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.ntsmc import ntsmc_control
from ptc_ndof.controllers.kernels.ptc import (
    ptc_control,
    ptc_critic,
    ptc_saturate,
    ptc_saturate_critic,
)
from ptc_ndof.plant.kernel import plant_forces


class Law(IntEnum):
    """Which compiled law a variant runs (its ``kind`` in the int metadata)."""

    PTC = 0
    NTSMC = 1


class After(IntEnum):
    """The after-kernel of a PTC variant."""

    NONE = 0
    CRITIC = 1
    SATURATE = 2
    SATURATE_CRITIC = 3


class Meta(IntEnum):
    """int64 columns of the per-variant metadata ``imeta`` (B, len(Meta))."""

    LAW = 0
    AFTER = 1
    U_OFF = 2  # offset of u in the law's workspace
    DIAG_OFF = 3  # offset of the (4, n) diagnostics in the workspace
    J_SLOT = 4  # slot of Ĵ in the workspace (-1: none)
    ACTIVE = 5  # 1 while the variant runs, 0 once it stopped (diverged)
    E_AT_ROW = 6  # the logged row nearest Tc (-1: the run ends before Tc)


class Bound(IntEnum):
    """float64 columns of the per-variant thresholds ``fmeta`` (B, len(Bound))."""

    MAX_VELOCITY = 0  # rad/s, divergence bound on |v|
    MAX_ERROR = 1  # rad, divergence bound on |e1|
    SS_START = 2  # s, the summary's steady-state window t ≥ this
    WINDOW_START = 3  # s, the extra (tuning) window t ≥ this
    TC = 4  # s, e_max_after_Tc: t ≥ Tc
    OVERSHOOT_END = 5  # s, overshoot over t ≤ this
    BAND = 6  # rad, settle_time band on ‖e1‖


class Acc(IntEnum):
    """float64 columns of the per-variant accumulators ``acc`` (B, len(Acc))."""

    ROWS = 0  # logged rows seen
    SS_SUM = 1  # Σ ‖e1‖² over the steady-state window
    SS_COUNT = 2
    SS_MAX = 3
    WIN_SUM = 4  # the same over the extra window
    WIN_COUNT = 5
    WIN_MAX = 6
    AFTER_TC_MAX = 7
    AFTER_TC_COUNT = 8
    E_AT_TC = 9
    LAST_OUTSIDE = 10  # last row with ‖e1‖ ≥ band (-1: none)
    OVERSHOOT = 11
    OVERSHOOT_COUNT = 12  # samples that entered the overshoot maximum
    PEAK = 13  # max |τ|
    SATURATED = 14  # (row, joint) samples with |τ| > the effort limit
    VIOLATIONS = 15  # (row, joint) samples outside the position limits
    BAD_ROW = 16  # step at which the variant stopped (-1: it did not)
    BAD_WHAT = 17  # 0 q, 1 v, 2 e1, 3 l_hat, 4 tau, 5 the state after the plant step
    BAD_JOINT = 18
    BAD_VALUE = 19
    WELFORD_N = 20  # window samples in the Welford sums
    PEAK_APPLIED = 21  # max |τ_applied| (the torque the joints received)


class Joint(IntEnum):
    """Rows of the per-variant per-joint accumulators ``accj`` (B, len(Joint), n)."""

    TV = 0  # Σ |τ_{k+1} - τ_k| of the logged rows
    PREV_TAU = 1
    SIGN0 = 2  # sign(e1) of row 0
    MEAN = 3  # Welford mean of y = τ - τ(window start) over the window
    M2 = 4  # Welford Σ (y - mean)²
    NYQUIST = 5  # Σ (-1)^j y_j (the N/2 bin)
    Y0 = 6  # τ at the window start (the shift y = τ - Y0)
    PEAK = 7  # max |τ_i| per joint
    LIMIT = 8  # effort limit (inf: none); constant
    LOWER = 9  # position limits (±inf: none); constant
    UPPER = 10


@njit(cache=True, error_model="numpy")
def euler_all(q: np.ndarray, v: np.ndarray, a: np.ndarray, dt: float, imeta: np.ndarray) -> None:
    """v ← v + dt a, q ← q + dt v (semi-implicit Euler, the plant's euler_update) for the
    running variants; a non-finite state stops the variant."""
    for b in range(q.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            continue
        for i in range(v.shape[1]):
            v_new = v[b, i] + dt * a[b, i]
            v[b, i] = v_new
            q[b, i] = q[b, i] + dt * v_new


@njit(cache=True, error_model="numpy")
def laws_pre(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    u: np.ndarray,
    imeta: np.ndarray,
) -> None:
    """Each running variant's law up to the torque; u[b] = the acceleration for rnea0."""
    n = q.shape[1]
    for b in range(q.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            continue
        w = fw[b]
        if imeta[b, Meta.LAW] == Law.PTC:
            ptc_control(t, q[b], v[b], q_ref, v_ref, a_ref, w)
        else:
            ntsmc_control(t, q[b], v[b], q_ref, v_ref, a_ref, w)
        off = imeta[b, Meta.U_OFF]
        for i in range(n):
            u[b, i] = w[off + i]


@njit(cache=True, error_model="numpy")
def lockstep_pre(
    first: bool,
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    dt: float,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    u: np.ndarray,
    imeta: np.ndarray,
) -> None:
    """Euler update of the last step (unless ``first``), then :func:`laws_pre`."""
    if not first:
        euler_all(q, v, a, dt, imeta)
    laws_pre(t, q, v, q_ref, v_ref, a_ref, fw, u, imeta)


@njit(cache=True, error_model="numpy")
def laws_post(tau: np.ndarray, fw: np.ndarray, diag: np.ndarray, imeta: np.ndarray) -> None:
    """Each running variant's after-kernel on its torque, then its diagnostics into diag."""
    n = tau.shape[1]
    for b in range(tau.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            continue
        w = fw[b]
        after = imeta[b, Meta.AFTER]
        if after == After.CRITIC:
            ptc_critic(tau[b], w)
        elif after == After.SATURATE:
            ptc_saturate(tau[b], w)
        elif after == After.SATURATE_CRITIC:
            ptc_saturate_critic(tau[b], w)
        off = imeta[b, Meta.DIAG_OFF]
        for r in range(diag.shape[1]):
            for i in range(n):
                diag[b, r, i] = w[off + r * n + i]


@njit(cache=True, error_model="numpy")
def _check_row(
    b: int,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    diag: np.ndarray,
    fmeta: np.ndarray,
) -> tuple:
    """(what, joint, value) of the first bad sample of variant b's row in the loop's causal
    order q, v, e1, l_hat, tau (what = -1: none)."""
    for i in range(q.shape[1]):
        if not math.isfinite(q[b, i]):
            return 0, i, q[b, i]
    for i in range(v.shape[1]):
        x = v[b, i]
        if not (math.isfinite(x) and abs(x) <= fmeta[b, Bound.MAX_VELOCITY]):
            return 1, i, x
    for i in range(v.shape[1]):
        x = diag[b, 0, i]
        if not (math.isfinite(x) and abs(x) <= fmeta[b, Bound.MAX_ERROR]):
            return 2, i, x
    for i in range(v.shape[1]):
        if not math.isfinite(diag[b, 2, i]):
            return 3, i, diag[b, 2, i]
    for i in range(v.shape[1]):
        if not math.isfinite(tau[b, i]):
            return 4, i, tau[b, i]
    return -1, 0, 0.0


@njit(cache=True, error_model="numpy")
def observe(
    k: int,
    t: float,
    logged: bool,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    diag: np.ndarray,
    imeta: np.ndarray,
    fmeta: np.ndarray,
    acc: np.ndarray,
    accj: np.ndarray,
    dft_re: np.ndarray,
    dft_im: np.ndarray,
    twiddle: np.ndarray,
    window_row: int,
    euclidean: bool,
) -> None:
    """The divergence checks of step k (every step) and, on a logged row, the metrics.

    ``twiddle`` is (2, N_w): cos and -sin of 2π m / N_w over the steady-state window of N_w
    rows starting at the logged row ``window_row``; dft_re/dft_im (B, n, K) accumulate its
    bins 1..K, the ones at or below the chatter cutoff.
    """
    n = tau.shape[1]
    for b in range(tau.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            continue
        what, joint, value = _check_row(b, q, v, tau, diag, fmeta)
        if what >= 0:
            imeta[b, Meta.ACTIVE] = 0
            acc[b, Acc.BAD_ROW], acc[b, Acc.BAD_WHAT] = k, what
            acc[b, Acc.BAD_JOINT], acc[b, Acc.BAD_VALUE] = joint, value
            continue
        if not logged:
            continue
        row = int(acc[b, Acc.ROWS])
        acc[b, Acc.ROWS] = row + 1
        e2 = 0.0
        for i in range(n):
            e2 += diag[b, 0, i] * diag[b, 0, i]
        e = math.sqrt(e2)
        if t >= fmeta[b, Bound.SS_START]:
            acc[b, Acc.SS_SUM] += e * e
            acc[b, Acc.SS_COUNT] += 1.0
            acc[b, Acc.SS_MAX] = max(acc[b, Acc.SS_MAX], e)
        if t >= fmeta[b, Bound.WINDOW_START]:
            acc[b, Acc.WIN_SUM] += e * e
            acc[b, Acc.WIN_COUNT] += 1.0
            acc[b, Acc.WIN_MAX] = max(acc[b, Acc.WIN_MAX], e)
        if t >= fmeta[b, Bound.TC]:
            acc[b, Acc.AFTER_TC_MAX] = max(acc[b, Acc.AFTER_TC_MAX], e)
            acc[b, Acc.AFTER_TC_COUNT] += 1.0
        if row == imeta[b, Meta.E_AT_ROW]:
            acc[b, Acc.E_AT_TC] = e
        if e >= fmeta[b, Bound.BAND]:
            acc[b, Acc.LAST_OUTSIDE] = row
        if row == 0:
            for i in range(n):
                x = diag[b, 0, i]
                accj[b, Joint.SIGN0, i] = 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)
        if t <= fmeta[b, Bound.OVERSHOOT_END]:
            for i in range(n):
                s0 = accj[b, Joint.SIGN0, i]
                if s0 != 0.0:
                    past = -s0 * diag[b, 0, i]
                    if acc[b, Acc.OVERSHOOT_COUNT] == 0.0 or past > acc[b, Acc.OVERSHOOT]:
                        acc[b, Acc.OVERSHOOT] = past
                    acc[b, Acc.OVERSHOOT_COUNT] += 1.0
        for i in range(n):
            x = tau[b, i]
            ax = abs(x)
            if row > 0:
                accj[b, Joint.TV, i] += abs(x - accj[b, Joint.PREV_TAU, i])
            accj[b, Joint.PREV_TAU, i] = x
            if ax > acc[b, Acc.PEAK]:
                acc[b, Acc.PEAK] = ax
            if ax > accj[b, Joint.PEAK, i]:
                accj[b, Joint.PEAK, i] = ax
            if ax > accj[b, Joint.LIMIT, i]:
                acc[b, Acc.SATURATED] += 1.0
            if euclidean and (
                q[b, i] < accj[b, Joint.LOWER, i] or q[b, i] > accj[b, Joint.UPPER, i]
            ):
                acc[b, Acc.VIOLATIONS] += 1.0
        j = row - window_row
        if j >= 0 and j < twiddle.shape[1]:
            _spectrum(b, j, tau, acc, accj, dft_re, dft_im, twiddle)


@njit(cache=True, error_model="numpy", inline="always")
def _spectrum(
    b: int,
    j: int,
    tau: np.ndarray,
    acc: np.ndarray,
    accj: np.ndarray,
    dft_re: np.ndarray,
    dft_im: np.ndarray,
    twiddle: np.ndarray,
) -> None:
    """Window sample j of variant b: Welford sums, the N/2 bin and the low DFT bins of
    y = τ - τ(window start) (a constant shift changes no bin k ≥ 1, and keeps y small)."""
    n, bins, size = tau.shape[1], dft_re.shape[2], twiddle.shape[1]
    if j == 0:
        for i in range(n):
            accj[b, Joint.Y0, i] = tau[b, i]
    count = acc[b, Acc.WELFORD_N] + 1.0
    acc[b, Acc.WELFORD_N] = count
    alternate = 1.0 if j % 2 == 0 else -1.0
    for i in range(n):
        y = tau[b, i] - accj[b, Joint.Y0, i]
        delta = y - accj[b, Joint.MEAN, i]
        accj[b, Joint.MEAN, i] += delta / count
        accj[b, Joint.M2, i] += delta * (y - accj[b, Joint.MEAN, i])
        accj[b, Joint.NYQUIST, i] += alternate * y
        m = 0
        for c in range(bins):  # bin c + 1: phase index j (c + 1) mod N_w
            m += j
            if m >= size:
                m -= size
            dft_re[b, i, c] += y * twiddle[0, m]
            dft_im[b, i, c] += y * twiddle[1, m]


@njit(cache=True, error_model="numpy")
def plant_forces_all(
    t: float,
    v: np.ndarray,
    tau: np.ndarray,
    pw: np.ndarray,
    applied: np.ndarray,
    force: np.ndarray,
    imeta: np.ndarray,
) -> None:
    """Each running variant's τ_applied and τ_applied + d(t, v) (the plant's plant_forces)."""
    n = v.shape[1]
    for b in range(v.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            for i in range(n):
                force[b, i] = 0.0
            continue
        plant_forces(t, v[b], tau[b], pw[b], applied[b])
        total = pw.shape[1] - n
        for i in range(n):
            force[b, i] = pw[b, total + i]


@njit(cache=True, error_model="numpy")
def lockstep_mid(
    k: int,
    t: float,
    logged: bool,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    fw: np.ndarray,
    diag: np.ndarray,
    imeta: np.ndarray,
    fmeta: np.ndarray,
    acc: np.ndarray,
    accj: np.ndarray,
    dft_re: np.ndarray,
    dft_im: np.ndarray,
    twiddle: np.ndarray,
    window_row: int,
    pw: np.ndarray,
    applied: np.ndarray,
    force: np.ndarray,
) -> None:
    """:func:`laws_post`, :func:`observe` and :func:`plant_forces_all` in one call."""
    laws_post(tau, fw, diag, imeta)
    observe(
        k, t, logged, q, v, tau, diag, imeta, fmeta, acc, accj, dft_re, dft_im, twiddle,
        window_row, True,
    )  # fmt: skip
    plant_forces_all(t, v, tau, pw, applied, force, imeta)
    observe_applied(logged, applied, imeta, acc)


@njit(cache=True, error_model="numpy")
def observe_applied(logged: bool, applied: np.ndarray, imeta: np.ndarray, acc: np.ndarray) -> None:
    """peak |τ_applied| of the running variants on a logged row."""
    if not logged:
        return
    for b in range(applied.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            continue
        for i in range(applied.shape[1]):
            x = abs(applied[b, i])
            if x > acc[b, Acc.PEAK_APPLIED]:
                acc[b, Acc.PEAK_APPLIED] = x


@njit(cache=True, error_model="numpy")
def check_state(k: int, q: np.ndarray, v: np.ndarray, imeta: np.ndarray, acc: np.ndarray) -> None:
    """Stop a running variant whose state after the plant step is not finite."""
    for b in range(q.shape[0]):
        if imeta[b, Meta.ACTIVE] == 0:
            continue
        for i in range(v.shape[1]):
            if not (math.isfinite(q[b, i]) and math.isfinite(v[b, i])):
                imeta[b, Meta.ACTIVE] = 0
                acc[b, Acc.BAD_ROW], acc[b, Acc.BAD_WHAT] = k, 5
                acc[b, Acc.BAD_JOINT], acc[b, Acc.BAD_VALUE] = i, math.nan
                break
