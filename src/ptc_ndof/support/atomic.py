"""Atomic writes of every output (result, table, figure, HTML, JSON) and the pre-flight check.

A file is written to a temporary file in the same folder (same suffix, so writers that infer
the format from it still work), flushed to disk (``fsync``), then moved over the target with
:func:`os.replace`, which is atomic on POSIX and Windows: a reader, or a second process writing
the same path, sees the old file or a complete new one, never a mix. Any failure (a full disk,
a read-only folder, an exception in the writer, Ctrl-C) removes the temporary file and leaves
the previous file untouched; file-system errors become :class:`~ptc_ndof.errors.OutputError`
naming the file.

    from ptc_ndof.support.atomic import atomic_write
    atomic_write("out/result.npz", lambda tmp: np.savez(tmp, x=x), kind="result")

:func:`check_writable` tells, before a long simulation, whether an output can be written.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ptc_ndof.errors import OutputError

__all__ = ["atomic_path", "atomic_write", "check_writable", "write_text"]

_HINTS = {
    errno.ENOSPC: "the disk is full; free some space or write elsewhere",
    errno.EDQUOT: "the disk quota is exceeded; free some space or write elsewhere",
    errno.EACCES: "permission denied; choose a folder you can write to",
    errno.EPERM: "permission denied; choose a folder you can write to",
    errno.EROFS: "the file system is read-only; choose another folder",
    errno.ENOTDIR: "a component of the path is a file, not a folder",
    errno.EISDIR: "it is a folder; give a file name",
}


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_DEFAULT_MODE = 0o666 & ~_umask()


def _reason(exc: OSError) -> str:
    hint = _HINTS.get(exc.errno or 0)
    text = f"{type(exc).__name__}: {exc.strerror or exc}"
    return f"{text} ({hint})" if hint else text


def _error(kind: str, path: Path, why: str) -> OutputError:
    return OutputError(f"cannot write the {kind} {str(path)!r}: {why}")


@contextlib.contextmanager
def atomic_path(path: str | Path, *, kind: str = "file") -> Iterator[Path]:
    """A temporary path to write, moved over ``path`` when the block ends without error.

    Args:
        path: The file to (re)write; its parent folders are created.
        kind: What it is, for messages ("result", "table", "figure"...).

    Yields:
        A path in the same folder, ending with the same suffix as ``path``.

    Raises:
        OutputError: ``path`` is a folder, or a file-system error (disk full, permission,
            read-only) while writing or replacing; the previous file is unchanged. Any other
            exception of the block (KeyboardInterrupt included) is re-raised after cleaning up.
    """
    path = Path(path)
    if path.is_dir():
        raise _error(kind, path, "it is a folder; give a file name (IsADirectoryError)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(
            dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{path.suffix}"
        )
        os.close(fd)
    except OSError as exc:
        raise _error(kind, path, _reason(exc)) from exc
    tmp = Path(name)
    try:
        yield tmp
        _commit(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError) and not isinstance(exc, OutputError):
            raise _error(
                kind, path, f"{_reason(exc)}; the previous file, if any, is unchanged"
            ) from exc
        raise


def _commit(tmp: Path, path: Path) -> None:
    """fsync ``tmp``, give it the mode a new file (or the replaced one) would have, replace."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    try:
        mode = stat.S_IMODE(path.stat().st_mode)
    except OSError:
        mode = _DEFAULT_MODE
    os.chmod(tmp, mode)
    os.replace(tmp, path)
    with contextlib.suppress(OSError):  # make the rename durable (not possible everywhere)
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)


def atomic_write(path: str | Path, writer: Callable[[Path], Any], *, kind: str = "file") -> Path:
    """Call ``writer(tmp)`` to write a temporary file, then move it over ``path``; returns path.

    See :func:`atomic_path` for the guarantees and errors.
    """
    with atomic_path(path, kind=kind) as tmp:
        writer(tmp)
    return Path(path)


def write_text(path: str | Path, text: str, *, kind: str = "file", encoding: str = "utf-8") -> Path:
    """Atomically write ``text`` to ``path``; returns the path."""
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding=encoding), kind=kind)


def check_writable(path: str | Path, kind: str, *, folder: bool = False) -> Path:
    """Check, before any work, that ``path`` can be written (nothing is left behind).

    Args:
        path: The output file, or the output folder when ``folder`` is set.
        kind: What it is, for the message (e.g. "--out folder", "--out table").
        folder: ``path`` is a folder that will receive files (it may not exist yet).

    Returns:
        ``path`` as a Path.

    Raises:
        OutputError: ``path`` is a file where a folder is needed (or the reverse), a parent
            is a file, or the nearest existing folder is not writable (read-only, permission).
    """
    path = Path(path)
    if folder and path.exists() and not path.is_dir():
        raise OutputError(
            f"the {kind} {str(path)!r} is an existing file, not a folder; "
            "give a folder, it is created if missing (NotADirectoryError)"
        )
    if not folder and path.is_dir():
        raise OutputError(
            f"the {kind} {str(path)!r} is a folder; give a file name (IsADirectoryError)"
        )
    where = path if folder else path.parent
    existing = where
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(
            f"cannot write the {kind} {str(path)!r}: {str(existing)!r} is a "
            "file, not a folder (NotADirectoryError)"
        )
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".ptc_ndof-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(
            f"cannot write the {kind} {str(path)!r}: {str(existing)!r} is not "
            f"writable ({_reason(exc)})"
        ) from exc
    return path
