"""Atomic writes (no data loss): concurrent writers, a full disk, Ctrl-C while saving and
a failing figure leave the previous file (or one complete new one) and no temporary file;
check_writable refuses unusable outputs before any work."""

from __future__ import annotations

import errno
import multiprocessing
import os
import stat
import sys

import numpy as np
import pytest

from ptc_ndof.errors import OutputError, PtcError, VisualizationError
from ptc_ndof.simulation.result import ARRAYS, Result
from ptc_ndof.studies.sweep import SweepTable
from ptc_ndof.support.atomic import atomic_write, check_writable, write_text


def _result(seed: int, steps: int = 40_000) -> Result:
    """A result of random (incompressible) arrays: saving it takes a while."""
    rng = np.random.default_rng(seed)
    arrays = {name: rng.standard_normal((steps, 2)) for name in ARRAYS}
    for name in ("t", "J_hat", "step_time"):
        arrays[name] = arrays[name][:, 0].copy()
    return Result(**arrays, meta={"seed": seed, "status": "complete"})


def _save_many(seed: int, path: str, start: multiprocessing.synchronize.Barrier) -> None:
    result = _result(seed)
    start.wait()
    for _ in range(4):
        result.save(path)


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


def test_two_concurrent_writers_leave_one_complete_file(tmp_path) -> None:
    path = tmp_path / "ptc-rlc.npz"
    ctx = multiprocessing.get_context("fork")
    start = ctx.Barrier(2)
    procs = [ctx.Process(target=_save_many, args=(seed, str(path), start)) for seed in (1, 2)]
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join(120)
        assert proc.exitcode == 0
    loaded = Result.load(path)
    assert loaded.meta["seed"] in (1, 2)
    assert loaded.equals(_result(loaded.meta["seed"]))
    assert _leftovers(tmp_path) == []


def test_a_full_disk_keeps_the_previous_result_and_names_the_file(tmp_path, monkeypatch) -> None:
    path = tmp_path / "run.npz"
    old = _result(1, steps=100)
    old.save(path)
    real = np.savez_compressed

    def full_disk(file, **arrays):
        real(file, **{k: arrays[k] for k in list(arrays)[:3]})  # a truncated file, then…
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(np, "savez_compressed", full_disk)
    with pytest.raises(OutputError, match="No space left") as info:
        _result(2, steps=100).save(path)
    assert str(path) in str(info.value) and "disk is full" in str(info.value)
    assert isinstance(info.value, PtcError) and isinstance(info.value, OSError)
    assert Result.load(path).equals(old)
    assert _leftovers(tmp_path) == []


def test_ctrl_c_while_saving_keeps_the_previous_result(tmp_path, monkeypatch) -> None:
    path = tmp_path / "run.npz"
    old = _result(1, steps=100)
    old.save(path)
    real = np.savez_compressed

    def interrupted(file, **arrays):
        real(file, **{k: arrays[k] for k in list(arrays)[:2]})
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez_compressed", interrupted)
    with pytest.raises(KeyboardInterrupt):
        _result(2, steps=100).save(path)
    assert Result.load(path).equals(old)
    assert _leftovers(tmp_path) == []


def test_a_failing_table_write_keeps_the_previous_csv(tmp_path, monkeypatch) -> None:
    rows = [
        {"run": i, "Tc": 1.0 + i, "seed": 0, "status": "complete", "ss_rms": 0.1 * i}
        for i in range(5)
    ]
    path = SweepTable(rows, ("Tc",)).to_csv(tmp_path / "sweep.csv")
    before = path.read_bytes()
    calls = []

    def cell(value):
        calls.append(value)
        if len(calls) > 12:
            raise OSError(errno.ENOSPC, "No space left on device")
        return str(value)

    monkeypatch.setattr(sys.modules["ptc_ndof.studies.sweep.table"], "csv_cell", cell)
    with pytest.raises(OutputError, match=r"sweep\.csv"):
        SweepTable(rows[:3] * 3, ("Tc",)).to_csv(path)
    assert path.read_bytes() == before
    assert _leftovers(tmp_path) == []


def test_a_failing_figure_keeps_the_previous_png(tmp_path) -> None:
    from matplotlib.figure import Figure

    from ptc_ndof.viz.plots import save_figure

    fig = Figure()
    fig.subplots().plot([0, 1], [0, 1])
    path = tmp_path / "fig.png"
    save_figure(fig, path)
    before = path.read_bytes()
    assert before[:4] == b"\x89PNG"

    def broken(fname, **kw):
        open(fname, "wb").write(b"\x89PNG half")
        raise OSError(errno.EIO, "Input/output error")

    fig.savefig = broken
    with pytest.raises(VisualizationError, match=r"fig\.png"):
        save_figure(fig, path)
    assert path.read_bytes() == before
    assert _leftovers(tmp_path) == []


def test_atomic_write_keeps_the_suffix_mode_and_reraises_other_errors(tmp_path) -> None:
    seen = []
    path = atomic_write(
        tmp_path / "a" / "b.json", lambda tmp: (seen.append(tmp), tmp.write_text("{}"))
    )
    assert path.read_text() == "{}" and seen[0].suffix == ".json"
    assert seen[0].parent == path.parent and not seen[0].exists()
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask  # not mkstemp's 0o600
    with pytest.raises(ZeroDivisionError):
        atomic_write(path, lambda tmp: (tmp.write_text("half"), 1 / 0))
    assert path.read_text() == "{}"
    assert write_text(path, "[1]").read_text() == "[1]"
    with pytest.raises(OutputError, match="is a folder"):
        write_text(tmp_path, "x")
    assert _leftovers(tmp_path / "a") == []


def test_check_writable_refuses_unusable_outputs_and_creates_nothing(tmp_path) -> None:
    afile = tmp_path / "afile"
    afile.write_text("x")
    with pytest.raises(OutputError, match="existing file, not a folder"):
        check_writable(afile, "--out folder", folder=True)
    with pytest.raises(OutputError, match=r"afile' is a file, not a folder"):
        check_writable(afile / "sub", "--out folder", folder=True)
    with pytest.raises(OutputError, match="is a folder; give a file name"):
        check_writable(tmp_path, "sweep table")
    deep = tmp_path / "new" / "deeper"
    assert check_writable(deep, "--out folder", folder=True) == deep
    assert check_writable(deep / "t.csv", "sweep table") == deep / "t.csv"
    assert not (tmp_path / "new").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_check_writable_refuses_a_read_only_folder(tmp_path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="not writable"):
            check_writable(ro / "out", "--out folder", folder=True)
    finally:
        ro.chmod(0o755)
