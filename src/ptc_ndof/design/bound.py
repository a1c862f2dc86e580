"""The lumped uncertainty a controller on the nominal model meets, sampled along the task.

With the nominal model (M0, C0, G0) a law commands τ = rnea0(q, v, u), so the true arm
accelerates by q'' = a_true(q, v, τ + d) and the *lumped uncertainty* (rad/s², per joint) is

    l(q, v, u, t) = a_true(q, v, rnea0(q, v, u) + d(t, v)) - u
                  = [ABA_true(q, v, rnea0(q, v, u)) - u] + M_true(q)^-1 d(t, v).

It is measured in two units, and the bound takes the larger per joint:

- *acceleration*: l itself, what s' = -u_rob - (l - l̂) sees (Lemma 1 as the paper writes it);
- *command*: B^-1 l, with B = ∂q''/∂u the plant's input gain (M_true^-1 M0 on a rigid-body
  plant; 1.8 I on the paper's case). Near the sliding manifold the loop is
  s' = -B (u_rob - l̂ + B^-1 l), so B^-1 l is what the Actor's l̂ must represent and what the
  reaching gain k acts against. Where the true arm answers a command less than the nominal
  model expects (b_ii < 1: rotor armature on a light wrist, a payload) B^-1 l exceeds l by
  1 / b_ii; with the paper's 1.8× heavier nominal model (b_ii > 1) it is smaller and l counts.

:func:`uncertainty_bound` estimates δ_i ≥ max(|l_i|, |(B^-1 l)_i|) by sampling: at ``samples``
instants t of the reference it takes the reference state (q_ref, v_ref) and ``perturbations``
random states in the box q_ref ± q_margin, v_ref ± v_margin and uses u = a_ref(t).

- On a built :class:`~ptc_ndof.simulation.world.World` (or a Scenario, built first) l comes
  from the world's own plant (``plant.acceleration``: another URDF as the truth, a user
  disturbance, MuJoCo's joint physics) and B from n more calls per sample (a unit step of
  each commanded acceleration).
- On a bare robot the true model is the robot with the plant's payload, the nominal one
  ``robot.scaled(nominal_mass_scale)``, and l is split as above with the plant's friction and
  disturbance d(t, v) (``disturbance="worst"``: Σ_j |M_true^-1(q)|_ij d̄_j,
  d̄_j = s_j (b_v |v_j| + b_c + A), the worst sign pattern); B = M_true^-1 M0.

It is an estimate along the task (a sampled maximum), not a global bound.
:func:`acceleration_ratio` is c, the largest eigenvalue of B: the rate at which a commanded
acceleration reaches the arm (it sets the sampled-loop limits).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import ParameterError
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant import Plant, PlantParams, default_plant_params
from ptc_ndof.simulation.references import Reference, RefTriple, make_reference
from ptc_ndof.simulation.world import World, WorldSource, as_world
from ptc_ndof.support import validation

__all__ = [
    "acceleration_ratio",
    "input_gain",
    "is_world",
    "lumped_uncertainty",
    "uncertainty_bound",
]

Sample = tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
"""(t, q, v, u, tau, a_true) of one sample: tau = rnea0(q, v, u), a_true = plant's q''."""


def _sample_states(
    robot: Robot,
    reference: Reference,
    duration: float,
    samples: int,
    perturbations: int,
    q_margin: float,
    v_margin: float,
    seed: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joint angles, velocities and reference accelerations, each (S, nv)."""
    t = np.linspace(0.0, duration, samples)
    q_ref, v_ref, a_ref = reference.sample(t)
    rng = np.random.default_rng(seed)
    reps = 1 + perturbations
    angles = np.repeat(q_ref, reps, axis=0)
    v = np.repeat(v_ref, reps, axis=0)
    a = np.repeat(a_ref, reps, axis=0)
    noisy = np.ones(angles.shape[0], dtype=bool)
    noisy[::reps] = False  # the first copy of every instant is the reference state itself
    box = rng.uniform(-1.0, 1.0, size=(2, int(noisy.sum()), robot.nv))
    angles[noisy] += q_margin * box[0]
    v[noisy] += v_margin * box[1]
    if robot.is_euclidean:
        lo, hi = robot.position_limits
        angles = np.clip(angles, lo, hi)
    return angles, v, a


def lumped_uncertainty(
    true_model: pin.Model,
    nominal_model: pin.Model,
    q: np.ndarray,
    v: np.ndarray,
    u: np.ndarray,
) -> np.ndarray:
    """Model part of l: ABA_true(q, v, rnea0(q, v, u)) - u, rad/s² (nv,).

    Args:
        true_model: The plant's model (true masses, payload included).
        nominal_model: The controller's model.
        q: (nq,) configuration. v: (nv,) velocity. u: (nv,) commanded acceleration.
    """
    tau = pin.rnea(nominal_model, nominal_model.createData(), q, v, u)
    return pin.aba(true_model, true_model.createData(), q, v, tau) - u


def _plant_samples(
    plant: Plant,
    nominal: Robot,
    reference: Reference,
    duration: float,
    samples: int,
    perturbations: int,
    q_margin: float,
    v_margin: float,
    seed: int,
) -> list[Sample]:
    """(t, q, v, u, tau, a_true) at every sample (see :data:`Sample`)."""
    robot = plant.robot
    angles, v, u = _sample_states(
        robot, reference, duration, samples, perturbations, q_margin, v_margin, seed
    )
    q = angles if robot.is_euclidean else robot.angles_to_q(angles)
    model, data = nominal.model, nominal.model.createData()
    times = np.repeat(np.linspace(0.0, duration, samples), 1 + perturbations)
    out = []
    for ti, qi, vi, ui in zip(times.tolist(), q, v, u, strict=True):
        tau = pin.rnea(model, data, qi, vi, ui)
        out.append((ti, qi, vi, ui, tau, np.asarray(plant.acceleration(qi, vi, tau, ti), float)))
    return out


def input_gain(plant: Plant, nominal: Robot, sample: Sample) -> np.ndarray:
    """B = ∂q''_true/∂u at one sample, (nv, nv): column j is the plant's answer to a unit step
    of the commanded acceleration u_j through rnea0 (exact for a plant affine in τ)."""
    t, q, v, u, _tau, a_true = sample
    model, data = nominal.model, nominal.model.createData()
    gain = np.empty((plant.n, plant.n))
    for j in range(plant.n):
        du = u.copy()
        du[j] += 1.0
        tau = pin.rnea(model, data, q, v, du)
        gain[:, j] = np.asarray(plant.acceleration(q, v, tau, t), float) - a_true
    return gain


def _in_command_units(gain: np.ndarray, *accelerations: np.ndarray) -> list[np.ndarray]:
    """B^-1 x for each x, or ParameterError when the plant does not answer a command."""
    try:
        return [np.linalg.solve(gain, x) for x in accelerations]
    except np.linalg.LinAlgError:
        raise ParameterError(
            "the plant's input gain ∂q''/∂u is singular at a sample of the task (a joint the "
            "torque does not move); check the true robot's inertias"
        ) from None


def _world_bound(
    world: World,
    samples: int,
    perturbations: int,
    q_margin: float,
    v_margin: float,
    seed: int,
    parts: bool,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """δ of :func:`uncertainty_bound` on the world's own plant (generic: its acceleration)."""
    plant = world.plant
    rows = _plant_samples(
        plant,
        world.nominal,
        world.reference,
        world.duration,
        samples,
        perturbations,
        q_margin,
        v_margin,
        seed,
    )
    total = np.zeros(plant.n)
    model_part = np.zeros(plant.n)
    dist_part = np.zeros(plant.n)
    data = plant.model.createData()
    for row in rows:
        _t, q, v, u, tau, a_true = row
        gain = input_gain(plant, world.nominal, row)
        lumped = a_true - u
        (command,) = _in_command_units(gain, lumped)
        np.maximum(total, np.maximum(np.abs(lumped), np.abs(command)), out=total)
        if parts:  # the plant's rigid-body model alone vs everything else it adds
            model = pin.aba(plant.model, data, q, v, tau) - u
            rest = a_true - u - model
            model_u, rest_u = _in_command_units(gain, model, rest)
            np.maximum(model_part, np.maximum(np.abs(model), np.abs(model_u)), out=model_part)
            np.maximum(dist_part, np.maximum(np.abs(rest), np.abs(rest_u)), out=dist_part)
    return (model_part, dist_part) if parts else total


def acceleration_ratio(world: World | WorldSource, *, samples: int = 20, seed: int = 0) -> float:
    """c: the largest eigenvalue of the input gain B = ∂q̈_true/∂u over samples of the task,
    measured on the world's own plant (u: the acceleration handed to rnea0; a Scenario is built
    first). 1.8 on the paper's case (nominal masses 1.8 × true: M_true⁻¹ M0 = 1.8 I); it sets
    the sampled-loop limits.

    With one slope κ on every joint a control period maps s to (I - dt κ B) s, whose modes are
    B's eigenvectors, so the eigenvalue (not a diagonal entry: a payload coupling the joints
    makes B's diagonal exceed every eigenvalue) is what must keep dt κ c ≤ ρ. On a rigid-body
    plant B = M_true⁻¹ M0 is similar to a symmetric positive matrix: its eigenvalues are real."""
    world = as_world(world)
    plant, nominal = world.plant, world.nominal
    rows = _plant_samples(
        plant, nominal, world.reference, world.duration, samples, 0, 0.0, 0.0, seed
    )
    c = max(float(np.max(np.linalg.eigvals(input_gain(plant, nominal, row)).real)) for row in rows)
    if not c > 0:
        raise ParameterError(
            "the plant does not accelerate under a commanded acceleration "
            "(∂q̈/∂u ≤ 0); check the true robot's inertias"
        )
    return c


def is_world(obj: object) -> bool:
    """A World, or something that builds one (a Scenario)."""
    return isinstance(obj, (World, WorldSource))


def uncertainty_bound(
    robot: Robot | World | WorldSource,
    nominal_mass_scale: float = 1.8,
    plant_params: PlantParams | None = None,
    reference: str | Reference | Callable[[float], RefTriple] = "sine",
    *,
    duration: float = 2.0 * math.pi,
    samples: int = 100,
    perturbations: int = 4,
    q_margin: float = 0.2,
    v_margin: float = 0.5,
    seed: int = 0,
    disturbance: str = "sampled",
    parts: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Per-joint estimate δ_i of max(|l_i|, |(B^-1 l)_i|) along a reference (see the module
    docstring).

    Args:
        robot: The true robot (as loaded; the plant's payload is added here), or a
            built :class:`~ptc_ndof.simulation.world.World` (or a :class:`~ptc_ndof.Scenario`,
            built first): then δ is sampled on the world's plant, over its duration,
            reference and nominal model (the arguments nominal_mass_scale, plant_params, reference,
            duration and disturbance are the
            scenario's; with ``parts`` the model part is the plant's rigid-body model alone).
        nominal_mass_scale: Nominal masses = this × true masses.
        plant_params: Friction / disturbance / payload (None: the robot's default plant).
        reference: Name, Reference or callable (as for :func:`~ptc_ndof.make_reference`).
        duration: s, the reference is sampled on [0, duration] (default one period of the
            1 rad/s default sine).
        samples: Number of instants.
        perturbations: Random states per instant in the box q_ref ± q_margin,
            v_ref ± v_margin (joint angles clipped to the position limits).
        q_margin: rad, position margin (default 0.2: the default initial offset).
        v_margin: rad/s, velocity margin.
        seed: Seed of the random perturbations.
        disturbance: "sampled" (the plant's d(t, v) at the sample) or "worst" (every term of
            d at its bound with the worst sign, through |M^-1|).
        parts: Also return the two parts separately.

    Returns:
        δ (nv,) in rad/s², or with ``parts`` the pair (model part, disturbance part), each the
        per-joint maximum over samples (δ ≤ their sum; δ is the maximum of the sum).

    Raises:
        ParameterError: for non-positive sample counts, durations or negative margins.
    """
    validation.integer("samples", samples, 1)
    validation.integer("perturbations", perturbations, 0)
    validation.positive_scalar("duration", duration, "s")
    validation.nonnegative_scalar("q_margin", q_margin, "rad")
    validation.nonnegative_scalar("v_margin", v_margin, "rad/s")
    if disturbance not in ("sampled", "worst"):
        raise ParameterError(f"disturbance must be 'sampled' or 'worst', got {disturbance!r}")
    if is_world(robot):
        world = as_world(robot)  # type: ignore[arg-type]
        return _world_bound(world, samples, perturbations, q_margin, v_margin, seed, parts)
    assert isinstance(robot, Robot)
    params = plant_params or default_plant_params(robot)
    plant = Plant(robot, params, dt=1e-3)  # only for the true model and the scaled d̄
    true_model = plant.model
    nominal_model = robot.scaled(nominal_mass_scale).model
    ref = make_reference(reference, robot)
    angles, v, u = _sample_states(
        robot, ref, duration, samples, perturbations, q_margin, v_margin, seed
    )
    q = angles if robot.is_euclidean else robot.angles_to_q(angles)
    data_true, data_nom = true_model.createData(), nominal_model.createData()
    model_part = np.zeros(robot.nv)
    dist_part = np.zeros(robot.nv)
    total = np.zeros(robot.nv)
    times = np.repeat(np.linspace(0.0, duration, samples), 1 + perturbations)
    for ti, qi, vi, ui in zip(times, q, v, u, strict=True):
        tau = pin.rnea(nominal_model, data_nom, qi, vi, ui)
        l_model = pin.aba(true_model, data_true, qi, vi, tau) - ui
        minv = _symmetric(pin.computeMinverse(true_model, data_true, qi))
        m0inv = _symmetric(pin.computeMinverse(nominal_model, data_nom, qi))
        # command units: B^-1 = M0^-1 M_true, so B^-1 l_model = M0^-1 M_true l_model and the
        # disturbance's M_true^-1 d becomes M0^-1 d
        cmd_model = m0inv @ _symmetric(pin.crba(true_model, data_true, qi)) @ l_model
        if disturbance == "worst":
            d_bar = plant.viscous * np.abs(vi) + plant.coulomb + plant.amplitude
            l_dist, cmd_dist = np.abs(minv) @ d_bar, np.abs(m0inv) @ d_bar
        else:
            d = plant.disturbance(float(ti), vi)
            l_dist, cmd_dist = np.abs(minv @ d), np.abs(m0inv @ d)
        model_i = np.maximum(np.abs(l_model), np.abs(cmd_model))
        dist_i = np.maximum(l_dist, cmd_dist)
        np.maximum(model_part, model_i, out=model_part)
        np.maximum(dist_part, dist_i, out=dist_part)
        both = np.maximum(np.abs(l_model) + l_dist, np.abs(cmd_model) + cmd_dist)
        np.maximum(total, both, out=total)
    return (model_part, dist_part) if parts else total


def _symmetric(upper: np.ndarray) -> np.ndarray:
    """Pinocchio fills the upper triangle of M and M^-1: mirror it."""
    return np.triu(upper) + np.triu(upper, 1).T
