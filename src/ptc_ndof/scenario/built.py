"""What a Scenario builds: the world and the controller on it."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ptc_ndof.controllers import Controller
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant import Plant
from ptc_ndof.simulation.references import Reference
from ptc_ndof.simulation.world import World

__all__ = ["Built"]


class Built(NamedTuple):
    """The objects a Scenario builds."""

    robot: Robot
    nominal: Robot
    controller: Controller
    plant: Plant
    reference: Reference
    q0: np.ndarray
    v0: np.ndarray
    world: World
