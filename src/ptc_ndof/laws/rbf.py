"""Gaussian radial basis features and the norm projection shared by the Actor and the Critic.

    ψ_j(z) = exp(-‖z - c_j‖² / (2 ω²))

Per-joint networks are vectorised: z has shape (n, d), the centres (N, d), the features (n, N).
"""

from __future__ import annotations

import numpy as np

from ptc_ndof.errors import ParameterError


def grid_centres(nodes_per_axis: int, dim: int, low: float = -1.0, high: float = 1.0) -> np.ndarray:
    """Centres on a regular grid: (nodes_per_axis**dim, dim), e.g. the paper's 5×5 on [-1, 1]²."""
    if nodes_per_axis < 1 or dim < 1:
        raise ParameterError(
            f"RBF grid needs nodes_per_axis ≥ 1 and dim ≥ 1, got {nodes_per_axis}, {dim}"
        )
    axis = (
        np.linspace(low, high, nodes_per_axis)
        if nodes_per_axis > 1
        else np.array([0.5 * (low + high)])
    )
    mesh = np.meshgrid(*([axis] * dim), indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def gaussian_features(z: np.ndarray, centres: np.ndarray, width: float | np.ndarray) -> np.ndarray:
    """ψ(z) for per-joint inputs z (n, d) and shared centres (N, d) → (n, N)."""
    diff = z[:, None, :] - centres[None, :, :]
    width = np.asarray(width, dtype=float).reshape(-1, 1) if np.ndim(width) else width
    return np.exp(-np.sum(diff * diff, axis=2) / (2.0 * np.square(width)))


def project_rows(W: np.ndarray, bound: float | np.ndarray) -> None:
    """In place: scale each row of W (n, N) so that ‖W_i‖ ≤ bound_i (norm projection)."""
    norms = np.sqrt(np.sum(W * W, axis=1))
    bound = np.broadcast_to(np.asarray(bound, dtype=float), norms.shape)
    over = norms > bound
    if np.any(over):
        W[over] *= (bound[over] / norms[over])[:, None]
