"""so100 / so101: fixed-base arms example-robot-data ships with a free-flyer root."""

from __future__ import annotations

import numpy as np
import pytest

from ptc_ndof import Robot, Scenario, load_robot
from ptc_ndof.errors import RobotLoadError
from ptc_ndof.model import EXAMPLE_ROBOT_DATA_ARMS

erd = pytest.importorskip("example_robot_data")


@pytest.fixture(scope="module", params=["so100", "so101"])
def so_arm(request: pytest.FixtureRequest) -> Robot:
    return load_robot(request.param)  # meshes included: ~2-6 s, so once per module


def test_so_arms_load_fixed_base(so_arm: Robot) -> None:
    robot = so_arm
    assert robot.spec in EXAMPLE_ROBOT_DATA_ARMS
    assert robot.nq == robot.nv == 6
    assert robot.model.joints[1].shortname() != "JointModelFreeFlyer"
    assert robot.joint_names[0] == "shoulder_pan"
    assert robot.visual_model is not None and robot.visual_model.ngeoms > 0
    assert 0.5 < robot.total_mass() < 2.0


def test_so_arms_closed_loop_with_default_gains(so_arm: Robot) -> None:
    result = Scenario(robot=so_arm.spec, duration=1.0).run(robot=so_arm)
    assert result.meta["status"] == "complete"
    assert result.t.size == 1000
    for arr in (result.q, result.tau, result.e1):
        assert np.all(np.isfinite(arr))
    assert np.max(np.abs(result.e1[-1])) < 0.2


def test_floating_base_message_suggests_names_that_exist() -> None:
    with pytest.raises(RobotLoadError, match="floating-base") as info:
        load_robot("solo12")
    message = str(info.value)
    assert "iiwa" not in message
    suggested = message.split("(try ")[1].split(", or")[0].split(", ")
    assert suggested and all(name in erd.robots_loader.ROBOTS for name in suggested)
