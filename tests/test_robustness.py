"""Trust: sensors and actuators of the true plant, divergence, reproducibility, long runs and
the Lemma 1 gain certificate."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import ptc_ndof
from ptc_ndof import PlantParams, Result, Scenario, certify, metrics
from ptc_ndof.certify import uncertainty_residual
from ptc_ndof.cli import main
from ptc_ndof.errors import ParameterError, ResultFileError, SimulationDiverged
from ptc_ndof.plant import Plant
from ptc_ndof.simulate import DivergenceGuard

FREE = {"viscous": 0.0, "coulomb": 0.0, "amplitude": 0.0}
ROOT = Path(__file__).resolve().parents[1]


def _benchmark(name: str) -> Any:
    """Import benchmarks/<name>.py (not a package) so its functions can be tested."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses look their module up while the class is built
    spec.loader.exec_module(module)
    return module


# -- sensors and actuators of the plant ----------------------------------------------------

def _drive(plant: Plant, steps: int, tau: Any = None) -> tuple[np.ndarray, ...]:
    """Step the plant, returning measured q, v and the true q, v at each step (before it)."""
    rows = []
    for k in range(steps):
        q_m, v_m = plant.measured()
        rows.append((q_m.copy(), v_m.copy(), plant.q.copy(), plant.v.copy()))
        plant.step(np.zeros(plant.n) if tau is None else tau(k), k * plant.dt)
    return tuple(np.array(col) for col in zip(*rows, strict=True))


def test_sensor_noise_has_the_requested_statistics(two_link):
    plant = Plant(two_link, PlantParams(noise_q=[1e-3, 2e-3], noise_v=0.05, **FREE), 1e-3,
                  seed=3)
    plant.reset(np.array([0.3, 0.5]), np.zeros(2))
    q_m, v_m, q, v = _drive(plant, 4000)
    dq, dv = q_m - q, v_m - v
    np.testing.assert_allclose(dq.std(axis=0), [1e-3, 2e-3], rtol=0.05)
    np.testing.assert_allclose(dv.std(axis=0), [0.05, 0.05], rtol=0.05)
    assert np.all(np.abs(dq.mean(axis=0)) < 4 * np.array([1e-3, 2e-3]) / math.sqrt(4000))
    assert abs(np.corrcoef(dq[:, 0], dv[:, 0])[0, 1]) < 0.1  # independent draws


def test_noise_is_seeded_and_reset_restarts_it(two_link):
    params = PlantParams(noise_q=1e-3, noise_v=1e-2, **FREE)

    def first_samples(seed: int) -> np.ndarray:
        plant = Plant(two_link, params, 1e-3, seed=seed)
        out = []
        for _ in range(2):  # reset twice: the second run repeats the first exactly
            plant.reset(np.array([0.3, 0.5]), np.zeros(2))
            out.append(np.concatenate(_drive(plant, 50)[:2], axis=1))
        np.testing.assert_array_equal(out[0], out[1])
        return out[0]

    a, b, c = first_samples(7), first_samples(7), first_samples(8)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_measured_is_one_sample_per_step(two_link):
    plant = Plant(two_link, PlantParams(noise_q=1e-2, **FREE), 1e-3)
    plant.reset(np.array([0.3, 0.5]), np.zeros(2))
    first = plant.measured()[0].copy()
    np.testing.assert_array_equal(plant.measured()[0], first)  # no new draw without a step
    plant.step(np.zeros(2), 0.0)
    assert not np.array_equal(plant.measured()[0], first)


def test_ideal_sensors_report_the_exact_state(two_link):
    plant = Plant(two_link, PlantParams(), 1e-3)
    plant.reset(np.array([0.3, 0.5]), np.zeros(2))
    plant.step(np.ones(2), 0.0)
    q, v = plant.measured()
    assert plant.ideal_sensors and q is plant.q and v is plant.v


def test_velocity_filter_is_the_documented_first_order_lowpass(two_link):
    cutoff, dt = 20.0, 1e-3
    plant = Plant(two_link, PlantParams(velocity_cutoff=cutoff, **FREE), dt)
    beta = 1.0 - math.exp(-2.0 * math.pi * cutoff * dt)
    assert plant.filter_gain == pytest.approx(beta, rel=1e-15)
    plant.reset(np.array([0.3, 0.5]), np.zeros(2))
    _, v_m, _, v = _drive(plant, 800)  # the free double pendulum swings: v changes fast
    expected = np.zeros_like(v)
    expected[0] = v[0]
    for k in range(1, len(v)):
        expected[k] = expected[k - 1] + beta * (v[k] - expected[k - 1])
    np.testing.assert_allclose(v_m, expected, rtol=0, atol=1e-12)
    assert np.max(np.abs(v_m - v)) > 0.05  # it lags the true velocity


def test_velocity_filter_attenuates_white_noise(two_link):
    """White noise of std σ through y += β (x - y) has std σ sqrt(β / (2 - β))."""
    plant = Plant(two_link, PlantParams(noise_v=0.1, velocity_cutoff=10.0, **FREE), 1e-3,
                  seed=1)
    plant.reset(np.array([-math.pi / 2, 0.0]), np.zeros(2))  # hanging at rest: v stays 0
    _, v_m, _, v = _drive(plant, 6000)
    beta = plant.filter_gain
    np.testing.assert_allclose((v_m - v)[500:].std(axis=0), 0.1 * math.sqrt(beta / (2 - beta)),
                               rtol=0.15)


def test_control_delay_applies_the_command_of_m_steps_ago(two_link):
    m = 3
    plant = Plant(two_link, PlantParams(delay_steps=m, **FREE), 1e-3)
    for _ in range(2):  # the delay line is emptied by reset
        plant.reset(np.array([0.3, 0.5]), np.zeros(2))
        applied = []
        for k in range(10):
            plant.step(np.array([k + 1.0, -(k + 1.0)]), k * 1e-3)
            applied.append(plant.tau_applied.copy())
        applied = np.array(applied)
        np.testing.assert_array_equal(applied[:m], 0.0)
        np.testing.assert_array_equal(applied[m:, 0], np.arange(1, 11 - m))
        np.testing.assert_array_equal(applied[m:, 1], -np.arange(1, 11 - m))


def test_saturation_clips_the_delayed_torque(two_link):
    plant = Plant(two_link, PlantParams(torque_limit=[5.0, 2.0], delay_steps=1, **FREE), 1e-3)
    plant.reset(np.array([0.3, 0.5]), np.zeros(2))
    plant.step(np.array([100.0, -100.0]), 0.0)
    np.testing.assert_array_equal(plant.tau_applied, [0.0, 0.0])
    plant.step(np.array([1.0, 1.0]), 1e-3)
    np.testing.assert_array_equal(plant.tau_applied, [5.0, -2.0])
    urdf = Plant(two_link, PlantParams(saturate=True, **FREE), 1e-3)  # URDF effort: 200 N·m
    urdf.reset(np.array([0.3, 0.5]), np.zeros(2))
    urdf.step(np.array([500.0, 150.0]), 0.0)
    np.testing.assert_array_equal(urdf.tau_applied, [200.0, 150.0])


# -- PTC-RLC under each perturbation, two-link and panda -----------------------------------

def _perturbations(robot: str) -> dict[str, dict[str, Any]]:
    limit = 20.0 if robot == "two-link" else tuple(0.3 * ptc_ndof.load_robot(robot).effort_limit)
    return {
        "noise": {"noise_q": 1e-3, "noise_v": 1e-2},
        "noise+filter": {"noise_q": 1e-3, "noise_v": 1e-2, "velocity_cutoff": 50.0},
        "delay": {"delay_steps": 2},
        "saturation": {"torque_limit": limit},
    }


# robot: (duration s, window start s, bound on max ‖e1‖ in the window rad); measured maxima
# (nominal → worst perturbation): two-link 1.4e-2 → 1.7e-2, panda 6.4e-3 → 9.1e-3.
RUNS = {"two-link": (9.0, 7.0, 0.05), "panda": (5.0, 3.0, 0.03)}
_nominal: dict[str, Result] = {}


def _run(robot: str, plant: dict[str, Any]) -> Result:
    return Scenario(robot=robot, duration=RUNS[robot][0], plant=plant).run()


def _window_errors(result: Result, start: float) -> np.ndarray:
    return result.error_norm[result.t >= start]


@pytest.mark.parametrize("robot", list(RUNS))
@pytest.mark.parametrize("case", ["noise", "noise+filter", "delay", "saturation"])
def test_ptc_rlc_stays_bounded_under_sensor_and_actuator_effects(robot, case):
    _, start, bound = RUNS[robot]
    if robot not in _nominal:
        _nominal[robot] = _run(robot, {})
    nominal = _nominal[robot]
    result = _run(robot, _perturbations(robot)[case])
    assert result.meta["status"] == "complete"
    e, e0 = _window_errors(result, start), _window_errors(nominal, start)
    assert np.all(np.isfinite(result.tau)) and e.max() < bound
    rms, rms0 = np.sqrt(np.mean(e**2)), np.sqrt(np.mean(e0**2))
    assert rms < 2.0 * rms0  # measured ≤ 1.4×
    # the option acted: noise roughens the torque, a binding limit saturates, delay lags
    if "noise" in case:
        assert metrics.torque_tv(result) > 10 * metrics.torque_tv(nominal)
    if case == "saturation":
        assert metrics.saturation_fraction(result) > 0
    if case == "delay":
        assert not np.array_equal(result.tau, nominal.tau)


def test_degradation_report_script(tmp_path):
    """The benchmark behind the README table runs and prints one row per case."""
    module = _benchmark("robustness")
    rows = module.degradation("two-link", duration=3.0, window=2.0,
                              cases={"nominal": {}, "delay 1": {"delay_steps": 1}})
    assert [r["case"] for r in rows] == ["nominal", "delay 1"]
    assert rows[0]["ratio"] == 1.0 and rows[1]["status"] == "complete"
    table = module.markdown(rows)
    assert table.count("\n") == 3 and "| delay 1 |" in table


# -- divergence ------------------------------------------------------------------------------

def _diverge(**kwargs: Any) -> SimulationDiverged:
    guard = kwargs.pop("guard", DivergenceGuard())
    with pytest.raises(SimulationDiverged) as info:
        Scenario(**kwargs).run(guard=guard)
    return info.value


def _check_partial(exc: SimulationDiverged, tmp_path: Path) -> Result:
    partial = exc.result
    assert partial.meta["status"] == "diverged"
    assert partial.t.size == round(exc.t / partial.dt)  # up to the last good step
    for name in ("q", "v", "tau", "e1", "s", "l_hat"):
        assert np.all(np.isfinite(getattr(partial, name)))
    assert np.all(np.isfinite(exc.state["q"])) and np.all(np.isfinite(exc.state["v"]))
    loaded = Result.load(partial.save(tmp_path / "partial.npz"))
    assert loaded.equals(partial) and loaded.meta["status"] == "diverged"
    return partial


def test_huge_gain_with_tiny_boundary_layer_diverges_at_once(tmp_path):
    exc = _diverge(duration=2.0, controller_params={"k": 1e4, "eps": 1e-3})
    assert exc.what == "v" and exc.joint in (0, 1) and exc.t < 0.01
    assert "beyond the bound 1000" in str(exc) and "Lower the gains" in str(exc)
    _check_partial(exc, tmp_path)


def test_overconfident_nominal_model_diverges(tmp_path):
    exc = _diverge(duration=5.0, nominal_mass_scale=100.0)  # measured: t = 2.56 s
    assert 1.0 < exc.t < 5.0 and exc.what == "v"
    partial = _check_partial(exc, tmp_path)
    assert np.max(np.abs(partial.v)) <= 1e3


def test_reference_jump_diverges_right_after_the_jump(tmp_path):
    def jump(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.full(2, 0.0 if t < 1.0 else 50.0), np.zeros(2), np.zeros(2)

    exc = _diverge(duration=3.0, reference=jump)
    assert 1.0 <= exc.t < 1.1
    _check_partial(exc, tmp_path)


def test_non_finite_torque_is_caught_with_the_joint():
    def bad_input(e1: np.ndarray, e2: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        z = np.stack([e1, e2], axis=1)
        z[1] = np.nan
        return z

    exc = _diverge(duration=0.5, controller_params={"actor_input": bad_input})
    assert exc.t == 0.0 and exc.joint == 1 and "not finite" in str(exc)
    assert exc.what in ("tau", "l_hat") and exc.result.t.size == 0


@pytest.mark.parametrize("check_every", [1, 100])
def test_guard_bounds_are_configurable_and_exact(check_every):
    exc = _diverge(duration=2.0, guard=DivergenceGuard(max_velocity=0.5,
                                                       check_every=check_every))
    assert exc.what == "v"
    assert np.max(np.abs(exc.result.v)) <= 0.5  # stopped at the first sample beyond
    exc_error = _diverge(duration=1.0, guard=DivergenceGuard(max_error=0.3))
    assert exc_error.what == "e1" and exc_error.t == 0.0
    assert exc.t == pytest.approx(_first_time_beyond(0.5), abs=1e-12)


def _first_time_beyond(v_bound: float) -> float:
    result = Scenario(duration=2.0).run()
    return float(result.t[np.argmax(np.any(np.abs(result.v) > v_bound, axis=1))])


# -- reproducibility ------------------------------------------------------------------------

NOISY = {"noise_q": 1e-3, "noise_v": 1e-2, "velocity_cutoff": 50.0, "delay_steps": 1}


def test_same_parameters_and_seed_give_bit_identical_results():
    a = Scenario(duration=1.0, plant=NOISY, seed=11).run()
    b = Scenario(duration=1.0, plant=NOISY, seed=11).run()
    c = Scenario(duration=1.0, plant=NOISY, seed=12).run()
    assert a.equals(b)
    for name in ("q", "v", "tau", "e1", "s", "l_hat", "J_hat", "bellman"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert not np.array_equal(a.q, c.q)  # the seed reaches the noise
    assert a.meta["seed"] == 11 and c.meta["seed"] == 12


def test_result_records_parameters_version_seed_and_plant():
    result = Scenario(duration=0.2, plant=NOISY, seed=5, controller_params={"k": 12.0}).run()
    meta = result.meta
    assert meta["version"] == ptc_ndof.__version__
    assert meta["seed"] == 5 and meta["status"] == "complete"
    assert meta["params"]["controller"] == "ptc-rlc" and meta["params"]["k"] == 12.0
    assert meta["plant"]["noise_q"] == 1e-3 and meta["plant"]["delay_steps"] == 1
    assert meta["guard"] == {"max_velocity": 1e3, "max_error": 1e2, "check_every": 100}
    json.dumps(meta)  # plain data


def test_save_load_round_trips_exactly(tmp_path):
    result = Scenario(duration=0.5, plant=NOISY, seed=2).run()
    loaded = Result.load(result.save(tmp_path / "run"))
    assert loaded.equals(result)
    assert np.array_equal(loaded.step_time, result.step_time)
    for name in ("t", "q", "v", "tau", "e1", "s", "l_hat", "J_hat", "bellman"):
        assert getattr(loaded, name).dtype == getattr(result, name).dtype
    assert json.dumps(loaded.meta, sort_keys=True) == json.dumps(
        json.loads(json.dumps(result.meta)), sort_keys=True)


def test_bad_result_files_give_result_file_error(tmp_path):
    good = Scenario(duration=0.2).run().save(tmp_path / "good.npz")
    data = good.read_bytes()
    cases = {
        "truncated.npz": data[: len(data) // 2],
        "empty.npz": b"",
        "text.npz": b"not a zip file at all",
    }
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(ResultFileError, match="truncated or not an npz"):
            Result.load(tmp_path / name)
    np.savez(tmp_path / "foreign.npz", x=np.zeros(3))
    with pytest.raises(ResultFileError, match="is not a ptc_ndof result"):
        Result.load(tmp_path / "foreign.npz")
    with zipfile.ZipFile(good) as src, zipfile.ZipFile(tmp_path / "partial.npz", "w") as dst:
        for item in src.namelist():
            if item != "tau.npy":
                dst.writestr(item, src.read(item))
    with pytest.raises(ResultFileError, match=r"lacks arrays \['tau'\]"):
        Result.load(tmp_path / "partial.npz")
    with pytest.raises(ResultFileError, match="no result file"):
        Result.load(tmp_path / "missing.npz")


# -- long runs ------------------------------------------------------------------------------

def test_30_s_run_is_bounded_and_its_memory_flat():
    """Short version of benchmarks/long_run.py (600 s): untraced, RSS at 10, 20, 30 s."""
    report = _benchmark("long_run").long_run(30.0, checkpoints=3, trace=False)
    assert report.status == "complete" and len(report.checkpoints) == 3
    assert report.bounded(e1_bound=0.05)  # measured max ‖e1‖ after 10 s: 2.2e-2
    assert report.checkpoints[2].max_e1 < 1.5 * report.checkpoints[1].max_e1
    assert report.rss_unexplained < 4 * 2**20  # bytes beyond the log pages written


def test_no_python_level_allocation_grows_during_a_run():
    report = _benchmark("long_run").long_run(6.0, checkpoints=3, trace=True)
    assert report.traced_growth < 64 * 1024  # 4000 steps: < 16 bytes per step


# -- gain certificate -----------------------------------------------------------------------

def test_certificate_residual_matches_the_true_model():
    """l - l̂ read back from s' equals ABA_true(q, v, τ + d) - ABA_nominal(q, v, τ) - l̂."""
    scenario = Scenario(duration=4.0)
    built = scenario.build()
    result = scenario.run()
    t, residual = uncertainty_residual(result)
    plant, nominal = built.plant, built.nominal
    data0 = nominal.model.createData()
    truth = np.empty_like(residual)
    for k in range(t.size):
        q, v, tau = result.q[k], result.v[k], result.tau[k]
        a_true = pin.aba(plant.model, plant.data, q, v, tau + plant.disturbance(t[k], v))
        truth[k] = a_true - pin.aba(nominal.model, data0, q, v, tau) - result.l_hat[k]
    np.testing.assert_allclose(residual[100:], truth[100:], rtol=0, atol=0.05)
    assert np.max(np.abs(truth)) > 1.0  # a real signal, not two zeros agreeing
    cert = certify(result, t_start=1.0)
    np.testing.assert_allclose(cert.delta, np.abs(truth[t >= 1.0]).max(axis=0), atol=0.05)


def test_certificate_verdict_follows_lemma_1():
    result = Scenario(duration=6.0, controller_params={"k": [9.9, 30.0]}).run()
    cert = certify(result)
    factor = math.exp(3.0 / (2.0 * math.e))
    np.testing.assert_allclose(cert.threshold, cert.delta * factor)
    np.testing.assert_allclose(cert.margin, cert.k - cert.delta * factor)
    np.testing.assert_array_equal(cert.satisfied, cert.k > cert.delta * factor)
    assert cert.satisfied[1] and cert.k[1] == 30.0  # measured δ 11.8 rad/s²: 30 > 20.5
    assert cert.window == (pytest.approx(2.999), pytest.approx(5.998))  # second half
    text = str(cert)
    assert "Lemma 1 gain certificate" in text and "not a bound" in text
    assert text.count("\n") == 4  # title, header, two joints, verdict
    assert cert.to_dict()["holds"] == cert.holds


def test_certificate_needs_the_reaching_law_gains():
    ntsmc = Scenario(controller="ntsmc", duration=0.2).run()
    with pytest.raises(ParameterError, match="certify needs a run of ptc-rlc or baseline"):
        certify(ntsmc)
    bare = Scenario(duration=0.5).run()
    bare.meta = {}
    with pytest.raises(ParameterError, match="pass the gains explicitly"):
        certify(bare)
    cert = certify(bare, params={"k": 9.9, "lam": 3.0, "mu": 1.2, "eps": 0.05})
    assert cert.k.tolist() == [9.9, 9.9] and cert.joint_names == ["joint0", "joint1"]
    with pytest.raises(ParameterError, match="average must be an integer"):
        certify(bare, params={"k": 9.9, "lam": 3.0, "mu": 1.2, "eps": 0.05}, average=0)


def test_cli_run_certify_prints_the_certificate(capsys):
    assert main(["run", "--quiet", "--duration", "2", "--certify"]) == 0
    out = capsys.readouterr().out
    assert "Lemma 1 gain certificate (ptc-rlc" in out and "joint1" in out
    assert main(["run", "--quiet", "--duration", "2", "--certify", "--json"]) == 0
    cert = json.loads(capsys.readouterr().out)["certificate"]
    assert len(cert["delta"]) == 2 and isinstance(cert["holds"], bool)
