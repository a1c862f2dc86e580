"""Sweeps lose no finished run: rows reach the disk as runs finish, a
dead worker is a failure row naming the cause while the other runs go on, Ctrl-C keeps the
finished rows and ``resume`` runs only the missing ones; a bad ``out`` fails before any run."""

from __future__ import annotations

import os
import sys

import pytest

from ptc_ndof import cli
from ptc_ndof.errors import OutputError, ParameterError
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies.sweep import SweepTable, journal_path, sweep

BASE = Scenario(duration=0.1)
GRID = {"Tc": [1.0, 1.5, 2.0]}
SEEDS = range(2)
CALLS: list[tuple[float, int]] = []  # (Tc, seed) of every run prepared in this process


def _exit_on_tc_1_5(scn: Scenario) -> Scenario:
    if scn.Tc == 1.5 and scn.seed == 0:
        os._exit(3)  # the worker dies without a word, as in a segfault
    return scn


def _record(scn: Scenario) -> Scenario:
    CALLS.append((scn.Tc, scn.seed))
    return scn


def _ctrl_c_at_tc_2(scn: Scenario) -> Scenario:
    if scn.Tc == 2.0:
        raise KeyboardInterrupt
    return _record(scn)


def _keys(table: SweepTable) -> list[tuple[float, int]]:
    return [(row["Tc"], row["seed"]) for row in table.rows]


def test_a_dead_worker_is_a_failure_row_and_the_other_runs_go_on(tmp_path) -> None:
    out = tmp_path / "s.csv"
    table = sweep(
        Scenario(duration=0.1, controller="ctpd"),
        GRID,
        seeds=range(1),
        backend="processes",
        n_jobs=2,
        prepare=_exit_on_tc_1_5,
        out=out,
    )
    assert _keys(table) == [(1.0, 0), (1.5, 0), (2.0, 0)]
    assert [row["status"] for row in table.rows] == ["complete", "error", "complete"]
    error = table.rows[1]["error"]
    assert "worker process died" in error and "EXIT(3)" in error
    assert _keys(SweepTable.read_csv(out)) == _keys(table)
    assert not journal_path(out).exists()


def test_ctrl_c_keeps_the_finished_rows_and_resume_runs_only_the_missing(tmp_path) -> None:
    out = tmp_path / "s.csv"
    CALLS.clear()
    with pytest.raises(KeyboardInterrupt):
        sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=_ctrl_c_at_tc_2, out=out)
    assert CALLS == [(1.0, 0), (1.0, 1), (1.5, 0), (1.5, 1)]
    journal = journal_path(out)
    assert journal.name == "s.partial.csv" and not out.exists()
    finished = SweepTable.read_csv(journal)
    assert _keys(finished) == CALLS and {r["status"] for r in finished} == {"complete"}

    CALLS.clear()
    table = sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=_record, out=out, resume=True)
    assert CALLS == [(2.0, 0), (2.0, 1)]  # only the missing runs
    assert table.meta["resumed"] == 4 and len(table) == 6
    assert [row["run"] for row in table.rows] == list(range(6))
    assert [r["wall_time"] for r in table.rows[:4]] == [r["wall_time"] for r in finished]
    saved = SweepTable.read_csv(out)
    assert _keys(saved) == [(1.0, 0), (1.0, 1), (1.5, 0), (1.5, 1), (2.0, 0), (2.0, 1)]
    assert not journal.exists()

    CALLS.clear()  # everything is in the table now: nothing runs again
    again = sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=_record, out=out, resume=True)
    assert CALLS == [] and _keys(again) == _keys(saved)


def test_resume_ignores_a_row_cut_by_a_crash(tmp_path) -> None:
    out = tmp_path / "s.csv"
    CALLS.clear()
    with pytest.raises(KeyboardInterrupt):
        sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=_ctrl_c_at_tc_2, out=out)
    journal = journal_path(out)
    text = journal.read_text()
    journal.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 10])  # last row cut
    CALLS.clear()
    table = sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=_record, out=out, resume=True)
    assert CALLS == [(1.5, 1), (2.0, 0), (2.0, 1)] and len(table) == 6


def test_an_unusable_out_fails_before_any_run(tmp_path) -> None:
    CALLS.clear()
    with pytest.raises(OutputError, match="is a folder"):
        sweep(BASE, GRID, seeds=SEEDS, backend="serial", prepare=_record, out=tmp_path)
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="is a file"):
        sweep(BASE, GRID, backend="serial", prepare=_record, out=tmp_path / "file" / "s.csv")
    with pytest.raises(ParameterError, match="resume=True needs out="):
        sweep(BASE, GRID, backend="serial", prepare=_record, resume=True)
    assert CALLS == []


def test_cli_sweep_interrupted_then_resumed(tmp_path, monkeypatch, capsys) -> None:
    # runs of one world go in one lockstep batch: Ctrl-C while its third run is prepared
    worker = sys.modules["ptc_ndof.studies.sweep.worker"]
    real = worker._scenario
    calls = []

    def ctrl_c_on_third(task):
        calls.append(task.index)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(task)

    out = tmp_path / "sweep.csv"
    argv = [
        "sweep",
        "--param",
        "Tc=1,1.5",
        "--seeds",
        "2",
        "--duration",
        "0.1",
        "--backend",
        "serial",
        "--out",
        str(out),
        "--quiet",
    ]
    monkeypatch.setattr(worker, "_scenario", ctrl_c_on_third)
    assert cli.main(argv) == 130
    err = capsys.readouterr().err
    assert f"2 finished rows kept in {journal_path(out)}" in err and "--resume" in err
    monkeypatch.setattr(worker, "_scenario", lambda task: (calls.append(task.index), real(task))[1])
    assert cli.main([*argv, "--resume"]) == 0
    assert calls == [0, 1, 2, 2, 3]
    assert "4 runs, 0 failed" in capsys.readouterr().out
    assert len(SweepTable.read_csv(out)) == 4 and not journal_path(out).exists()


def test_cli_sweep_out_folder_fails_before_the_runs(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setattr(
        sys.modules["ptc_ndof.studies.sweep.backends"],
        "run_tasks",
        lambda tasks: pytest.fail("a run started"),
    )
    assert (
        cli.main(
            ["sweep", "--param", "Tc=1,2", "--backend", "serial", "--quiet", "--out", str(tmp_path)]
        )
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a folder" in err[0] and str(tmp_path) in err[0]
    assert cli.main(["sweep", "--param", "Tc=1,2", "--quiet", "--resume"]) == 2
    assert "--resume needs --out" in capsys.readouterr().err
