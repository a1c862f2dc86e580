"""The CLI loses no result: an unusable --out is refused before the
simulation, the metrics are printed even when saving fails, compare goes on after a diverging
controller, and an interrupted run is saved as a partial file and exits 130."""

from __future__ import annotations

import errno

import pytest

from ptc_ndof.cli import main
from ptc_ndof.errors import OutputError
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.result import Result


@pytest.fixture()
def no_simulation(monkeypatch):
    def run(self, **kwargs):
        pytest.fail("the simulation started before --out was checked")

    monkeypatch.setattr(Scenario, "run", run)


@pytest.mark.parametrize("command", [["run"], ["compare", "--no-figures"]])
def test_an_out_that_is_a_file_is_refused_before_the_run(
    command, tmp_path, capsys, no_simulation
) -> None:
    afile = tmp_path / "afile"
    afile.write_text("precious")
    for out in (afile, afile / "sub"):
        assert main([*command, "--quiet", "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(out) in err[0] and "file" in err[0], err
    assert afile.read_text() == "precious"


def test_compare_figures_folder_is_checked_before_the_runs(tmp_path, capsys, no_simulation) -> None:
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["compare", "--quiet", "--figures", str(afile)]) == 2
    assert "--figures folder" in capsys.readouterr().err


def test_study_out_is_checked_before_the_runs(tmp_path, capsys, monkeypatch) -> None:
    import ptc_ndof.cli.batch as batch

    def run_study(name, out, seeds=range(1), **kwargs):
        pytest.fail("a study ran")

    monkeypatch.setattr(batch, "run_study", run_study)
    afile = tmp_path / "afile"
    afile.write_text("x")
    assert main(["study", "tc", "--quiet", "--out", str(afile)]) == 2
    assert "existing file, not a folder" in capsys.readouterr().err


def test_the_metrics_are_printed_when_the_result_cannot_be_saved(
    tmp_path, capsys, monkeypatch
) -> None:
    def full_disk(self, path):
        raise OutputError(f"cannot write the result {str(path)!r}: No space left on device")

    monkeypatch.setattr(Result, "save", full_disk)
    assert main(["run", "--quiet", "--duration", "0.2", "--out", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert "ss_rms [rad]" in captured.out and "status complete" in captured.out
    assert "No space left on device" in captured.err and "ptc-rlc.npz" in captured.err


def test_a_real_disk_error_names_the_file_and_keeps_the_old_result(
    tmp_path, capsys, monkeypatch
) -> None:
    assert main(["run", "--quiet", "--duration", "0.2", "--json", "--out", str(tmp_path)]) == 0
    old = Result.load(tmp_path / "ptc-rlc.npz")
    import numpy as np

    def full_disk(file, **arrays):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savez_compressed", full_disk)
    capsys.readouterr()
    assert main(["run", "--quiet", "--duration", "0.3", "--json", "--out", str(tmp_path)]) == 2
    captured = capsys.readouterr()
    assert '"ss_rms"' in captured.out  # the metrics, before the error
    assert str(tmp_path / "ptc-rlc.npz") in captured.err
    assert Result.load(tmp_path / "ptc-rlc.npz").equals(old)


def test_compare_goes_on_after_a_diverging_controller(tmp_path, capsys) -> None:
    argv = [
        "compare",
        "--quiet",
        "--no-figures",
        "--duration",
        "0.2",
        "--controllers",
        "ptc-rlc,ntsmc",
        "--param",
        "k=1e4",
        "--param",
        "eps=1e-3",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.out.splitlines()
    assert "ptc-rlc" in lines[1] and "ntsmc" in lines[1]
    status = next(line for line in lines if line.startswith("status"))
    assert status.split()[1:] == ["diverged", "complete"]
    assert "ptc-rlc: simulation diverged at t = " in captured.err
    assert "ptc-rlc diverged" in captured.err
    assert Result.load(tmp_path / "ptc-rlc_partial.npz").meta["status"] == "diverged"
    assert Result.load(tmp_path / "ntsmc.npz").meta["status"] == "complete"


def test_compare_json_has_every_controller_with_its_status(capsys) -> None:
    argv = [
        "compare",
        "--quiet",
        "--no-figures",
        "--json",
        "--duration",
        "0.2",
        "--controllers",
        "baseline,ntsmc",
        "--param",
        "k=1e4",
        "--param",
        "eps=1e-3",
    ]
    import json

    assert main(argv) == 2
    out = json.loads(capsys.readouterr().out)
    assert [(n, r["status"]) for n, r in out.items()] == [
        ("baseline", "diverged"),
        ("ntsmc", "complete"),
    ]


def test_an_interrupted_run_is_saved_as_partial_and_exits_130(
    tmp_path, capsys, monkeypatch
) -> None:
    assert main(["run", "--quiet", "--duration", "0.2", "--out", str(tmp_path)]) == 0
    good = Result.load(tmp_path / "ptc-rlc.npz")
    real_run = Scenario.run

    def ctrl_c(self, **kwargs):  # what simulate returns after a Ctrl-C in the loop
        result = real_run(self, **kwargs).truncated(50)
        result.meta["status"] = "interrupted"
        return result

    monkeypatch.setattr(Scenario, "run", ctrl_c)
    capsys.readouterr()
    assert main(["run", "--quiet", "--duration", "0.2", "--out", str(tmp_path)]) == 130
    captured = capsys.readouterr()
    assert "status interrupted" in captured.out and "ss_rms [rad]" in captured.out
    assert "interrupted at t = 0.049 s" in captured.err
    assert str(tmp_path / "ptc-rlc_partial.npz") in captured.err
    partial = Result.load(tmp_path / "ptc-rlc_partial.npz")
    assert partial.meta["status"] == "interrupted" and partial.t.size == 50
    assert Result.load(tmp_path / "ptc-rlc.npz").equals(good)  # the complete run is kept


@pytest.mark.parametrize("command", [["figures", "--out"], ["view", "--html"]])
def test_figures_and_view_outputs_are_checked_before_the_run(
    command, tmp_path, capsys, no_simulation, monkeypatch
) -> None:
    import functools

    import ptc_ndof.studies.figures as figures

    @functools.wraps(figures.generate)  # the same signature: --help reads its defaults
    def generate(*args, **kwargs):
        pytest.fail("figures started")

    monkeypatch.setattr(figures, "generate", generate)
    target = tmp_path / "afile" if command[0] == "figures" else tmp_path
    (tmp_path / "afile").write_text("x")
    assert main([command[0], "--quiet", command[1], str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(target) in err[0], err
