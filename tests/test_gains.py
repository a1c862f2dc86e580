"""gains.py: the uncertainty bound δ, the suggested gains recipe and the robot defaults."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import robot

from ptc_ndof.design.gains import (
    actor_feature_norm,
    default_gains,
    suggest_gains,
    uncertainty_bound,
)
from ptc_ndof.laws.reaching import gain_threshold
from ptc_ndof.plant import PlantParams


def test_uncertainty_bound_is_zero_for_an_exact_model_and_scales_with_the_mismatch() -> None:
    r = robot("panda")
    quiet = PlantParams(viscous=0.0, coulomb=0.0, amplitude=0.0, units="acceleration")
    exact = np.asarray(uncertainty_bound(r, 1.0, quiet))
    assert np.abs(exact).max() < 1e-8
    # l = (c - 1)(u + M⁻¹h) exactly for a pure mass scale: the bound is linear in c - 1
    b18 = np.asarray(uncertainty_bound(r, 1.8, quiet))
    b26 = np.asarray(uncertainty_bound(r, 2.6, quiet))
    np.testing.assert_allclose(b26, 2.0 * b18, rtol=1e-8)
    assert np.all(b18 > 0)
    model_part, dist_part = uncertainty_bound(r, 1.8, None, parts=True)
    np.testing.assert_allclose(model_part, b18, rtol=1e-12)
    assert np.all(dist_part > 0)


def test_suggest_gains_follow_the_documented_recipe() -> None:
    r = robot("panda")
    c, dt, rho, lam = 1.8, 1e-3, 0.5, 3.0
    g = suggest_gains(r, c, dt=dt, rho=rho, lam=lam)
    delta = g.delta
    assert "delta" not in g and g.c == c  # the bound is reported beside the parameters
    lemma1 = 1.2 * gain_threshold(delta, lam)
    assert np.all(g["k"] <= lemma1 + 1e-12)
    assert np.all(c * dt * g["k"] / g["eps"] <= rho + 1e-12)
    psi0 = actor_feature_norm()
    assert psi0 == pytest.approx(1.4231, abs=1e-4)
    kappa = g["k"] / g["eps"]  # every joint's Actor loop gets the damping ratio ζ = 3
    np.testing.assert_allclose(g["eta_a"], (c * kappa / 6.0) ** 2 / (c * psi0**2))
    assert np.all(g["W_bar"] * psi0 >= 2 * delta - 1e-9)
    robust = suggest_gains(r, c, actor=False)
    np.testing.assert_allclose(robust["k"], lemma1, rtol=1e-12)  # Lemma 1 holds for δ
    assert np.all(c * dt * robust["k"] / robust["eps"] <= rho + 1e-12)
    assert "eta_a" not in robust


def test_default_gains_keep_table_1_on_two_link_and_document_the_panda() -> None:
    assert default_gains(robot("two-link"), "ptc-rlc") == {}
    assert default_gains(robot("panda"), "ntsmc") == {}
    g = default_gains(robot("panda"), "ptc-rlc")
    np.testing.assert_allclose(g["k"], 13.89, atol=0.01)  # the README's Panda defaults
    np.testing.assert_allclose(g["eps"], 0.05)
    assert g["eta_a"] == pytest.approx(1905, abs=1)
    base = default_gains(robot("panda"), "baseline")
    assert set(base) == {"k", "eps", "lam"}
    np.testing.assert_allclose(base["k"], g["k"])
