"""rbf.py: the 5x5 grid of centres, the Gaussian features and the row projection."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptc_ndof.laws.rbf import gaussian_features, grid_centres, project_rows


def test_grid_centres_is_the_papers_5x5():
    c = grid_centres(5, 2)
    assert c.shape == (25, 2)
    assert set(np.round(c[:, 0], 9)) == {-1.0, -0.5, 0.0, 0.5, 1.0}


def test_gaussian_features_formula(rng):
    z = rng.normal(size=(3, 2))
    c = grid_centres(5, 2)
    psi = gaussian_features(z, c, 0.4)
    i, j = 2, 7
    assert psi[i, j] == pytest.approx(math.exp(-np.sum((z[i] - c[j]) ** 2) / (2 * 0.4**2)))
    assert psi.shape == (3, 25) and np.all((psi > 0) & (psi <= 1))


def test_projection_bounds_each_row_and_keeps_direction(rng):
    W = rng.normal(size=(4, 25)) * 100
    W[0] *= 1e-4  # inside the ball: untouched
    before = W.copy()
    project_rows(W, 50.0)
    norms = np.linalg.norm(W, axis=1)
    assert np.all(norms <= 50.0 + 1e-9)
    np.testing.assert_array_equal(W[0], before[0])
    np.testing.assert_allclose(W[1] / norms[1], before[1] / np.linalg.norm(before[1]))
