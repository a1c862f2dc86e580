"""The tune's output folder, written all or nothing, and checked before the first trial.

The files (``trials.csv``, ``convergence.png``, ``tune.json``) are written into a temporary
folder beside ``out``, then that folder takes the place of ``out`` by renames: a reader (or a
crash) sees the previous folder, or the new one complete, never a mix of two tunes or a
folder missing its last file. So that no one's files are swept away with it, ``out`` must be
missing, empty, or a folder holding only a tune's files.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ptc_ndof.errors import OutputError
from ptc_ndof.support.atomic import check_writable

__all__ = ["FILES", "check_out", "write_folder"]

FILES = ("trials.csv", "convergence.png", "tune.json")
"""What a tune's folder holds."""


def check_out(out: str | Path) -> Path:
    """Before the first trial: ``out`` can be written and holds nothing but a tune's files.

    Raises:
        OutputError: ``out`` is a file, a folder that cannot be written, or a folder with
            other files in it.
    """
    out = check_writable(out, "tune --out folder", folder=True)
    if out.is_dir():
        others = sorted(p.name for p in out.iterdir() if p.name not in FILES)
        if others:
            shown = ", ".join(others[:3]) + (
                f" and {len(others) - 3} more" if len(others) > 3 else ""
            )
            raise OutputError(
                f"the tune --out folder {str(out)!r} holds other files ({shown}); the tune "
                "replaces the whole folder: give a new folder, an empty one or an earlier "
                "tune's"
            )
    return out


def write_folder(out: str | Path, writers: dict[str, Callable[[Path], Any]]) -> list[Path]:
    """Write ``writers`` ({file name: writer(path)}) into ``out`` all or nothing (module
    docstring); returns the paths in ``out``.

    Raises:
        OutputError: a file cannot be written; ``out`` is as it was.
    """
    out = check_out(out).absolute()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.tmp-"))
    except OSError as exc:
        raise _error(out, exc) from exc
    try:
        for name, writer in writers.items():
            writer(tmp / name)
        os.chmod(tmp, 0o777 & ~_umask())
        _replace(tmp, out)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise _error(out, exc) from exc
        raise
    return [out / name for name in writers]


def _replace(tmp: Path, out: Path) -> None:
    """``tmp`` becomes ``out``; the previous ``out`` is removed only once it has."""
    if not out.exists():
        os.rename(tmp, out)
        return
    old = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.old-"))
    os.rename(out, old / out.name)
    try:
        os.rename(tmp, out)
    except BaseException:
        with contextlib.suppress(OSError):
            os.rename(old / out.name, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _error(out: Path, exc: OSError) -> OutputError:
    return OutputError(
        f"cannot write the tune folder {str(out)!r}: {type(exc).__name__}: "
        f"{exc.strerror or exc}; the previous folder, if any, is unchanged"
    )
