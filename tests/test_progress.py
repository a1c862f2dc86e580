"""Progress bars stay silent off a terminal; Ctrl-C mid-run returns the partial Result."""

from __future__ import annotations

import importlib
import io

import numpy as np
import pytest

from ptc_ndof.cli import main
from ptc_ndof.scenario import Scenario
from ptc_ndof.support import progress

# ``ptc_ndof.simulate`` is also the name of the function exported by the package.
simulate = importlib.import_module("ptc_ndof.simulation.loop")


class _FakeTTY(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(
    ("ci", "tty", "enabled", "shown"),
    [
        (None, True, None, True),  # interactive terminal
        ("true", True, None, False),  # CI set
        (None, False, None, False),  # stderr redirected
        ("true", False, True, True),  # explicitly on
        (None, True, False, False),  # explicitly off (--quiet)
    ],
)
def test_progress_only_on_an_interactive_terminal(monkeypatch, ci, tty, enabled, shown):
    if ci is None:
        monkeypatch.delenv("CI", raising=False)
    else:
        monkeypatch.setenv("CI", ci)
    stream = _FakeTTY() if tty else io.StringIO()
    monkeypatch.setattr("sys.stderr", stream)
    assert progress.progress_enabled(enabled) is shown
    bar = progress.progress_bar(3, enabled)
    assert (bar is not None) is shown
    sim_bar = simulate._progress(10, enabled)
    assert (sim_bar is not None) is shown
    for b in (bar, sim_bar):
        if b is not None:
            b.close()
    if not shown:
        assert stream.getvalue() == ""


def test_run_and_compare_print_no_bar_when_not_a_tty(capsys, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    assert main(["run", "--duration", "0.2", "--json"]) == 0
    assert (
        main(
            [
                "compare",
                "--duration",
                "0.2",
                "--json",
                "--no-figures",
                "--controllers",
                "ptc-rlc,ntsmc",
            ]
        )
        == 0
    )
    err = capsys.readouterr().err
    assert "it/s" not in err and "step/s" not in err and "%|" not in err


def test_quiet_silences_the_bar_on_a_terminal(capsys, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    fake = _FakeTTY()
    monkeypatch.setattr("sys.stderr", fake)
    assert main(["run", "--duration", "0.2", "--json", "--quiet"]) == 0
    assert fake.getvalue() == ""
    assert main(["run", "--duration", "0.2", "--json"]) == 0
    assert "step" in fake.getvalue()  # the bar is drawn on a terminal without --quiet


def test_keyboard_interrupt_mid_run_returns_the_partial_result():
    built = Scenario(duration=1.0).build()
    inner, calls = built.controller.step, []

    def step(*args):
        calls.append(1)
        if len(calls) == 300:
            raise KeyboardInterrupt
        return inner(*args)

    built.controller.step = step
    result = simulate.simulate(
        built.controller,
        built.plant,
        built.reference,
        duration=1.0,
        q0=built.q0,
        v0=built.v0,
        meta={"robot": "two-link"},
    )
    assert result.meta["status"] == "interrupted"
    assert result.meta["steps"] == 299 == result.t.size
    for name in ("q", "v", "tau", "q_ref", "e1", "s", "l_hat", "bellman", "step_time"):
        assert getattr(result, name).shape[0] == 299, name
    assert np.all(np.isfinite(result.tau)) and np.any(result.tau != 0)
    assert result.t[-1] == pytest.approx(0.298)


def test_cli_saves_the_partial_run_after_ctrl_c(monkeypatch, tmp_path, capsys):
    from ptc_ndof.simulation.result import Result

    real_run = Scenario.run

    def interrupted_run(self, **kwargs):
        return real_run(self, **kwargs).truncated(50)

    def run(self, **kwargs):
        result = interrupted_run(self, **kwargs)
        result.meta["status"] = "interrupted"
        return result

    monkeypatch.setattr(Scenario, "run", run)
    assert (
        main(["compare", "--duration", "0.2", "--quiet", "--no-figures", "--out", str(tmp_path)])
        == 0
    )
    assert "interrupted during ptc-rlc" in capsys.readouterr().err
    saved = Result.load(tmp_path / "ptc-rlc.npz")
    assert saved.meta["status"] == "interrupted" and saved.t.size == 50
    assert not (tmp_path / "baseline.npz").exists()  # compare stops after Ctrl-C


def test_run_counter_counts_failed_runs(monkeypatch):
    from ptc_ndof.support import progress

    monkeypatch.setattr("sys.stderr", open("/dev/null", "w"))
    callback, bar = progress.run_counter(3, True)
    callback(1, 3, {"status": "complete"})
    callback(2, 3, {"status": "error"})
    assert bar.n == 2 and "1 failed" in bar.postfix
    bar.close()
    assert progress.run_counter(3, False) == (None, None)
