"""Point masses and other legal inertias: a zero or positive semi-definite rotational inertia
loads and simulates, only negative principal moments are errors, a triangle-inequality violation
is a URDFWarning naming the link; the shipped point-mass arm matches the textbook M(q);
load_robot and Scenario take a pinocchio.RobotWrapper."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pinocchio as pin
import pytest

from ptc_ndof import metrics
from ptc_ndof.errors import RobotLoadError, URDFError, URDFWarning
from ptc_ndof.model import SHIPPED, available_robots, case_for, check_urdf, shipped_path
from ptc_ndof.model.loading import load_robot
from ptc_ndof.model.robot import Robot
from ptc_ndof.scenario import Scenario

M1 = M2 = 1.0  # kg, the shipped point masses
L1 = L2 = 1.0  # m
G = 9.81


def _textbook_M(q: np.ndarray) -> np.ndarray:
    """Point masses at the link ends (Spong et al., Craig): the closed-form M(q)."""
    c2 = np.cos(q[1])
    m11 = M1 * L1**2 + M2 * (L1**2 + L2**2 + 2 * L1 * L2 * c2)
    m12 = M2 * (L2**2 + L1 * L2 * c2)
    return np.array([[m11, m12], [m12, M2 * L2**2]])


def _textbook_G(q: np.ndarray) -> np.ndarray:
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return np.array([(M1 + M2) * G * L1 * c1 + M2 * G * L2 * c12, M2 * G * L2 * c12])


@pytest.fixture(scope="module")
def point() -> Robot:
    return load_robot("two-link-point")


def test_the_shipped_point_mass_arm_is_registered_and_checks_clean():
    assert SHIPPED["two-link-point"] == "two_link_point_mass.urdf"
    assert "point masses" in available_robots()["two-link-point"]
    assert case_for("two-link-point").plant == "paper"
    assert not case_for("two-link-point").paper_case
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_urdf(shipped_path("two-link-point")) == []


def test_point_masses_have_zero_rotational_inertia(point):
    for inertia in point.model.inertias[1:]:
        assert inertia.mass == pytest.approx(1.0)
        np.testing.assert_allclose(inertia.inertia, np.zeros((3, 3)), atol=0)


@pytest.mark.parametrize("q", [(0.0, 0.0), (0.3, 0.7), (-1.2, 2.5), (2.0, -np.pi)])
def test_mass_matrix_and_gravity_match_the_textbook(point, q):
    q = np.array(q)
    np.testing.assert_allclose(point.mass_matrix(q), _textbook_M(q), rtol=1e-12, atol=1e-12)
    g = pin.computeGeneralizedGravity(point.model, point.model.createData(), q)
    np.testing.assert_allclose(g, _textbook_G(q), rtol=1e-12, atol=1e-12)


def test_point_mass_arm_tracks_on_pinocchio():
    result = Scenario(robot="two-link-point", duration=8.0).run()
    assert result.meta["status"] == "complete"
    summary = metrics.summary(result)
    assert summary["ss_rms"] < 5e-3
    assert summary["peak_torque"] < 200.0  # inside the URDF's effort limits


def test_mujoco_refuses_the_point_masses_with_the_fix():
    pytest.importorskip("mujoco")
    with pytest.raises(
        RobotLoadError,
        match=r"link 'link1' has a zero principal moment.*"
        r"engine='pinocchio'",
    ):
        Scenario(robot="two-link-point", duration=0.1, plant={"engine": "mujoco"}).run()


def _urdf(tmp_path, inertia: str, name: str = "arm") -> str:
    text = shipped_path("two-link-point").read_text()
    zero = '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>'
    path = tmp_path / f"{name}.urdf"
    path.write_text(text.replace(zero, inertia, 1))
    return str(path)


def test_a_thin_rod_psd_tensor_loads_without_warning(tmp_path):
    rod = '<inertia ixx="0" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/>'
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot = load_robot(_urdf(tmp_path, rod))
    assert np.linalg.eigvalsh(robot.model.inertias[1].inertia)[0] == 0.0


def test_a_negative_moment_is_an_error(tmp_path):
    negative = '<inertia ixx="-0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>'
    with pytest.raises(
        URDFError,
        match=r"link 'link1' has an inertia tensor that is not "
        r"positive semi-definite",
    ):
        load_robot(_urdf(tmp_path, negative))


def test_a_triangle_violation_warns_naming_the_link_and_still_loads(tmp_path):
    flat = '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0.1"/>'  # 0 + 0 < 0.1
    path = _urdf(tmp_path, flat)
    with pytest.warns(URDFWarning, match=r"link 'link1' violates the triangle inequality"):
        issues = check_urdf(path)
    assert len(issues) == 1
    with pytest.warns(URDFWarning):
        robot = load_robot(path)
    assert robot.model.inertias[1].inertia[2, 2] == pytest.approx(0.1)


def test_load_robot_and_scenario_take_a_robot_wrapper():
    erd = pytest.importorskip("example_robot_data")
    wrapper = erd.load("ur5")
    robot = load_robot(wrapper)
    assert robot.nv == 6 and robot.urdf_path is not None and robot.urdf_path.is_file()
    np.testing.assert_allclose(robot.q_home, wrapper.q0)
    assert robot.visual_model is not None
    scn = Scenario(robot=wrapper, duration=0.2)
    assert isinstance(scn.robot, Robot)  # converted: a RobotWrapper does not pickle
    again = pickle.loads(pickle.dumps(scn))
    a, b = scn.run(), again.run()
    np.testing.assert_array_equal(a.q, b.q)
    named = Scenario(robot="ur5", duration=0.2).run()
    np.testing.assert_allclose(a.q, named.q, rtol=0, atol=1e-12)
    assert a.meta["robot"] == wrapper.model.name  # a JSON-able label, not the object


def test_robot_wrapper_built_from_the_shipped_urdf(point):
    wrapper = pin.RobotWrapper.BuildFromURDF(str(shipped_path("two-link-point")))
    robot = load_robot(wrapper, lock=[])
    np.testing.assert_allclose(
        robot.mass_matrix(np.array([0.3, 0.7])), _textbook_M(np.array([0.3, 0.7])), rtol=1e-12
    )
