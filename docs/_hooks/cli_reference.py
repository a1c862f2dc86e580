"""mkdocs hook: the command-line reference, generated from the argparse parser.

A page line ``<!-- CLI-REFERENCE -->`` is replaced by one section per subcommand of
``ptc_ndof.cli.build_parser()``: its help, its usage line and a table of every option (flags,
metavar, default, help), so the reference cannot drift from the command. The global options
come first. ``tests/test_docs.py`` checks the generated text against the parser.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

MARKER = "<!-- CLI-REFERENCE -->"
SRC = Path(__file__).resolve().parents[2] / "src"


def _parser() -> argparse.ArgumentParser:
    if str(SRC) not in sys.path:
        sys.path.insert(0, str(SRC))
    from ptc_ndof.cli import build_parser

    return build_parser()


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _flags(action: argparse.Action) -> str:
    names = action.option_strings or [action.dest]
    metavar = ""
    if action.option_strings and action.nargs != 0:
        metavar = " " + (action.metavar or action.dest.upper())
    return ", ".join(f"`{name}{metavar}`" for name in names)


def _default(action: argparse.Action) -> str:
    default = action.default
    if action.nargs == 0 or default in (None, [], argparse.SUPPRESS) or default is False:
        return ""
    return f"`{default}`"


def _options(parser: argparse.ArgumentParser) -> list[str]:
    rows = ["| option | default | what |", "|---|---|---|"]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            continue
        help_text = (action.help or "").replace("%(default)s", str(action.default))
        rows.append(f"| {_flags(action)} | {_default(action)} | {_cell(help_text)} |")
    return rows


def _usage(parser: argparse.ArgumentParser) -> list[str]:
    """The usage lines as argparse wraps them (at 100 columns)."""
    formatter = argparse.HelpFormatter(parser.prog, width=100)
    formatter.add_usage(parser.usage, parser._actions, parser._mutually_exclusive_groups, "")
    return ["```text", formatter.format_help().strip("\n"), "```"]


def subcommands(parser: argparse.ArgumentParser) -> dict[str, tuple[str, Any]]:
    """{name: (help, subparser)} of every subcommand, in the order ``--help`` lists them."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {choice.dest: choice.help for choice in action._choices_actions}
            return {name: (helps.get(name) or "", sub) for name, sub in action.choices.items()}
    return {}


def reference(parser: argparse.ArgumentParser | None = None) -> str:
    """The reference of every subcommand and option as Markdown."""
    parser = parser or _parser()
    lines = [
        "## ptc-ndof",
        "",
        _cell(parser.description or ""),
        "",
        *_usage(parser),
        "",
        *_options(parser),
        "",
    ]
    for name, (help_text, sub) in subcommands(parser).items():
        lines += [f"## ptc-ndof {name}", "", _cell(help_text)]
        if sub.description and sub.description != help_text:
            lines += ["", _cell(sub.description)]
        lines += ["", *_usage(sub), "", *_options(sub), ""]
    return "\n".join(lines)


def on_page_markdown(markdown: str, page: Any, **kwargs: Any) -> str:
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, reference())
