"""Computed-torque PID on the nominal model, with anti-windup.

    u = a_ref + Kp e1 + Ki z + Kd e2,   τ = rnea0(q, v, u),   z' = e1

(e1 = q_ref ⊖ q, e2 = v_ref − v). z is integrated by explicit Euler after τ is computed (τ_k
uses z_k). Anti-windup, both per joint:

- clamping: |z_i| ≤ ``integral_limit`` (rad·s) always;
- conditional integration, when ``torque_limit`` is given: τ is clipped to ±torque_limit and
  z_i is frozen while joint i is saturated and e1_i would drive it further into saturation
  (sign e1_i = sign τ_i).

One controller class; the backend is a stepper from :data:`STEPPERS`: ``"numpy"``
(:class:`NumpyCtpidStepper`, the reference, here) or ``"numba"``
(:class:`ptc_ndof.controllers.compiled_rivals.NumbaCtpidStepper`,
:mod:`ptc_ndof.controllers.kernels.ctpid`: one kernel, one ``pin.rnea``, one after-kernel).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ptc_ndof.controllers.base import (
    Diag,
    SteppedController,
    check_backend,
    per_joint,
    positive_scalar,
)
from ptc_ndof.controllers.compiled_rivals import NumbaCtpidStepper
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain


@dataclass(frozen=True)
class CTPIDParams:
    """Computed-torque PID gains (defaults: CT-PD's 100/20 plus Ki = 200, a stable cubic).

    Attributes:
        kp: 1/s², proportional gain on e1 (per joint allowed).
        ki: 1/s³, integral gain on z = ∫ e1 dt (per joint allowed; 0 = CT-PD). The linear
            loop s³ + kd s² + kp s + ki is stable iff kd kp > ki.
        kd: 1/s, derivative gain on e2 (per joint allowed).
        integral_limit: rad·s, clamp of |z_i| (per joint allowed; the number inf = no clamp).
        torque_limit: N·m, actuator limit for conditional integration and output clipping
            (one number or per joint; None = off).
        dt: s, control period (the Euler step of z).
        backend: "numba" (compiled kernels, :mod:`ptc_ndof.controllers.kernels.ctpid`) or
            "numpy" (the reference).
    """

    kp: Gain = 100.0
    ki: Gain = 200.0
    kd: Gain = 20.0
    integral_limit: Gain = 0.5
    torque_limit: Gain | None = None
    dt: float = 1e-3
    backend: str = "numba"

    def __post_init__(self) -> None:
        check_backend(self.backend)
        positive_scalar("dt", self.dt, "s")


class NumpyCtpidStepper:
    """The plain-numpy reference step of CT-PID; owns the integral z."""

    J_hat = 0.0

    def __init__(self, ctrl: CTPID) -> None:
        self.params, self.nominal = ctrl.params, ctrl.nominal
        self.kp, self.ki, self.kd = ctrl.kp, ctrl.ki, ctrl.kd
        self.integral_limit, self.torque_limit = ctrl.integral_limit, ctrl.torque_limit
        self.diagnostics = np.zeros((len(Diag), ctrl.n))
        self.z = np.zeros(ctrl.n)

    def reset(self) -> None:
        """Integral and diagnostics back to zero."""
        self.z[:] = 0.0
        self.diagnostics[:] = 0.0

    def snapshot(self) -> Any:
        """The integral and the diagnostics."""
        return self.z.copy(), self.diagnostics.copy()

    def restore(self, saved: Any) -> None:
        """Put back what :meth:`snapshot` copied."""
        self.z[:], self.diagnostics[...] = saved

    def state_finite(self) -> bool:
        """The integral is finite."""
        return bool(np.isfinite(self.z).all())

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """τ = rnea0(q, v, a_ref + Kp e1 + Ki z + Kd e2), then the anti-windup and z."""
        e1 = self.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        tau = self.nominal.torque(q, v, a_ref + self.kp * e1 + self.ki * self.z + self.kd * e2)
        grow = self.params.dt * e1
        limit = self.torque_limit
        if limit is not None:
            saturated = np.abs(tau) >= limit
            grow[saturated & (np.sign(e1) == np.sign(tau))] = 0.0
            tau = np.clip(tau, -limit, limit)
        np.clip(self.z + grow, -self.integral_limit, self.integral_limit, out=self.z)
        self.diagnostics[Diag.E1] = e1
        return tau


class CTPID(SteppedController):
    """Computed-torque PID (feedback linearisation with the nominal model + integral action),
    stepped by the backend of ``params.backend`` (:data:`STEPPERS`).

    ``z`` holds the integral ∫ e1 dt after each step.
    """

    name = "ctpid"
    label = "CT-PID"
    colour = "#e377c2"
    Params = CTPIDParams
    steppers: ClassVar[dict[str, Any]] = {"numpy": NumpyCtpidStepper, "numba": NumbaCtpidStepper}

    def __init__(self, robot: Robot, params: CTPIDParams) -> None:
        super().__init__(robot, params)
        n = self.n
        self.kp = per_joint("kp", params.kp, n, allow_zero=True)
        self.ki = per_joint("ki", params.ki, n, allow_zero=True)
        self.kd = per_joint("kd", params.kd, n, allow_zero=True)
        self.integral_limit = _limit("integral_limit", params.integral_limit, n)
        self.torque_limit = (
            None
            if params.torque_limit is None
            else per_joint("torque_limit", params.torque_limit, n)
        )
        self._start()

    @property
    def z(self) -> np.ndarray:
        """rad·s, the integral ∫ e1 dt after the last step (the stepper's array)."""
        return self.stepper.z  # type: ignore[attr-defined]


def _limit(name: str, value: Gain, n: int) -> np.ndarray:
    """A per-joint bound > 0; the single number inf means no bound (per_joint rejects inf)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == np.inf:
        return np.full(n, np.inf)
    return per_joint(name, value, n)


STEPPERS = CTPID.steppers
"""CT-PID's backends by name."""
