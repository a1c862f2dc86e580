"""Result save/load and the metrics on synthetic runs with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from ptc_ndof import metrics
from ptc_ndof.errors import ResultFileError
from ptc_ndof.result import ARRAYS, Result


def synthetic(T: int = 2001, dt: float = 0.01, n: int = 2) -> Result:
    t = np.arange(T) * dt
    e1 = np.stack([0.1 * np.exp(-t), -0.2 * np.exp(-2 * t)], axis=1)[:, :n]
    tau = np.stack([np.sin(t), np.cos(t)], axis=1)[:, :n]
    zeros = np.zeros((T, n))
    return Result(t=t, q=-e1, v=zeros, tau=tau, q_ref=zeros, v_ref=zeros, e1=e1, s=zeros,
                  l_hat=zeros, J_hat=np.zeros(T), bellman=zeros, step_time=np.full(T, 2e-6),
                  meta={"Tc": 1.0, "dt": dt})


def test_save_load_round_trip_is_exact(tmp_path):
    r = synthetic()
    r.meta["params"] = {"k": [9.9, 9.9], "name": "x"}
    path = r.save(tmp_path / "run.npz")
    back = Result.load(path)
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(back, name), getattr(r, name))
    assert back.meta == r.meta and back.equals(r)


def test_load_rejects_foreign_and_truncated_files(tmp_path):
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, x=np.zeros(3))
    with pytest.raises(ResultFileError, match="not a ptc_ndof result"):
        Result.load(foreign)
    good = synthetic().save(tmp_path / "good.npz")
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:200])
    with pytest.raises(ResultFileError):
        Result.load(truncated)
    with pytest.raises(ResultFileError, match="no result file"):
        Result.load(tmp_path / "missing.npz")


def test_error_metrics_on_known_signals():
    r = synthetic()
    t = r.t
    norm = np.sqrt((0.1 * np.exp(-t)) ** 2 + (0.2 * np.exp(-2 * t)) ** 2)
    win = t >= 10.0
    assert metrics.ss_rms(r) == pytest.approx(np.sqrt(np.mean(norm[win] ** 2)))
    assert metrics.ss_max(r) == pytest.approx(norm[win].max())
    assert metrics.e_at_Tc(r) == pytest.approx(norm[100])
    # ‖e1‖ decreases monotonically: it settles at the first sample below the band (≈ ln 10 s)
    assert metrics.settle_time(r, band=1e-2) == pytest.approx(t[np.argmax(norm < 1e-2)])
    assert 2.30 < metrics.settle_time(r, band=1e-2) < 2.40
    assert metrics.overshoot(r) == 0.0


def test_overshoot_sees_a_crossing():
    r = synthetic()
    r.e1[:, 0] = 0.5 * np.exp(-r.t) * np.cos(3 * r.t)  # crosses the target, first dip past it
    expected = np.max(-r.e1[r.t <= 1.0, 0])  # up to Tc = 1 s
    assert metrics.overshoot(r) == pytest.approx(expected)
    assert expected > 0.1


def test_torque_metrics():
    r = synthetic()
    duration = r.t[-1]
    tv = metrics.torque_tv(r, per_joint=True)
    np.testing.assert_allclose(tv, np.sum(np.abs(np.diff(r.tau, axis=0)), axis=0) / duration)
    assert metrics.peak_torque(r) == pytest.approx(1.0, abs=1e-4)
    assert metrics.chatter_index(r) < 1e-2  # a 0.16 Hz sine has no power above 5 Hz
    r.tau[:, 0] += 0.5 * (-1.0) ** np.arange(r.t.size)  # 50 Hz square wave: chattering
    # square-wave power 0.25 against 0.5 + 0.5 for the two unit sines: share 0.25 / 1.25
    assert metrics.chatter_index(r) == pytest.approx(0.2, abs=0.01)
    assert metrics.us_per_step(r) == pytest.approx(2.0)


def test_summary_has_the_cli_keys():
    from ptc_ndof.cli import JSON_KEYS

    assert set(JSON_KEYS) <= set(metrics.summary(synthetic()))
