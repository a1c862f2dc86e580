"""Picking gains for a new robot from a bound on the lumped uncertainty.

With the nominal model (M0, C0, G0) the controller commands τ = rnea0(q, v, u), so the true arm
accelerates by q'' = ABA_true(q, v, τ + d) and the sliding variable obeys
s' = -u_rob - (l - l̂) with the *lumped uncertainty* (rad/s², per joint)

    l(q, v, u, t) = ABA_true(q, v, rnea0(q, v, u) + d(t, v)) - u
                  = [ABA_true(q, v, rnea0(q, v, u)) - u] + M_true(q)^-1 d(t, v).

:func:`uncertainty_bound` estimates δ_i ≥ |l_i| by sampling: at ``samples`` instants t of the
reference it takes the reference state (q_ref, v_ref) and ``perturbations`` random states in
the box q_ref ± q_margin, v_ref ± v_margin, uses u = a_ref(t), and computes per joint

    |ABA_true(q, v, rnea0(q, v, u)) - u|_i + |M_true(q)^-1 d(t, v)|_i

with the plant's own friction and disturbance d(t, v) (N·m, :meth:`Plant.disturbance`;
``disturbance="worst"`` replaces the second term by Σ_j |M_true^-1(q)|_ij d̄_j,
d̄_j = s_j (b_v |v_j| + b_c + A), the worst sign pattern). δ_i is the maximum over the
samples. The true model is the robot with the plant's payload; the nominal one is
``robot.scaled(nominal_mass_scale)``. It is an estimate along the task (a sampled maximum),
not a global bound.

:func:`suggest_gains` turns δ into PTC-RLC parameters with Lemma 1's condition
k > δ e^(λ/(2e)) (:func:`ptc_ndof.laws.reaching.gain_threshold`) and the limits of a sampled loop;
:func:`default_gains` is what :class:`~ptc_ndof.Scenario` uses when the user sets no gain.

Given a built :class:`~ptc_ndof.simulation.world.World` or a :class:`~ptc_ndof.Scenario`
(``uncertainty_bound(world)``, ``suggest_gains(scenario=...)``) both sample the world's *own*
true plant, whatever ``Scenario.world()`` makes of it (another URDF as the truth, a user
disturbance, MuJoCo's joint physics): l = plant.acceleration(q, v, rnea0(q, v, u), t) - u, with the
plant's own
``acceleration``, and the acceleration ratio c (how much of a commanded acceleration reaches
the arm, the nominal mass scale on the paper's case) is measured on that plant too
(:func:`acceleration_ratio`). A user who only knows a bound passes ``delta=`` (rad/s², one
number or one per joint) instead.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, cast

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import ParameterError
from ptc_ndof.laws.reaching import gain_threshold, sampled_slope_limit
from ptc_ndof.model.robot import Robot
from ptc_ndof.model.urdf_guard import check_mass_matrix
from ptc_ndof.plant import Plant, PlantParams, default_plant_params
from ptc_ndof.simulation.references import Reference, RefTriple, make_reference
from ptc_ndof.simulation.world import World, WorldSource, as_world
from ptc_ndof.support import validation

__all__ = [
    "acceleration_ratio",
    "actor_feature_norm",
    "default_gains",
    "lumped_uncertainty",
    "suggest_gains",
    "uncertainty_bound",
]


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
) -> list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """(t, q, v, u, tau, a_true) at every sample: tau = rnea0(q, v, u),
    a_true = plant.acceleration(q, v, tau, t)."""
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
    for _t, q, v, u, tau, a_true in rows:
        np.maximum(total, np.abs(a_true - u), out=total)
        if parts:  # the plant's rigid-body model alone vs everything else it adds
            a_model = pin.aba(plant.model, data, q, v, tau)
            np.maximum(model_part, np.abs(a_model - u), out=model_part)
            np.maximum(dist_part, np.abs(a_true - a_model), out=dist_part)
    return (model_part, dist_part) if parts else total


def acceleration_ratio(world: World | WorldSource, *, samples: int = 20, seed: int = 0) -> float:
    """c: the largest diagonal entry of ∂q̈_true/∂u over samples of the task, measured on the
    world's own plant (u: the acceleration handed to rnea0; a Scenario is built first). 1.8
    on the paper's case (nominal masses 1.8 × true: M_true⁻¹ M0 = 1.8 I); it sets the
    sampled-loop limits."""
    world = as_world(world)
    plant, nominal = world.plant, world.nominal
    rows = _plant_samples(
        plant, nominal, world.reference, world.duration, samples, 0, 0.0, 0.0, seed
    )
    model, data = nominal.model, nominal.model.createData()
    c = 0.0
    for t, q, v, u, _tau, a_true in rows:
        for i in range(plant.n):
            du = u.copy()
            du[i] += 1.0
            tau = pin.rnea(model, data, q, v, du)
            c = max(c, float(np.asarray(plant.acceleration(q, v, tau, t))[i] - a_true[i]))
    if not c > 0:
        raise ParameterError(
            "the plant does not accelerate under a commanded acceleration "
            "(∂q̈/∂u ≤ 0); check the true robot's inertias"
        )
    return c


def _is_world(obj: object) -> bool:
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
    """Per-joint estimate δ_i of max |l_i| along a reference (see the module docstring).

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
    if _is_world(robot):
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
        l_model = np.abs(pin.aba(true_model, data_true, qi, vi, tau) - ui)
        minv = pin.computeMinverse(true_model, data_true, qi)
        minv = np.triu(minv) + np.triu(minv, 1).T
        if disturbance == "worst":
            d_bar = plant.viscous * np.abs(vi) + plant.coulomb + plant.amplitude
            l_dist = np.abs(minv) @ d_bar
        else:
            l_dist = np.abs(minv @ plant.disturbance(float(ti), vi))
        np.maximum(model_part, l_model, out=model_part)
        np.maximum(dist_part, l_dist, out=dist_part)
        np.maximum(total, l_model + l_dist, out=total)
    return (model_part, dist_part) if parts else total


def actor_feature_norm(nodes: int = 5, width: float = 0.4, grid_range: float = 1.0) -> float:
    """‖ψ(0)‖: the Actor's feature norm at zero error (1.42 for the paper's 5×5 grid, ω = 0.4).

    Near the sliding manifold z ≈ 0, so l̂ = Wᵀψ(0) and the Actor acts as an integrator of s
    with gain η_a ‖ψ(0)‖²; it can represent at most W̄ ‖ψ(0)‖.
    """
    from ptc_ndof.laws.rbf import gaussian_features, grid_centres

    psi = gaussian_features(
        np.zeros((1, 2)), grid_centres(nodes, 2, -grid_range, grid_range), width
    )
    return float(np.linalg.norm(psi))


def suggest_gains(
    robot: Robot | World | WorldSource | None = None,
    nominal_mass_scale: float = 1.8,
    plant_params: PlantParams | None = None,
    reference: str | Reference | Callable[[float], RefTriple] = "sine",
    *,
    scenario: World | WorldSource | None = None,
    delta: float | Sequence[float] | np.ndarray | None = None,
    lam: float = 3.0,
    margin: float = 1.2,
    eps: float = 0.05,
    dt: float = 1e-3,
    rho: float = 0.5,
    zeta: float = 3.0,
    W_bar: float = 50.0,
    actor: bool = True,
    robust: bool | None = None,
    **bound_kw: Any,
) -> dict[str, Any]:
    """PTC-RLC / Baseline parameters for ``robot`` from :func:`uncertainty_bound`.

    Recipe (c = nominal_mass_scale: a commanded acceleration reaches the arm multiplied by c;
    δ from :func:`uncertainty_bound`; ψ0 = :func:`actor_feature_norm`):

    1. Lemma 1: k_L,i = margin · δ_i e^(λ/(2e)) is the gain with which the reaching law alone
       brings s into the boundary layer |s_i| ≤ ϵ_i, whatever the Actor has learnt.
    2. Sampled boundary layer: inside |s| < ϵ the law is the linear k s / ϵ, and one control
       period multiplies s by 1 - c dt k/ϵ. Keeping c dt k/ϵ ≤ rho (0.5: s never changes
       sign in one step, no chattering) caps the slope κ = k/ϵ at rho / (c dt); that slope
       sets the error floor of a law without learning, |s| ≈ |l| / (c κ), whatever k is.
    3. Robust design (``robust=True``, the default without Actor): k_i = k_L,i and
       ϵ_i = max(eps, c dt k_i / rho). Lemma 1 holds for δ, at the price of large reaching
       torques while |s| > ϵ.
       Learning design (the default with the Actor): ϵ_i = eps and
       k_i = min(k_L,i, rho eps / (c dt)), the largest gain the sampled layer allows; the
       Actor carries the rest of l, and Lemma 1 holds for the residual |l - l̂| up to
       k_i e^(-λ/(2e)) / margin.
    4. Actor (``actor=True``): near s = 0 the Actor is an integrator of s with gain
       c η_a ψ0², so s'' + c κ s' + c η_a ψ0² s = -l'. η_a = (c κ_min / (2 ζ))² / (c ψ0²)
       gives that loop the damping ratio ζ (3: overdamped); a larger η_a follows a faster l.
    5. Weight bound: W̄_i = max(W_bar, 2 δ_i / ψ0), so the Actor can represent all of l.

    With a ``scenario`` the design knows its plant: δ is sampled on the scenario's own true
    plant (:func:`uncertainty_bound` of the scenario), c is measured there
    (:func:`acceleration_ratio`) instead of taken as the mass scale, dt is the scenario's,
    and two sampled-loop guards are added:

    6. Reaching cap: ``reach_slope`` = 1 / (c dt)
       (:func:`ptc_ndof.laws.reaching.sampled_slope_limit`): one step of the reaching term alone can
       bring s to 0 but never past it, however large
       |s| and the exponent λ/μ are (the uncapped law grows like |s|^(λ/μ)).
    7. Torque limit: when the plant saturates (``saturate`` or ``torque_limit``), the
       controller gets the same limits (``torque_limit``, N·m) and clips its own command, with
       the Actor's anti-windup.

    Args:
        robot: The true robot, or a World / :class:`~ptc_ndof.Scenario` (as ``scenario=``).
            nominal_mass_scale, plant_params, reference: as for :func:`uncertainty_bound`
            (extra keywords ``bound_kw`` go there too); ignored with a scenario.
        scenario: Design for this world's own plant (see above): a built
            :class:`~ptc_ndof.simulation.world.World`, or a Scenario (built once here).
        delta: rad/s², a known bound of |l| (one number or one per joint) instead of the
            sampled one.
        lam: λ of the reaching law. margin: safety factor on Lemma 1's threshold.
        eps: rad/s, smallest boundary layer. dt: s, control period.
        rho: Largest per-step contraction c dt k/ϵ of the boundary layer (0 < rho ≤ 1).
        zeta: Damping ratio of the Actor loop. W_bar: smallest weight bound.
        actor: False returns Baseline gains (no eta_a / W_bar).
        robust: Step 3's choice; None = robust without the Actor, learning with it.

    Returns:
        Keyword arguments for :class:`~ptc_ndof.controllers.PTCParams` (``k``, ``eps`` and
        ``W_bar`` as (n,) arrays; ``lam``, ``eta_a`` scalars), plus ``"delta"``: the bound δ,
        which is not a parameter (pop it before passing the dict to a controller or to
        ``Scenario.with_params``).

    Example::

        gains = suggest_gains(load_robot("panda"))
        delta = gains.pop("delta")
        result = Scenario(robot="panda").with_params(**gains).run()

    Raises:
        ParameterError: for impossible recipe constants.
    """
    if scenario is None and _is_world(robot):
        robot, scenario = None, robot
    world = None if scenario is None else as_world(scenario)
    if world is not None:
        dt = world.dt
    for name, value in (
        ("rho", rho),
        ("zeta", zeta),
        ("margin", margin),
        ("eps", eps),
        ("dt", dt),
        ("lam", lam),
    ):
        validation.positive_scalar(name, value)
    if rho > 1 or margin < 1:
        raise ParameterError(f"need 0 < rho ≤ 1 and margin ≥ 1, got rho={rho}, margin={margin}")
    extra: dict[str, Any] = {}
    if world is not None:
        robot, c = world.robot, acceleration_ratio(world)
        extra["reach_slope"] = sampled_slope_limit(dt, c)
        if world.plant_params.saturate or world.plant_params.torque_limit is not None:
            extra["torque_limit"] = world.plant.effort.copy()
        if delta is None:
            delta = cast(np.ndarray, uncertainty_bound(world, **bound_kw))
    else:
        if not isinstance(robot, Robot):
            raise ParameterError("suggest_gains needs a robot or scenario=Scenario(...)")
        c = float(nominal_mass_scale)
        if delta is None:
            delta = cast(
                np.ndarray,
                uncertainty_bound(robot, nominal_mass_scale, plant_params, reference, **bound_kw),
            )
    check_mass_matrix(robot)  # a massless subtree or zero axis: say so, not "delta is nan"
    delta = validation.per_joint(
        "delta (rad/s², a bound of the lumped uncertainty)", delta, robot.nv, allow_zero=True
    )
    k_lemma1 = margin * gain_threshold(delta, lam)
    if (not actor) if robust is None else robust:
        k = k_lemma1
        eps_i = np.maximum(eps, c * dt * k / rho)
    else:
        k = np.minimum(k_lemma1, rho * eps / (c * dt))
        eps_i = np.full(robot.nv, float(eps))
    gains: dict[str, Any] = {"k": k, "eps": eps_i, "lam": float(lam), "delta": delta}
    if actor:
        psi0 = actor_feature_norm()
        kappa = float(np.min(k / eps_i))
        gains["eta_a"] = float((c * kappa / (2.0 * zeta)) ** 2 / (c * psi0**2))
        gains["W_bar"] = np.maximum(W_bar, 2.0 * delta / psi0)
    return {**gains, **extra}


def default_gains(
    robot: Robot,
    controller: str = "ptc-rlc",
    *,
    nominal_mass_scale: float = 1.8,
    plant_params: PlantParams | None = None,
    reference: str | Reference | Callable[[float], RefTriple] = "sine",
    dt: float = 1e-3,
) -> dict[str, Any]:
    """The controller parameters a :class:`~ptc_ndof.Scenario` uses unless the user overrides.

    The paper's case (``robot.case.paper_case``: the two-link arm) keeps Table 1 ({}), as do
    controllers without Lemma 1's reaching law (``uses_reaching_law`` false: NTSMC, CTPD)
    everywhere. A reaching-law controller on any other robot gets :func:`suggest_gains` for the
    scenario's mass scale, plant, reference and dt; one whose default parameters switch the
    Actor off (``actor`` false: the Baseline) gets the same k, ϵ, λ without the Actor's η_a
    and W̄ (the paper's comparison: one law, with and without learning).

    The sampled-loop guards (``reach_slope``, the controller's own ``torque_limit``) are not
    part of the defaults (the paper's law): :func:`suggest_gains` with ``scenario=`` and
    :func:`ptc_ndof.tune` add them.

    Returns:
        Keyword overrides for the controller's Params (``{}`` = its own defaults).
    """
    from ptc_ndof.controllers import controller_class
    from ptc_ndof.controllers.base import make_params

    cls = controller_class(controller)
    if not cls.uses_reaching_law or robot.case.paper_case:
        return {}
    gains = suggest_gains(robot, nominal_mass_scale, plant_params, reference, dt=dt, actor=True)
    gains.pop("delta")
    if not getattr(make_params(cls.Params, dict(cls.defaults)), "actor", False):
        gains.pop("eta_a")
        gains.pop("W_bar")
    return gains
