"""The benchmark's cells checked before any run, as ``run`` checks its scenario: every plant
spec builds its true plant on every robot, every controller spec builds its controller, so a
``mujoco:damping=abc`` or a ``ptc-rlc:k=abc`` is one line naming the spec, not a matrix of
"error" rows."""

from __future__ import annotations

import dataclasses
import functools
import warnings
from collections.abc import Sequence
from typing import Any

from ptc_ndof.errors import MissingDependencyError, ParameterError, PtcError
from ptc_ndof.scenario import Scenario
from ptc_ndof.support.validation import short

__all__ = ["check_cells"]


def check_cells(
    base: Scenario, robots: Sequence[str], plants: Sequence[Any], controllers: Sequence[Any]
) -> None:
    """Build each robot × plant world and each controller on it (no run).

    Args:
        base: The benchmark's scenario (duration, dt, Tc, mass scale, seed).
        robots: Robot specs.
        plants: Parsed plant specs (``label``, ``name``, ``options``).
        controllers: Parsed controller specs.

    Raises:
        ParameterError: naming the spec, the robot and what is wrong.
        MissingDependencyError: an engine's package is missing.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the runs report their own warnings
        for robot in robots:
            world = None
            for plant in plants:
                scenario = dataclasses.replace(
                    base, robot=robot, plant={"engine": plant.name, **plant.options}
                )
                built = _checked(scenario.world, "plant", plant.label, robot)
                world = world or (scenario, built)
            if world is None:
                continue
            scenario, built_world = world
            for ctrl in controllers:
                cell = dataclasses.replace(
                    scenario, controller=ctrl.name, controller_params=dict(ctrl.options)
                )
                build = functools.partial(cell.build, world=built_world)
                _checked(build, "controller", ctrl.label, robot)


def _checked(build: Any, kind: str, label: str, robot: str) -> Any:
    try:
        return build()
    except MissingDependencyError:
        raise
    except PtcError as exc:
        raise ParameterError(f"benchmark {kind} {label!r} on {robot!r}: {short(exc, 300)}") from exc
