"""The cells of a benchmark and the runs each one gives.

A cell is a robot × plant × reference × controller. It is tuned once (:func:`tune_cell`, in a
worker: :func:`ptc_ndof.tune` with the benchmark's trials, objective and seed, the spec's own
options fixed), then run as sweep tasks (:func:`cell_tasks`): the default and the tuned gains on
the condition they were tuned on (``check`` "tuned-on"), the ablations, and both gain sets on
the held-out condition (:class:`HeldOut`: another reference, another seed, sensor noise on).

Ablations keep every other gain and switch one part off: PTC-RLC without the Actor
(``actor=false``: what the learning alone adds) and Slotine–Li with Γ = 0 (``gamma=0``: what
the adaptation alone adds, against the same Λ and K_D).
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from ptc_ndof.controllers import PTCRLC, SlotineLi, controller_class
from ptc_ndof.controllers.base import make_params
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation import metrics
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.studies.benchmark.specs import Spec
from ptc_ndof.studies.sweep.grid import Task

__all__ = [
    "ABLATIONS",
    "TRIAL_METRICS",
    "Cell",
    "HeldOut",
    "TuneJob",
    "ablations_of",
    "cell_tasks",
    "tune_cell",
]

TRIAL_METRICS = ("ss_rms", "torque_tv", "peak_torque", "saturation", "e_at_Tc")
"""The metrics a kept trial carries (the tuner's: ss_rms over its window)."""

ABLATIONS: dict[type, tuple[str, Any, str]] = {
    PTCRLC: ("actor", False, "actor=false"),
    SlotineLi: ("gamma", 0.0, "gamma=0"),
}
"""Controller class → (parameter, value, label) of its ablation (the learning part off)."""


@dataclass(frozen=True)
class HeldOut:
    """The condition tuned gains are also checked on, which the tuner never saw.

    Attributes:
        reference: The reference (None: "min-jerk", or "sine" for a cell tuned on min-jerk).
        seed_offset: Added to the benchmark's seed (the plant's sensor noise).
        noise_q: rad, sensor noise on the measured q.
        noise_v: rad/s, sensor noise on the measured v.
    """

    reference: str | None = None
    seed_offset: int = 1
    noise_q: float = 1e-4
    noise_v: float = 1e-2

    def reference_for(self, tuned_on: str) -> str:
        if self.reference is not None:
            return self.reference
        return "sine" if tuned_on == "min-jerk" else "min-jerk"

    def describe(self, tuned_on: str, seed: int) -> str:
        """One line: what differs from the tuned-on condition."""
        return (
            f"reference {self.reference_for(tuned_on)}, seed {seed + self.seed_offset}, "
            f"sensor noise {self.noise_q:g} rad / {self.noise_v:g} rad/s"
        )


@dataclass(frozen=True)
class Cell:
    """One robot × plant × reference × controller of the matrix."""

    robot: str
    plant: Spec
    reference: str
    controller: Spec

    def changes(self) -> dict[str, Any]:
        """The Scenario fields of this cell (on top of the benchmark's base scenario)."""
        return {
            "robot": self.robot,
            "controller": self.controller.name,
            "reference": self.reference,
            "plant": {"engine": self.plant.name, **self.plant.options},
            "controller_params": dict(self.controller.options),
        }

    def scenario(self, base: Scenario) -> Scenario:
        return dataclasses.replace(base, **self.changes())

    def values(self, gains: str, check: str) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "plant": self.plant.label,
            "reference": self.reference,
            "controller": self.controller.label,
            "gains": gains,
            "check": check,
        }


def ablations_of(name: str) -> list[tuple[str, Any, str]]:
    """The ablations of controller ``name`` (empty when its learning part is already off)."""
    cls = controller_class(name)
    out = []
    for base, (param, value, label) in ABLATIONS.items():
        if issubclass(cls, base):
            default = getattr(make_params(cls.Params, dict(cls.defaults)), param)
            if default != value:
                out.append((param, value, label))
    return out


@dataclass(frozen=True)
class TuneJob:
    """One cell to tune (plain data: it pickles to a worker)."""

    scenario: Scenario
    trials: int
    objective: Any
    seed: int
    fixed: dict[str, Any]
    keep_trials: bool = False


def tune_cell(job: TuneJob) -> dict[str, Any]:
    """Tune one cell in this process; never raises (``error`` says what failed).

    Returns:
        ``params`` (the tuned controller parameters, the spec's fixed options included),
        ``objective`` and ``default_objective`` (the tuner's), ``source``, ``wall_time``;
        with ``keep_trials`` also ``trials`` (every trial's searched values and metrics) and
        ``defaults`` (the defaults' metrics).
    """
    from ptc_ndof.studies.tune import tune

    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # one feasibility note per cell is the rows' job
            found = tune(
                job.scenario,
                trials=job.trials,
                objective=job.objective,
                backend="serial",
                seed=job.seed,
                fixed=job.fixed or None,
                n_jobs=1,
                batch_size=4,  # few trials a cell: TPE learns between small lockstep batches
            )
    except Exception as exc:  # a cell's tuning must not end the benchmark
        return {"error": f"tuning failed: {type(exc).__name__}: {exc}", "params": None}
    if found.meta.get("status") == "interrupted":  # Ctrl-C reached the cell's tune
        raise KeyboardInterrupt
    out = {
        "params": {**found.params, **job.fixed},
        "objective": found.objective,
        "default_objective": found.default_objective,
        "source": found.source,
        "wall_time": time.perf_counter() - start,
        "error": None,
    }
    if job.keep_trials:
        keep = ("trial", "status", "objective", *TRIAL_METRICS)
        out["trials"] = [
            {k: row.get(k) for k in (*keep, *found.space)} for row in found.meta["_rows"].rows
        ]
        out["defaults"] = {k: found.default_metrics.get(k) for k in ("status", *TRIAL_METRICS)}
    return out


def cell_tasks(
    cell: Cell,
    base: Scenario,
    gains: Sequence[str],
    tuned: dict[str, Any] | None,
    held_out: HeldOut | None,
    ablations: bool,
    guard: DivergenceGuard,
    index: Callable[[], int],
) -> list[Task | dict[str, Any]]:
    """The runs of one cell, in table order; a dict instead of a Task is a row already made
    (a tuned run whose tuning failed)."""
    changes = cell.changes()
    sets: list[tuple[str, dict[str, Any] | None]] = []
    for g in gains:
        params = dict(cell.controller.options) if g == "default" else _tuned_params(tuned)
        sets.append((g, params))
        for param, value, label in ablations_of(cell.controller.name) if ablations else ():
            sets.append((f"{g}:{label}", None if params is None else {**params, param: value}))
    out: list[Task | dict[str, Any]] = []
    for label, params in sets:
        out.append(
            _task(
                cell, base, changes, label, "tuned-on", params, {}, base.seed, guard, index, tuned
            )
        )
    if held_out is not None:
        plant = {"noise_q": held_out.noise_q, "noise_v": held_out.noise_v}
        moved = {**changes, "reference": held_out.reference_for(cell.reference)}
        for label, params in sets:
            if ":" in label:  # ablations on the tuned-on condition only
                continue
            seed = base.seed + held_out.seed_offset
            out.append(
                _task(
                    cell, base, moved, label, "held-out", params, plant, seed, guard, index, tuned
                )
            )
    return out


def _tuned_params(tuned: dict[str, Any] | None) -> dict[str, Any] | None:
    if tuned is None or tuned.get("params") is None:
        return None
    return dict(tuned["params"])


def _task(
    cell: Cell,
    base: Scenario,
    changes: dict[str, Any],
    label: str,
    check: str,
    params: dict[str, Any] | None,
    plant: dict[str, Any],
    seed: int,
    guard: DivergenceGuard,
    index: Callable[[], int],
    tuned: dict[str, Any] | None,
) -> Task | dict[str, Any]:
    values = cell.values(label, check)
    if params is None:  # its gains never came: the row says why
        error = (tuned or {}).get("error") or "no tuned gains"
        return {
            "run": index(),
            **values,
            "seed": seed,
            "status": "error",
            "error": error,
            **dict.fromkeys(metrics.METRICS, math.nan),
            "t_end": math.nan,
            "wall_time": math.nan,
        }
    task_changes = {**changes, "controller_params": params}
    return Task(index(), base, task_changes, plant, values, seed, None, guard)
