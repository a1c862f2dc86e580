"""The "true" system the controller does not know: ABA dynamics + friction + disturbance.

    M(q) q'' + C(q, v) v + G(q) = τ_applied + d(t, v) [+ f(t, q, v)]
    d_i(t, v) = s_i [ -b_v v_i - b_c sign(v_i) + A sin(ω t + i φ) ]

f is the user's own disturbance, if given (:mod:`ptc_ndof.disturbance`).

The true model is the robot's URDF (optionally with a payload on the last link). With
``units="torque"`` the scale s_i is 1 (N·m, the paper's 2-DOF case: d = -0.5 v - 0.5 sgn(v) +
[2 sin t, 2 cos t]); with ``units="acceleration"`` the coefficients are accelerations and
s_i = M_ii(q_home) of the true arm, so one setting means the same on a toy and a Panda.

Integration: semi-implicit (symplectic) Euler at the control period dt (v ← v + dt a, then
q ← q ⊕ dt v), the scheme of a 1 kHz digital loop; ``integrator="rk4"`` holds τ over the step
(zero-order hold) and takes four ABA evaluations, the disturbance d(t, v) evaluated at t,
t + dt/2, t + dt/2 and t + dt with the stage's velocity.

Sensors and actuators (all off by default), in the order a sample goes through them:

- measurement (:meth:`Plant.measured`): q_meas = q ⊕ n_q, v_raw = v + n_v with n_q ~ N(0, σ_q²),
  n_v ~ N(0, σ_v²) per joint, drawn from ``np.random.default_rng(seed)`` (re-seeded by
  :meth:`Plant.reset`, so a run is reproducible); then an optional first-order low-pass on the
  velocity, v_meas ← v_meas + β (v_raw - v_meas), β = 1 - exp(-2π f_c dt) (the exact
  zero-order-hold discretisation of 1 / (1 + s / (2π f_c))), started at the true v0;
- actuation (:meth:`Plant.step`): the torque applied over step k is the one commanded at step
  k - m (zero for k < m: the actuator has not received a command yet), then clipped to the
  effort limits when ``saturate``.

The package: :mod:`~ptc_ndof.plant.params` (:class:`PlantParams`), the engines, one a file
(:mod:`~ptc_ndof.plant.pinocchio`: :class:`Plant`; :mod:`~ptc_ndof.plant.mujoco`:
:class:`MujocoPlant`), their registry :data:`ENGINES` and :func:`make_plant` here, the compiled
step (:mod:`~ptc_ndof.plant.kernel`) and the user's disturbance
(:mod:`~ptc_ndof.plant.disturbance`). It may import :mod:`ptc_ndof.model`,
:mod:`ptc_ndof.numerics` and the shared tooling; never a controller.
"""

from __future__ import annotations

from ptc_ndof.errors import ParameterError
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant.disturbance import DisturbanceFn
from ptc_ndof.plant.mujoco import MujocoPlant
from ptc_ndof.plant.params import ENGINE_NAMES, INTEGRATORS, PlantParams, default_plant_params
from ptc_ndof.plant.pinocchio import Plant

__all__ = [
    "ENGINES",
    "INTEGRATORS",
    "MujocoPlant",
    "Plant",
    "PlantParams",
    "default_plant_params",
    "make_plant",
]

# Engine name → its plant class (MuJoCo itself is imported only when a MujocoPlant is built).
ENGINES: dict[str, type[Plant]] = {"pinocchio": Plant, "mujoco": MujocoPlant}
if tuple(ENGINES) != ENGINE_NAMES:  # one list of names, checked where both are known
    raise ImportError("plant engine registry and PlantParams' engine names differ")


def make_plant(
    robot: Robot,
    params: PlantParams,
    dt: float,
    seed: int = 0,
    disturbance: DisturbanceFn | None = None,
) -> Plant:
    """The true plant of ``params.engine`` (:class:`Plant` on Pinocchio, or MuJoCo's), with
    the user's ``disturbance`` f(t, q, v) -> (nv,) N·m if given.

    Raises:
        ParameterError: ``params`` is not a PlantParams.
        MissingDependencyError: engine="mujoco" and the ``mujoco`` package is not installed.
    """
    if not isinstance(params, PlantParams):
        raise ParameterError(f"plant params must be a PlantParams, got {type(params).__name__}")
    return ENGINES[params.engine](robot, params, dt, seed=seed, disturbance=disturbance)
