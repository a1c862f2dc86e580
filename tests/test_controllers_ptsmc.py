"""PTSMC: predefined-time reaching of the surface, the law's pieces, inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof.controllers.ptsmc import PTSMC
from ptc_ndof.errors import ParameterError, PtcError
from ptc_ndof.plant import Plant, PlantParams
from ptc_ndof.simulation.loop import simulate
from ptc_ndof.simulation.references import make_reference


@pytest.fixture(scope="module")
def two_link():
    return ptc_ndof.load_robot("two-link")


def _ideal(robot, controller, duration):
    """Nominal model = true model, no friction or disturbance."""
    plant = Plant(robot, PlantParams(viscous=0.0, coulomb=0.0, amplitude=0.0), 1e-3)
    return simulate(
        controller,
        plant,
        make_reference("sine", robot),
        duration=duration,
        q0=np.array([0.5, 0.5]),
        v0=np.zeros(2),
    )


@pytest.mark.parametrize("Tc", [0.5, 2.0])
def test_surface_reaches_zero_before_Tc_at_the_predicted_time(two_link, Tc):
    """σ' = −exp(|σ|^p) sig(σ)^(1−p) / (p Tc) reaches 0 at T = Tc (1 − exp(−|σ0|^p)) < Tc."""
    c = PTSMC.build(two_link, Tc=Tc, p=0.5, k=0.0, boundary_layer=0.0)
    r = _ideal(two_link, c, 1.2 * Tc)
    sigma = np.abs(r.s)
    sigma0 = sigma[0]
    assert np.all(sigma0 > 3.0)  # far from the surface at t = 0
    predicted = Tc * (1.0 - np.exp(-np.sqrt(sigma0)))
    for j in range(2):
        reached = r.t[np.argmax(sigma[:, j] < 1e-3)]
        assert reached < Tc
        assert reached == pytest.approx(predicted[j], rel=0.05)
    after = r.t >= Tc
    assert sigma[after].max() < 1e-3
    assert r.error_norm[after][-1] < r.error_norm[after][0]  # e1 then decays on the surface


def test_boundary_layer_reaches_the_layer_before_Tc(two_link):
    c = PTSMC.build(two_link, Tc=1.0, k=0.0, boundary_layer=0.05)
    r = _ideal(two_link, c, 1.0)
    assert np.abs(r.s[-1]).max() < 0.05


def test_reaching_term(two_link):
    c = PTSMC.build(two_link, Tc=2.0, p=0.5, k=[1.0, 2.0], boundary_layer=0.1)
    sigma = np.array([0.4, -0.05])
    expected = np.array(
        [
            np.exp(0.4**0.5) * 0.4**0.5 / (0.5 * 2.0) + 1.0,
            np.exp(0.05**0.5) * 0.1**-0.5 * -0.05 / (0.5 * 2.0) + 2.0 * -0.5,
        ]
    )
    np.testing.assert_allclose(c.reaching(sigma), expected)
    # continuous across the boundary layer
    flat = PTSMC.build(two_link, Tc=2.0, p=0.5, k=1.0, boundary_layer=0.1)
    edge = flat.reaching(np.array([0.1 - 1e-12, 0.1 + 1e-12]))
    assert edge[0] == pytest.approx(edge[1], rel=1e-9)
    exact = PTSMC.build(two_link, Tc=2.0, p=1.0, k=0.0, boundary_layer=0.0)
    np.testing.assert_allclose(exact.reaching(np.array([-0.3, 0.0])), [-math.exp(0.3) / 2.0, 0.0])


def test_traits(two_link):
    assert PTSMC.takes_Tc and PTSMC.has_sliding_surface


@pytest.mark.parametrize(
    "overrides",
    [
        {"Tc": 0.0},
        {"Tc": "1"},
        {"p": 0.0},
        {"p": 1.5},
        {"lam": -1.0},
        {"k": -1.0},
        {"boundary_layer": -0.1},
        {"dt": 0.0},
        {"T_c": 1.0},
    ],
)
def test_bad_inputs(two_link, overrides):
    with pytest.raises(ParameterError) as info:
        PTSMC.build(two_link, **overrides)
    assert isinstance(info.value, PtcError)
