"""Computed-torque PD on the nominal model: τ = rnea0(q, v, a_ref + Kp e1 + Kd e2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ptc_ndof.controllers.base import Controller, per_joint, positive_scalar
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain


@dataclass(frozen=True)
class CTPDParams:
    """Computed-torque PD gains (critically damped at 10 rad/s by default).

    Attributes:
        kp: 1/s², proportional gain on e1 (per joint allowed).
        kd: 1/s, derivative gain on e2 (per joint allowed).
        dt: s, control period (unused by the law; kept for a uniform interface).
    """

    kp: Gain = 100.0
    kd: Gain = 20.0
    dt: float = 1e-3

    def __post_init__(self) -> None:
        positive_scalar("dt", self.dt, "s")


class CTPD(Controller):
    """Computed-torque PD (feedback linearisation with the nominal model)."""

    name = "ctpd"
    label = "CTPD"
    colour = "#9467bd"
    Params = CTPDParams

    def __init__(self, robot: Robot, params: CTPDParams) -> None:
        super().__init__(robot, params)
        self.kp = per_joint("kp", params.kp, self.n, allow_zero=True)
        self.kd = per_joint("kd", params.kd, self.n, allow_zero=True)

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        e1 = self.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        self.e1[:] = e1
        return self.nominal.torque(q, v, a_ref + self.kp * e1 + self.kd * e2)
