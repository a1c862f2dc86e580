"""The tuner's journal: every finished trial on disk as it comes back, and resuming from it.

``tune(..., out="tuned")`` keeps ``tuned.partial.jsonl`` beside the folder while it runs, one
JSON object a line, each flushed and fsync'd: first the settings of the tuning (what must match
to resume it), then the defaults' metrics, then one line per finished trial (its number, the
sampled values and its metrics). A Ctrl-C, a dead worker or ``kill -9`` keeps every journaled
trial. ``resume=True`` replays them: the optimiser is asked the same trials in the same order
(its sampler is seeded, so it suggests the same values: checked against the journal) and is
told the journaled results instead of running them again, so a resumed tune finds the same
best gains as an uninterrupted one with the same seed. A line cut by a crash is dropped (that
trial runs again).

The journal is locked (``flock``) while its tune runs: a second tune with the same ``out``
is refused at once instead of mixing its trials in. When the tune is complete its folder is
written (:mod:`~ptc_ndof.studies.tune.output`) and the journal removed.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np

from ptc_ndof.errors import OutputError, ParameterError

__all__ = ["TuneJournal", "fingerprint", "journal_path"]

_KIND = "ptc_ndof tune journal"
_VERSION = 1


def journal_path(out: str | Path) -> Path:
    """The journal of a tune writing the folder ``out``: ``tuned`` → ``tuned.partial.jsonl``."""
    out = Path(out).absolute()
    return out.with_name(f"{out.name}.partial.jsonl")


def fingerprint(value: Any) -> Any:
    """A JSON-able stand-in of a setting: numbers, text and containers as they are, a
    callable by its qualified name, a dataclass by its fields, anything else by its type and
    ``spec`` or ``name`` (two processes give the same fingerprint to the same settings)."""
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, (np.ndarray, np.generic)):
        return fingerprint(value.tolist())
    label = getattr(value, "spec", None)
    if isinstance(label, str):  # a Robot: its spec (a URDF path, a name)
        return f"{type(value).__name__}:{label or getattr(value, 'name', '')}"
    if isinstance(value, Mapping):
        return {str(k): fingerprint(v) for k, v in sorted(value.items(), key=lambda i: str(i[0]))}
    if isinstance(value, (list, tuple)):
        return [fingerprint(v) for v in value]
    fields = getattr(value, "__dataclass_fields__", None)
    if fields is not None:
        return {name: fingerprint(getattr(value, name)) for name in fields}
    if callable(value) and hasattr(value, "__qualname__"):
        return f"{getattr(value, '__module__', '')}.{value.__qualname__}"
    label = getattr(value, "name", None)
    return f"{type(value).__name__}:{label}" if isinstance(label, str) else type(value).__name__


def _line(record: dict[str, Any]) -> str:
    return json.dumps(record, default=str, separators=(",", ":")) + "\n"


class TuneJournal:
    """The journal of one tune (module docstring); a context manager holding its lock.

    Args:
        out: The tune's output folder (the journal is beside it).
        settings: What must match to resume (JSON-able, see :func:`fingerprint`).
        resume: Read the trials already journaled (a new journal otherwise).

    Raises:
        OutputError: the journal cannot be written, or another tune holds its lock.
        ParameterError: ``resume`` and the journal was written with other settings, or is
            not a tune journal.
    """

    def __init__(self, out: str | Path, settings: dict[str, Any], resume: bool) -> None:
        self.out = Path(out)
        self.path = journal_path(out)
        self.settings = json.loads(json.dumps(settings, default=str))
        self.resume = resume
        self.defaults: dict[str, Any] | None = None
        self.trials: dict[int, dict[str, Any]] = {}
        self.dropped = 0
        self._fh: IO[str] | None = None

    def __enter__(self) -> TuneJournal:
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise self._error(exc) from exc
        self._fh = os.fdopen(fd, "r+", encoding="utf-8", newline="\n")
        try:
            self._lock()
            text = self._fh.read() if self.resume else ""
            if self.resume and text:
                self._read(text)
            else:
                self._fh.seek(0)
                self._fh.truncate()
                self._write({"journal": _KIND, "version": _VERSION, "settings": self.settings})
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def _error(self, exc: OSError) -> OutputError:
        return OutputError(
            f"cannot write the tune journal {str(self.path)!r}: {exc.strerror or exc}"
        )

    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # no flock (Windows): two tunes are not kept apart
            return
        assert self._fh is not None
        try:
            fcntl.flock(self._fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            raise OutputError(
                f"another tune is writing {str(self.out)!r} "
                f"(its journal {self.path.name} is locked); wait for it to finish or give "
                "another out folder"
            ) from exc

    def _read(self, text: str) -> None:
        """Read the settings, defaults and trials of an earlier journal."""
        lines = text.splitlines(keepends=True)
        records = []
        for line in lines:
            try:
                record = json.loads(line) if line.endswith("\n") else None
            except ValueError:
                record = None
            if isinstance(record, dict):
                records.append(record)
            else:
                self.dropped += 1  # cut by a crash, or not ours: that trial runs again
        if not records or records[0].get("journal") != _KIND:
            raise ParameterError(
                f"cannot resume from {str(self.path)!r}: it is not a tune journal; delete it "
                "or run without resume"
            )
        self._check(records[0].get("settings"))
        for record in records[1:]:
            if "defaults" in record and isinstance(record["defaults"], dict):
                self.defaults = record["defaults"]
            elif _is_trial(record):
                self.trials[int(record["trial"])] = record
            else:
                self.dropped += 1
        self._rewrite(records[0])

    def _check(self, earlier: Any) -> None:
        if not isinstance(earlier, dict):
            raise ParameterError(f"cannot resume from {str(self.path)!r}: it has no settings")
        differ = [
            k
            for k in sorted(set(earlier) | set(self.settings))
            if earlier.get(k) != self.settings.get(k)
        ]
        if differ:
            name = differ[0]
            raise ParameterError(
                f"cannot resume from {str(self.path)!r}: it was tuned with {name} = "
                f"{_show(earlier.get(name))}, this tune has {_show(self.settings.get(name))}"
                + (f" (and {len(differ) - 1} more settings differ)" if len(differ) > 1 else "")
                + "; resume with the same settings, or run without resume to start over"
            )

    def _rewrite(self, header: dict[str, Any]) -> None:
        """The journal again without its dropped lines (a cut line would end the next one)."""
        assert self._fh is not None
        self._fh.seek(0)
        self._fh.truncate()
        self._write(header)
        if self.defaults is not None:
            self._write({"defaults": self.defaults})
        for number in sorted(self.trials):
            self._write(self.trials[number])

    def _write(self, record: dict[str, Any]) -> None:
        assert self._fh is not None, "TuneJournal used outside its with-block"
        try:
            self._fh.write(_line(record))
            self._fh.flush()
            os.fsync(self._fh.fileno())
        except OSError as exc:
            raise self._error(exc) from exc

    def write_defaults(self, metrics: dict[str, Any]) -> None:
        """Journal the defaults' metrics."""
        self.defaults = metrics
        self._write({"defaults": metrics})

    def write_trial(self, number: int, values: dict[str, float], metrics: dict[str, Any]) -> None:
        """Journal one finished trial."""
        record = {"trial": number, "values": values, "metrics": metrics}
        self.trials[number] = record
        self._write(record)

    def close(self) -> None:
        """Close (and unlock) the journal; the file stays."""
        if self._fh is not None:
            with contextlib.suppress(OSError):
                self._fh.close()
            self._fh = None

    def remove(self) -> None:
        """Close and delete the journal (the tune's folder is written)."""
        self.close()
        with contextlib.suppress(OSError):
            self.path.unlink()


def _is_trial(record: dict[str, Any]) -> bool:
    number = record.get("trial")
    return (
        isinstance(number, int)
        and not isinstance(number, bool)
        and number >= 0
        and isinstance(record.get("values"), dict)
        and isinstance(record.get("metrics"), dict)
        and isinstance(record["metrics"].get("status"), str)
    )


def _show(value: Any) -> str:
    text = json.dumps(value, default=str)
    return text if len(text) <= 80 else text[:79] + "…"
