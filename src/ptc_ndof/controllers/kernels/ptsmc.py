"""PT-SMC compiled kernel and its workspace (numba, ``cache=True``).

A compiled step is :func:`ptsmc_control` (u) then one ``pin.rnea`` call; the checked
``Controller.step`` runs :func:`ptsmc_control_checked`, which also checks u (the exponential
of the reaching law overflows far from the surface). Differences from the numpy reference
(:class:`ptc_ndof.controllers.ptsmc.NumpyPtsmcStepper`): exp and pow are libm's, not
numpy's, a last-bit difference.
"""

from __future__ import annotations

import math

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
    Diag,
    PtsmcGain,
    PtsmcSlot,
    guard_length,
    ptsmc_layout,
)
from ptc_ndof.numerics.fastmath import clip_unit, sign

_GAINS = len(PtsmcSlot)
_N_GAINS = len(PtsmcGain)


def _ptsmc_control(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> None:
    """σ = e2 + Λ e1,  u = a_ref + Λ e2 + (1/(p Tc)) exp(|σ|^p) sig_φ(σ)^(1-p) + k sw(σ)
    into fw (:mod:`ptc_ndof.controllers.ptsmc`), e1 and σ into the diagnostics."""
    n = int(fw[PtsmcSlot.N])
    e1_given = fw[PtsmcSlot.E1_GIVEN] != 0.0
    rate, p, one_minus_p = fw[PtsmcSlot.RATE], fw[PtsmcSlot.P], fw[PtsmcSlot.ONE_MINUS_P]
    phi, phi_neg_p = fw[PtsmcSlot.PHI], fw[PtsmcSlot.PHI_NEG_P]
    g, o_diag = _GAINS, _GAINS + _N_GAINS * n
    o_u = o_diag + N_DIAG * n
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        lam = fw[g + PtsmcGain.LAM * n + i]
        sigma = e2 + lam * e1
        mag = abs(sigma)
        if phi == 0.0:
            core = mag**one_minus_p * sign(sigma)
            switch = sign(sigma)
        else:
            core = phi_neg_p * sigma if mag < phi else max(mag, phi) ** one_minus_p * sign(sigma)
            switch = clip_unit(sigma / phi)
        reach = rate * math.exp(mag**p) * core + fw[g + PtsmcGain.K * n + i] * switch
        fw[o_u + i] = a_ref[i] + lam * e2 + reach
        fw[o_diag + Diag.E1 * n + i] = e1
        fw[o_diag + Diag.S * n + i] = sigma


ptsmc_control = njit(cache=True, error_model="numpy")(_ptsmc_control)
_ptsmc_control_inlined = njit(error_model="numpy", inline="always")(_ptsmc_control)


@njit(cache=True, error_model="numpy")
def ptsmc_control_checked(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> int:
    """The step guard's checks, :func:`ptsmc_control`, then u and the diagnostics must be
    finite; a Status (the caller releases the claim after ``pin.rnea``)."""
    n = int(fw[PtsmcSlot.N])
    o_u = _GAINS + (_N_GAINS + N_DIAG) * n
    g = o_u + n
    status = guard_begin(t, q, v, q_ref, v_ref, a_ref, fw, g)
    if status != 0:
        return status
    _ptsmc_control_inlined(t, q, v, q_ref, v_ref, a_ref, fw)
    return guard_commit_u(fw, g, o_u, n)


class PtsmcWorkspace:
    """The buffer fw of one compiled PT-SMC controller, with named views into it.

    Args:
        gains: (len(PtsmcGain), n) Λ and k.
        Tc: s, predefined time; p: the reaching law's exponent; boundary_layer: φ.
        dt: s, control period (for the step guard).
        e1_given: the caller computes e1 = q_ref ⊖ q itself (continuous joints).
        nq: configuration size for the step guard (default n).
    """

    def __init__(
        self,
        gains: np.ndarray,
        *,
        Tc: float,
        p: float,
        boundary_layer: float,
        dt: float,
        e1_given: bool,
        nq: int | None = None,
    ) -> None:
        n = self.n = gains.shape[1]
        _, o_diag, _, self.guard = ptsmc_layout(n)
        self.fw = np.zeros(self.guard + guard_length(0, N_DIAG * n))
        phi = float(boundary_layer)
        slots = {
            PtsmcSlot.N: n,
            PtsmcSlot.E1_GIVEN: float(e1_given),
            PtsmcSlot.RATE: 1.0 / (float(p) * float(Tc)),  # the reference's expression
            PtsmcSlot.P: float(p),
            PtsmcSlot.ONE_MINUS_P: 1.0 - float(p),
            PtsmcSlot.PHI: phi,
            PtsmcSlot.PHI_NEG_P: phi ** -float(p) if phi > 0.0 else 0.0,
        }
        for slot, value in slots.items():
            self.fw[slot] = value
        self._bind()
        self.gains[:] = gains
        init_guard(
            self.fw, self.guard, dt=dt, nq=nq or n, nv=n, state=(o_diag, o_diag + N_DIAG * n)
        )

    def _bind(self) -> None:
        """Named views of fw (rebuilt after unpickling)."""
        o_gains, o_diag, o_u, _ = ptsmc_layout(self.n)
        self.gains = self.fw[o_gains:o_diag].reshape(len(PtsmcGain), self.n)
        self.diagnostics = self.fw[o_diag:o_u].reshape(len(Diag), self.n)
        self.u = self.fw[o_u : o_u + self.n]

    def __getstate__(self) -> dict[str, object]:
        return {"fw": self.fw, "n": self.n, "guard": self.guard}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    def reset(self) -> None:
        """Zero the diagnostics and u; the guard accepts any first t."""
        self.diagnostics[:] = 0.0
        self.u[:] = 0.0
        reset_guard(self.fw, self.guard)

    def warm_up(self) -> None:
        """Compile (or load from the cache) the kernel on a scratch copy of the workspace."""
        z = np.zeros(self.n)
        ptsmc_control(0.0, z, z, z, z, z, self.fw.copy())
