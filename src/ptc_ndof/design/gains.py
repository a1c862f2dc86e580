"""Picking gains for a new robot from a bound on the lumped uncertainty.

:func:`suggest_gains` turns the bound δ of :mod:`~ptc_ndof.design.bound` (the lumped
uncertainty l in acceleration and in command units, sampled along the task) into PTC-RLC
parameters with Lemma 1's condition k > δ e^(λ/(2e))
(:func:`ptc_ndof.laws.reaching.gain_threshold`) and the limits of a sampled loop;
:func:`default_gains` is what :class:`~ptc_ndof.Scenario` uses when the user sets no gain.

Given a built :class:`~ptc_ndof.simulation.world.World` or a :class:`~ptc_ndof.Scenario`
(``suggest_gains(scenario=...)``) the design samples the world's *own* true plant, whatever
``Scenario.world()`` makes of it (another URDF as the truth, a user disturbance, MuJoCo's joint
physics), and measures the acceleration ratio c (how much of a commanded acceleration reaches
the arm, the nominal mass scale on the paper's case) there too
(:func:`~ptc_ndof.design.bound.acceleration_ratio`). A user who only knows a bound passes
``delta=`` (rad/s², one number or one per joint) instead.

What it returns is a :class:`Gains` mapping: controller parameters only, so it passes straight
to ``Scenario(controller_params=...)``, with the bound δ it was designed for as ``.delta``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, cast

import numpy as np

from ptc_ndof.design.bound import (
    acceleration_ratio,
    is_world,
    lumped_uncertainty,
    uncertainty_bound,
)
from ptc_ndof.errors import ParameterError
from ptc_ndof.laws.reaching import gain_threshold, sampled_slope_limit
from ptc_ndof.model.robot import Robot
from ptc_ndof.model.urdf_guard import check_mass_matrix
from ptc_ndof.plant import PlantParams
from ptc_ndof.simulation.references import Reference, RefTriple
from ptc_ndof.simulation.world import World, WorldSource, as_world
from ptc_ndof.support import validation

__all__ = [
    "Gains",
    "acceleration_ratio",
    "actor_feature_norm",
    "default_gains",
    "lumped_uncertainty",
    "suggest_gains",
    "uncertainty_bound",
]


class Gains(dict[str, Any]):
    """Controller parameters (a plain dict of them) and the bound they were designed for.

    Attributes:
        delta: (n,) rad/s², the lumped-uncertainty bound δ of the design (not a parameter).
        c: -, the acceleration ratio the design used.
    """

    def __init__(self, params: Mapping[str, Any], delta: np.ndarray, c: float) -> None:
        super().__init__(params)
        self.delta = np.asarray(delta, dtype=float)
        self.c = float(c)

    def __reduce__(self) -> Any:  # pickles with its attributes (sweeps ship it to workers)
        return (Gains, (dict(self), self.delta, self.c))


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
) -> Gains:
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
       c η_a ψ0², so s_i'' + c κ_i s_i' + c η_a,i ψ0² s_i = -l_i'. Per joint,
       η_a,i = (c κ_i / (2 ζ))² / (c ψ0²) gives that loop the damping ratio ζ (3: overdamped);
       a larger η_a follows a faster l. (One number when every joint's is the same.)
    5. Weight bound: W̄_i = max(W_bar, 2 δ_i / ψ0), so the Actor can represent all of l
       (δ in command units where the plant answers less than the nominal model expects:
       :mod:`~ptc_ndof.design.bound`).

    With a ``scenario`` the design knows its plant: δ is sampled on the scenario's own true
    plant (:func:`uncertainty_bound` of the scenario), c is measured there (the largest
    eigenvalue of the plant's input gain, :func:`acceleration_ratio`) instead of taken as the
    mass scale, dt is the scenario's, and two sampled-loop guards are added:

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
        ``W_bar`` as (n,) arrays; ``lam`` a number, ``eta_a`` a number or (n,)) as a
        :class:`Gains` mapping,
        whose ``.delta`` is the bound δ (not a parameter) and ``.c`` the acceleration ratio.

    Example::

        gains = suggest_gains(load_robot("panda"))
        gains.delta                                   # rad/s², per joint
        result = Scenario(robot="panda", controller_params=gains).run()

    Raises:
        ParameterError: for impossible recipe constants.
    """
    if scenario is None and is_world(robot):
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
    gains: dict[str, Any] = {"k": k, "eps": eps_i, "lam": float(lam)}
    if actor:
        psi0 = actor_feature_norm()
        eta_a = (c * k / eps_i / (2.0 * zeta)) ** 2 / (c * psi0**2)
        uniform = bool(np.allclose(eta_a, eta_a[0], rtol=1e-12, atol=0.0))
        gains["eta_a"] = float(eta_a[0]) if uniform else eta_a
        gains["W_bar"] = np.maximum(W_bar, 2.0 * delta / psi0)
    return Gains({**gains, **extra}, delta, c)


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
    gains = dict(
        suggest_gains(robot, nominal_mass_scale, plant_params, reference, dt=dt, actor=True)
    )
    if not getattr(make_params(cls.Params, dict(cls.defaults)), "actor", False):
        gains.pop("eta_a")
        gains.pop("W_bar")
    return gains
