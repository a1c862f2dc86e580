"""Pareto fronts of error against effort: every controller tuned at several effort weights.

One tuned gain set is one point; an engineer chooses along error against effort. For each
robot and controller :func:`pareto` tunes the cell once per effort weight e of the
``"trade-off"`` objective (:class:`~ptc_ndof.studies.tune.objective.TradeOff`: a factor 10 in
error against a factor 10^(1/e) in torque variation, the peak-torque penalty scaled by e too),
with the same trials for every law and the seed ``seed + i`` for the i-th weight, and keeps
every trial: each is a gain set run on the task, so each is a point (ss_rms over the tuner's
window, torque TV, peak torque). A controller's *front* is its non-dominated points, its
default gains included (no other of its points has both less error and less effort);
:func:`verdicts` says where PTC-RLC's front lies against the others' points, on each robot and
for each effort measure.

    table = pareto(robots="panda", controllers="ptc-rlc,ntsmc,ctpid", trials=12)
    print("\\n".join(verdicts(table)))
    pareto_figure(table, "pareto.png")
"""

from __future__ import annotations

import importlib.util
import itertools
import math
import os
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from ptc_ndof.controllers import CONTROLLERS
from ptc_ndof.errors import MissingDependencyError
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.references import REFERENCES
from ptc_ndof.studies.benchmark.cells import Cell, TuneJob, tune_cell
from ptc_ndof.studies.benchmark.specs import names, parse_specs
from ptc_ndof.studies.sweep import SweepTable
from ptc_ndof.support import validation

__all__ = ["EFFORTS", "EFFORT_AXES", "front", "pareto", "pareto_figure", "verdicts"]

EFFORTS = (0.25, 0.5, 1.0, 2.0, 4.0)
"""The default effort weights e of the trade-off objective."""
EFFORT_AXES = ("torque_tv", "peak_torque")
"""The effort measures a front is drawn against (x), the error (y) being ss_rms."""
PARAMS = ("robot", "plant", "reference", "controller", "effort", "trial")


def pareto(
    robots: str | Iterable[str] = ("two-link", "panda"),
    controllers: str | Iterable[str] = tuple(CONTROLLERS),
    plant: str = "pinocchio",
    reference: str = "sine",
    *,
    efforts: Sequence[float] = EFFORTS,
    trials: int = 12,
    duration: float = 10.0,
    dt: float = Scenario.dt,
    Tc: float = Scenario.Tc,
    nominal_mass_scale: float = Scenario.nominal_mass_scale,
    seed: int = 0,
    backend: str = "processes",
    n_jobs: int | None = None,
    client: Any = None,
    progress: Callable[[int, int, dict[str, Any]], None] | None = None,
) -> SweepTable:
    """Tune every robot × controller at every effort weight; one row per trial.

    Args:
        robots: Robot specs, a list or comma-separated.
        controllers: Controller specs (as for :func:`ptc_ndof.benchmark`).
        plant: One plant spec. reference: One reference name.
        efforts: The effort weights e (each > 0).
        trials: Tuner trials per robot × controller × effort.
        duration, dt, Tc, nominal_mass_scale: The scenario (as for the benchmark).
        seed: Seed of the runs; the tuner's is ``seed + i`` for the i-th effort weight.
        backend: "processes", "serial", "dask" or "ray": where the tunings run.
        n_jobs: Parallel tunings (default: every core).
        client: Dask client/address or Ray address.
        progress: ``progress(done, total, row)`` after each tuning.

    Returns:
        A :class:`~ptc_ndof.studies.sweep.SweepTable`: one row per trial (``effort`` and
        ``trial`` set; ``chosen`` True on the trial the tuner returned for that weight) and
        one per robot × controller for the default gains (``effort`` None, ``trial`` -1), with
        ``status``, ``objective`` and :data:`~ptc_ndof.studies.benchmark.cells.TRIAL_METRICS`.
    """
    from ptc_ndof.studies.tune.objective import TradeOff
    from ptc_ndof.studies.tune.runner import executor

    if importlib.util.find_spec("optuna") is None:
        raise MissingDependencyError('Pareto fronts need Optuna: pip install "ptc-ndof[tune]"')
    ctrl_specs = parse_specs(controllers, "controller")
    (plant_spec,) = parse_specs([plant], "plant")
    (ref,) = names([reference], "reference", REFERENCES)
    weights = [validation.positive_scalar("effort", e) for e in efforts]
    trials = validation.integer("trials", trials, minimum=1)
    base = Scenario(
        duration=duration,
        dt=dt,
        Tc=Tc,
        nominal_mass_scale=nominal_mass_scale,
        seed=validation.seed(seed),
    )
    cells = [
        Cell(r, plant_spec, ref, c)
        for r, c in itertools.product(names(robots, "robot", None), ctrl_specs)
    ]
    todo = [
        (cell, i, _job(cell, base, trials, TradeOff(e), base.seed + i))
        for cell in cells
        for i, e in enumerate(weights)
    ]
    jobs = (
        (os.cpu_count() or 1) if n_jobs in (None, -1) else validation.integer("n_jobs", n_jobs, 1)
    )
    start = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with executor(backend, jobs, client) as run:
        for lo in range(0, len(todo), jobs):
            chunk = todo[lo : lo + jobs]
            for k, found in enumerate(run(tune_cell, [job for _, _, job in chunk])):
                cell, i, _ = chunk[k]
                rows += _rows(cell, weights[i], found, first=i == 0)
                if progress is not None:
                    status = "complete" if found.get("error") is None else "error"
                    progress(lo + k + 1, len(todo), {"status": status})
    meta = {
        "backend": backend,
        "n_jobs": 1 if backend == "serial" else jobs,
        "elapsed": time.perf_counter() - start,
        "efforts": weights,
        "trials": trials,
        "duration": duration,
        "plant": plant_spec.label,
        "reference": ref,
        "seed": base.seed,
    }
    return SweepTable(rows, PARAMS, meta)


def _job(cell: Cell, base: Scenario, trials: int, objective: Any, seed: int) -> TuneJob:
    fixed = dict(cell.controller.options)
    return TuneJob(cell.scenario(base), trials, objective, seed, fixed, keep_trials=True)


def _rows(cell: Cell, effort: float, found: dict[str, Any], first: bool) -> list[dict[str, Any]]:
    values = {
        "robot": cell.robot,
        "plant": cell.plant.label,
        "reference": cell.reference,
        "controller": cell.controller.label,
    }
    if found.get("error"):
        failed = {"trial": None, "status": "error", "error": found["error"], "chosen": False}
        return [{**values, "effort": effort, **failed}]
    chosen = found["source"]
    out = []
    if first:
        out.append({**values, "effort": None, "trial": -1, **found["defaults"], "chosen": False})
    for trial in found["trials"]:
        out.append(
            {
                **values,
                "effort": effort,
                **trial,
                "chosen": chosen == f"trial {trial['trial']}",
            }
        )
    return out


def _points(rows: Iterable[dict[str, Any]], x: str) -> list[tuple[float, float, dict[str, Any]]]:
    out = []
    for r in rows:
        e, v = _positive(r.get("ss_rms")), _positive(r.get(x))
        if r.get("status") == "complete" and e is not None and v is not None:
            out.append((v, e, r))
    return out


def _positive(value: Any) -> float | None:
    ok = isinstance(value, (int, float)) and math.isfinite(value) and value > 0
    return float(value) if ok else None


def front(rows: Iterable[dict[str, Any]], x: str = "torque_tv") -> list[tuple[float, float]]:
    """The non-dominated (effort, error) points of ``rows``, by increasing effort ``x``."""
    best, out = math.inf, []
    for v, e, _ in sorted(_points(rows, x), key=lambda p: (p[0], p[1])):
        if e < best:
            out.append((v, e))
            best = e
    return out


def verdicts(table: Any, law: str = "ptc-rlc") -> list[str]:
    """Where ``law``'s front lies against every other controller's points, per robot and
    effort measure: how many of its front points no other law dominates, and by how much
    the others beat the rest (the error ratio at no more effort)."""
    rows = list(getattr(table, "rows", table))
    lines = []
    for robot in dict.fromkeys(r["robot"] for r in rows):
        mine = [r for r in rows if r["robot"] == robot and _law(r) == law]
        others = [r for r in rows if r["robot"] == robot and _law(r) != law]
        for x in EFFORT_AXES:
            lines.append(_verdict(robot, _label(law), x, front(mine, x), _points(others, x)))
    return lines


def _label(controller: str) -> str:
    from ptc_ndof.viz.palette import controller_label

    law, _, options = str(controller).partition(":")
    return controller_label(law) + (f":{options}" if options else "")


def _law(row: dict[str, Any]) -> str:
    return str(row.get("controller")).split(":")[0]


def _verdict(
    robot: str,
    law: str,
    x: str,
    own: list[tuple[float, float]],
    others: list[tuple[float, float, dict[str, Any]]],
) -> str:
    what = {"torque_tv": "torque TV", "peak_torque": "peak torque"}[x]
    if not own:
        return f"{robot}, error against {what}: {law} has no complete trial"
    beaten = []
    for v, e in own:
        rivals = [(oe, r) for ov, oe, r in others if ov <= v and oe < e]
        if rivals:
            oe, r = min(rivals, key=lambda p: p[0])
            beaten.append((e / oe, str(r["controller"]), v))
    on = len(own) - len(beaten)
    head = (
        f"{robot}, error against {what}: {on} of the {len(own)} points of {law}'s front are on "
        f"the front of all controllers ({what} {own[0][0]:.3g} to {own[-1][0]:.3g}, ss_rms "
        f"{own[-1][1]:.3g} to {own[0][1]:.3g} rad)"
    )
    if not beaten:
        return head
    worst = max(beaten)
    who = ", ".join(sorted({_label(b[1]) for b in beaten}))
    return (
        f"{head}; dominated: {len(beaten)}, by {who}, by at most ×{worst[0]:.3g} in error at "
        f"no more {what} (at {worst[2]:.3g})"
    )


def pareto_figure(table: Any, path: str | Path | None = None) -> Any:
    """Error against torque TV and against peak torque, one row of panels per robot, one
    front per controller (see :mod:`ptc_ndof.viz.pareto_plot`)."""
    from ptc_ndof.viz.pareto_plot import plot_pareto

    return plot_pareto(table, path)
