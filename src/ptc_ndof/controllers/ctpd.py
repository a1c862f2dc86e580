"""Computed-torque PD on the nominal model: τ = rnea0(q, v, a_ref + Kp e1 + Kd e2).

One controller class; the backend is a stepper from :data:`STEPPERS`: ``"numpy"``
(:class:`NumpyCtpdStepper`, the reference, here) or ``"numba"``
(:class:`ptc_ndof.controllers.compiled_rivals.NumbaCtpdStepper`: CT-PID's control kernel with
Ki = 0, then one ``pin.rnea``).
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
from ptc_ndof.controllers.compiled_rivals import NumbaCtpdStepper
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain


@dataclass(frozen=True)
class CTPDParams:
    """Computed-torque PD gains (critically damped at 10 rad/s by default).

    Attributes:
        kp: 1/s², proportional gain on e1 (per joint allowed).
        kd: 1/s, derivative gain on e2 (per joint allowed).
        dt: s, control period (unused by the law; kept for a uniform interface).
        backend: "numba" (compiled kernel) or "numpy" (the reference).
    """

    kp: Gain = 100.0
    kd: Gain = 20.0
    dt: float = 1e-3
    backend: str = "numba"

    def __post_init__(self) -> None:
        check_backend(self.backend)
        positive_scalar("dt", self.dt, "s")


class NumpyCtpdStepper:
    """The plain-numpy reference step of CT-PD (stateless but for its diagnostics)."""

    J_hat = 0.0

    def __init__(self, ctrl: CTPD) -> None:
        self.nominal, self.kp, self.kd = ctrl.nominal, ctrl.kp, ctrl.kd
        self.diagnostics = np.zeros((len(Diag), ctrl.n))

    def reset(self) -> None:
        """Zero the diagnostics."""
        self.diagnostics[:] = 0.0

    def snapshot(self) -> Any:
        """The diagnostics (the law keeps no other state)."""
        return self.diagnostics.copy()

    def restore(self, saved: Any) -> None:
        """Put the diagnostics back."""
        self.diagnostics[...] = saved

    def state_finite(self) -> bool:
        """Nothing beyond the diagnostics."""
        return True

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """τ = rnea0(q, v, a_ref + Kp e1 + Kd e2)."""
        e1 = self.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        self.diagnostics[Diag.E1] = e1
        return self.nominal.torque(q, v, a_ref + self.kp * e1 + self.kd * e2)


class CTPD(SteppedController):
    """Computed-torque PD (feedback linearisation with the nominal model), stepped by the
    backend of ``params.backend`` (:data:`STEPPERS`)."""

    name = "ctpd"
    label = "CTPD"
    colour = "#9467bd"
    Params = CTPDParams
    steppers: ClassVar[dict[str, Any]] = {"numpy": NumpyCtpdStepper, "numba": NumbaCtpdStepper}

    def __init__(self, robot: Robot, params: CTPDParams) -> None:
        super().__init__(robot, params)
        self.kp = per_joint("kp", params.kp, self.n, allow_zero=True)
        self.kd = per_joint("kd", params.kd, self.n, allow_zero=True)
        self._start()


STEPPERS = CTPD.steppers
"""CT-PD's backends by name."""
