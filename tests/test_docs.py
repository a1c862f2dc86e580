"""The documentation: the generated CLI reference covers every subcommand and option of the
parser, the site is set up to work from files without a network (no folder URLs, offline
search, bundled MathJax and search shim), one install line everywhere, the getting-started
output is what the command prints, and no page talks about issue numbers or shared machines."""

from __future__ import annotations

import argparse
import importlib.util
import re
from pathlib import Path

import pytest

from ptc_ndof.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _hook():
    spec = importlib.util.spec_from_file_location("cli_reference", DOCS / "_hooks/cli_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _options(parser: argparse.ArgumentParser) -> list[str]:
    return [
        flag
        for action in parser._actions
        if not isinstance(action, argparse._SubParsersAction)
        for flag in action.option_strings
    ]


def test_cli_reference_has_every_subcommand_and_option():
    hook = _hook()
    parser = build_parser()
    text = hook.reference(parser)
    subs = hook.subcommands(parser)
    assert {"run", "compare", "robots", "sweep", "tune", "benchmark"} <= set(subs)
    sections = re.split(r"^## ", text, flags=re.M)[1:]
    by_title = {section.splitlines()[0]: section for section in sections}
    assert set(by_title) == {"ptc-ndof", *(f"ptc-ndof {name}" for name in subs)}
    for name, (_, sub) in subs.items():
        section = by_title[f"ptc-ndof {name}"]
        for flag in _options(sub):
            assert f"`{flag}" in section, (name, flag)
    assert "`--robot ROBOT` | `two-link` |" in by_title["ptc-ndof run"]  # defaults shown
    assert "<!-- CLI-REFERENCE -->" in (DOCS / "api/cli.md").read_text(encoding="utf-8")


def test_site_works_from_files_without_a_network():
    config = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    assert re.search(r"^use_directory_urls: false$", config, re.M)
    assert re.search(r"^  - offline$", config, re.M)  # search from file:// pages
    assert "generic: true" in config and "font: false" in config
    scripts = re.findall(r"^    - (javascripts/\S+)$|^  - (javascripts/\S+)$", config, re.M)
    files = [a or b for a, b in scripts]
    assert (
        "javascripts/mathjax/tex-svg.js" in files and "javascripts/iframe-worker/shim.js" in files
    )
    for name in files:
        assert (DOCS / name).is_file(), name
    assert "http" not in "".join(
        re.findall(r"^extra_(?:javascript|css):.*?(?=^\S)", config, re.M | re.S)
    )


def test_snippet_includes_are_intact():
    """A code formatter once rewrote ``--8<-- "file"`` as the Python ``--8 < --"file"``."""
    for page in DOCS.rglob("*.md"):
        assert "--8 < --" not in page.read_text(encoding="utf-8"), page.name


def _pages() -> list[Path]:
    return [ROOT / "README.md", ROOT / "CHANGELOG.md", *DOCS.rglob("*.md")]


def test_one_install_instruction_everywhere():
    """From a clone: ``pip install -e ".[dev]"`` (or ``-e .``, the library alone, as the
    README says), never another extra."""
    for page in _pages():
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r'pip install -e ("[^"]*"|[^\s`]+)', text):
            assert target in ('".[dev]"', "."), (page.name, target)


@pytest.mark.parametrize("folder", ["README.md", "CHANGELOG.md", "docs", "src", "benchmarks"])
def test_no_issue_numbers_sessions_or_shared_machines(folder):
    words = re.compile(r"\bissues? #?\d+|shared machine|\bagents?\b|\bsessions?\b", re.I)
    path = ROOT / folder
    files = [path] if path.is_file() else [*path.rglob("*.md"), *path.rglob("*.py")]
    found = [
        f"{file.relative_to(ROOT)}: {match.group(0)}"
        for file in files
        if "javascripts" not in file.parts
        for match in words.finditer(file.read_text(encoding="utf-8"))
    ]
    assert not found


def test_getting_started_shows_what_the_command_prints(capsys):
    page = (DOCS / "getting-started.md").read_text(encoding="utf-8")
    block = page.split("`ptc-ndof run --duration 10` prints", 1)[1].split("```text\n", 1)[1]
    shown = block.split("```", 1)[0].strip().splitlines()
    assert main(["run", "--duration", "10", "--quiet"]) == 0
    printed = capsys.readouterr().out.strip().splitlines()
    assert len(shown) == len(printed)
    for expected, got in zip(shown, printed, strict=True):
        if not expected.startswith("us_per_step"):  # the machine's speed
            assert got == expected
