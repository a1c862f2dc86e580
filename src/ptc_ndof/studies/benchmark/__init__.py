"""The benchmark matrix: robots × plants × references × controllers, each controller with its
default gains and with gains tuned alike, one row per run, on the sweep backends.

    import ptc_ndof
    table = ptc_ndof.benchmark(robots=["two-link", "panda"],
                               controllers=["ptc-rlc", "ctpd", "slotine-li"],
                               plants=["pinocchio", "mujoco:damping=0.5"], trials=16)
    ptc_ndof.benchmark_figure(table, "benchmark.png")
    print("\\n".join(ptc_ndof.studies.benchmark.findings(table)))

Every cell is a :class:`~ptc_ndof.scenario.Scenario` (the library's defaults: nominal masses
1.8 × true, the robot's default plant with its friction and disturbance). A fair fight:

- **tuned alike**: with ``"tuned"`` in ``gains`` (the default) every controller of every cell is
  tuned by :func:`ptc_ndof.tune` with the same trials, objective (``"trade-off"`` by default,
  :mod:`~ptc_ndof.studies.tune.objective`: one exchange rate of error against torque
  variation for every law, whatever its defaults) and seed, each class searching the space its
  designer derives from the cell's world (:mod:`ptc_ndof.design.ranges`);
- **held out**: both gain sets also run on a condition the tuner never saw (:class:`HeldOut`:
  another reference, another seed, sensor noise on), ``check`` "held-out";
- **ablations**: PTC-RLC with the same gains and the Actor off, Slotine–Li with the same gains
  and Γ = 0 (``gains`` "tuned:actor=false", "tuned:gamma=0", "default:gamma=0").

Cells are tuned in workers on the tuner's backends, then every run is a sweep task
(:func:`ptc_ndof.studies.sweep.run_task`) on the chosen backend (serial, joblib processes,
Dask, Ray), so a benchmark gives the same metrics on every backend; only the timings differ.
Specs are text (:mod:`~ptc_ndof.studies.benchmark.specs`): ``ctpd:kp=400`` (a controller with
parameter overrides, which the tuner then keeps), ``mujoco:damping=0.5:armature=0.01``.

Columns (besides the sweep's ``run``, ``seed``, ``status``, ``error``, every metric of
:func:`ptc_ndof.simulation.metrics.summary`, ``t_end`` and ``wall_time``): ``robot``, ``plant``,
``reference`` (the cell's: the tuned-on one), ``controller`` (the specs as given), ``gains``,
``check`` ("tuned-on" or "held-out"), ``tune_s`` (s, the cell's tuning wall time) and
``tuned_params`` (the tuned parameters as JSON) on tuned rows, ``rnea_us`` (µs of one
``pin.rnea`` on that robot: the median of blocks timed in the calling process before the matrix
and after each run comes back, so under the matrix's load),
``step_over_rnea`` (``us_per_step / rnea_us``: the controller's step cost in RNEAs), and for a
run that left the divergence guard ``diverged_at`` (s), ``diverged_joint`` and
``diverged_what`` ("q", "v", "tau" or "weights"). A diverging or failing run is a row with NaN
metrics, never the end of the benchmark. :func:`findings` turns a table into the sentences the
documentation quotes.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import itertools
import json
import os
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.controllers import CONTROLLERS
from ptc_ndof.errors import MissingDependencyError, ParameterError, UnknownNameError
from ptc_ndof.model.loading import load_robot
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.references import REFERENCES
from ptc_ndof.studies.benchmark.cells import Cell, HeldOut, TuneJob, cell_tasks, tune_cell
from ptc_ndof.studies.benchmark.checks import check_cells
from ptc_ndof.studies.benchmark.clock import RneaClock, finish_row, rnea_us
from ptc_ndof.studies.benchmark.findings import findings
from ptc_ndof.studies.benchmark.specs import Spec, names, parse_specs
from ptc_ndof.studies.sweep import SweepTable
from ptc_ndof.studies.sweep.backends import BACKENDS, get_backend
from ptc_ndof.studies.sweep.grid import Task
from ptc_ndof.support import validation
from ptc_ndof.support.atomic import atomic_write
from ptc_ndof.support.deadline import run_seconds

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "AXES",
    "GAINS",
    "METRIC_COLUMNS",
    "HeldOut",
    "Spec",
    "benchmark",
    "benchmark_figure",
    "findings",
    "parse_specs",
    "rnea_us",
    "save_table",
]

AXES = ("robot", "plant", "reference", "controller", "gains", "check")
"""The matrix's axes, outermost first (the ``params`` of the returned table)."""
GAINS = ("default", "tuned")
METRIC_COLUMNS = (
    "ss_rms",
    "e_max_after_Tc",
    "e_at_Tc",
    "torque_tv",
    "peak_torque",
    "saturation",
    "us_per_step",
    "step_over_rnea",
)
"""The benchmark's headline columns (what the CLI table and the README show)."""


def _gains(gains: str | Iterable[str]) -> list[str]:
    out = names(gains, "gain set", GAINS)
    return [g for g in GAINS if g in out]  # default before tuned, whatever the order given


def benchmark(
    robots: str | Iterable[str] = ("two-link", "panda"),
    controllers: str | Iterable[str] = tuple(CONTROLLERS),
    plants: str | Iterable[str] = ("pinocchio",),
    references: str | Iterable[str] = ("sine",),
    *,
    duration: float = 10.0,
    dt: float = Scenario.dt,
    Tc: float = Scenario.Tc,
    nominal_mass_scale: float = Scenario.nominal_mass_scale,
    seed: int = 0,
    gains: str | Iterable[str] = GAINS,
    trials: int = 16,
    objective: str | Callable[..., float] = "trade-off",
    held_out: HeldOut | None = HeldOut(),
    ablations: bool = True,
    backend: str = "processes",
    n_jobs: int | None = None,
    client: Any = None,
    progress: Callable[[int, int, dict[str, Any]], None] | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    time_limit: float | None = None,
) -> SweepTable:
    """Run every robot × plant × reference × controller with its default and tuned gains.

    Args:
        robots: Robot specs (see :func:`ptc_ndof.load_robot`), a list or comma-separated.
        controllers: Controller specs, ``name[:param=value...]`` (default: every registered).
        plants: Plant specs, ``engine[:field=value...]`` (see the module docstring).
        references: Reference names (sine, high-frequency, step, min-jerk): the tuned-on ones.
        duration: s, simulated time of every run (and of every tuning trial).
        dt: s, control period.
        Tc: s, predefined time (given to the controllers that take it; metrics after it).
        nominal_mass_scale: Nominal masses = this × true (the paper's mismatch: 1.8).
        seed: Seed of every run (sensor noise) and of the tuner.
        gains: "default", "tuned" or both (comma-separated or a list).
        trials: Tuner trials per cell (with "tuned").
        objective: The tuner's objective for every cell (a name or f(m, m0)).
        held_out: The held-out condition (None: no held-out rows).
        ablations: Add the ablation rows (Actor off, Γ = 0).
        backend: "processes" (joblib), "serial", "dask" or "ray" (see :func:`ptc_ndof.sweep`).
        n_jobs: Parallel workers (default, and at most: every core).
        client: Dask client/address or Ray address (see :func:`ptc_ndof.sweep`).
        progress: ``progress(done, total, row)`` after each tuned cell and each run.
        guard: Divergence bounds of every run.
        time_limit: s, wall-clock limit of each run (default
            :func:`ptc_ndof.support.deadline.run_seconds`): a run still busy then is an
            "error" row naming the function it was in.

    Every cell is built before any run (:mod:`~ptc_ndof.studies.benchmark.checks`): a plant
    or controller spec that ``run`` would refuse is refused here, in one line.

    Returns:
        A :class:`~ptc_ndof.studies.sweep.SweepTable`, rows in matrix order (robot outermost;
        per cell: default, tuned, the ablations, then the held-out rows), ``params`` =
        :data:`AXES`, ``meta`` with the backend, the elapsed time (total and tuning), the
        held-out condition and the RNEA time per robot.

    Raises:
        UnknownNameError: unknown robot, controller, engine, reference, gain set or backend.
        ParameterError: a malformed spec, a plant or controller option the cell refuses, a
            bad duration/dt/Tc/seed/trials/time_limit.
        MissingDependencyError: "tuned" without Optuna; the dask/ray extra; the MuJoCo engine
            without ``mujoco``.
    """
    ctrl_specs = parse_specs(controllers, "controller")
    plant_specs = parse_specs(plants, "plant")
    refs = names(references, "reference", REFERENCES)
    robot_names = names(robots, "robot", None)
    sets = _gains(gains)
    if backend not in BACKENDS:
        raise UnknownNameError(f"unknown backend {backend!r}; known: {', '.join(BACKENDS)}")
    trials = validation.integer("trials", trials, minimum=1)
    base = Scenario(
        duration=duration,
        dt=dt,
        Tc=Tc,
        nominal_mass_scale=nominal_mass_scale,
        seed=validation.seed(seed),
    )
    _check_extras(sets, plant_specs)
    runner = get_backend(backend)  # the dask/ray extra is imported here, before any work
    clocks = {name: RneaClock(load_robot(name)) for name in robot_names}  # unknown: fails
    for clock in clocks.values():
        clock.blocks(500, 5)
    cores = os.cpu_count() or 1
    jobs = (
        cores
        if n_jobs is None or (isinstance(n_jobs, int) and n_jobs == -1)
        else min(validation.integer("n_jobs", n_jobs, minimum=1), cores)
    )
    seconds = run_seconds(time_limit)
    check_cells(base, robot_names, plant_specs, ctrl_specs)
    cells = [
        Cell(r, p, ref, c)
        for r, p, ref, c in itertools.product(robot_names, plant_specs, refs, ctrl_specs)
    ]
    start = time.perf_counter()
    counter = _Progress(progress)
    tuned = (
        _tune(cells, base, trials, objective, backend, jobs, client, counter)
        if "tuned" in sets
        else {}
    )
    tuning = time.perf_counter() - start
    numbers = itertools.count()
    work: list[Task | dict[str, Any]] = []
    for i, cell in enumerate(cells):
        work += cell_tasks(
            cell, base, sets, tuned.get(i), held_out, ablations, guard, lambda: next(numbers)
        )
    rows = [w for w in work if isinstance(w, dict)]
    tasks = [dataclasses.replace(w, time_limit=seconds) for w in work if isinstance(w, Task)]
    counter.total += len(work)
    for row in rows:
        counter(row)
    # one cell a job: every cell is its own world (and its step cost is timed alone)
    for row in runner([[task] for task in tasks], jobs, client):
        if row["status"] == "interrupted":  # Ctrl-C reached the simulation loop
            raise KeyboardInterrupt
        rows.append(row)
        clocks[row["robot"]].blocks(200, 3)  # RNEA timed under the load of the matrix
        counter(row)
    rows.sort(key=lambda r: r["run"])
    rnea = {name: clock.median() for name, clock in clocks.items()}
    by_cell = {
        (c.robot, c.plant.label, c.reference, c.controller.label): i for i, c in enumerate(cells)
    }
    for row in rows:
        finish_row(row, rnea[row["robot"]])
        i = by_cell[(row["robot"], row["plant"], row["reference"], row["controller"])]
        if str(row["gains"]).startswith("tuned") and i in tuned:
            row["tune_s"] = tuned[i].get("wall_time")
            row["tuned_params"] = _json(tuned[i].get("params"))
    meta = {
        "backend": backend,
        "n_jobs": 1 if backend == "serial" else jobs,
        "elapsed": time.perf_counter() - start,
        "tuning_elapsed": tuning,
        "runs": len(work),
        "rnea_us": rnea,
        "duration": duration,
        "dt": dt,
        "Tc": Tc,
        "nominal_mass_scale": nominal_mass_scale,
        "seed": base.seed,
        "gains": sets,
        "trials": trials if "tuned" in sets else None,
        "objective": objective if isinstance(objective, str) else "callable",
        "held_out": None if held_out is None else held_out.describe(refs[0], base.seed),
    }
    return SweepTable(rows, AXES, meta)


def _json(params: Any) -> str | None:
    """The tuned parameters as JSON text (arrays as lists), or None."""
    if params is None:
        return None
    return json.dumps({k: np.asarray(v).tolist() for k, v in params.items()}, sort_keys=True)


def _check_extras(sets: Sequence[str], plants: Sequence[Spec]) -> None:
    if "tuned" in sets and importlib.util.find_spec("optuna") is None:
        raise MissingDependencyError(
            'tuned gains need Optuna: pip install "ptc-ndof[tune]" (or run --gains default)'
        )
    if any(p.name == "mujoco" for p in plants) and importlib.util.find_spec("mujoco") is None:
        raise MissingDependencyError(
            'the mujoco plant needs mujoco: pip install "ptc-ndof[mujoco]"'
        )


class _Progress:
    """``progress(done, total, row)`` over the tuned cells and the runs."""

    def __init__(self, progress: Callable[[int, int, dict[str, Any]], None] | None) -> None:
        self.progress, self.done, self.total = progress, 0, 0

    def __call__(self, row: dict[str, Any]) -> None:
        self.done += 1
        if self.progress is not None:
            self.progress(self.done, self.total, row)


def _tune(
    cells: list[Cell],
    base: Scenario,
    trials: int,
    objective: str | Callable[..., float],
    backend: str,
    jobs: int,
    client: Any,
    counter: _Progress,
) -> dict[int, dict[str, Any]]:
    """Tune every cell (each serially, ``jobs`` cells at a time on the backend), by index."""
    from ptc_ndof.studies.tune.objective import objective_function
    from ptc_ndof.studies.tune.runner import executor

    objective_function(objective)  # an unknown name fails before any work
    todo = [
        TuneJob(cell.scenario(base), trials, objective, base.seed, dict(cell.controller.options))
        for cell in cells
    ]
    counter.total += len(todo)
    out: dict[int, dict[str, Any]] = {}
    with executor(backend, jobs, client) as run:
        for lo in range(0, len(todo), jobs):
            for i, found in enumerate(run(tune_cell, todo[lo : lo + jobs]), start=lo):
                out[i] = found
                counter({"status": "complete" if found["error"] is None else "error"})
    return out


def save_table(table: SweepTable, path: str | Path) -> Path:
    """Write the table atomically: CSV, or Parquet for a ``.parquet`` path (needs pyarrow).

    The file is written to a temporary file in the same folder, then moved over ``path``
    (:func:`ptc_ndof.support.atomic.atomic_write`), so an interrupted write never leaves a
    truncated table.

    Raises:
        MissingDependencyError: ``.parquet`` without pyarrow.
        OutputError: the folder cannot be created or written.
    """
    path = Path(path)
    if path.suffix == ".parquet" and importlib.util.find_spec("pyarrow") is None:
        raise MissingDependencyError(
            f"writing {str(path)!r} needs pyarrow: pip install pyarrow (or give a .csv path)"
        )
    return atomic_write(path, table.save, kind="benchmark table")


def benchmark_figure(table: SweepTable, path: str | Path | None = None) -> Figure:
    """Error against torque smoothness, one panel per robot, one marker per run.

    x: torque total variation (N·m/s, log: left is smoother), y: steady-state RMS of ‖e1‖
    (rad, log: lower is better). Colour = controller (the library's palette), marker shape =
    plant, hollow = tuned gains; the tuned-on rows only. Runs that diverged or failed are
    listed in their panel. Returns the matplotlib Figure (saved to ``path`` when given).
    """
    from ptc_ndof.viz.benchmark_plot import plot_benchmark

    rows = [r for r in table.rows if r.get("check", "tuned-on") == "tuned-on"]
    rows = [r for r in rows if ":" not in str(r.get("gains"))]  # no ablations
    if not rows:
        raise ParameterError("the benchmark table has no tuned-on rows to draw")
    return plot_benchmark(SweepTable(rows, table.params, table.meta), path)
