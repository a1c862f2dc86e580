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
from ptc_ndof.scenario import BATCH_FIELDS, Scenario, run_batch
from ptc_ndof.simulation import metrics
from ptc_ndof.studies.sweep.cells import plain
from ptc_ndof.studies.sweep.grid import Task
from ptc_ndof.support.deadline import time_limit, watch_parent

__all__ = ["batches", "failed_row", "run_task", "run_tasks"]

MAX_BATCH = 64
"""Runs of one lockstep batch at most (the memory of a batch grows with it)."""


def _scenario(task: Task) -> Scenario:
    """The scenario of one run (what :func:`run_task` runs)."""
    scenario = dataclasses.replace(task.base, **task.changes, seed=task.seed)
    if task.prepare is not None:
        scenario = task.prepare(scenario)
    if task.plant:
        robot = load_robot(scenario.robot, lock=scenario.lock)
        scenario = dataclasses.replace(scenario, plant=_plant(scenario, robot, task.plant))
    return scenario


def _variant(head: Scenario, other: Scenario) -> dict[str, Any] | None:
    """The run_batch variant that turns ``head`` into ``other``, or None when they differ in
    a field that changes the world (another robot, controller, reference, timing...)."""
    variant: dict[str, Any] = {}
    for f in dataclasses.fields(Scenario):
        a, b = getattr(head, f.name), getattr(other, f.name)
        if _same(a, b):
            continue
        if f.name not in BATCH_FIELDS:
            return None
        if f.name == "controller_params":
            if set(a) != set(b):
                return None
            variant[f.name] = dict(b)
        elif f.name == "plant":
            if not (isinstance(a, PlantParams) and isinstance(b, PlantParams)):
                return None
            if a.engine != b.engine:
                return None
            variant["plant"] = {
                g.name: getattr(b, g.name)
                for g in dataclasses.fields(PlantParams)
                if g.name != "engine" and not _same(getattr(a, g.name), getattr(b, g.name))
            }
        else:
            variant[f.name] = b
    return variant


def _same(a: Any, b: Any) -> bool:
    try:
        return a is b or bool(a == b)
    except (TypeError, ValueError):  # arrays: elementwise comparison
        return repr(a) == repr(b)


def run_tasks(tasks: list[Task]) -> list[dict[str, Any]]:
    """The rows of several runs of one world, stepped in one lockstep batch
    (:func:`ptc_ndof.run_batch`); runs that do not share a world, or a batch that cannot be
    built, run one by one (:func:`run_task`). Never raises for a failing run.

    Ctrl-C while the runs are being prepared keeps the ones prepared before it: they run,
    and an "interrupted" row follows them (the sweep stops there and keeps the rows)."""
    if len(tasks) == 1:
        return [run_task(tasks[0])]
    watch_parent(tasks[0].parent)
    start = time.perf_counter()
    scenarios: list[Scenario] = []
    interrupted: list[dict[str, Any]] = []
    try:
        for task in tasks:
            scenarios.append(_scenario(task))
    except KeyboardInterrupt:
        interrupted = [_interrupted_row(tasks[len(scenarios)])]
    except Exception:  # a bad value fails its own run, found one by one
        return [run_task(task) for task in tasks]
    tasks = tasks[: len(scenarios)]
    if not scenarios:
        return interrupted
    variants = [_variant(scenarios[0], sc) for sc in scenarios]
    if any(v is None for v in variants) or len({id(t.guard) for t in tasks}) > 1:
        return [run_task(task) for task in tasks] + interrupted
    limits = [t.time_limit for t in tasks if t.time_limit is not None]
    limit = max(limits) if len(limits) == len(tasks) else None  # the runs step together
    try:
        with time_limit(limit, f"runs {tasks[0].index}-{tasks[-1].index}"):
            batch = run_batch(scenarios[0], [v or {} for v in variants], guard=tasks[0].guard)
    except Exception:  # a batch that cannot be built, or a hung callable (TimeLimitError):
        return [run_task(task) for task in tasks] + interrupted  # found run by run
    share = (time.perf_counter() - start) / len(tasks)
    rows = []
    for i, task in enumerate(tasks):
        row: dict[str, Any] = {"run": task.index, **task.values, "seed": task.seed}
        row.update(status=batch.status[i], error=batch.errors[i])
        row.update({k: plain(v) for k, v in batch.summaries[i].items()})
        row.update(t_end=batch.t_end[i], wall_time=share)
        rows.append(row)
    return rows + interrupted


def _interrupted_row(task: Task) -> dict[str, Any]:
    row = failed_row(task, KeyboardInterrupt())
    row.update(status="interrupted", error="interrupted (Ctrl-C)")
    return row


def batches(tasks: list[Task], n_jobs: int) -> list[list[Task]]:
    """The tasks in lockstep batches: runs that share a world (same base, same
    world-changing grid values, same prepare) together, each group split into about
    ``n_jobs`` batches (so the workers share the work) of at most :data:`MAX_BATCH`."""
    groups: dict[str, list[Task]] = {}
    for task in tasks:
        world = {k: v for k, v in task.changes.items() if k not in BATCH_FIELDS}
        key = repr((id(task.base), sorted(world.items(), key=str), id(task.prepare)))
        groups.setdefault(key, []).append(task)
    out: list[list[Task]] = []
    for group in groups.values():
        size = min(MAX_BATCH, max(1, -(-len(group) // max(1, n_jobs))))
        out.extend(group[i : i + size] for i in range(0, len(group), size))
    return out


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
