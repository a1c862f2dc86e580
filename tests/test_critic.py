"""critic.py: the Critic's regressor Ω and Bellman residual ε."""

from __future__ import annotations

import numpy as np
import pytest

from ptc_ndof.laws.critic import Critic


def test_critic_residual_and_regressor():
    """Ω = φ'(e1) e2 − φ/γ_d and ε = r + wᵀΩ with r = Q e1² + R τ²."""
    critic = Critic(
        1, np.array([-0.5, 0.0, 0.5]), 0.4, eta=30.0, bound=50.0, Q=2.0, R=0.1, gamma_d=2.0
    )
    critic.w[:] = [[0.3, -0.2, 0.1]]
    e1, e2, tau = np.array([0.2]), np.array([-0.7]), np.array([3.0])
    phi, omega = critic.regressor(e1, e2)
    h = 1e-6
    phi_p, _ = critic.regressor(e1 + h, e2)
    phi_m, _ = critic.regressor(e1 - h, e2)
    np.testing.assert_allclose(omega, (phi_p - phi_m) / (2 * h) * e2 - phi / 2.0, rtol=1e-6)
    w0 = critic.w.copy()
    J, eps = critic.update(e1, e2, tau, 1e-3)
    assert J == pytest.approx(float(w0[0] @ phi[0]))
    assert eps[0] == pytest.approx(2.0 * 0.04 + 0.1 * 9.0 + float(w0[0] @ omega[0]))
