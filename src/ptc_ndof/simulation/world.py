"""The world of a task, built once: the robot, its nominal model, the true plant, the
reference, the timing and the initial state; everything a run needs but the controller.

A :class:`~ptc_ndof.scenario.Scenario` is the description (plain data, it pickles); its
:meth:`~ptc_ndof.scenario.Scenario.world` is the built object. The gain designer, the
feasibility check, the tuner and the batched loop take the world, so nothing rebuilds a
scenario (or re-reads its URDF) to read one property of it. Robots are loaded once per process
(:func:`ptc_ndof.model.loading.load_robot` keeps a cache of copies), so building the world of
a second scenario on the same robot costs its plant and reference only.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from ptc_ndof.plant import Plant, PlantParams, make_plant

if TYPE_CHECKING:
    from ptc_ndof.model.robot import Robot
    from ptc_ndof.plant.disturbance import DisturbanceFn
    from ptc_ndof.simulation.references import Reference

__all__ = ["World", "WorldSource", "as_world"]


@dataclass(frozen=True, eq=False)
class World:
    """A built task (see the module docstring).

    Attributes:
        robot: The arm as loaded (the controller's kinematics, the true masses).
        nominal: The controller's model, ``robot.scaled(nominal_mass_scale)``.
        true: The arm the plant integrates (``robot`` itself, or the scenario's true robot).
        plant: A true plant of ``plant_params`` (its state is reset by every run).
        reference: The joint-angle reference.
        dt: s, control period = integration step.
        duration: s, simulated time.
        q0: (nq,) initial configuration. v0: (nv,) initial velocity, rad/s.
        nominal_mass_scale: Nominal masses = this × true masses.
        seed: The plant's sensor-noise seed.
        disturbance: The user's f(t, q, v) -> (nv,) N·m, or None.
        Tc: s, the predefined convergence time given to controllers that take it.
    """

    robot: Robot
    nominal: Robot
    true: Robot
    plant: Plant
    reference: Reference
    dt: float
    duration: float
    q0: np.ndarray
    v0: np.ndarray
    nominal_mass_scale: float = 1.8
    seed: int = 0
    disturbance: DisturbanceFn | None = None
    Tc: float = 4.5

    @property
    def plant_params(self) -> PlantParams:
        """The true plant's settings."""
        return self.plant.params

    @property
    def n(self) -> int:
        """Number of actuated joints (nv)."""
        return int(self.robot.nv)

    def make_plant(self, params: PlantParams | None = None, seed: int | None = None) -> Plant:
        """A new true plant of this world (own state), with other settings or seed if given."""
        return make_plant(
            self.true,
            self.plant.params if params is None else params,
            self.dt,
            seed=self.seed if seed is None else int(seed),
            disturbance=self.disturbance,
        )

    def with_plant(self, params: PlantParams, seed: int | None = None) -> World:
        """This world with another true plant (same robot, reference and timing)."""
        plant = self.make_plant(params, seed)
        return dataclasses.replace(self, plant=plant, seed=plant.seed)


@runtime_checkable
class WorldSource(Protocol):
    """Anything that builds a :class:`World` (a :class:`~ptc_ndof.scenario.Scenario`)."""

    def world(self) -> World:
        """The built world."""
        ...


def as_world(obj: World | WorldSource) -> World:
    """``obj`` itself if it is a World, else ``obj.world()``."""
    return obj if isinstance(obj, World) else obj.world()
