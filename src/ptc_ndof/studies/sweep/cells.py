"""Cells of a :class:`~ptc_ndof.studies.sweep.table.SweepTable`: comparison, JSON, CSV,
Parquet."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = [
    "csv_cell",
    "finite_or_nan",
    "hashable",
    "json_cell",
    "parquet_cell",
    "parse_cell",
    "plain",
    "same",
]


def same(a: Any, b: Any) -> bool:
    """Cell equality for :meth:`SweepTable.where`: numbers by value, sequences by content."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return hashable(a) == hashable(b)


def hashable(value: Any) -> Any:
    """A hashable stand-in for a cell (lists, arrays and dicts become tuples) to group on."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(hashable(v) for v in value)
    if isinstance(value, dict):
        return tuple(sorted((k, hashable(v)) for k, v in value.items()))
    return value


def finite_or_nan(value: Any) -> float:
    """The cell as a float, NaN when it is missing, not a number or not finite."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        return math.nan
    return x if math.isfinite(x) else math.nan


def plain(value: Any) -> Any:
    """numpy scalars/arrays → Python numbers/lists (CSV, JSON and pickles stay simple)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def json_cell(value: Any) -> Any:
    """A JSON-able cell: NaN/inf → None, sequences → lists, other objects → repr."""
    value = plain(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [json_cell(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    return repr(value)


def csv_cell(value: Any) -> str:
    """The CSV text of a cell (read back by :func:`parse_cell`)."""
    value = plain(value)
    if value is None:
        return ""
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    if isinstance(value, (bool, int, float, str)):
        return str(value)  # str(float) is the shortest repr that round-trips
    return repr(value)


def parse_cell(text: str) -> Any:
    """Read back a CSV cell written by :func:`csv_cell` (bool, JSON, int, float or text)."""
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


def parquet_cell(value: Any) -> Any:
    """A Parquet-typable cell: sequences → JSON text, ints → floats (columns mix NaN)."""
    value = plain(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)  # metric columns mix ints with NaN
    return value
