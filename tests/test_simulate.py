"""simulate.py: the closed loop, its input checks and the DivergenceGuard."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ptc_ndof
from ptc_ndof import PlantParams, Result, Scenario
from ptc_ndof.controllers import make_controller
from ptc_ndof.errors import ParameterError, ShapeError, SimulationDiverged
from ptc_ndof.simulation.loop import DivergenceGuard


def test_lower_level_api_validates_too(two_link):
    from ptc_ndof.plant import Plant
    from ptc_ndof.simulation.loop import DivergenceGuard, simulate

    nominal = two_link.scaled(1.8)
    with pytest.raises(ParameterError, match="dt must be"):
        make_controller("ptc-rlc", nominal, dt="0.001")
    with pytest.raises(ParameterError, match="dt must be a finite number"):
        Plant(two_link, PlantParams(), "0.001")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="must be a PlantParams"):
        Plant(two_link, {"noise_q": 1.0}, 1e-3)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="guard max_velocity must be a number > 0"):
        DivergenceGuard(max_velocity=0.0)
    with pytest.raises(ParameterError, match="check_every must be an integer"):
        DivergenceGuard(check_every=0)
    controller = make_controller("ptc-rlc", nominal)
    plant = Plant(two_link, PlantParams(), 1e-3)
    reference = ptc_ndof.make_reference("sine", two_link)
    with pytest.raises(ShapeError, match="expected q0 \\(2,\\) and v0 \\(2,\\)"):
        simulate(controller, plant, reference, duration=0.01, q0=np.zeros(3), v0=np.zeros(2))
    with pytest.raises(ParameterError, match="initial state must be numbers"):
        simulate(controller, plant, reference, duration=0.01, q0=["a", "b"], v0=np.zeros(2))
    with pytest.raises(ParameterError, match="duration must be"):
        simulate(controller, plant, reference, duration="1", q0=np.zeros(2), v0=np.zeros(2))
    with pytest.raises(ParameterError, match=r"plant dt = 0\.002 s differ"):
        simulate(
            controller,
            Plant(two_link, PlantParams(), 2e-3),
            reference,
            duration=0.01,
            q0=np.zeros(2),
            v0=np.zeros(2),
        )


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
    exc = _diverge(duration=2.0, guard=DivergenceGuard(max_velocity=0.5, check_every=check_every))
    assert exc.what == "v"
    assert np.max(np.abs(exc.result.v)) <= 0.5  # stopped at the first sample beyond
    exc_error = _diverge(duration=1.0, guard=DivergenceGuard(max_error=0.3))
    assert exc_error.what == "e1" and exc_error.t == 0.0
    assert exc.t == pytest.approx(_first_time_beyond(0.5), abs=1e-12)


def _first_time_beyond(v_bound: float) -> float:
    result = Scenario(duration=2.0).run()
    return float(result.t[np.argmax(np.any(np.abs(result.v) > v_bound, axis=1))])
