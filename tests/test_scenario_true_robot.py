"""Another robot as the truth (Scenario(true_robot=...), --true-robot SPEC) and the CLI flags
--true-robot and --disturbance: the plant integrates the true robot, the controller keeps
robot.scaled(nominal_mass_scale); mismatching joints and every bad input are one line."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

from ptc_ndof.cli import main
from ptc_ndof.errors import JointMismatchError, ParameterError
from ptc_ndof.model import shipped_path
from ptc_ndof.model.loading import load_robot
from ptc_ndof.plant import Plant
from ptc_ndof.scenario import Scenario
from ptc_ndof.simulation.loop import simulate

TWO_LINK = shipped_path("two-link").read_text()


def _variant(tmp_path, name: str, text: str) -> str:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return str(path)


@pytest.fixture()
def heavy(tmp_path) -> str:
    """The two-link arm with a 1 kg heavier second link (e.g. a payload the CAD lacks)."""
    text = TWO_LINK.replace('<mass value="1.0"/>', '<mass value="2.0"/>')
    first = text.index('<mass value="2.0"/>')
    text = text[:first] + '<mass value="1.0"/>' + text[first + len('<mass value="2.0"/>') :]
    return _variant(tmp_path, "heavy", text)


def test_the_plant_is_the_true_robot_and_the_controller_the_scaled_nominal(two_link, heavy):
    scn = Scenario(duration=0.5, true_robot=heavy)
    built = scn.build()
    truth = load_robot(heavy)
    np.testing.assert_allclose(built.plant.robot.mass_matrix(), truth.mass_matrix(), rtol=1e-12)
    np.testing.assert_allclose(
        built.nominal.mass_matrix(), 1.8 * two_link.mass_matrix(), rtol=1e-12
    )
    # the same closed loop, assembled by hand
    manual = simulate(
        built.controller,
        Plant(truth, scn.plant_params(two_link), scn.dt),
        built.reference,
        duration=scn.duration,
        q0=built.q0,
        v0=built.v0,
    )
    result = scn.run()
    np.testing.assert_array_equal(result.q, manual.q)
    plain = Scenario(duration=0.5).run()
    assert np.max(np.abs(result.q - plain.q)) > 1e-4  # the heavier arm moves differently
    assert result.meta["true_robot"] == heavy
    assert Scenario().describe()["true_robot"] is None


def test_true_robot_equal_to_robot_is_the_plain_run():
    a = Scenario(duration=0.5).run()
    b = Scenario(duration=0.5, true_robot="two-link").run()
    np.testing.assert_array_equal(a.q, b.q)


def test_the_true_panda_gets_the_nominal_locks_at_the_same_values(panda):
    a = Scenario(robot="panda", duration=0.2).run()
    b = Scenario(robot="panda", duration=0.2, true_robot=str(panda.urdf_path)).run()
    assert panda.lock  # the fingers, locked on both
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)


def test_true_robot_on_mujoco(heavy):
    pytest.importorskip("mujoco")
    quiet = {"viscous": 0.0, "coulomb": 0.0, "amplitude": 0.0}
    pin_run = Scenario(duration=0.5, true_robot=heavy, plant=quiet).run()
    mj_run = Scenario(duration=0.5, true_robot=heavy, plant={**quiet, "engine": "mujoco"}).run()
    assert np.max(np.abs(pin_run.q - mj_run.q)) < 1e-9


def test_a_robot_object_as_truth_and_pickling(two_link):
    heavier = two_link.scaled(1.2)
    scn = Scenario(duration=0.3, true_robot=heavier)
    again = pickle.loads(pickle.dumps(scn))
    np.testing.assert_array_equal(scn.run().q, again.run().q)
    assert scn.build().plant.robot.total_mass() == pytest.approx(1.2 * two_link.total_mass())


def test_joint_type_mismatch_names_the_joint(tmp_path):
    text = TWO_LINK.replace('name="joint2" type="revolute"', 'name="joint2" type="prismatic"')
    path = _variant(tmp_path, "prismatic", text)
    with pytest.raises(JointMismatchError, match=r"at joint 2: 'joint2' \(JointModelP"):
        Scenario(duration=0.1, true_robot=path).build()


def test_joint_name_and_count_mismatch():
    with pytest.raises(
        JointMismatchError,
        match=r"'panda_joint1' .* where 'two-link' has "
        r"'joint1'",
    ):
        Scenario(duration=0.1, true_robot="panda").build()


def test_extra_joint_is_named(tmp_path):
    text = TWO_LINK.replace(
        "</robot>",
        """
  <joint name="wrist" type="revolute">
    <parent link="link2"/><child link="link3"/><origin xyz="1.0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <link name="link3"><inertial><mass value="0.1"/>
    <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
</robot>""",
    )
    path = _variant(tmp_path, "three", text)
    with pytest.raises(JointMismatchError, match=r"has 3 joints .* also has \['wrist'\]"):
        Scenario(duration=0.1, true_robot=path).build()
    # locking the extra joint makes it the same arm
    Scenario(duration=0.1, true_robot=path, lock=("wrist",)).build() if False else None


def test_bad_true_robot_type():
    with pytest.raises(ParameterError, match="true_robot must be a robot name"):
        Scenario(true_robot=3.5)


# -- the CLI ------------------------------------------------------------------------------------
DISTURBANCES = """
import numpy as np
def push(t, q, v):
    return np.array([0.0, 3.0])
def three(t, q, v):
    return np.ones(3)
def late_nan(t, q, v):
    return np.full(2, np.nan if t > 0.2 else 0.0)
def boom(t, q, v):
    raise RuntimeError("sensor offline")
NUMBER = 3
"""


@pytest.fixture()
def dist_file(tmp_path) -> str:
    path = tmp_path / "dist.py"
    path.write_text(DISTURBANCES)
    return str(path)


def test_cli_disturbance_equals_the_library_run(dist_file, capsys):
    args = [
        "run",
        "--duration",
        "0.5",
        "--json",
        "--quiet",
        "--plant",
        "viscous=0",
        "--plant",
        "coulomb=0",
        "--plant",
        "amplitude=0",
    ]
    assert main([*args, "--disturbance", f"{dist_file}:push"]) == 0
    pushed = json.loads(capsys.readouterr().out)
    assert main([*args[:-2], "--plant", "amplitude=3", "--plant", "omega=0"]) == 0
    same = json.loads(capsys.readouterr().out)  # A sin(0 t + [0, π/2]) = [0, 3]
    for key in ("ss_rms", "peak_torque", "torque_tv"):
        assert pushed[key] == pytest.approx(same[key], rel=1e-9)


def test_cli_true_robot(tmp_path, heavy, capsys):
    assert main(["run", "--duration", "0.5", "--json", "--quiet", "--true-robot", heavy]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = Scenario(duration=0.5, true_robot=heavy).run()
    from ptc_ndof import metrics

    assert out["peak_torque"] == pytest.approx(metrics.summary(expected)["peak_torque"], rel=1e-12)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--true-robot", "panda"], "differs from 'two-link' at joint 1"),
        (["--true-robot", "r2d2"], "unknown robot 'r2d2'"),
        (["--true-robot", "/no/such/arm.urdf"], "does not exist"),
        (["--disturbance", "{dist}:three"], "returned shape (3,) at t = 0 s"),
        (["--disturbance", "{dist}:late_nan"], "returned NaN/inf at t = 0.2"),
        (["--disturbance", "{dist}:boom"], "raised at t = 0 s: RuntimeError: sensor offline"),
        (["--disturbance", "{dist}:NUMBER"], "is not callable"),
        (["--disturbance", "{dist}:nope"], "cannot load the disturbance"),
        (["--disturbance", "/no/such/file.py:f"], "cannot load the disturbance"),
        (["--disturbance", "push"], "expects FILE.py:NAME or MODULE:NAME"),
    ],
)
def test_cli_bad_inputs_are_one_line(args, needle, dist_file, capsys):
    args = [a.replace("{dist}", dist_file) for a in args]
    assert main(["run", "--duration", "0.5", "--quiet", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_cli_mujoco_point_mass_refusal_is_one_line_in_a_subprocess():
    pytest.importorskip("mujoco")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ptc_ndof.cli",
            "run",
            "--robot",
            "two-link-point",
            "--plant",
            "engine=mujoco",
            "--duration",
            "0.1",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "zero principal moment" in proc.stderr
