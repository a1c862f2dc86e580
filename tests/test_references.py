"""References: the paper's trajectories, v_ref and a_ref consistent with q_ref, and the errors
of user callables and Reference subclasses."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from helpers import SHORT

from ptc_ndof import Scenario
from ptc_ndof.errors import TrajectoryError, UnknownNameError
from ptc_ndof.simulation.references import REFERENCES, Reference, make_reference


@pytest.mark.parametrize("name", REFERENCES)
@pytest.mark.parametrize("robot_name", ["two_link", "panda"])
def test_derivatives_are_consistent(name, robot_name, request):
    robot = request.getfixturevalue(robot_name)
    ref = make_reference(name, robot)
    t = np.linspace(0.05, 6.0, 4001)  # avoids the min-jerk corners at 0 and 2 s only via FD
    q, v, a = ref.sample(t)
    dt = t[1] - t[0]
    inner = slice(1, -1)
    fd_v = (q[2:] - q[:-2]) / (2 * dt)
    fd_a = (v[2:] - v[:-2]) / (2 * dt)
    np.testing.assert_allclose(v[inner], fd_v, atol=1e-4)
    smooth = np.abs(t[inner] - 2.0) > 2 * dt  # min-jerk a_ref has a kink at the end of the move
    np.testing.assert_allclose(a[inner][smooth], fd_a[smooth], atol=1e-3)


def test_two_link_sine_is_the_papers(two_link):
    q, v, a = make_reference("sine", two_link)(0.8)
    np.testing.assert_allclose(q, [np.sin(0.8), np.cos(0.8)])
    np.testing.assert_allclose(v, [np.cos(0.8), -np.sin(0.8)])
    np.testing.assert_allclose(a, [-np.sin(0.8), -np.cos(0.8)])
    q, _, _ = make_reference("high-frequency", two_link)(0.3)
    np.testing.assert_allclose(q, [0.5 * np.sin(0.9), 0.5 * np.cos(0.9)])


def test_panda_references_stay_inside_joint_limits(panda):
    lo, hi = panda.position_limits
    for name in REFERENCES:
        q, _, _ = make_reference(name, panda).sample(np.linspace(0, 20, 2001))
        assert np.all(q >= lo) and np.all(q <= hi), name


def test_callable_reference_is_checked(two_link):
    ref = make_reference(lambda t: ([t, 0.0], [1.0, 0.0], [0.0, 0.0]), two_link)
    q, _, _ = ref(2.0)
    np.testing.assert_allclose(q, [2.0, 0.0])
    with pytest.raises(TrajectoryError, match="shape"):
        make_reference(lambda t: ([t], [1.0], [0.0]), two_link)(0.0)
    with pytest.raises(TrajectoryError, match="raised"):
        make_reference(lambda t: 1 / 0, two_link)(0.0)
    with pytest.raises(TrajectoryError, match="NaN"):
        make_reference(lambda t: ([np.nan, 0], [0, 0], [0, 0]), two_link)(0.0)


def test_unknown_reference_lists_known(two_link):
    with pytest.raises(UnknownNameError, match="sine"):
        make_reference("zigzag", two_link)


class _BrokenReference(Reference):
    n = 2

    def sample(self, t: np.ndarray) -> Any:
        return np.zeros(len(t))  # one array where three are due


class _RaisingReference(Reference):
    n = 2

    def sample(self, t: np.ndarray) -> Any:
        raise KeyError("lookup table")


@pytest.mark.parametrize(
    ("reference", "fragment"),
    [
        (_BrokenReference(), "_BrokenReference.sample raised ValueError"),
        (_RaisingReference(), "_RaisingReference.sample raised KeyError"),
    ],
)
def test_reference_subclass_failures_are_trajectory_errors(reference, fragment):
    with pytest.raises(TrajectoryError, match=fragment):
        Scenario(reference=reference, duration=SHORT).run()
