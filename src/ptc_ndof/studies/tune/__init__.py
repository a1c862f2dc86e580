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

Nothing is lost and nothing is unbounded: the seed, ``n_jobs``, the memory of the trials, the
space, the fixed values and the objective are checked before the first trial
(:mod:`~ptc_ndof.studies.tune.checks`); with ``out=`` every finished trial is journaled as it
comes back and ``resume=True`` replays the journal to the same result
(:mod:`~ptc_ndof.studies.tune.journal`); the folder is written all or nothing
(:mod:`~ptc_ndof.studies.tune.output`); each trial runs under a wall-clock limit. A Ctrl-C
returns the best so far (``meta["status"] == "interrupted"``).
"""

from __future__ import annotations

import contextlib
import json
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.design.feasibility import precheck, warn_if_infeasible
from ptc_ndof.design.guards import sampled_loop_guards
from ptc_ndof.errors import MissingDependencyError, OutputError, ParameterError
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.studies.tune import checks
from ptc_ndof.studies.tune.journal import TuneJournal, fingerprint, journal_path
from ptc_ndof.studies.tune.objective import OBJECTIVES, objective_function, window_start
from ptc_ndof.studies.tune.output import check_out, write_folder
from ptc_ndof.studies.tune.runner import BACKENDS, check_backend, executor
from ptc_ndof.studies.tune.space import SPACES, Range, Space, search_space
from ptc_ndof.studies.tune.trials import TrialLoop
from ptc_ndof.support import deadline, validation

if TYPE_CHECKING:
    from ptc_ndof.scenario import Built, Scenario

__all__ = [
    "BACKENDS",
    "OBJECTIVES",
    "SPACES",
    "TUNING_GUARD",
    "Range",
    "TuneResult",
    "journal_path",
    "tune",
]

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
        meta: Backend, n_jobs, seed, trials, objective name, wall time (s), pruned count,
            ``feasible`` (the pre-run check of :mod:`ptc_ndof.feasibility`; None if unchecked),
            ``status`` ("complete", or "interrupted": the best of ``trials_done`` trials),
            ``resumed`` (trials read from the journal) and ``written`` (the files of ``out``).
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
        """Write ``trials.csv``, ``convergence.png`` and ``tune.json`` into the folder ``out``,
        all or nothing (:mod:`~ptc_ndof.studies.tune.output`); returns their paths.

        Raises:
            OutputError: ``out`` is a file, holds other files, or cannot be written.
        """
        from ptc_ndof.studies.tune.plot import plot_convergence

        table = self.meta["_rows"]
        text = json.dumps(self.to_dict(), indent=2) + "\n"
        return write_folder(
            out,
            {
                "trials.csv": table.to_csv,
                "convergence.png": lambda path: plot_convergence(self, path),
                "tune.json": lambda path: path.write_text(text, encoding="utf-8"),
            },
        )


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
    if isinstance(value, Path):
        return str(value)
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
    batch_size: int | None = None,
    client: Any = None,
    guard: DivergenceGuard = TUNING_GUARD,
    progress: Callable[[int, int, float], None] | None = None,
    out: str | Path | None = None,
    resume: bool = False,
    time_limit: float | None = None,
) -> TuneResult:
    """Search the controller's gains of ``scenario`` in closed-loop simulation.

    Args:
        scenario: The task: robot, plant (its own true plant: another URDF, a disturbance,
            MuJoCo), reference, duration, controller. Shorter runs tune faster; keep the
            duration past Tc.
        trials: Number of optimiser trials (the defaults' run comes on top).
        objective: "balanced" (default), "tracking" or f(m, m0) -> float
            (:mod:`~ptc_ndof.studies.tune.objective`), checked on the defaults' run before
            the first trial.
        backend: "processes" (joblib), "serial", "dask" or "ray".
        seed: Seed of the TPE sampler, in [0, 2**32 - 1] (same seed and n_jobs: same result
            on every backend).
        space: {name: (low, high[, log])} ranges overriding or extending the class's space
            (gains only: not dt or Tc, the simulation's timing).
        fixed: {name: value} applied to every trial and not searched.
        n_jobs: Workers a batch is split over (at most 1024; default: ``os.cpu_count()``),
            at most as many as the machine has cores.
        batch_size: Trials asked of the optimiser at once and run as lockstep batches
            (:func:`ptc_ndof.run_batch`; default ``max(8, n_jobs)``). Same seed and
            batch_size: same result on every backend.
        client: Dask client / address or Ray address (dask and ray backends).
        guard: Divergence bounds of each trial (default :data:`TUNING_GUARD`).
        progress: Called as progress(done, total, best) after each batch.
        out: Folder to write ``trials.csv``, ``convergence.png`` and ``tune.json`` into when
            the tune is complete (all or nothing), checked before the first trial; while it
            runs every finished trial is journaled beside it (``<out>.partial.jsonl``).
        resume: Replay the trials of ``out``'s journal instead of running them again (needs
            ``out``; the settings must be the same).
        time_limit: s, wall-clock limit of each trial (default
            :func:`ptc_ndof.support.deadline.run_seconds`): a trial still busy then is pruned
            with an error naming the function it was in.

    Returns:
        A :class:`TuneResult`. After a Ctrl-C (once the defaults have run) the best of the
        trials done so far, with ``meta["status"] == "interrupted"``; ``out`` is then not
        written, its journal keeps the trials.

    Raises:
        ParameterError: bad trials, seed, n_jobs, space, fixed names or values, objective
            (on the defaults), time_limit; resume without out or from another tune's journal.
        OutputError: ``out`` is a file, holds other files, cannot be written, or another
            tune writes it; raised after the trials, the error has the result in ``.result``
            (the journal is kept).
        ResourceLimitError: the trials would not fit in the memory limit.
        UnknownNameError: unknown backend or objective.
        MissingDependencyError: Optuna (or the backend's extra) is not installed.
    """
    setup = _Setup.check(
        scenario, trials, objective, backend, seed, space, fixed, n_jobs, client, batch_size
    )
    seconds = deadline.run_seconds(time_limit)
    if resume and out is None:
        raise ParameterError("resume=True needs out= (the folder whose journal is replayed)")
    if out is not None:
        check_out(out)
    optuna = _optuna()
    start = time.perf_counter()
    with deadline.time_limit(
        max(seconds, SETUP_SECONDS), "the tune's setup (build, guards, checks)"
    ):
        plan = _Plan.make(scenario, setup, optuna)
    loop = TrialLoop(setup, plan.study, plan.ranges, plan.constant, guard, plan.t_start, progress)
    with contextlib.ExitStack() as stack:
        journal = None
        if out is not None:
            journal = stack.enter_context(TuneJournal(out, setup.settings(guard), resume))
        run = stack.enter_context(executor(backend, setup.workers, client, seconds))
        loop.run(run, journal, optuna)
        found = _result(
            scenario,
            plan.built,
            plan.ranges,
            plan.guards,
            setup.fixed,
            loop.rows,
            loop.m0,
            loop.default_objective,
            setup.score,
            {
                "backend": backend,
                "n_jobs": setup.workers,
                "batch_size": setup.batch,
                "seed": setup.seed,
                "trials": trials,
                "objective": objective if isinstance(objective, str) else "callable",
                "window_start": plan.t_start,
                "guards": plan.guards,
                "feasible": None if plan.report is None else plan.report.feasible,
                "status": "interrupted" if loop.interrupted else "complete",
                "trials_done": len(loop.rows),
                "resumed": loop.resumed,
            },
        )
        found.meta["wall_time"] = time.perf_counter() - start
        if journal is not None and out is not None and not loop.interrupted:
            _finish(found, out, journal)
    return found


SETUP_SECONDS = 5.0
"""s, the least wall-clock limit of the tune's setup (a hung user callable ends it)."""


@dataclass
class _Plan:
    """What the trials need, built once before them: the scenario built, the searched
    ranges, the sampled-loop guards, the study (with its first trial queued)."""

    built: Built
    ranges: Space
    guards: dict[str, Any]
    constant: dict[str, Any]
    t_start: float
    study: Any
    report: Any

    @classmethod
    def make(cls, scenario: Scenario, setup: _Setup, optuna: Any) -> _Plan:
        built = scenario.build()
        world = built.world
        ranges = search_space(built.controller, world, setup.space, setup.fixed)
        guards = sampled_loop_guards(
            world, built.controller, set(scenario.controller_params) | set(setup.fixed)
        )
        t_start = window_start(scenario)
        sampler = optuna.samplers.TPESampler(
            seed=setup.seed, n_startup_trials=min(10, max(4, setup.trials // 3))
        )
        study = optuna.create_study(direction="minimize", sampler=sampler)
        first = _first_trial(ranges)
        constant = {**guards, **setup.fixed}
        checks.check_params(built, ranges, constant, setup.fixed)
        report = precheck(world.plant, world.reference, world.duration)  # once, not per trial
        if report is not None:
            warn_if_infeasible(report, stacklevel=4)
        if first:
            study.enqueue_trial(first)
        return cls(built, ranges, guards, constant, t_start, study, report)


def _finish(found: TuneResult, out: str | Path, journal: TuneJournal) -> None:
    """Write the folder (the journal goes only once it is written); an OutputError carries
    the result in ``.result``."""
    try:
        found.meta["written"] = found.save(out)
    except OutputError as exc:
        error = OutputError(
            f"{exc}; the trials are kept in {journal.path.name}: rerun with resume "
            "(--resume) to write the folder without running them again"
        )
        error.result = found  # type: ignore[attr-defined]
        raise error from exc
    journal.remove()


@dataclass
class _Setup:
    """The checked arguments of :func:`tune`."""

    seed: int
    batch: int
    workers: int
    score: Callable[..., Any]
    objective: Any
    space: dict[str, Any]
    fixed: dict[str, Any]
    scenario: Scenario
    trials: int
    backend: str = "processes"

    @classmethod
    def check(
        cls,
        scenario: Scenario,
        trials: Any,
        objective: Any,
        backend: str,
        seed: Any,
        space: Any,
        fixed: Any,
        n_jobs: Any,
        client: Any,
        batch_size: Any = None,
    ) -> _Setup:
        trials = validation.integer("trials", trials, 1)
        seed = checks.seed(seed)
        check_backend(backend, client)
        batch, workers = checks.jobs(n_jobs, trials, batch_size)
        checks.trial_memory(trials)
        score = objective_function(objective)
        for name, value in (("space", space), ("fixed", fixed)):
            if value is not None and not isinstance(value, Mapping):
                raise ParameterError(f"{name} must be a dict of name: value, got {value!r:.80}")
        space, fixed = dict(space or {}), dict(fixed or {})
        checks.no_timing(checks.scenario_fields(), space, fixed)
        return cls(seed, batch, workers, score, objective, space, fixed, scenario, trials, backend)

    def settings(self, guard: DivergenceGuard) -> dict[str, Any]:
        """What a resumed tune must share with the journal's."""
        return {
            "scenario": fingerprint(self.scenario),
            "seed": self.seed,
            "batch_size": self.batch,
            "objective": fingerprint(self.objective),
            "space": fingerprint(self.space),
            "fixed": fingerprint(self.fixed),
            "guard": fingerprint(guard),
            "trials": self.trials,
        }


def _result(
    scenario: Scenario,
    built: Built,
    ranges: Space,
    guards: dict[str, Any],
    fixed: dict[str, Any],
    rows: list[dict[str, Any]],
    m0: dict[str, Any],
    default_objective: float,
    score: Callable[..., float],
    meta: dict[str, Any],
) -> TuneResult:
    from ptc_ndof.studies.sweep.table import SweepTable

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
