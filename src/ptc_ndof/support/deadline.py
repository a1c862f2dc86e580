"""Wall-clock limits of the runs inside sweeps, tunes and benchmarks, and workers that do not
outlive their parent.

:func:`time_limit` bounds a block in seconds: when the time is up, a
:class:`~ptc_ndof.errors.TimeLimitError` is raised *inside* the block, wherever it is (a user
disturbance that sleeps, a reference stuck in a loop), and raised again every 0.25 s until the
block ends, so code that swallows exceptions cannot hide it. The message names the function
that was running (the innermost frame outside ptc_ndof, numpy and the standard library). The
wrappers that turn a run into a row (:mod:`ptc_ndof.studies.sweep.worker`, the tuner's trial)
catch it, so a hung callable becomes a failed row that names it.

It uses ``SIGALRM`` (``setitimer``), so it works in the main thread of a POSIX process: the
serial backend and joblib's worker processes. Elsewhere (a thread of a Dask worker, Windows)
the block runs unbounded. Limits nest: an inner block never extends an outer one.

The default limit is :data:`DEFAULT_RUN_SECONDS`, or ``PTC_NDOF_RUN_TIME_LIMIT`` (seconds;
``inf`` disables it), read by :func:`run_seconds`.

:func:`watch_parent` starts, once per worker process, a daemon thread that ends the process
when the process that started it dies (``kill -9`` of a tune or a sweep leaves no worker).
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import sys
import sysconfig
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any

from ptc_ndof.errors import ParameterError, TimeLimitError

__all__ = [
    "DEFAULT_RUN_SECONDS",
    "RUN_TIME_LIMIT_ENV",
    "available",
    "run_seconds",
    "time_limit",
    "watch_parent",
]

RUN_TIME_LIMIT_ENV = "PTC_NDOF_RUN_TIME_LIMIT"
DEFAULT_RUN_SECONDS = 1800.0
"""s, wall-clock limit of one run inside a sweep, tune or benchmark (30 min)."""

_REFIRE = 0.25  # s between repeated TimeLimitErrors once the time is up
_PACKAGE = str(Path(__file__).resolve().parents[1])
_SKIPPED = (_PACKAGE, sysconfig.get_paths()["stdlib"])


def run_seconds(value: Any = None, name: str = "time_limit") -> float:
    """The per-run limit in seconds: ``value``, else ``PTC_NDOF_RUN_TIME_LIMIT``, else
    :data:`DEFAULT_RUN_SECONDS` (``inf`` disables it).

    Raises:
        ParameterError: not a number > 0.
    """
    text = None
    if value is None:
        text = os.environ.get(RUN_TIME_LIMIT_ENV, "").strip()
        if not text:
            return DEFAULT_RUN_SECONDS
        value, name = text, RUN_TIME_LIMIT_ENV
    try:
        if isinstance(value, bool) or (isinstance(value, (str, bytes)) and text is None):
            raise TypeError  # text only from the environment
        seconds = float(value)
    except (TypeError, ValueError):
        seconds = math.nan
    if not seconds > 0:
        raise ParameterError(
            f"{name} must be a number of seconds > 0 (inf disables it), got {value!r:.80}"
        )
    return seconds


def available() -> bool:
    """True where :func:`time_limit` can interrupt a block (main thread, POSIX)."""
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


@dataclass
class _Deadline:
    at: float  # time.monotonic() when the time is up
    seconds: float
    what: str


_ACTIVE: list[_Deadline] = []  # outermost first
_PREVIOUS: list[Any] = []  # the SIGALRM handler before the outermost block


def _culprit(frame: FrameType | None) -> str:
    """'slow (my_disturbance.py:12)': the innermost frame outside ptc_ndof, numpy, stdlib."""
    fallback = ""
    while frame is not None:
        path = frame.f_code.co_filename
        where = f"{frame.f_code.co_name} ({Path(path).name}:{frame.f_lineno})"
        fallback = fallback or where
        if not (path.startswith(_SKIPPED) or "site-packages" in path or path.startswith("<")):
            return where
        frame = frame.f_back
    return fallback


def _handler(signum: int, frame: FrameType | None) -> None:
    now = time.monotonic()
    for deadline in _ACTIVE:
        if now >= deadline.at:
            raise TimeLimitError(
                f"{deadline.what} took longer than its wall-clock limit of "
                f"{deadline.seconds:g} s (stopped in {_culprit(frame)}); a user callable "
                f"that hangs? raise the limit with time_limit= (--time-limit) or "
                f"{RUN_TIME_LIMIT_ENV}"
            )
    _arm()  # early or spurious: wait for the nearest deadline


def _arm() -> None:
    if not _ACTIVE:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        return
    delay = min(d.at for d in _ACTIVE) - time.monotonic()
    signal.setitimer(signal.ITIMER_REAL, max(delay, 1e-4), _REFIRE)


@contextlib.contextmanager
def time_limit(seconds: float | None, what: str = "the run") -> Iterator[None]:
    """Raise :class:`~ptc_ndof.errors.TimeLimitError` in the block after ``seconds``.

    Args:
        seconds: The limit (None or inf: no limit).
        what: The subject of the message, e.g. "the run 3 of the sweep".
    """
    if seconds is None or not math.isfinite(seconds) or not available():
        yield
        return
    if not _ACTIVE:
        _PREVIOUS[:] = [signal.signal(signal.SIGALRM, _handler)]
    deadline = _Deadline(time.monotonic() + float(seconds), float(seconds), what)
    _ACTIVE.append(deadline)
    _arm()
    try:
        yield
    finally:
        _leave(deadline)


def _leave(deadline: _Deadline) -> None:
    """Drop ``deadline`` with SIGALRM blocked, so no alarm lands between the steps."""
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
    try:
        _ACTIVE.remove(deadline)
        _arm()
        if not _ACTIVE:
            if signal.SIGALRM in signal.sigpending() and hasattr(signal, "sigtimedwait"):
                signal.sigtimedwait([signal.SIGALRM], 0)  # an alarm already due: drop it
            signal.signal(signal.SIGALRM, _PREVIOUS[0] if _PREVIOUS else signal.SIG_DFL)
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGALRM})
    # an outer block whose time ran out meanwhile: say so now, not at the next alarm
    now = time.monotonic()
    for outer in _ACTIVE:
        if now >= outer.at:
            _handler(signal.SIGALRM, sys._getframe(1))


_WATCHED: list[int] = []  # the pid of this process once its watchdog runs


def watch_parent(parent: int, every: float = 1.0) -> None:
    """End this process (exit code 1) when ``parent`` is no longer its parent.

    Call it in a worker process with the pid of the process that submitted the work; it does
    nothing in ``parent`` itself, in a process that ``parent`` did not start directly (a Dask
    nanny's worker, another machine), or when this process already watches.
    """
    pid = os.getpid()
    if pid == parent or os.getppid() != parent or pid in _WATCHED:
        return
    _WATCHED.append(pid)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(every)
        os._exit(1)  # the parent died: its runs are lost anyway, free the machine

    threading.Thread(target=watch, name="ptc_ndof-watch-parent", daemon=True).start()
