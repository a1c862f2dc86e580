"""The sampled-loop guards of a reaching-law controller, and the designed first guess of a
search (docs/algorithm.md §9, steps 6-7).

- ``reach_slope`` = 1 / (c dt) (:func:`ptc_ndof.laws.reaching.sampled_slope_limit`, c measured
  on the world's plant by :func:`~ptc_ndof.design.gains.acceleration_ratio`): one step of the
  reaching term alone never carries s past 0;
- ``torque_limit``: the plant's effort limits, when the plant saturates, so the controller
  clips its own command with the Actor's anti-windup.

The tuner asks for both here (and for :func:`designed_start`); it does not compute gains.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Iterable, Set
from typing import TYPE_CHECKING

import numpy as np

from ptc_ndof.design.gains import acceleration_ratio, suggest_gains
from ptc_ndof.errors import PtcError
from ptc_ndof.laws.reaching import sampled_slope_limit

if TYPE_CHECKING:
    from ptc_ndof.controllers import Controller
    from ptc_ndof.simulation.world import World

__all__ = ["designed_start", "sampled_loop_guards"]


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


def designed_start(world: World, controller: Controller, names: Iterable[str]) -> dict[str, float]:
    """:func:`~ptc_ndof.design.gains.suggest_gains` of the world as one number per name (the
    largest over the joints; the controller's own value for a name the designer does not
    set), for a reaching-law controller; ``{}`` for other laws or when the design fails."""
    if not type(controller).uses_reaching_law:
        return {}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gains = suggest_gains(
                scenario=world, actor=bool(getattr(controller.params, "actor", True))
            )
    except PtcError:
        return {}
    start = {}
    for name in names:
        value = gains.get(name, getattr(controller.params, name))
        start[name] = float(np.max(np.asarray(value, dtype=float)))
    return start
