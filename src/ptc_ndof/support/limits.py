"""Resource limits: refuse, in one line, work that would exhaust memory or hang the parser.

Every limit has a default and an environment variable that raises (or lowers) it; the variables
are read at each check, so a test or a CLI option (``--max-memory``) can change them for the
current process and for the worker processes it starts:

- ``PTC_NDOF_MAX_MEMORY`` (default 4 GiB): the arrays one run, view or figure allocates up front;
- ``PTC_NDOF_MAX_URDF_MB`` (default 50, MB): the size of a URDF file (parsing is superlinear:
  200 MB took 5 minutes);
- ``PTC_NDOF_MAX_DEPTH`` (default 1000 links): the kinematic depth of a URDF tree (Pinocchio's
  recursive algorithms overflow the C stack near 4000).

Sizes are written ``4G``, ``500M``, ``64k`` or a plain number of bytes.
"""

from __future__ import annotations

import math
import os

from ptc_ndof.errors import ParameterError, ResourceLimitError

__all__ = [
    "DEPTH_ENV",
    "MEMORY_ENV",
    "URDF_SIZE_ENV",
    "format_bytes",
    "max_depth",
    "max_memory",
    "max_urdf_bytes",
    "parse_size",
    "require_memory",
]

MEMORY_ENV = "PTC_NDOF_MAX_MEMORY"
URDF_SIZE_ENV = "PTC_NDOF_MAX_URDF_MB"
DEPTH_ENV = "PTC_NDOF_MAX_DEPTH"
DEFAULT_MEMORY = 4 * 2**30
DEFAULT_URDF_MB = 50.0
DEFAULT_DEPTH = 1000

_UNITS = {"": 1, "b": 1, "k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}


def parse_size(text: str | float, name: str = MEMORY_ENV) -> float:
    """'4G' → 4 GiB in bytes, '500M', '64k', '1e9' (bytes); ParameterError if unreadable."""
    raw = str(text).strip().lower().removesuffix("ib").removesuffix("b")
    unit = raw[-1:] if raw[-1:] in _UNITS else ""
    try:
        value = float(raw[: len(raw) - len(unit)]) * _UNITS[unit]
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(
            f"{name} must be a size > 0 such as 8G, 500M or 1e9 (bytes), got {text!r}"
        )
    return value


def max_memory() -> float:
    """Bytes one run, view or figure may allocate up front (``PTC_NDOF_MAX_MEMORY``)."""
    text = os.environ.get(MEMORY_ENV, "").strip()
    return parse_size(text) if text else float(DEFAULT_MEMORY)


def max_urdf_bytes() -> float:
    """Largest URDF file accepted, bytes (``PTC_NDOF_MAX_URDF_MB``, in MB)."""
    text = os.environ.get(URDF_SIZE_ENV, "").strip()
    if not text:
        return DEFAULT_URDF_MB * 1e6
    return parse_size(text, URDF_SIZE_ENV) * 1e6


def max_depth() -> int:
    """Deepest kinematic tree accepted, in links from the root (``PTC_NDOF_MAX_DEPTH``)."""
    text = os.environ.get(DEPTH_ENV, "").strip()
    if not text:
        return DEFAULT_DEPTH
    value = parse_size(text, DEPTH_ENV)
    return int(value)


def format_bytes(nbytes: float) -> str:
    """7.3 TiB, 512 MiB, 12 KiB, 100 B (binary units, 2 significant digits)."""
    if not math.isfinite(nbytes):
        return "an unbounded amount"
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if nbytes >= size:
            return (
                f"{nbytes / size:.2g} {unit}"
                if nbytes / size < 10
                else f"{nbytes / size:.0f} {unit}"
            )
    return f"{nbytes:.0f} B"


def require_memory(nbytes: float, what: str, fix: str) -> None:
    """Raise ResourceLimitError when ``nbytes`` exceeds :func:`max_memory`.

    Args:
        nbytes: The estimate (may be inf when a count overflows).
        what: What needs it, completing "this ... would need N of <what>", e.g. "run ... logs".
        fix: How to need less, e.g. "shorten it or log every k-th step (--log-every)".

    Raises:
        ResourceLimitError: "this run would need 7.3 TiB of logs; shorten it or log every
            k-th step (the limit is 4 GiB: raise it with PTC_NDOF_MAX_MEMORY=...)".
    """
    limit = max_memory()
    if not nbytes <= limit:  # nan and inf refuse too
        raise ResourceLimitError(
            f"this {what.replace('{size}', format_bytes(nbytes))}; {fix} (the limit is "
            f"{format_bytes(limit)}: raise it with {MEMORY_ENV}=16G or --max-memory 16G)"
        )
