"""ptc_ndof.benchmark and ``ptc-ndof benchmark``: a tiny matrix (two-link, short runs) checked
by value, divergence as a row, serial = joblib, specs, atomic output, the figure, the CLI."""

from __future__ import annotations

import importlib.util
import json
import math

import pytest

import ptc_ndof
from ptc_ndof import metrics
from ptc_ndof.cli import main
from ptc_ndof.errors import MissingDependencyError, ParameterError, UnknownNameError
from ptc_ndof.studies.benchmark import AXES, METRIC_COLUMNS, benchmark, parse_specs, save_table
from ptc_ndof.studies.sweep import TIMINGS, SweepTable

ABSURD = "ctpd:kp=1e12:kd=1e9"  # diverges on the first step
TINY = dict(robots="two-link", controllers=f"ctpd,slotine-li,{ABSURD}", duration=0.5, Tc=0.25)
TIMING = {*TIMINGS, "rnea_us", "step_over_rnea"}


@pytest.fixture(scope="module")
def tiny() -> SweepTable:
    return benchmark(**TINY, backend="serial")


def test_one_row_per_cell_in_matrix_order(tiny):
    assert len(tiny) == 3
    assert tiny.params == AXES
    assert [r["controller"] for r in tiny.rows] == ["ctpd", "slotine-li", ABSURD]
    assert {(r["robot"], r["plant"], r["reference"], r["gains"]) for r in tiny.rows} == {
        ("two-link", "pinocchio", "sine", "default")
    }
    assert [r["run"] for r in tiny.rows] == [0, 1, 2]


def test_finite_metrics_equal_to_the_same_scenario_run_alone(tiny):
    for row in tiny.rows[:2]:
        assert row["status"] == "complete" and row["error"] is None
        assert all(math.isfinite(row[m]) for m in METRIC_COLUMNS), row
        alone = metrics.summary(
            ptc_ndof.Scenario(controller=row["controller"], duration=0.5, Tc=0.25).run()
        )
        for m in ("ss_rms", "e_max_after_Tc", "e_at_Tc", "torque_tv", "peak_torque"):
            assert row[m] == pytest.approx(alone[m], rel=1e-12, abs=0.0), m
        assert row["step_over_rnea"] == pytest.approx(row["us_per_step"] / row["rnea_us"])
    assert tiny.rows[0]["rnea_us"] == tiny.meta["rnea_us"]["two-link"] > 0


def test_slotine_li_beats_ctpd_with_the_same_gains_on_the_mismatch(tiny):
    ctpd, sl = tiny.rows[0], tiny.rows[1]
    assert sl["ss_rms"] < 0.5 * ctpd["ss_rms"]


def test_a_diverging_controller_is_a_row_with_time_and_joint(tiny):
    row = tiny.rows[2]
    assert row["status"] == "diverged"
    assert row["diverged_at"] == pytest.approx(1e-3)
    assert row["diverged_joint"] == 0 and row["diverged_what"] in ("q", "v", "tau")
    assert "diverged" in row["error"]
    assert math.isnan(row["ss_rms"]) and math.isnan(row["step_over_rnea"])
    assert tiny.failed == [row]


def test_serial_and_joblib_give_identical_metrics(tiny):
    par = benchmark(**TINY, backend="processes", n_jobs=2)
    assert par.meta["backend"] == "processes"
    for a, b in zip(tiny.rows, par.rows, strict=True):
        for key in set(a) - TIMING:
            if isinstance(a[key], float) and math.isnan(a[key]):
                assert math.isnan(b[key]), key
            else:
                assert a[key] == b[key], key


def test_mujoco_plant_and_extra_physics():
    table = benchmark(
        robots="two-link",
        controllers="ctpd",
        plants="pinocchio,mujoco,mujoco:damping=0.5,armature=0.01",
        duration=0.3,
        backend="serial",
    )
    pin_row, mj, damped = table.rows
    assert damped["plant"] == "mujoco:damping=0.5:armature=0.01"
    assert mj["ss_rms"] == pytest.approx(pin_row["ss_rms"], rel=1e-9)  # same physics
    assert abs(damped["ss_rms"] - pin_row["ss_rms"]) > 1e-3  # unmodelled damping shows


def test_specs_parse_options_and_per_joint_values():
    (a, b) = parse_specs("ctpd:kp=400:kd=40/30, ntsmc", "controller")
    assert (a.name, a.options, a.label) == (
        "ctpd",
        {"kp": 400.0, "kd": [40.0, 30.0]},
        "ctpd:kp=400:kd=40/30",
    )
    assert (b.name, b.options) == ("ntsmc", {})
    (p,) = parse_specs(["mujoco:damping=0.5", "armature=0.01"], "plant")
    assert p.options == {"damping": 0.5, "armature": 0.01}


@pytest.mark.parametrize(
    ("specs", "kind", "error", "words"),
    [
        ("ctpd,pid", "controller", UnknownNameError, "unknown controller 'pid'"),
        ("ctpd:kq=1", "controller", ParameterError, "'kq' is not a parameter of ctpd"),
        ("ctpd:kp", "controller", ParameterError, "not OPTION=VALUE"),
        ("ctpd,ctpd", "controller", ParameterError, "listed twice"),
        ("bullet", "plant", UnknownNameError, "unknown plant 'bullet'"),
        ("mujoco:dampin=1", "plant", ParameterError, "'dampin' is not a parameter"),
        ("", "plant", ParameterError, "no plant given"),
    ],
)
def test_bad_specs(specs, kind, error, words):
    with pytest.raises(error, match=words):
        parse_specs(specs, kind)


def test_bad_robot_reference_backend():
    with pytest.raises(UnknownNameError):
        benchmark(robots="no-such-robot", controllers="ctpd", duration=0.1, backend="serial")
    with pytest.raises(UnknownNameError, match="unknown reference"):
        benchmark(robots="two-link", references="square", duration=0.1, backend="serial")
    with pytest.raises(UnknownNameError, match="unknown backend"):
        benchmark(robots="two-link", duration=0.1, backend="threads")


@pytest.mark.skipif(
    importlib.util.find_spec("ptc_ndof.studies.tune") is not None, reason="the tuner exists"
)
def test_tuned_without_the_tuner_says_so():
    with pytest.raises(MissingDependencyError, match="tuner"):
        benchmark(robots="two-link", controllers="ctpd", duration=0.1, tuned=True)


@pytest.mark.skipif(
    importlib.util.find_spec("ptc_ndof.studies.tune") is None
    or importlib.util.find_spec("optuna") is None,
    reason="no tuner",
)
def test_tuned_gains_are_a_second_row_per_controller():
    table = benchmark(
        robots="two-link",
        controllers="ctpd",
        duration=1.0,
        Tc=0.5,
        tuned=True,
        trials=2,
        backend="serial",
    )
    assert [(r["controller"], r["gains"]) for r in table.rows] == [
        ("ctpd", "default"),
        ("ctpd", "tuned"),
    ]
    assert all(r["status"] == "complete" and math.isfinite(r["ss_rms"]) for r in table.rows)
    assert table.meta["trials"] == 2


def test_save_is_atomic_and_reads_back(tiny, tmp_path):
    path = save_table(tiny, tmp_path / "sub" / "bench.csv")
    assert [p.name for p in path.parent.iterdir()] == ["bench.csv"]  # no temp file left
    back = SweepTable.read_csv(path)
    assert [r["controller"] for r in back.rows] == [r["controller"] for r in tiny.rows]
    assert back.rows[0]["ss_rms"] == tiny.rows[0]["ss_rms"]
    assert back.rows[2]["diverged_joint"] == 0
    if importlib.util.find_spec("pyarrow") is None:
        with pytest.raises(MissingDependencyError, match="pyarrow"):
            save_table(tiny, tmp_path / "bench.parquet")
        assert not (tmp_path / "bench.parquet").exists()


def test_figure_one_panel_per_robot(tiny, tmp_path):
    other = [{**r, "robot": "panda"} for r in tiny.rows]
    fig = ptc_ndof.benchmark_figure(SweepTable(tiny.rows + other, AXES), tmp_path / "b.png")
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title().split()[0] for ax in panels] == ["two-link", "panda"]
    assert all(ax.get_xscale() == ax.get_yscale() == "log" for ax in panels)
    assert len(panels[0].collections) == 2  # the diverged run is listed, not drawn
    assert "diverged" in " ".join(t.get_text() for t in panels[0].texts)
    assert (tmp_path / "b.png").stat().st_size > 10_000


CLI = [
    "benchmark",
    "--robots",
    "two-link",
    "--controllers",
    "ctpd,ntsmc",
    "--duration",
    "0.3",
    "--backend",
    "serial",
]


def test_cli_json(capsys):
    assert main([*CLI, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["controller"] for r in rows] == ["ctpd", "ntsmc"]
    assert {*AXES, "status", *METRIC_COLUMNS, "diverged_at"} <= set(rows[0])
    assert all(isinstance(r["ss_rms"], float) and r["ss_rms"] > 0 for r in rows)


def test_cli_table_out_and_figure(capsys, tmp_path):
    out, fig = tmp_path / "b.csv", tmp_path / "b.png"
    assert main([*CLI, "--quiet", "--markdown", "--out", str(out), "--figure", str(fig)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("| robot | controller | status | ss_rms [rad]")
    assert "| two-link | ntsmc | complete |" in text
    assert "one pin.rnea: two-link" in text
    assert out.is_file() and fig.is_file()


@pytest.mark.parametrize(
    ("flag", "value", "words"),
    [
        ("--controllers", "ctpd,pid", "unknown controller 'pid'"),
        ("--robots", "no-such-robot", "no-such-robot"),
        ("--plants", "bullet", "unknown plant 'bullet'"),
        ("--plants", "mujoco:dampin=1", "'dampin' is not a parameter"),
    ],
)
def test_cli_bad_inputs_one_line_exit_2(capsys, flag, value, words):
    args = [a for a in CLI if a not in ("--robots", "two-link")] if flag == "--robots" else CLI
    assert main([*args, "--quiet", flag, value]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("ptc-ndof: error:") and words in err
