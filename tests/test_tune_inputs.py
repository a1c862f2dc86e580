"""The tuner checks its inputs before the first trial (one line, exit 2 on the CLI), bounds
its batch, workers, memory and the time of each trial, and survives a dying worker."""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np
import pytest

from ptc_ndof import Scenario, cli
from ptc_ndof.errors import ParameterError, ResourceLimitError
from ptc_ndof.studies.tune import tune
from ptc_ndof.studies.tune.checks import jobs

SHORT = Scenario(duration=1.2, Tc=1.0)
SERIAL = {"backend": "serial", "n_jobs": 1}


@pytest.fixture()
def no_trial(monkeypatch):
    """Fail the test if any run (the defaults' or a trial) starts."""
    import ptc_ndof.studies.tune.trials as trials

    monkeypatch.setattr(trials, "evaluate", lambda job: pytest.fail("a run started"))


@pytest.mark.parametrize(
    ("kwargs", "error", "fragment"),
    [
        ({"fixed": {"k": -1}}, ParameterError, "fixed {'k': -1}: k must be"),
        ({"fixed": {"k": "abc"}}, ParameterError, "fixed"),
        ({"space": {"dt": (1e-4, 1e-3)}}, ParameterError, "'dt' sets the simulation itself"),
        ({"space": {"Tc": (1, 2)}}, ParameterError, "'Tc' sets the simulation itself"),
        ({"fixed": {"dt": 1e-4}}, ParameterError, "fixed: 'dt' sets the simulation"),
        ({"space": {"k": (-5, 5, False)}}, ParameterError, "space['k'] low end -5"),
        ({"space": {"eps": (0.0, 1.0, False)}}, ParameterError, "space['eps'] low end 0"),
        ({"space": [("k", 1, 2)]}, ParameterError, "space must be a dict"),
        ({"seed": 2**32}, ParameterError, "seed must be an integer in [0, 4294967295]"),
        ({"seed": -1}, ParameterError, "seed must be an integer"),
        ({"n_jobs": 10**8}, ParameterError, "n_jobs must be at most 1024"),
        ({"trials": 10**8}, ResourceLimitError, "to keep its 100000000 trials"),
        ({"time_limit": 0}, ParameterError, "time_limit must be a number of seconds > 0"),
        ({"time_limit": "x"}, ParameterError, "time_limit"),
    ],
)
def test_bad_settings_are_refused_before_any_run(no_trial, kwargs, error, fragment) -> None:
    with pytest.raises(error) as info:
        tune(SHORT, **{"trials": 2, **SERIAL, **kwargs})
    message = str(info.value)
    assert fragment in message and "\n" not in message and len(message) < 400


def _raises(m, m0):
    raise ZeroDivisionError("boom")


def _text(m, m0):
    return "low"


def _array(m, m0):
    return np.array([1.0, 2.0])


def _nan(m, m0):
    return float("nan")


@pytest.mark.parametrize(
    ("objective", "fragment"),
    [
        (_raises, "raised ZeroDivisionError: boom on the defaults' run"),
        (_text, "returned 'low', not a number"),
        (_array, "not a number"),
        (_nan, "returned nan on the defaults' run"),
    ],
)
def test_an_objective_that_gives_no_number_is_refused_before_the_trials(
    monkeypatch, objective, fragment
) -> None:
    import ptc_ndof.studies.tune.trials as trials

    real, runs = trials.evaluate, []
    monkeypatch.setattr(trials, "evaluate", lambda job: (runs.append(job), real(job))[1])
    with pytest.raises(ParameterError, match=fragment):
        tune(SHORT, trials=3, objective=objective, **SERIAL)
    assert len(runs) == 1  # the defaults' run only


def test_the_batch_and_workers_are_bounded_by_the_machine() -> None:
    cores = os.cpu_count() or 1
    assert jobs(None, 100) == (max(8, cores), min(cores, max(8, cores)))  # (batch, workers)
    assert jobs(500, 100) == (100, min(100, cores))
    assert jobs(8, 3) == (3, min(3, cores))
    assert jobs(2, 100, batch_size=16) == (16, min(2, cores))
    with pytest.raises(ParameterError, match="batch_size"):
        jobs(2, 100, batch_size=5000)


@dataclass(frozen=True)
class _DieAt:
    """A trial runner whose worker dies on the batch holding the trial with this k (pickled
    with its k)."""

    k: float

    def __call__(self, job, world=None):
        from ptc_ndof.studies.tune.objective import evaluate_batch

        for variant in job[1]:
            if abs(variant["controller_params"].get("k", math.nan) - self.k) < 1e-12:
                os._exit(3)
        return evaluate_batch(job, world)


def test_a_dying_worker_is_a_pruned_trial_and_the_tune_goes_on(monkeypatch) -> None:
    import ptc_ndof.studies.tune.trials as trials

    serial = tune(SHORT, trials=3, backend="serial", n_jobs=3, seed=0)
    monkeypatch.setattr(trials, "evaluate_batch", _DieAt(float(serial.table["k"][1])))
    found = tune(SHORT, trials=3, backend="processes", n_jobs=3, seed=0)
    status = list(found.table["status"])
    assert status[1] == "error" and found.meta["pruned"] >= 1
    error = found.table["error"][1]
    assert "worker process died" in error and "EXIT(3)" in error
    assert list(found.table["objective"][[0, 2]]) == list(serial.table["objective"][[0, 2]])


def sleeps(t, q, v):
    """Hangs in a closed-loop run (not in the designer's or the feasibility check's calls)."""
    frame = sys._getframe()
    while frame is not None:
        if frame.f_code.co_name in ("simulate", "run_batch") and t > 0.5:
            time.sleep(60)
        frame = frame.f_back
    return 0.0 * v


def test_a_hung_trial_is_pruned_naming_the_callable() -> None:
    found = tune(SHORT.with_params(disturbance=sleeps), trials=2, time_limit=0.5, seed=0, **SERIAL)
    assert set(found.table["status"]) == {"error"}
    assert "sleeps" in found.table["error"][0] and "0.5 s" in found.table["error"][0]
    assert found.source == "defaults" or found.default_metrics["status"] != "complete"


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--tune-seed", "4294967296"], "seed must be an integer in [0, 4294967295]"),
        (["--n-jobs", "100000000"], "n_jobs must be at most 1024"),
        (["--trials", "100000000"], "trials"),
        (["--objective", "fast"], "unknown objective"),
        (["--fix", "kk"], "not a parameter"),
        (["--resume"], "--resume needs --out"),
        (["--time-limit", "-1"], "time_limit"),
    ],
)
def test_cli_bad_values_are_one_line_and_exit_2(no_trial, capsys, argv, fragment) -> None:
    base = ["tune", "--duration", "1.2", "--Tc", "1", "--trials", "2", "--backend", "serial"]
    assert cli.main([*base, *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0] and len(err[0]) < 400
