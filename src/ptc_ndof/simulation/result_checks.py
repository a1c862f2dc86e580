"""Checks of a saved Result file before and after
:meth:`ptc_ndof.simulation.result.Result.load` reads it.

Before reading (:func:`check_archive`): the zip's declared sizes and every ``.npy`` header's
shape × item size must stay under :func:`ptc_ndof.support.limits.max_memory` (a 4 MB zip bomb would
otherwise inflate to 8 GB). After reading (:func:`check_contents`): the arrays must be real
numbers of consistent shapes (one row per time step) and the metadata a JSON object, so a
foreign or tampered file fails here with :class:`~ptc_ndof.errors.ResultFileError` instead of
an ``AttributeError`` later.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ptc_ndof.errors import ResultFileError
from ptc_ndof.support.limits import MEMORY_ENV, format_bytes, max_memory

__all__ = ["check_archive", "check_contents", "upgrade"]

_PER_JOINT = ("q", "v", "tau", "tau_applied", "q_ref", "v_ref", "e1", "s", "l_hat", "bellman")
_PER_STEP = ("t", "J_hat", "step_time")


def _npy_bytes(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> int:
    """Bytes the array of one ``.npy`` member declares in its header (shape × item size)."""
    with archive.open(info) as fp:
        version = np.lib.format.read_magic(fp)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(fp)
        else:
            shape, _, dtype = np.lib.format.read_array_header_2_0(fp)
    return int(np.prod(shape, dtype=object)) * dtype.itemsize


def check_archive(path: Path) -> None:
    """Refuse a file whose declared (uncompressed) contents exceed the memory limit.

    Raises:
        ResultFileError: too large, or not a readable zip.
    """
    limit = max_memory()
    try:
        with zipfile.ZipFile(path) as archive:
            members = archive.infolist()
            declared = sum(info.file_size for info in members)
            if declared <= limit:
                declared = max(
                    declared,
                    sum(
                        _npy_bytes(archive, info)
                        for info in members
                        if info.filename.endswith(".npy")
                    ),
                )
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise ResultFileError(
            f"cannot read {str(path)!r} ({type(exc).__name__}: {exc}); the file is truncated "
            "or not an npz written by Result.save()"
        ) from exc
    if declared > limit:
        raise ResultFileError(
            f"{str(path)!r} declares {format_bytes(declared)} of arrays once unpacked, over the "
            f"limit of {format_bytes(limit)} (a compressed file this small that unpacks this "
            f"large is a zip bomb or not a Result); raise {MEMORY_ENV} if you trust it"
        )


def _fail(path: Path, what: str) -> ResultFileError:
    return ResultFileError(f"{str(path)!r} is not a valid ptc_ndof result: {what}")


def check_contents(
    path: Path, arrays: dict[str, np.ndarray], meta: Any, *, configuration_q: bool = False
) -> None:
    """Check dtypes, shapes (T rows everywhere, n joints) and that ``meta`` is a dict.

    ``configuration_q``: the file is of format 1, whose ``q`` is the (T, nq) configuration
    (and which has no ``tau_applied``); else ``q`` is (T, n) and ``q_config``, if stored,
    (T, nq ≥ n).

    Raises:
        ResultFileError: naming the first inconsistent array.
    """
    if not isinstance(meta, dict):
        raise _fail(path, f"its metadata is a {type(meta).__name__}, not a JSON object")
    for name, arr in arrays.items():
        if arr.dtype.kind not in "fiu":
            raise _fail(path, f"array {name!r} holds {arr.dtype} values, not numbers")
    t = arrays["t"]
    if t.ndim != 1:
        raise _fail(path, f"'t' has shape {t.shape}, expected (T,)")
    steps = t.shape[0]
    tau = arrays["tau"]
    if tau.ndim != 2 or tau.shape[0] != steps:
        raise _fail(path, f"'tau' has shape {tau.shape}, expected ({steps}, n) like 't'")
    n = tau.shape[1]
    config = "q" if configuration_q else "q_config"
    q = arrays.get(config)
    if q is not None and (q.ndim != 2 or q.shape[0] != steps or q.shape[1] < n):
        raise _fail(path, f"{config!r} has shape {q.shape}, expected ({steps}, nq ≥ {n})")
    for name in _PER_JOINT:
        if name in ("q", "tau_applied") and configuration_q:
            continue
        if arrays[name].shape != (steps, n):
            raise _fail(
                path,
                f"{name!r} has shape {arrays[name].shape}, expected ({steps}, {n})"
                " (one row per time step, one column per joint)",
            )
    for name in _PER_STEP:
        if arrays[name].shape != (steps,):
            raise _fail(path, f"{name!r} has shape {arrays[name].shape}, expected ({steps},)")


def upgrade(
    arrays: dict[str, np.ndarray], meta: dict[str, Any]
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The arrays and metadata of a format-1 file in today's layout: its ``q`` (the
    configuration) becomes ``q_config``, ``q`` the joint angle (itself where nq == n, else
    q_ref ⊖ e1, the angle the controller measured), and ``tau_applied`` the commanded torque
    (the file did not log it: ``meta["tau_applied_logged"] = False``)."""
    out = dict(arrays)
    config = out["q"]
    out["q_config"] = config
    out["q"] = config if config.shape == out["v"].shape else out["q_ref"] - out["e1"]
    out["tau_applied"] = out["tau"]
    return out, {**meta, "tau_applied_logged": False}
