"""The sampled-loop guards of a reaching-law controller (docs/algorithm.md §9, steps 6-7).

- ``reach_slope`` = 1 / (c dt) (:func:`ptc_ndof.laws.reaching.sampled_slope_limit`, c measured
  on the world's plant by :func:`~ptc_ndof.design.gains.acceleration_ratio`): one step of the
  reaching term alone never carries s past 0;
- ``torque_limit``: the plant's effort limits, when the plant saturates, so the controller
  clips its own command with the Actor's anti-windup.

The tuner asks for both here (and for its designed start and ranges,
:mod:`ptc_ndof.design.ranges`); it does not compute gains.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Set
from typing import TYPE_CHECKING

from ptc_ndof.design.gains import acceleration_ratio
from ptc_ndof.laws.reaching import sampled_slope_limit

if TYPE_CHECKING:
    from ptc_ndof.controllers import Controller
    from ptc_ndof.simulation.world import World

__all__ = ["sampled_loop_guards"]


def sampled_loop_guards(
    world: World, controller: Controller, given: Set[str]
) -> dict[str, float | list[float]]:
    """``reach_slope`` and ``torque_limit`` for a ``controller`` whose parameters have them,
    where the user set neither (``given``: the names the user fixed)."""
    names = {f.name for f in dataclasses.fields(controller.params)}
    guards: dict[str, float | list[float]] = {}
    if "reach_slope" in names and "reach_slope" not in given:
        guards["reach_slope"] = sampled_slope_limit(world.dt, acceleration_ratio(world))
    params = world.plant_params
    if (
        "torque_limit" in names
        and "torque_limit" not in given
        and (params.saturate or params.torque_limit is not None)
    ):
        guards["torque_limit"] = world.plant.effort.tolist()
    return guards
