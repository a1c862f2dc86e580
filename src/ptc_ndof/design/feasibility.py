"""Feasibility of a task before running it: can the true arm follow the reference at all?

The torque a perfect controller would need along the reference is the true model's inverse
dynamics plus the disturbance the plant adds there:

    τ_needed,i = max_t |RNEA_true(q_ref, v_ref, a_ref)_i| + b_c,i + b_v,i |v_ref,i| + A_i
                 (+ |f(t, q_ref, v_ref)_i| of the user's disturbance, if any)

The user's disturbance f is Python code of any speed: it is evaluated for at most
:data:`USER_SECONDS` of wall time (instants spread over the run first, so a slow f is checked
on fewer of them, and a call that hangs ends the check, which is then skipped).

Where it exceeds the effort limit the actuators saturate and no controller can track (e.g.
``bravo7_no_ee``: holding it against gravity needs more than its 9 N·m joints give). The
reference's speed is also compared with the URDF velocity limits. A task that fails either is
*infeasible*: :func:`check_plant` says by how much, :func:`warn_if_infeasible` issues one
:class:`~ptc_ndof.errors.FeasibilityWarning` line naming the joint, the torque needed and the
limit. :meth:`ptc_ndof.scenario.Scenario.run` records :meth:`Feasibility.as_meta` in
``Result.meta["feasibility"]`` (:func:`ptc_ndof.simulation.metrics.feasible` reads it back);
``tune`` and ``benchmark`` can call :func:`check_world` on each candidate to skip or flag it.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import FeasibilityWarning
from ptc_ndof.simulation.world import World, WorldSource, as_world
from ptc_ndof.support.deadline import time_limit

if TYPE_CHECKING:
    from ptc_ndof.plant import Plant
    from ptc_ndof.simulation.references import Reference

__all__ = [
    "Feasibility",
    "check_plant",
    "check_scenario",
    "check_world",
    "precheck",
    "warn_if_infeasible",
]

SAMPLES = 2000  # reference samples checked (evenly spread over the run)
USER_SECONDS = 2.0
"""s of wall time the user's disturbance may take in the check (module docstring)."""


@dataclass(frozen=True)
class Feasibility:
    """What a task needs against what the arm can give, per joint.

    Attributes:
        joint_names: The actuated joints, in velocity order.
        torque_needed: N·m, max over the run of |inverse dynamics| + disturbance bound.
        effort_limit: N·m, the limits the plant saturates at (inf where none).
        velocity_needed: rad/s, max |v_ref| over the run.
        velocity_limit: rad/s, the URDF velocity limits (inf where none).
        t_worst: s, when each joint needs its largest torque.
    """

    joint_names: tuple[str, ...]
    torque_needed: np.ndarray
    effort_limit: np.ndarray
    velocity_needed: np.ndarray
    velocity_limit: np.ndarray
    t_worst: np.ndarray

    @property
    def torque_short(self) -> np.ndarray:
        """(n,) bool, joints whose needed torque exceeds the effort limit."""
        return self.torque_needed > self.effort_limit

    @property
    def velocity_short(self) -> np.ndarray:
        """(n,) bool, joints whose reference is faster than the velocity limit."""
        return self.velocity_needed > self.velocity_limit

    @property
    def feasible(self) -> bool:
        """True when no joint needs more torque or speed than its limits."""
        return not (self.torque_short.any() or self.velocity_short.any())

    def message(self) -> str | None:
        """One line naming the worst joint, what it needs and its limit (None if feasible)."""
        if self.feasible:
            return None
        parts = []
        torque = np.flatnonzero(self.torque_short)
        if torque.size:
            ratio = self.torque_needed[torque] / self.effort_limit[torque]
            i = int(torque[np.argmax(ratio)])
            parts.append(
                f"joint {self.joint_names[i]!r} needs {self.torque_needed[i]:.3g} N·m (at "
                f"t = {self.t_worst[i]:.3g} s: inverse dynamics of the true arm + disturbance "
                f"bound) but its effort limit is {self.effort_limit[i]:.3g} N·m"
                + _others(self.joint_names, torque, i)
            )
        speed = np.flatnonzero(self.velocity_short)
        if speed.size:
            i = int(speed[np.argmax(self.velocity_needed[speed] / self.velocity_limit[speed])])
            parts.append(
                f"joint {self.joint_names[i]!r}'s reference moves at "
                f"{self.velocity_needed[i]:.3g} rad/s but its velocity limit is "
                f"{self.velocity_limit[i]:.3g} rad/s" + _others(self.joint_names, speed, i)
            )
        return (
            "the task is infeasible: " + "; ".join(parts) + "; the actuators will saturate "
            "and the arm cannot track: slow or shrink the reference, lighten the arm, or "
            "raise the limits (--plant torque_limit=...)"
        )

    def as_meta(self) -> dict[str, Any]:
        """JSON-able summary for ``Result.meta["feasibility"]``."""

        def listed(arr: np.ndarray) -> list[float | None]:
            return [float(x) if math.isfinite(x) else None for x in arr.tolist()]

        return {
            "feasible": self.feasible,
            "torque_needed": listed(self.torque_needed),
            "effort_limit": listed(self.effort_limit),
            "velocity_needed": listed(self.velocity_needed),
            "velocity_limit": listed(self.velocity_limit),
            "message": self.message(),
        }


def _others(names: tuple[str, ...], joints: np.ndarray, worst: int) -> str:
    rest = [names[j] for j in joints.tolist() if j != worst]
    return f" (also {', '.join(repr(n) for n in rest)})" if rest else ""


def check_plant(
    plant: Plant, reference: Reference, duration: float, *, samples: int = SAMPLES
) -> Feasibility:
    """Compare the torque and speed the reference needs on ``plant`` with its limits.

    Args:
        plant: The true plant (its robot, effort limits, friction, disturbance).
        reference: The joint-angle reference.
        duration: s, the run's length (the reference is sampled on [0, duration]).
        samples: How many instants to check (evenly spread, ends included).

    Returns:
        The :class:`Feasibility` report (nothing is warned: see :func:`warn_if_infeasible`).
    """
    robot = plant.robot
    steps = max(round(float(duration) / plant.dt), 1)  # instants of the control grid k·dt
    t = np.unique(np.linspace(0, steps - 1, min(max(int(samples), 2), steps)).round()) * plant.dt
    q_ref, v_ref, a_ref = (np.asarray(x, dtype=float) for x in reference.sample(t))
    q_cfg = q_ref if robot.is_euclidean else robot.angles_to_q(q_ref)
    model, data = robot.model, robot.model.createData()
    tau = np.empty_like(v_ref)
    with np.errstate(all="ignore"):
        for k in range(t.size):
            tau[k] = pin.rnea(model, data, q_cfg[k], v_ref[k], a_ref[k])
        bound = plant.coulomb + plant.viscous * np.abs(v_ref) + plant.amplitude
        needed = np.abs(tau) + bound
        extra = getattr(plant, "extra", None)
        if extra is not None:
            needed += np.abs(_user_terms(extra, t, q_cfg, v_ref))
    worst = np.argmax(needed, axis=0)
    vel_limit = np.asarray(model.velocityLimit, dtype=float).copy()
    vel_limit[~np.isfinite(vel_limit) | (vel_limit <= 0)] = np.inf
    return Feasibility(
        joint_names=tuple(robot.joint_names),
        torque_needed=needed.max(axis=0),
        effort_limit=np.asarray(getattr(plant, "effort", robot.effort_limit), dtype=float).copy(),
        velocity_needed=np.abs(v_ref).max(axis=0),
        velocity_limit=vel_limit,
        t_worst=t[worst],
    )


def _user_terms(extra: Any, t: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """f(t_k, q_k, v_k) on as many instants as :data:`USER_SECONDS` allows (zeros on the
    others), coarse to fine over the run; a call that hangs raises (the check is skipped)."""
    out = np.zeros_like(v)
    order = np.argsort(_spread(t.size), kind="stable")
    start = time.monotonic()
    with time_limit(USER_SECONDS, "the feasibility check's calls of the disturbance"):
        for k in order.tolist():
            out[k] = extra(float(t[k]), q[k], v[k])
            if time.monotonic() - start > USER_SECONDS:
                break
    return out


def _spread(n: int) -> np.ndarray:
    """The pass in which each of n instants is visited: every 256th first, then every 64th..."""
    index = np.arange(n)
    level = np.full(n, 5)
    for rank, stride in enumerate((256, 64, 16, 4, 1)):
        level = np.where((index % stride == 0) & (level == 5), rank, level)
    return level


def precheck(plant: Plant, reference: Reference, duration: float) -> Feasibility | None:
    """:func:`check_plant` before a run: None when the reference cannot be sampled or is
    malformed (the run itself then reports that with its own message)."""
    try:
        report = check_plant(plant, reference, duration)
    except (Exception, SystemExit):  # advisory: simulate() names the reference's fault
        return None
    ok = all(np.all(np.isfinite(x)) for x in (report.torque_needed, report.velocity_needed))
    return report if ok else None


def check_world(world: World | WorldSource) -> Feasibility:
    """Check a world's plant and reference (a Scenario is built first; ``tune``,
    ``benchmark``)."""
    world = as_world(world)
    return check_plant(world.plant, world.reference, world.duration)


check_scenario = check_world
"""The former name of :func:`check_world` (it takes a Scenario as well)."""


def warn_if_infeasible(report: Feasibility, stacklevel: int = 2) -> bool:
    """Issue the report's one-line FeasibilityWarning if the task is infeasible.

    Returns:
        True when the task is feasible.
    """
    message = report.message()
    if message is not None:
        warnings.warn(message, FeasibilityWarning, stacklevel=stacklevel + 1)
    return message is None
