"""CT-PID compiled kernels and their workspace (numba, ``cache=True``).

A compiled step is :func:`ctpid_control` (u), one ``pin.rnea`` call, then
:func:`ctpid_integrate` (clipping, conditional integration and the clamp of z, which need
τ): the shape of every rnea-based law here. The checked ``Controller.step`` runs
:func:`ctpid_control_checked` and :func:`ctpid_after_checked`, the same kernels behind the
step guard. Same arithmetic, in the same order, as the numpy reference
(:class:`ptc_ndof.controllers.ctpid.NumpyCtpidStepper`). CT-PD is the same control kernel
with Ki = 0 and no after-kernel (:func:`ctpd_control_checked` for its checked step).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.guard import (
    guard_begin,
    guard_commit_u,
    guard_finish,
    init_guard,
    reset_guard,
    tau_finite,
)
from ptc_ndof.controllers.kernels.layout import (
    N_DIAG,
    CtpidGain,
    CtpidSlot,
    Diag,
    Status,
    ctpid_layout,
    guard_length,
)
from ptc_ndof.numerics.fastmath import sign

_GAINS = len(CtpidSlot)
_N_GAINS = len(CtpidGain)
_RESULT = int(Status.RESULT)


@njit(cache=True)
def _guard_at(fw: np.ndarray) -> int:
    """Offset of the step guard (:func:`~ptc_ndof.controllers.kernels.layout.ctpid_layout`)."""
    return _GAINS + (_N_GAINS + N_DIAG + 2) * int(fw[CtpidSlot.N])


def _ctpid_control(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> None:
    """u = a_ref + Kp e1 + Ki z + Kd e2 into fw, and e1 into the diagnostics (e1 = q_ref - q,
    or q_ref itself when the caller passes e1 there: E1_GIVEN)."""
    n = int(fw[CtpidSlot.N])
    e1_given = fw[CtpidSlot.E1_GIVEN] != 0.0
    g, o_diag = _GAINS, _GAINS + _N_GAINS * n
    o_z = o_diag + N_DIAG * n
    o_u = o_z + n
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        fw[o_u + i] = (
            a_ref[i]
            + fw[g + CtpidGain.KP * n + i] * e1
            + fw[g + CtpidGain.KI * n + i] * fw[o_z + i]
            + fw[g + CtpidGain.KD * n + i] * e2
        )
        fw[o_diag + Diag.E1 * n + i] = e1


ctpid_control = njit(cache=True, error_model="numpy")(_ctpid_control)
_ctpid_control_inlined = njit(error_model="numpy", inline="always")(_ctpid_control)


@njit(cache=True, error_model="numpy")
def ctpid_integrate(tau: np.ndarray, fw: np.ndarray) -> None:
    """With a torque limit, clip τ in place and freeze z_i while joint i is saturated and e1_i
    pushes it further (sign e1_i = sign τ_i); then z ← clip(z + dt e1, ±I_LIM)."""
    n = int(fw[CtpidSlot.N])
    limited, dt = fw[CtpidSlot.LIMITED] != 0.0, fw[CtpidSlot.DT]
    g, o_diag = _GAINS, _GAINS + _N_GAINS * n
    o_z = o_diag + N_DIAG * n
    for i in range(n):
        e1 = fw[o_diag + Diag.E1 * n + i]
        grow = dt * e1
        if limited:
            lim, x = fw[g + CtpidGain.TAU_LIM * n + i], tau[i]
            if abs(x) >= lim and sign(e1) == sign(x):
                grow = 0.0
            tau[i] = min(max(x, -lim), lim)
        bound = fw[g + CtpidGain.I_LIM * n + i]
        fw[o_z + i] = min(max(fw[o_z + i] + grow, -bound), bound)


@njit(cache=True, error_model="numpy")
def ctpid_control_checked(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> int:
    """The step guard's checks, then :func:`ctpid_control`; a Status."""
    status = guard_begin(t, q, v, q_ref, v_ref, a_ref, fw, _guard_at(fw))
    if status == 0:
        _ctpid_control_inlined(t, q, v, q_ref, v_ref, a_ref, fw)
    return status


@njit(cache=True, error_model="numpy")
def ctpd_control_checked(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> int:
    """CT-PD (Ki = 0, no integration and no after-kernel): the step guard's checks,
    :func:`ctpid_control`, then u and the diagnostics must be finite; a Status (the caller
    releases the claim after ``pin.rnea``)."""
    g = _guard_at(fw)
    status = guard_begin(t, q, v, q_ref, v_ref, a_ref, fw, g)
    if status != 0:
        return status
    _ctpid_control_inlined(t, q, v, q_ref, v_ref, a_ref, fw)
    n = int(fw[CtpidSlot.N])
    return guard_commit_u(fw, g, g - n, n)


@njit(cache=True, error_model="numpy")
def ctpid_after_checked(tau: np.ndarray, fw: np.ndarray) -> int:
    """:func:`ctpid_integrate` on a finite τ, then accept the step; a Status."""
    if not tau_finite(tau):
        return _RESULT
    ctpid_integrate(tau, fw)
    return guard_finish(fw, _guard_at(fw))


class CtpidWorkspace:
    """The buffer fw of one compiled CT-PID controller, with named views into it.

    Args:
        gains: (len(CtpidGain), n) Kp, Ki, Kd, the |z| bound and the torque limit (inf: none).
        dt: s, control period.
        e1_given: the caller computes e1 = q_ref ⊖ q itself (continuous joints).
        nq: configuration size for the step guard (default n).
    """

    def __init__(
        self, gains: np.ndarray, dt: float, *, e1_given: bool, nq: int | None = None
    ) -> None:
        n = self.n = gains.shape[1]
        _, o_diag, o_z, _, self.guard = ctpid_layout(n)
        self.fw = np.zeros(self.guard + guard_length(0, o_z + n - o_diag))
        self.fw[CtpidSlot.N], self.fw[CtpidSlot.E1_GIVEN] = n, float(e1_given)
        self.fw[CtpidSlot.LIMITED] = float(np.any(np.isfinite(gains[CtpidGain.TAU_LIM])))
        self.fw[CtpidSlot.DT] = dt
        self._bind()
        self.gains[:] = gains
        init_guard(self.fw, self.guard, dt=dt, nq=nq or n, nv=n, state=(o_diag, o_z + n))

    def _bind(self) -> None:
        """Named views of fw (rebuilt after unpickling: views do not survive it)."""
        o_gains, o_diag, o_z, o_u, _ = ctpid_layout(self.n)
        self.gains = self.fw[o_gains:o_diag].reshape(len(CtpidGain), self.n)
        self.diagnostics = self.fw[o_diag:o_z].reshape(len(Diag), self.n)
        self.z = self.fw[o_z:o_u]
        self.u = self.fw[o_u : o_u + self.n]

    def __getstate__(self) -> dict[str, object]:
        return {"fw": self.fw, "n": self.n, "guard": self.guard}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    def reset(self) -> None:
        """Zero the integral, the diagnostics and u; the guard accepts any first t."""
        self.diagnostics[:] = 0.0
        self.z[:] = 0.0
        self.u[:] = 0.0
        reset_guard(self.fw, self.guard)

    def warm_up(self) -> None:
        """Compile (or load from the cache) the kernels on a scratch copy of the workspace."""
        fw, z = self.fw.copy(), np.zeros(self.n)
        ctpid_control(0.0, z, z, z, z, z, fw)
        ctpid_integrate(z.copy(), fw)
