"""PlantParams: every setting of the true plant (friction, disturbance, sensors, actuators,
payload, engine and the MuJoCo joint physics), checked when built; the robot's defaults.

The equations these settings enter are in :mod:`ptc_ndof.plant` (module docstring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.model.robot import Robot
from ptc_ndof.support import validation
from ptc_ndof.support.types import Gain
from ptc_ndof.support.validation import boolean, has_text, nonnegative_values

ENGINE_NAMES = ("pinocchio", "mujoco")
"""The engines :func:`ptc_ndof.plant.make_plant` can build (its registry has one loader each)."""
MAX_JOINT_PHYSICS = 1e6
"""Largest joint damping, armature or friction loss accepted (as the URDF guards' masses)."""
MUJOCO_FIELDS = ("damping", "armature", "friction_loss", "joint_limits", "urdf_dynamics")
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
        noise_q: rad, standard deviation of the Gaussian noise on the measured q (per joint
            allowed; 0 = exact sensor).
        noise_v: rad/s, standard deviation of the Gaussian noise on the measured v.
        velocity_cutoff: Hz, cutoff f_c of the first-order low-pass on the measured velocity
            (0 = no filter).
        delay_steps: control delay m in steps: the torque applied at step k was commanded at
            step k - m (0 = none).
        torque_limit: N·m, effort limits to saturate at instead of the URDF's (one number or
            one per joint); setting it turns saturation on. None = the URDF's, if ``saturate``.
        engine: Physics engine of the true arm: "pinocchio" (``pin.aba``) or "mujoco" (the same
            URDF in MuJoCo, :mod:`ptc_ndof.plant_mujoco`; needs ``pip install "ptc-ndof[mujoco]"``).
            The fields below are MuJoCo's joint physics, all off by default (so both engines
            give the same closed loop to round-off) and only accepted with engine="mujoco".
        damping: N·m·s/rad, joint damping (MuJoCo's, implicit in its Euler step; per joint
            allowed); added to the URDF's when ``urdf_dynamics``.
        armature: kg·m², rotor inertia added to the diagonal of M(q) (per joint allowed).
        friction_loss: N·m, dry friction solved as a constraint (per joint allowed); added to
            the URDF's ``friction`` when ``urdf_dynamics``.
        joint_limits: Enforce the URDF position limits (True / False, or one per joint).
        urdf_dynamics: Take the URDF's ``<dynamics damping=... friction=...>`` as well.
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
    noise_q: Gain = 0.0
    noise_v: Gain = 0.0
    velocity_cutoff: float = 0.0
    delay_steps: int = 0
    torque_limit: Gain | None = None
    engine: str = "pinocchio"
    damping: Gain = 0.0
    armature: Gain = 0.0
    friction_loss: Gain = 0.0
    joint_limits: bool | tuple[bool, ...] = False
    urdf_dynamics: bool = False

    def __post_init__(self) -> None:
        if self.units not in ("torque", "acceleration"):
            raise ParameterError(f"units must be 'torque' or 'acceleration', got {self.units!r}")
        if self.integrator not in INTEGRATORS:
            raise ParameterError(
                f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}"
            )
        validation.nonnegative_scalar("payload", self.payload, "kg")
        for name in ("omega", "phase_step"):
            validation.finite_scalar(f"plant {name}", getattr(self, name))
        for name in ("viscous", "coulomb", "amplitude", "noise_q", "noise_v"):
            validation.nonnegative_values(f"plant {name}", getattr(self, name))
        if self.torque_limit is not None:
            limit = validation.nonnegative_values("plant torque_limit", self.torque_limit)
            if np.any(limit == 0):
                raise ParameterError(
                    f"torque_limit must be > 0 N·m, got {self.torque_limit!r}; use None for the "
                    "URDF effort limits"
                )
        validation.nonnegative_scalar("velocity_cutoff", self.velocity_cutoff, "Hz (0 = no filter)")
        steps = validation.integer(
            "delay_steps", self.delay_steps, 0, "(control delay in steps)", integral_floats=True
        )  # "delay_steps=2" from the CLI
        object.__setattr__(self, "delay_steps", steps)
        validation.boolean("saturate", self.saturate)
        _check_engine_fields(self)

    @property
    def ideal_sensors(self) -> bool:
        """True when the controller sees the exact state and the commanded torque, undelayed."""
        return (
            not np.any(np.asarray(self.noise_q, dtype=float))
            and not np.any(np.asarray(self.noise_v, dtype=float))
            and self.velocity_cutoff == 0
            and self.delay_steps == 0
        )

    @classmethod
    def paper(cls) -> PlantParams:
        """The paper's 2-DOF disturbance: d = -0.5 v - 0.5 sgn(v) + [2 sin t, 2 cos t] N·m."""
        return cls()

    @classmethod
    def for_arm(cls) -> PlantParams:
        """Default for real arms: 0.5 / 0.5 friction and 4 rad/s² disturbance × M_ii(home),
        torque saturation at the URDF effort limits."""
        return cls(amplitude=4.0, units="acceleration", saturate=True)

    @classmethod
    def for_chain(cls) -> PlantParams:
        """Default for generated ``chain:N`` arms: 0.1 / 0.1 friction and 0.5 rad/s² × M_ii(home),
        no saturation.

        A straight chain has almost no inertia about its roll axes at home (M(home) of chain:12
        has condition number ~5e5), so torques scaled by M_ii(home) reach the distal roll joints
        through M⁻¹ as thousands of rad/s², and the generated effort limits (a sizing heuristic)
        clip the computed torque until the loop diverges: with :meth:`for_arm`, PTC-RLC diverged
        within 2 s on chain:6, chain:8 and chain:12, and CTPD on chain:8 and chain:12 (chain:3
        is fine). Chains are for scaling studies; pass ``plant=PlantParams.for_arm()`` to
        stress them anyway.
        """
        return cls(viscous=0.1, coulomb=0.1, amplitude=0.5, units="acceleration", saturate=False)


def default_plant_params(robot: Robot) -> PlantParams:
    """The robot's default true plant, as its registry record ``robot.case.plant`` says:
    "paper" (:meth:`PlantParams.paper`, the two-link arm), "chain" (:meth:`PlantParams.for_chain`,
    the generated chains) or "arm" (:meth:`PlantParams.for_arm`, every other robot)."""
    factories = {
        "paper": PlantParams.paper,
        "chain": PlantParams.for_chain,
        "arm": PlantParams.for_arm,
    }
    return factories[robot.case.plant]()


def _check_engine_fields(params: PlantParams) -> None:
    """Validate ``engine``, then the MuJoCo joint physics (:func:`check_fields`)."""
    if not isinstance(params.engine, str) or params.engine not in ENGINE_NAMES:
        raise UnknownNameError(
            f"unknown plant engine {params.engine!r}; known engines: {', '.join(ENGINE_NAMES)}"
        )
    check_fields(params)


def check_fields(params: PlantParams) -> None:
    """Validate the MuJoCo joint physics of ``params`` (normalising ``joint_limits`` to bools).

    Raises:
        ParameterError: a negative or non-numeric value, a non-boolean flag, or a MuJoCo option
            set on another engine.
    """
    for name, unit in (("damping", "N·m·s/rad"), ("armature", "kg·m²"), ("friction_loss", "N·m")):
        values = nonnegative_values(f"plant {name}", getattr(params, name))
        if np.any(values > MAX_JOINT_PHYSICS):  # 1e308 overflows M(q) in the designer
            raise ParameterError(
                f"plant {name} must be at most {MAX_JOINT_PHYSICS:g} {unit} (a real joint's is "
                f"far below), got {getattr(params, name)!r}"
            )
    limits = params.joint_limits
    message = f"joint_limits must be True, False or one True/False (1/0) per joint, got {limits!r}"
    if isinstance(limits, (list, tuple, np.ndarray)) and not has_text(limits):
        flags = np.asarray(limits, dtype=object)
        if flags.ndim != 1 or not all(
            isinstance(f, (bool, np.bool_)) or f in (0, 1) for f in flags.tolist()
        ):
            raise ParameterError(message)
        object.__setattr__(params, "joint_limits", tuple(bool(f) for f in flags.tolist()))
    elif not isinstance(limits, (bool, np.bool_)):
        raise ParameterError(message)
    boolean("urdf_dynamics", params.urdf_dynamics)
    if params.engine != "mujoco":
        used = [name for name in MUJOCO_FIELDS if np.any(np.asarray(getattr(params, name)))]
        if used:
            raise ParameterError(
                f"plant option(s) {used} need engine='mujoco' (the {params.engine} plant has no "
                "joint damping, armature, friction loss or limits; its friction is viscous / "
                "coulomb); set engine='mujoco' or drop them"
            )
