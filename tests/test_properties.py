"""Property-based tests (hypothesis): invariants that must hold for every state and parameter.

- norm projection: ‖W_a,i‖ ≤ W̄ and ‖w_c,i‖ ≤ W̄ after every update, even with huge s or τ;
- the nominal torque map: rnea0(q, v, u) = M0(q) u + C0(q, v) v + G0(q) (CRBA + NLE);
- continuity: u_rob is Lipschitz in s on bounded sets (around s = 0 too), the surface is
  continuous in its arguments and K0 vanishes at the phase boundaries 2h and 3h;
- the delay buffer interpolates x(t - h) exactly on linear signals when h/dt is fractional.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import ptc_ndof
from ptc_ndof.controllers.base import NominalModel
from ptc_ndof.laws.actor import Actor
from ptc_ndof.laws.critic import Critic
from ptc_ndof.laws.rbf import grid_centres
from ptc_ndof.laws.reaching import reaching_law
from ptc_ndof.laws.surface import DelayBuffer, DelayGain, sliding_surface

SETTINGS = settings(
    max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

finite = st.floats(min_value=-1e12, max_value=1e12, allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False)


def _row_norms(W: np.ndarray) -> np.ndarray:
    return np.sqrt(np.sum(W * W, axis=1))


# -- norm projection ---------------------------------------------------------------------


@SETTINGS
@given(
    n=st.integers(1, 7),
    W_bar=positive,
    eta=st.floats(1e-3, 1e9),
    steps=st.integers(1, 20),
    data=st.data(),
)
def test_actor_weights_stay_in_the_ball(n, W_bar, eta, steps, data):
    actor = Actor(n, grid_centres(5, 2), 0.4, eta, W_bar)
    for _ in range(steps):
        z = data.draw(arrays(float, (n, 2), elements=st.floats(-1.5, 1.5)))
        s = data.draw(arrays(float, n, elements=finite))  # up to 1e12: the step overshoots
        psi = actor.features(z)
        actor.update(s, psi, 1e-3)
        assert np.all(_row_norms(actor.W) <= W_bar * (1 + 1e-12))
        assert np.all(np.isfinite(actor.W))


@SETTINGS
@given(
    n=st.integers(1, 7),
    W_bar=positive,
    eta=st.floats(1e-3, 1e9),
    steps=st.integers(1, 20),
    data=st.data(),
)
def test_critic_weights_stay_in_the_ball(n, W_bar, eta, steps, data):
    critic = Critic(n, np.linspace(-1, 1, 5), 0.4, eta, W_bar)
    for _ in range(steps):
        e1 = data.draw(arrays(float, n, elements=st.floats(-2, 2)))
        e2 = data.draw(arrays(float, n, elements=st.floats(-1e6, 1e6)))
        tau = data.draw(arrays(float, n, elements=st.floats(-1e9, 1e9)))  # huge utility
        _, residual = critic.update(e1, e2, tau, 1e-3)
        assert np.all(_row_norms(critic.w) <= W_bar * (1 + 1e-12))
        assert np.all(np.isfinite(critic.w)) and np.all(np.isfinite(residual))


_controllers: dict[tuple[float, float], ptc_ndof.Controller] = {}


def _controller(two_link: ptc_ndof.Robot, W_bar: float, a: float) -> ptc_ndof.Controller:
    """PTC-RLC (default backend) with a huge learning rate; ``a`` scales s = e2 + a e1."""
    key = (W_bar, a)
    if key not in _controllers:
        _controllers[key] = ptc_ndof.make_controller(
            "ptc-rlc", two_link.scaled(1.8), W_bar=W_bar, eta_a=1e7, eta_c=1e7, a=a
        )
    return _controllers[key]


@SETTINGS
@given(
    W_bar=st.sampled_from([0.5, 50.0]),
    a=st.sampled_from([1.5, 1e4]),
    steps=st.integers(1, 15),
    data=st.data(),
)
def test_controller_weights_stay_in_the_ball_at_every_step(two_link, W_bar, a, steps, data):
    """The whole control step (the fast path, if any): random states, |s| up to ~2e4."""
    controller = _controller(two_link, W_bar, a)
    controller.reset()
    state = arrays(float, 2, elements=st.floats(-1.0, 1.0))
    for k in range(steps):
        q, v, q_ref, v_ref, a_ref = (data.draw(state) for _ in range(5))
        tau = controller.step(k * 1e-3, q, v, q_ref, v_ref, a_ref)
        assert np.all(np.isfinite(tau))
        assert np.all(_row_norms(controller.actor.W) <= W_bar * (1 + 1e-12))
        assert np.all(_row_norms(controller.critic.w) <= W_bar * (1 + 1e-12))
        if a > 1e3 and np.max(np.abs(q_ref - q)) > 0.1:
            assert np.max(np.abs(controller.s)) > 500  # the huge-s regime is reached


# -- the nominal torque map --------------------------------------------------------------


@pytest.fixture(scope="module")
def robots() -> dict[str, ptc_ndof.Robot]:
    return {"two-link": ptc_ndof.load_robot("two-link"), "panda": ptc_ndof.load_robot("panda")}


@SETTINGS
@given(name=st.sampled_from(["two-link", "panda"]), scale=st.floats(0.2, 5.0), data=st.data())
def test_rnea_equals_crba_times_u_plus_nonlinear_effects(robots, name, scale, data):
    robot = robots[name].scaled(scale)
    model, n = robot.model, robot.nv
    lo, hi = robot.position_limits
    lo, hi = np.maximum(lo, -math.pi), np.minimum(hi, math.pi)
    unit = data.draw(arrays(float, n, elements=st.floats(0.0, 1.0)))
    q = lo + unit * (hi - lo)
    v = data.draw(arrays(float, n, elements=st.floats(-5.0, 5.0)))
    u = data.draw(arrays(float, n, elements=st.floats(-50.0, 50.0)))
    tau = NominalModel(robot).torque(q, v, u)
    data0 = model.createData()
    M = pin.crba(model, data0, q)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    expected = M @ u + pin.nonLinearEffects(model, data0, q, v)
    np.testing.assert_allclose(tau, expected, rtol=1e-9, atol=1e-9 * (1 + np.abs(expected).max()))
    # the nominal model scales M, C and G together (robot.scaled)
    tau_true = NominalModel(robots[name]).torque(q, v, u)
    np.testing.assert_allclose(tau, scale * tau_true, rtol=1e-9, atol=1e-9)


# -- continuity of the reaching law and the surface ---------------------------------------


def _lipschitz_bound(S: float, k: float, lam: float, mu: float, eps: float) -> float:
    """Upper bound of |d u_rob / d s| on |s| ≤ S (derivation in the test docstring)."""
    x_log_x = max(1.0 / math.e, S * math.log(S) if S > 1 else 0.0)
    return (
        k * max(1.0, S) ** (lam / mu) * (2 * lam * x_log_x + lam / (2 * math.sqrt(mu)) + 1.0 / eps)
    )


@SETTINGS
@given(
    s=st.floats(-10.0, 10.0),
    delta=st.floats(-1e-4, 1e-4),
    k=st.floats(0.1, 100.0),
    lam=st.floats(0.1, 10.0),
    mu=st.floats(0.1, 5.0),
    eps=st.floats(1e-3, 1.0),
)
def test_reaching_law_is_lipschitz_in_s(s, delta, k, lam, mu, eps):
    """u_rob = k |s|^p(s) sat(s/ϵ), p = λ s²/(1 + μ s²), is continuous (also at s = 0, where
    |s|^p → 1) with |u'| ≤ k max(1,S)^(λ/μ) (2λ max(1/e, S ln S) + λ/(2√μ) + 1/ϵ) on |s| ≤ S:
    |s|^p (|p'| |ln|s|| + p/|s|) + |s|^p/ϵ with |p'| ≤ 2λ|s|, p/|s| ≤ λ/(2√μ), |x ln x| ≤ 1/e
    on (0, 1]. A sign(s) in place of sat(s/ϵ) would break it at s = 0."""
    a, b = np.array([s]), np.array([s + delta])
    du = abs(float(reaching_law(b, k, lam, mu, eps)[0] - reaching_law(a, k, lam, mu, eps)[0]))
    assert du <= _lipschitz_bound(abs(s) + abs(delta), k, lam, mu, eps) * abs(delta) * (1 + 1e-9)


@SETTINGS
@given(
    s=st.floats(-1e-3, 1e-3),
    k=st.floats(0.1, 100.0),
    lam=st.floats(0.1, 10.0),
    mu=st.floats(0.1, 5.0),
    eps=st.floats(1e-2, 1.0),
)
def test_reaching_law_is_odd_and_linear_near_zero(s, k, lam, mu, eps):
    u = float(reaching_law(np.array([s]), k, lam, mu, eps)[0])
    assert float(reaching_law(np.array([-s]), k, lam, mu, eps)[0]) == pytest.approx(-u)
    # |s|^p = exp(p ln|s|) → 1 as s → 0: u_rob ≈ k s / ϵ inside the boundary layer
    assert u == pytest.approx(k * s / eps, rel=1e-4, abs=1e-300)


@SETTINGS
@given(
    e1=arrays(float, 3, elements=st.floats(-10, 10)),
    e2=arrays(float, 3, elements=st.floats(-10, 10)),
    e1_d=arrays(float, 3, elements=st.floats(-10, 10)),
    d=arrays(float, 3, elements=st.floats(-1e-6, 1e-6)),
    a=st.floats(0.1, 10.0),
    K0=st.floats(0.0, 100.0),
)
def test_surface_is_continuous_in_the_errors(e1, e2, e1_d, d, a, K0):
    s = sliding_surface(e1, e2, e1_d, a, K0)
    shifted = sliding_surface(e1 + d, e2 + d, e1_d + d, a, K0)
    assert np.all(np.abs(shifted - s) <= (1 + a + K0) * np.abs(d) * (1 + 1e-9) + 1e-12)


_gains: dict[tuple[float, float], DelayGain] = {}


@SETTINGS
@given(
    Tc=st.sampled_from([1.0, 4.5, 10.0]), a=st.sampled_from([0.5, 1.5, 5.0]), x=st.floats(-1.0, 1.0)
)
def test_delayed_gain_vanishes_smoothly_at_the_phase_boundaries(Tc, a, x):
    """K0 and K0' tend to 0 at t = 2h and t = 3h (the bump is flat to every order there), so
    s and u_eq do not jump when the forced-convergence phase starts or ends."""
    if (Tc, a) not in _gains:  # building one costs its quadrature: a few combinations
        _gains[(Tc, a)] = DelayGain(Tc, a)
    gain = _gains[(Tc, a)]
    h = gain.h
    peak = float(np.max(gain.K0(np.linspace(2 * h, 3 * h, 2001))))
    for boundary in (2 * h, 3 * h):
        K0, K0_dot = gain.K0_and_dot(boundary + x * 1e-4 * h)
        assert 0.0 <= K0 < 1e-100 * peak and abs(K0_dot) < 1e-100 * peak / h


@SETTINGS
@given(dt=st.floats(1e-4, 2e-3), ratio=st.floats(2.0, 500.0), slope=st.floats(-5.0, 5.0))
def test_delay_buffer_interpolates_fractional_delays_exactly_on_linear_signals(dt, ratio, slope):
    """h/dt need not be an integer: x(t - h) is interpolated linearly between the two samples
    around it, which is exact for a linear signal (and x = 0 before t = 0)."""
    h = ratio * dt
    buffer = DelayBuffer(2, h, dt)
    assert buffer.lag + buffer.frac == pytest.approx(ratio, rel=1e-9)
    for k in range(int(ratio) + 40):
        t = k * dt
        delayed = buffer.delayed()
        past = t - h
        if past >= 0:
            expected = slope * past * np.array([1.0, 2.0])
            np.testing.assert_allclose(delayed, expected, rtol=1e-9, atol=1e-12 * (1 + t))
        elif past <= -dt:
            np.testing.assert_array_equal(delayed, 0.0)
        buffer.push(slope * t * np.array([1.0, 2.0]))
