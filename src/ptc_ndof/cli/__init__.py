"""Command line: ``ptc-ndof run | compare | robots | sweep | study | figures | view | bench``.

Parsing and printing only. One module per group of subcommands (:mod:`~ptc_ndof.cli.run`:
run, compare, robots; :mod:`~ptc_ndof.cli.batch`: sweep, study; :mod:`~ptc_ndof.cli.reports`:
figures, bench; :mod:`~ptc_ndof.cli.view`: view), each listing ``COMMANDS``, pairs
``add(subparsers)`` / ``cmd(args) -> int``; :mod:`~ptc_ndof.cli.common` holds the shared
options (defaults read from the dataclasses) and tables. Every
:class:`~ptc_ndof.errors.PtcError`, every argument-parsing error and every file-system error
becomes a one-line message on stderr and exit code 2 (``--debug`` shows the traceback).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable
from typing import Any

from ptc_ndof import __version__
from ptc_ndof.cli import batch, benchmark, reports, run, tune, view
from ptc_ndof.cli.common import JSON_KEYS, UNITS, Parser, max_memory
from ptc_ndof.errors import PtcError

__all__ = ["COMMANDS", "JSON_KEYS", "UNITS", "build_parser", "main"]

COMMANDS: list[tuple[Callable[[Any], None], Callable[[argparse.Namespace], int]]] = [
    *run.COMMANDS,
    *batch.COMMANDS,
    *reports.COMMANDS,
    *view.COMMANDS,
    *benchmark.COMMANDS,
    *tune.COMMANDS,
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = Parser(prog="ptc-ndof", description="PTC-RLC robust-learning control on any URDF arm")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command")
    handlers: dict[str, Callable[[argparse.Namespace], int]] = {}
    for add, cmd in COMMANDS:
        before = set(sub.choices)
        add(sub)
        for name in set(sub.choices) - before:
            handlers[name] = cmd
    parser.set_defaults(_handlers=handlers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``ptc-ndof`` console script (no subcommand: ``compare``)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            args = parser.parse_args(["compare", *(argv or [])])
    except SystemExit as exc:  # --help (0) or a one-line usage error (2), already printed
        return exc.code if isinstance(exc.code, int) else 2
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            with max_memory(args):
                return args._handlers[args.command](args)
    except (PtcError, OSError) as exc:
        if args.debug:
            raise
        print(f"ptc-ndof: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ptc-ndof: interrupted", file=sys.stderr)
        return 130


def _show_warning(
    message: Warning | str,
    category: type[Warning],
    filename: str,
    lineno: int,
    file: Any = None,
    line: str | None = None,
) -> None:
    """Warnings (e.g. ParameterWarning: χ ≤ 1) as one line on stderr."""
    text = _short(" ".join(str(message)[: 4 * MAX_MESSAGE].split()))
    print(f"ptc-ndof: warning: {category.__name__}: {text}", file=sys.stderr)


MAX_MESSAGE = 480
"""Characters of an error or warning text at most (a longer one keeps its start and end):
with its "ptc-ndof: error: " prefix a line stays under 500."""


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc)[:20_000].split())
    return _short(text if isinstance(exc, PtcError) else f"{type(exc).__name__}: {text}")


def _short(text: str) -> str:
    if len(text) <= MAX_MESSAGE:
        return text
    return text[: MAX_MESSAGE - 100] + " … " + text[-97:]
