"""The tuner loses nothing: every finished trial is journaled, a Ctrl-C'd or killed tune
resumes to the same best gains as an uninterrupted one, --out is checked before the first
trial and written all or nothing, two tunes cannot mix their files."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from ptc_ndof import Scenario, cli
from ptc_ndof.errors import OutputError, ParameterError
from ptc_ndof.studies.tune import journal_path, tune
from ptc_ndof.studies.tune.journal import TuneJournal

SHORT = Scenario(duration=1.2, Tc=1.0)
OPTIONS = {"trials": 6, "backend": "serial", "n_jobs": 2, "batch_size": 2, "seed": 7}


@pytest.fixture(scope="module")
def whole():
    return tune(SHORT, **OPTIONS)


def _stop_after(n: int):
    def progress(done, total, best):
        if done >= n:
            raise KeyboardInterrupt

    return progress


def _same(found, whole) -> None:
    assert found.params == whole.params and found.source == whole.source
    assert found.objective == whole.objective
    assert list(found.table["objective"].fillna(-1)) == list(whole.table["objective"].fillna(-1))


def test_ctrl_c_keeps_the_best_so_far_and_resume_finds_the_same_gains(whole, tmp_path) -> None:
    out = tmp_path / "tuned"
    part = tune(SHORT, **OPTIONS, out=out, progress=_stop_after(2))
    assert part.meta["status"] == "interrupted" and part.meta["trials_done"] == 2
    assert len(part.table) == 2 and part.objective <= part.default_objective
    assert not out.exists()  # the folder is only written for a complete tune
    lines = journal_path(out).read_text().splitlines()
    assert len(lines) == 1 + 1 + 2  # settings, defaults, two trials

    again = tune(SHORT, **OPTIONS, out=out, resume=True)
    assert again.meta["status"] == "complete" and again.meta["resumed"] == 2
    _same(again, whole)
    assert sorted(p.name for p in out.iterdir()) == ["convergence.png", "trials.csv", "tune.json"]
    assert not journal_path(out).exists()


def test_a_killed_tune_resumes_to_the_same_gains(whole, tmp_path) -> None:
    out = tmp_path / "tuned"
    script = textwrap.dedent(
        f"""
        import time
        from ptc_ndof import Scenario
        from ptc_ndof.studies.tune import tune

        def slow(done, total, best):
            if done >= 4:
                time.sleep(600)  # killed here

        tune(Scenario(duration=1.2, Tc=1.0), out={str(out)!r}, progress=slow, **{OPTIONS!r})
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script])
    journal = journal_path(out)
    try:
        for _ in range(1200):  # up to 2 min for the first 4 trials
            if journal.exists() and len(journal.read_text().splitlines()) >= 6:
                break
            time.sleep(0.1)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert len(journal.read_text().splitlines()) == 6
    again = tune(SHORT, **OPTIONS, out=out, resume=True)
    assert again.meta["resumed"] == 4
    _same(again, whole)


def test_a_cut_journal_line_is_run_again(whole, tmp_path) -> None:
    out = tmp_path / "tuned"
    tune(SHORT, **OPTIONS, out=out, progress=_stop_after(4))
    journal = journal_path(out)
    text = journal.read_text()
    journal.write_text(text[:-40])  # the last trial's line cut by a crash
    again = tune(SHORT, **OPTIONS, out=out, resume=True)
    assert again.meta["resumed"] == 3
    _same(again, whole)


def test_resume_with_other_settings_is_refused(tmp_path) -> None:
    out = tmp_path / "tuned"
    tune(SHORT, **OPTIONS, out=out, progress=_stop_after(2))
    with pytest.raises(ParameterError, match="tuned with seed = 7, this tune has 8"):
        tune(SHORT, **{**OPTIONS, "seed": 8}, out=out, resume=True)
    with pytest.raises(ParameterError, match="tuned with scenario"):
        tune(SHORT.with_params(duration=1.3), **OPTIONS, out=out, resume=True)
    with pytest.raises(ParameterError, match="resume=True needs out="):
        tune(SHORT, **OPTIONS, resume=True)


def test_a_second_tune_into_the_same_folder_is_refused(tmp_path) -> None:
    out = tmp_path / "tuned"
    with (
        TuneJournal(out, {"a": 1}, resume=False),
        pytest.raises(OutputError, match="another tune is writing"),
    ):
        tune(SHORT, **OPTIONS, out=out)


def test_out_is_checked_before_the_first_trial(tmp_path, monkeypatch) -> None:
    import ptc_ndof.studies.tune.trials as trials

    monkeypatch.setattr(trials, "evaluate", lambda job: pytest.fail("a trial ran"))
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="is an existing file"):
        tune(SHORT, **OPTIONS, out=tmp_path / "file")
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match=r"holds other files \(notes.txt\)"):
        tune(SHORT, **OPTIONS, out=tmp_path / "busy")
    locked = tmp_path / "ro"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if not os.access(locked, os.W_OK):  # root writes anywhere
            with pytest.raises(OutputError, match="not writable"):
                tune(SHORT, **OPTIONS, out=locked / "tuned")
    finally:
        locked.chmod(0o700)


def test_the_folder_is_written_all_or_nothing(tmp_path, monkeypatch) -> None:
    import ptc_ndof.studies.tune.plot as plot

    out = tmp_path / "tuned"
    first = tune(SHORT, **{**OPTIONS, "trials": 2}, out=out)
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(first.meta["written"]) == sorted(out.absolute() / n for n in before)

    def broken(found, path):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(plot, "plot_convergence", broken)
    with pytest.raises(OutputError, match="No space left") as info:
        tune(SHORT, **{**OPTIONS, "trials": 2, "seed": 1}, out=out)
    assert info.value.result.meta["trials_done"] == 2  # the result is not lost
    assert "--resume" in str(info.value) and journal_path(out).exists()
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # the earlier tune's
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_cli_ctrl_c_prints_the_best_so_far_and_resume_goes_on(tmp_path, monkeypatch, capsys):
    import ptc_ndof.studies.tune.trials as trials

    real, real_batch, calls = trials.evaluate, trials.evaluate_batch, []

    def counted(fn):  # the defaults' run (evaluate), then each one-trial batch
        def run(job, *rest):
            calls.append(job)
            if len(calls) == 4:
                raise KeyboardInterrupt
            return fn(job, *rest)

        return run

    out = tmp_path / "tuned"
    argv = ["tune", "--duration", "1.2", "--Tc", "1", "--trials", "4", "--backend", "serial"]
    argv += ["--n-jobs", "1", "--batch-size", "1", "--out", str(out), "--quiet"]
    monkeypatch.setattr(trials, "evaluate", counted(real))
    monkeypatch.setattr(trials, "evaluate_batch", counted(real_batch))
    assert cli.main(argv) == 130
    captured = capsys.readouterr()
    assert "2 of 4 trials (interrupted)" in captured.out and "params:" in captured.out
    assert "2 finished trials kept in" in captured.err and "--resume" in captured.err
    monkeypatch.setattr(trials, "evaluate", lambda job: (calls.append(job), real(job))[1])
    monkeypatch.setattr(
        trials, "evaluate_batch", lambda job, *r: (calls.append(job), real_batch(job, *r))[1]
    )
    assert cli.main([*argv, "--resume", "--json"]) == 0
    assert len(calls) == 6  # defaults + 2 trials, the interrupted one, then the last 2
    data = json.loads(capsys.readouterr().out)
    assert data["meta"]["resumed"] == 2 and data["meta"]["status"] == "complete"
    assert (out / "tune.json").is_file()


def test_killing_a_tune_ends_its_workers(tmp_path) -> None:
    out = tmp_path / "tuned"
    script = textwrap.dedent(
        f"""
        from ptc_ndof import Scenario
        from ptc_ndof.studies.tune import tune

        tune(Scenario(duration=5.0, Tc=1.0), trials=50, backend="processes", n_jobs=2,
             out={str(out)!r})
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script])
    try:
        workers: list[int] = []
        for _ in range(1200):  # the workers start with the defaults' run
            workers = _children(proc.pid)
            if workers and len(_lines(journal_path(out))) >= 2:  # the defaults ran
                break
            time.sleep(0.1)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert workers
    for _ in range(300):  # each worker checks its parent every second
        if not [pid for pid in workers if _alive(pid)]:
            break
        time.sleep(0.1)
    assert not [pid for pid in workers if _alive(pid)]


def _children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines() if path.exists() else []
