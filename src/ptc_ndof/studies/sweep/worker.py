"""One run of a sweep, executed in the worker: :func:`run_task` turns a task into its row."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from typing import Any

from ptc_ndof.errors import PtcError, SimulationDiverged, TimeLimitError
from ptc_ndof.model.loading import load_robot
from ptc_ndof.plant import PlantParams, default_plant_params
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation import metrics
from ptc_ndof.studies.sweep.cells import plain
from ptc_ndof.studies.sweep.grid import Task
from ptc_ndof.support.deadline import time_limit, watch_parent

__all__ = ["failed_row", "run_task"]


def run_task(task: Task) -> dict[str, Any]:
    """Run one task and return its row; never raises for a failing run.

    The run is bounded by ``task.time_limit``: a run (a user callable) still busy then is an
    "error" row whose message names the function that was running.
    """
    watch_parent(task.parent)
    start = time.perf_counter()
    try:
        with time_limit(task.time_limit, f"run {task.index}"):
            return _run(task, start)
    except TimeLimitError as exc:  # raised again after the run's own handler caught it
        row = failed_row(task, exc)
        row.update(error=f"{type(exc).__name__}: {exc}", wall_time=time.perf_counter() - start)
        return row


def _run(task: Task, start: float) -> dict[str, Any]:
    """The row of one task (:func:`run_task` without the time limit)."""
    row: dict[str, Any] = {
        "run": task.index,
        **task.values,
        "seed": task.seed,
        "status": "complete",
        "error": None,
    }
    values: dict[str, Any] = dict.fromkeys(metrics.METRICS, math.nan)
    t_end = math.nan
    try:
        scenario = dataclasses.replace(task.base, **task.changes, seed=task.seed)
        if task.prepare is not None:
            scenario = task.prepare(scenario)
        robot = None
        if task.plant:  # the default plant depends on the robot: resolve it here
            robot = load_robot(scenario.robot, lock=scenario.lock)
            scenario = dataclasses.replace(scenario, plant=_plant(scenario, robot, task.plant))
        result = scenario.run(robot=robot, guard=task.guard)
        values.update(metrics.summary(result))
        row["status"] = str(result.meta.get("status", "complete"))
        t_end = float(result.t[-1] + result.dt) if result.t.size else 0.0
    except SimulationDiverged as exc:
        row.update(status="diverged", error=str(exc))
        t_end = float(exc.t)
    except PtcError as exc:
        row.update(status="error", error=f"{type(exc).__name__}: {exc}")
    except Exception as exc:  # a sweep of 1000 runs must not die on one; the row says why
        row.update(status="error", error=f"{type(exc).__name__}: {exc}")
    row.update({k: plain(v) for k, v in values.items()})
    row["t_end"] = t_end
    row["wall_time"] = time.perf_counter() - start
    return row


def _plant(scenario: Scenario, robot: Any, overrides: dict[str, Any]) -> PlantParams:
    """The scenario's plant (PlantParams, dict of overrides or None) with ``overrides``."""
    plant = scenario.plant
    if isinstance(plant, Mapping):
        return dataclasses.replace(default_plant_params(robot), **{**plant, **overrides})
    return dataclasses.replace(plant or default_plant_params(robot), **overrides)


def failed_row(task: Task, exc: BaseException) -> dict[str, Any]:
    """Row for a run whose worker failed outside :func:`run_task` (crash, lost worker)."""
    return {
        "run": task.index,
        **task.values,
        "seed": task.seed,
        "status": "error",
        "error": f"worker failed: {type(exc).__name__}: {exc}",
        **dict.fromkeys(metrics.METRICS, math.nan),
        "t_end": math.nan,
        "wall_time": math.nan,
    }
