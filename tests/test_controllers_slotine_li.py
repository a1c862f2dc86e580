"""Slotine–Li: the passivity regressor, its reduction to computed torque, adaptation, inputs."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ptc_ndof
from ptc_ndof.controllers.slotine_li import SlotineLi
from ptc_ndof.errors import ParameterError, PtcError, ShapeError
from ptc_ndof.laws.regressor import (
    SlotineLiRegressor,
    from_pseudo_inertia,
    inertial_parameters,
    pseudo_inertia,
)
from ptc_ndof.plant import Plant, PlantParams
from ptc_ndof.simulation.loop import simulate
from ptc_ndof.simulation.references import make_reference


@pytest.fixture(scope="module")
def two_link():
    return ptc_ndof.load_robot("two-link")


@pytest.fixture(scope="module")
def panda():
    return ptc_ndof.load_robot("panda")


def _dynamics(robot, q, v, v_r, a_r):
    """M a_r + C(q, v) v_r + g from crba / computeCoriolisMatrix / computeGeneralizedGravity."""
    model, data = robot.model, robot.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    C = pin.computeCoriolisMatrix(model, data, q, v).copy()
    g = pin.computeGeneralizedGravity(model, data, q)
    return M @ a_r + C @ v_r + g, M, C, g


@pytest.mark.parametrize("name", ["two-link", "panda"])
def test_regressor_is_M_ar_plus_C_v_vr_plus_g(name, two_link, panda):
    robot = two_link if name == "two-link" else panda
    reg = SlotineLiRegressor(robot)
    theta = inertial_parameters(robot)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = pin.randomConfiguration(robot.model) if name == "panda" else rng.uniform(-3, 3, 2)
        v, v_r, a_r = (rng.standard_normal(robot.nv) for _ in range(3))
        expected, *_ = _dynamics(robot, q, v, v_r, a_r)
        np.testing.assert_allclose(
            reg(q, v, v_r, a_r) @ theta, expected, atol=1e-10 * (1 + np.abs(expected).max())
        )
        # C(q, v) v_r differs from C(q, v_r) v_r: the two velocities are really distinct
        assert not np.allclose(reg(q, v, v_r, a_r) @ theta, reg(q, v_r, v_r, a_r) @ theta)


def test_friction_columns(two_link):
    reg = SlotineLiRegressor(two_link, friction=True, friction_eps=0.1)
    assert reg.n_params == 20 + 4
    v = np.array([0.3, -2.0])
    Y = reg(np.zeros(2), v, np.ones(2), np.zeros(2))
    np.testing.assert_allclose(Y[:, 20:22], np.diag(v))
    np.testing.assert_allclose(Y[:, 22:24], np.diag(np.tanh(v / 0.1)))


def test_gamma_zero_with_true_parameters_is_computed_torque(panda):
    """θ̂(0) = θ, Γ = 0: τ = M a_r + C(q, v) v_r + g + K_D s exactly, θ̂ never moves."""
    c = SlotineLi.build(panda, gamma=0.0, lam=[3, 4, 5, 6, 7, 8, 9], kd=2.0, kd_units="torque")
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, q_ref = pin.randomConfiguration(panda.model), pin.randomConfiguration(panda.model)
        v, v_ref, a_ref = (rng.standard_normal(7) for _ in range(3))
        tau = c.step_unchecked(0.0, q, v, q_ref, v_ref, a_ref)  # the law at 5 unrelated states
        e1, e2 = q_ref - q, v_ref - v
        s = e2 + c.lam * e1
        expected, *_ = _dynamics(panda, q, v, v_ref + c.lam * e1, a_ref + c.lam * e2)
        np.testing.assert_allclose(tau, expected + 2.0 * s, atol=1e-10 * (1 + np.abs(tau).max()))
        np.testing.assert_allclose(c.s, s)
        np.testing.assert_allclose(c.e1, e1)
    np.testing.assert_array_equal(c.theta_hat, inertial_parameters(panda))


def test_theta0_is_the_nominal_models_and_kd_scales_with_home_inertia(two_link):
    nominal = two_link.scaled(1.8)
    c = SlotineLi.build(nominal, kd=5.0)
    np.testing.assert_allclose(c.theta0, 1.8 * inertial_parameters(two_link))
    np.testing.assert_allclose(c.K_D, 5.0 * np.diag(nominal.mass_matrix(nominal.q_home)))


def _ideal_run(robot, controller, duration):
    plant = Plant(robot, PlantParams(viscous=0.0, coulomb=0.0, amplitude=0.0), controller.params.dt)
    ref = make_reference("sine", robot)
    return simulate(
        controller, plant, ref, duration=duration, q0=np.array([0.5, 0.5]), v0=np.zeros(2)
    )


def test_adaptation_shrinks_the_parameter_error_in_excited_directions(two_link):
    """1.8× masses, Γ > 0: θ̂ − θ shrinks along the directions the reference excites.

    The excited directions are those of G = Σ Yᵀ Y over the second half of the run (the
    steady-state regressor); ‖θ̃‖_G is the RMS torque-prediction error along the trajectory.
    """
    nominal = two_link.scaled(1.8)
    c = SlotineLi.build(nominal, gamma=0.3)
    regressors: list[np.ndarray] = []
    regressor = c.regressor

    def recording(q, v, v_r, a_r):
        Y = regressor(q, v, v_r, a_r)
        regressors.append(Y.copy())
        return Y

    c.regressor = recording
    result = _ideal_run(two_link, c, 6.0)
    Y = np.array(regressors[len(regressors) // 2 :])
    gram = np.einsum("kij,kil->jl", Y, Y)
    theta = inertial_parameters(two_link)
    err0, err = c.theta0 - theta, c.theta_hat - theta
    assert np.sqrt(err @ gram @ err) < 0.2 * np.sqrt(err0 @ gram @ err0)
    lam, vec = np.linalg.eigh(gram)
    excited = vec[:, lam > 1e-2 * lam.max()]
    assert excited.shape[1] >= 3
    assert np.linalg.norm(excited.T @ err) < 0.2 * np.linalg.norm(excited.T @ err0)
    # and it tracks better than the same law with θ̂ frozen at the nominal values
    frozen = _ideal_run(two_link, SlotineLi.build(nominal, gamma=0.0), 6.0)
    assert ptc_ndof.simulation.metrics.ss_rms(
        result, 3.0
    ) < 0.2 * ptc_ndof.simulation.metrics.ss_rms(frozen, 3.0)


def test_reset_restores_theta0(two_link):
    c = SlotineLi.build(two_link.scaled(1.8), gamma=1.0)
    c.step(0.0, np.zeros(2), np.zeros(2), np.ones(2), np.ones(2), np.zeros(2))
    assert not np.allclose(c.theta_hat, c.theta0)
    c.reset()
    np.testing.assert_array_equal(c.theta_hat, c.theta0)
    assert not c.s.any()


def test_norm_projection_bounds_the_estimate(two_link):
    c = SlotineLi.build(two_link.scaled(1.8), gamma=100.0, projection="norm", norm_bound=0.05)
    rng = np.random.default_rng(1)
    for k in range(200):
        c.step(
            k * 1e-3,
            rng.uniform(-1, 1, 2),
            rng.standard_normal(2),
            rng.uniform(-1, 1, 2),
            rng.standard_normal(2),
            rng.standard_normal(2),
        )
        assert np.linalg.norm(c.theta_hat - c.theta0) <= 0.05 * np.linalg.norm(c.theta0) + 1e-12


def test_pseudo_inertia_matches_pinocchio_and_round_trips(panda):
    theta = inertial_parameters(panda)
    J = pseudo_inertia(theta)
    for i in range(1, panda.model.njoints):
        np.testing.assert_allclose(
            J[i - 1], panda.model.inertias[i].toPseudoInertia().toMatrix(), atol=1e-12
        )
    np.testing.assert_allclose(from_pseudo_inertia(J), theta, atol=1e-12)


def test_consistent_projection_keeps_bodies_physical(two_link):
    c = SlotineLi.build(two_link.scaled(1.8), gamma=200.0, projection="consistent", friction=True)
    rng = np.random.default_rng(2)
    for k in range(200):
        c.step(
            k * 1e-3,
            rng.uniform(-1, 1, 2),
            5 * rng.standard_normal(2),
            rng.uniform(-1, 1, 2),
            5 * rng.standard_normal(2),
            rng.standard_normal(2),
        )
        lam_min = np.linalg.eigvalsh(pseudo_inertia(c.theta_hat[:20]))[:, 0]
        assert np.all(lam_min >= c._floor - 1e-9)
        assert np.all(c.theta_hat[20:] >= 0.0)
    assert np.all(c._floor > 0)


@pytest.mark.parametrize(
    "overrides, error",
    [
        ({"gamma": [1.0, 2.0]}, ShapeError),
        ({"gamma": -1.0}, ParameterError),
        ({"gamma": "1"}, ParameterError),
        ({"lam": 0.0}, ParameterError),
        ({"kd": -1.0}, ParameterError),
        ({"projection": "box"}, ParameterError),
        ({"kd_units": "Nm"}, ParameterError),
        ({"gamma_scaling": 1}, ParameterError),
        ({"norm_bound": 0.0}, ParameterError),
        ({"consistency_margin": 1.0}, ParameterError),
        ({"friction": "yes"}, ParameterError),
        ({"friction_eps": 0}, ParameterError),
        ({"dt": -1e-3}, ParameterError),
        ({"Lambda": 3.0}, ParameterError),
    ],
)
def test_bad_inputs(two_link, overrides, error):
    with pytest.raises(error) as info:
        SlotineLi.build(two_link, **overrides)
    assert isinstance(info.value, PtcError)


def test_frozen_fast_path_equals_the_regressor_form(panda):
    """Γ = 0 uses two RNEAs instead of Y θ̂; both give the same torque."""
    nominal = panda.scaled(1.8)
    frozen = SlotineLi.build(nominal, gamma=0.0)
    reg = SlotineLiRegressor(nominal)
    rng = np.random.default_rng(5)
    q = pin.randomConfiguration(nominal.model)
    v, v_r, a_r = (rng.standard_normal(7) for _ in range(3))
    np.testing.assert_allclose(
        reg.torque(q, v, v_r, a_r), reg(q, v, v_r, a_r) @ frozen.theta0, atol=1e-10
    )


def test_registered_with_traits():
    from ptc_ndof.controllers import CONTROLLERS
    from ptc_ndof.controllers.ctpid import CTPID
    from ptc_ndof.controllers.ptsmc import PTSMC

    assert CONTROLLERS["slotine-li"] is SlotineLi and SlotineLi.has_sliding_surface
    assert CONTROLLERS["ctpid"] is CTPID and not CTPID.takes_Tc
    assert CONTROLLERS["ptsmc"] is PTSMC and PTSMC.takes_Tc
    assert not any(c.uses_reaching_law for c in (SlotineLi, CTPID, PTSMC))


def test_scenario_runs_slotine_li_by_name():
    result = ptc_ndof.Scenario(controller="slotine-li", duration=0.2).run()
    assert result.meta["params"]["controller"] == "slotine-li"
    assert np.all(np.isfinite(result.error_norm))
