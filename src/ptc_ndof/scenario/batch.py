"""Many variants of one scenario in lockstep: :func:`run_batch`.

A variant is a dict of the scenario's fields that leave its world as it is: the controller's
gains (``controller_params``, merged over the scenario's), ``Tc``, ``seed``, true-plant options
(``plant``: friction, disturbance amplitude, noise, delay, limits, payload... merged over the
scenario's), the initial state (``q0``, ``v0``) and a user ``disturbance``. A variant that
would change the world (robot, true robot, controller, reference, dt, duration, nominal mass
scale, locks or the plant's engine) is refused: run it as its own scenario.

The world is built once (:meth:`~ptc_ndof.scenario.Scenario.world`: one URDF read per
process) and every variant gets its own controller and plant on it; the loop is
:func:`ptc_ndof.simulation.batch.simulate_batch`. Each variant's summary equals what
``scenario.with_params(...).run()`` gives for it, to round-off.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ptc_ndof.controllers import make_controller
from ptc_ndof.design.feasibility import precheck, warn_if_infeasible
from ptc_ndof.errors import ParameterError
from ptc_ndof.plant import PlantParams, make_plant
from ptc_ndof.scenario.built import Built
from ptc_ndof.simulation.batch import BatchResult, Lane, simulate_batch
from ptc_ndof.simulation.loop import DivergenceGuard

if TYPE_CHECKING:
    from ptc_ndof.scenario.core import Scenario
    from ptc_ndof.simulation.world import World

__all__ = ["BATCH_FIELDS", "run_batch"]

BATCH_FIELDS = ("controller_params", "Tc", "seed", "plant", "q0", "v0", "disturbance")
"""The scenario fields a variant may set."""
WORLD_PLANT_OPTIONS = ("engine",)
"""Plant options that change the world (another physics engine): not a variant."""


def run_batch(
    scenario: Scenario,
    variants: Sequence[Mapping[str, Any]],
    *,
    threads: int | None = None,
    keep: str = "metrics",
    log_every: int | None = None,
    guard: DivergenceGuard = DivergenceGuard(),
    window_start: float | None = None,
    world: World | None = None,
) -> BatchResult:
    """Run every variant of ``scenario`` in lockstep on one world (module docstring).

    Args:
        scenario: The shared task.
        variants: Dicts of :data:`BATCH_FIELDS` (``{}`` is the scenario itself).
        threads: Threads of the batched Pinocchio calls (default 1; see
            :data:`ptc_ndof.simulation.batch.DEFAULT_THREADS`).
        keep: "metrics" (default: summaries only) or "all" (also every variant's Result,
            :meth:`~ptc_ndof.simulation.batch.BatchResult.result`).
        log_every: Use (and keep) every k-th step, as ``Scenario(log_every=k)`` does
            (default: the scenario's).
        guard: Divergence bounds of every variant; one that diverges stops and is reported
            (``status``, ``errors``), the others go on.
        window_start: s, start of an extra steady-state window whose RMS and max of ‖e1‖
            are in ``extras`` (default: the second half of the run).
        world: The scenario's built world, if already built (``scenario.world()``).

    Returns:
        A :class:`~ptc_ndof.simulation.batch.BatchResult`, variants in order.

    Raises:
        ParameterError: a variant is not a dict, names an unknown field or one that changes
            the world, or has a bad value (checked for every variant before any run).
    """
    if isinstance(variants, Mapping) or not isinstance(variants, Sequence):
        raise ParameterError(
            f"variants must be a list of dicts of {', '.join(BATCH_FIELDS)}, got {variants!r}"
        )
    checked = [_checked(i, v) for i, v in enumerate(variants)]
    scenarios = [_variant(scenario, v) for v in checked]
    world = scenario.world() if world is None else world
    every = scenario.log_every if log_every is None else log_every
    half = 0.5 * scenario.duration
    lanes, feasible, metas = [], [], []
    defaults: dict[str, dict[str, Any]] = {}  # the designed gains, once per distinct plant
    checks: dict[str, dict[str, Any] | None] = {}  # the pre-check, once per distinct plant
    for sc in scenarios:
        lane, meta = _lane(
            sc, world, defaults, checks, half if window_start is None else window_start
        )
        lanes.append(lane)
        feasible.append(meta["feasibility_value"])
        metas.append(meta)
    return simulate_batch(
        world,
        lanes,
        variants=checked,
        guard=guard,
        log_every=every,
        threads=threads,
        keep=keep,
        feasible=feasible,
        result_meta=lambda i: _result_meta(scenarios[i], lanes[i], metas[i], guard),
    )


def _checked(index: int, variant: Any) -> dict[str, Any]:
    if not isinstance(variant, Mapping):
        raise ParameterError(f"variant {index} must be a dict of fields, got {variant!r}")
    unknown = sorted(set(variant) - set(BATCH_FIELDS))
    if unknown:
        raise ParameterError(
            f"variant {index} sets {unknown}, which a batch cannot vary (it would change the "
            f"world: robot, controller, reference, timing); a variant may set "
            f"{', '.join(BATCH_FIELDS)}. Run other worlds as their own scenarios"
        )
    plant = variant.get("plant")
    if plant is not None:
        if not isinstance(plant, Mapping):
            raise ParameterError(
                f"variant {index}: plant must be a dict of plant options, got {plant!r}"
            )
        world_options = sorted(set(plant) & set(WORLD_PLANT_OPTIONS))
        if world_options:
            raise ParameterError(
                f"variant {index}: the plant option(s) {world_options} change the world (the "
                "physics engine); run each engine as its own scenario"
            )
    params = variant.get("controller_params")
    if params is not None and not isinstance(params, Mapping):
        raise ParameterError(
            f"variant {index}: controller_params must be a dict of NAME: value, got {params!r}"
        )
    return dict(variant)


def _variant(scenario: Scenario, variant: Mapping[str, Any]) -> Scenario:
    """The scenario with the variant's fields (controller_params and plant merged)."""
    changes = {k: v for k, v in variant.items() if k not in ("controller_params", "plant")}
    if "controller_params" in variant:
        changes["controller_params"] = {
            **scenario.controller_params,
            **variant["controller_params"],
        }
    if variant.get("plant"):
        base = scenario.plant
        if isinstance(base, PlantParams):
            changes["plant"] = dataclasses.replace(base, **variant["plant"])
        else:
            changes["plant"] = {**(base or {}), **variant["plant"]}
    return dataclasses.replace(scenario, **changes)


def _lane(
    sc: Scenario,
    world: World,
    defaults: dict[str, dict[str, Any]],
    checks: dict[str, dict[str, Any] | None],
    window_start: float,
) -> tuple[Lane, dict[str, Any]]:
    """The variant's controller, plant and initial state on the shared world."""
    robot = world.robot
    params = sc.plant_params(robot)
    sc.require_memory(robot, params)
    plant = make_plant(world.true, params, sc.dt, seed=int(sc.seed), disturbance=sc.disturbance)
    q0, v0 = sc._initial_state(robot, world.reference)
    lane_world = dataclasses.replace(
        world, plant=plant, q0=q0, v0=v0, seed=int(sc.seed), Tc=float(sc.Tc)
    )
    key = repr(params)
    if key not in defaults:
        defaults[key] = sc.default_parameters(lane_world)
    gains = sc.controller_parameters(lane_world, defaults=defaults[key])
    controller = make_controller(sc.controller, world.nominal, **gains)
    if sc.disturbance is not None:
        key = f"{key} {id(sc.disturbance)}"
    if key not in checks:
        report = precheck(plant, world.reference, sc.duration)
        if report is not None:
            warn_if_infeasible(report, stacklevel=4)
        checks[key] = None if report is None else report.as_meta()
    report_meta = checks[key]
    lane = Lane(controller, plant, q0, v0, float(sc.Tc), float(window_start))
    value = float("nan") if report_meta is None else float(bool(report_meta["feasible"]))
    return lane, {"world": lane_world, "feasibility_value": value, "feasibility": report_meta}


def _result_meta(
    sc: Scenario, lane: Lane, meta: dict[str, Any], guard: DivergenceGuard
) -> dict[str, Any]:
    """The meta a single run of the variant would record."""
    w = meta["world"]
    built = Built(w.robot, w.nominal, lane.controller, lane.plant, w.reference, w.q0, w.v0, w)
    out = sc.describe(built)
    out["guard"] = dataclasses.asdict(guard)
    out["feasibility"] = meta["feasibility"]
    return out
