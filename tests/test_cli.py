"""The command line: metrics table, --json keys, compare, robots, and one-line errors (every
bad input of helpers.CASES, argparse errors, file-system errors, divergence, warnings)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from helpers import CASES, SHORT, _fill, _fragments

import ptc_ndof
from ptc_ndof import Scenario
from ptc_ndof.cli import JSON_KEYS, main
from ptc_ndof.errors import ParameterError, SimulationDiverged


def test_run_json_prints_the_documented_keys(capsys):
    assert main(["run", "--duration", "2", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {*JSON_KEYS, "status", "units", "nan_reasons"}
    assert 0 < out["ss_rms"] < 0.5 and out["peak_torque"] > 1.0
    assert out["ss_start"] == pytest.approx(1.0, abs=1e-3)  # a 2 s run: its second half
    assert set(out["units"]) == set(JSON_KEYS)
    assert out["e_at_Tc"] is None and "before Tc = 4.5 s" in out["nan_reasons"]["e_at_Tc"]


def test_run_table_rows_are_the_json_keys_each_with_a_unit_and_nan_explained(capsys):
    assert main(["run", "--duration", "2", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "steady state: t ≥ 1 s" in text
    rows = [line for line in text.splitlines() if line.split(" [", 1)[0] in JSON_KEYS]
    assert [row.split(" [", 1)[0] for row in rows] == list(JSON_KEYS)
    assert all(re.match(r"^\w+ \[[^\]]+\] ", row) for row in rows)  # a unit on every row
    assert "e_at_Tc = nan: the run ended (t = 2 s) before Tc = 4.5 s" in text


def test_run_writes_the_npz(tmp_path, capsys):
    from ptc_ndof import Result

    assert (
        main(["run", "--duration", "1", "--quiet", "--controller", "ctpd", "--out", str(tmp_path)])
        == 0
    )
    result = Result.load(tmp_path / "ctpd.npz")
    assert result.t.size == 1000 and result.meta["controller"] == "ctpd"


def test_compare_prints_three_controllers_and_writes_figures(capsys, tmp_path):
    figs = tmp_path / "figs"
    assert main(["compare", "--duration", "1.5", "--quiet", "--figures", str(figs)]) == 0
    out = capsys.readouterr().out
    for name in ("ptc-rlc", "baseline", "ntsmc", "ss_rms", "torque_tv", "figures:"):
        assert name in out
    for png in (
        "compare_tracking_joint1.png",
        "compare_tracking_joint2.png",
        "compare_error_norm.png",
        "compare_torques.png",
    ):
        assert (figs / png).stat().st_size > 10_000


def test_param_override_reaches_the_controller(capsys):
    assert main(["run", "--duration", "1", "--json", "--quiet", "--param", "k=0.5"]) == 0
    weak = json.loads(capsys.readouterr().out)
    assert main(["run", "--duration", "1", "--json", "--quiet", "--param", "k=30"]) == 0
    strong = json.loads(capsys.readouterr().out)
    assert weak["ss_rms"] != strong["ss_rms"]


def test_robots_lists_names(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert "two-link" in out and "panda" in out and "chain:N" in out


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["run", "--controller", "pid"], "unknown controller 'pid'"),
        (["run", "--robot", "r2d2"], "unknown robot 'r2d2'"),
        (["run", "--reference", "zigzag"], "unknown reference 'zigzag'"),
        (["run", "--Tc", "-1"], "Tc must be"),
        (["run", "--duration", "0"], "duration"),
    ],
)
def test_bad_names_exit_nonzero_with_one_line(args, needle, capsys):
    assert main([*args, "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_console_script_error_has_no_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "ptc_ndof.cli", "run", "--controller", "nope"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "unknown controller" in proc.stderr


def test_help_shows_the_defaults_of_the_dataclasses(capsys):
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.loop import DivergenceGuard

    assert main(["run", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    for value in (
        Scenario.duration,
        Scenario.dt,
        Scenario.Tc,
        Scenario.nominal_mass_scale,
        DivergenceGuard.max_velocity,
        DivergenceGuard.max_error,
    ):
        assert f"(default: {value})" in out
    assert main(["view", "--help"]) == 0
    assert "(default: 10.0)" in " ".join(capsys.readouterr().out.split())


def test_compare_applies_param_only_where_it_is_a_field(capsys):
    argv = [
        "compare",
        "--duration",
        "0.5",
        "--json",
        "--quiet",
        "--no-figures",
        "--controllers",
        "ptc-rlc,ntsmc",
    ]
    assert main([*argv, "--param", "k=30"]) == 0
    tuned = json.loads(capsys.readouterr().out)
    assert main(argv) == 0
    plain = json.loads(capsys.readouterr().out)
    assert tuned["ntsmc"]["ss_rms"] == plain["ntsmc"]["ss_rms"]  # NTSMC has no k
    assert tuned["ptc-rlc"]["ss_rms"] != plain["ptc-rlc"]["ss_rms"]
    assert main([*argv, "--param", "kk=3"]) == 2
    err = capsys.readouterr().err
    assert "unknown parameter(s) ['kk'] for ptc-rlc, ntsmc" in err


def test_python_dash_m_ptc_ndof_is_the_console_script():
    proc = subprocess.run(
        [sys.executable, "-m", "ptc_ndof", "robots"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0 and "two-link" in proc.stdout


def test_cli_never_imports_pyplot():
    code = (
        "import sys; from ptc_ndof.cli import main; "
        "main(['compare', '--duration', '0.05', '--quiet', '--json', '--figures', "
        f"{str(Path(tempfile.mkdtemp()))!r}]); "
        "print('matplotlib.pyplot' in sys.modules)"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "False"


@pytest.mark.parametrize(
    ("argv", "fragment"), [pytest.param(c[2], _fragments(c[4])[1], id=c[0]) for c in CASES]
)
def test_cli_rejects_bad_input_in_one_line(argv, fragment, files, capsys):
    argv = ["run", "--quiet", "--duration", str(SHORT), *[_fill(a, files) for a in argv]]
    assert main(argv) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("ptc-ndof")
    assert "Traceback" not in err and "Traceback" not in captured.out
    # argparse-level errors name the flag; the others carry the library's message
    if "error: argument" not in err:
        assert fragment in err, err


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--dt", "abc"],
        ["run", "--duration"],
        ["run", "--seed", "1.5"],
        ["run", "--frobnicate"],
        ["teleport"],
        ["run", "--max-velocity", "fast"],
    ],
)
def test_argparse_errors_are_one_line(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "error:" in err and "--help" in err and "usage:" not in err


def test_help_still_exits_zero(capsys):
    assert main(["run", "--help"]) == 0
    assert "--certify" in capsys.readouterr().out


def test_debug_flag_shows_the_exception():
    with pytest.raises(ParameterError, match="Tc must be"):
        main(["--debug", "run", "--Tc", "0", "--quiet"])


def test_cli_file_system_error_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert main(["run", "--quiet", "--duration", "0.01", "--out", str(blocker / "sub")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Error" in err and "Traceback" not in err


def test_console_script_prints_one_line_without_traceback(files):
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ptc_ndof.cli",
            "run",
            "--quiet",
            "--duration",
            "0.05",
            "--reference",
            f"{files['refs']}:raises",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "RuntimeError: boom" in lines[0]


def test_console_script_argparse_error(files):
    script = Path(sys.executable).with_name("ptc-ndof")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "ptc_ndof.cli"]
    proc = subprocess.run(
        [*cmd, "run", "--dt", "fast"], capture_output=True, text=True, timeout=120, check=False
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "ptc-ndof run: error: argument --dt: invalid float value: 'fast' (see ptc-ndof run --help)"
    ]


def test_chi_warning_is_one_cli_line(capsys):
    assert main(["run", "--quiet", "--duration", "0.05", "--param", "lam=1", "--json"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [e for e in err if e.startswith("ptc-ndof: warning: ParameterWarning: χ")]
    assert len(err) == 1


def test_divergence_through_the_cli_is_one_line_and_saves_the_partial(tmp_path, capsys):
    argv = [
        "run",
        "--quiet",
        "--duration",
        "1",
        "--param",
        "k=1e4",
        "--param",
        "eps=1e-3",
        "--out",
        str(tmp_path),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "simulation diverged at t = " in err and "partial result saved to" in err
    partial = ptc_ndof.Result.load(tmp_path / "ptc-rlc_partial.npz")
    assert partial.meta["status"] == "diverged" and 0 < partial.t.size < 1000
    assert np.all(np.isfinite(partial.v))


def test_cli_guard_bounds_are_configurable(capsys):
    assert main(["run", "--quiet", "--duration", "1", "--max-error", "0.3"]) == 2
    err = capsys.readouterr().err
    assert "e1 of joint 0 is -0.5 (beyond the bound 0.3)" in err
    with pytest.raises(SimulationDiverged):
        Scenario(duration=1.0).run(guard=ptc_ndof.DivergenceGuard(max_error=0.3))
