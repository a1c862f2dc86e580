"""The benchmark refuses, before any run and in one line, every cell ``run`` would refuse,
an output format it cannot write and a figure name that is no figure format."""

from __future__ import annotations

import sys

import pytest

from ptc_ndof import cli
from ptc_ndof.errors import ParameterError
from ptc_ndof.studies.benchmark import benchmark

ARGV = ["benchmark", "--robots", "two-link", "--duration", "0.1", "--backend", "serial"]


@pytest.fixture()
def no_run(monkeypatch):
    monkeypatch.setattr(
        sys.modules["ptc_ndof.studies.benchmark"],
        "get_backend",
        lambda name: lambda tasks, jobs, client: pytest.fail("a run started"),
    )


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--plants", "pinocchio:viscous=abc"], "plant 'pinocchio:viscous=abc' on 'two-link'"),
        (["--plants", "pinocchio:viscous=-1"], "viscous must be finite and ≥ 0"),
        (["--plants", "pinocchio:armature=1"], "need engine='mujoco'"),
        (["--controllers", "ptc-rlc:k=abc"], "controller 'ptc-rlc:k=abc' on 'two-link'"),
        (["--controllers", "ptc-rlc:k=1/2/3"], "k has 3 values but the robot has 2 joints"),
        (["--controllers", "ctpd:kp=-1"], "kp must be ≥ 0"),
        (["--figure", "b.xyz"], "ends in .xyz, not a figure format"),
        (["--time-limit", "0"], "time_limit must be a number of seconds > 0"),
        (["--jobs", "0"], "n_jobs must be an integer ≥ 1"),
    ],
)
def test_bad_cells_and_outputs_are_one_line_before_any_run(
    no_run, capsys, tmp_path, monkeypatch, argv, fragment
) -> None:
    monkeypatch.chdir(tmp_path)
    assert cli.main([*ARGV, *argv, "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fragment in err[0] and len(err[0]) < 400
    assert list(tmp_path.iterdir()) == []


def test_parquet_without_pyarrow_is_refused_before_any_run(no_run, capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    assert cli.main([*ARGV, "--out", str(tmp_path / "b.parquet"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs pyarrow" in err[0]


def test_the_api_checks_the_cells_too(no_run) -> None:
    with pytest.raises(ParameterError, match="plant 'pinocchio:coulomb=x'"):
        benchmark(robots="two-link", plants="pinocchio:coulomb=x", duration=0.1, backend="serial")
