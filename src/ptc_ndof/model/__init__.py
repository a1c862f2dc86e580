"""The robot: a loaded arm (:class:`Robot`), loading from any spec, URDF guards and checks,
generated n-link chains and the robot registry.

It imports nothing of ptc_ndof but :mod:`ptc_ndof.errors` and :mod:`ptc_ndof.support`: no
control law, no plant, no simulation. One concept per module:

* :mod:`ptc_ndof.model.robot`: :class:`Robot` (Pinocchio model + geometry + its URDF path),
  locking, nominal scaling, payloads.
* :mod:`ptc_ndof.model.loading`: :func:`load_robot` (any spec) and its default locks.
* :mod:`ptc_ndof.model.erd`: the example-robot-data arms.
* :mod:`ptc_ndof.model.urdf_guard`: size, depth, encoding and number limits before any parser.

* :mod:`ptc_ndof.model.generator`: :func:`chain` writes the URDF of an n-link serial arm.
* :mod:`ptc_ndof.model.urdf_check`: :func:`check_urdf` rejects URDFs Pinocchio would refuse
  or silently corrupt, and warns about incomplete ones.
* :mod:`ptc_ndof.model.registry`: the shipped URDFs, the example-robot-data arms, every
  name's :class:`RobotCase` and :func:`available_robots`.

The :class:`~ptc_ndof.model.robot.Robot` class itself (a loaded model) is in :mod:`ptc_ndof.robot`.
"""

from __future__ import annotations

from ptc_ndof.model.generator import GRAVITY, MAX_CHAIN_LINKS, TIP_FRAME, chain
from ptc_ndof.model.loading import DEFAULT_LOCKS, is_robot_wrapper, load_robot, robot_label
from ptc_ndof.model.registry import (
    ARM_CASE,
    CASES,
    CHAIN_CASE,
    EXAMPLE_ROBOT_DATA_ARMS,
    PAPER_CASE,
    SHIPPED,
    RobotCase,
    available_robots,
    case_for,
    robots_dir,
    shipped_path,
)
from ptc_ndof.model.robot import Robot
from ptc_ndof.model.urdf_check import check_urdf

__all__ = [
    "ARM_CASE",
    "CASES",
    "CHAIN_CASE",
    "DEFAULT_LOCKS",
    "EXAMPLE_ROBOT_DATA_ARMS",
    "GRAVITY",
    "MAX_CHAIN_LINKS",
    "PAPER_CASE",
    "SHIPPED",
    "TIP_FRAME",
    "Robot",
    "RobotCase",
    "available_robots",
    "case_for",
    "chain",
    "check_urdf",
    "is_robot_wrapper",
    "load_robot",
    "robot_label",
    "robots_dir",
    "shipped_path",
]
