"""Any URDF arm: nominal model, mass scaling, references, closed loop, bad input
(the gains: test_gains.py; per-joint gains of every controller: test_controllers.py).

Parametrised over two-link, panda, ur5, chain:3 and chain:12. The closed-loop runs are short
(6 s, past Tc = 4.5 s) and use each robot's defaults (Scenario + gains.default_gains).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import robot

from ptc_ndof import Robot, Scenario, load_robot
from ptc_ndof.cli import main
from ptc_ndof.errors import ParameterError, RobotLoadError, UnknownNameError, URDFError
from ptc_ndof.simulation.references import REFERENCES, make_reference

ROBOTS = ["two-link", "panda", "ur5", "chain:3", "chain:12"]
CLOSED_LOOP_SECONDS = 6.0


def _random_state(r: Robot, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    lo, hi = r.position_limits
    finite = np.isfinite(lo) & np.isfinite(hi)
    q = pin.randomConfiguration(r.model, np.where(finite, lo, -np.pi), np.where(finite, hi, np.pi))
    return q, rng.normal(size=r.nv), rng.normal(size=r.nv)


# --------------------------------------------------------------------------------------------
# nominal model
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ROBOTS)
def test_rnea_equals_crba_times_a_plus_nonlinear_effects(name: str) -> None:
    r = robot(name)
    nominal = r.scaled(1.8)
    model, data = nominal.model, nominal.model.createData()
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, v, a = _random_state(r, rng)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        expected = M @ a + pin.nonLinearEffects(model, data, q, v)
        np.testing.assert_allclose(
            pin.rnea(model, data, q, v, a),
            expected,
            rtol=1e-9,
            atol=1e-9 * (1 + np.abs(expected).max()),
        )


@pytest.mark.parametrize("name", ROBOTS)
def test_scaled_nominal_scales_M_Cv_and_G_by_the_factor(name: str) -> None:
    r = robot(name)
    factor = 1.8
    nominal = r.scaled(factor)
    assert nominal.mass_scale == pytest.approx(factor * r.mass_scale)
    assert nominal.total_mass() == pytest.approx(factor * r.total_mass(), rel=1e-12)
    d_true, d_nom = r.model.createData(), nominal.model.createData()
    q, v, _ = _random_state(r, np.random.default_rng(1))
    M = pin.crba(r.model, d_true, q).copy()
    M0 = pin.crba(nominal.model, d_nom, q).copy()
    G = pin.computeGeneralizedGravity(r.model, d_true, q).copy()
    G0 = pin.computeGeneralizedGravity(nominal.model, d_nom, q).copy()
    Cv = pin.nonLinearEffects(r.model, d_true, q, v) - G
    Cv0 = pin.nonLinearEffects(nominal.model, d_nom, q, v) - G0
    for true, nom in ((np.triu(M), np.triu(M0)), (G, G0), (Cv, Cv0)):
        np.testing.assert_allclose(
            nom, factor * true, rtol=1e-10, atol=1e-10 * (1 + np.abs(true).max())
        )
    # kinematics untouched
    assert nominal.nq == r.nq and nominal.nv == r.nv
    assert nominal.joint_names == r.joint_names


# --------------------------------------------------------------------------------------------
# references
# --------------------------------------------------------------------------------------------


def _user_reference(n: int):
    offset = 0.1 * np.arange(n)

    def fn(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (
            offset + 0.2 * np.sin(2 * t) * np.ones(n),
            0.4 * np.cos(2 * t) * np.ones(n),
            -0.8 * np.sin(2 * t) * np.ones(n),
        )

    return fn


@pytest.mark.parametrize("name", ["two-link", "panda"])
@pytest.mark.parametrize("ref_name", [*REFERENCES, "callable"])
def test_reference_derivatives_match_finite_differences(name: str, ref_name: str) -> None:
    r = robot(name)
    spec = _user_reference(r.nv) if ref_name == "callable" else ref_name
    ref = make_reference(spec, r)
    dt = 1e-3
    t = np.arange(0.0, 8.0, dt)
    q, v, a = ref.sample(t)
    assert q.shape == v.shape == a.shape == (t.size, r.nv)
    dq = np.gradient(q, dt, axis=0)[1:-1]
    dv = np.gradient(v, dt, axis=0)[1:-1]
    # central differences: O(dt²) on smooth pieces, O(dt · jerk) where min-jerk starts/stops
    scale_v = 1.0 + np.abs(v).max()
    scale_a = 1.0 + np.abs(a).max()
    assert np.abs(dq - v[1:-1]).max() < 1e-4 * scale_v
    assert np.abs(dv - a[1:-1]).max() < 1e-2 * scale_a
    # ref(t) agrees with the vectorised sample
    for k in (0, 1234, t.size - 1):
        for one, many in zip(ref(t[k]), (q, v, a), strict=True):
            np.testing.assert_allclose(one, many[k], atol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
def test_named_references_stay_within_joint_limits(name: str) -> None:
    r = robot(name)
    lo, hi = r.position_limits
    t = np.arange(0.0, 20.0, 1e-2)
    for ref_name in REFERENCES:
        q = make_reference(ref_name, r).sample(t)[0]
        assert np.all(q >= lo) and np.all(q <= hi), ref_name


# --------------------------------------------------------------------------------------------
# closed loop
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ROBOTS)
def test_closed_loop_with_the_robot_defaults_is_bounded_and_converges(name: str) -> None:
    result = Scenario(robot=name, duration=CLOSED_LOOP_SECONDS).run(robot=robot(name))
    assert result.meta["status"] == "complete"
    assert np.all(np.isfinite(result.tau)) and np.all(np.isfinite(result.q))
    err = result.error_norm
    start = err[0]
    last = err[result.t >= CLOSED_LOOP_SECONDS - 1.0]
    assert np.max(err) < 5.0 * start + 0.5  # bounded transient
    assert np.max(last) < 0.1 * start, (name, start, np.max(last))
    assert np.max(np.abs(result.v)) < 50.0


# --------------------------------------------------------------------------------------------
# bad input: load_robot and the CLI
# --------------------------------------------------------------------------------------------

INERTIAL = (
    '<inertial><origin xyz="0 0 0.1"/><mass value="{mass}"/>'
    '<inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>'
)
JOINT = (
    '<joint name="j1" type="{jtype}"><parent link="base"/><child link="l1"/>'
    '<origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>'
    '<limit lower="-1" upper="1" effort="5" velocity="2"/></joint>'
)


def _urdf(tmp_path: Path, mass: str = "1", jtype: str = "revolute", cut: int = 0) -> Path:
    text = (
        f'<?xml version="1.0"?>\n<robot name="r"><link name="base"/>'
        f'<link name="l1">{INERTIAL.format(mass=mass)}</link>'
        f"{JOINT.format(jtype=jtype)}</robot>\n"
    )
    path = tmp_path / "arm.urdf"
    path.write_text(text[: len(text) - cut] if cut else text)
    return path


def test_a_valid_user_urdf_loads_with_package_dirs(tmp_path: Path) -> None:
    path = _urdf(tmp_path)
    r = load_robot(str(path), package_dirs=str(tmp_path))
    assert r.nv == 1 and r.joint_names == ["j1"]
    assert load_robot(path, package_dirs=[tmp_path]).nv == 1


def test_robot_from_model() -> None:
    model = robot("two-link").model
    r = Robot.from_model(model, name="mine")
    assert r.nv == 2 and r.name == "mine" and r.spec == ""
    assert load_robot(model).nv == 2
    assert load_robot(model, lock=["joint2"]).nv == 1
    with pytest.raises(ParameterError, match=r"pinocchio\.Model"):
        Robot.from_model("two-link")  # type: ignore[arg-type]
    with pytest.raises(RobotLoadError, match="floating base"):
        Robot.from_model(pin.buildSampleModelHumanoidRandom())
    heavy = model.copy()
    heavy.inertias[1] = pin.Inertia(-1.0, np.zeros(3), np.eye(3))
    with pytest.raises(RobotLoadError, match="mass -1"):
        Robot.from_model(heavy)


def test_panda_locks_its_fingers_by_default() -> None:
    assert robot("panda").nv == 7
    assert robot("panda").lock == ("panda_finger_joint1", "panda_finger_joint2")
    full = load_robot("panda", lock=[])
    assert full.nv == 9
    assert full.locked("panda_finger_joint1").nv == 8
    assert load_robot("two-link", lock="joint2").joint_names == ["joint1"]


BAD_INPUTS = {
    "missing file": (lambda p: (str(p / "nope.urdf"), None), RobotLoadError, "does not exist"),
    "malformed XML": (lambda p: (str(_urdf(p, cut=12)), None), URDFError, "malformed XML"),
    "unknown name": (lambda p: ("pandaa", None), UnknownNameError, "Known names: .*panda.*ur5"),
    "lock unknown joint": (
        lambda p: ("two-link", ["elbow"]),
        RobotLoadError,
        "no such joint.*joint1, joint2",
    ),
    "no actuated joint": (lambda p: (str(_urdf(p, jtype="fixed")), None), URDFError, "no actuated"),
    "negative mass": (lambda p: (str(_urdf(p, mass="-2")), None), URDFError, "mass -2"),
}


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_raises_a_clear_error(case: str, tmp_path: Path) -> None:
    make, error, match = BAD_INPUTS[case]
    spec, lock = make(tmp_path)
    with pytest.raises(error, match=match):
        load_robot(spec, lock=lock)


@pytest.mark.parametrize("case", list(BAD_INPUTS))
def test_bad_input_on_the_cli_exits_2(
    case: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    make, _, match = BAD_INPUTS[case]
    spec, lock = make(tmp_path)
    argv = ["run", "--robot", spec, "--duration", "0.01", "--quiet"]
    if lock:
        argv += ["--lock", ",".join(lock)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("ptc-ndof: error:")
    assert len(err.strip().splitlines()) == 1
    assert re.search(match, err), err
