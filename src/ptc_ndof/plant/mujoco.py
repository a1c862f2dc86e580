"""MuJoCo as the true plant: the robot's URDF rebuilt in MuJoCo, an engine independent of the
Pinocchio model the controller's nominal model comes from (``PlantParams(engine="mujoco")``).

The MjModel is built from the same URDF file (``Robot.urdf_path``) with MuJoCo's importer
(:class:`mujoco.MjSpec`), taking every ``<inertial>`` exactly as written: no inertia from geometry
(visual and collision elements are stripped before the import; contacts are off anyway), no
mass/inertia bounding or balancing, no fused static bodies. Gravity is Pinocchio's
``model.gravity``; joints are matched to Pinocchio's by name; continuous joints, (cos θ, sin θ) in
Pinocchio, are hinge angles θ in MuJoCo. Joints locked in the Robot (the Panda's fingers) are
removed from the MjSpec and their child bodies fixed at the lock value, so their mass is carried
as in ``pin.buildReducedModel``; a payload is a rigidly attached point body, as in
:meth:`~ptc_ndof.model.robot.Robot.with_payload`.

Everything the nominal model does not know is off by default (joint limits, contacts, equality
constraints such as URDF mimics, the URDF's damping/friction), so with identical physics this
plant and :class:`~ptc_ndof.plant.Plant` give the same closed loop to round-off. The physics
MuJoCo adds, each off by default and per joint allowed: ``damping``, ``armature``,
``friction_loss``, ``joint_limits`` and the URDF's ``<dynamics>`` (``urdf_dynamics``).

Stepping: sensors, delay, saturation and the disturbance d(t, v) are :class:`Plant`'s; the
applied torque + d(t, v) is MuJoCo's ``qfrc_applied``. With ``integrator="euler"`` a step is one
``mj_step`` with MuJoCo's Euler integrator, the same semi-implicit Euler as Plant (v ← v + dt a,
then q ← q + dt v), except that joint damping is taken implicitly ((M + dt D) in the velocity
update, MuJoCo's default); with ``"rk4"`` Plant's RK4 calls :meth:`MujocoPlant.acceleration`
(``mj_forward``'s qacc) four times, the disturbance's time argument moving as with Pinocchio.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from ptc_ndof.errors import (
    FloatingBaseError,
    JointMismatchError,
    MissingDependencyError,
    NoURDFError,
    RobotLoadError,
    ShapeError,
)
from ptc_ndof.model.robot import Robot
from ptc_ndof.plant.disturbance import DisturbanceFn
from ptc_ndof.plant.params import PlantParams
from ptc_ndof.plant.pinocchio import Plant
from ptc_ndof.support.validation import per_joint

INSTALL = 'pip install "ptc-ndof[mujoco]"'
PAYLOAD_RADIUS = 0.02  # m, the sphere of Robot.with_payload's point mass


def import_mujoco() -> Any:
    """The ``mujoco`` module, or a one-line MissingDependencyError with the install command."""
    try:
        import mujoco
    except ImportError as exc:
        raise MissingDependencyError(
            f"engine='mujoco' needs the mujoco package: {INSTALL}"
        ) from exc
    return mujoco


class MujocoPlant(Plant):
    """The true arm stepped by MuJoCo (module docstring); q and v stay in Pinocchio's layout.

    Args:
        robot: The true robot; it must come from a URDF file (``robot.urdf_path``).
        params: As for :class:`Plant`, with ``engine="mujoco"`` and MuJoCo's joint physics.
        dt: s, integration step (= control period = MuJoCo's timestep).
        seed: Seed of the sensor-noise generator.
        disturbance: The user's f(t, q, v) -> (nv,) N·m (as for :class:`Plant`).

    Raises:
        MissingDependencyError: ``mujoco`` is not installed.
        NoURDFError, FloatingBaseError, JointMismatchError: the robot cannot be rebuilt.
    """

    def __init__(
        self,
        robot: Robot,
        params: PlantParams,
        dt: float,
        seed: int = 0,
        disturbance: DisturbanceFn | None = None,
    ) -> None:
        self.mujoco = import_mujoco()
        super().__init__(robot, params, dt, seed, disturbance)
        n = self.n
        extra = {
            name: per_joint(f"plant {name}", getattr(params, name), n, allow_zero=True)
            for name in ("damping", "armature", "friction_loss")
        }
        limits = np.asarray(params.joint_limits, dtype=bool)
        if limits.ndim == 0:
            limits = np.full(n, bool(limits))
        elif limits.shape != (n,):
            raise ShapeError(
                f"joint_limits has {limits.size} values but the robot has {n} "
                f"joints; give True/False or {n} of them"
            )
        self.mj_model = build_model(self.mujoco, robot, self.model, params, self.dt, extra, limits)
        self.mj_data = self.mujoco.MjData(self.mj_model)
        self._map_joints()
        _check_same_arm(self, extra["armature"])

    # -- state exchange between the two layouts ------------------------------------------------
    def _map_joints(self) -> None:
        """Index arrays from Pinocchio's q / v entries to MuJoCo's qpos / qvel, by joint name."""
        mj, model = self.mujoco, self.mj_model
        pq, mq, pc, mc, pv, mv = [], [], [], [], [], []
        for i in range(1, self.model.njoints):
            jid = mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT, self.model.names[i])
            pv.append(self.model.idx_vs[i])
            mv.append(model.jnt_dofadr[jid])
            if self.model.nqs[i] == 2:  # continuous: (cos θ, sin θ) ↔ θ
                pc.append(self.model.idx_qs[i])
                mc.append(model.jnt_qposadr[jid])
            else:
                pq.append(self.model.idx_qs[i])
                mq.append(model.jnt_qposadr[jid])
        self._pq, self._mq, self._pc, self._mc, self._pv, self._mv = (
            np.asarray(x, dtype=int) for x in (pq, mq, pc, mc, pv, mv)
        )

    def _load(self, q: np.ndarray, v: np.ndarray, force: np.ndarray) -> None:
        """Write Pinocchio-layout q, v and a generalised force into MuJoCo's data."""
        d = self.mj_data
        d.qpos[self._mq] = q[self._pq]
        if self._pc.size:
            d.qpos[self._mc] = np.arctan2(q[self._pc + 1], q[self._pc])
        d.qvel[self._mv] = v[self._pv]
        d.qfrc_applied[self._mv] = force[self._pv]

    def _state(self) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's qpos, qvel as Pinocchio-layout q, v."""
        d = self.mj_data
        q = np.empty(self.model.nq)
        q[self._pq] = d.qpos[self._mq]
        if self._pc.size:
            angle = d.qpos[self._mc]
            q[self._pc], q[self._pc + 1] = np.cos(angle), np.sin(angle)
        v = np.empty(self.n)
        v[self._pv] = d.qvel[self._mv]
        return q, v

    # -- dynamics ------------------------------------------------------------------------------
    def _setup_fast_path(self) -> None:
        """No compiled Pinocchio step here: every step goes through MuJoCo."""
        self.__dict__.pop("step", None)
        self._fast = None

    def reset(self, q0: np.ndarray, v0: np.ndarray) -> None:
        """Set the state (as :meth:`Plant.reset`) and clear MuJoCo's data (solver warm start)."""
        super().reset(q0, v0)
        self.mujoco.mj_resetData(self.mj_model, self.mj_data)

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, t: float) -> np.ndarray:
        """q'' from ``mj_forward`` with τ + d(t, v) applied (MuJoCo's damping explicit here)."""
        self._load(q, v, tau + self.disturbance(t, v, q))
        self.mujoco.mj_forward(self.mj_model, self.mj_data)
        a = np.empty(self.n)
        a[self._pv] = self.mj_data.qacc[self._mv]
        return a

    def _advance(self, tau: np.ndarray, t: float) -> None:
        if self.params.integrator != "euler":
            super()._advance(tau, t)  # RK4 on acceleration()
            return
        self._load(self.q, self.v, tau + self.disturbance(t, self.v, self.q))
        self.mujoco.mj_step(self.mj_model, self.mj_data)  # Euler: v += dt a; q += dt v
        self.q, self.v = self._state()

    def energy(self) -> float:
        """Kinetic (with armature) + potential energy of the current state, J (MuJoCo's)."""
        mj, d = self.mujoco, self.mj_data
        self._load(self.q, self.v, np.zeros(self.n))
        mj.mj_forward(self.mj_model, d)
        mj.mj_energyPos(self.mj_model, d)
        mj.mj_energyVel(self.mj_model, d)
        return float(d.energy[0] + d.energy[1])


# -- building the MjModel ------------------------------------------------------------------------
def urdf_text(robot: Robot) -> str:
    """The robot's URDF without ``<visual>`` / ``<collision>`` (meshes are never loaded).

    Raises:
        NoURDFError: the robot records no URDF file, or the file is gone.
    """
    path = robot.urdf_path
    if path is None:
        raise NoURDFError(
            f"robot {robot.name!r} has no URDF file (a pin.Model built in code?); the MuJoCo "
            "plant rebuilds the arm from its URDF: load it from a .urdf file or a robot name, "
            "or use engine='pinocchio'"
        )
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise NoURDFError(f"cannot read the URDF {str(path)!r} of {robot.name!r}: {exc}") from exc
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    return ET.tostring(root, encoding="unicode")


def build_model(
    mj: Any,
    robot: Robot,
    model: Any,
    params: PlantParams,
    dt: float,
    extra: dict[str, np.ndarray],
    limits: np.ndarray,
) -> Any:
    """Compile the MjModel of ``robot`` (module docstring); ``model`` is the plant's pin.Model.

    Raises:
        FloatingBaseError, JointMismatchError: the two models cannot be matched.
    """
    if model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer":
        raise FloatingBaseError(
            f"robot {robot.name!r} has a floating base; the MuJoCo plant is for fixed-base arms"
        )
    spec = mj.MjSpec.from_string(urdf_text(robot))
    compiler = spec.compiler
    compiler.fusestatic = False
    compiler.inertiafromgeom = mj.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    compiler.balanceinertia = False
    compiler.boundmass = compiler.boundinertia = 0.0
    for equality in list(spec.equalities):  # e.g. URDF mimic joints: unknown to the nominal model
        spec.delete(equality)
    _lock_joints(mj, spec, robot.lock_values)
    joints = _match_joints(spec, model, robot.name)
    option = spec.option
    option.timestep = dt
    option.integrator = mj.mjtIntegrator.mjINT_EULER
    option.gravity = np.asarray(model.gravity.linear, dtype=float)
    option.disableflags |= int(
        mj.mjtDisableBit.mjDSBL_CONTACT
        | mj.mjtDisableBit.mjDSBL_EQUALITY
        | mj.mjtDisableBit.mjDSBL_AUTORESET
    )
    option.enableflags |= int(mj.mjtEnableBit.mjENBL_ENERGY)
    armature = np.asarray(model.armature, dtype=float)
    for k, joint in enumerate(joints):
        urdf = params.urdf_dynamics
        joint.damping = [(joint.damping[0] if urdf else 0.0) + extra["damping"][k], 0.0, 0.0]
        joint.frictionloss = (joint.frictionloss if urdf else 0.0) + extra["friction_loss"][k]
        joint.armature = armature[model.idx_vs[k + 1]] + extra["armature"][k]
        joint.stiffness = 0.0 * joint.stiffness
        bounded = limits[k] and joint.range[1] > joint.range[0]
        joint.limited = mj.mjtLimited.mjLIMITED_TRUE if bounded else mj.mjtLimited.mjLIMITED_FALSE
    _scale_and_load(spec, robot, joints[-1], params.payload)
    try:
        return spec.compile()
    except Exception as exc:  # mujoco raises ValueError with its compiler's message
        raise _compile_error(robot, exc) from exc


def _compile_error(robot: Robot, exc: Exception) -> RobotLoadError:
    """MuJoCo's compiler message, with the fix for what Pinocchio accepts and MuJoCo does not."""
    text = " ".join(str(exc).split())
    if "mass and inertia of moving bodies" in text:
        found = re.search(r"Element name '([^']*)'", text)
        link = f"link {found.group(1)!r}" if found else "a moving link"
        return RobotLoadError(
            f"MuJoCo cannot simulate {robot.name!r}: {link} has a zero principal moment of "
            "inertia (a point mass or a thin rod), which MuJoCo rejects on moving bodies and "
            "Pinocchio accepts; use engine='pinocchio', or give the link a small inertia in the "
            "URDF (e.g. a 1 cm sphere of mass m: ixx = iyy = izz = 4e-5 m kg·m²)"
        )
    return RobotLoadError(f"MuJoCo could not compile {robot.name!r}: {text}")


def _lock_joints(mj: Any, spec: Any, values: dict[str, tuple[float, ...]]) -> None:
    """Delete each locked joint and move its body to where the joint held it."""
    for name, q in values.items():
        joint = spec.joint(name)
        if joint is None:
            raise JointMismatchError(f"locked joint {name!r} is missing in MuJoCo's import")
        body = joint.parent
        quat = np.asarray(body.quat, dtype=float)
        axis = np.asarray(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
        if joint.type == mj.mjtJoint.mjJNT_SLIDE:
            shift = axis * q[0]
        else:  # rotation by θ about the axis through joint.pos
            angle = q[0] if len(q) == 1 else math.atan2(q[1], q[0])
            turn = np.zeros(4)
            mj.mju_axisAngle2Quat(turn, axis, angle)
            pos = np.asarray(joint.pos, dtype=float)
            rotated = np.zeros(3)
            mj.mju_rotVecQuat(rotated, pos, turn)
            shift = pos - rotated
            new = np.zeros(4)
            mj.mju_mulQuat(new, quat, turn)
            body.quat = new
        moved = np.zeros(3)
        mj.mju_rotVecQuat(moved, shift, quat)
        body.pos = np.asarray(body.pos, dtype=float) + moved
        spec.delete(joint)


def _match_joints(spec: Any, model: Any, label: str) -> list[Any]:
    """MuJoCo's joints in Pinocchio's velocity order, checked one-to-one by name and kind."""
    out = []
    for i in range(1, model.njoints):
        name, kind = model.names[i], model.joints[i].shortname()
        if model.nvs[i] != 1:
            raise JointMismatchError(
                f"joint {name!r} of {label!r} is a {kind} with "
                f"{model.nvs[i]} DOF; the MuJoCo plant takes 1-DOF joints"
            )
        joint = spec.joint(name)
        if joint is None:
            raise JointMismatchError(
                f"joint {name!r} of {label!r} is missing in MuJoCo's import of its URDF "
                f"(MuJoCo has: {', '.join(j.name for j in spec.joints) or 'none'})"
            )
        slide = joint.type.name == "mjJNT_SLIDE"
        if slide != ("Prismatic" in kind or kind.startswith("JointModelP")):
            raise JointMismatchError(
                f"joint {name!r} is {kind} in Pinocchio but {joint.type.name} in MuJoCo"
            )
        out.append(joint)
    known = set(model.names)
    unmatched = [j.name for j in spec.joints if j.name not in known]
    if unmatched:
        free = [j.name for j in spec.joints if j.type.name in ("mjJNT_FREE", "mjJNT_BALL")]
        error = FloatingBaseError if free else JointMismatchError
        raise error(f"MuJoCo's import of {label!r} has joints Pinocchio does not: {unmatched}")
    return out


def _scale_and_load(spec: Any, robot: Robot, last: Any, payload: float) -> None:
    """Scale every body inertia by ``robot.mass_scale``; attach the payload to the last link."""
    if robot.mass_scale != 1.0:
        for body in spec.bodies:
            body.mass = body.mass * robot.mass_scale
            body.inertia = np.asarray(body.inertia) * robot.mass_scale
            body.fullinertia = np.asarray(body.fullinertia) * robot.mass_scale
    if payload > 0:
        inertia = 0.4 * payload * PAYLOAD_RADIUS**2  # pin.Inertia.FromSphere
        last.parent.add_body(
            name="ptc_payload",
            pos=[0.0, 0.0, 0.0],
            mass=payload,
            inertia=[inertia] * 3,
            explicitinertial=True,
        )


def _check_same_arm(plant: MujocoPlant, extra_armature: np.ndarray) -> None:
    """M(q_home) and G(q_home) of MuJoCo's model equal Pinocchio's (minus added armature).

    Raises:
        RobotLoadError: the import differs (a URDF feature one of the importers reads
            differently), with the largest relative difference.
    """
    import pinocchio as pin

    mj, m, d = plant.mujoco, plant.mj_model, plant.mj_data
    q = plant.robot.q_home
    plant._load(q, np.zeros(plant.n), np.zeros(plant.n))
    mj.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mj.mj_fullM(m, d, full)
    order = np.empty(plant.n, dtype=int)
    order[plant._pv] = plant._mv
    M_mj = full[np.ix_(order, order)] - np.diag(extra_armature)
    M_pin = plant.robot.mass_matrix(q)
    G_pin = pin.computeGeneralizedGravity(plant.model, plant.model.createData(), q)
    scale_m = max(float(np.max(np.abs(M_pin))), 1e-12)
    scale_g = max(float(np.max(np.abs(G_pin))), 1e-9)
    err_m = float(np.max(np.abs(M_mj - M_pin))) / scale_m
    err_g = float(np.max(np.abs(d.qfrc_bias[order] - G_pin))) / scale_g
    if err_m > 1e-8 or err_g > 1e-8:
        raise RobotLoadError(
            f"MuJoCo's model of {plant.robot.name!r} is not Pinocchio's: relative difference "
            f"{err_m:.2e} in M(q_home), {err_g:.2e} in G(q_home); check the URDF's <inertial> "
            "elements (both importers must read the same masses) or use engine='pinocchio'"
        )
