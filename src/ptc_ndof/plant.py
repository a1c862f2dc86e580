"""The "true" system the controller does not know: ABA dynamics + friction + disturbance.

    M(q) q'' + C(q, v) v + G(q) = τ_applied + d(t, v)
    d_i(t, v) = s_i [ -b_v v_i - b_c sign(v_i) + A sin(ω t + i φ) ]

The true model is the robot's URDF (optionally with a payload on the last link). With
``units="torque"`` the scale s_i is 1 (N·m, the paper's 2-DOF case: d = -0.5 v - 0.5 sgn(v) +
[2 sin t, 2 cos t]); with ``units="acceleration"`` the coefficients are accelerations and
s_i = M_ii(q_home) of the true arm, so one setting means the same on a toy and a Panda.

Integration: semi-implicit (symplectic) Euler at the control period dt (v ← v + dt a, then
q ← q ⊕ dt v), the scheme of a 1 kHz digital loop; ``integrator="rk4"`` holds τ and the
disturbance's time argument over the step and takes four ABA evaluations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ptc_ndof._types import Gain
from ptc_ndof.errors import ParameterError, ShapeError
from ptc_ndof.robot import Robot

INTEGRATORS = ("euler", "rk4")


@dataclass(frozen=True)
class PlantParams:
    """Friction, disturbance, payload and actuator limits of the true plant.

    Attributes:
        viscous: Viscous friction b_v: N·m·s/rad ("torque") or 1/s ("acceleration").
        coulomb: Coulomb friction b_c: N·m or rad/s².
        amplitude: Sinusoidal disturbance amplitude A: N·m or rad/s².
        omega: rad/s, disturbance frequency ω.
        phase_step: rad, phase offset φ between consecutive joints (π/2: [sin t, cos t]).
        units: "torque" or "acceleration" (coefficients × diag M_true(q_home)).
        saturate: Clip the applied torque to the URDF effort limits.
        payload: kg, point-like mass added at the last joint's frame origin.
        integrator: "euler" (semi-implicit) or "rk4".
    """

    viscous: Gain = 0.5
    coulomb: Gain = 0.5
    amplitude: Gain = 2.0
    omega: float = 1.0
    phase_step: float = math.pi / 2
    units: str = "torque"
    saturate: bool = False
    payload: float = 0.0
    integrator: str = "euler"

    def __post_init__(self) -> None:
        if self.units not in ("torque", "acceleration"):
            raise ParameterError(f"units must be 'torque' or 'acceleration', got {self.units!r}")
        if self.integrator not in INTEGRATORS:
            raise ParameterError(
                f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}"
            )
        if not (math.isfinite(self.payload) and self.payload >= 0):
            raise ParameterError(f"payload must be ≥ 0 kg, got {self.payload!r}")
        if not math.isfinite(self.omega):
            raise ParameterError(f"omega must be finite, got {self.omega!r}")

    @classmethod
    def paper(cls) -> PlantParams:
        """The paper's 2-DOF disturbance: d = -0.5 v - 0.5 sgn(v) + [2 sin t, 2 cos t] N·m."""
        return cls()

    @classmethod
    def for_arm(cls) -> PlantParams:
        """Default for real arms: 0.5 / 0.5 friction and 4 rad/s² disturbance × M_ii(home),
        torque saturation at the URDF effort limits."""
        return cls(amplitude=4.0, units="acceleration", saturate=True)


def default_plant_params(robot: Robot) -> PlantParams:
    """The paper's disturbance on ``two-link``, :meth:`PlantParams.for_arm` elsewhere."""
    return PlantParams.paper() if robot.spec == "two-link" else PlantParams.for_arm()


def with_payload(robot: Robot, mass: float) -> Robot:
    """Copy of ``robot`` with a point mass (tiny sphere inertia) on the last joint."""
    if mass == 0.0:
        return robot
    model = robot.model.copy()
    last = model.njoints - 1
    model.inertias[last] = model.inertias[last] + pin.Inertia.FromSphere(mass, 0.02)
    return Robot(model=model, name=robot.name, spec=robot.spec, visual_model=robot.visual_model,
                 collision_model=robot.collision_model, q_home=robot.q_home, lock=robot.lock,
                 mass_scale=robot.mass_scale)


class Plant:
    """The true arm, stepped with ``pin.aba``.

    Args:
        robot: The true robot (its URDF; the controller gets a scaled copy).
        params: Friction, disturbance and actuator settings.
        dt: s, integration step (= control period).
    """

    def __init__(self, robot: Robot, params: PlantParams, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt must be finite and > 0, got {dt!r}")
        self.robot = with_payload(robot, params.payload)
        self.params = params
        self.dt = float(dt)
        self.model = self.robot.model
        self.data = self.model.createData()
        n = self.model.nv
        self.n = n
        scale = (np.diag(self.robot.mass_matrix()).copy() if params.units == "acceleration"
                 else np.ones(n))
        self.viscous = scale * _per_joint("viscous", params.viscous, n)
        self.coulomb = scale * _per_joint("coulomb", params.coulomb, n)
        self.amplitude = scale * _per_joint("amplitude", params.amplitude, n)
        self.phases = params.phase_step * np.arange(n)
        self.effort = self.robot.effort_limit
        self.euclidean = self.robot.is_euclidean
        self.q = self.robot.q_home.copy()
        self.v = np.zeros(n)
        self.tau_applied = np.zeros(n)

    def reset(self, q0: np.ndarray, v0: np.ndarray) -> None:
        """Set the state (q0 (nq,), v0 (nv,)), validated."""
        q0 = np.asarray(q0, dtype=float)
        v0 = np.asarray(v0, dtype=float)
        if q0.shape != (self.model.nq,) or v0.shape != (self.n,):
            raise ShapeError(
                f"initial state has q0 {q0.shape}, v0 {v0.shape}; expected q0 ({self.model.nq},)"
                f" and v0 ({self.n},)"
            )
        if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
            raise ParameterError("initial state q0/v0 contains NaN or inf")
        self.q = q0.copy()
        self.v = v0.copy()

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) as the controller's sensors report them."""
        return self.q, self.v

    def disturbance(self, t: float, v: np.ndarray) -> np.ndarray:
        """d(t, v): friction plus the sinusoidal disturbance, N·m."""
        return (-self.viscous * v - self.coulomb * np.sign(v)
                + self.amplitude * np.sin(self.params.omega * t + self.phases))

    def applied(self, tau: np.ndarray) -> np.ndarray:
        """Torque reaching the joints (clipped to the effort limits when ``saturate``)."""
        if self.params.saturate:
            return np.clip(tau, -self.effort, self.effort)
        return tau

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, t: float) -> np.ndarray:
        """q'' = ABA(q, v, τ + d)."""
        return pin.aba(self.model, self.data, q, v, tau + self.disturbance(t, v))

    def step(self, tau: np.ndarray, t: float) -> None:
        """Advance the state by dt under torque ``tau`` held over [t, t + dt]."""
        tau = self.applied(tau)
        self.tau_applied = tau
        dt = self.dt
        if self.params.integrator == "euler":
            self.v = self.v + dt * self.acceleration(self.q, self.v, tau, t)
            self.q = self._integrate(self.q, self.v, dt)
            return
        q, v = self.q, self.v
        a1 = self.acceleration(q, v, tau, t)
        v2 = v + 0.5 * dt * a1
        q2 = self._integrate(q, v, 0.5 * dt)
        a2 = self.acceleration(q2, v2, tau, t + 0.5 * dt)
        v3 = v + 0.5 * dt * a2
        q3 = self._integrate(q, v2, 0.5 * dt)
        a3 = self.acceleration(q3, v3, tau, t + 0.5 * dt)
        v4 = v + dt * a3
        q4 = self._integrate(q, v3, dt)
        a4 = self.acceleration(q4, v4, tau, t + dt)
        self.q = self._integrate(q, (v + 2 * v2 + 2 * v3 + v4) / 6.0, dt)
        self.v = v + dt * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0

    def _integrate(self, q: np.ndarray, v: np.ndarray, dt: float) -> np.ndarray:
        if self.euclidean:
            return q + dt * v
        return pin.integrate(self.model, q, dt * v)

    def energy(self) -> float:
        """Kinetic + potential energy of the current state, J (for integrator tests)."""
        kinetic = pin.computeKineticEnergy(self.model, self.data, self.q, self.v)
        return float(kinetic + pin.computePotentialEnergy(self.model, self.data, self.q))


def _per_joint(name: str, value: Gain, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ShapeError(f"plant {name} has {arr.size} values; give one number or {n}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError(f"plant {name} must be finite and ≥ 0, got {value!r}")
    return arr
