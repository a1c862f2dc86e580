"""NTSMC compiled kernel and its workspace (numba, ``cache=True``).

A compiled step is :func:`ntsmc_control` then one ``pin.rnea`` call. The workspace ``fw``
has the layout of :func:`ptc_ndof.controllers.kernels.layout.ntsmc_layout` (``NtsmcScalar``,
``NtsmcHeader``, ``NtsmcGain``, ``Diag``). Differences from the numpy reference
(:class:`ptc_ndof.controllers.ntsmc.NumpyNtsmcStepper`): pow is libm's, not numpy's, a
last-bit difference (``tests/test_kernels.py`` bounds the torque difference at 1e-12 of its
peak).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.guard import (
    guard_begin,
    guard_commit_u,
    init_guard,
    reset_guard,
)
from ptc_ndof.controllers.kernels.layout import (
    N_DIAG,
    NTSMC_GAINS_AT,
    NTSMC_INT_AT,
    NTSMC_INT_LEN,
    NTSMC_N_GAINS,
    Diag,
    NtsmcGain,
    NtsmcHeader,
    NtsmcScalar,
    guard_length,
    ntsmc_layout,
)
from ptc_ndof.numerics.fastmath import clip_unit, sign


def _ntsmc_control(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> None:
    """NTSMC up to the torque (docs/algorithm.md §6): fills e1, s and u in fw.

    Per joint, sig(x)^p = |x|^p sign(x):
        s = α e1 + β sig(e2)^γ
        u = a_ref + (α/(βγ)) sig(e2)^(2-γ) + k1 s + k2 sw(s),  sw = sign or sat(s/φ)
    """
    iw = fw[NTSMC_INT_AT : NTSMC_INT_AT + NTSMC_INT_LEN].view(np.int64)
    n = iw[NtsmcHeader.N]
    g = NTSMC_GAINS_AT
    o_diag = g + NTSMC_N_GAINS * n
    o_u = o_diag + N_DIAG * n
    gamma, gamma2, phi = fw[NtsmcScalar.GAMMA], fw[NtsmcScalar.GAMMA2], fw[NtsmcScalar.PHI]
    e1_given = iw[NtsmcHeader.E1_GIVEN] != 0
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        sign_e2 = sign(e2)
        s = fw[g + NtsmcGain.ALPHA * n + i] * e1 + fw[g + NtsmcGain.BETA * n + i] * (
            abs(e2) ** gamma * sign_e2
        )
        switch = sign(s) if phi == 0.0 else clip_unit(s / phi)
        fw[o_u + i] = (
            a_ref[i]
            + fw[g + NtsmcGain.COEF * n + i] * (abs(e2) ** gamma2 * sign_e2)
            + fw[g + NtsmcGain.K1 * n + i] * s
            + fw[g + NtsmcGain.K2 * n + i] * switch
        )
        fw[o_diag + Diag.E1 * n + i] = e1
        fw[o_diag + Diag.S * n + i] = s


ntsmc_control = njit(cache=True, error_model="numpy")(_ntsmc_control)
_ntsmc_control_inlined = njit(error_model="numpy", inline="always")(_ntsmc_control)


@njit(cache=True)
def _guard_at(fw: np.ndarray) -> int:
    """Offset of the step guard: the end of the workspace's sections."""
    n = fw[NTSMC_INT_AT : NTSMC_INT_AT + NTSMC_INT_LEN].view(np.int64)[NtsmcHeader.N]
    return NTSMC_GAINS_AT + (NTSMC_N_GAINS + N_DIAG + 1) * n


@njit(cache=True, error_model="numpy")
def ntsmc_control_checked(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> int:
    """The step guard's checks, then :func:`ntsmc_control`, then u and the diagnostics must
    be finite (:func:`~ptc_ndof.controllers.kernels.guard.guard_commit_u`); a Status. The
    caller releases the claim after ``pin.rnea``."""
    g = _guard_at(fw)
    status = guard_begin(t, q, v, q_ref, v_ref, a_ref, fw, g)
    if status != 0:
        return status
    _ntsmc_control_inlined(t, q, v, q_ref, v_ref, a_ref, fw)
    n = fw[NTSMC_INT_AT : NTSMC_INT_AT + NTSMC_INT_LEN].view(np.int64)[NtsmcHeader.N]
    return guard_commit_u(fw, g, g - n, n)


class NTSMCWorkspace:
    """The buffer fw of one compiled NTSMC controller, with named views into it.

    Args:
        gains: (len(NtsmcGain), n) per-joint α, β, k1, k2 and α / (β γ).
        gamma: terminal exponent γ.
        boundary_layer: φ of sat(s/φ), 0 for sign switching.
        e1_given: the caller computes e1 = q_ref ⊖ q itself (continuous joints).
        dt: s, control period (for the step guard).
        nq: configuration size for the step guard (default n).

    The step guard (``guard``: its offset) follows the sections and backs up the
    diagnostics.
    """

    def __init__(
        self,
        gains: np.ndarray,
        gamma: float,
        boundary_layer: float,
        *,
        e1_given: bool,
        dt: float = 1e-3,
        nq: int | None = None,
    ) -> None:
        self.n = gains.shape[1]
        _, o_diag, _, self.guard = ntsmc_layout(self.n)
        self.fw = np.zeros(self.guard + guard_length(0, N_DIAG * self.n))
        self._bind()
        self.iw[NtsmcHeader.N], self.iw[NtsmcHeader.E1_GIVEN] = self.n, int(e1_given)
        self.fw[NtsmcScalar.GAMMA], self.fw[NtsmcScalar.GAMMA2] = gamma, 2.0 - gamma
        self.fw[NtsmcScalar.PHI] = boundary_layer
        self.gains[:] = gains
        n = self.n
        init_guard(
            self.fw,
            self.guard,
            dt=dt,
            nq=n if nq is None else nq,
            nv=n,
            state=(o_diag, o_diag + N_DIAG * n),
        )

    def _bind(self) -> None:
        """Named views of fw (rebuilt after unpickling: views do not survive it)."""
        o_gains, o_diag, o_u, o_end = ntsmc_layout(self.n)
        self.iw = self.fw[NTSMC_INT_AT:o_gains].view(np.int64)
        self.gains = self.fw[o_gains:o_diag].reshape(len(NtsmcGain), self.n)
        self.diagnostics = self.fw[o_diag:o_u].reshape(len(Diag), self.n)
        self.u = self.fw[o_u:o_end]

    def __getstate__(self) -> dict[str, object]:
        return {"fw": self.fw, "n": self.n, "guard": self.guard}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    def reset(self) -> None:
        """Zero the diagnostics and the last u; the guard accepts any first t."""
        self.diagnostics[:] = 0.0
        self.u[:] = 0.0
        reset_guard(self.fw, self.guard)

    def warm_up(self) -> None:
        """Compile (or load from the cache) the kernel on a scratch copy of the workspace."""
        z = np.zeros(self.n)
        fw = self.fw.copy()
        ntsmc_control(0.0, z, z, z, z, z, fw)
