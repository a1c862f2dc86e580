"""Scenario: everything that defines a run (robot, controller, reference, plant, timing).

``Scenario()`` is the paper's 2-DOF case: PTC-RLC with Table 1 gains on the two-link arm, the
reference q_d = [sin t, cos t], q(0) = [0.5, 0.5], v(0) = 0, dt = 1 ms, 50 s, nominal masses
1.8 × true, and the paper's friction/disturbance. Scenarios are plain data: they pickle, so
sweeps can ship them to worker processes.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ptc_ndof.controllers import controller_class, make_controller
from ptc_ndof.design.feasibility import precheck, warn_if_infeasible
from ptc_ndof.design.gains import default_gains
from ptc_ndof.errors import DisturbanceError, ParameterError, ShapeError, UnknownNameError
from ptc_ndof.model.loading import (
    RobotSpec,
    is_path_spec,
    is_robot_wrapper,
    load_robot,
    robot_label,
    robot_name,
)
from ptc_ndof.model.registry import SHIPPED
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant import PlantParams, default_plant_params, make_plant
from ptc_ndof.plant.disturbance import DisturbanceFn
from ptc_ndof.plant.disturbance import describe as describe_disturbance
from ptc_ndof.scenario.built import Built
from ptc_ndof.simulation.batch import BatchResult
from ptc_ndof.simulation.loop import DivergenceGuard, require_run_memory, simulate
from ptc_ndof.simulation.references import REFERENCES, Reference, ReferenceSpec, make_reference
from ptc_ndof.simulation.result import Result
from ptc_ndof.simulation.world import World
from ptc_ndof.support import validation
from ptc_ndof.support.suggest import check_names
from ptc_ndof.support.version import __version__

_DESIGNED: dict[tuple[Any, ...], dict[str, Any]] = {}
"""Designed default gains by (robot name, locks, controller, mass scale, plant, reference, dt)."""


def _named_robot(spec: str) -> bool:
    """A spec that names a shipped, example-robot-data or generated robot (not a file)."""
    text = spec.strip()
    return text in SHIPPED or text.startswith("chain:") or not is_path_spec(text)


@dataclass(frozen=True)
class Scenario:
    """A closed-loop experiment.

    Attributes:
        robot: Robot spec (see :func:`ptc_ndof.load_robot`: a name, URDF path, ``chain:N``, a
            :class:`~ptc_ndof.model.robot.Robot`, a ``pin.Model`` or a ``pinocchio.RobotWrapper``,
            which is turned into a Robot here so the scenario pickles). The nominal model
            is ``robot.scaled(nominal_mass_scale)``.
        controller: Registry name: ptc-rlc, baseline, ntsmc, ctpd.
        reference: Reference name (sine, high-frequency, step, min-jerk) or a callable.
        duration: s, simulated time.
        dt: s, control period = integration step.
        Tc: s, predefined convergence time (given to controllers whose class has
            ``takes_Tc``, e.g. PTC-RLC / Baseline; metrics report e1 at Tc).
        nominal_mass_scale: Nominal masses = this × true masses (the paper: 1.8).
        controller_params: Overrides of the controller's parameters. Unset gains come from
            :func:`ptc_ndof.design.gains.default_gains` (Table 1 on the paper's case,
            :func:`ptc_ndof.design.gains.suggest_gains` for reaching-law controllers elsewhere).
        plant: True-plant settings: a PlantParams, a dict of overrides of the robot's default
            (e.g. {"noise_q": 1e-3}), or None for the default (plant.default_plant_params).
        q0: Initial joint angles (None: the robot's ``case.q0``, [0.5, 0.5] on two-link; else
            reference(0) + 0.2 rad).
        v0: Initial velocities, rad/s (None: zeros).
        lock: Joints to lock (None: the robot's default).
        seed: Seed (integer ≥ 0) recorded with the result and seeding the plant's sensor noise.
        true_robot: The true arm, if not ``robot`` itself (any spec ``robot`` accepts), e.g. the
            identified model against the CAD one: the plant integrates this robot's dynamics,
            the controller still gets ``robot.scaled(nominal_mass_scale)``. Its joints must be
            ``robot``'s (names, order, types; :class:`~ptc_ndof.errors.JointMismatchError`
            otherwise); joints locked on ``robot`` are locked at the same values on it.
        log_every: Keep every k-th control step in the Result (1: all; the run and
            its divergence checks still use every step).
        disturbance: The user's generalised force f(t, q, v) -> (nv,) N·m, added to the plant's
            own friction and sinusoid (:mod:`ptc_ndof.disturbance`). A module-level function
            pickles (sweeps ship the scenario to worker processes); a lambda runs in-process.

    Raises:
        ParameterError: a field has an impossible value (checked at construction, so a typo
            fails before any robot is loaded; shapes are checked by :meth:`build`).
        UnknownNameError: unknown controller or reference name.
    """

    robot: RobotSpec = "two-link"
    controller: str = "ptc-rlc"
    reference: ReferenceSpec = "sine"
    duration: float = 50.0
    dt: float = 1e-3
    Tc: float = 4.5
    nominal_mass_scale: float = 1.8
    controller_params: dict[str, Any] = field(default_factory=dict)
    plant: PlantParams | dict[str, Any] | None = None
    q0: tuple[float, ...] | None = None
    v0: tuple[float, ...] | None = None
    lock: tuple[str, ...] | None = None
    seed: int = 0
    true_robot: RobotSpec | None = None
    disturbance: DisturbanceFn | None = None
    log_every: int = 1

    def __post_init__(self) -> None:
        for name in ("robot", "true_robot"):
            object.__setattr__(self, name, _robot_spec(name, getattr(self, name)))
        if self.disturbance is not None and not callable(self.disturbance):
            raise DisturbanceError(
                f"disturbance must be a callable f(t, q, v) -> (nv,) generalised force in N·m, "
                f"got {self.disturbance!r}"
            )
        validation.positive_scalar("duration", self.duration, "s (the simulated time)")
        validation.positive_scalar("dt", self.dt, "s (the control period)")
        validation.positive_scalar("Tc", self.Tc, "s (the predefined convergence time)")
        validation.positive_scalar(
            "nominal_mass_scale",
            self.nominal_mass_scale,
            "(1.0 = perfect model, the paper uses 1.8)",
        )
        if not isinstance(self.controller, str):
            raise UnknownNameError(
                f"controller must be a registry name (str), got {self.controller!r}"
            )
        # a display name or another spelling ("CT-PD", "Slotine–Li") → the registry name
        object.__setattr__(self, "controller", registry_name(self.controller))
        if isinstance(self.reference, str) and self.reference not in REFERENCES:
            raise UnknownNameError(
                f"unknown reference {self.reference!r}; known: {', '.join(REFERENCES)}, or pass "
                "a callable f(t) -> (q_ref, v_ref, a_ref)"
            )
        if not isinstance(self.controller_params, Mapping):
            raise ParameterError(
                f"controller_params must be a dict of NAME: value, got {self.controller_params!r}"
            )
        if not (self.plant is None or isinstance(self.plant, (PlantParams, Mapping))):
            raise ParameterError(
                f"plant must be a PlantParams, a dict of overrides or None, got {self.plant!r}"
            )
        validation.seed(self.seed)
        validation.integer("log_every", self.log_every, 1, "(keep every k-th step)")

    def with_params(self, **values: Any) -> Scenario:
        """Copy with fields replaced; other names go to ``controller_params`` (e.g. k=20)."""
        own = {f.name for f in dataclasses.fields(self)}
        direct = {k: v for k, v in values.items() if k in own}
        extra = {k: v for k, v in values.items() if k not in own}
        if extra:
            direct["controller_params"] = {**self.controller_params, **extra}
        return dataclasses.replace(self, **direct)

    def world(self, robot: Robot | None = None) -> World:
        """Build everything but the controller: robot, nominal model, true plant, reference,
        initial state (:class:`~ptc_ndof.simulation.world.World`). The robot comes from the
        process's cache of loaded robots (a copy of its own), or is ``robot`` if given."""
        if robot is None:
            robot = load_robot(self.robot, lock=self.lock)
        true = self.true_arm(robot)
        nominal = robot.scaled(self.nominal_mass_scale)
        plant_params = self.plant_params(robot)
        self.require_memory(robot, plant_params)
        plant = make_plant(
            true, plant_params, self.dt, seed=int(self.seed), disturbance=self.disturbance
        )
        reference = make_reference(self.reference, robot)
        q0, v0 = self._initial_state(robot, reference)  # cheap checks before the controller
        return World(
            robot=robot,
            nominal=nominal,
            true=true,
            plant=plant,
            reference=reference,
            dt=float(self.dt),
            duration=float(self.duration),
            q0=q0,
            v0=v0,
            nominal_mass_scale=float(self.nominal_mass_scale),
            seed=int(self.seed),
            disturbance=self.disturbance,
            Tc=float(self.Tc),
        )

    def require_memory(self, robot: Robot, plant_params: PlantParams) -> None:
        """Refuse a run of this scenario on ``robot`` whose arrays exceed the memory limit
        (:func:`~ptc_ndof.simulation.loop.require_run_memory`; an unknown controller name
        fails here too, before any work)."""
        takes_Tc = controller_class(self.controller).takes_Tc
        require_run_memory(
            duration=self.duration,
            dt=self.dt,
            n=robot.nv,
            nq=robot.nq,
            log_every=self.log_every,
            delay_steps=plant_params.delay_steps,
            Tc=self.Tc if takes_Tc else None,
        )

    def default_parameters(self, world: World) -> dict[str, Any]:
        """The gains the scenario uses where the user sets none:
        :func:`~ptc_ndof.design.gains.default_gains` on ``world``'s robot and plant.

        A robot given by registry name, a named reference and the same plant give the same
        design: it is computed once per process and copied (the sampled bound costs about
        50 ms on the Panda)."""
        key = None
        if isinstance(self.robot, str) and isinstance(self.reference, str):
            key = (
                self.robot, self.lock, self.controller, self.nominal_mass_scale,
                repr(world.plant_params), self.reference, self.dt,
            )  # fmt: skip
            if world.true is not world.robot or not _named_robot(self.robot):
                key = None
        if key is not None and key in _DESIGNED:
            return copy.deepcopy(_DESIGNED[key])
        gains = default_gains(
            world.robot,
            self.controller,
            nominal_mass_scale=self.nominal_mass_scale,
            plant_params=world.plant_params,
            reference=self.reference,
            dt=self.dt,
        )
        if key is not None:
            if len(_DESIGNED) >= 256:
                _DESIGNED.clear()
            _DESIGNED[key] = copy.deepcopy(gains)
        return gains

    def controller_parameters(
        self, world: World, *, defaults: Mapping[str, Any] | None = None
    ) -> dict[str, Any]:
        """The controller's parameters on ``world``: the designed defaults
        (:meth:`default_parameters`, or ``defaults`` if already computed for this world's
        plant) under the user's ``controller_params``, with dt (and Tc where the law takes
        it)."""
        if defaults is None:
            defaults = self.default_parameters(world)
        params = {**defaults, **self.controller_params}
        params.setdefault("dt", self.dt)
        if controller_class(self.controller).takes_Tc:
            params.setdefault("Tc", self.Tc)
        return params

    def build(self, robot: Robot | None = None, *, world: World | None = None) -> Built:
        """Build the world (or take ``world``, built by this scenario) and the controller."""
        check_gains(self.controller, self.controller_params)  # before the world is built
        if world is None:
            world = self.world(robot)
        controller = make_controller(
            self.controller, world.nominal, **self.controller_parameters(world)
        )
        return Built(
            world.robot,
            world.nominal,
            controller,
            world.plant,
            world.reference,
            world.q0,
            world.v0,
            world,
        )

    def true_arm(self, robot: Robot) -> Robot:
        """The true arm: ``robot`` itself, or :attr:`true_robot` with ``robot``'s locks (at
        the same values) and home configuration.

        Raises:
            JointMismatchError: the true robot's joints are not ``robot``'s.
        """
        if self.true_robot is None:
            return robot
        true = load_robot(self.true_robot, lock=[])
        if self.lock is not None:
            locks = tuple(self.lock)
        else:  # the nominal robot's locks (e.g. the Panda's fingers) that the true one has
            locks = tuple(j for j in robot.lock if true.model.existJointName(j))
        if locks:
            true = true.locked(locks, _lock_configuration(true, robot, locks))
        robot.check_same_joints(true, "the true robot")
        # same joints, same home: the plant's per-arm scalings (units="acceleration") use it
        return dataclasses.replace(true, q_home=robot.q_home.copy())

    def plant_params(self, robot: Robot) -> PlantParams:
        """The PlantParams of this scenario on ``robot`` (default + overrides if a dict)."""
        if isinstance(self.plant, PlantParams):
            return self.plant
        base = default_plant_params(robot)
        if not self.plant:
            return base
        kinds = name_kinds(self.controller)
        check_names(sorted(self.plant), kinds, _PLANT, "plant option(s) {}", "the options are")
        return dataclasses.replace(base, **self.plant)

    def _initial_state(self, robot: Robot, reference: Reference) -> tuple[np.ndarray, np.ndarray]:
        n = robot.nv
        if self.q0 is not None:
            angles = _vector("q0", self.q0, n)
        elif robot.case.q0 is not None:
            angles = _vector("the robot's default q0", robot.case.q0, n)
        else:
            angles = reference(0.0)[0] + 0.2
            if robot.is_euclidean:
                lo, hi = robot.position_limits
                angles = np.clip(angles, lo, hi)
        v0 = np.zeros(n) if self.v0 is None else _vector("v0", self.v0, n)
        q0 = angles if robot.is_euclidean else robot.angles_to_q(angles)
        return q0, v0

    def run_batch(self, variants: Sequence[Mapping[str, Any]], **options: Any) -> BatchResult:
        """:func:`ptc_ndof.run_batch` of this scenario (same options)."""
        from ptc_ndof.scenario.batch import run_batch  # (the batch module builds on Scenario)

        return run_batch(self, variants, **options)

    def run(
        self,
        *,
        progress: bool | None = False,
        robot: Robot | None = None,
        guard: DivergenceGuard = DivergenceGuard(),
    ) -> Result:
        """Build and simulate; the Result's meta records this scenario and the guard.

        Args:
            progress: True shows a progress bar, None only on an interactive terminal.
            robot: An already loaded robot (skips loading ``self.robot``).
            guard: Divergence bounds (see :class:`~ptc_ndof.simulation.loop.DivergenceGuard`).

        Raises:
            SimulationDiverged: the run left the guard's bounds; ``exc.result`` is the partial
                Result (``meta["status"] == "diverged"``), which can be saved.
        """
        built = self.build(robot)
        meta = self.describe(built)
        meta["guard"] = dataclasses.asdict(guard)
        report = precheck(built.plant, built.reference, self.duration)
        if report is not None:
            warn_if_infeasible(report)
        meta["feasibility"] = None if report is None else report.as_meta()
        return simulate(
            built.controller,
            built.plant,
            built.reference,
            duration=self.duration,
            q0=built.q0,
            v0=built.v0,
            meta=meta,
            guard=guard,
            progress=progress,
            log_every=self.log_every,
        )

    def describe(self, built: Built | None = None) -> dict[str, Any]:
        """JSON-able metadata: scenario fields, resolved parameters, version."""
        meta: dict[str, Any] = {
            "robot": robot_label(self.robot),
            "controller": self.controller,
            "reference": self.reference if isinstance(self.reference, str) else "callable",
            "duration": self.duration,
            "dt": self.dt,
            "Tc": self.Tc,
            "nominal_mass_scale": self.nominal_mass_scale,
            "seed": self.seed,
            "true_robot": None if self.true_robot is None else robot_label(self.true_robot),
            "disturbance": describe_disturbance(self.disturbance),
            "version": __version__,
        }
        if built is not None:
            meta["params"] = built.controller.describe()
            meta["plant"] = dataclasses.asdict(built.plant.params)
            meta["effort_limit"] = [
                x if math.isfinite(x) else None for x in built.plant.effort.tolist()
            ]
            lo, hi = built.robot.position_limits
            meta["position_limits"] = [
                [x if math.isfinite(x) else None for x in lo.tolist()],
                [x if math.isfinite(x) else None for x in hi.tolist()],
            ]
            meta["joint_names"] = built.robot.joint_names
        return meta


def _robot_spec(name: str, spec: Any) -> Any:
    """A robot spec as plain data: a RobotWrapper becomes a Robot (it does not pickle)."""
    if spec is None and name == "true_robot":
        return None
    if isinstance(spec, str):
        return robot_name(spec)  # "UR5" → "ur5": one spelling in the metadata
    if isinstance(spec, (Path, Robot, pin.Model)):
        return spec
    if is_robot_wrapper(spec):
        return load_robot(spec, lock=[])
    raise ParameterError(
        f"{name} must be a robot name, a URDF path, a Robot, a pinocchio.Model or a "
        f"pinocchio.RobotWrapper, got {type(spec).__name__} {spec!r}"
    )


def _lock_configuration(true: Robot, robot: Robot, locks: tuple[str, ...]) -> np.ndarray:
    """``true.q_home`` with each locked joint at the value it is locked at on ``robot``."""
    q = true.q_home.copy()
    for name in locks:
        value = robot.lock_values.get(name)
        if value is None or not true.model.existJointName(name):
            continue  # Robot.locked names the missing joint
        jid = true.model.getJointId(name)
        start, size = true.model.idx_qs[jid], true.model.nqs[jid]
        if size == len(value):
            q[start : start + size] = value
    return q


def _vector(name: str, value: Any, n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be {n} numbers, got {value!r}") from exc
    if arr.shape != (n,):
        raise ShapeError(f"{name} has shape {arr.shape}; the robot has {n} joints, give {n} values")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} contains NaN or inf: {value!r}")
    return arr


def registry_name(controller: str) -> str:
    """The key under which ``controller`` (any spelling :func:`controller_class` takes) is
    registered: "CT-PD" → "ctpd"."""
    from ptc_ndof.controllers import CONTROLLERS

    cls = controller_class(controller)
    if CONTROLLERS.get(controller) is cls:
        return controller
    return next(key for key, registered in CONTROLLERS.items() if registered is cls)


_PLANT = "a plant option (pass plant={...})"


def name_kinds(controller: str) -> dict[str, list[str]]:
    """Every keyword :func:`run` takes, by kind: scenario fields, plant options and the gains
    of ``controller`` (the last key)."""
    params = controller_class(controller).Params
    return {
        "a scenario field": [f.name for f in dataclasses.fields(Scenario)] + ["progress", "guard"],
        _PLANT: [f.name for f in dataclasses.fields(PlantParams)],
        f"a gain of {controller} ({params.__name__})": [f.name for f in dataclasses.fields(params)],
    }


def check_gains(controller: str, names: Iterable[str]) -> None:
    """ParameterError for a name that is no parameter of ``controller``, saying what it may
    have meant and whether that is a scenario field, a plant option or a gain."""
    kinds = name_kinds(controller)
    check_names(
        names, kinds, list(kinds)[-1], f"parameter(s) {{}} for {controller}", "its gains are"
    )
