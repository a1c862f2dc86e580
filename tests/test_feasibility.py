"""The pre-run feasibility check: torque the reference needs vs the effort limits."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from ptc_ndof import Scenario, metrics
from ptc_ndof.cli import main
from ptc_ndof.design.feasibility import check_plant, check_scenario, warn_if_infeasible
from ptc_ndof.errors import FeasibilityWarning, PtcWarning

pytest.importorskip("example_robot_data")


@pytest.fixture(scope="module")
def bravo() -> Scenario:
    return Scenario(robot="bravo7_no_ee", duration=0.5)


def test_bravo7_needs_more_than_its_9_Nm(bravo: Scenario) -> None:
    report = check_scenario(bravo)
    assert not report.feasible
    names = report.joint_names
    short = [names[i] for i in np.flatnonzero(report.torque_short)]
    assert short == ["joint2"]
    i = names.index("joint2")
    assert report.effort_limit[i] == pytest.approx(9.0)
    assert 10.0 < report.torque_needed[i] < 15.0  # gravity of a 7.5 kg arm + disturbance bound
    message = report.message()
    assert message is not None and "\n" not in message
    assert "joint 'joint2' needs" in message and "effort limit is 9 N·m" in message


def test_infeasible_run_warns_and_says_so_in_meta_and_metrics(bravo: Scenario) -> None:
    assert issubclass(FeasibilityWarning, PtcWarning)
    with pytest.warns(FeasibilityWarning, match="joint 'joint2' needs"):
        result = bravo.run()
    assert result.meta["feasibility"]["feasible"] is False
    assert metrics.feasible(result) == 0.0
    assert metrics.summary(result)["feasible"] == 0.0


def test_cli_warns_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "--quiet", "--robot", "bravo7_no_ee", "--duration", "0.2"]) == 0
    lines = [x for x in capsys.readouterr().err.splitlines() if "FeasibilityWarning" in x]
    assert len(lines) == 1 and "joint 'joint2'" in lines[0] and "9 N·m" in lines[0]


@pytest.mark.parametrize("robot", ["two-link", "panda"])
def test_feasible_tasks_do_not_warn(robot: str) -> None:
    scenario = Scenario(robot=robot, duration=0.2)
    report = check_scenario(scenario)
    assert report.feasible and report.message() is None
    assert np.all(report.torque_needed < report.effort_limit)
    with warnings.catch_warnings():
        warnings.simplefilter("error", FeasibilityWarning)
        assert warn_if_infeasible(report)
        result = scenario.run()
    assert result.meta["feasibility"]["feasible"] is True
    assert metrics.feasible(result) == 1.0


def test_a_fast_reference_breaks_the_velocity_limit() -> None:
    built = Scenario(robot="two-link", duration=1.0).build()

    class Fast:
        def sample(self, t: np.ndarray) -> tuple[np.ndarray, ...]:
            w = 50.0  # rad/s: |v| = 50 > the URDF's 20 rad/s
            arg = np.outer(t, [w, w])
            return np.sin(arg), w * np.cos(arg), -w * w * np.sin(arg)

    report = check_plant(built.plant, Fast(), 1.0)  # type: ignore[arg-type]
    assert report.velocity_short.all() and not report.feasible
    assert "velocity limit is 20 rad/s" in (report.message() or "")


def test_unchecked_result_has_nan_feasible() -> None:
    from ptc_ndof.simulation.result import Result

    z = np.zeros((3, 2))
    r = Result(
        t=np.arange(3) * 1e-3,
        q=z,
        v=z,
        tau=z,
        q_ref=z,
        v_ref=z,
        e1=z,
        s=z,
        l_hat=z,
        J_hat=np.zeros(3),
        bellman=z,
        step_time=np.zeros(3),
        meta={},
    )
    assert np.isnan(metrics.feasible(r))
