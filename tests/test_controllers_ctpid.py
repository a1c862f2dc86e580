"""CT-PID: the law, integral action against a constant disturbance, anti-windup, inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof.controllers.ctpd import CTPD
from ptc_ndof.controllers.ctpid import CTPID
from ptc_ndof.errors import ParameterError, PtcError, ShapeError
from ptc_ndof.plant import Plant, PlantParams
from ptc_ndof.simulation.loop import simulate
from ptc_ndof.simulation.references import make_reference


@pytest.fixture(scope="module")
def two_link():
    return ptc_ndof.load_robot("two-link")


def test_law_is_rnea_of_pid_acceleration(two_link):
    c = CTPID.build(two_link, kp=50.0, ki=[30.0, 40.0], kd=7.0, integral_limit=math.inf)
    q, v = np.array([0.1, -0.2]), np.array([0.3, 0.4])
    q_ref, v_ref, a_ref = np.array([0.5, 0.1]), np.array([-0.1, 0.2]), np.array([1.0, -1.0])
    e1, e2 = q_ref - q, v_ref - v
    tau0 = c.step(0.0, q, v, q_ref, v_ref, a_ref)  # z_0 = 0: CT-PD
    ctpd = CTPD.build(two_link, kp=50.0, kd=7.0)
    np.testing.assert_allclose(tau0, ctpd.step(0.0, q, v, q_ref, v_ref, a_ref), atol=1e-12)
    np.testing.assert_allclose(c.z, 1e-3 * e1)
    tau1 = c.step(1e-3, q, v, q_ref, v_ref, a_ref)
    u = a_ref + 50.0 * e1 + np.array([30.0, 40.0]) * 1e-3 * e1 + 7.0 * e2
    np.testing.assert_allclose(tau1, c.nominal.torque(q, v, u), atol=1e-12)
    np.testing.assert_allclose(c.e1, e1)


def _hold(robot, controller, duration=5.0):
    """Hold a step target against 1.8× nominal masses and a constant 3 N·m disturbance."""
    plant = Plant(
        robot,
        PlantParams(viscous=0.0, coulomb=0.0, amplitude=3.0, omega=0.0, phase_step=math.pi / 2),
        1e-3,
    )
    ref = make_reference("step", robot)
    return simulate(
        controller, plant, ref, duration=duration, q0=np.array([0.5, 0.5]), v0=np.zeros(2)
    )


def test_integral_action_removes_the_steady_error_ctpd_leaves(two_link):
    nominal = two_link.scaled(1.8)
    pd = _hold(two_link, CTPD.build(nominal))
    pid = _hold(two_link, CTPID.build(nominal, integral_limit=2.0))
    e_pd, e_pid = pd.error_norm[-1], pid.error_norm[-1]
    assert e_pd > 1e-2  # CT-PD settles off target
    assert e_pid < 1e-3 * 5 and e_pid < 0.05 * e_pd


def test_integral_clamp_bounds_the_state(two_link):
    c = CTPID.build(two_link, integral_limit=[0.01, 0.02])
    for k in range(100):
        c.step(k * 1e-3, np.zeros(2), np.zeros(2), np.array([1.0, -1.0]), np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(c.z, [0.01, -0.02])
    c.reset()
    assert not c.z.any()


def test_conditional_integration_freezes_a_saturated_joint(two_link):
    c = CTPID.build(two_link, torque_limit=[1.0, 1e3], integral_limit=math.inf)
    # joint 0 far below its target: τ_0 saturates positive with e1_0 > 0 → no integration;
    # joint 1 (a large limit) does not saturate and integrates.
    q, q_ref = np.array([0.0, 0.0]), np.array([2.0, 1e-4])
    for k in range(10):
        tau = c.step(k * 1e-3, q, np.zeros(2), q_ref, np.zeros(2), np.zeros(2))
        assert abs(tau[0]) <= 1.0
    assert tau[0] == pytest.approx(1.0)
    assert c.z[0] == 0.0
    assert c.z[1] > 0.0


@pytest.mark.parametrize(
    "overrides, error",
    [
        ({"ki": -1.0}, ParameterError),
        ({"ki": "10"}, ParameterError),
        ({"kp": [1.0, 2.0, 3.0]}, ShapeError),
        ({"integral_limit": 0.0}, ParameterError),
        ({"integral_limit": -1.0}, ParameterError),
        ({"torque_limit": 0.0}, ParameterError),
        ({"torque_limit": [1.0]}, ShapeError),
        ({"dt": 0.0}, ParameterError),
        ({"Ki": 1.0}, ParameterError),
    ],
)
def test_bad_inputs(two_link, overrides, error):
    with pytest.raises(error) as info:
        CTPID.build(two_link, **overrides)
    assert isinstance(info.value, PtcError)
