"""Reaching law, RBF features, Actor and Critic: formulas, signs and projection invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptc_ndof.actor import Actor
from ptc_ndof.critic import Critic
from ptc_ndof.rbf import gaussian_features, grid_centres, project_rows
from ptc_ndof.reaching import chi, gain_threshold, reaching_law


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


def test_actor_update_is_gradient_of_the_lyapunov_law():
    """One step: W ← W − dt η s ψ; l̂ = Wᵀψ."""
    actor = Actor(2, grid_centres(5, 2), 0.4, eta=10.0, bound=50.0)
    e1, e2 = np.array([0.1, -0.3]), np.array([0.0, 0.2])
    psi = actor.features(actor.inputs(e1, e2, e1, e2))
    s = np.array([0.5, -1.0])
    actor.update(s, psi, 1e-3)
    np.testing.assert_allclose(actor.W, -1e-3 * 10.0 * s[:, None] * psi)
    np.testing.assert_allclose(actor.output(psi), np.sum(actor.W * psi, axis=1))


def test_actor_learns_a_constant_uncertainty():
    """Closed scalar loop s' = -k s - (l - l̂): the Actor drives l̂ → l (per joint)."""
    actor = Actor(2, grid_centres(5, 2), 0.4, eta=50.0, bound=50.0)
    l_true = np.array([2.0, -1.0])
    s = np.zeros(2)
    z = np.zeros((2, 2))
    dt = 1e-3
    for _ in range(20_000):
        psi = actor.features(z)
        l_hat = actor.output(psi)
        actor.update(s, psi, dt)
        s = s + dt * (-5.0 * s - (l_true - l_hat))
    np.testing.assert_allclose(actor.output(actor.features(z)), l_true, rtol=2e-2)


@pytest.mark.parametrize("scale", [1.0, 1e3, 1e8])
def test_weight_norms_stay_bounded_under_huge_surfaces(rng, scale):
    actor = Actor(3, grid_centres(5, 2), 0.4, eta=10.0, bound=[50.0, 5.0, 0.5])
    critic = Critic(3, np.linspace(-1, 1, 5), 0.4, eta=30.0, bound=50.0)
    for _ in range(300):
        e1, e2, s, tau = rng.normal(size=(4, 3)) * scale
        psi = actor.features(actor.inputs(np.tanh(e1), np.tanh(e2), e1, e2))
        actor.update(s, psi, 1e-3)
        critic.update(np.tanh(e1), e2, tau, 1e-3)
        assert np.all(np.linalg.norm(actor.W, axis=1) <= actor.bound + 1e-9)
        assert np.all(np.linalg.norm(critic.w, axis=1) <= 50.0 + 1e-9)
        assert np.all(np.isfinite(actor.W)) and np.all(np.isfinite(critic.w))


def test_critic_residual_and_regressor():
    """Ω = φ'(e1) e2 − φ/γ_d and ε = r + wᵀΩ with r = Q e1² + R τ²."""
    critic = Critic(1, np.array([-0.5, 0.0, 0.5]), 0.4, eta=30.0, bound=50.0, Q=2.0, R=0.1,
                    gamma_d=2.0)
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
