"""actor.py: the Actor's update law, learning a constant uncertainty, bounded weights."""

from __future__ import annotations

import numpy as np
import pytest

from ptc_ndof.laws.actor import Actor
from ptc_ndof.laws.critic import Critic
from ptc_ndof.laws.rbf import grid_centres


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
