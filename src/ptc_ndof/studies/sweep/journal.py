"""The rows of a sweep on disk as runs finish: an append-only CSV journal, and resuming from it.

A sweep with ``out="sweep.csv"`` appends every finished row to ``sweep.partial.csv`` (flushed
and fsync'd row by row), so a Ctrl-C, a killed process or a power cut keeps every finished
run. When all runs are done the whole table is written atomically to ``out`` (CSV, or Parquet
for ``.parquet``) and the journal is removed. ``resume=True`` reads the rows already in ``out``
and in the journal and runs only the missing (grid values, seed) combinations.
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any, TextIO

import numpy as np

from ptc_ndof.errors import MissingDependencyError, OutputError, ParameterError
from ptc_ndof.studies.sweep.cells import csv_cell, parse_cell, plain
from ptc_ndof.studies.sweep.grid import Task
from ptc_ndof.support.atomic import atomic_write, check_writable

__all__ = [
    "RowJournal",
    "check_table_path",
    "journal_path",
    "previous_rows",
    "previous_tables",
    "read_csv_rows",
    "read_csv_table",
    "row_key",
    "task_key",
]


def journal_path(out: str | Path) -> Path:
    """The journal of a sweep writing ``out``: ``sweep.csv`` → ``sweep.partial.csv``."""
    out = Path(out)
    return out.with_name(f"{out.stem}.partial.csv")


def check_table_path(out: str | Path) -> Path:
    """Before any run: ``out`` (and its journal) can be written, and Parquet has pyarrow.

    Raises:
        OutputError: ``out`` is a folder or not writable.
        MissingDependencyError: ``out`` ends in ``.parquet`` and pyarrow is not installed.
    """
    out = check_writable(out, "sweep table")
    if out.suffix == ".parquet":
        try:
            import pyarrow.parquet  # noqa: F401
        except ImportError as exc:
            raise MissingDependencyError(
                f"writing the Parquet table {str(out)!r} needs pyarrow: pip install pyarrow "
                "(or give a .csv file)"
            ) from exc
    return out


def _norm(value: Any) -> Any:
    """A hashable, type-stable stand-in of a grid value as it reads back from CSV/Parquet."""
    value = plain(value)
    if isinstance(value, (list, tuple)):
        return tuple(_norm(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((str(k), _norm(v)) for k, v in value.items()))
    if isinstance(value, float) and not np.isfinite(value):
        return None if np.isnan(value) else value
    return value


def row_key(row: dict[str, Any], params: Sequence[str]) -> tuple[Any, ...]:
    """What identifies a run in a table: its grid values and its seed."""
    return (*(_norm(row.get(p)) for p in params), _norm(row.get("seed")))


def task_key(task: Task, params: Sequence[str]) -> tuple[Any, ...]:
    """The :func:`row_key` the row of ``task`` will have."""
    return (*(_norm(task.values.get(p)) for p in params), _norm(task.seed))


def read_csv_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of a CSV table or journal; a truncated last line (a crash mid-write) is dropped."""
    return read_csv_table(path)[1]


def read_csv_table(path: Path) -> tuple[list[str], list[dict[str, Any]], int]:
    """(header, rows, cut) of a CSV table or journal: ``cut`` counts the lines that do not
    have the header's columns (a crash mid-write), which are left out of ``rows``."""
    with path.open(newline="", encoding="utf-8") as fh:
        lines = list(csv.reader(fh))
    if not lines:
        return [], [], 0
    header, body = lines[0], lines[1:]
    rows = [
        dict(zip(header, map(parse_cell, line), strict=True))
        for line in body
        if len(line) == len(header)
    ]
    return header, rows, sum(len(line) != len(header) for line in body if line)


def previous_tables(out: str | Path) -> list[tuple[Path, list[str], list[dict[str, Any]], int]]:
    """(path, header, rows, cut) of ``out`` itself, then of its journal, for those that exist.

    Raises:
        ParameterError: a file that cannot be read (naming it, and how to start over).
    """
    out = Path(out)
    found = []
    for path in (out, journal_path(out)):
        try:
            if not path.is_file():
                continue
            if path.suffix == ".parquet":
                rows = _read_parquet_rows(path)
                found.append((path, list(rows[0]) if rows else [], rows, 0))
            else:
                found.append((path, *read_csv_table(path)))
        except (OSError, UnicodeDecodeError, ValueError, csv.Error) as exc:
            raise ParameterError(
                f"cannot resume from {str(path)!r}: {type(exc).__name__}: {exc}"[:300]
                + "; delete it (and its .partial.csv) or run without resume"
            ) from exc
    return found


def _read_parquet_rows(path: Path) -> list[dict[str, Any]]:
    try:
        import pyarrow.parquet as pq
    except ImportError as exc:
        raise MissingDependencyError(
            "resuming from a Parquet table needs pyarrow: pip install pyarrow"
        ) from exc
    rows = pq.read_table(path).to_pylist()
    for row in rows:  # Parquet stores sequences as JSON text and every number as a float
        for k, v in row.items():
            if isinstance(v, str) and v[:1] in "[{":
                with contextlib.suppress(ValueError):
                    row[k] = json.loads(v)
        for k in ("run", "seed"):
            if isinstance(row.get(k), float) and float(row[k]).is_integer():
                row[k] = int(row[k])
    return rows


def previous_rows(out: str | Path) -> list[dict[str, Any]]:
    """Rows already computed for ``out``: those of ``out`` itself, then of its journal."""
    out = Path(out)
    rows: list[dict[str, Any]] = []
    try:
        if out.is_file():
            rows += _read_parquet_rows(out) if out.suffix == ".parquet" else read_csv_rows(out)
        journal = journal_path(out)
        if journal.is_file():
            rows += read_csv_rows(journal)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ParameterError(
            f"cannot resume from {str(out)!r}: {type(exc).__name__}: {exc}; "
            "delete it (and its .partial.csv) or run without resume"
        ) from exc
    return rows


class RowJournal:
    """Append-only CSV of finished rows (the header is the first row's columns).

    Use as a context manager; :meth:`append` writes one row and fsyncs it, so the file holds
    every finished row whatever stops the process. :meth:`finish` writes the final table
    atomically and removes the journal.
    """

    def __init__(self, out: str | Path, rows: Iterable[dict[str, Any]] = ()) -> None:
        self.out = Path(out)
        self.path = journal_path(out)
        self._columns: list[str] | None = None
        self._fh: TextIO | None = None
        self._writer: Any = None
        self._seed_rows = list(rows)

    def __enter__(self) -> RowJournal:
        self._open()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def _open(self) -> None:
        """Start the journal with the rows kept from before, replacing an old one atomically
        (no moment without them on disk), then open it for appending."""
        if self._seed_rows:
            self._columns = list(self._seed_rows[0])

        def write(tmp: Path) -> None:
            with tmp.open("w", newline="", encoding="utf-8") as fh:
                writer = csv.writer(fh)
                if self._columns is not None:
                    writer.writerow(self._columns)
                for row in self._seed_rows:
                    writer.writerow([csv_cell(row.get(c)) for c in self._columns or ()])

        atomic_write(self.path, write, kind="sweep journal")
        try:
            self._fh = self.path.open("a", newline="", encoding="utf-8")
        except OSError as exc:
            raise OutputError(
                f"cannot write the sweep journal {str(self.path)!r}: {exc.strerror or exc}"
            ) from exc
        self._writer = csv.writer(self._fh)

    def append(self, row: dict[str, Any]) -> None:
        """Write one finished row and force it to disk."""
        assert self._fh is not None, "RowJournal used outside its with-block"
        try:
            if self._columns is None:
                self._columns = list(row)
                self._writer.writerow(self._columns)
            self._writer.writerow([csv_cell(row.get(c)) for c in self._columns])
            self._fh.flush()
            os.fsync(self._fh.fileno())
        except OSError as exc:
            raise OutputError(
                f"cannot write the sweep journal {str(self.path)!r}: "
                f"{exc.strerror or exc}; the rows written so far are kept"
            ) from exc

    def close(self) -> None:
        """Close the file (the journal stays on disk)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def finish(self, table: Any) -> Path:
        """Write ``table`` atomically to ``out``, then remove the journal; returns ``out``."""
        self.close()
        path = table.save(self.out)
        with contextlib.suppress(OSError):
            self.path.unlink()
        return Path(path)
