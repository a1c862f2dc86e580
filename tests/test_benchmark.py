"""ptc_ndof.benchmark and ``ptc-ndof benchmark``: a tiny matrix (two-link, short runs) checked
by value, divergence as a row, serial = joblib, specs, atomic output, the figure, the CLI; the
tuned, ablation and held-out rows of a cell; every class tuned alike on the Panda."""

from __future__ import annotations

import importlib.util
import itertools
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
TINY = dict(
    robots="two-link",
    controllers=f"ctpd,slotine-li,{ABSURD}",
    duration=0.5,
    Tc=0.25,
    gains="default",
    held_out=None,
    ablations=False,
)
TIMING = {*TIMINGS, "rnea_us", "step_over_rnea"}


@pytest.fixture(scope="module")
def tiny() -> SweepTable:
    return benchmark(**TINY, backend="serial")


def test_one_row_per_cell_in_matrix_order(tiny):
    assert len(tiny) == 3
    assert tiny.params == AXES
    assert [r["controller"] for r in tiny.rows] == ["ctpd", "slotine-li", ABSURD]
    assert {
        (r["robot"], r["plant"], r["reference"], r["gains"], r["check"]) for r in tiny.rows
    } == {("two-link", "pinocchio", "sine", "default", "tuned-on")}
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
        gains="default",
        held_out=None,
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
    with pytest.raises(UnknownNameError, match="unknown gain set 'best'"):
        benchmark(robots="two-link", duration=0.1, gains="default,best", backend="serial")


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
    "--gains",
    "default",
    "--no-held-out",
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


needs_optuna = pytest.mark.skipif(importlib.util.find_spec("optuna") is None, reason="no Optuna")
CELL = dict(duration=1.0, Tc=0.5)


def _row(table: SweepTable, controller: str, gains: str, check: str = "tuned-on") -> dict:
    (row,) = [
        r
        for r in table.rows
        if (r["controller"], r["gains"], r["check"]) == (controller, gains, check)
    ]
    return row


@pytest.fixture(scope="module")
def cells() -> SweepTable:
    return benchmark(
        robots="two-link", controllers="ptc-rlc,slotine-li,ctpd", trials=2, backend="serial", **CELL
    )


@needs_optuna
def test_a_cell_gives_default_tuned_ablation_and_held_out_rows(cells):
    keys = [(r["controller"], r["gains"], r["check"]) for r in cells.rows]
    on, out = "tuned-on", "held-out"
    assert keys == [
        ("ptc-rlc", "default", on),
        ("ptc-rlc", "default:actor=false", on),
        ("ptc-rlc", "tuned", on),
        ("ptc-rlc", "tuned:actor=false", on),
        ("ptc-rlc", "default", out),
        ("ptc-rlc", "tuned", out),
        ("slotine-li", "default", on),
        ("slotine-li", "default:gamma=0", on),
        ("slotine-li", "tuned", on),
        ("slotine-li", "tuned:gamma=0", on),
        ("slotine-li", "default", out),
        ("slotine-li", "tuned", out),
        ("ctpd", "default", on),
        ("ctpd", "tuned", on),
        ("ctpd", "default", out),
        ("ctpd", "tuned", out),
    ]
    assert all(r["status"] == "complete" for r in cells.rows)
    assert cells.meta["trials"] == 2 and cells.meta["objective"] == "trade-off"
    assert "min-jerk, seed 1" in cells.meta["held_out"]


@needs_optuna
def test_every_row_is_the_scenario_it_names(cells):
    """The tuned gains (in the row), the same gains with the Actor off, and the held-out run
    (min-jerk, seed + 1, sensor noise) give the row's numbers when run alone."""
    tuned = _row(cells, "ptc-rlc", "tuned")
    params = json.loads(tuned["tuned_params"])
    base = ptc_ndof.Scenario(**CELL, controller_params=params)
    noisy = {"noise_q": 1e-4, "noise_v": 1e-2}
    for row, scenario in (
        (tuned, base),
        (_row(cells, "ptc-rlc", "tuned:actor=false"), base.with_params(actor=False)),
        (
            _row(cells, "ptc-rlc", "tuned", "held-out"),
            base.with_params(reference="min-jerk", seed=1, plant=noisy),
        ),
    ):
        alone = metrics.summary(scenario.run())
        assert row["ss_rms"] == pytest.approx(alone["ss_rms"], rel=1e-12), row["gains"]
    frozen = _row(cells, "slotine-li", "default:gamma=0")
    alone = ptc_ndof.Scenario(**CELL, controller="slotine-li", controller_params={"gamma": 0.0})
    assert frozen["ss_rms"] == pytest.approx(metrics.summary(alone.run())["ss_rms"], rel=1e-12)


@needs_optuna
def test_findings_are_sentences_with_the_tables_numbers(cells):
    from ptc_ndof.studies.benchmark import findings

    lines = findings(cells)
    ranking = [line for line in lines if "tuned gains, ss_rms [rad] (torque TV" in line]
    assert len(ranking) == 1
    for name in ("ptc-rlc", "slotine-li", "ctpd"):
        value = _row(cells, name, "tuned")["ss_rms"]
        assert f"{value:.3g}" in ranking[0]
    assert any("the Actor off" in line for line in lines)
    assert any("with Γ = 0" in line and "adaptation" not in line for line in lines)
    assert any("the feedback structure" in line for line in lines)
    assert any(line.startswith("two-link, control step in RNEAs") for line in lines)
    assert sum("held out" in line for line in lines) == 3


@needs_optuna
def test_every_class_tuned_alike_on_the_panda_beats_its_defaults():
    """The same trials, objective and seed for every law, each searching the space its
    designer derives from the Panda's world: PT-SMC's switching gain above the bound δ, not
    its default k = 5 rad/s² (0.79 rad)."""
    table = benchmark(
        robots="panda", duration=6.0, trials=12, held_out=None, ablations=False, backend="serial"
    )
    for name in ptc_ndof.controllers.CONTROLLERS:
        default, tuned = _row(table, name, "default"), _row(table, name, "tuned")
        assert tuned["status"] == default["status"] == "complete"
        assert tuned["ss_rms"] <= default["ss_rms"], name
    assert _row(table, "ptsmc", "tuned")["ss_rms"] < 1e-2


@needs_optuna
def test_cli_prints_tuned_and_default_rows(capsys):
    args = ["benchmark", "--robots", "panda", "--controllers", "ptsmc,ctpid", "--trials", "12"]
    assert main([*args, "--duration", "6", "--json", "--backend", "serial"]) == 0
    rows = json.loads(capsys.readouterr().out)
    got = {(r["controller"], r["gains"], r["check"]): r for r in rows}
    for name in ("ptsmc", "ctpid"):
        for gains in ("default", "tuned"):
            assert got[(name, gains, "tuned-on")]["status"] == "complete"
            assert got[(name, gains, "held-out")]["status"] == "complete"
    assert got[("ptsmc", "tuned", "tuned-on")]["ss_rms"] < 1e-2


@needs_optuna
def test_pareto_fronts_verdicts_and_figure(tmp_path, capsys):
    from ptc_ndof.studies.benchmark.pareto import front, pareto, pareto_figure, verdicts

    table = pareto(
        robots="two-link",
        controllers="ptc-rlc,ctpd",
        efforts=(0.5, 2.0),
        trials=3,
        backend="serial",
        **CELL,
    )
    for name in ("ptc-rlc", "ctpd"):
        mine = [r for r in table.rows if r["controller"] == name]
        assert sum(r["effort"] is None for r in mine) == 1  # the default gains, once
        assert sum(bool(r["chosen"]) for r in mine) <= 2  # one chosen per effort at most
        points = front(mine)
        assert points == sorted(points) and all(b[1] < a[1] for a, b in itertools.pairwise(points))
    lines = verdicts(table)
    assert len(lines) == 2 and all(line.startswith("two-link, error against") for line in lines)
    fig = pareto_figure(table, tmp_path / "p.png")
    assert len([ax for ax in fig.axes if ax.get_title()]) == 2
    args = [*CLI[:5], "--duration", "1", "--Tc", "0.5", "--backend", "serial", "--trials", "2"]
    figure = tmp_path / "fronts.png"
    assert main([*args, "--pareto", "--efforts", "1", "--figure", str(figure), "--quiet"]) == 0
    assert figure.stat().st_size > 10_000
    assert "two-link, error against torque TV" in capsys.readouterr().out
