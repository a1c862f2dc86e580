"""PTC-RLC / Baseline behind the step guard: the kernels of the checked ``Controller.step``.

:func:`ptc_control_checked` is the guard's checks (:mod:`ptc_ndof.controllers.kernels.guard`)
and then :func:`~ptc_ndof.controllers.kernels.ptc.ptc_control` inlined, in one kernel call;
:func:`ptc_after_checked` runs the after-kernels of the workspace's flags on a finite τ and
accepts the step. The torque is the unchecked step's, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.guard import (
    guard_begin,
    guard_finish,
    tau_finite,
)
from ptc_ndof.controllers.kernels.layout import (
    PTC_INT_AT,
    PTC_INT_LEN,
    PtcHeader,
    PtcScalar,
    PtcSection,
    Status,
)
from ptc_ndof.controllers.kernels.ptc import _ptc_control_inlined, ptc_critic, ptc_saturate

_OFF = PtcHeader.OFFSETS
_RESULT = int(Status.RESULT)


@njit(cache=True, error_model="numpy")
def ptc_control_checked(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> int:
    """:func:`~ptc_ndof.controllers.kernels.guard.guard_begin`, then :func:`ptc_control` if
    the inputs pass; a Status."""
    iw = fw[PTC_INT_AT : PTC_INT_AT + PTC_INT_LEN].view(np.int64)
    status = guard_begin(t, q, v, q_ref, v_ref, a_ref, fw, iw[_OFF + PtcSection.GUARD])
    if status == 0:
        _ptc_control_inlined(t, q, v, q_ref, v_ref, a_ref, fw)
    return status


@njit(cache=True, error_model="numpy")
def ptc_after_checked(tau: np.ndarray, fw: np.ndarray) -> int:
    """The after-kernels of this workspace's flags (saturation, Critic) on a finite τ, then
    :func:`~ptc_ndof.controllers.kernels.guard.guard_end`; a Status."""
    iw = fw[PTC_INT_AT : PTC_INT_AT + PTC_INT_LEN].view(np.int64)
    if not tau_finite(tau):
        return _RESULT
    if iw[PtcHeader.LIMIT] != 0:
        ptc_saturate(tau, fw)
    if iw[PtcHeader.CRITIC] != 0:
        ptc_critic(tau, fw)
    if not math.isfinite(fw[PtcScalar.J]):
        return _RESULT
    return guard_finish(fw, iw[_OFF + PtcSection.GUARD])
