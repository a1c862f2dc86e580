"""The benchmark matrix: robots × plants × references × controllers (× default/tuned gains),
one row per run, on the sweep backends.

    import ptc_ndof
    table = ptc_ndof.benchmark(robots=["two-link", "panda"],
                               controllers=["ptc-rlc", "ctpd", "slotine-li"],
                               plants=["pinocchio", "mujoco:damping=0.5"], duration=10)
    ptc_ndof.benchmark_figure(table, "benchmark.png")

Every cell is a :class:`~ptc_ndof.scenario.Scenario` (the library's defaults: nominal masses
1.8 × true, the robot's default plant with its friction and disturbance) run by
:func:`ptc_ndof.studies.sweep.run_task` on the chosen backend (serial, joblib processes, Dask,
Ray), so a benchmark gives the same metrics on every backend; only the timings differ.

Specs are text, ``NAME[:OPTION=VALUE[:OPTION=VALUE...]]``:

- a controller: a registry name, optionally with parameter overrides, e.g. ``ctpd:kp=400``
  (a value ``a/b/c`` is per joint);
- a plant: an engine (``pinocchio`` or ``mujoco``) with :class:`~ptc_ndof.plant.PlantParams`
  overrides, e.g. ``mujoco:damping=0.5:armature=0.01`` (the MuJoCo engine with joint damping
  and rotor inertia the nominal model does not know). In a comma-separated list an option
  may also follow a comma: ``mujoco:damping=0.5,armature=0.01`` is one plant.

Columns (besides the sweep's ``run``, ``seed``, ``status``, ``error``, every metric of
:func:`ptc_ndof.simulation.metrics.summary`, ``t_end`` and ``wall_time``): ``robot``, ``plant``,
``reference``, ``controller`` (the specs as given), ``gains`` ("default" or "tuned"),
``rnea_us`` (µs of one ``pin.rnea`` on that robot: the median of blocks timed in the calling
process before the matrix and after each run comes back, so under the matrix's load),
``step_over_rnea`` (``us_per_step / rnea_us``: the controller's step cost in RNEAs), and
for a run that left the divergence guard ``diverged_at`` (s), ``diverged_joint`` and
``diverged_what`` ("q", "v", "tau" or "weights"). A diverging or failing run is a row with
NaN metrics, never the end of the benchmark.

"tuned" gains come from :func:`ptc_ndof.tune` run on the cell's own scenario (in the worker),
the spec's explicit options winning over the tuned values.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import os
import re
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.controllers import CONTROLLERS, controller_class
from ptc_ndof.errors import MissingDependencyError, ParameterError, UnknownNameError
from ptc_ndof.model.loading import load_robot
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant import ENGINES, PlantParams
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.references import REFERENCES
from ptc_ndof.studies.benchmark_cells import check_cells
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
    "Spec",
    "benchmark",
    "benchmark_figure",
    "parse_specs",
    "rnea_us",
    "save_table",
]

AXES = ("robot", "plant", "reference", "controller", "gains")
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

_SEP = ":"
_DIVERGED = re.compile(r"at t = (?P<t>\S+) s: (?P<what>\w+) of joint (?P<joint>-?\d+)")


@dataclass(frozen=True)
class Spec:
    """One parsed controller or plant spec.

    Attributes:
        label: The normalised text, ``name:opt=value:...`` (the row's cell).
        name: Registry name (controller) or engine (plant).
        options: Parameter overrides (controller Params fields, PlantParams fields).
    """

    label: str
    name: str
    options: dict[str, Any]


def _value(text: str) -> Any:
    """'0.5' → 0.5, '1/2/3' → [1.0, 2.0, 3.0] (per joint), 'true' → True, else the text."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        values = [float(p) for p in text.split("/")]
    except ValueError:
        return text.strip()
    return values[0] if len(values) == 1 else values


def _pieces(specs: str | Iterable[str], kind: str) -> list[str]:
    """The specs as a list of texts, options after a comma joined to the spec before it."""
    if isinstance(specs, str):
        specs = specs.split(",")
    elif not isinstance(specs, Iterable):
        raise ParameterError(
            f"{kind}s must be a comma-separated string or a list of specs, got {specs!r}"
        )
    out: list[str] = []
    for raw in specs:
        if not isinstance(raw, str):
            raise ParameterError(
                f"each {kind} spec must be text like 'name:option=value', got {raw!r}"
            )
        piece = raw.strip()
        if not piece:
            continue
        head = piece.split(_SEP, 1)[0]
        if "=" in head and out:  # "mujoco:damping=0.5,armature=0.01": an option of the last
            out[-1] += _SEP + piece
        else:
            out.append(piece)
    if not out:
        raise ParameterError(f"no {kind} given; name at least one")
    return out


def _fields(kind: str, name: str) -> tuple[str, ...]:
    if kind == "plant":
        return tuple(f.name for f in dataclasses.fields(PlantParams) if f.name != "engine")
    return tuple(f.name for f in dataclasses.fields(controller_class(name).Params))


def parse_specs(specs: str | Iterable[str], kind: str) -> list[Spec]:
    """Parse controller or plant specs (``kind``: "controller" or "plant").

    Raises:
        UnknownNameError: unknown controller or engine name.
        ParameterError: an option that is not ``NAME=VALUE``, names no parameter of that
            controller (or PlantParams field), is set twice, or a spec is listed twice.
    """
    known = tuple(CONTROLLERS) if kind == "controller" else tuple(ENGINES)
    out: list[Spec] = []
    for text in _pieces(specs, kind):
        name, *items = (part.strip() for part in text.split(_SEP))
        if name not in known:
            raise UnknownNameError(
                f"unknown {kind} {name!r} in {text!r}; known: {', '.join(known)}"
            )
        fields = _fields(kind, name)
        options: dict[str, Any] = {}
        written: list[str] = []
        for item in items:
            key, eq, value = item.partition("=")
            key = key.strip()
            if not eq or not key or not value.strip():
                raise ParameterError(
                    f"{kind} spec {text!r}: {item!r} is not OPTION=VALUE "
                    f"(e.g. {name}{_SEP}{fields[0]}=1.0)"
                )
            if key not in fields:
                raise ParameterError(
                    f"{kind} spec {text!r}: {key!r} is not a parameter of "
                    f"{name}; known: {', '.join(fields)}"
                )
            if key in options:
                raise ParameterError(f"{kind} spec {text!r} sets {key!r} twice")
            options[key] = _value(value)
            written.append(f"{key}={value.strip()}")
        label = _SEP.join([name, *written])
        if any(s.label == label for s in out):
            raise ParameterError(f"{kind} {label!r} is listed twice")
        out.append(Spec(label, name, options))
    return out


def _names(values: str | Iterable[str], kind: str, known: Sequence[str] | None) -> list[str]:
    items = _pieces(values, kind)
    if known is not None:
        bad = [v for v in items if v not in known]
        if bad:
            raise UnknownNameError(f"unknown {kind} {bad[0]!r}; known: {', '.join(known)}")
    if len(set(items)) != len(items):
        raise ParameterError(f"a {kind} is listed twice in {items}")
    return items


def rnea_us(robot: Robot, calls: int = 500, rounds: int = 7) -> float:
    """µs of one ``pin.rnea`` on ``robot`` (median over ``rounds`` blocks of ``calls``)."""
    return float(np.median(_RneaClock(robot).blocks(calls, rounds)))


class _RneaClock:
    """Times ``pin.rnea`` on one robot (wall clock, as the simulation's ``us_per_step``)."""

    def __init__(self, robot: Robot) -> None:
        self.model, self.data = robot.model, robot.model.createData()
        rng = np.random.default_rng(0)
        self.q = robot.q_home.copy()
        self.v, self.a = rng.standard_normal(robot.nv), rng.standard_normal(robot.nv)
        self.samples: list[float] = []

    def blocks(self, calls: int, rounds: int) -> list[float]:
        """Time ``rounds`` blocks of ``calls`` RNEAs; µs per call of each (also kept)."""
        import pinocchio as pin

        pin.rnea(self.model, self.data, self.q, self.v, self.a)  # warm up
        out = []
        for _ in range(rounds):
            start = time.perf_counter()
            for _ in range(calls):
                pin.rnea(self.model, self.data, self.q, self.v, self.a)
            out.append((time.perf_counter() - start) / calls * 1e6)
        self.samples += out
        return out

    def median(self) -> float:
        return float(np.median(self.samples))


@dataclass(frozen=True)
class _Tuned:
    """``prepare`` hook of a "tuned" cell: tune the cell's scenario, keep its fixed options."""

    trials: int
    seed: int

    def __call__(self, scenario: Scenario) -> Scenario:
        import ptc_ndof.studies.tune as tuner

        # serial inside the cell's worker (the matrix is what runs in parallel), trials in
        # lockstep batches of the tuner's default size: the same result on every backend
        found = tuner.tune(scenario, trials=self.trials, seed=self.seed, backend="serial", n_jobs=1)
        if found.meta["status"] == "interrupted":
            raise KeyboardInterrupt
        params = dict(found.params)
        return dataclasses.replace(
            scenario, controller_params={**params, **scenario.controller_params}
        )


def _check_tuner() -> None:
    if importlib.util.find_spec("ptc_ndof.studies.tune") is None:
        raise MissingDependencyError(
            "tuned gains need the tuner ptc_ndof.tune, which this installation does not have; "
            "run the benchmark with its default gains (drop --tuned / tuned=True)"
        )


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
    tuned: bool = False,
    trials: int = 30,
    backend: str = "processes",
    n_jobs: int | None = None,
    client: Any = None,
    progress: Callable[[int, int, dict[str, Any]], None] | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    time_limit: float | None = None,
) -> SweepTable:
    """Run every robot × plant × reference × controller (× gains) and return one row each.

    Args:
        robots: Robot specs (see :func:`ptc_ndof.load_robot`), a list or comma-separated.
        controllers: Controller specs, ``name[:param=value...]`` (default: every registered).
        plants: Plant specs, ``engine[:field=value...]`` (see the module docstring).
        references: Reference names (sine, high-frequency, step, min-jerk).
        duration: s, simulated time of every run.
        dt: s, control period.
        Tc: s, predefined time (given to the controllers that take it; metrics after it).
        nominal_mass_scale: Nominal masses = this × true (the paper's mismatch: 1.8).
        seed: Seed of every run (sensor noise, tuner).
        tuned: Also run every controller with gains from :func:`ptc_ndof.tune` (gains="tuned").
        trials: Tuner trials per cell (with ``tuned``).
        backend: "processes" (joblib), "serial", "dask" or "ray" (see :func:`ptc_ndof.sweep`).
        n_jobs: Parallel workers (default, and at most: every core).
        client: Dask client/address or Ray address (see :func:`ptc_ndof.sweep`).
        progress: ``progress(done, total, row)`` after each run, in this process.
        guard: Divergence bounds of every run.
        time_limit: s, wall-clock limit of each run (a tuned cell's tune included; default
            :func:`ptc_ndof.support.deadline.run_seconds`): a run still busy then is an
            "error" row naming the function it was in.

    Every cell is built before any run (:mod:`~ptc_ndof.studies.benchmark_cells`): a plant
    or controller spec that ``run`` would refuse is refused here, in one line.

    Returns:
        A :class:`~ptc_ndof.studies.sweep.SweepTable`, rows in matrix order (robot outermost, gains
        innermost), ``params`` = :data:`AXES`, ``meta`` with the backend, elapsed time and the
        RNEA time per robot.

    Raises:
        UnknownNameError: unknown robot, controller, engine, reference or backend.
        ParameterError: a malformed spec, a plant or controller option the cell refuses, a
            bad duration/dt/Tc/seed/trials/time_limit.
        MissingDependencyError: ``tuned`` without the tuner; the dask/ray extra; the MuJoCo
            engine without ``mujoco``.
    """
    ctrl_specs = parse_specs(controllers, "controller")
    plant_specs = parse_specs(plants, "plant")
    refs = _names(references, "reference", REFERENCES)
    robot_names = _names(robots, "robot", None)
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
    gains = GAINS if tuned else GAINS[:1]
    if tuned:
        _check_tuner()
    if any(p.name == "mujoco" for p in plant_specs) and importlib.util.find_spec("mujoco") is None:
        raise MissingDependencyError(
            'the mujoco plant needs mujoco: pip install "ptc-ndof[mujoco]"'
        )
    runner = get_backend(backend)  # the dask/ray extra is imported here, before any work
    clocks = {name: _RneaClock(load_robot(name)) for name in robot_names}  # unknown: fails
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
    tasks = _tasks(base, robot_names, plant_specs, refs, ctrl_specs, gains, trials, guard)
    tasks = [dataclasses.replace(task, time_limit=seconds) for task in tasks]
    start = time.perf_counter()
    rows: list[dict[str, Any]] = []
    # one cell a job: every cell is its own world (and its step cost is timed alone)
    for row in runner([[task] for task in tasks], jobs, client):
        if row["status"] == "interrupted":  # Ctrl-C reached the simulation loop
            raise KeyboardInterrupt
        rows.append(row)
        clocks[row["robot"]].blocks(200, 3)  # RNEA timed under the load of the matrix
        if progress is not None:
            progress(len(rows), len(tasks), row)
    rows.sort(key=lambda r: r["run"])
    rnea = {name: clock.median() for name, clock in clocks.items()}
    for row in rows:
        _finish(row, rnea[row["robot"]])
    meta = {
        "backend": backend,
        "n_jobs": 1 if backend == "serial" else jobs,
        "elapsed": time.perf_counter() - start,
        "runs": len(tasks),
        "rnea_us": rnea,
        "duration": duration,
        "dt": dt,
        "Tc": Tc,
        "nominal_mass_scale": nominal_mass_scale,
        "seed": base.seed,
        "trials": trials if tuned else None,
    }
    return SweepTable(rows, AXES, meta)


def _tasks(
    base: Scenario,
    robots: list[str],
    plants: list[Spec],
    refs: list[str],
    ctrls: list[Spec],
    gains: Sequence[str],
    trials: int,
    guard: DivergenceGuard,
) -> list[Task]:
    tasks: list[Task] = []
    for robot in robots:
        for plant in plants:
            plant_cfg = {"engine": plant.name, **plant.options}
            for ref in refs:
                for ctrl in ctrls:
                    for g in gains:
                        changes = {
                            "robot": robot,
                            "controller": ctrl.name,
                            "reference": ref,
                            "plant": plant_cfg,
                            "controller_params": dict(ctrl.options),
                        }
                        values = {
                            "robot": robot,
                            "plant": plant.label,
                            "reference": ref,
                            "controller": ctrl.label,
                            "gains": g,
                        }
                        prepare = _Tuned(trials, base.seed) if g == "tuned" else None
                        tasks.append(
                            Task(len(tasks), base, changes, {}, values, base.seed, prepare, guard)
                        )
    return tasks


def _finish(row: dict[str, Any], rnea: float) -> dict[str, Any]:
    """Add the RNEA columns and, for a diverged run, when, which joint and what."""
    step = row.get("us_per_step")
    row["rnea_us"] = rnea
    ok = isinstance(step, (int, float)) and math.isfinite(step) and rnea > 0
    row["step_over_rnea"] = float(step) / rnea if ok and step is not None else math.nan
    found = _DIVERGED.search(row.get("error") or "") if row["status"] == "diverged" else None
    row["diverged_at"] = float(row["t_end"]) if row["status"] == "diverged" else None
    row["diverged_joint"] = int(found["joint"]) if found else None
    row["diverged_what"] = found["what"] if found else None
    return row


def save_table(table: SweepTable, path: str | Path) -> Path:
    """Write the table atomically: CSV, or Parquet for a ``.parquet`` path (needs pyarrow).

    The file is written to a temporary file in the same folder, then moved over ``path``
    (:func:`ptc_ndof.support.atomic.atomic_write`), so an interrupted write never leaves a truncated
    table.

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
    plant, hollow = tuned gains. Runs that diverged or failed are listed in their panel.
    Returns the matplotlib Figure (saved to ``path`` when given).
    """
    from ptc_ndof.viz.benchmark_plot import plot_benchmark

    return plot_benchmark(table, path)
