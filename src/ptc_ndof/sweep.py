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
e.g. :func:`ptc_ndof.studies.seed_initial_state`), then :meth:`Scenario.run`. The simulation
is deterministic given the Scenario (the seed drives the plant's stochastic options), so a
sweep gives identical metrics on every backend; only the timings (``wall_time``,
``us_per_step``) differ.

A run that raises (a :class:`~ptc_ndof.errors.PtcError` such as
:class:`~ptc_ndof.errors.SimulationDiverged` or a bad parameter value, or any other exception)
becomes a row with ``status`` "diverged" or "error", the message in ``error`` and NaN
metrics; the sweep goes on.

Backends: ``"processes"`` (joblib's loky process pool, the default), ``"serial"`` (in this
process, in order), ``"dask"`` (``distributed``: the given ``client``, a scheduler address,
or a LocalCluster started and closed for the call) and ``"ray"`` (the running Ray instance,
an address, or a local one started and shut down for the call). Dask and Ray are optional
extras, imported only when asked for.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ptc_ndof import metrics
from ptc_ndof.controllers import controller_class
from ptc_ndof.errors import (
    MissingDependencyError,
    ParameterError,
    PtcError,
    SimulationDiverged,
    UnknownNameError,
)
from ptc_ndof.plant import PlantParams, default_plant_params
from ptc_ndof.robot import load_robot
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulate import DivergenceGuard

BACKENDS = ("processes", "serial", "dask", "ray")
PLANT_PREFIX = "plant."
CONTROLLER_PREFIX = "controller."
TIMINGS = ("wall_time", "us_per_step")  # columns that differ between identical runs
Progress = Callable[[int, int, dict[str, Any]], None]

_SCENARIO_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario))
_PLANT_FIELDS = tuple(f.name for f in dataclasses.fields(PlantParams))


# --------------------------------------------------------------------------------------------
# the table
# --------------------------------------------------------------------------------------------


@dataclass
class SweepTable:
    """Tidy results of a sweep: one row (a dict) per run, in grid order.

    Columns: ``run`` (index), one per grid key (the value of that run), ``seed``, ``status``
    ("complete", "diverged", "error" or "interrupted"), ``error`` (message or None), every
    metric of :func:`ptc_ndof.metrics.summary`, ``t_end`` (s, simulated time reached) and
    ``wall_time`` (s, build + simulation + metrics in the worker).

    Attributes:
        rows: One dict per run.
        params: The grid keys, in the order of the grid.
        meta: Backend, n_jobs, elapsed wall time of the whole sweep (s), grid and seeds.
    """

    rows: list[dict[str, Any]]
    params: tuple[str, ...] = ()
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.rows)

    def __repr__(self) -> str:
        return (f"SweepTable({len(self.rows)} runs, {len(self.failed)} failed, "
                f"params={self.params})")

    @property
    def columns(self) -> list[str]:
        """Every column name, in first-seen order."""
        names: dict[str, None] = {}
        for row in self.rows:
            names.update(dict.fromkeys(row))
        return list(names)

    @property
    def failed(self) -> list[dict[str, Any]]:
        """Rows whose status is not "complete"."""
        return [row for row in self.rows if row.get("status") != "complete"]

    def column(self, name: str) -> list[Any]:
        """The values of one column (None where a row lacks it)."""
        if name not in self.columns:
            raise UnknownNameError(f"no column {name!r}; columns: {', '.join(self.columns)}")
        return [row.get(name) for row in self.rows]

    def where(self, **values: Any) -> SweepTable:
        """The rows whose columns equal the given values, e.g. ``table.where(Tc=1.0)``."""
        rows = [row for row in self.rows
                if all(_same(row.get(k), v) for k, v in values.items())]
        return SweepTable(rows, self.params, dict(self.meta))

    def aggregate(self, metric: str, by: Sequence[str] | None = None) -> list[dict[str, Any]]:
        """Statistics of ``metric`` over the rows sharing the values of ``by``.

        Args:
            metric: Column to summarise (e.g. "ss_rms").
            by: Columns to group on (default: every grid key, i.e. statistics over seeds).

        Returns:
            One dict per group, in first-seen order: the ``by`` values, ``n`` (runs with a
            finite value), ``failed`` (runs whose status is not "complete"), ``mean``,
            ``std`` (sample standard deviation, 0 for one run), ``min`` and ``max`` (NaN
            when n = 0).
        """
        by = tuple(self.params if by is None else by)
        for name in (metric, *by):
            self.column(name)  # unknown name → error listing the columns
        groups: dict[tuple[Any, ...], list[float]] = {}
        labels: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        failed: dict[tuple[Any, ...], int] = {}
        for row in self.rows:
            values = tuple(row.get(k) for k in by)
            key = tuple(_hashable(v) for v in values)
            labels.setdefault(key, values)
            groups.setdefault(key, []).append(_finite_or_nan(row.get(metric)))
            failed[key] = failed.get(key, 0) + (row.get("status") != "complete")
        out = []
        for key, samples in groups.items():
            arr = np.asarray(samples, dtype=float)
            good = arr[np.isfinite(arr)]
            stats = {"n": int(good.size), "failed": failed[key]}
            if good.size:
                stats.update(mean=float(good.mean()),
                             std=float(good.std(ddof=1)) if good.size > 1 else 0.0,
                             min=float(good.min()), max=float(good.max()))
            else:
                stats.update(mean=math.nan, std=math.nan, min=math.nan, max=math.nan)
            out.append({**dict(zip(by, labels[key], strict=True)), **stats})
        return out

    def to_records(self) -> list[dict[str, Any]]:
        """JSON-able rows: NaN and inf become None, tuples become lists."""
        return [{k: _json_cell(v) for k, v in row.items()} for row in self.rows]

    def to_csv(self, path: str | Path) -> Path:
        """Write the rows as CSV (floats at full precision, lists as JSON); returns the path.

        :meth:`read_csv` reads it back to an equal table.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        columns = self.columns
        with path.open("w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(columns)
            for row in self.rows:
                writer.writerow([_csv_cell(row.get(c)) for c in columns])
        return path

    @classmethod
    def read_csv(cls, path: str | Path, params: Sequence[str] | None = None) -> SweepTable:
        """Read a CSV written by :meth:`to_csv`.

        Args:
            path: The CSV file.
            params: The grid keys (default: the columns between ``run`` and ``seed``).
        """
        path = Path(path)
        if not path.is_file():
            raise ParameterError(f"no sweep CSV at {str(path)!r}")
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            try:
                header = next(reader)
            except StopIteration:
                raise ParameterError(f"{str(path)!r} is empty, not a sweep CSV") from None
            try:
                rows = [dict(zip(header, map(_parse_cell, line), strict=True)) for line in reader]
            except ValueError:
                raise ParameterError(f"{str(path)!r}: line {reader.line_num} does not have the "
                                     f"{len(header)} columns of the header") from None
        if params is None:
            lo = header.index("run") + 1 if "run" in header else 0
            hi = header.index("seed") if "seed" in header else lo
            params = header[lo:hi]
        return cls(rows, tuple(params))

    def to_parquet(self, path: str | Path) -> Path:
        """Write the rows as a Parquet file (needs pyarrow); returns the path."""
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError as exc:
            raise MissingDependencyError(
                "writing Parquet needs pyarrow: pip install pyarrow (or write CSV with to_csv)"
            ) from exc
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        columns = self.columns
        data = {c: [_parquet_cell(row.get(c)) for row in self.rows] for c in columns}
        pq.write_table(pa.table(data), path)
        return path

    def save(self, path: str | Path) -> Path:
        """Write CSV, or Parquet when ``path`` ends in ``.parquet``; returns the path."""
        if Path(path).suffix == ".parquet":
            return self.to_parquet(path)
        return self.to_csv(path)

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame`` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as exc:
            raise MissingDependencyError(
                "to_pandas needs pandas: pip install pandas (the rows are plain dicts in .rows)"
            ) from exc
        return pd.DataFrame(self.rows, columns=self.columns)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return _hashable(a) == _hashable(b)


def _hashable(value: Any) -> Any:
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(_hashable(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, _hashable(v)) for k, v in value.items()))
    return value


def _finite_or_nan(value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        return math.nan
    return x if math.isfinite(x) else math.nan


def _plain(value: Any) -> Any:
    """numpy scalars/arrays → Python numbers/lists (CSV, JSON and pickles stay simple)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _json_cell(value: Any) -> Any:
    value = _plain(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_json_cell(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    return repr(value)


def _csv_cell(value: Any) -> str:
    value = _plain(value)
    if value is None:
        return ""
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    if isinstance(value, (bool, int, float, str)):
        return str(value)  # str(float) is the shortest repr that round-trips
    return repr(value)


def _parse_cell(text: str) -> Any:
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    if text[0] in "[{":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _parquet_cell(value: Any) -> Any:
    value = _plain(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)  # metric columns mix ints with NaN
    return value


# --------------------------------------------------------------------------------------------
# grid → tasks
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Task:
    """One run, shipped to a worker (plain data: pickles).

    The worker builds ``replace(base, **changes, seed=seed)``, so an impossible value (which
    Scenario rejects at construction) fails that run only.
    """

    index: int
    base: Scenario
    changes: dict[str, Any]
    plant: dict[str, Any]
    values: dict[str, Any]
    seed: int
    prepare: Callable[[Scenario], Scenario] | None
    guard: DivergenceGuard


def expand_grid(grid: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every combination of the grid's values, the last key varying fastest.

    A value that is a string or not iterable counts as a one-value axis.

    Raises:
        ParameterError: An axis has no values or a key is not a string.
    """
    axes = _axes(grid)
    keys = list(axes)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*axes.values())]


def _axes(grid: Mapping[str, Any]) -> dict[str, list[Any]]:
    if not isinstance(grid, Mapping):
        raise ParameterError(f"grid must be a dict of name → list of values, got {grid!r}")
    axes = {}
    for key, values in grid.items():
        if not isinstance(key, str):
            raise ParameterError(f"grid keys must be strings, got {key!r}")
        axes[key] = _axis(key, values)
    return axes


def _axis(key: str, values: Any) -> list[Any]:
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        return [_plain(values)]
    out = [_plain(v) for v in values]
    if not out:
        raise ParameterError(f"grid axis {key!r} has no values; give at least one")
    return out


def _resolve_key(key: str, controllers: Sequence[str]) -> tuple[str, str]:
    """(kind, name): kind is "scenario", "plant" or "controller"."""
    ctrl_fields = set()
    for name in controllers:
        ctrl_fields.update(f.name for f in dataclasses.fields(controller_class(name).Params))
    if key == "seed":
        raise ParameterError("'seed' is not a grid key: pass seeds=range(n) to sweep()")
    if key.startswith(PLANT_PREFIX):
        name = key[len(PLANT_PREFIX):]
        if name not in _PLANT_FIELDS:
            raise ParameterError(f"unknown plant parameter {name!r} in grid key {key!r}; "
                                 f"known: {', '.join(_PLANT_FIELDS)}")
        return "plant", name
    if key.startswith(CONTROLLER_PREFIX):
        name = key[len(CONTROLLER_PREFIX):]
        if name not in ctrl_fields:
            raise ParameterError(
                f"unknown parameter {name!r} in grid key {key!r} for controller(s) "
                f"{', '.join(controllers)}; known: {', '.join(sorted(ctrl_fields))}")
        return "controller", name
    if key in _SCENARIO_FIELDS:
        return "scenario", key
    if key in _PLANT_FIELDS and key in ctrl_fields:
        raise ParameterError(f"grid key {key!r} is both a plant and a controller parameter; "
                             f"write 'plant.{key}' or 'controller.{key}'")
    if key in _PLANT_FIELDS:
        return "plant", key
    if key in ctrl_fields:
        return "controller", key
    raise ParameterError(
        f"unknown grid key {key!r}: not a Scenario field ({', '.join(_SCENARIO_FIELDS)}), "
        f"a plant parameter ({', '.join(_PLANT_FIELDS)}) or a parameter of "
        f"{', '.join(controllers)} ({', '.join(sorted(ctrl_fields))})"
    )


def _seeds(seeds: Iterable[int]) -> list[int]:
    if isinstance(seeds, (int, np.integer)) or not isinstance(seeds, Iterable):
        raise ParameterError(f"seeds must be an iterable of integers, e.g. range(3); got {seeds!r}")
    out = []
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ParameterError(f"each seed must be an integer ≥ 0, got {seed!r}")
        out.append(int(seed))
    if not out:
        raise ParameterError("seeds is empty; give at least one, e.g. range(1)")
    return out


def make_tasks(base: Scenario, grid: Mapping[str, Any], seeds: Iterable[int] = range(1),
               prepare: Callable[[Scenario], Scenario] | None = None,
               guard: DivergenceGuard = DivergenceGuard()) -> list[_Task]:
    """The runs of a sweep, in order: combinations of the grid (see :func:`expand_grid`),
    seeds innermost. Validates every key before anything runs."""
    if not isinstance(base, Scenario):
        raise ParameterError(f"base must be a Scenario, got {type(base).__name__}")
    if prepare is not None and not callable(prepare):
        raise ParameterError(f"prepare must be a function Scenario -> Scenario, got {prepare!r}")
    seed_list = _seeds(seeds)
    grid = _axes(grid)  # iterators are consumed once, here
    combos = expand_grid(grid)
    controllers = [str(c) for c in _axis("controller", grid.get("controller", base.controller))]
    kinds = {key: _resolve_key(key, controllers) for key in grid}
    plant_names = [name for kind, name in kinds.values() if kind == "plant"]
    ctrl_names = [name for kind, name in kinds.values() if kind == "controller"]
    for names, what in ((plant_names, "plant"), (ctrl_names, "controller")):
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(f"grid sets the {what} parameter(s) {dup} twice (with and "
                                 "without the prefix); keep one key")
    tasks = []
    for combo in combos:
        direct: dict[str, Any] = {}
        plant: dict[str, Any] = {}
        ctrl: dict[str, Any] = {}
        for key, value in combo.items():
            kind, name = kinds[key]
            {"scenario": direct, "plant": plant, "controller": ctrl}[kind][name] = value
        if ctrl:
            direct["controller_params"] = {**base.controller_params,
                                           **direct.get("controller_params", {}), **ctrl}
        for seed in seed_list:
            tasks.append(_Task(len(tasks), base, direct, plant, combo, seed, prepare, guard))
    return tasks


# --------------------------------------------------------------------------------------------
# one run (executed in the worker)
# --------------------------------------------------------------------------------------------


def run_task(task: _Task) -> dict[str, Any]:
    """Run one task and return its row; never raises for a failing run."""
    start = time.perf_counter()
    row: dict[str, Any] = {"run": task.index, **task.values, "seed": task.seed,
                           "status": "complete", "error": None}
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
    row.update({k: _plain(v) for k, v in values.items()})
    row["t_end"] = t_end
    row["wall_time"] = time.perf_counter() - start
    return row


def _plant(scenario: Scenario, robot: Any, overrides: dict[str, Any]) -> PlantParams:
    """The scenario's plant (PlantParams, dict of overrides or None) with ``overrides``."""
    plant = scenario.plant
    if isinstance(plant, Mapping):
        return dataclasses.replace(default_plant_params(robot), **{**plant, **overrides})
    return dataclasses.replace(plant or default_plant_params(robot), **overrides)


def _failed_row(task: _Task, exc: BaseException) -> dict[str, Any]:
    """Row for a run whose worker failed outside :func:`run_task` (crash, lost worker)."""
    return {"run": task.index, **task.values, "seed": task.seed, "status": "error",
            "error": f"worker failed: {type(exc).__name__}: {exc}",
            **dict.fromkeys(metrics.METRICS, math.nan), "t_end": math.nan,
            "wall_time": math.nan}


# --------------------------------------------------------------------------------------------
# backends
# --------------------------------------------------------------------------------------------


def _run_serial(tasks: list[_Task], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    for task in tasks:
        yield run_task(task)


def _run_processes(tasks: list[_Task], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    from joblib import Parallel, delayed

    parallel = Parallel(n_jobs=n_jobs, return_as="generator_unordered", batch_size=1)
    yield from parallel(delayed(run_task)(task) for task in tasks)


def _import_dask() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise MissingDependencyError(
            'backend "dask" needs dask.distributed: pip install "ptc-ndof[dask]"'
        ) from exc
    return distributed


def _run_dask(tasks: list[_Task], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    distributed = _import_dask()
    owned: list[Any] = []  # what this call started and must close
    if client is None:
        cluster = distributed.LocalCluster(n_workers=n_jobs, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
        owned.append(cluster)
        client = distributed.Client(cluster)
        owned.insert(0, client)
    elif isinstance(client, str):
        client = distributed.Client(client)
        owned.append(client)
    try:
        futures = client.map(run_task, tasks, pure=False)
        by_future = dict(zip(futures, tasks, strict=True))
        for future in distributed.as_completed(futures):
            try:
                yield future.result()
            except Exception as exc:  # lost worker, unpicklable result...
                yield _failed_row(by_future[future], exc)
    finally:
        for obj in owned:
            obj.close()


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as exc:
        raise MissingDependencyError(
            'backend "ray" needs ray: pip install "ptc-ndof[ray]"'
        ) from exc
    return ray


def _run_ray(tasks: list[_Task], n_jobs: int, client: Any) -> Iterator[dict[str, Any]]:
    ray = _import_ray()
    started = False
    if not ray.is_initialized():
        if isinstance(client, str):
            ray.init(address=client)
        else:
            ray.init(num_cpus=n_jobs, include_dashboard=False)
        started = True
    try:
        remote = ray.remote(num_cpus=1)(run_task)
        refs = {remote.remote(task): task for task in tasks}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            try:
                yield ray.get(done[0])
            except Exception as exc:  # worker crash: ray.exceptions.RayError
                yield _failed_row(refs[done[0]], exc)
    finally:
        if started:
            ray.shutdown()


_BACKENDS: dict[str, Callable[[list[_Task], int, Any], Iterator[dict[str, Any]]]] = {
    "processes": _run_processes,
    "serial": _run_serial,
    "dask": _run_dask,
    "ray": _run_ray,
}


def _n_jobs(n_jobs: int | None) -> int:
    cores = os.cpu_count() or 1
    if n_jobs is None or n_jobs == -1:
        return cores
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs < 1:
        raise ParameterError(f"n_jobs must be an integer ≥ 1 (or -1/None for all {cores} "
                             f"cores), got {n_jobs!r}")
    return int(n_jobs)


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
            call (default: every core, ``os.cpu_count()``).
        client: Dask: a ``distributed.Client`` or a scheduler address (default: a LocalCluster
            of ``n_jobs`` single-threaded worker processes, closed on return). Ray: a cluster
            address (default: the running Ray, else a local one shut down on return).
            Must be None for the other backends.
        progress: Called in this process as ``progress(done, total, row)`` after each run.
        prepare: Picklable function applied to each run's Scenario before it runs (e.g. to
            derive the initial state from the seed, :func:`ptc_ndof.studies.seed_initial_state`).
        guard: Divergence bounds of every run.

    Returns:
        The :class:`SweepTable`, rows in grid order whatever the completion order.

    Raises:
        ParameterError: Unknown grid key, empty axis, bad seeds or n_jobs.
        UnknownNameError: Unknown backend or controller name.
        MissingDependencyError: backend "dask" or "ray" without its extra installed.
    """
    if backend not in _BACKENDS:
        raise UnknownNameError(f"unknown sweep backend {backend!r}; known: {', '.join(BACKENDS)}")
    if client is not None and backend not in ("dask", "ray"):
        raise ParameterError(f"client is only used by the dask and ray backends, not {backend!r}")
    jobs = _n_jobs(n_jobs)
    seed_list = _seeds(seeds)
    axes = _axes(grid)
    tasks = make_tasks(base, axes, seed_list, prepare, guard)
    if backend == "dask":
        _import_dask()  # fail before any work
    elif backend == "ray":
        _import_ray()
    start = time.perf_counter()
    rows: list[dict[str, Any]] = []
    for row in _BACKENDS[backend](tasks, jobs, client):
        if row["status"] == "interrupted":  # Ctrl-C reached the simulation loop
            raise KeyboardInterrupt
        rows.append(row)
        if progress is not None:
            progress(len(rows), len(tasks), row)
    rows.sort(key=lambda r: r["run"])
    meta = {"backend": backend, "n_jobs": 1 if backend == "serial" else jobs,
            "elapsed": time.perf_counter() - start, "runs": len(tasks), "grid": axes,
            "seeds": seed_list}
    return SweepTable(rows, tuple(axes), meta)
