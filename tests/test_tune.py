"""ptc_ndof.tune: same best gains on serial and joblib for one seed, failed trials pruned,
never better-than-defaults lies, files written, bad inputs refused."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from ptc_ndof import Scenario
from ptc_ndof.cli import main
from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.studies.tune import tune
from ptc_ndof.studies.tune.objective import balanced

SHORT = Scenario(duration=1.5, Tc=1.0)


@pytest.fixture(scope="module")
def serial():
    return tune(SHORT, trials=4, backend="serial", n_jobs=2, seed=3)


def test_serial_and_joblib_find_the_same_gains(serial) -> None:
    parallel = tune(SHORT, trials=4, backend="processes", n_jobs=2, seed=3)
    assert parallel.params == serial.params
    assert parallel.objective == serial.objective
    cols = ["k", "lam", "objective"]
    np.testing.assert_array_equal(parallel.table[cols].to_numpy(), serial.table[cols].to_numpy())


def test_result_is_never_worse_than_the_defaults(serial) -> None:
    assert serial.objective <= serial.default_objective
    assert serial.default_objective == pytest.approx(
        balanced(serial.default_metrics, serial.default_metrics)
    )
    assert len(serial.table) == 4 and serial.meta["window_start"] == 1.0
    assert serial.params["reach_slope"] == pytest.approx(1 / 1.8e-3, rel=1e-9)  # the guard
    # the best trial's metrics are those of rerunning the tuned scenario
    again = serial.scenario.with_params(duration=1.5).run()
    from ptc_ndof import metrics

    assert metrics.ss_rms(again, 1.0) == pytest.approx(serial.metrics["ss_rms"], rel=1e-9)


def test_diverging_trials_are_pruned_not_raised() -> None:
    found = tune(
        SHORT,
        trials=3,
        backend="serial",
        n_jobs=3,
        seed=0,
        space={"k": (1e4, 1e7), "mu": (0.02, 0.05)},
        fixed={"reach_slope": math.inf},
    )
    status = list(found.table["status"])
    assert status.count("diverged") >= 2 and found.meta["pruned"] >= 2
    assert found.source in ("defaults", *(f"trial {i}" for i in range(3)))
    assert np.isnan(found.table["objective"].to_numpy()[np.array(status) == "diverged"]).all()


def test_save_writes_table_plot_and_json(serial, tmp_path) -> None:
    paths = serial.save(tmp_path / "out")
    assert [p.name for p in paths] == ["trials.csv", "convergence.png", "tune.json"]
    assert paths[1].read_bytes()[:4] == b"\x89PNG"
    assert len(paths[0].read_text().splitlines()) == 5
    data = json.loads(paths[2].read_text())
    assert set(data) >= {"params", "metrics", "default_metrics"}
    assert not list((tmp_path / "out").glob("*.tmp*"))


def test_bad_inputs_raise() -> None:
    with pytest.raises(ParameterError, match="not a parameter"):
        tune(SHORT, trials=1, backend="serial", space={"kk": (1, 2)})
    with pytest.raises(ParameterError, match="low < high"):
        tune(SHORT, trials=1, backend="serial", space={"k": (5, 1)})
    with pytest.raises(UnknownNameError, match="backend"):
        tune(SHORT, trials=1, backend="threads")
    with pytest.raises(UnknownNameError, match="objective"):
        tune(SHORT, trials=1, backend="serial", objective="fast")
    with pytest.raises(ParameterError):
        tune(SHORT, trials=0, backend="serial")


def test_cli_json(capsys) -> None:
    code = main(
        [
            "tune",
            "--duration",
            "1.5",
            "--Tc",
            "1",
            "--trials",
            "2",
            "--backend",
            "serial",
            "--n-jobs",
            "2",
            "--json",
            "--fix",
            "lam",
            "--fix",
            "mu",
        ]
    )
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["params"]["lam"] == 3.0 and data["params"]["mu"] == 1.2
    assert (
        data["metrics"]["ss_rms"] <= data["default_metrics"]["ss_rms"] * 1.0 + 1e-12
        or data["objective"] <= data["default_objective"]
    )
    assert "lam" not in data["space"]


def test_an_infeasible_task_is_reported_once_before_the_trials(serial) -> None:
    from ptc_ndof.errors import FeasibilityWarning

    assert serial.meta["feasible"] is True
    weak = SHORT.with_params(plant={"torque_limit": 5.0})  # the paper case needs ~20 N·m
    with pytest.warns(FeasibilityWarning, match="infeasible"):
        found = tune(weak, trials=2, backend="serial", n_jobs=1, seed=0)
    assert found.meta["feasible"] is False
