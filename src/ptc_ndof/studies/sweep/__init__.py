"""Parameter sweeps and Monte Carlo runs: every combination of a grid × seeds, in parallel.

    from ptc_ndof import Scenario, sweep
    table = sweep(Scenario(duration=20), {"Tc": [1, 1.5, 2], "k": [5, 9.9]}, seeds=range(3))
    table.to_csv("sweep.csv")

Grid keys name what each axis changes:

- a :class:`~ptc_ndof.scenario.Scenario` field: ``Tc``, ``duration``, ``dt``,
  ``nominal_mass_scale``, ``controller``, ``robot``, ``reference``, ``q0``, ``v0``, ``plant``...
  (``seed`` is not a grid key: pass ``seeds``);
- a plant parameter, as ``"plant.<field>"`` or a bare :class:`~ptc_ndof.plant.PlantParams`
  field name (``amplitude``, ``omega``, ``viscous``, ``coulomb``, ``payload``...): replaces
  that field of ``Scenario.plant`` (or of the robot's default plant when it is None);
- a controller parameter, as ``"controller.<name>"`` or a bare name (``k``, ``eta_a``,
  ``lam``, ``width``...): merged into ``Scenario.controller_params``.

A bare name that is both a plant and a controller parameter must be given with its prefix.
Unknown names raise :class:`~ptc_ndof.errors.ParameterError` before anything runs.

Each run is ``replace(base, **scenario_values, seed=seed)`` (plus the plant and controller
overrides), optionally passed through ``prepare`` (a picklable function Scenario → Scenario,
e.g. :func:`ptc_ndof.studies.paper.seed_initial_state`), then :meth:`Scenario.run`. The simulation
is deterministic given the Scenario (the seed drives the plant's stochastic options), so a
sweep gives identical metrics on every backend; only the timings (``wall_time``,
``us_per_step``) differ.

A run that raises (a :class:`~ptc_ndof.errors.PtcError` such as
:class:`~ptc_ndof.errors.SimulationDiverged` or a bad parameter value, or any other exception)
becomes a row with ``status`` "diverged" or "error", the message in ``error`` and NaN
metrics; the sweep goes on. So does a run whose worker process dies (a segfault in native
code, ``os._exit``, the out-of-memory killer): its row says so and the other runs go on.

With ``out=``, rows reach the disk as runs finish (``<stem>.partial.csv``) and ``resume=True``
runs only what is missing: an interrupted sweep loses no finished run.

Backends: ``"processes"`` (joblib's loky process pool, the default), ``"serial"`` (in this
process, in order), ``"dask"`` (``distributed``: the given ``client``, a scheduler address,
or a LocalCluster started and closed for the call) and ``"ray"`` (the running Ray instance,
an address, or a local one started and shut down for the call). Dask and Ray are optional
extras, imported only when asked for.

Modules: :mod:`~ptc_ndof.studies.sweep.grid` (grid × seeds → tasks, key resolution),
:mod:`~ptc_ndof.studies.sweep.worker` (one run → one row),
:mod:`~ptc_ndof.studies.sweep.backends` (where the runs execute),
:mod:`~ptc_ndof.studies.sweep.table` (:class:`SweepTable`, I/O and statistics) and
:mod:`~ptc_ndof.studies.sweep.cells` (cell conversions); :func:`sweep` itself is here.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.studies.sweep.backends import BACKENDS, get_backend
from ptc_ndof.studies.sweep.grid import (
    CONTROLLER_PREFIX,
    PLANT_PREFIX,
    expand_grid,
    make_tasks,
    parse_axes,
    parse_seeds,
)
from ptc_ndof.studies.sweep.journal import RowJournal, check_table_path, journal_path
from ptc_ndof.studies.sweep.resume import earlier_rows
from ptc_ndof.studies.sweep.table import TIMINGS, SweepTable
from ptc_ndof.studies.sweep.worker import batches, run_task
from ptc_ndof.support.deadline import run_seconds

__all__ = [
    "BACKENDS",
    "CONTROLLER_PREFIX",
    "PLANT_PREFIX",
    "TIMINGS",
    "Progress",
    "SweepTable",
    "expand_grid",
    "journal_path",
    "make_tasks",
    "run_task",
    "sweep",
]

Progress = Callable[[int, int, dict[str, Any]], None]
"""``progress(done, total, row)``, called in the calling process after each run."""


def _n_jobs(n_jobs: int | None) -> int:
    """Workers: every core by default; more than the machine's cores are not started."""
    cores = os.cpu_count() or 1
    if n_jobs is None or (isinstance(n_jobs, int) and n_jobs == -1):
        return cores
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs < 1:
        raise ParameterError(
            f"n_jobs must be an integer ≥ 1 (or -1/None for all {cores} cores), got {n_jobs!r}"
        )
    return min(int(n_jobs), cores)


def sweep(
    base: Scenario,
    grid: Mapping[str, Any],
    seeds: Iterable[int] = range(1),
    backend: str = "processes",
    n_jobs: int | None = None,
    client: Any = None,
    progress: Progress | None = None,
    prepare: Callable[[Scenario], Scenario] | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    out: str | Path | None = None,
    resume: bool = False,
    time_limit: float | None = None,
) -> SweepTable:
    """Run ``base`` for every combination of ``grid`` and every seed; one row per run.

    Args:
        base: The scenario every run starts from.
        grid: Axis name → list of values (see the module docstring for the names:
            Scenario fields, ``plant.<field>`` or plant names like ``amplitude``, controller
            parameters like ``k``).
        seeds: Seeds (integers ≥ 0), innermost loop; each run gets ``Scenario.seed = seed``.
        backend: "processes" (joblib), "serial", "dask" or "ray".
        n_jobs: Parallel workers for "processes" and for a Dask/Ray cluster started by this
            call (default, and at most: every core, ``os.cpu_count()``).
        client: Dask: a ``distributed.Client`` or a scheduler address (default: a LocalCluster
            of ``n_jobs`` single-threaded worker processes, closed on return). Ray: a cluster
            address (default: the running Ray, else a local one shut down on return).
            Must be None for the other backends.
        progress: Called in this process as ``progress(done, total, row)`` after each run.
        prepare: Picklable function applied to each run's Scenario before it runs (e.g. to
            derive the initial state from the seed,
            :func:`ptc_ndof.studies.paper.seed_initial_state`).
        guard: Divergence bounds of every run.
        out: Table to write (CSV, or Parquet for ``.parquet``), checked before any run. Each
            row is appended to ``<stem>.partial.csv`` beside it as its run finishes (see
            :mod:`~ptc_ndof.studies.sweep.journal`), so a Ctrl-C or a killed process keeps every
            finished row; at the end the table is written atomically and the journal removed.
        resume: Read the rows already in ``out`` and its journal and run only the missing
            (grid values, seed) combinations (needs ``out``). Refused, before any run, when
            the earlier rows sweep other keys or are not all runs of this grid
            (:mod:`~ptc_ndof.studies.sweep.resume`); malformed earlier rows are rerun and
            counted in ``meta["malformed"]``.
        time_limit: s, wall-clock limit of each run (default
            :func:`ptc_ndof.support.deadline.run_seconds`: 30 min or
            ``PTC_NDOF_RUN_TIME_LIMIT``): a run still busy then is an "error" row naming
            the function it was in (a hung disturbance or reference).

    Returns:
        The :class:`SweepTable`, rows in grid order whatever the completion order; with
        ``resume``, the earlier rows are included (``meta["resumed"]`` counts them).

    Raises:
        ParameterError: Unknown grid key, empty axis, bad seeds, n_jobs or time_limit; resume
            without out, or from rows of another grid.
        OutputError: ``out`` cannot be written (a folder, a read-only place...).
        UnknownNameError: Unknown backend or controller name.
        MissingDependencyError: backend "dask" or "ray" without its extra installed.
    """
    if backend not in BACKENDS:
        raise UnknownNameError(f"unknown sweep backend {backend!r}; known: {', '.join(BACKENDS)}")
    if client is not None and backend not in ("dask", "ray"):
        raise ParameterError(f"client is only used by the dask and ray backends, not {backend!r}")
    jobs = _n_jobs(n_jobs)
    seed_list = parse_seeds(seeds)
    axes = parse_axes(grid)
    tasks = make_tasks(base, axes, seed_list, prepare, guard, run_seconds(time_limit))
    runner = get_backend(backend)  # imports the Dask/Ray extra: fails before any work
    if resume and out is None:
        raise ParameterError("resume=True needs out= (the table whose rows are kept)")
    if out is not None:
        check_table_path(out)
    kept, bad = earlier_rows(out, tasks, tuple(axes)) if resume and out is not None else ([], 0)
    done = {row["run"] for row in kept}
    todo = [task for task in tasks if task.index not in done]
    start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        journal = None if out is None else stack.enter_context(RowJournal(out, kept))
        work = batches(todo, 1 if backend == "serial" else jobs)
        rows = _collect(runner(work, jobs, client), journal, progress, len(tasks), len(kept))
        rows = sorted(kept + rows, key=lambda r: r["run"])
        meta = {
            "backend": backend,
            "n_jobs": 1 if backend == "serial" else jobs,
            "elapsed": time.perf_counter() - start,
            "runs": len(tasks),
            "grid": axes,
            "seeds": seed_list,
            "resumed": len(kept),
            "malformed": bad,
        }
        table = SweepTable(rows, tuple(axes), meta)
        if journal is not None:
            journal.finish(table)
    return table


def _collect(
    rows: Iterable[dict[str, Any]],
    journal: RowJournal | None,
    progress: Progress | None,
    total: int,
    done: int,
) -> list[dict[str, Any]]:
    """The rows as they come, each written to the journal first; Ctrl-C in a run stops."""
    out: list[dict[str, Any]] = []
    try:
        for row in rows:
            if row["status"] == "interrupted":  # Ctrl-C reached the simulation loop
                raise KeyboardInterrupt
            if journal is not None:
                journal.append(row)
            out.append(row)
            if progress is not None:
                progress(done + len(out), total, row)
    finally:  # stop the backend now (workers, clusters), not when the generator is collected
        close = getattr(rows, "close", None)
        if close is not None:
            close()
    return out
