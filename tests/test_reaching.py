"""reaching.py: the reaching law u(s), its sign and the Lemma 1 quantities χ and k*."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptc_ndof.laws.reaching import chi, gain_threshold, reaching_law


def test_reaching_law_formula_and_sign():
    s = np.array([-2.0, -0.01, 0.0, 0.02, 0.5, 3.0])
    k, lam, mu, eps = 9.9, 3.0, 1.2, 0.05
    expected = k * np.abs(s) ** (lam * s**2 / (1 + mu * s**2)) * np.clip(s / eps, -1, 1)
    u = reaching_law(s, k, lam, mu, eps)
    np.testing.assert_allclose(u, expected)
    assert np.all(np.sign(u) == np.sign(s))  # drives s toward 0 since s' = -u_rob - ...
    assert u[2] == 0.0


def test_reaching_law_is_odd_and_per_joint():
    s = np.array([0.3, 0.7])
    k = np.array([1.0, 5.0])
    np.testing.assert_allclose(reaching_law(-s, k, 3, 1.2, 0.05), -reaching_law(s, k, 3, 1.2, 0.05))
    assert reaching_law(s, k, 3, 1.2, 0.05)[1] / reaching_law(s, k, 3, 1.2, 0.05)[0] != 1.0


def test_lemma1_quantities():
    assert chi(3.0, 1.2) == pytest.approx(3 / 2.2)
    assert gain_threshold(2.0, 3.0) == pytest.approx(2.0 * math.exp(3 / (2 * math.e)))
