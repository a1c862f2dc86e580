"""The tuner's loop of batches: ask the optimiser, replay journaled trials or run the others,
journal each result as it comes back, tell the optimiser in trial order; stop on Ctrl-C with
what was told so far.

Replay (``resume``): the sampler is seeded, so asking the same batches with the same history
suggests the same values; a journaled trial whose values differ means the journal is not this
tune's, and is refused.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ptc_ndof.errors import ObjectiveError, ParameterError
from ptc_ndof.studies.tune import checks
from ptc_ndof.studies.tune.objective import evaluate, evaluate_batch
from ptc_ndof.support.validation import short

if TYPE_CHECKING:
    from ptc_ndof.simulation.loop import DivergenceGuard
    from ptc_ndof.studies.tune.journal import TuneJournal
    from ptc_ndof.studies.tune.space import Range

__all__ = ["TrialLoop", "tell"]


class TrialLoop:
    """The state of one tune's trials (``rows``, the defaults' ``m0``)."""

    def __init__(
        self,
        setup: Any,
        study: Any,
        ranges: dict[str, Range],
        constant: dict[str, Any],
        guard: DivergenceGuard,
        t_start: float,
        progress: Callable[[int, int, float], None] | None,
    ) -> None:
        self.setup, self.study, self.ranges, self.constant = setup, study, ranges, constant
        self.guard, self.t_start, self.progress = guard, t_start, progress
        self.rows: list[dict[str, Any]] = []
        self.m0: dict[str, Any] = {}
        self.default_objective = math.inf
        self.interrupted = False
        self.resumed = 0

    def run(self, run: Any, journal: TuneJournal | None, optuna: Any) -> None:
        """The defaults' run (or the journal's), the objective's check, then every batch;
        a Ctrl-C after the defaults ends the loop with ``interrupted`` set."""
        self._defaults(run, journal)
        try:
            while len(self.rows) < self.setup.trials:
                self._batch(run, journal, optuna)
        except KeyboardInterrupt:
            self.interrupted = True

    def _defaults(self, run: Any, journal: TuneJournal | None) -> None:
        m0 = journal.defaults if journal is not None else None
        if m0 is None:
            m0 = run(evaluate, [(self.setup.scenario, self.guard, self.t_start)])[0]
            if m0.get("status") == "interrupted":
                raise KeyboardInterrupt
            if journal is not None:
                journal.write_defaults(m0)
        self.m0 = m0
        self.default_objective = checks.check_objective(self.setup.score, m0)

    def _batch(self, run: Any, journal: TuneJournal | None, optuna: Any) -> None:
        size = min(self.setup.batch, self.setup.trials - len(self.rows))
        asked = [self.study.ask() for _ in range(size)]
        values = [
            {
                name: t.suggest_float(name, r.low, r.high, log=r.log)
                for name, r in self.ranges.items()
            }
            for t in asked
        ]
        found: dict[int, dict[str, Any]] = {}
        for i, (trial, v) in enumerate(zip(asked, values, strict=True)):
            record = None if journal is None else journal.trials.get(trial.number)
            if record is not None:
                _same(journal, trial.number, record["values"], v)
                found[i] = record["metrics"]
        self.resumed += len(found)
        todo = [i for i in range(size) if i not in found]
        if todo:
            stop = False
            for i, m in zip(todo, self._evaluate(run, todo, values), strict=False):
                if m.get("status") == "interrupted":  # Ctrl-C reached a simulation
                    stop = True
                    continue
                found[i] = m
                if journal is not None:
                    journal.write_trial(asked[i].number, values[i], m)
            if stop or len(found) < size:
                raise KeyboardInterrupt
        for i, trial in enumerate(asked):
            self.rows.append(
                tell(
                    self.study,
                    trial,
                    values[i],
                    found[i],
                    self.m0,
                    self.setup.score,
                    optuna,
                    self.rows,
                )
            )
        if self.progress is not None:
            self.progress(len(self.rows), self.setup.trials, self.rows[-1]["best"])

    def _evaluate(
        self, run: Any, todo: list[int], values: list[dict[str, float]]
    ) -> list[dict[str, Any]]:
        """The rows of trials ``todo``, in order: their gains as variants of the scenario,
        in contiguous lockstep batches (:func:`~ptc_ndof.studies.tune.objective.
        evaluate_batch`), one per worker (the whole lot in one on the serial backend)."""
        to_params = getattr(self.ranges, "params", None)  # searched quantities → gains
        variants = [
            {
                "controller_params": {
                    **self.constant,
                    **(to_params(values[i]) if to_params is not None else values[i]),
                }
            }
            for i in todo
        ]
        parts = 1 if self.setup.backend == "serial" else min(self.setup.workers, len(variants))
        bounds = [round(j * len(variants) / parts) for j in range(parts + 1)]
        chunks = [variants[lo:hi] for lo, hi in itertools.pairwise(bounds) if hi > lo]
        jobs = [(self.setup.scenario, chunk, self.guard, self.t_start) for chunk in chunks]
        rows: list[dict[str, Any]] = []
        for chunk, done in zip(chunks, run(evaluate_batch, jobs), strict=False):
            if isinstance(done, dict) and len(chunk) > 1:  # its worker died: trial by trial,
                alone = [(self.setup.scenario, [v], self.guard, self.t_start) for v in chunk]
                done = [_first(r) for r in run(evaluate_batch, alone)]  # so one is to blame
            rows.extend([done] * len(chunk) if isinstance(done, dict) else done)
        return rows


def _first(rows: Any) -> dict[str, Any]:
    """The row of a one-trial job (a list of one row, or the runner's failure row)."""
    return rows if isinstance(rows, dict) else rows[0]


def _same(journal: Any, number: int, earlier: dict[str, Any], now: dict[str, float]) -> None:
    if earlier != now:
        raise ParameterError(
            f"cannot resume from {str(journal.path)!r}: its trial {number} was "
            f"{short(earlier)}, this tune asks "
            f"{short(now)}; the journal is another tune's (or another "
            "version's): run without resume to start over"
        )


def tell(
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
            value = checks.objective_value(score, m, m0)
        except ObjectiveError as exc:  # a user objective that fails prunes the trial
            m = {**m, "status": "error", "error": f"objective: {exc}"}
    if math.isfinite(value):
        study.tell(trial, value)
    else:
        t_end = m.get("t_end", math.nan)
        t_end = t_end if isinstance(t_end, float) else math.nan
        trial.report(1e12, step=int(t_end * 1e3) if math.isfinite(t_end) else 0)
        study.tell(trial, state=optuna.trial.TrialState.PRUNED)
        m = {**m, "status": m["status"] if m["status"] != "complete" else "pruned"}
    best = min(
        [r["objective"] for r in rows if math.isfinite(r["objective"])] + [value],
        key=lambda x: x if math.isfinite(x) else math.inf,
    )
    return {"trial": trial.number, **values, "objective": value, "best": best, **m}
