"""Critic: per-joint RBF estimates of the discounted cost-to-go (reported, not fed back).

Per joint i (the n-joint decomposition keeps cost linear in n):

    Ĵ_i = w_iᵀ φ(e1_i),   r_i = Q_i e1_i² + R_i τ_i²
    Ω_i = φ'(e1_i) e2_i - φ(e1_i) / γ_d,   ε_i = r_i + w_iᵀ Ω_i   (Bellman residual)
    w_i' = -η_c ε_i Ω_i / (1 + Ω_iᵀ Ω_i),  then ‖w_i‖ ≤ W̄

The paper never feeds Ĵ into the torque; neither does this library (docs/algorithm.md §4).
"""

from __future__ import annotations

import numpy as np

from ptc_ndof.laws.rbf import project_rows


class Critic:
    """Per-joint Critic networks (state: the (n, Nc) weight array).

    Args:
        n: Number of joints.
        centres: (Nc,) 1-D RBF centres on e1_i.
        width: RBF width, rad.
        eta: Learning rate η_c.
        bound: Weight-norm bound W̄.
        Q: Error weight of the utility (scalar or (n,)), 1/rad².
        R: Torque weight of the utility (scalar or (n,)), 1/(N·m)².
        gamma_d: Discount time constant γ_d, s.
    """

    def __init__(
        self,
        n: int,
        centres: np.ndarray,
        width: float,
        eta: float,
        bound: float | np.ndarray,
        Q: float | np.ndarray = 1.0,
        R: float | np.ndarray = 1e-3,
        gamma_d: float = 1.0,
    ) -> None:
        self.n = n
        self.centres = np.asarray(centres, dtype=float).ravel()
        self.width = float(width)
        self.eta = float(eta)
        self.bound = np.broadcast_to(np.asarray(bound, dtype=float), (n,)).copy()
        self.Q = np.broadcast_to(np.asarray(Q, dtype=float), (n,)).copy()
        self.R = np.broadcast_to(np.asarray(R, dtype=float), (n,)).copy()
        self.gamma_d = float(gamma_d)
        self.w = np.zeros((n, self.centres.size))

    def reset(self) -> None:
        """Zero the weights (fresh run)."""
        self.w[:] = 0.0

    def regressor(self, e1: np.ndarray, e2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(φ(e1), Ω) each (n, Nc), Ω = φ'(e1) e2 - φ / γ_d."""
        d = e1[:, None] - self.centres[None, :]
        phi = np.exp(-d * d / (2.0 * self.width**2))
        dphi = -d / self.width**2 * phi
        return phi, dphi * e2[:, None] - phi / self.gamma_d

    def update(
        self, e1: np.ndarray, e2: np.ndarray, tau: np.ndarray, dt: float
    ) -> tuple[float, np.ndarray]:
        """One step: returns (Ĵ = Σ_i Ĵ_i, ε (n,)) computed before the weight update."""
        phi, omega = self.regressor(e1, e2)
        r = self.Q * e1 * e1 + self.R * tau * tau
        eps = r + np.sum(self.w * omega, axis=1)
        J = float(np.sum(self.w * phi))
        gain = self.eta * eps / (1.0 + np.sum(omega * omega, axis=1))
        self.w -= dt * gain[:, None] * omega
        project_rows(self.w, self.bound)
        return J, eps
