"""Tests of the plots (ptc_ndof.viz.plots), the figure suite (ptc_ndof.studies.figures) and
``ptc-ndof figures``. Runs are short (≤ 1 s simulated); the figures' content is checked through
the returned matplotlib objects, the files through their PNG signature."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ptc_ndof.cli import main
from ptc_ndof.errors import ParameterError, VisualizationError
from ptc_ndof.scenario import Scenario
from ptc_ndof.studies import figures
from ptc_ndof.viz import plots

PNG = b"\x89PNG\r\n\x1a\n"
TC = 0.6  # s, short enough to fall inside the 1 s runs


@pytest.fixture(scope="module")
def runs() -> dict:
    base = Scenario(duration=1.0, Tc=TC)
    return {
        "PTC-RLC": base.run(),
        "Baseline": base.with_params(controller="baseline").run(),
        "NTSMC": base.with_params(controller="ntsmc").run(),
    }


def _is_png(path: Path, min_bytes: int = 5_000) -> bool:
    return path.read_bytes()[:8] == PNG and path.stat().st_size > min_bytes


def _vlines(ax) -> list[float]:
    """x positions of the vertical lines (axvline) of an axes."""
    return [
        float(line.get_xdata()[0])
        for line in ax.get_lines()
        if len(set(np.ravel(line.get_xdata()))) == 1 and len(line.get_xdata()) == 2
    ]


def test_import_ptc_ndof_imports_neither_matplotlib_nor_meshcat():
    code = (
        "import sys, ptc_ndof, ptc_ndof.studies.figures; "
        "ptc_ndof.viz.save_html, ptc_ndof.viz.show; "
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'; "
        "assert 'meshcat' not in sys.modules, 'meshcat imported'"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(plots.__file__).parents[2])}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


def test_result_plot_is_a_quick_look(runs, tmp_path):
    result = runs["PTC-RLC"]
    fig = result.plot(tmp_path / "quick.png")
    assert _is_png(tmp_path / "quick.png")
    axes = fig.get_axes()
    assert len(axes) == result.n + 2  # tracking per joint, ‖e1‖, τ
    assert axes[result.n].get_yscale() == "log"
    assert TC in _vlines(axes[result.n])
    assert len(axes[-1].get_lines()) == result.n  # one torque trace per joint
    from ptc_ndof import viz

    assert viz.plot_result(result).get_axes()  # re-exported, no file written


def test_tracking_shows_reference_and_every_controller(runs, tmp_path):
    fig = plots.plot_tracking(runs, joint=1, path=tmp_path / "t.png")
    assert _is_png(tmp_path / "t.png")
    top = fig.get_axes()[0]
    labels = [line.get_label() for line in top.get_lines()]
    assert labels == ["reference", "PTC-RLC", "Baseline", "NTSMC"]
    angle = top.get_lines()[1].get_ydata()
    res = runs["PTC-RLC"]
    np.testing.assert_allclose(angle, res.q[:, 1])  # q_ref - e1 is the measured angle


def test_error_norm_is_log_with_Tc(runs, tmp_path):
    fig = plots.plot_error_norm(runs, tmp_path / "e.png")
    ax = fig.get_axes()[0]
    assert ax.get_yscale() == "log"
    assert TC in _vlines(ax)
    traces = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]
    assert len(traces) == 3
    assert min(np.min(line.get_ydata()) for line in traces) > 0  # no log(0)


def test_torques_have_full_and_zoom_panels_and_report_roughness(runs, tmp_path):
    fig = plots.plot_torques(runs, tmp_path / "tau.png", zoom=(0.8, 1.0))
    assert _is_png(tmp_path / "tau.png")
    axes = fig.get_axes()
    assert len(axes) == 2 * runs["PTC-RLC"].n
    zoom = axes[1].get_lines()[0].get_xdata()
    assert zoom.min() >= 0.8 and zoom.max() <= 1.0
    (legend,) = fig.legends
    texts = [t.get_text() for t in legend.get_texts()]
    assert len(texts) == 3 and all("TV" in t and "peak" in t for t in texts)
    # NTSMC switches: it is drawn behind the smooth controllers
    z = {
        line.get_label().split(":")[0]: line.get_zorder()
        for line in axes[0].get_lines()
        if not line.get_label().startswith("_")
    }
    assert z["NTSMC"] < z["PTC-RLC"]


def test_tc_sweep_draws_each_deadline(tmp_path):
    results = {tc: Scenario(duration=1.0, Tc=tc).run() for tc in (0.6, 0.9)}
    fig = plots.plot_tc_sweep(results, path=tmp_path / "tc.png")
    assert _is_png(tmp_path / "tc.png")
    top, bottom = fig.get_axes()
    assert sorted(_vlines(top)) == [0.6, 0.9] == sorted(_vlines(bottom))
    assert bottom.get_yscale() == "log"


def test_partial_runs_are_labelled(runs):
    partial = runs["PTC-RLC"].truncated(200)
    partial.meta["status"] = "interrupted"
    fig = plots.plot_joint_error({"PTC-RLC": partial})
    assert "interrupted at t = 0.20 s" in fig.get_axes()[0].get_lines()[0].get_label()


def test_plot_errors_are_visualization_errors(runs, tmp_path):
    with pytest.raises(VisualizationError, match="at least one"):
        plots.plot_error_norm({})
    with pytest.raises(VisualizationError, match="joint 5"):
        plots.plot_tracking(runs, joint=5)
    with pytest.raises(VisualizationError, match="empty"):
        plots.plot_error_norm({"x": runs["NTSMC"].truncated(0)})
    with pytest.raises(VisualizationError, match="not a Result"):
        plots.plot_error_norm({"x": 3})
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(VisualizationError, match="cannot write"):
        plots.plot_result(runs["NTSMC"], blocker / "sub" / "x.png")


def test_plan_covers_figures_3_to_10():
    plan = figures.figure_plan("two-link", duration=30.0)
    assert [f.name.split("_")[2] for f in plan.figures] == [f"{i:02d}" for i in range(3, 11)]
    assert all(f.name.startswith("fig_two-link_") for f in plan.figures)
    assert {plan.runs[k].controller for k in ("PTC-RLC", "Baseline", "NTSMC")} == {
        "ptc-rlc",
        "baseline",
        "ntsmc",
    }
    sweep = [s for k, s in plan.runs.items() if k.startswith("Tc = ")]
    assert [s.Tc for s in sweep] == [1.0, 1.5, 2.0]
    assert all(s.duration == figures.TC_SWEEP_DURATION for s in sweep)
    assert plan.runs["step · PTC-RLC"].reference == "step"
    assert plan.runs["high-frequency · PTC-RLC"].reference == "high-frequency"
    for spec in plan.figures:
        assert set(spec.runs) <= set(plan.runs)


def test_panda_plan_uses_the_default_gains_and_a_high_gain_baseline():
    plan = figures.figure_plan("panda", duration=5.0)
    assert plan.runs["PTC-RLC"].controller_params == {}  # the robot's default gains
    assert plan.runs[f"Baseline (k = {figures.NDOF_BASELINE_K:g})"].controller_params["k"] == 40
    assert all(f.name.startswith("fig_panda_") for f in plan.figures)
    assert figures.robot_slug("chain:6") == "chain6"
    assert figures.robot_slug("/x/my arm.urdf") == "myarm"
    with pytest.raises(ParameterError):
        figures.figure_plan("two-link", duration=0)


def test_interrupted_generation_keeps_the_figures_it_can_draw(monkeypatch, tmp_path):
    real_run, calls = Scenario.run, []

    def run(self, **kwargs):
        calls.append(self)
        if len(calls) == 4:  # Ctrl-C during the 4th run (the first extreme case)
            raise KeyboardInterrupt
        return real_run(self, **kwargs)

    monkeypatch.setattr(Scenario, "run", run)
    report = figures.generate(tmp_path, duration=0.3, progress=False)
    assert report.interrupted and len(calls) == 4
    assert [p.name.split("_")[2] for p in report.paths] == ["03", "04", "05", "06"]
    assert all(_is_png(p) for p in report.paths)
    assert len(report.skipped) == 4 and all(
        not (tmp_path / f"{n}.png").exists() for n in report.skipped
    )


def test_cli_figures_writes_the_full_set(tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["figures", "--out", str(out), "--duration", "0.6", "--quiet", "--dpi", "60"]) == 0
    files = sorted(p.name for p in out.glob("fig_two-link_*.png"))
    assert len(files) == 8 and files[0] == "fig_two-link_03_tracking_joint1.png"
    assert all(_is_png(out / f, 2_000) for f in files)
    printed = capsys.readouterr()
    assert printed.out.count("wrote ") == 8
    assert "two-link: Tc = 1 s" in printed.out and "ss_rms" in printed.out
    assert printed.err == ""  # --quiet: no progress bars
