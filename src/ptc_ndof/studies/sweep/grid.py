"""Grid → tasks: expand a grid × seeds into the runs of a sweep, resolving every grid key
(Scenario field, plant parameter or controller parameter) before anything runs."""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
from collections.abc import Callable, Iterable, Mapping, Sequence, Sized
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ptc_ndof.controllers import controller_class
from ptc_ndof.errors import ParameterError
from ptc_ndof.plant import PlantParams
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.studies.sweep.cells import plain
from ptc_ndof.support import validation
from ptc_ndof.support.limits import require_memory

__all__ = [
    "CONTROLLER_PREFIX",
    "PLANT_PREFIX",
    "Task",
    "expand_grid",
    "make_tasks",
    "parse_axes",
    "parse_axis",
    "parse_seeds",
]

PLANT_PREFIX = "plant."
CONTROLLER_PREFIX = "controller."

_SCENARIO_FIELDS = tuple(f.name for f in dataclasses.fields(Scenario))
_PLANT_FIELDS = tuple(f.name for f in dataclasses.fields(PlantParams))


@dataclass(frozen=True)
class Task:
    """One run, shipped to a worker (plain data: pickles).

    The worker builds ``replace(base, **changes, seed=seed)``, so an impossible value (which
    Scenario rejects at construction) fails that run only. ``time_limit`` (s, None: none)
    bounds the run's wall-clock time; ``parent`` is the pid of the process that made the task
    (a worker it started exits when it dies: :func:`ptc_ndof.support.deadline.watch_parent`).
    """

    index: int
    base: Scenario
    changes: dict[str, Any]
    plant: dict[str, Any]
    values: dict[str, Any]
    seed: int
    prepare: Callable[[Scenario], Scenario] | None
    guard: DivergenceGuard
    time_limit: float | None = None
    parent: int = field(default_factory=os.getpid)


def expand_grid(grid: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Every combination of the grid's values, the last key varying fastest.

    A value that is a string or not iterable counts as a one-value axis.

    Raises:
        ParameterError: An axis has no values or a key is not a string.
    """
    axes = parse_axes(grid)
    keys = list(axes)
    return [dict(zip(keys, combo, strict=True)) for combo in itertools.product(*axes.values())]


def parse_axes(grid: Mapping[str, Any]) -> dict[str, list[Any]]:
    """The grid as name → list of values; a string or non-iterable value is one value."""
    if not isinstance(grid, Mapping):
        raise ParameterError(f"grid must be a dict of name → list of values, got {grid!r:.80}")
    axes = {}
    for key, values in grid.items():
        if not isinstance(key, str):
            raise ParameterError(f"grid keys must be strings, got {key!r:.80}")
        axes[key] = parse_axis(key, values)
    return axes


def parse_axis(key: str, values: Any) -> list[Any]:
    """One axis as a list of plain values (a string or non-iterable is a single value)."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        return [plain(values)]
    out = [plain(v) for v in values]
    if not out:
        raise ParameterError(f"grid axis {key!r} has no values; give at least one")
    return out


def _resolve_key(key: str, controllers: Sequence[str]) -> tuple[str, str]:
    """(kind, name): kind is "scenario", "plant" or "controller"."""
    ctrl_fields: set[str] = set()
    for name in controllers:
        ctrl_fields.update(f.name for f in dataclasses.fields(controller_class(name).Params))
    if key == "seed":
        raise ParameterError("'seed' is not a grid key: pass seeds=range(n) to sweep()")
    if key.startswith(PLANT_PREFIX):
        name = key[len(PLANT_PREFIX) :]
        if name not in _PLANT_FIELDS:
            raise ParameterError(
                f"unknown plant parameter {name!r} in grid key {key!r}; "
                f"known: {', '.join(_PLANT_FIELDS)}"
            )
        return "plant", name
    if key.startswith(CONTROLLER_PREFIX):
        name = key[len(CONTROLLER_PREFIX) :]
        if name not in ctrl_fields:
            raise ParameterError(
                f"unknown parameter {name!r} in grid key {key!r} for controller(s) "
                f"{', '.join(controllers)}; known: {', '.join(sorted(ctrl_fields))}"
            )
        return "controller", name
    if key in _SCENARIO_FIELDS:
        return "scenario", key
    if key in _PLANT_FIELDS and key in ctrl_fields:
        raise ParameterError(
            f"grid key {key!r} is both a plant and a controller parameter; "
            f"write 'plant.{key}' or 'controller.{key}'"
        )
    if key in _PLANT_FIELDS:
        return "plant", key
    if key in ctrl_fields:
        return "controller", key
    raise ParameterError(
        f"unknown grid key {key!r}: not a Scenario field ({', '.join(_SCENARIO_FIELDS)}), "
        f"a plant parameter ({', '.join(_PLANT_FIELDS)}) or a parameter of "
        f"{', '.join(controllers)} ({', '.join(sorted(ctrl_fields))})"
    )


RUN_BYTES = 8 * 2**10
"""Memory one run of a sweep keeps before and after it runs (its task and its row)."""


def require_runs(count: int) -> None:
    """ResourceLimitError when ``count`` runs would not fit in the memory limit."""
    require_memory(
        float(count) * RUN_BYTES,
        f"sweep would need {{size}} to keep its {count} runs",
        "give fewer seeds or grid values",
    )


def parse_seeds(seeds: Iterable[int]) -> list[int]:
    """The seeds as a list of ints ≥ 0, or ParameterError."""
    if isinstance(seeds, (int, np.integer)) or not isinstance(seeds, Iterable):
        raise ParameterError(
            f"seeds must be an iterable of integers, e.g. range(3); got {seeds!r:.80}"
        )
    if isinstance(seeds, Sized):
        require_runs(len(seeds))  # before a range(10**10) is walked
    out = []
    for seed in seeds:
        out.append(validation.seed(seed, "each seed"))
    if not out:
        raise ParameterError("seeds is empty; give at least one, e.g. range(1)")
    return out


def make_tasks(
    base: Scenario,
    grid: Mapping[str, Any],
    seeds: Iterable[int] = range(1),
    prepare: Callable[[Scenario], Scenario] | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    time_limit: float | None = None,
) -> list[Task]:
    """The runs of a sweep, in order: combinations of the grid (see :func:`expand_grid`),
    seeds innermost, each bounded by ``time_limit`` s. Validates every key before anything
    runs."""
    if not isinstance(base, Scenario):
        raise ParameterError(f"base must be a Scenario, got {type(base).__name__}")
    if prepare is not None and not callable(prepare):
        raise ParameterError(f"prepare must be a function Scenario -> Scenario, got {prepare!r}")
    seed_list = parse_seeds(seeds)
    grid = parse_axes(grid)  # iterators are consumed once, here
    require_runs(math.prod(len(values) for values in grid.values()) * len(seed_list))
    combos = expand_grid(grid)
    controllers = [
        str(c) for c in parse_axis("controller", grid.get("controller", base.controller))
    ]
    kinds = {key: _resolve_key(key, controllers) for key in grid}
    plant_names = [name for kind, name in kinds.values() if kind == "plant"]
    ctrl_names = [name for kind, name in kinds.values() if kind == "controller"]
    for names, what in ((plant_names, "plant"), (ctrl_names, "controller")):
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ParameterError(
                f"grid sets the {what} parameter(s) {dup} twice (with and "
                "without the prefix); keep one key"
            )
    tasks: list[Task] = []
    for combo in combos:
        direct: dict[str, Any] = {}
        plant: dict[str, Any] = {}
        ctrl: dict[str, Any] = {}
        for key, value in combo.items():
            kind, name = kinds[key]
            {"scenario": direct, "plant": plant, "controller": ctrl}[kind][name] = value
        if ctrl:
            direct["controller_params"] = {
                **base.controller_params,
                **direct.get("controller_params", {}),
                **ctrl,
            }
        for seed in seed_list:
            tasks.append(
                Task(len(tasks), base, direct, plant, combo, seed, prepare, guard, time_limit)
            )
    return tasks
