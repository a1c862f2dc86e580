"""The true plant's compiled Euler step (numba, ``cache=True``), used by
:class:`ptc_ndof.plant.Plant` when no sensor/actuator option is active.

Per step: :func:`plant_forces` (applied torque and τ_applied + d(t, v)), one ``pin.aba``,
then :func:`euler_update`. They repeat :meth:`Plant.applied`, :meth:`Plant.disturbance` and
the Euler branch of :meth:`Plant._advance` (the reference), differing only in the last bits of
sin; ``tests/test_kernels.py`` compares the two.

The plant's buffer ``pw`` (:func:`plant_buffer`): the :class:`PlantScalar` slots, then the
per-joint coefficient rows (len(PlantCoeff), n), then the total generalised force (n,).
"""

from __future__ import annotations

import math
from enum import IntEnum

import numpy as np
from numba import njit

from ptc_ndof.numerics.fastmath import sign


class PlantScalar(IntEnum):
    """float64 slots at the start of the plant buffer."""

    OMEGA = 0  # rad/s, disturbance frequency
    SATURATE = 1  # 1.0: clip the applied torque to the effort limits
    DT = 2  # s, integration step


class PlantCoeff(IntEnum):
    """Rows of the plant's per-joint coefficient block."""

    VISCOUS = 0
    COULOMB = 1
    AMPLITUDE = 2
    PHASE = 3
    EFFORT = 4


_COEFFS_AT = len(PlantScalar)
_N_COEFFS = len(PlantCoeff)  # a plain int: numba cannot take len() of an IntEnum class


def plant_buffer(coeffs: np.ndarray, omega: float, saturate: bool, dt: float) -> np.ndarray:
    """pw for :func:`plant_forces` / :func:`euler_update` from the (len(PlantCoeff), n) rows."""
    n = coeffs.shape[1]
    pw = np.zeros(_COEFFS_AT + (len(PlantCoeff) + 1) * n)
    pw[PlantScalar.OMEGA], pw[PlantScalar.SATURATE], pw[PlantScalar.DT] = (
        omega,
        float(saturate),
        dt,
    )
    pw[_COEFFS_AT : _COEFFS_AT + len(PlantCoeff) * n] = coeffs.ravel()
    return pw


@njit(cache=True, error_model="numpy")
def plant_forces(
    t: float, v: np.ndarray, tau: np.ndarray, pw: np.ndarray, applied: np.ndarray
) -> None:
    """Applied torque and the generalised force the ABA sees (stored at the end of pw):

    τ_applied = clip(τ, -τ_max, τ_max) (when saturating, else τ)
    d = -b_v v - b_c sign(v) + A sin(ω t + φ_i),   total = τ_applied + d
    """
    n = v.shape[0]
    omega, saturate = pw[PlantScalar.OMEGA], pw[PlantScalar.SATURATE] != 0.0
    c, total = _COEFFS_AT, _COEFFS_AT + _N_COEFFS * n
    for i in range(n):
        x = tau[i]
        if saturate:
            lim = pw[c + PlantCoeff.EFFORT * n + i]
            x = min(max(x, -lim), lim)
        applied[i] = x
        d = (
            -pw[c + PlantCoeff.VISCOUS * n + i] * v[i]
            - pw[c + PlantCoeff.COULOMB * n + i] * sign(v[i])
            + pw[c + PlantCoeff.AMPLITUDE * n + i]
            * math.sin(omega * t + pw[c + PlantCoeff.PHASE * n + i])
        )
        pw[total + i] = x + d


@njit(cache=True, error_model="numpy")
def euler_update(
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    pw: np.ndarray,
    q_out: np.ndarray,
    v_out: np.ndarray,
) -> None:
    """Semi-implicit Euler on a Euclidean configuration: v' = v + dt a, q' = q + dt v'."""
    dt = pw[PlantScalar.DT]
    for i in range(v.shape[0]):
        v_new = v[i] + dt * a[i]
        v_out[i] = v_new
        q_out[i] = q[i] + dt * v_new


def dispatchers() -> tuple[object, ...]:
    """The plant's kernels called from Python."""
    return (plant_forces, euler_update)


def warm_up() -> None:
    """Compile (or load from numba's cache) the plant's kernels on a two-joint buffer."""
    z = np.zeros(2)
    pw = plant_buffer(np.zeros((len(PlantCoeff), 2)), 1.0, True, 1e-3)
    plant_forces(0.0, z, z, pw, np.zeros(2))
    euler_update(z, z, z, pw, np.zeros(2), np.zeros(2))
