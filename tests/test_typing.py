"""The public entry points are typed: ``inspect.signature`` lists the parameters of
``ptc_ndof.run`` and ``ptc_ndof.tune``, and mypy accepts a user's script calling the public
API (tests/typing/user_script.py) while it rejects calls with wrongly typed arguments."""

from __future__ import annotations

import dataclasses
import inspect
import os
import subprocess
import sys
from pathlib import Path

import pytest

import ptc_ndof
from ptc_ndof import Scenario

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tests" / "typing" / "user_script.py"


def test_run_lists_every_scenario_field_with_its_default():
    params = inspect.signature(ptc_ndof.run).parameters
    for field in dataclasses.fields(Scenario):
        assert field.name in params, field.name
        assert params[field.name].kind is inspect.Parameter.KEYWORD_ONLY
        if field.default is not dataclasses.MISSING:
            assert params[field.name].default == field.default, field.name
    assert {"progress", "guard"} <= set(params)
    assert params["duration"].annotation == "float"
    gains = [p for p in params.values() if p.kind is inspect.Parameter.VAR_KEYWORD]
    assert [p.name for p in gains] == ["gains"]


def test_tune_is_a_function_with_its_parameters():
    assert inspect.isfunction(ptc_ndof.tune)
    params = inspect.signature(ptc_ndof.tune).parameters
    assert list(params)[:3] == ["scenario", "trials", "objective"]
    assert params["trials"].annotation == "int"


def _mypy(*files: Path) -> subprocess.CompletedProcess[str]:
    pytest.importorskip("mypy")
    env = {**os.environ, "MYPYPATH": str(ROOT / "src")}
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--no-error-summary", *map(str, files)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_mypy_accepts_a_user_script_and_rejects_wrong_types(tmp_path):
    bad = tmp_path / "bad_script.py"
    bad.write_text(
        "import ptc_ndof\n"
        'ptc_ndof.run(duration="1")\n'
        'ptc_ndof.tune(ptc_ndof.Scenario(robot="panda"), trials="4")\n'
        "r = ptc_ndof.run()\n"
        "r.q.no_such_attribute\n",
        encoding="utf-8",
    )
    out = _mypy(SCRIPT, bad)
    lines = [line for line in out.stdout.splitlines() if ": error:" in line]
    assert not [line for line in lines if "user_script" in line], out.stdout
    assert {line.split(":")[1] for line in lines if "bad_script" in line} == {"2", "3", "5"}, (
        out.stdout
    )
