"""Linear-in-parameters dynamics: the Slotine–Li regressor and physical-consistency projection.

The inertial parameters θ stack ``model.inertias[i].toDynamicParameters()`` for the joints
i = 1 .. njoints-1 (10 per body: m, m c, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz about the joint
frame), so that ``pin.computeJointTorqueRegressor(q, v, a) @ θ = rnea(q, v, a)``.

The Slotine–Li (passivity) regressor needs two *different* velocities,

    Y(q, v, v_r, a_r) θ = M(q) a_r + C(q, v) v_r + g(q),

which Pinocchio does not offer (its regressor gives M a + C(q, v) v + g). With the
Christoffel-symbol C (the one Pinocchio's ``computeCoriolisMatrix`` returns: it satisfies
Ṁ = C + Cᵀ and C(q, v) w = C(q, w) v), h(w) = C(q, w) w is a quadratic form whose polar form is
B(v, w) = C(q, v) w. Polarisation gives B from h at two points, and two regressor calls carry
M a_r and g along exactly:

    Y = 2 Y_rnea(q, (v + v_r/4)/√2, a_r/2) − Y_rnea(q, v − v_r/4, 0)

since 2 h((v + v_r/4)/√2) − h(v − v_r/4) = h(v + v_r/4) − h(v − v_r/4) = 4 B(v, v_r/4), the
gravity columns appear with weights 2 − 1 = 1 and M a_r with 2 · ½. A single call cannot do
it (h(w) is a square, the cross term B(v, v_r) is indefinite): one Slotine–Li regressor
evaluation is two ``computeJointTorqueRegressor`` calls, exact to rounding.

The law needs Y only through Y θ̂ and Yᵀ s, and neither needs Y itself (the compiled step,
:mod:`ptc_ndof.controllers.kernels.slotine_li`, O(n) where Y costs O(n²)):

- Y θ̂ is the same polarisation of the recursive Newton–Euler algorithm run with the
  estimated inertias θ̂: 2 rnea_θ̂(q, (v + v_r/4)/√2, a_r/2) − rnea_θ̂(q, v − v_r/4, 0);
- by power, sᵀ Y θ = Σ_j w_jᵀ f_j(θ_j), w_j the velocity of body j when the joints move at s and
  f_j = I_j a_j + v_j ×* I_j v_j its RNEA force, so (Yᵀ s)_j = ∂(w_jᵀ f_j)/∂θ_j
  = Φ(w_j, a_j) − Φ(v_j × w_j, v_j) at each polarisation point (weights 2 and −1), where
  Φ(x, y) is the 10-vector with Φ(x, y)·θ = xᵀ I(θ) y.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from ptc_ndof.model.robot import Robot

__all__ = [
    "SlotineLiRegressor",
    "from_pseudo_inertia",
    "inertial_parameters",
    "project_consistent",
    "pseudo_inertia",
]

_R2 = 1.0 / math.sqrt(2.0)


def inertial_parameters(robot: Robot) -> np.ndarray:
    """θ (10 (njoints-1),) of ``robot``'s model, in Pinocchio's dynamic-parameter order."""
    model = robot.model
    return np.concatenate(
        [np.asarray(model.inertias[i].toDynamicParameters()) for i in range(1, model.njoints)]
    )


class SlotineLiRegressor:
    """Y(q, v, v_r, a_r) (nv, 10 (njoints-1)) such that Y θ = M a_r + C(q, v) v_r + g.

    Optional friction columns (``friction=True``) append [diag(v), diag(tanh(v/ε))]: viscous
    and (smoothed) Coulomb coefficients per joint, in N·m·s/rad and N·m.
    """

    def __init__(self, robot: Robot, *, friction: bool = False, friction_eps: float = 1e-2) -> None:
        self.model = robot.model
        self.data = robot.model.createData()
        self.n = robot.nv
        self.n_inertial = 10 * (robot.model.njoints - 1)
        self.friction = friction
        self.friction_eps = friction_eps
        self.n_params = self.n_inertial + (2 * self.n if friction else 0)
        self._zero = np.zeros(self.n)
        self._diag = np.arange(self.n)

    def __call__(
        self, q: np.ndarray, v: np.ndarray, v_r: np.ndarray, a_r: np.ndarray
    ) -> np.ndarray:
        """Y (n, n_params), a new array."""
        reg = pin.computeJointTorqueRegressor
        w = 0.25 * v_r
        Y = reg(self.model, self.data, q, _R2 * (v + w), 0.5 * a_r)
        Y *= 2.0
        Y -= reg(self.model, self.data, q, v - w, self._zero)
        if not self.friction:
            return Y
        n, d = self.n, self._diag
        F = np.zeros((n, 2 * n))
        F[d, d] = v
        F[d, n + d] = np.tanh(v / self.friction_eps)
        return np.hstack((Y, F))

    def torque(self, q: np.ndarray, v: np.ndarray, v_r: np.ndarray, a_r: np.ndarray) -> np.ndarray:
        """Y θ for θ = the model's own parameters, by the same identity with two ``pin.rnea``
        calls (no regressor): M a_r + C(q, v) v_r + g."""
        w = 0.25 * v_r
        tau = 2.0 * pin.rnea(self.model, self.data, q, _R2 * (v + w), 0.5 * a_r)
        tau -= pin.rnea(self.model, self.data, q, v - w, self._zero)
        return tau


def pseudo_inertia(theta: np.ndarray) -> np.ndarray:
    """(L, 4, 4) pseudo-inertia matrices J = [[½ tr(I) 1 − I, h], [hᵀ, m]] of (10 L,) θ.

    A body is physically consistent iff J ≻ 0 (Wensing, Kim & Slotine, RA-L 2018).
    """
    th = np.asarray(theta, dtype=float).reshape(-1, 10)
    m, h = th[:, 0], th[:, 1:4]
    ixx, ixy, iyy, ixz, iyz, izz = (th[:, k] for k in range(4, 10))
    inertia = np.stack(
        [
            np.stack([ixx, ixy, ixz], -1),
            np.stack([ixy, iyy, iyz], -1),
            np.stack([ixz, iyz, izz], -1),
        ],
        -2,
    )
    half_trace = 0.5 * (ixx + iyy + izz)
    J = np.zeros((th.shape[0], 4, 4))
    J[:, :3, :3] = half_trace[:, None, None] * np.eye(3) - inertia
    J[:, :3, 3] = h
    J[:, 3, :3] = h
    J[:, 3, 3] = m
    return J


def from_pseudo_inertia(J: np.ndarray) -> np.ndarray:
    """(10 L,) θ of (L, 4, 4) pseudo-inertia matrices (inverse of :func:`pseudo_inertia`)."""
    sigma = J[:, :3, :3]
    trace = np.trace(sigma, axis1=1, axis2=2)  # tr Σ = ½ tr I
    inertia = trace[:, None, None] * np.eye(3) - sigma
    th = np.stack(
        [
            J[:, 3, 3],
            J[:, 0, 3],
            J[:, 1, 3],
            J[:, 2, 3],
            inertia[:, 0, 0],
            inertia[:, 0, 1],
            inertia[:, 1, 1],
            inertia[:, 0, 2],
            inertia[:, 1, 2],
            inertia[:, 2, 2],
        ],
        -1,
    )
    return th.reshape(-1)


def project_consistent(theta: np.ndarray, floor: np.ndarray) -> bool:
    """Clip each body's pseudo-inertia eigenvalues to ≥ ``floor`` (L,), in place on ``theta``.

    This is the Frobenius-nearest J with λ_min ≥ floor (a projection in the pseudo-inertia
    metric, not in the Γ⁻¹ metric of the Lyapunov proof). Returns True if ``theta`` changed.
    """
    J = pseudo_inertia(theta)
    lam, vec = np.linalg.eigh(J)
    low = lam < floor[:, None]
    if not low.any():
        return False
    lam = np.maximum(lam, floor[:, None])
    theta[:] = from_pseudo_inertia(np.einsum("lij,lj,lkj->lik", vec, lam, vec))
    return True
