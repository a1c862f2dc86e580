"""What the tuner checks before its first trial: seed, batch and worker counts, memory, the
search space and the fixed values (each range's ends and the fixed values build a
controller), and the objective (a finite number on the defaults' run); and the objective's
value of each trial.

Each failure is one :class:`~ptc_ndof.errors.ParameterError` line naming the input to change.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import ObjectiveError, ParameterError, PtcError
from ptc_ndof.support import validation
from ptc_ndof.support.limits import require_memory

if TYPE_CHECKING:
    from ptc_ndof.scenario import Built
    from ptc_ndof.studies.tune.space import Range

__all__ = [
    "BATCH_SIZE",
    "MAX_BATCH",
    "MAX_SEED",
    "TRIAL_BYTES",
    "check_objective",
    "check_params",
    "jobs",
    "no_timing",
    "objective_value",
    "seed",
    "trial_memory",
]

MAX_SEED = 2**32 - 1
"""Largest seed of the optimiser's sampler (numpy's legacy seeding)."""
MAX_BATCH = 1024
"""Most trials asked at once (``n_jobs``): the optimiser holds every asked trial."""
TRIAL_BYTES = 16 * 2**10
"""Memory one trial keeps (its row and the optimiser's history: ~8 KiB measured, doubled)."""


def seed(value: Any) -> int:
    """The optimiser's seed: an integer in [0, 2**32 - 1]."""
    out = validation.seed(value)
    if out > MAX_SEED:
        raise ParameterError(f"seed must be an integer in [0, {MAX_SEED}] (2**32 - 1), got {out}")
    return out


BATCH_SIZE = 8
"""Trials per lockstep batch by default (the optimiser asks that many at once)."""


def jobs(n_jobs: Any, trials: int, batch_size: Any = None) -> tuple[int, int]:
    """(trials per batch, workers): ``batch_size`` trials asked at once and run as lockstep
    batches (default: ``max(8, n_jobs)``), split over ``n_jobs`` workers (default: every
    core), at most as many as the machine has cores."""
    cores = os.cpu_count() or 1
    workers = cores if n_jobs is None else validation.integer("n_jobs", n_jobs, 1)
    if workers > MAX_BATCH:
        raise ParameterError(
            f"n_jobs must be at most {MAX_BATCH}, got {workers}; the workers are at most this "
            f"machine's {cores} cores anyway"
        )
    batch = (
        max(BATCH_SIZE, workers)
        if batch_size is None
        else validation.integer("batch_size", batch_size, 1, "(trials run in one batch)")
    )
    if batch > MAX_BATCH:
        raise ParameterError(f"batch_size must be at most {MAX_BATCH} trials, got {batch}")
    batch = min(batch, trials)
    return batch, min(workers, cores, batch)


def trial_memory(trials: int) -> None:
    """ResourceLimitError when ``trials`` would not fit in the memory limit."""
    require_memory(
        float(trials) * TRIAL_BYTES,
        f"tune would need {{size}} to keep its {trials} trials",
        "run fewer trials",
    )


def no_timing(scenario_fields: Any, space: Mapping[str, Any], fixed: Mapping[str, Any]) -> None:
    """No Scenario field (dt, Tc: the simulation's timing) in ``space`` or ``fixed``."""
    for where, names in (("space", space), ("fixed", fixed)):
        for name in names:
            if name in scenario_fields:
                raise ParameterError(
                    f"{where}: {name!r} sets the simulation itself (Scenario.{name}), not a "
                    f"gain of the controller; set it on the Scenario "
                    f"(scenario.with_params({name}=...)) and tune the gains"
                )


def check_params(
    built: Built,
    ranges: Mapping[str, Range],
    constant: Mapping[str, Any],
    fixed: Mapping[str, Any],
) -> None:
    """Build the controller with the fixed values, and at both ends of every range.

    Raises:
        ParameterError: naming the fixed value or the end of the range that is refused.
    """
    params = built.controller.params
    base = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    base.update(constant)
    build = functools.partial(_build, type(built.controller), built.nominal)
    build(base, "fixed" if fixed else "the scenario's gains", fixed)
    middle = {n: _middle(r) for n, r in ranges.items()}
    to_params = getattr(ranges, "params", None)  # a designed space maps quantities to gains
    for name, rng in ranges.items():
        for end, value in (("low", rng.low), ("high", rng.high)):
            values = {**middle, name: value}
            gains = to_params(values) if to_params is not None else values
            build({**base, **gains}, f"space[{name!r}] {end} end {value:g}", None)


def _middle(rng: Range) -> float:
    """The centre of a range (geometric on a log range)."""
    if rng.log and rng.low > 0:
        return math.sqrt(rng.low * rng.high)
    return 0.5 * (rng.low + rng.high)


def _build(
    cls: Any, nominal: Any, params: dict[str, Any], what: str, shown: Mapping[str, Any] | None
) -> None:
    import warnings

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # e.g. chi <= 1 at one end: the trials say
            cls.build(nominal, **params)
    except PtcError as exc:
        given = "" if not shown else f" {validation.short(dict(shown), 120)}"
        raise ParameterError(f"{what}{given}: {validation.short(exc, 300)}") from exc


def objective_value(
    score: Callable[..., Any], m: Mapping[str, Any], m0: Mapping[str, Any]
) -> float:
    """``score(m, m0)`` as a float: NaN/inf stay (the trial is pruned); anything but a real
    number, or an exception, is :class:`ObjectiveError`."""
    try:
        value = score(m, m0)
    except Exception as exc:
        raise ObjectiveError(f"raised {type(exc).__name__}: {validation.short(exc, 200)}") from exc
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ObjectiveError(f"returned {validation.short(value)}, not a number")
    if isinstance(value, (complex, np.complexfloating)):
        raise ObjectiveError(f"returned the complex number {value!r}")
    return float(value)


def check_objective(score: Callable[..., Any], m0: Mapping[str, Any]) -> float:
    """The defaults' objective (inf when their run failed); ParameterError when the
    objective does not give a finite number on it."""
    if m0.get("status") != "complete":
        return math.inf
    try:
        value = objective_value(score, m0, m0)
    except ObjectiveError as exc:
        raise ObjectiveError(
            f"objective(m, m0) {exc} on the defaults' run (m = m0); it must return a finite "
            "number, lower is better"
        ) from None
    if not math.isfinite(value):
        raise ObjectiveError(
            f"objective(m, m0) returned {value} on the defaults' run (m = m0); it must return "
            "a finite number, lower is better"
        )
    return value


def scenario_fields() -> tuple[str, ...]:
    """The names of the Scenario's fields (not gains)."""
    from ptc_ndof.scenario import Scenario

    return tuple(f.name for f in dataclasses.fields(Scenario))
