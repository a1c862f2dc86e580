"""The tidy result of a sweep: :class:`SweepTable` (one row per run), CSV/Parquet/pandas I/O
and statistics over seeds (:meth:`SweepTable.aggregate`)."""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ptc_ndof.errors import MissingDependencyError, ParameterError, UnknownNameError
from ptc_ndof.studies.sweep.cells import (
    csv_cell,
    finite_or_nan,
    hashable,
    json_cell,
    parquet_cell,
    parse_cell,
    same,
)
from ptc_ndof.support.atomic import atomic_write

__all__ = ["TIMINGS", "SweepTable"]

TIMINGS = ("wall_time", "us_per_step")  # columns that differ between identical runs
STATS = ("n", "failed", "mean", "std", "min", "max")  # the columns aggregate adds


@dataclass
class SweepTable:
    """Tidy results of a sweep: one row (a dict) per run, in grid order.

    Columns: ``run`` (index), one per grid key (the value of that run), ``seed``, ``status``
    ("complete", "diverged", "error" or "interrupted"), ``error`` (message or None), every
    metric of :func:`ptc_ndof.simulation.metrics.summary`, ``t_end`` (s, simulated time reached) and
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
        return f"SweepTable({len(self.rows)} runs, {len(self.failed)} failed, params={self.params})"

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
        rows = [row for row in self.rows if all(same(row.get(k), v) for k, v in values.items())]
        return SweepTable(rows, self.params, dict(self.meta))

    def aggregate(
        self, metric: str, by: Sequence[str] | None = None, *, frame: bool | None = None
    ) -> Any:
        """Statistics of ``metric`` over the rows sharing the values of ``by``.

        Args:
            metric: Column to summarise (e.g. "ss_rms").
            by: Columns to group on (default: every grid key, i.e. statistics over seeds).
            frame: Return a ``pandas.DataFrame`` (True; needs pandas) or a list of dicts
                (False). Default: a DataFrame when pandas is installed, else the list.

        Returns:
            One row (dict or DataFrame row) per group, in first-seen order: the ``by``
            values, ``n`` (runs with a finite value), ``failed`` (runs whose status is not
            "complete"), ``mean``, ``std`` (sample standard deviation, 0 for one run),
            ``min`` and ``max`` (NaN when n = 0).

        Raises:
            MissingDependencyError: ``frame=True`` without pandas.
        """
        by = tuple(self.params if by is None else by)
        records = self._aggregate(metric, by)
        pd = _pandas(required=frame is True) if frame is not False else None
        if pd is None:
            return records
        return pd.DataFrame(records, columns=[*by, *STATS])

    def _aggregate(self, metric: str, by: tuple[str, ...]) -> list[dict[str, Any]]:
        """The rows of :meth:`aggregate` as dicts."""
        for name in (metric, *by):
            self.column(name)  # unknown name → error listing the columns
        groups: dict[tuple[Any, ...], list[float]] = {}
        labels: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        failed: dict[tuple[Any, ...], int] = {}
        for row in self.rows:
            values = tuple(row.get(k) for k in by)
            key = tuple(hashable(v) for v in values)
            labels.setdefault(key, values)
            groups.setdefault(key, []).append(finite_or_nan(row.get(metric)))
            failed[key] = failed.get(key, 0) + (row.get("status") != "complete")
        out = []
        for key, samples in groups.items():
            arr = np.asarray(samples, dtype=float)
            good = arr[np.isfinite(arr)]
            stats: dict[str, float] = {"n": int(good.size), "failed": failed[key]}
            if good.size:
                stats.update(
                    mean=float(good.mean()),
                    std=float(good.std(ddof=1)) if good.size > 1 else 0.0,
                    min=float(good.min()),
                    max=float(good.max()),
                )
            else:
                stats.update(mean=math.nan, std=math.nan, min=math.nan, max=math.nan)
            out.append({**dict(zip(by, labels[key], strict=True)), **stats})
        return out

    def to_records(self) -> list[dict[str, Any]]:
        """JSON-able rows: NaN and inf become None, tuples become lists."""
        return [{k: json_cell(v) for k, v in row.items()} for row in self.rows]

    def to_csv(self, path: str | Path) -> Path:
        """Write the rows as CSV (floats at full precision, lists as JSON); returns the path.

        :meth:`read_csv` reads it back to an equal table. The write is atomic
        (:mod:`ptc_ndof.atomic`): a failure leaves the previous file intact.
        """
        columns = self.columns

        def write(tmp: Path) -> None:
            with tmp.open("w", newline="", encoding="utf-8") as fh:
                writer = csv.writer(fh)
                writer.writerow(columns)
                for row in self.rows:
                    writer.writerow([csv_cell(row.get(c)) for c in columns])

        return atomic_write(path, write, kind="table")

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
                rows = [dict(zip(header, map(parse_cell, line), strict=True)) for line in reader]
            except ValueError:
                raise ParameterError(
                    f"{str(path)!r}: line {reader.line_num} does not have the "
                    f"{len(header)} columns of the header"
                ) from None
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
        columns = self.columns
        data = {c: [parquet_cell(row.get(c)) for row in self.rows] for c in columns}
        return atomic_write(path, lambda tmp: pq.write_table(pa.table(data), tmp), kind="table")

    def save(self, path: str | Path) -> Path:
        """Write CSV, or Parquet when ``path`` ends in ``.parquet``; returns the path."""
        if Path(path).suffix == ".parquet":
            return self.to_parquet(path)
        return self.to_csv(path)

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame`` (needs pandas)."""
        pd = _pandas(required=True, what="to_pandas")
        return pd.DataFrame(self.rows, columns=self.columns)


def _pandas(*, required: bool, what: str = "aggregate(frame=True)") -> Any:
    """The pandas module; None when it is missing and not ``required``."""
    try:
        import pandas as pd
    except ImportError as exc:
        if not required:
            return None
        raise MissingDependencyError(
            f'{what} needs pandas: pip install pandas (or pip install "ptc-ndof[pandas]"; '
            "the rows are plain dicts in .rows)"
        ) from exc
    return pd
