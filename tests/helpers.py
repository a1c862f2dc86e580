"""Data and helpers shared by several test files (fixtures live in conftest.py).

Not a test module: pytest does not collect it; the test files import it by name
(``tests/`` is on ``sys.path`` under pytest's default import mode).
"""

from __future__ import annotations

import functools
import math
import warnings
from typing import Any

import numpy as np

import ptc_ndof
import ptc_ndof.model
from ptc_ndof import Robot, load_robot
from ptc_ndof.errors import (
    ParameterError,
    PtcError,
    RobotLoadError,
    ShapeError,
    TrajectoryError,
    UnknownNameError,
    URDFError,
)
from ptc_ndof.simulation.result import Result

# -- bad inputs: one table for the API (test_scenario) and the CLI (test_cli) -------------

SHORT = 0.05  # s: long enough to reach the first control step, short enough to be free


REFERENCE_FILE = """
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
"""


TWO_LINK_URDF = ptc_ndof.model.shipped_path("two-link")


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
    (
        "dt >= h, small Tc",
        {"Tc": 0.003, "dt": 1e-3},
        ["--Tc", "0.003"],
        ParameterError,
        "use a smaller dt or a larger Tc",
    ),
    (
        "eps zero",
        {"controller_params": {"eps": 0.0}},
        ["--param", "eps=0"],
        ParameterError,
        "eps must be > 0",
    ),
    (
        "k zero",
        {"controller_params": {"k": 0.0}},
        ["--param", "k=0"],
        ParameterError,
        "k must be > 0",
    ),
    (
        "k negative per joint",
        {"controller_params": {"k": [9.9, -1.0]}},
        ["--param", "k=9.9,-1"],
        ParameterError,
        "k must be > 0",
    ),
    (
        "k text",
        {"controller_params": {"k": "abc"}},
        ["--param", "k=abc"],
        ParameterError,
        "k must be a number or a list of 2 numbers",
    ),
    (
        "k numeric text",
        {"controller_params": {"k": "9.9"}},
        ["--param", "k=9.9x"],
        ParameterError,
        "k must be a number",
    ),
    (
        "k wrong length",
        {"controller_params": {"k": [1.0, 2.0, 3.0]}},
        ["--param", "k=1,2,3"],
        ShapeError,
        "k has 3 values but the robot has 2 joints",
    ),
    (
        "W_bar zero",
        {"controller_params": {"W_bar": 0.0}},
        ["--param", "W_bar=0"],
        ParameterError,
        "W_bar must be > 0",
    ),
    (
        "RBF width zero",
        {"controller_params": {"width": 0.0}},
        ["--param", "width=0"],
        ParameterError,
        "width must be finite and > 0",
    ),
    (
        "critic width negative",
        {"controller_params": {"critic_width": -0.4}},
        ["--param", "critic_width=-0.4"],
        ParameterError,
        "critic_width must be finite and > 0",
    ),
    (
        "nodes fractional",
        {"controller_params": {"nodes": 2.5}},
        ["--param", "nodes=2.5"],
        ParameterError,
        "nodes must be an integer",
    ),
    (
        "actor not a bool",
        {"controller_params": {"actor": "maybe"}},
        ["--param", "actor=maybe"],
        ParameterError,
        "actor must be True or False",
    ),
    (
        "unknown parameter",
        {"controller_params": {"kk": 1.0}},
        ["--param", "kk=1"],
        ParameterError,
        "unknown parameter(s) ['kk']",
    ),
    (
        "param without value",
        {"controller_params": {"": 1.0}},
        ["--param", "k"],
        PtcError,
        ("unknown parameter(s) ['']", "--param expects NAME=VALUE, got 'k'"),
    ),
    (
        "ntsmc gamma",
        {"controller": "ntsmc", "controller_params": {"gamma": 2.5}},
        ["--controller", "ntsmc", "--param", "gamma=2.5"],
        ParameterError,
        "1 < gamma < 2",
    ),
    (
        "ntsmc gain length",
        {"controller": "ntsmc", "controller_params": {"k1": [1.0, 2.0, 3.0]}},
        ["--controller", "ntsmc", "--param", "k1=1,2,3"],
        ShapeError,
        "k1 has 3 values",
    ),
    (
        "ctpd gain negative",
        {"controller": "ctpd", "controller_params": {"kp": -1.0}},
        ["--controller", "ctpd", "--param", "kp=-1"],
        ParameterError,
        "kp must be ≥ 0",
    ),
    (
        "q0 wrong length",
        {"q0": (0.1, 0.2, 0.3)},
        ["--q0", "0.1,0.2,0.3"],
        ShapeError,
        "q0 has shape (3,); the robot has 2 joints",
    ),
    (
        "q0 nan",
        {"q0": (math.nan, 0.0)},
        ["--q0", "nan,0"],
        ParameterError,
        "q0 contains NaN or inf",
    ),
    ("q0 text", {"q0": "ab"}, ["--q0", "a,b"], ParameterError, "q0"),
    (
        "v0 inf",
        {"v0": (math.inf, 0.0)},
        ["--v0", "inf,0"],
        ParameterError,
        "v0 contains NaN or inf",
    ),
    ("v0 wrong length", {"v0": (0.0,)}, ["--v0", "0"], ShapeError, "v0 has shape (1,)"),
    (
        "reference raises",
        {"reference": "ref:raises"},
        ["--reference", "{refs}:raises"],
        TrajectoryError,
        "the reference callable raised at t = 0 s: RuntimeError: boom",
    ),
    (
        "reference scalar",
        {"reference": "ref:scalar"},
        ["--reference", "{refs}:scalar"],
        TrajectoryError,
        "returned shape () at t = 0 s; expected three arrays of length 2",
    ),
    (
        "reference wrong length",
        {"reference": "ref:wrong_length"},
        ["--reference", "{refs}:wrong_length"],
        TrajectoryError,
        "returned shape (3, 3)",
    ),
    (
        "reference nan",
        {"reference": "ref:nan_later"},
        ["--reference", "{refs}:nan_later"],
        TrajectoryError,
        "returned NaN/inf at t = 0.021 s",
    ),
    (
        "reference text",
        {"reference": "ref:text"},
        ["--reference", "{refs}:text"],
        TrajectoryError,
        "must return (q_ref, v_ref, a_ref) arrays",
    ),
    (
        "reference not callable",
        {"reference": "ref:not_callable"},
        ["--reference", "{refs}:not_callable"],
        PtcError,
        ("unknown reference 3.0", "is not callable"),
    ),
    (
        "reference missing in file",
        {"reference": "zigzag"},
        ["--reference", "{refs}:zigzag"],
        PtcError,
        ("unknown reference 'zigzag'", "has no attribute 'zigzag'"),
    ),
    (
        "unknown reference",
        {"reference": "zigzag"},
        ["--reference", "zigzag"],
        UnknownNameError,
        "unknown reference 'zigzag'; known: sine, high-frequency, step, min-jerk",
    ),
    (
        "duration zero",
        {"duration": 0.0},
        ["--duration", "0"],
        ParameterError,
        "duration must be finite and > 0",
    ),
    (
        "duration negative",
        {"duration": -5.0},
        ["--duration", "-5"],
        ParameterError,
        "duration must be",
    ),
    ("duration nan", {"duration": math.nan}, ["--duration", "nan"], ParameterError, "duration"),
    (
        "duration below dt",
        {"duration": 1e-5},
        ["--duration", "1e-5"],
        ParameterError,
        "shorter than one step",
    ),
    (
        "mass scale zero",
        {"nominal_mass_scale": 0.0},
        ["--mass-scale", "0"],
        ParameterError,
        "nominal_mass_scale must be finite and > 0",
    ),
    (
        "mass scale negative",
        {"nominal_mass_scale": -1.8},
        ["--mass-scale", "-1.8"],
        ParameterError,
        "1.0 = perfect model",
    ),
    (
        "unknown controller",
        {"controller": "pid"},
        ["--controller", "pid"],
        UnknownNameError,
        "unknown controller 'pid'; known: ptc-rlc, baseline, ntsmc, ctpd",
    ),
    (
        "unknown robot",
        {"robot": "r2d2"},
        ["--robot", "r2d2"],
        UnknownNameError,
        "unknown robot 'r2d2'",
    ),
    (
        "missing URDF",
        {"robot": "{missing}"},
        ["--robot", "{missing}"],
        RobotLoadError,
        "does not exist",
    ),
    (
        "URDF negative mass",
        {"robot": "{neg}"},
        ["--robot", "{neg}"],
        URDFError,
        "has mass -1.0; the mass must be a finite number > 0 kg",
    ),
    ("URDF truncated", {"robot": "{trunc}"}, ["--robot", "{trunc}"], URDFError, "malformed XML"),
    ("URDF not a robot", {"robot": "{html}"}, ["--robot", "{html}"], URDFError, "<robot>"),
    (
        "unknown lock",
        {"lock": ("elbow",)},
        ["--lock", "elbow"],
        RobotLoadError,
        "cannot lock ['elbow']",
    ),
    (
        "plant noise negative",
        {"plant": {"noise_q": -1e-3}},
        ["--plant", "noise_q=-0.001"],
        ParameterError,
        "noise_q must be finite and ≥ 0",
    ),
    (
        "plant noise wrong length",
        {"plant": {"noise_v": [0.1, 0.1, 0.1]}},
        ["--plant", "noise_v=0.1,0.1,0.1"],
        ShapeError,
        "noise_v has 3 values",
    ),
    (
        "plant delay fractional",
        {"plant": {"delay_steps": 1.5}},
        ["--plant", "delay_steps=1.5"],
        ParameterError,
        "delay_steps must be an integer ≥ 0",
    ),
    (
        "plant cutoff negative",
        {"plant": {"velocity_cutoff": -50.0}},
        ["--plant", "velocity_cutoff=-50"],
        ParameterError,
        "velocity_cutoff must be a number ≥ 0",
    ),
    (
        "plant torque limit zero",
        {"plant": {"torque_limit": 0.0}},
        ["--plant", "torque_limit=0"],
        ParameterError,
        "torque_limit must be > 0",
    ),
    (
        "plant unknown option",
        {"plant": {"noise": 1.0}},
        ["--plant", "noise=1"],
        ParameterError,
        "unknown plant option(s) ['noise']",
    ),
    (
        "seed negative",
        {"seed": -1},
        ["--seed", "-1"],
        ParameterError,
        "seed must be an integer ≥ 0",
    ),
]


def _fill(value: Any, files: dict[str, str]) -> Any:
    if isinstance(value, str) and value.startswith("ref:"):
        return _REFERENCES[value[4:]]
    if isinstance(value, str) and "{" in value:
        return value.format(**files)
    return value


def _fragments(fragment: str | tuple[str, str]) -> tuple[str, str]:
    return (fragment, fragment) if isinstance(fragment, str) else fragment


# -- a noisy, delayed plant (test_scenario, test_result) ----------------------------------

NOISY = {"noise_q": 1e-3, "noise_v": 1e-2, "velocity_cutoff": 50.0, "delay_steps": 1}


# -- a synthetic Result with known metrics (test_result, test_metrics) ---------------------


def synthetic(T: int = 2001, dt: float = 0.01, n: int = 2) -> Result:
    t = np.arange(T) * dt
    e1 = np.stack([0.1 * np.exp(-t), -0.2 * np.exp(-2 * t)], axis=1)[:, :n]
    tau = np.stack([np.sin(t), np.cos(t)], axis=1)[:, :n]
    zeros = np.zeros((T, n))
    return Result(
        t=t,
        q=-e1,
        v=zeros,
        tau=tau,
        q_ref=zeros,
        v_ref=zeros,
        e1=e1,
        s=zeros,
        l_hat=zeros,
        J_hat=np.zeros(T),
        bellman=zeros,
        step_time=np.full(T, 2e-6),
        meta={"Tc": 1.0, "dt": dt},
    )


# -- robots loaded once, warnings silenced (test_robots_closed_loop, test_gains, test_controllers)


@functools.cache
def robot(name: str) -> Robot:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(name)
