"""Robot: a Pinocchio model (+ visuals) built from a URDF, example-robot-data or code.

A :class:`Robot` is the *true* arm as its URDF describes it. The controller's nominal model is
``robot.scaled(nominal_mass_scale)``: the same kinematics with every link mass and rotational
inertia multiplied by the factor (the paper's 80 % mismatch is the default 1.8).

Specs accepted by :func:`load_robot`:

- a shipped name (``"two-link"``; see :mod:`ptc_ndof.robots`),
- an example-robot-data name (``"panda"``, ``"ur5"``, ...),
- ``"chain:N"``: a generated N-link serial arm (``"chain:N:planar"`` for parallel axes),
- a path to a URDF file (meshes resolved through ``package_dirs``),
- a :class:`Robot`, a ``pin.Model`` or a ``pinocchio.RobotWrapper`` (what
  ``example_robot_data.load`` returns: its model, geometry, ``q0`` and URDF file are kept).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import JointMismatchError, ParameterError, RobotLoadError
from ptc_ndof.model.mesh_paths import check_mesh_paths

if TYPE_CHECKING:
    from ptc_ndof.model.registry import RobotCase


@dataclass(repr=False)
class Robot:
    """A robot arm: Pinocchio model, optional geometry, and where it came from.

    Attributes:
        model: Pinocchio kinematic/dynamic model (fixed base).
        name: Short display name.
        spec: The spec string it was loaded from (used to reload it, e.g. in worker processes).
        visual_model: Visual geometry for meshcat, or None.
        collision_model: Collision geometry, or None.
        q_home: Home configuration (nq,), inside the joint limits.
        lock: Names of the joints locked out of the original model.
        mass_scale: Factor applied to every link inertia relative to the source URDF.
        urdf_path: The URDF file the model was built from (None for a model built in code);
            the MuJoCo plant rebuilds the arm from it.
        lock_values: Configuration (q entries) each locked joint was locked at, by name.
    """

    model: pin.Model
    name: str = "robot"
    spec: str = ""
    visual_model: pin.GeometryModel | None = None
    collision_model: pin.GeometryModel | None = None
    q_home: np.ndarray = field(default_factory=lambda: np.zeros(0))
    lock: tuple[str, ...] = ()
    mass_scale: float = 1.0
    urdf_path: Path | None = None
    lock_values: dict[str, tuple[float, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.model.nv == 0:
            raise RobotLoadError(
                f"robot {self.name!r} has no actuated joints (nv = 0); "
                "give a URDF with revolute/prismatic joints or lock fewer joints"
            )
        if self.q_home.size == 0:
            self.q_home = _default_home(self.model)
        self.q_home = np.asarray(self.q_home, dtype=float).copy()
        if self.q_home.shape != (self.model.nq,):
            raise ParameterError(
                f"q_home has shape {self.q_home.shape}, expected ({self.model.nq},) "
                f"for {self.name!r}"
            )

    def __repr__(self) -> str:
        """One line: name, spec, joints (first … last), locks, mass scale, visual geometries."""
        names = self.joint_names
        joints = ", ".join(names) if len(names) <= 3 else f"{names[0]} … {names[-1]}"
        spec = f", spec={self.spec!r}" if self.spec and self.spec != self.name else ""
        lock = f", locked={list(self.lock)}" if self.lock else ""
        scale = f", mass_scale={self.mass_scale:g}" if self.mass_scale != 1.0 else ""
        meshes = self.visual_model.ngeoms if self.visual_model is not None else 0
        return (
            f"Robot({self.name!r}{spec}, nq={self.nq}, nv={self.nv} [{joints}]{lock}{scale}, "
            f"{meshes} visual geometries)"
        )

    @property
    def case(self) -> RobotCase:
        """The registry's :class:`~ptc_ndof.model.RobotCase` for this robot's spec."""
        from ptc_ndof.model.registry import case_for

        return case_for(self.spec)

    def copy(self) -> Robot:
        """An independent copy: its own Pinocchio model and geometry models (changing one
        robot's masses or limits never changes another's)."""
        return replace(
            self,
            model=self.model.copy(),
            visual_model=None if self.visual_model is None else self.visual_model.copy(),
            collision_model=None if self.collision_model is None else self.collision_model.copy(),
            q_home=self.q_home.copy(),
            lock_values=dict(self.lock_values),
        )

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_model(
        cls,
        model: pin.Model,
        *,
        name: str | None = None,
        visual_model: pin.GeometryModel | None = None,
        q_home: np.ndarray | None = None,
    ) -> Robot:
        """Wrap an existing ``pin.Model`` (e.g. built in code).

        Raises:
            ParameterError: ``model`` is not a ``pin.Model``.
            RobotLoadError: floating base, no actuated joint, or a link with negative or
                non-finite mass.
        """
        if not isinstance(model, pin.Model):
            raise ParameterError(
                f"from_model expects a pinocchio.Model, got {type(model).__name__}"
            )
        label = name or model.name or "robot"
        if model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer":
            raise RobotLoadError(
                f"model {label!r} has a floating base; ptc_ndof controls fixed-base arms "
                "(build the model without the free-flyer root joint)"
            )
        for i in range(1, model.njoints):
            mass = float(model.inertias[i].mass)
            if not (math.isfinite(mass) and mass >= 0.0):
                raise RobotLoadError(
                    f"model {label!r}: the body of joint {model.names[i]!r} has mass {mass}; "
                    "every mass must be a finite number >= 0 kg"
                )
        return cls(
            model=model,
            name=name or model.name or "robot",
            spec="",
            visual_model=visual_model,
            q_home=np.zeros(0) if q_home is None else np.asarray(q_home, dtype=float),
        )

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        *,
        package_dirs: Sequence[str] | None = None,
        lock: Sequence[str] | None = None,
        name: str | None = None,
        check: bool = True,
    ) -> Robot:
        """Load a URDF file (checked with yourdfpy first), optionally locking joints."""
        path = Path(path)
        try:
            path.stat()
        except FileNotFoundError:
            pass
        except (OSError, ValueError) as exc:  # a name too long, a NUL byte, no permission
            raise RobotLoadError(
                f"URDF file {str(path)!r:.200} cannot be read: {type(exc).__name__}: "
                f"{getattr(exc, 'strerror', None) or exc}; give a path to a .urdf file"
            ) from exc
        if not path.is_file():
            what = (
                "is a directory, not a file"
                if path.is_dir()
                else "is not a regular file (a device, a pipe or a socket)"
                if path.exists()
                else "does not exist"
            )
            raise RobotLoadError(
                f"URDF file {str(path)!r} {what}; give a path to a .urdf file, a shipped "
                "name (see `ptc-ndof robots`), an example-robot-data name, or chain:N"
            )
        if check:
            from ptc_ndof.model.urdf_check import check_urdf

            check_urdf(path)
        if isinstance(package_dirs, (str, Path)):
            package_dirs = [str(package_dirs)]
        dirs = [str(d) for d in (package_dirs or [])] or [str(path.parent)]
        try:
            model = pin.buildModelFromUrdf(str(path))
        except Exception as exc:  # Pinocchio raises plain RuntimeError / ValueError
            raise RobotLoadError(f"Pinocchio could not build {str(path)!r}: {exc}") from exc
        check_mesh_paths(path, dirs)  # before any mesh is read: in its package, a mesh file
        visual = _try_geometry(path, model, dirs, pin.GeometryType.VISUAL)
        collision = _try_geometry(path, model, dirs, pin.GeometryType.COLLISION)
        robot = cls(
            model=model,
            name=name or model.name or path.stem,
            spec=str(path),
            visual_model=visual,
            collision_model=collision,
            urdf_path=path.resolve(),
        )
        return robot.locked(lock) if lock else robot

    # -- derived robots -----------------------------------------------------------------
    def locked(self, joints: Sequence[str], q_lock: np.ndarray | None = None) -> Robot:
        """Reduced robot with ``joints`` locked at ``q_lock`` (default: ``q_home``)."""
        names = list(dict.fromkeys([joints] if isinstance(joints, str) else joints))
        unknown = [j for j in names if j == "universe" or not self.model.existJointName(j)]
        if unknown:
            raise RobotLoadError(
                f"cannot lock {unknown} on {self.name!r}: no such joint. "
                f"Known joints: {', '.join(self.joint_names)}"
            )
        ids = [self.model.getJointId(j) for j in names]
        q_ref = self.q_home if q_lock is None else np.asarray(q_lock, dtype=float)
        if q_ref.shape != (self.model.nq,):
            raise ParameterError(
                f"q_lock has shape {q_ref.shape}; give the full configuration "
                f"({self.model.nq},) of {self.name!r} before locking"
            )
        geoms = [g for g in (self.visual_model, self.collision_model) if g is not None]
        if geoms:
            reduced, geoms_r = pin.buildReducedModel(self.model, geoms, ids, q_ref)
        else:
            reduced, geoms_r = pin.buildReducedModel(self.model, ids, q_ref), []
        it = iter(geoms_r)
        visual = next(it) if self.visual_model is not None else None
        collision = next(it) if self.collision_model is not None else None
        keep = [i for i in range(1, self.model.njoints) if self.model.names[i] not in names]
        q_home = (
            np.concatenate(
                [
                    self.q_home[self.model.idx_qs[i] : self.model.idx_qs[i] + self.model.nqs[i]]
                    for i in keep
                ]
            )
            if keep
            else np.zeros(0)
        )
        return Robot(
            model=reduced,
            name=self.name,
            spec=self.spec,
            visual_model=visual,
            collision_model=collision,
            q_home=q_home,
            lock=tuple(self.lock) + tuple(names),
            mass_scale=self.mass_scale,
            urdf_path=self.urdf_path,
            lock_values={
                **self.lock_values,
                **{
                    self.model.names[i]: tuple(
                        q_ref[
                            self.model.idx_qs[i] : self.model.idx_qs[i] + self.model.nqs[i]
                        ].tolist()
                    )
                    for i in ids
                },
            },
        )

    def with_payload(self, mass: float, radius: float = 0.02) -> Robot:
        """Copy with a point-like mass (a sphere of ``radius`` m) at the last joint's frame."""
        if mass == 0.0:
            return self
        model = self.model.copy()
        last = model.njoints - 1
        model.inertias[last] = model.inertias[last] + pin.Inertia.FromSphere(mass, radius)
        return replace(self, model=model)

    def scaled(self, factor: float) -> Robot:
        """Copy with every link mass and rotational inertia multiplied by ``factor``.

        The centre of mass of each link stays where it is, so M(q), C(q, v) and G(q) all scale
        by ``factor``: this is the nominal model of the paper (m0 = 1.8 m).
        """
        if not (isinstance(factor, (int, float)) and math.isfinite(factor) and factor > 0):
            raise ParameterError(
                f"nominal mass scale must be a finite number > 0, got {factor!r} "
                "(1.0 = perfect model, the paper uses 1.8)"
            )
        model = self.model.copy()
        for i in range(model.njoints):
            inertia = model.inertias[i]
            model.inertias[i] = pin.Inertia(
                inertia.mass * factor, inertia.lever.copy(), inertia.inertia * factor
            )
        return Robot(
            model=model,
            name=self.name,
            spec=self.spec,
            visual_model=self.visual_model,
            collision_model=self.collision_model,
            q_home=self.q_home,
            lock=self.lock,
            mass_scale=self.mass_scale * factor,
            urdf_path=self.urdf_path,
            lock_values=self.lock_values,
        )

    # -- facts --------------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Configuration size."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Number of joint velocities = number of controlled joints."""
        return int(self.model.nv)

    @property
    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in velocity order."""
        return [self.model.names[i] for i in range(1, self.model.njoints)]

    @property
    def effort_limit(self) -> np.ndarray:
        """Effort (torque) limits from the URDF, N·m; inf where the URDF gives none or 0."""
        lim = np.asarray(self.model.effortLimit, dtype=float).copy()
        lim[~np.isfinite(lim) | (lim <= 0)] = np.inf
        return lim

    @property
    def position_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) joint position limits, rad, in configuration space."""
        return (
            np.asarray(self.model.lowerPositionLimit, dtype=float).copy(),
            np.asarray(self.model.upperPositionLimit, dtype=float).copy(),
        )

    @property
    def is_euclidean(self) -> bool:
        """True when q and v live in the same space (no continuous / free joints): e1 = q_d − q."""
        return self.model.nq == self.model.nv

    def angles_to_q(self, angles: np.ndarray) -> np.ndarray:
        """Joint angles (nv,) or (T, nv) → configurations (nq,) or (T, nq).

        Revolute and prismatic joints store the angle itself; a continuous joint stores
        (cos θ, sin θ). The conversion is ``pin.integrate(model, neutral, angles)``.
        """
        angles = np.asarray(angles, dtype=float)
        q0 = pin.neutral(self.model)
        if self.is_euclidean:
            return angles + q0  # broadcasts over a (T, nv) trajectory too
        if angles.ndim == 1:
            return pin.integrate(self.model, q0, angles)
        return np.stack([pin.integrate(self.model, q0, a) for a in angles])

    def q_to_angles(self, q: np.ndarray, near: np.ndarray | None = None) -> np.ndarray:
        """Configurations (nq,) or (T, nq) → joint angles (nv,) or (T, nv): the inverse of
        :meth:`angles_to_q`.

        A continuous joint's angle is atan2(sin θ, cos θ), taken within π of ``near`` (same
        shape as the result, e.g. the reference) so that a joint that has turned several
        times keeps its turns; without ``near`` a trajectory is unwrapped along time.
        """
        q = np.asarray(q, dtype=float)
        model = self.model
        if self.is_euclidean:
            return q - pin.neutral(model)
        out = np.empty((*q.shape[:-1], model.nv))
        for j in range(1, model.njoints):
            iq, iv, nq, nv = model.idx_qs[j], model.idx_vs[j], model.nqs[j], model.nvs[j]
            if nq == nv:
                out[..., iv : iv + nv] = q[..., iq : iq + nq] - pin.neutral(model)[iq : iq + nq]
            elif (nq, nv) == (2, 1):  # continuous: (cos θ, sin θ)
                theta = np.arctan2(q[..., iq + 1], q[..., iq])
                if near is not None:
                    ref = np.asarray(near, dtype=float)[..., iv]
                    theta = ref + (theta - ref + np.pi) % (2.0 * np.pi) - np.pi
                elif theta.ndim == 1:
                    theta = np.unwrap(theta)
                out[..., iv] = theta
            else:  # pragma: no cover - fixed-base arms have no spherical joints
                rows = np.atleast_2d(q)
                diff = np.stack([pin.difference(model, pin.neutral(model), r) for r in rows])
                out[..., iv : iv + nv] = diff[:, iv : iv + nv].reshape(out[..., iv : iv + nv].shape)
        return out

    def mass_matrix(self, q: np.ndarray | None = None) -> np.ndarray:
        """Joint-space inertia M(q) (nv, nv) from CRBA, symmetrised (default q = q_home)."""
        data = self.model.createData()
        M = pin.crba(self.model, data, self.q_home if q is None else np.asarray(q, dtype=float))
        return np.triu(M) + np.triu(M, 1).T

    def total_mass(self) -> float:
        """Sum of link masses, kg."""
        return float(sum(self.model.inertias[i].mass for i in range(self.model.njoints)))

    def check_same_joints(self, other: Robot, what: str = "the other robot") -> None:
        """Raise unless ``other`` has this robot's joints: names, order and types.

        Raises:
            JointMismatchError: naming the first joint that differs (or the extra/missing ones).
        """
        mine, theirs = self.joint_names, other.joint_names
        for i, (a, b) in enumerate(zip(mine, theirs, strict=False)):
            kind_a = self.model.joints[i + 1].shortname()
            kind_b = other.model.joints[i + 1].shortname()
            if a != b or kind_a != kind_b:
                raise JointMismatchError(
                    f"{what} {other.name!r} differs from {self.name!r} at joint {i + 1}: "
                    f"{b!r} ({kind_b}) where {self.name!r} has {a!r} ({kind_a}); both must "
                    "have the same joints in the same order (lock the extra ones)"
                )
        if len(mine) != len(theirs):
            longer, extra = (
                (self.name, mine[len(theirs) :])
                if len(mine) > len(theirs)
                else (other.name, theirs[len(mine) :])
            )
            raise JointMismatchError(
                f"{what} {other.name!r} has {len(theirs)} joints and {self.name!r} has "
                f"{len(mine)}: {longer!r} also has {extra}; lock them (lock=[...]) or give a "
                "robot with the same joints"
            )


def _default_home(model: pin.Model) -> np.ndarray:
    """Neutral configuration, clipped into finite joint limits."""
    q = pin.neutral(model)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    if model.nq == model.nv:
        q[finite] = np.clip(q[finite], lo[finite], hi[finite])
    return q


def _try_geometry(
    path: Path, model: pin.Model, dirs: list[str], kind: pin.GeometryType
) -> pin.GeometryModel | None:
    """Build the visual / collision geometry; None (with a warning) if meshes are missing."""
    try:
        return pin.buildGeomFromUrdf(model, str(path), kind, package_dirs=dirs)
    except Exception as exc:  # missing mesh files should not stop control
        warnings.warn(
            f"could not load {kind.name.lower()} geometry of {path.name} ({exc}); "
            "pass package_dirs=[...] (--package-dir DIR on the command line) pointing to "
            "the folder that holds the meshes' package to view it",
            stacklevel=3,
        )
        return None
