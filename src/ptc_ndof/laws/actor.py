"""Actor: per-joint RBF networks that learn the lumped uncertainty l online.

    l̂_i = W_iᵀ ψ(z_i),   z_i = [e1_i, e2_i] (default input map)
    W_i' = -η_a s_i ψ(z_i),  then ‖W_i‖ ≤ W̄ (norm projection)

With s' = -u_rob - (l - l̂), V = ½ s² + ½ η_a⁻¹ ‖W̃‖² gives this law (docs/algorithm.md §3). The
weights of all joints live in one (n, N) array; a step is a handful of array operations.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import cast

import numpy as np

from ptc_ndof.laws.rbf import gaussian_features, project_rows

InputMap = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]

INPUT_MAPS = ("errors", "state")


class Actor:
    """Per-joint Actor networks (state: the (n, N) weight array).

    Args:
        n: Number of joints.
        centres: (N, 2) RBF centres shared by every joint.
        width: RBF width ω (scalar or (n,)).
        eta: Learning rate η_a (scalar or (n,)), 1/s per unit.
        bound: Weight-norm bound W̄ (scalar or (n,)).
        input_map: "errors" (z = [e1, e2]), "state" (z = [q, v]) or a callable
            f(e1, e2, q, v) -> (n, 2).
    """

    def __init__(
        self,
        n: int,
        centres: np.ndarray,
        width: float | np.ndarray,
        eta: float | np.ndarray,
        bound: float | np.ndarray,
        input_map: str | InputMap = "errors",
    ) -> None:
        self.n = n
        self.centres = np.asarray(centres, dtype=float)
        self.width = width
        self.eta = np.broadcast_to(np.asarray(eta, dtype=float), (n,)).copy()
        self.bound = np.broadcast_to(np.asarray(bound, dtype=float), (n,)).copy()
        self.input_map = input_map
        self.W = np.zeros((n, self.centres.shape[0]))

    def reset(self) -> None:
        """Zero the weights (fresh run)."""
        self.W[:] = 0.0

    def inputs(self, e1: np.ndarray, e2: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """z (n, 2) from the configured input map."""
        if self.input_map == "errors":
            return np.stack([e1, e2], axis=1)
        if self.input_map == "state":
            return np.stack([q[: self.n], v], axis=1)
        mapping = cast(InputMap, self.input_map)
        return np.asarray(mapping(e1, e2, q, v), dtype=float).reshape(self.n, -1)

    def features(self, z: np.ndarray) -> np.ndarray:
        """ψ(z) (n, N)."""
        return gaussian_features(z, self.centres, self.width)

    def output(self, psi: np.ndarray) -> np.ndarray:
        """l̂ = row-wise W_iᵀ ψ_i (n,)."""
        return np.sum(self.W * psi, axis=1)

    def update(self, s: np.ndarray, psi: np.ndarray, dt: float) -> None:
        """Explicit Euler step of W' = -η_a s ψ, then the norm projection."""
        self.W -= dt * (self.eta * s)[:, None] * psi
        project_rows(self.W, self.bound)
