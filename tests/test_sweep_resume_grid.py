"""A resumed sweep keeps every earlier row or refuses to start (naming what differs);
malformed journal rows are rerun and counted, never carried into the table; a hung user
callable is a failed row naming it."""

from __future__ import annotations

import time

import pytest

from ptc_ndof import cli
from ptc_ndof.errors import ParameterError
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies.sweep import SweepTable, journal_path, sweep

BASE = Scenario(duration=0.05, controller="ctpd")


def _sweep(out, grid, **kw):
    return sweep(BASE, grid, backend="serial", out=out, **kw)


def _ks(table):
    return [row["kp"] for row in table.rows]


def test_resume_with_a_grid_missing_earlier_values_is_refused(tmp_path) -> None:
    out = tmp_path / "t.csv"
    _sweep(out, {"kp": [5, 10, 20]})
    before = out.read_text()
    with pytest.raises(ParameterError, match=r"2 of its finished rows are not runs") as info:
        _sweep(out, {"kp": [5, 40]}, resume=True)
    assert "kp=10" in str(info.value) and "kp=20" in str(info.value)
    assert len(str(info.value).splitlines()) == 1
    assert out.read_text() == before and not journal_path(out).exists()


def test_resume_with_other_grid_keys_is_refused(tmp_path) -> None:
    out = tmp_path / "t.csv"
    _sweep(out, {"kp": [5, 10, 20]})
    with pytest.raises(ParameterError, match="its rows sweep kp, this sweep kd"):
        _sweep(out, {"kd": [1, 2]}, resume=True)
    assert len(SweepTable.read_csv(out)) == 3


def test_resume_with_a_larger_grid_keeps_every_earlier_row(tmp_path) -> None:
    out = tmp_path / "t.csv"
    first = _sweep(out, {"kp": [5, 10, 20]})
    table = _sweep(out, {"kp": [5, 10, 20, 40]}, resume=True)
    assert _ks(table) == [5, 10, 20, 40] and table.meta["resumed"] == 3
    assert [r["wall_time"] for r in table.rows[:3]] == [r["wall_time"] for r in first.rows]


def test_resume_from_a_file_that_is_no_sweep_table_is_refused(tmp_path) -> None:
    out = tmp_path / "t.csv"
    out.write_text("name,value\nx,1\n")
    with pytest.raises(ParameterError, match="not a sweep table"):
        _sweep(out, {"kp": [5]}, resume=True)
    assert out.read_text() == "name,value\nx,1\n"


@pytest.mark.parametrize(
    ("column", "bad"),
    [
        ("status", "exploded"),
        ("run", "-1"),
        ("seed", "zero"),
        ("ss_rms", "abc"),
        ("run", "1.5"),
    ],
)
def test_malformed_journal_rows_are_rerun_and_counted(tmp_path, column, bad) -> None:
    out = tmp_path / "t.csv"
    _sweep(out, {"kp": [5, 10, 20]})
    journal = journal_path(out)
    out.rename(journal)  # as if the sweep had been killed before writing the table
    header, *lines = journal.read_text().splitlines()
    cells = lines[1].split(",")
    cells[header.split(",").index(column)] = bad
    lines[1] = ",".join(cells)
    journal.write_text("\n".join([header, *lines]) + "\n")
    table = _sweep(out, {"kp": [5, 10, 20]}, resume=True)
    assert table.meta["malformed"] == 1 and table.meta["resumed"] == 2
    assert {r["status"] for r in table.rows} == {"complete"}
    assert _ks(table) == [5, 10, 20] and [r["run"] for r in table.rows] == [0, 1, 2]
    assert bad not in out.read_text().split(",")


def test_a_cut_line_is_counted_as_malformed(tmp_path) -> None:
    out = tmp_path / "t.csv"
    _sweep(out, {"kp": [5, 10]})
    journal = journal_path(out)
    text = out.read_text()
    out.unlink()
    journal.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 6])
    table = _sweep(out, {"kp": [5, 10]}, resume=True)
    assert table.meta["malformed"] == 1 and table.meta["resumed"] == 1


def test_cli_resume_mismatch_is_one_line_and_exit_2(tmp_path, capsys) -> None:
    out = tmp_path / "t.csv"
    argv = ["sweep", "--controller", "ctpd", "--duration", "0.05", "--backend", "serial"]
    assert cli.main([*argv, "--param", "kp=5,10,20", "--out", str(out), "--quiet"]) == 0
    capsys.readouterr()
    assert cli.main([*argv, "--param", "kp=5,40", "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not runs of this sweep" in err[0] and len(err[0]) < 400
    assert len(SweepTable.read_csv(out)) == 3


SLEEPS: list[float] = []


def sleepy(t, q, v):
    if t > 0.01:
        time.sleep(60)
    return 0.0 * v


def test_a_hung_disturbance_is_a_failed_row_naming_it() -> None:
    table = sweep(
        Scenario(duration=0.05, controller="ctpd", disturbance=sleepy),
        {"kp": [5, 10]},
        backend="serial",
        time_limit=0.5,
    )
    assert [r["status"] for r in table.rows] == ["error", "error"]
    error = table.rows[0]["error"]
    assert "disturbance" in error and "sleepy" in error and "0.5 s" in error
    assert len(error) < 600
