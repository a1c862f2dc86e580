"""Tests for ptc_ndof.robots: generated chains, URDF checks and the robot registry."""

from __future__ import annotations

import itertools
import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from ptc_ndof import model as robots
from ptc_ndof.errors import ParameterError, UnknownNameError, URDFError, URDFWarning
from ptc_ndof.model import SHIPPED, available_robots, chain, check_urdf, shipped_path
from ptc_ndof.model.erd import FIXED_BASE_ERD
from ptc_ndof.model.erd import erd_urdf as _erd_urdf

# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------

INERTIA = '<inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/>'
INERTIAL = f'<inertial><origin xyz="0 0 0.1"/><mass value="1"/>{INERTIA}</inertial>'
LIMIT = '<limit lower="-1" upper="1" effort="5" velocity="2"/>'


def _link(name: str, inertial: str = INERTIAL) -> str:
    return f'<link name="{name}">{inertial}</link>'


def _joint(
    name: str,
    parent: str,
    child: str,
    jtype: str = "revolute",
    limit: str = LIMIT,
    axis: str = "0 1 0",
) -> str:
    return (
        f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/>'
        f'<child link="{child}"/><origin xyz="0 0 0.2"/><axis xyz="{axis}"/>{limit}</joint>'
    )


def _write(tmp_path: Path, body: str, name: str = "robot.urdf") -> Path:
    path = tmp_path / name
    path.write_text(f'<?xml version="1.0"?>\n<robot name="r">\n{body}\n</robot>\n')
    return path


def _two_link(
    l1: str = INERTIAL,
    l2: str = INERTIAL,
    j1: str = LIMIT,
    j2: str = LIMIT,
    t1: str = "revolute",
    t2: str = "revolute",
) -> str:
    return "\n".join(
        [
            '<link name="base"/>',
            _link("l1", l1),
            _link("l2", l2),
            _joint("j1", "base", "l1", t1, j1),
            _joint("j2", "l1", "l2", t2, j2),
        ]
    )


def _declared_masses(path: Path) -> list[float]:
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    return [link.inertial.mass for link in urdf.robot.links if link.inertial is not None]


# --------------------------------------------------------------------------------------------
# chain()
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("planar", [False, True])
@pytest.mark.parametrize("n", [1, 3, 12])
def test_chain_loads_in_pinocchio(n: int, planar: bool, tmp_path: Path) -> None:
    path = chain(n, planar=planar, path=tmp_path / "c.urdf")
    model = pin.buildModelFromUrdf(str(path))
    assert model.nq == model.nv == n
    masses = _declared_masses(path)
    assert len(masses) == n
    assert pin.computeTotalMass(model) == pytest.approx(sum(masses), rel=1e-12)
    assert all(a > b for a, b in itertools.pairwise(masses))  # base-heavy
    for inertia in model.inertias[1:]:
        assert inertia.mass > 0
        assert np.linalg.eigvalsh(inertia.inertia).min() > 0
    assert model.getFrameId(robots.TIP_FRAME) < model.nframes
    assert check_urdf(path) == []


@pytest.mark.parametrize("planar", [False, True])
def test_chain_axes(planar: bool, tmp_path: Path) -> None:
    path = chain(6, planar=planar, path=tmp_path / "c.urdf")
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    axes = [tuple(j.axis) for j in urdf.robot.joints if j.type == "revolute"]
    z, y = (0.0, 0.0, 1.0), (0.0, 1.0, 0.0)
    assert axes == ([y] * 6 if planar else [z, y, z, y, z, y])
    kinds = [j.shortname() for j in pin.buildModelFromUrdf(str(path)).joints[1:]]
    assert kinds == (["JointModelRY"] * 6 if planar else ["JointModelRZ", "JointModelRY"] * 3)


def test_chain_limits_and_visuals(tmp_path: Path) -> None:
    path = chain(5, path=tmp_path / "c.urdf")
    model = pin.buildModelFromUrdf(str(path))
    np.testing.assert_allclose(model.upperPositionLimit, 0.9 * math.pi, rtol=1e-8)
    np.testing.assert_allclose(model.lowerPositionLimit, -0.9 * math.pi, rtol=1e-8)
    assert np.all(model.velocityLimit > 0)
    geom = pin.buildGeomFromUrdf(model, str(path), pin.VISUAL)
    assert geom.ngeoms == 6  # base pedestal + one cylinder per link
    assert all(isinstance(g.geometry, pin.hppfcl.Cylinder) for g in geom.geometryObjects)


@pytest.mark.parametrize("planar", [False, True])
def test_chain_effort_holds_arm_at_full_stretch(planar: bool, tmp_path: Path) -> None:
    n = 7
    model = pin.buildModelFromUrdf(str(chain(n, planar=planar, path=tmp_path / "c.urdf")))
    data = model.createData()
    q = np.zeros(n)
    q[0 if planar else 1] = math.pi / 2  # tip the upright arm horizontal
    gravity = pin.computeGeneralizedGravity(model, data, q)
    assert np.all(model.effortLimit >= 3.0 * np.abs(gravity) - 1e-9)
    assert np.all(np.diff(model.effortLimit) <= 0)  # proximal joints carry more


def test_chain_effort_override(tmp_path: Path) -> None:
    model = pin.buildModelFromUrdf(str(chain(4, effort=12.5, path=tmp_path / "c.urdf")))
    np.testing.assert_allclose(model.effortLimit, 12.5)


def test_chain_link_mass_and_length(tmp_path: Path) -> None:
    path = chain(3, link_mass=1.0, link_length=0.5, path=tmp_path / "c.urdf")
    model = pin.buildModelFromUrdf(str(path))
    assert _declared_masses(path)[0] == pytest.approx(1.0)
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.zeros(3))
    tip = data.oMf[model.getFrameId(robots.TIP_FRAME)].translation
    np.testing.assert_allclose(tip, [0.0, 0.0, 1.5], atol=1e-12)


def test_chain_is_deterministic(tmp_path: Path) -> None:
    first = chain(5, path=tmp_path / "a.urdf").read_bytes()
    again = chain(5, path=tmp_path / "a.urdf").read_bytes()
    other = chain(5, path=tmp_path / "b.urdf").read_bytes()
    assert first == again == other
    assert chain(5).read_bytes() == first  # default cache file, same content


def test_chain_default_paths() -> None:
    default = chain(4)
    assert default.name == "chain_4.urdf"
    assert chain(4, planar=True).name == "chain_4_planar.urdf"
    custom = chain(4, link_mass=1.0)
    assert custom != default
    assert custom.parent == default.parent
    assert custom.read_bytes() != default.read_bytes()


@pytest.mark.parametrize("bad", [0, -3, 501, 2.5, 3.0, "3", True, None])
def test_chain_rejects_bad_n(bad: object) -> None:
    with pytest.raises(ParameterError, match="n must be"):
        chain(bad)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "kwargs",
    [
        {"link_length": 0.0},
        {"link_length": float("nan")},
        {"link_mass": -1.0},
        {"effort": float("inf")},
    ],
)
def test_chain_rejects_bad_parameters(kwargs: dict[str, float]) -> None:
    with pytest.raises(ParameterError, match=next(iter(kwargs))):
        chain(3, **kwargs)


def test_chain_500_is_valid(tmp_path: Path) -> None:
    path = chain(500, path=tmp_path / "c.urdf")
    model = pin.buildModelFromUrdf(str(path))
    assert model.nq == 500
    masses = _declared_masses(path)
    assert masses[-1] >= 0.2 * masses[0] * 0.999  # long chains taper gently


# --------------------------------------------------------------------------------------------
# check_urdf(): errors
# --------------------------------------------------------------------------------------------


def test_check_missing_file(tmp_path: Path) -> None:
    missing = tmp_path / "nope.urdf"
    with pytest.raises(URDFError, match="does not exist") as info:
        check_urdf(missing)
    assert str(missing) in str(info.value)


def test_check_malformed_xml(tmp_path: Path) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text('<?xml version="1.0"?>\n<robot name="r">\n<link name="a">\n</robot>\n')
    with pytest.raises(URDFError, match=r"malformed XML at line 4") as info:
        check_urdf(path)
    assert "bad.urdf" in str(info.value)


ZERO_INERTIA = '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>'
INDEFINITE = '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0.05" ixz="0" iyz="0"/>'
NEGATIVE = '<inertia ixx="-0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
NOT_PD = "link 'l2' has an inertia tensor that is not positive"


@pytest.mark.parametrize(
    ("inertial", "pattern"),
    [
        (f'<inertial><mass value="-1"/>{INERTIA}</inertial>', "link 'l2' has mass -1"),
        (f'<inertial><mass value="nan"/>{INERTIA}</inertial>', "link 'l2' has mass nan"),
        (f'<inertial><mass value="inf"/>{INERTIA}</inertial>', "link 'l2' has mass inf"),
        (f'<inertial><mass value="0"/>{ZERO_INERTIA}</inertial>', "link 'l2' has mass 0"),
        (f'<inertial><mass value="1"/>{INDEFINITE}</inertial>', NOT_PD),
        (f'<inertial><mass value="1"/>{NEGATIVE}</inertial>', NOT_PD),
        # (mass 1 with a zero tensor is a legal point mass now: tests/test_robots_point_mass.py)
        (f"<inertial>{INERTIA}</inertial>", "link 'l2': <inertial> has no <mass>"),
        ('<inertial><mass value="1"/></inertial>', "link 'l2': <inertial> has no <inertia>"),
        (
            '<inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1"/></inertial>',
            "link 'l2': <inertia> has no 'ixy'",
        ),
        (f'<inertial><mass value="heavy"/>{INERTIA}</inertial>', "link 'l2'.*not a number"),
    ],
)
def test_check_bad_inertial(inertial: str, pattern: str, tmp_path: Path) -> None:
    path = _write(tmp_path, _two_link(l2=inertial))
    with pytest.raises(URDFError, match=pattern) as info:
        check_urdf(path)
    assert str(path) in str(info.value)


def test_check_no_actuated_joint(tmp_path: Path) -> None:
    body = '<link name="base"/>' + _link("l1") + _joint("j1", "base", "l1", "fixed", "")
    with pytest.raises(URDFError, match="no actuated"):
        check_urdf(_write(tmp_path, body))


@pytest.mark.parametrize(
    ("jtype", "limit", "pattern"),
    [
        ("revolute", "", "joint 'j2' is revolute but has no <limit>"),
        ("prismatic", "", "joint 'j2' is prismatic but has no <limit>"),
        ("revolute", '<limit lower="-1" upper="1" velocity="1"/>', "joint 'j2'.*'effort'"),
        ("revolute", '<limit lower="-1" upper="1" effort="1"/>', "joint 'j2'.*'velocity'"),
        ("continuous", '<limit effort="1"/>', "joint 'j2'.*'velocity'"),
        ("hinge", LIMIT, "joint 'j2' has type 'hinge'"),
    ],
)
def test_check_bad_joint(jtype: str, limit: str, pattern: str, tmp_path: Path) -> None:
    with pytest.raises(URDFError, match=pattern):
        check_urdf(_write(tmp_path, _two_link(t2=jtype, j2=limit)))


@pytest.mark.parametrize(
    ("body", "pattern"),
    [
        (
            '<link name="base"/>' + _link("l1") + _joint("j1", "base", "ghost"),
            "joint 'j1' has child link 'ghost'",
        ),
        (
            '<link name="base"/>' + _link("l1") + _link("l2") + _joint("j1", "base", "l1"),
            "expected one root link, found 2",
        ),
        (
            '<link name="base"/>'
            + _link("l1")
            + _joint("j1", "base", "l1")
            + _joint("j1", "base", "l1"),
            "joint name 'j1' is used twice",
        ),
        (
            '<link name="base"/>' + _link("l1") + _link("l1") + _joint("j1", "base", "l1"),
            "link name 'l1' is used twice",
        ),
        (
            '<link name="base"/>' + _link("l1") + '<joint name="j1" type="revolute">'
            '<child link="l1"/></joint>',
            "joint 'j1' has no <parent",
        ),
    ],
)
def test_check_broken_tree(body: str, pattern: str, tmp_path: Path) -> None:
    with pytest.raises(URDFError, match=pattern):
        check_urdf(_write(tmp_path, body))


def test_check_not_a_robot(tmp_path: Path) -> None:
    path = tmp_path / "x.urdf"
    path.write_text("<sdf><model/></sdf>")
    with pytest.raises(URDFError, match="not <robot>"):
        check_urdf(path)


# --------------------------------------------------------------------------------------------
# check_urdf(): warnings
# --------------------------------------------------------------------------------------------


def test_check_warns_missing_inertial(tmp_path: Path) -> None:
    path = _write(tmp_path, _two_link(l1=""))  # l1 massless, l2 (downstream) has mass
    with pytest.warns(URDFWarning, match="link 'l1' has no <inertial>"):
        issues = check_urdf(path)
    assert len(issues) == 1
    assert "Pinocchio will treat it as massless" in issues[0]
    assert "singular" not in issues[0]


def test_check_warns_singular_when_subtree_massless(tmp_path: Path) -> None:
    issues = check_urdf(_write(tmp_path, _two_link(l2="")), warn=False)
    assert len(issues) == 1
    assert "link 'l2'" in issues[0]
    assert "singular" in issues[0]


def test_check_warns_missing_effort_on_continuous(tmp_path: Path) -> None:
    path = _write(tmp_path, _two_link(t2="continuous", j2=""))
    with pytest.warns(URDFWarning, match="joint 'j2' has no effort limit; torque saturation"):
        issues = check_urdf(path)
    expected = (
        f"URDF {path}: joint 'j2' has no effort limit; torque saturation will be disabled for it"
    )
    assert issues == [expected]


def test_check_warns_missing_position_bounds_and_zero_effort(tmp_path: Path) -> None:
    body = _two_link(
        j1='<limit effort="0" velocity="1" lower="-1" upper="1"/>',
        j2='<limit effort="1" velocity="1"/>',
    )
    issues = check_urdf(_write(tmp_path, body), warn=False)
    assert len(issues) == 2
    assert "joint 'j1' has effort limit 0.0" in issues[0]
    assert "joint 'j2' <limit> has no lower/upper" in issues[1]


def test_check_warns_triangle_inequality(tmp_path: Path) -> None:
    bad = (
        '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0" '
        'ixz="0" iyz="0"/></inertial>'
    )
    with pytest.warns(URDFWarning, match="link 'l2' violates the triangle inequality"):
        issues = check_urdf(_write(tmp_path, _two_link(l2=bad)))
    assert len(issues) == 1


def test_check_warn_false_emits_nothing(tmp_path: Path) -> None:
    path = _write(tmp_path, _two_link(l1="", t2="continuous", j2=""))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(check_urdf(path, warn=False)) == 2


def test_check_accepts_massless_frames(tmp_path: Path) -> None:
    zero = f'<inertial><mass value="0"/>{ZERO_INERTIA}</inertial>'
    point = f'<inertial><mass value="0.1"/>{ZERO_INERTIA}</inertial>'
    body = "\n".join(
        [
            '<link name="world"/>',
            _link("base", zero),
            _link("l1"),
            '<link name="tool0"/>',
            _link("sensor", point),
            _joint("fix", "world", "base", "fixed", ""),
            _joint("j1", "base", "l1"),
            _joint("tool", "l1", "tool0", "fixed", ""),
            _joint("ft", "l1", "sensor", "fixed", ""),
        ]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_urdf(_write(tmp_path, body)) == []


# --------------------------------------------------------------------------------------------
# registry
# --------------------------------------------------------------------------------------------


def test_shipped_names() -> None:
    assert SHIPPED == {
        "two-link": "two_link_planar.urdf",
        "chain-6": "chain_6.urdf",
        "two-link-point": "two_link_point_mass.urdf",
    }
    assert robots.robots_dir().is_dir()


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_files_are_valid(name: str) -> None:
    if not (robots.robots_dir() / SHIPPED[name]).is_file():
        pytest.skip(f"{SHIPPED[name]} not written yet")
    path = shipped_path(name)
    assert check_urdf(path) == []
    model = pin.buildModelFromUrdf(str(path))
    assert model.nq == model.nv >= 1


def test_shipped_chain6_matches_generator() -> None:
    assert shipped_path("chain-6").read_bytes() == chain(6).read_bytes()


def test_shipped_unknown_name() -> None:
    with pytest.raises(UnknownNameError, match="two-link"):
        shipped_path("three-link")


def test_available_robots() -> None:
    names = available_robots()
    assert set(SHIPPED) <= set(names)
    assert set(robots.EXAMPLE_ROBOT_DATA_ARMS) <= set(names)
    assert "chain:N" in names
    assert all(isinstance(d, str) and d and "\n" not in d for d in names.values())


@pytest.mark.parametrize("name", robots.EXAMPLE_ROBOT_DATA_ARMS)
def test_example_robot_data_arms(name: str) -> None:
    erd = pytest.importorskip("example_robot_data")
    if name in FIXED_BASE_ERD:  # example-robot-data adds a free flyer: the URDF fixed-base
        df_path = str(_erd_urdf(name))
        model = pin.buildModelFromUrdf(df_path)
    else:
        loader = erd.robots_loader.ROBOTS[name]()
        df_path, model = loader.df_path, loader.robot.model
    assert model.nq == model.nv >= 6
    assert model.joints[1].shortname() != "JointModelFreeFlyer"
    assert check_urdf(df_path, warn=False) == []
