"""Every bad input is rejected with a ptc_ndof error that names the value and the fix.

Each case goes through the Python API (``Scenario(...).run()``: the exception class and the
message) and through the CLI (``ptc_ndof.cli.main``: exit code 2, exactly one line on stderr,
no traceback). One case runs the real console script in a subprocess.
"""

from __future__ import annotations

import math
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ptc_ndof
import ptc_ndof.robots
from ptc_ndof import PlantParams, Scenario
from ptc_ndof.cli import main
from ptc_ndof.controllers import ParameterWarning, make_controller
from ptc_ndof.errors import (
    ParameterError,
    PtcError,
    RobotLoadError,
    ShapeError,
    SimulationDiverged,
    TrajectoryError,
    UnknownNameError,
    URDFError,
)
from ptc_ndof.references import Reference

SHORT = 0.05  # s: long enough to reach the first control step, short enough to be free

REFERENCE_FILE = '''
import numpy as np

def raises(t):
    raise RuntimeError("boom at " + str(t))

def scalar(t):
    return 0.0

def wrong_length(t):
    return np.zeros(3), np.zeros(3), np.zeros(3)

def nan_later(t):
    q = np.full(2, np.nan) if t > 0.0205 else np.zeros(2)
    return q, np.zeros(2), np.zeros(2)

def text(t):
    return "a", "b", "c"

not_callable = 3.0
'''

TWO_LINK_URDF = ptc_ndof.robots.shipped_path("two-link")


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """Bad inputs that live in files: references and URDFs."""
    root = tmp_path_factory.mktemp("bad_inputs")
    (root / "refs.py").write_text(REFERENCE_FILE)
    good = TWO_LINK_URDF.read_text()
    assert '<mass value="1.0"/>' in good
    (root / "negative_mass.urdf").write_text(
        good.replace('<mass value="1.0"/>', '<mass value="-1.0"/>', 1))
    (root / "truncated.urdf").write_text(good[: len(good) // 2])
    (root / "not_a_robot.urdf").write_text("<html><body>hello</body></html>")
    return {"refs": str(root / "refs.py"), "neg": str(root / "negative_mass.urdf"),
            "trunc": str(root / "truncated.urdf"), "html": str(root / "not_a_robot.urdf"),
            "missing": str(root / "missing.urdf")}


_REFERENCES: dict[str, Any] = {}
exec(REFERENCE_FILE, _REFERENCES)  # the same callables the CLI loads from refs.py

# id, Scenario keyword arguments, CLI arguments after "run", exception class, message fragment
# (or (API fragment, CLI fragment)). "{refs}", "{neg}"... are the files above; a reference
# given as "ref:NAME" is the callable NAME of REFERENCE_FILE.
CASES: list[tuple[str, dict[str, Any], list[str], type[PtcError], str | tuple[str, str]]] = [
    ("Tc zero", {"Tc": 0.0}, ["--Tc", "0"], ParameterError, "Tc must be finite and > 0"),
    ("Tc negative", {"Tc": -1.0}, ["--Tc", "-1"], ParameterError, "Tc must be finite and > 0"),
    ("Tc nan", {"Tc": math.nan}, ["--Tc", "nan"], ParameterError, "Tc must be finite"),
    ("Tc inf", {"Tc": math.inf}, ["--Tc", "inf"], ParameterError, "Tc must be finite"),
    ("Tc text", {"Tc": "4.5"}, ["--Tc", "four"], ParameterError, "Tc"),
    ("dt zero", {"dt": 0.0}, ["--dt", "0"], ParameterError, "dt must be finite and > 0"),
    ("dt negative", {"dt": -1e-3}, ["--dt", "-0.001"], ParameterError, "dt must be"),
    ("dt text", {"dt": "0.001"}, ["--dt", "1ms"], ParameterError, "dt"),
    ("dt >= h", {"dt": 2.0}, ["--dt", "2"], ParameterError, "smaller than h = Tc/3 = 1.5"),
    ("dt >= h, small Tc", {"Tc": 0.003, "dt": 1e-3}, ["--Tc", "0.003"], ParameterError,
     "use a smaller dt or a larger Tc"),
    ("eps zero", {"controller_params": {"eps": 0.0}}, ["--param", "eps=0"], ParameterError,
     "eps must be > 0"),
    ("k zero", {"controller_params": {"k": 0.0}}, ["--param", "k=0"], ParameterError,
     "k must be > 0"),
    ("k negative per joint", {"controller_params": {"k": [9.9, -1.0]}},
     ["--param", "k=9.9,-1"], ParameterError, "k must be > 0"),
    ("k text", {"controller_params": {"k": "abc"}}, ["--param", "k=abc"], ParameterError,
     "k must be a number or a list of 2 numbers"),
    ("k numeric text", {"controller_params": {"k": "9.9"}}, ["--param", "k=9.9x"],
     ParameterError, "k must be a number"),
    ("k wrong length", {"controller_params": {"k": [1.0, 2.0, 3.0]}}, ["--param", "k=1,2,3"],
     ShapeError, "k has 3 values but the robot has 2 joints"),
    ("W_bar zero", {"controller_params": {"W_bar": 0.0}}, ["--param", "W_bar=0"],
     ParameterError, "W_bar must be > 0"),
    ("RBF width zero", {"controller_params": {"width": 0.0}}, ["--param", "width=0"],
     ParameterError, "width must be finite and > 0"),
    ("critic width negative", {"controller_params": {"critic_width": -0.4}},
     ["--param", "critic_width=-0.4"], ParameterError, "critic_width must be finite and > 0"),
    ("nodes fractional", {"controller_params": {"nodes": 2.5}}, ["--param", "nodes=2.5"],
     ParameterError, "nodes must be an integer"),
    ("actor not a bool", {"controller_params": {"actor": "maybe"}}, ["--param", "actor=maybe"],
     ParameterError, "actor must be True or False"),
    ("unknown parameter", {"controller_params": {"kk": 1.0}}, ["--param", "kk=1"],
     ParameterError, "unknown parameter(s) ['kk']"),
    ("param without value", {"controller_params": {"": 1.0}}, ["--param", "k"],
     PtcError, ("unknown parameter(s) ['']", "--param expects NAME=VALUE, got 'k'")),
    ("ntsmc gamma", {"controller": "ntsmc", "controller_params": {"gamma": 2.5}},
     ["--controller", "ntsmc", "--param", "gamma=2.5"], ParameterError, "1 < gamma < 2"),
    ("ntsmc gain length", {"controller": "ntsmc", "controller_params": {"k1": [1.0, 2.0, 3.0]}},
     ["--controller", "ntsmc", "--param", "k1=1,2,3"], ShapeError, "k1 has 3 values"),
    ("ctpd gain negative", {"controller": "ctpd", "controller_params": {"kp": -1.0}},
     ["--controller", "ctpd", "--param", "kp=-1"], ParameterError, "kp must be ≥ 0"),
    ("q0 wrong length", {"q0": (0.1, 0.2, 0.3)}, ["--q0", "0.1,0.2,0.3"], ShapeError,
     "q0 has shape (3,); the robot has 2 joints"),
    ("q0 nan", {"q0": (math.nan, 0.0)}, ["--q0", "nan,0"], ParameterError,
     "q0 contains NaN or inf"),
    ("q0 text", {"q0": "ab"}, ["--q0", "a,b"], ParameterError, "q0"),
    ("v0 inf", {"v0": (math.inf, 0.0)}, ["--v0", "inf,0"], ParameterError,
     "v0 contains NaN or inf"),
    ("v0 wrong length", {"v0": (0.0,)}, ["--v0", "0"], ShapeError, "v0 has shape (1,)"),
    ("reference raises", {"reference": "ref:raises"}, ["--reference", "{refs}:raises"],
     TrajectoryError, "the reference callable raised at t = 0 s: RuntimeError: boom"),
    ("reference scalar", {"reference": "ref:scalar"}, ["--reference", "{refs}:scalar"],
     TrajectoryError, "returned shape () at t = 0 s; expected three arrays of length 2"),
    ("reference wrong length", {"reference": "ref:wrong_length"},
     ["--reference", "{refs}:wrong_length"], TrajectoryError, "returned shape (3, 3)"),
    ("reference nan", {"reference": "ref:nan_later"}, ["--reference", "{refs}:nan_later"],
     TrajectoryError, "returned NaN/inf at t = 0.021 s"),
    ("reference text", {"reference": "ref:text"}, ["--reference", "{refs}:text"], TrajectoryError,
     "must return (q_ref, v_ref, a_ref) arrays"),
    ("reference not callable", {"reference": "ref:not_callable"},
     ["--reference", "{refs}:not_callable"], PtcError,
     ("unknown reference 3.0", "is not callable")),
    ("reference missing in file", {"reference": "zigzag"}, ["--reference", "{refs}:zigzag"],
     PtcError, ("unknown reference 'zigzag'", "has no attribute 'zigzag'")),
    ("unknown reference", {"reference": "zigzag"}, ["--reference", "zigzag"], UnknownNameError,
     "unknown reference 'zigzag'; known: sine, high-frequency, step, min-jerk"),
    ("duration zero", {"duration": 0.0}, ["--duration", "0"], ParameterError,
     "duration must be finite and > 0"),
    ("duration negative", {"duration": -5.0}, ["--duration", "-5"], ParameterError,
     "duration must be"),
    ("duration nan", {"duration": math.nan}, ["--duration", "nan"], ParameterError, "duration"),
    ("duration below dt", {"duration": 1e-5}, ["--duration", "1e-5"], ParameterError,
     "shorter than one step"),
    ("mass scale zero", {"nominal_mass_scale": 0.0}, ["--mass-scale", "0"], ParameterError,
     "nominal_mass_scale must be finite and > 0"),
    ("mass scale negative", {"nominal_mass_scale": -1.8}, ["--mass-scale", "-1.8"],
     ParameterError, "1.0 = perfect model"),
    ("unknown controller", {"controller": "pid"}, ["--controller", "pid"], UnknownNameError,
     "unknown controller 'pid'; known: ptc-rlc, baseline, ntsmc, ctpd"),
    ("unknown robot", {"robot": "r2d2"}, ["--robot", "r2d2"], UnknownNameError,
     "unknown robot 'r2d2'"),
    ("missing URDF", {"robot": "{missing}"}, ["--robot", "{missing}"], RobotLoadError,
     "does not exist"),
    ("URDF negative mass", {"robot": "{neg}"}, ["--robot", "{neg}"], URDFError,
     "has mass -1.0; the mass must be a finite number > 0 kg"),
    ("URDF truncated", {"robot": "{trunc}"}, ["--robot", "{trunc}"], URDFError,
     "malformed XML"),
    ("URDF not a robot", {"robot": "{html}"}, ["--robot", "{html}"], URDFError, "<robot>"),
    ("unknown lock", {"lock": ("elbow",)}, ["--lock", "elbow"], RobotLoadError,
     "cannot lock ['elbow']"),
    ("plant noise negative", {"plant": {"noise_q": -1e-3}}, ["--plant", "noise_q=-0.001"],
     ParameterError, "noise_q must be finite and ≥ 0"),
    ("plant noise wrong length", {"plant": {"noise_v": [0.1, 0.1, 0.1]}},
     ["--plant", "noise_v=0.1,0.1,0.1"], ShapeError, "noise_v has 3 values"),
    ("plant delay fractional", {"plant": {"delay_steps": 1.5}}, ["--plant", "delay_steps=1.5"],
     ParameterError, "delay_steps must be an integer ≥ 0"),
    ("plant cutoff negative", {"plant": {"velocity_cutoff": -50.0}},
     ["--plant", "velocity_cutoff=-50"], ParameterError, "velocity_cutoff must be a number ≥ 0"),
    ("plant torque limit zero", {"plant": {"torque_limit": 0.0}}, ["--plant", "torque_limit=0"],
     ParameterError, "torque_limit must be > 0"),
    ("plant unknown option", {"plant": {"noise": 1.0}}, ["--plant", "noise=1"], ParameterError,
     "unknown plant option(s) ['noise']"),
    ("seed negative", {"seed": -1}, ["--seed", "-1"], ParameterError,
     "seed must be an integer ≥ 0"),
]


def _fill(value: Any, files: dict[str, str]) -> Any:
    if isinstance(value, str) and value.startswith("ref:"):
        return _REFERENCES[value[4:]]
    if isinstance(value, str) and "{" in value:
        return value.format(**files)
    return value


def _fragments(fragment: str | tuple[str, str]) -> tuple[str, str]:
    return (fragment, fragment) if isinstance(fragment, str) else fragment


@pytest.mark.parametrize(("kwargs", "exc", "fragment"),
                         [pytest.param(c[1], c[3], _fragments(c[4])[0], id=c[0]) for c in CASES])
def test_api_rejects_bad_input(kwargs, exc, fragment, files):
    kwargs = {"duration": SHORT, **{k: _fill(v, files) for k, v in kwargs.items()}}
    with pytest.raises(exc) as info:
        Scenario(**kwargs).run()
    assert fragment in str(info.value)
    assert isinstance(info.value, PtcError)


@pytest.mark.parametrize(("argv", "fragment"),
                         [pytest.param(c[2], _fragments(c[4])[1], id=c[0]) for c in CASES])
def test_cli_rejects_bad_input_in_one_line(argv, fragment, files, capsys):
    argv = ["run", "--quiet", "--duration", str(SHORT),
            *[_fill(a, files) for a in argv]]
    assert main(argv) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("ptc-ndof")
    assert "Traceback" not in err and "Traceback" not in captured.out
    # argparse-level errors name the flag; the others carry the library's message
    if "error: argument" not in err:
        assert fragment in err, err


@pytest.mark.parametrize("argv", [
    ["run", "--dt", "abc"],
    ["run", "--duration"],
    ["run", "--seed", "1.5"],
    ["run", "--frobnicate"],
    ["teleport"],
    ["run", "--max-velocity", "fast"],
])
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
        [sys.executable, "-m", "ptc_ndof.cli", "run", "--quiet", "--duration", "0.05",
         "--reference", f"{files['refs']}:raises"],
        capture_output=True, text=True, timeout=300, check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "RuntimeError: boom" in lines[0]


def test_console_script_argparse_error(files):
    script = Path(sys.executable).with_name("ptc-ndof")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "ptc_ndof.cli"]
    proc = subprocess.run([*cmd, "run", "--dt", "fast"], capture_output=True, text=True,
                          timeout=120, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "ptc-ndof run: error: argument --dt: invalid float value: 'fast' "
        "(see ptc-ndof run --help)"]


# -- Lemma 1's χ > 1: a warning, not an error ------------------------------------------------

def test_chi_below_one_warns_but_runs(two_link):
    with pytest.warns(ParameterWarning, match=r"χ = λ/\(1\+μ\) ≤ 1 on joints \[0, 1\]"):
        controller = make_controller("ptc-rlc", two_link.scaled(1.8), lam=2.0, mu=1.2)
    assert controller.n == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error", ParameterWarning)
        make_controller("ptc-rlc", two_link.scaled(1.8), lam=3.0, mu=1.2)  # χ = 1.36: silent


def test_chi_warning_is_one_cli_line(capsys):
    assert main(["run", "--quiet", "--duration", "0.05", "--param", "lam=1", "--json"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [e for e in err if e.startswith("ptc-ndof: warning: ParameterWarning: χ")]
    assert len(err) == 1


# -- the lower-level API --------------------------------------------------------------------

def test_lower_level_api_validates_too(two_link):
    from ptc_ndof.plant import Plant
    from ptc_ndof.simulate import DivergenceGuard, simulate

    nominal = two_link.scaled(1.8)
    with pytest.raises(ParameterError, match="dt must be"):
        make_controller("ptc-rlc", nominal, dt="0.001")
    with pytest.raises(ParameterError, match="dt must be a finite number"):
        Plant(two_link, PlantParams(), "0.001")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="must be a PlantParams"):
        Plant(two_link, {"noise_q": 1.0}, 1e-3)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="guard max_velocity must be a number > 0"):
        DivergenceGuard(max_velocity=0.0)
    with pytest.raises(ParameterError, match="check_every must be an integer"):
        DivergenceGuard(check_every=0)
    controller = make_controller("ptc-rlc", nominal)
    plant = Plant(two_link, PlantParams(), 1e-3)
    reference = ptc_ndof.make_reference("sine", two_link)
    with pytest.raises(ShapeError, match="expected q0 \\(2,\\) and v0 \\(2,\\)"):
        simulate(controller, plant, reference, duration=0.01, q0=np.zeros(3), v0=np.zeros(2))
    with pytest.raises(ParameterError, match="initial state must be numbers"):
        simulate(controller, plant, reference, duration=0.01, q0=["a", "b"], v0=np.zeros(2))
    with pytest.raises(ParameterError, match="duration must be"):
        simulate(controller, plant, reference, duration="1", q0=np.zeros(2), v0=np.zeros(2))
    with pytest.raises(ParameterError, match=r"plant dt = 0\.002 s differ"):
        simulate(controller, Plant(two_link, PlantParams(), 2e-3), reference, duration=0.01,
                 q0=np.zeros(2), v0=np.zeros(2))


class _BrokenReference(Reference):
    n = 2

    def sample(self, t: np.ndarray) -> Any:
        return np.zeros(len(t))  # one array where three are due


class _RaisingReference(Reference):
    n = 2

    def sample(self, t: np.ndarray) -> Any:
        raise KeyError("lookup table")


@pytest.mark.parametrize(("reference", "fragment"), [
    (_BrokenReference(), "_BrokenReference.sample raised ValueError"),
    (_RaisingReference(), "_RaisingReference.sample raised KeyError"),
])
def test_reference_subclass_failures_are_trajectory_errors(reference, fragment):
    with pytest.raises(TrajectoryError, match=fragment):
        Scenario(reference=reference, duration=SHORT).run()


def test_scenario_rejects_wrong_types_at_construction():
    with pytest.raises(ParameterError, match="controller_params must be a dict"):
        Scenario(controller_params=[("k", 1.0)])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="plant must be a PlantParams"):
        Scenario(plant="noisy")  # type: ignore[arg-type]
    with pytest.raises(UnknownNameError, match="controller must be a registry name"):
        Scenario(controller=None)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="saturate must be True or False"):
        PlantParams(saturate="yes")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="plant omega must be a finite number"):
        PlantParams(omega="fast")  # type: ignore[arg-type]


def test_divergence_through_the_cli_is_one_line_and_saves_the_partial(tmp_path, capsys):
    argv = ["run", "--quiet", "--duration", "1", "--param", "k=1e4", "--param", "eps=1e-3",
            "--out", str(tmp_path)]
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
