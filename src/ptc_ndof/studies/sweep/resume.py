"""Resuming a sweep: which earlier rows of its table and journal are kept, which are rerun,
and when a resume is refused.

A resumed sweep keeps every earlier row, or refuses to start: the grid keys of the earlier
rows must be this sweep's, and every earlier row must be a run of this sweep (its grid values
and seed in the new grid; a larger grid is fine, the new runs are added). Otherwise the message
names what differs, and nothing runs. A *malformed* row (a line cut by a crash, a status that
is not "complete", "diverged" or "error", a run or seed that is not an integer ≥ 0, a metric
that is not a number) is never carried into the table: its run is rerun, and counted in
``meta["malformed"]``. A row whose run was interrupted (status "interrupted") is rerun too.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ptc_ndof.errors import ParameterError
from ptc_ndof.simulation.metrics import METRICS
from ptc_ndof.studies.sweep.grid import Task
from ptc_ndof.studies.sweep.journal import previous_tables, row_key, task_key

__all__ = ["STATUSES", "earlier_rows", "malformed"]

STATUSES = ("complete", "diverged", "error")
"""The statuses a kept row may have."""
_NUMBERS = (*METRICS, "t_end", "wall_time")
_SHOWN = 3  # rows named in a refusal


def _integer(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _number(value: Any) -> bool:
    return value is None or (isinstance(value, (int, float)) and not isinstance(value, bool))


def malformed(row: dict[str, Any]) -> bool:
    """True when ``row`` cannot be a row that :func:`~ptc_ndof.studies.sweep.run_task` wrote
    (module docstring); an "interrupted" row is not malformed, only rerun."""
    if not (_integer(row.get("run")) and _integer(row.get("seed"))):
        return True
    if row.get("status") not in (*STATUSES, "interrupted"):
        return True
    return not all(_number(row.get(name)) for name in _NUMBERS if name in row)


def _grid_keys(header: list[str]) -> tuple[str, ...] | None:
    """The grid keys of a table's header (the columns between run and seed), None if it
    has no run and seed columns (not a sweep table)."""
    if "run" not in header or "seed" not in header:
        return None
    lo, hi = header.index("run") + 1, header.index("seed")
    return tuple(header[lo:hi])


def _label(row: dict[str, Any], params: Sequence[str]) -> str:
    values = ", ".join(f"{p}={row.get(p)!r}" for p in params)
    return f"{values}, seed {row.get('seed')!r}" if values else f"seed {row.get('seed')!r}"


def _refuse(path: Path, why: str) -> ParameterError:
    return ParameterError(
        f"cannot resume from {str(path)!r}: {why}; resume with the grid and seeds of that "
        f"sweep (more values are fine), or write to another out (or delete {path.name} and "
        "its .partial.csv to start over)"
    )


def earlier_rows(
    out: str | Path, tasks: list[Task], params: Sequence[str]
) -> tuple[list[dict[str, Any]], int]:
    """(kept rows renumbered to this sweep's runs, count of malformed rows to rerun).

    Raises:
        ParameterError: an earlier file is not a sweep table, sweeps other grid keys, or holds
            rows that are not runs of this sweep (module docstring); nothing has run.
    """
    index = {task_key(task, params): task.index for task in tasks}
    kept: dict[int, dict[str, Any]] = {}
    bad = 0
    for path, header, rows, cut in previous_tables(out):
        if not header and not rows:
            continue  # an empty journal: a sweep stopped before its first row
        keys = _grid_keys(header)
        if keys is None:
            raise _refuse(path, "it is not a sweep table (no run and seed columns)")
        if set(keys) != set(params):
            raise _refuse(
                path,
                f"its rows sweep {', '.join(keys) or 'no grid key'}, this sweep "
                f"{', '.join(params) or 'no grid key'}",
            )
        bad += cut
        outside = []
        for row in rows:
            if malformed(row):
                bad += 1
                continue
            run = index.get(row_key(row, params))
            if run is None:
                outside.append(row)
            elif row["status"] != "interrupted":
                kept[run] = {**row, "run": run}
        if outside:
            names = "; ".join(_label(r, params) for r in outside[:_SHOWN])
            more = f" and {len(outside) - _SHOWN} more" if len(outside) > _SHOWN else ""
            raise _refuse(
                path,
                f"{len(outside)} of its finished rows are not runs of this sweep ({names}{more})"
                " and resuming would drop them",
            )
    return list(kept.values()), bad
