"""Tuning gains in closed-loop simulation: ``ptc_ndof.tune(scenario, trials=...)``.

    from ptc_ndof import Scenario, tune
    found = tune(Scenario(robot="panda", duration=6), trials=32, backend="processes")
    found.params, found.metrics["ss_rms"], found.default_metrics["ss_rms"]
    result = found.scenario.run()          # the scenario with the tuned gains

The optimiser is Optuna's TPE (``TPESampler(seed=seed)``). Trials run in batches of
``n_jobs``: the tuner asks for ``n_jobs`` trials, runs them on the backend
(:mod:`~ptc_ndof.studies.tune.runner`), then tells the results back in trial order, so a seed and an
``n_jobs`` give the same result on every backend. Every trial runs the scenario on its own
plant with the sampled gains plus the sampled-loop guards of a reaching-law controller
(``reach_slope`` = 1 / (c dt) with c measured on the plant, and the plant's ``torque_limit``
when it saturates: docs/algorithm.md §9), under a tight :class:`~ptc_ndof.DivergenceGuard`;
a diverged or failed trial is pruned (an optimiser trial state), never an exception. The
defaults' run (the scenario as given) is the yardstick of the objective
(:mod:`~ptc_ndof.studies.tune.objective`) and the fallback: the result is never worse than the
defaults on the objective. The first trial is :func:`ptc_ndof.suggest_gains` of the scenario
(for reaching-law controllers), the search space is :mod:`~ptc_ndof.studies.tune.space`.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.design.feasibility import precheck, warn_if_infeasible
from ptc_ndof.design.guards import sampled_loop_guards
from ptc_ndof.errors import MissingDependencyError, ParameterError
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.studies.tune.objective import OBJECTIVES, evaluate, objective_function, window_start
from ptc_ndof.studies.tune.runner import BACKENDS, check_backend, executor
from ptc_ndof.studies.tune.space import SPACES, Range, Space, search_space
from ptc_ndof.support import validation

if TYPE_CHECKING:
    from ptc_ndof.scenario import Built, Scenario

__all__ = ["BACKENDS", "OBJECTIVES", "SPACES", "TUNING_GUARD", "Range", "TuneResult", "tune"]

TUNING_GUARD = DivergenceGuard(max_velocity=100.0, max_error=20.0, check_every=50)
"""Divergence bounds of a trial: tighter than a plain run's, so a bad trial stops early."""

JSON_METRICS = (
    "ss_rms",
    "ss_max",
    "e_max_after_Tc",
    "e_at_Tc",
    "settle_time",
    "torque_tv",
    "peak_torque",
    "peak_ratio",
    "saturation",
    "chatter_index",
)


@dataclass
class TuneResult:
    """What :func:`tune` found.

    Attributes:
        params: Controller parameters to apply (``scenario.with_params(**params)``): the best
            searched gains, the guards and the fixed values.
        metrics: The best trial's metrics (:mod:`~ptc_ndof.studies.tune.objective`).
        default_metrics: The same metrics of the scenario's defaults.
        objective: Best objective value; ``default_objective``: the defaults'.
        source: "trial N" or "defaults" (no trial beat them).
        table: One row per trial (pandas DataFrame if pandas is installed, else a
            :class:`~ptc_ndof.studies.sweep.SweepTable`); ``best`` is the running best objective.
        scenario: The scenario with ``params`` applied.
        space: The searched ranges.
        meta: Backend, n_jobs, seed, trials, objective name, wall time (s), pruned count, and
            ``feasible`` (the pre-run check of :mod:`ptc_ndof.feasibility`; None if unchecked).
    """

    params: dict[str, Any]
    metrics: dict[str, Any]
    default_metrics: dict[str, Any]
    objective: float
    default_objective: float
    source: str
    table: Any
    scenario: Scenario
    space: dict[str, Range]
    meta: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able summary: params, metrics, default_metrics, objectives, space, meta."""
        return {
            "params": _plain(self.params),
            "metrics": {k: _plain(self.metrics.get(k)) for k in JSON_METRICS},
            "default_metrics": {k: _plain(self.default_metrics.get(k)) for k in JSON_METRICS},
            "objective": _plain(self.objective),
            "default_objective": _plain(self.default_objective),
            "source": self.source,
            "space": {k: list(v) for k, v in self.space.items()},
            "meta": _plain(self.meta),
        }

    def save(self, out: str | Path) -> list[Path]:
        """Write ``trials.csv``, ``convergence.png`` and ``tune.json`` into ``out`` (each
        atomically: a temporary file in the same folder, then ``os.replace``)."""
        from ptc_ndof.studies.tune.plot import plot_convergence
        from ptc_ndof.support.atomic import write_text

        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        table = self.meta["_rows"]
        paths = [table.to_csv(out / "trials.csv"), out / "convergence.png", out / "tune.json"]
        plot_convergence(self, paths[1])
        write_text(paths[2], json.dumps(self.to_dict(), indent=2) + "\n", kind="JSON")
        return paths


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_plain(x) for x in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items() if not str(k).startswith("_")}
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _optuna() -> Any:
    try:
        import optuna
    except ImportError as exc:
        raise MissingDependencyError('tune needs Optuna: pip install "ptc-ndof[tune]"') from exc
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def _first_trial(space: Space) -> dict[str, float]:
    """The designer's start (:mod:`ptc_ndof.design.ranges`), clipped into the space (a user's
    range may not hold it)."""
    return {
        name: float(np.clip(value, space[name].low, space[name].high))
        for name, value in space.start.items()
        if name in space
    }


def _defaults_of(built: Built, space: Space) -> dict[str, Any]:
    params = built.controller.params
    return {name: _plain(np.asarray(getattr(params, name))) for name in space.targets}


def tune(
    scenario: Scenario,
    trials: int = 32,
    objective: str | Callable[..., float] = "balanced",
    backend: str = "processes",
    seed: int = 0,
    space: Mapping[str, Any] | None = None,
    fixed: Mapping[str, Any] | None = None,
    *,
    n_jobs: int | None = None,
    client: Any = None,
    guard: DivergenceGuard = TUNING_GUARD,
    progress: Callable[[int, int, float], None] | None = None,
) -> TuneResult:
    """Search the controller's gains of ``scenario`` in closed-loop simulation.

    Args:
        scenario: The task: robot, plant (its own true plant: another URDF, a disturbance,
            MuJoCo), reference, duration, controller. Shorter runs tune faster; keep the
            duration past Tc.
        trials: Number of optimiser trials (the defaults' run comes on top).
        objective: "balanced" (default), "tracking" or f(m, m0) -> float
            (:mod:`~ptc_ndof.studies.tune.objective`).
        backend: "processes" (joblib), "serial", "dask" or "ray".
        seed: Seed of the TPE sampler (same seed and n_jobs: same result on every backend).
        space: {name: (low, high[, log])} ranges overriding or extending the class's space.
        fixed: {name: value} applied to every trial and not searched.
        n_jobs: Trials per batch, and workers (default: ``os.cpu_count()``).
        client: Dask client / address or Ray address (dask and ray backends).
        guard: Divergence bounds of each trial (default :data:`TUNING_GUARD`).
        progress: Called as progress(done, total, best) after each batch.

    Returns:
        A :class:`TuneResult`.

    Raises:
        ParameterError: bad trials, seed, n_jobs, space or fixed names.
        UnknownNameError: unknown backend or objective.
        MissingDependencyError: Optuna (or the backend's extra) is not installed.
    """
    validation.integer("trials", trials, 1)
    validation.seed(seed)
    check_backend(backend, client)
    jobs = (os.cpu_count() or 1) if n_jobs is None else validation.integer("n_jobs", n_jobs, 1)
    score = objective_function(objective)
    optuna = _optuna()
    fixed = dict(fixed or {})
    start = time.perf_counter()
    built = scenario.build()
    world = built.world
    report = precheck(world.plant, world.reference, world.duration)  # once, not per trial
    if report is not None:
        warn_if_infeasible(report, stacklevel=2)
    ranges = search_space(built.controller, world, dict(space or {}), fixed)
    guards = sampled_loop_guards(
        world, built.controller, set(scenario.controller_params) | set(fixed)
    )
    t_start = window_start(scenario)
    sampler = optuna.samplers.TPESampler(
        seed=int(seed), n_startup_trials=min(10, max(4, trials // 3))
    )
    study = optuna.create_study(direction="minimize", sampler=sampler)
    first = _first_trial(ranges)
    if first:
        study.enqueue_trial(first)
    rows: list[dict[str, Any]] = []
    m0: dict[str, Any] = {}
    with executor(backend, jobs, client) as run:
        while len(rows) < trials:
            asked = [study.ask() for _ in range(min(jobs, trials - len(rows)))]
            values = [
                {
                    name: t.suggest_float(name, r.low, r.high, log=r.log)
                    for name, r in ranges.items()
                }
                for t in asked
            ]
            batch = [
                (scenario.with_params(**guards, **fixed, **ranges.params(v)), guard, t_start)
                for v in values
            ]
            if not m0:  # the defaults' run joins the first batch
                batch.append((scenario, guard, t_start))
            results = run(evaluate, batch)
            if not m0:
                m0 = results.pop()
            for trial, v, m in zip(asked, values, results, strict=True):
                rows.append(_tell(study, trial, v, m, m0, score, optuna, rows))
            if progress is not None:
                progress(len(rows), trials, rows[-1]["best"])
    found = _result(
        scenario,
        built,
        ranges,
        guards,
        fixed,
        rows,
        m0,
        score,
        {
            "backend": backend,
            "n_jobs": jobs,
            "seed": int(seed),
            "trials": trials,
            "objective": objective if isinstance(objective, str) else "callable",
            "window_start": t_start,
            "guards": guards,
            "feasible": None if report is None else report.feasible,
        },
    )
    found.meta["wall_time"] = time.perf_counter() - start
    return found


def _tell(
    study: Any,
    trial: Any,
    values: dict[str, float],
    m: dict[str, Any],
    m0: dict[str, Any],
    score: Callable[..., float],
    optuna: Any,
    rows: list[dict[str, Any]],
) -> dict[str, Any]:
    """Tell one trial's outcome (complete, or pruned if it failed) and return its row."""
    value = math.nan
    if m["status"] == "complete":
        try:
            value = float(score(m, m0))
        except Exception as exc:  # a user objective that raises prunes the trial
            m = {**m, "status": "error", "error": f"objective: {type(exc).__name__}: {exc}"}
    if math.isfinite(value):
        study.tell(trial, value)
    else:
        t_end = m.get("t_end", math.nan)
        trial.report(1e12, step=int(t_end * 1e3) if math.isfinite(t_end) else 0)
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
        m = {**m, "status": m["status"] if m["status"] != "complete" else "pruned"}
    best = min(
        [r["objective"] for r in rows if math.isfinite(r["objective"])] + [value],
        key=lambda x: x if math.isfinite(x) else math.inf,
    )
    return {"trial": trial.number, **values, "objective": value, "best": best, **m}


def _result(
    scenario: Scenario,
    built: Built,
    ranges: Space,
    guards: dict[str, Any],
    fixed: dict[str, Any],
    rows: list[dict[str, Any]],
    m0: dict[str, Any],
    score: Callable[..., float],
    meta: dict[str, Any],
) -> TuneResult:
    from ptc_ndof.studies.sweep.table import SweepTable

    default_objective = float(score(m0, m0)) if m0.get("status") == "complete" else math.inf
    good = [r for r in rows if math.isfinite(r["objective"])]
    best = min(good, key=lambda r: r["objective"]) if good else None
    if best is not None and best["objective"] <= default_objective:
        params = {**ranges.params({k: best[k] for k in ranges}), **guards, **fixed}
        found, metrics, source = best["objective"], best, f"trial {best['trial']}"
    else:
        params = {**_defaults_of(built, ranges), **fixed}
        found, metrics, source = default_objective, m0, "defaults"
    table = SweepTable(rows, tuple(ranges), {k: v for k, v in meta.items()})
    meta = {**meta, "pruned": sum(r["status"] != "complete" for r in rows), "_rows": table}
    try:
        frame: Any = table.to_pandas()
    except MissingDependencyError:
        frame = table
    if not params:
        raise ParameterError("nothing was tuned")
    return TuneResult(
        params=params,
        metrics=dict(metrics),
        default_metrics=dict(m0),
        objective=found,
        default_objective=default_objective,
        source=source,
        table=frame,
        scenario=scenario.with_params(**params),
        space=ranges,
        meta=meta,
    )
