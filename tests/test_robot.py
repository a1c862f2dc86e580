"""robot.py: Pinocchio on the shipped 2-DOF URDF equals the paper's closed-form M, C, G
(docs/algorithm.md §5), and the nominal model is the true one scaled by nominal_mass_scale;
robot.case holds the paper's reference and initial state."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import ptc_ndof
from ptc_ndof.controllers import NominalModel
from ptc_ndof.errors import ParameterError

G = 9.81


def closed_form(q: np.ndarray, v: np.ndarray, m: float = 1.0, length: float = 1.0, lc: float = 0.5):
    """The paper's M, C, G for m1 = m2 = m, l1 = l, I = m l²/4 about the COM."""
    inertia = m * length**2 / 4
    p1 = m * lc**2 + m * length**2 + inertia
    p2 = m * lc**2 + inertia
    p3 = m * length * lc
    p4 = m * lc + m * length
    p5 = m * lc
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    M = np.array([[p1 + p2 + 2 * p3 * c2, p2 + p3 * c2], [p2 + p3 * c2, p2]])
    C = np.array([[-p3 * v[1] * s2, -p3 * (v[0] + v[1]) * s2], [p3 * v[0] * s2, 0.0]])
    Gv = np.array([p4 * G * c1 + p5 * G * c12, p5 * G * c12])
    return M, C, Gv


def random_states(rng: np.random.Generator, count: int = 60):
    for _ in range(count):
        yield rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)


def test_two_link_matches_closed_form(two_link, rng):
    model = two_link.model
    data = model.createData()
    assert model.nq == model.nv == 2
    for q, v, a in random_states(rng):
        M, C, Gv = closed_form(q, v)
        M_pin = pin.crba(model, data, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        np.testing.assert_allclose(M_pin, M, atol=1e-10)
        np.testing.assert_allclose(pin.computeCoriolisMatrix(model, data, q, v), C, atol=1e-10)
        np.testing.assert_allclose(pin.computeGeneralizedGravity(model, data, q), Gv, atol=1e-10)
        np.testing.assert_allclose(pin.rnea(model, data, q, v, a), M @ a + C @ v + Gv, atol=1e-10)


def test_nominal_scaling_is_the_papers_mass_mismatch(two_link, rng):
    nominal = two_link.scaled(1.8)
    model, data = nominal.model, nominal.model.createData()
    for q, v, a in random_states(rng, 20):
        M, C, Gv = closed_form(q, v, m=1.8)  # m0 = 1.8 kg, same lengths
        np.testing.assert_allclose(pin.rnea(model, data, q, v, a), M @ a + C @ v + Gv, atol=1e-10)
    assert nominal.total_mass() == pytest.approx(1.8 * two_link.total_mass())
    assert two_link.total_mass() == pytest.approx(2.0)  # the true arm is untouched


def test_nominal_torque_is_one_rnea_call(panda, rng):
    nominal = NominalModel(panda.scaled(1.8))
    data = nominal.model.createData()
    for _ in range(10):
        q = pin.randomConfiguration(nominal.model)
        v, u = rng.normal(size=(2, panda.nv))
        M = pin.crba(nominal.model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        expected = M @ u + pin.nonLinearEffects(nominal.model, data, q, v)
        np.testing.assert_allclose(nominal.torque(q, v, u), expected, atol=1e-9)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_mass_scale_is_rejected(two_link, bad):
    with pytest.raises(ParameterError, match="nominal mass scale"):
        two_link.scaled(bad)


def test_panda_fingers_locked_by_default(panda):
    assert panda.nv == 7
    assert "panda_finger_joint1" not in panda.joint_names
    assert ptc_ndof.load_robot("panda", lock=[]).nv == 9


def test_robot_case_gives_the_paper_reference_and_initial_state():
    from ptc_ndof.model.loading import load_robot
    from ptc_ndof.scenario import Scenario
    from ptc_ndof.simulation.references import make_reference, step_target

    two_link = load_robot("two-link")
    q, v, _ = make_reference("sine", two_link)(0.0)
    np.testing.assert_allclose(q, [0.0, 1.0], atol=1e-12)  # [sin 0, cos 0]
    np.testing.assert_allclose(v, [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(step_target(two_link), two_link.case.step_target)
    np.testing.assert_allclose(Scenario(duration=0.01).build().q0, two_link.case.q0)
