"""The predefined-time delayed surface: bump derivatives, W, the delay buffer and Lemma 2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ptc_ndof.errors import ParameterError
from ptc_ndof.laws.surface import DelayBuffer, DelayGain, equivalent_control, sliding_surface


@pytest.mark.parametrize(("Tc", "a", "Mb"), [(4.5, 1.5, 1.0), (1.0, 1.5, 1.0), (3.0, 0.5, 2.0)])
def test_K_dot_matches_finite_differences(Tc, a, Mb):
    g = DelayGain(Tc, a, Mb)
    t = np.linspace(g.h * 1.05, 2 * g.h * 0.95, 41)
    eps = 1e-6 * g.h
    fd = (g.K(t + eps) - g.K(t - eps)) / (2 * eps)
    np.testing.assert_allclose(g.K_dot(t), fd, rtol=1e-6, atol=1e-9 * np.max(np.abs(fd)))
    fd0 = (g.K0(t + g.h + eps) - g.K0(t + g.h - eps)) / (2 * eps)
    np.testing.assert_allclose(g.K0_dot(t + g.h), fd0, rtol=1e-6, atol=1e-9 * np.max(np.abs(fd0)))


def test_R_dot_formula():
    """R' = R Mb (3h - 2t) / g² (the bump's own derivative, checked by finite differences)."""
    h, Mb = 1.5, 1.0
    t = np.linspace(h * 1.1, 2 * h * 0.9, 17)

    def R(x):
        return np.exp(-Mb / ((x - h) * (2 * h - x)))

    g = (t - h) * (2 * h - t)
    eps = 1e-7
    np.testing.assert_allclose(
        R(t) * Mb * (3 * h - 2 * t) / g**2, (R(t + eps) - R(t - eps)) / (2 * eps), rtol=1e-5
    )


def test_W_normalises_the_bump_integral():
    """W ∫ R e^{2aθ} dθ = 1, checked with an independent fine trapezoid rule."""
    g = DelayGain(4.5, 1.5)
    theta = np.linspace(g.h, 2 * g.h, 200_001)[1:-1]
    R = np.exp(-g.Mb / ((theta - g.h) * (2 * g.h - theta)))
    integral = np.trapezoid(R * np.exp(2 * g.a * theta), theta)
    assert math.exp(g.log_W) * integral == pytest.approx(1.0, rel=1e-6)


def test_K_vanishes_outside_its_window():
    g = DelayGain(4.5, 1.5)
    assert g.K(np.array([0.0, g.h, 2 * g.h, 2.5 * g.h])).tolist() == [0.0] * 4
    assert g.K0(np.array([0.5 * g.h, 1.5 * g.h, 2 * g.h, 3 * g.h, 4 * g.h])).tolist() == [0.0] * 5
    assert g.K0(2.5 * g.h) > 0


def run_on_manifold(Tc: float, dt: float, a: float = 1.5) -> float:
    """Euler-integrate e1' = -a e1 - K0(t) e1(t-h); return |e1(3h)| / |e1(h)|."""
    gain = DelayGain(Tc, a)
    h = gain.h
    buf = DelayBuffer(1, h, dt)
    x = np.array([1.0])
    steps = round(3 * h / dt)
    x_h = None
    for k in range(steps):
        t = k * dt
        if x_h is None and t >= h - 1e-12:
            x_h = abs(x[0])
        delayed = buf.delayed()
        buf.push(x)
        x = x + dt * (-a * x - float(gain.K0(t)) * delayed)
    return abs(x[0]) / x_h


@pytest.mark.parametrize("Tc", [4.5, 1.0])  # h/dt integer (1500) and fractional (333.3)
def test_delay_equation_converges_at_3h_and_improves_with_dt(Tc):
    coarse = run_on_manifold(Tc, 1e-3)
    fine = run_on_manifold(Tc, 1e-4)
    assert coarse < 1e-3
    assert fine < coarse / 5  # first-order scheme: ~10× smaller


def test_delay_buffer_returns_exact_and_interpolated_samples():
    dt = 0.01
    for h in (0.05, 0.0537):  # integer and fractional h/dt
        buf = DelayBuffer(2, h, dt)
        for k in range(40):
            t = k * dt
            delayed = buf.delayed()
            if t - h >= 0:  # x(t) = [t, 2t] is linear: interpolation is exact
                np.testing.assert_allclose(delayed, [t - h, 2 * (t - h)], atol=1e-12)
            else:
                assert np.all(np.abs(delayed) <= 2 * dt)  # zeros before t = 0 (partly blended)
            buf.push(np.array([t, 2 * t]))
        buf.reset()
        assert np.all(buf.delayed() == 0)


@pytest.mark.parametrize(("h", "dt"), [(0.1, 0.0), (0.1, -1e-3), (0.1, 0.2), (0.1, float("nan"))])
def test_delay_buffer_rejects_bad_dt(h, dt):
    with pytest.raises(ParameterError):
        DelayBuffer(2, h, dt)


def test_surface_and_equivalent_control_formulas():
    e1, e2 = np.array([0.1, -0.2]), np.array([0.3, 0.4])
    e1d, e2d = np.array([0.05, 0.01]), np.array([-0.1, 0.2])
    s = sliding_surface(e1, e2, e1d, 1.5, 2.0)
    np.testing.assert_allclose(s, e2 + 1.5 * e1 + 2.0 * e1d)
    u = equivalent_control(np.array([1.0, 2.0]), e2, e1d, e2d, 1.5, 2.0, 3.0)
    np.testing.assert_allclose(u, [1.0, 2.0] + 1.5 * e2 + 2.0 * e2d + 3.0 * e1d)


@pytest.mark.parametrize("bad", [{"Tc": 0.0}, {"Tc": -1.0}, {"a": 0.0}, {"Mb": float("inf")}])
def test_delay_gain_rejects_bad_parameters(bad):
    with pytest.raises(ParameterError):
        DelayGain(**{"Tc": 4.5, "a": 1.5, **bad})
