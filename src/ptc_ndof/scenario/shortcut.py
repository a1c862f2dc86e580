"""``ptc_ndof.run(...)``: build and run a Scenario in one call, every field a typed keyword."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

from ptc_ndof.model.loading import RobotSpec
from ptc_ndof.plant import PlantParams
from ptc_ndof.plant.disturbance import DisturbanceFn
from ptc_ndof.scenario.core import Scenario, check_gains, registry_name
from ptc_ndof.simulation.loop import DivergenceGuard
from ptc_ndof.simulation.references import ReferenceSpec
from ptc_ndof.simulation.result import Result
from ptc_ndof.support.types import Gain

__all__ = ["run"]


def run(
    *,
    robot: RobotSpec = Scenario.robot,
    controller: str = Scenario.controller,
    reference: ReferenceSpec = Scenario.reference,
    duration: float = Scenario.duration,
    dt: float = Scenario.dt,
    Tc: float = Scenario.Tc,
    nominal_mass_scale: float = Scenario.nominal_mass_scale,
    controller_params: Mapping[str, Any] | None = None,
    plant: PlantParams | Mapping[str, Any] | None = Scenario.plant,
    q0: Iterable[float] | None = Scenario.q0,
    v0: Iterable[float] | None = Scenario.v0,
    lock: Iterable[str] | None = Scenario.lock,
    seed: int = Scenario.seed,
    true_robot: RobotSpec | None = Scenario.true_robot,
    disturbance: DisturbanceFn | None = Scenario.disturbance,
    log_every: int = Scenario.log_every,
    progress: bool | None = False,
    guard: DivergenceGuard = DivergenceGuard(),
    **gains: Gain,
) -> Result:
    """Build and run a :class:`Scenario` in one call: ``run(robot="panda", duration=5, k=40)``.

    Every keyword but the last three is the :class:`Scenario` field of that name (same
    default, same meaning); ``progress`` and ``guard`` go to :meth:`Scenario.run`; any other
    keyword is a gain of the controller (a field of its Params, e.g. ``k``, ``eta_a``),
    added to ``controller_params``.

    Raises:
        ParameterError: a keyword is neither a field, nor a gain of the controller (the
            message suggests the closest name and says whether it is a scenario field, a
            plant option or a gain), or has an impossible value.
        UnknownNameError: unknown controller, reference or robot name.
        SimulationDiverged: the run left the guard's bounds (``exc.result``: the partial run).
    """
    if isinstance(controller, str):  # else Scenario says what a controller name is
        controller = registry_name(controller)
        check_gains(controller, gains)
    scenario = Scenario(
        robot=robot,
        controller=controller,
        reference=reference,
        duration=duration,
        dt=dt,
        Tc=Tc,
        nominal_mass_scale=nominal_mass_scale,
        controller_params={**(controller_params or {}), **gains},
        plant=plant if isinstance(plant, PlantParams) or plant is None else dict(plant),
        q0=None if q0 is None else tuple(q0),
        v0=None if v0 is None else tuple(v0),
        lock=None if lock is None else tuple(lock),
        seed=seed,
        true_robot=true_robot,
        disturbance=disturbance,
        log_every=log_every,
    )
    return scenario.run(progress=progress, guard=guard)
