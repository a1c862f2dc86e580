"""Reference trajectories: joint angles q_ref(t) with consistent v_ref(t), a_ref(t).

Every reference works in joint *angles* (length nv); :meth:`Robot.angles_to_q` converts them to
Pinocchio configurations for arms with continuous joints. ``sample(t)`` evaluates a whole time
grid at once, ``ref(t)`` one instant.

Named references (:func:`make_reference`):

- ``sine``: the paper's q_d = [sin t, cos t] on the paper's case (``robot.case.paper_case``,
  the two-link arm); on other arms q_home + A sin(t + 0.7 i) with A = 0.3 rad (shrunk to stay
  inside the joint limits).
- ``high-frequency``: 0.5 [sin 3t, cos 3t] on the paper's case; else
  q_home + A/2 sin(3t + 0.7 i).
- ``step``: constant target ``robot.case.step_target`` ([1, -0.5] on the two-link arm); else
  q_home + 0.3 (-1)^i.
- ``min-jerk``: quintic point-to-point from q_home to the step target in ``duration`` s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import ParameterError, ShapeError, TrajectoryError, UnknownNameError
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.validation import positive_scalar, real_array, short

RefTriple = tuple[np.ndarray, np.ndarray, np.ndarray]


class Reference:
    """Base class: subclasses implement ``sample`` on a (T,) time grid → three (T, n) arrays."""

    n: int

    def sample(self, t: np.ndarray) -> RefTriple:  # pragma: no cover - abstract
        raise NotImplementedError

    def __call__(self, t: float) -> RefTriple:
        q, v, a = self.sample(np.array([float(t)]))
        return q[0], v[0], a[0]


class Sine(Reference):
    """q = offset + A sin(ω t + φ), per joint."""

    def __init__(self, offset: Any, amplitude: Any, omega: Any, phase: Any = 0.0) -> None:
        self.offset = np.atleast_1d(np.asarray(offset, dtype=float))
        self.n = self.offset.size
        self.amplitude = np.broadcast_to(np.asarray(amplitude, dtype=float), (self.n,)).copy()
        self.omega = np.broadcast_to(np.asarray(omega, dtype=float), (self.n,)).copy()
        self.phase = np.broadcast_to(np.asarray(phase, dtype=float), (self.n,)).copy()

    def sample(self, t: np.ndarray) -> RefTriple:
        arg = np.outer(t, self.omega) + self.phase
        sin, cos = np.sin(arg), np.cos(arg)
        return (
            self.offset + self.amplitude * sin,
            self.amplitude * self.omega * cos,
            -self.amplitude * self.omega**2 * sin,
        )


class Step(Reference):
    """Constant target: q = target, v = a = 0 (the step case)."""

    def __init__(self, target: Any) -> None:
        self.target = np.atleast_1d(np.asarray(target, dtype=float))
        self.n = self.target.size

    def sample(self, t: np.ndarray) -> RefTriple:
        q = np.broadcast_to(self.target, (t.size, self.n)).copy()
        return q, np.zeros_like(q), np.zeros_like(q)


class MinJerk(Reference):
    """Quintic minimum-jerk move from ``start`` to ``goal`` over [t0, t0 + duration]."""

    def __init__(self, start: Any, goal: Any, duration: float, t0: float = 0.0) -> None:
        self.start = np.atleast_1d(np.asarray(start, dtype=float))
        self.goal = np.atleast_1d(np.asarray(goal, dtype=float))
        if self.start.shape != self.goal.shape:
            raise ShapeError(f"min-jerk start {self.start.shape} and goal {self.goal.shape} differ")
        duration = positive_scalar("min-jerk duration", duration, "s")
        self.n, self.duration, self.t0 = self.start.size, duration, float(t0)

    def sample(self, t: np.ndarray) -> RefTriple:
        x = np.clip((np.asarray(t) - self.t0) / self.duration, 0.0, 1.0)[:, None]
        inside = ((np.asarray(t) > self.t0) & (np.asarray(t) < self.t0 + self.duration))[:, None]
        d = self.goal - self.start
        pos = 10 * x**3 - 15 * x**4 + 6 * x**5
        vel = (30 * x**2 - 60 * x**3 + 30 * x**4) / self.duration
        acc = (60 * x - 180 * x**2 + 120 * x**3) / self.duration**2
        return self.start + d * pos, d * vel * inside, d * acc * inside


class FunctionReference(Reference):
    """A user callable f(t) -> (q_ref, v_ref, a_ref), each of length n, checked per call."""

    def __init__(self, fn: Callable[[float], RefTriple], n: int) -> None:
        if not callable(fn):
            raise ParameterError(f"reference must be a name or a callable, got {fn!r}")
        self.fn, self.n = fn, int(n)

    def sample(self, t: np.ndarray) -> RefTriple:
        out = np.empty((3, t.size, self.n))
        for i, ti in enumerate(t):
            out[:, i, :] = self._one(float(ti))
        return out[0], out[1], out[2]

    def _one(self, t: float) -> np.ndarray:
        name = _name(self.fn)
        try:
            values = self.fn(t)
        except (Exception, SystemExit) as exc:  # user code: sys.exit() would end the CLI
            what = (
                f"called sys.exit({short(exc.code)}) at t = {t:.6g} s; a reference must return "
                "(q_ref, v_ref, a_ref), not exit"
                if isinstance(exc, SystemExit)
                else f"raised at t = {t:.6g} s: {type(exc).__name__}: {short(exc, 300)}"
            )
            raise TrajectoryError(f"the reference callable {what}{name}") from exc
        arr = real_array(values)
        if isinstance(arr, str):
            raise TrajectoryError(
                f"the reference callable must return (q_ref, v_ref, a_ref) arrays of "
                f"real numbers, got {short(values)} at t = {t:.6g} s: {arr}{name}"
            )
        if arr.shape != (3, self.n):
            raise TrajectoryError(
                f"the reference callable returned shape {arr.shape} at t = {t:.6g} s; "
                f"expected three arrays of length {self.n} (q_ref, v_ref, a_ref){name}"
            )
        if not np.all(np.isfinite(arr)):
            raise TrajectoryError(f"the reference callable returned NaN/inf at t = {t:.6g} s{name}")
        return arr


def _name(fn: Any) -> str:
    """' (callable spiral)', naming the user's function in a message ('' for an object)."""
    name = getattr(fn, "__qualname__", None)
    return f" (callable {short(name, 60)[1:-1]})" if isinstance(name, str) and name else ""


REFERENCES = ("sine", "high-frequency", "step", "min-jerk")


def home_angles(robot: Robot) -> np.ndarray:
    """The home posture as joint angles (nv,)."""
    if robot.is_euclidean:
        return robot.q_home.copy()
    return pin.difference(robot.model, pin.neutral(robot.model), robot.q_home)


def _safe_amplitude(robot: Robot, centre: np.ndarray, amplitude: float) -> np.ndarray:
    """Per-joint amplitude shrunk so centre ± A stays within 95 % of the joint range."""
    amp = np.full(robot.nv, amplitude)
    if not robot.is_euclidean:
        return amp
    lo, hi = robot.position_limits
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    room = np.minimum(centre - lo, hi - centre) * 0.95
    amp[finite] = np.clip(np.minimum(amp[finite], room[finite]), 0.0, None)
    return amp


def _clip_to_limits(robot: Robot, q: np.ndarray) -> np.ndarray:
    if not robot.is_euclidean:
        return q
    lo, hi = robot.position_limits
    margin = 0.05 * np.where(np.isfinite(hi - lo), hi - lo, 0.0)
    return np.clip(q, lo + margin, hi - margin)


def step_target(robot: Robot) -> np.ndarray:
    """Default step target: the robot's ``case.step_target`` ([1, -0.5] on two-link), else
    q_home + 0.3 (-1)^i within limits."""
    if robot.case.step_target is not None:
        return np.array(robot.case.step_target, dtype=float)
    home = home_angles(robot)
    return _clip_to_limits(robot, home + 0.3 * (-1.0) ** np.arange(robot.nv))


ReferenceSpec = str | Callable[[float], RefTriple] | Reference
"""What names a reference: a registry name, a callable f(t) -> (q, v, a) or a Reference."""


def make_reference(name: ReferenceSpec, robot: Robot, **kw: Any) -> Reference:
    """A named reference for ``robot`` (see module docstring), a callable, or a Reference."""
    n = robot.nv
    if isinstance(name, Reference):
        ref = name
    elif callable(name):
        ref = FunctionReference(name, n)
    elif name == "sine" or name == "high-frequency":
        fast = name == "high-frequency"
        if robot.case.paper_case:
            ref = Sine(np.zeros(2), 0.5 if fast else 1.0, 3.0 if fast else 1.0, [0.0, math.pi / 2])
        else:
            home = home_angles(robot)
            amp = _safe_amplitude(robot, home, kw.get("amplitude", 0.3) * (0.5 if fast else 1.0))
            phases = kw.get("phase_step", 0.7) * np.arange(n)
            ref = Sine(home, amp, kw.get("omega", 3.0 if fast else 1.0), phases)
    elif name == "step":
        ref = Step(kw.get("target", step_target(robot)))
    elif name == "min-jerk":
        ref = MinJerk(
            home_angles(robot), kw.get("target", step_target(robot)), kw.get("move_time", 2.0)
        )
    else:
        raise UnknownNameError(
            f"unknown reference {name!r}; known: {', '.join(REFERENCES)}, or pass a callable "
            "f(t) -> (q_ref, v_ref, a_ref)"
        )
    if ref.n != n:
        raise ShapeError(f"the reference has {ref.n} joints but the robot has {n}")
    return ref
