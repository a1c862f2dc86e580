"""Slotine–Li adaptive computed torque (Slotine & Li, IJRR 6(3), 1987), in this library's signs.

With e1 = q_ref ⊖ q and e2 = v_ref − v (the library's errors, minus the textbook q̃ = q − q_d):

    s   = e2 + Λ e1                   (= −(q̃' + Λ q̃), the textbook s with the sign flipped)
    v_r = v_ref + Λ e1,   a_r = a_ref + Λ e2
    τ   = Y(q, v, v_r, a_r) θ̂ + K_D s
    θ̂'  = Γ Yᵀ s                      (= −Γ Yᵀ s_textbook)

where Y θ = M(q) a_r + C(q, v) v_r + g(q) (:class:`ptc_ndof.laws.regressor.SlotineLiRegressor`, two
``pin.computeJointTorqueRegressor`` calls; with Γ = 0 the same identity on two ``pin.rnea``
calls of the nominal model replaces Y θ̂). With the plant M v' + C v + g = τ this gives
M s' + (C + K_D) s = −Y θ̃ (θ̃ = θ̂ − θ), and V = ½ sᵀ M s + ½ θ̃ᵀ Γ⁻¹ θ̃ has
V' = −sᵀ K_D s ≤ 0 (Ṁ − 2C skew). θ̂(0) is the nominal model's parameters
(``model.inertias[i].toDynamicParameters()``), so Γ = 0 is computed torque in the Slotine–Li
form on the nominal model. θ̂ is integrated by explicit Euler after τ is computed (τ uses θ̂_k).

Projections (``projection``):

- ``"none"``: the plain law.
- ``"norm"``: ‖θ̂ − θ̂(0)‖ ≤ ``norm_bound`` · ‖θ̂(0)‖ (radial scaling back onto the ball; for a
  scalar Γ this is the Lyapunov-preserving projection of the classic analysis).
- ``"consistent"``: each body's pseudo-inertia J ⪰ ``consistency_margin`` · λ_min(J(0)) by
  eigenvalue clipping (Wensing, Kim & Slotine 2018), friction coefficients ≥ 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ptc_ndof.controllers.base import Controller, per_joint, positive_scalar
from ptc_ndof.errors import ParameterError, ShapeError
from ptc_ndof.laws.regressor import (
    SlotineLiRegressor,
    inertial_parameters,
    project_consistent,
    pseudo_inertia,
)
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain
from ptc_ndof.support.validation import has_text

PROJECTIONS = ("none", "norm", "consistent")
KD_UNITS = ("mass", "torque")


@dataclass(frozen=True)
class SlotineLiParams:
    """Slotine–Li gains. Gains may be scalars or per joint.

    Attributes:
        lam: 1/s, Λ of the sliding variable s = e2 + Λ e1 (per joint allowed).
        kd: K_D on s. With ``kd_units="mass"`` (default) kd is in 1/s and
            K_D = kd · diag M0(q_home) (N·m·s/rad), so that near home the loop has the same
            s' = −kd s as CT-PD with kp = kd Λ, kd_ct = kd + Λ; with ``"torque"`` kd is
            K_D itself in N·m·s/rad.
        kd_units: "mass" or "torque" (see ``kd``).
        gamma: Γ, adaptation gain (diagonal): one number, or one per parameter
            (10 per body, then 2 n friction entries if ``friction``); units of θ² / (N·m·rad·s⁻¹·s).
            0 freezes θ̂ (computed torque on the nominal model in the Slotine–Li form).
        gamma_scaling: "relative" multiplies Γ by (|θ̂(0)| + 1e-3 max|θ̂(0)|)² per entry, so
            every parameter adapts at a rate relative to its size (the nominal values span
            kg to 1e-4 kg·m²); "none" uses Γ as given.
        projection: "none", "norm" or "consistent" (see the module docstring).
        norm_bound: -, radius of the norm ball relative to ‖θ̂(0)‖ (projection="norm").
        consistency_margin: -, fraction of each body's initial λ_min(J) kept as the floor
            (projection="consistent"), in [0, 1).
        friction: Add viscous and Coulomb columns per joint (θ̂ starts at 0 for them).
        friction_eps: rad/s, velocity scale of the smoothed Coulomb column tanh(v/ε).
        dt: s, control period (the Euler step of θ̂).
    """

    lam: Gain = 10.0
    kd: Gain = 10.0
    kd_units: str = "mass"
    gamma: Gain = 1.0
    gamma_scaling: str = "relative"
    projection: str = "none"
    norm_bound: float = 1.0
    consistency_margin: float = 0.1
    friction: bool = False
    friction_eps: float = 1e-2
    dt: float = 1e-3

    def __post_init__(self) -> None:
        for name, value, allowed in (
            ("kd_units", self.kd_units, KD_UNITS),
            ("gamma_scaling", self.gamma_scaling, ("relative", "none")),
            ("projection", self.projection, PROJECTIONS),
        ):
            if not (isinstance(value, str) and value in allowed):
                raise ParameterError(f"{name} must be one of {allowed}, got {value!r}")
        positive_scalar("norm_bound", self.norm_bound, "(relative to ‖θ̂(0)‖)")
        margin = self.consistency_margin
        if isinstance(margin, (str, bool)) or not (
            isinstance(margin, (int, float)) and 0.0 <= margin < 1.0
        ):
            raise ParameterError(f"consistency_margin must be a number in [0, 1), got {margin!r}")
        if not isinstance(self.friction, (bool, np.bool_)):
            raise ParameterError(f"friction must be True or False, got {self.friction!r}")
        positive_scalar("friction_eps", self.friction_eps, "rad/s")
        positive_scalar("dt", self.dt, "s")


class SlotineLi(Controller):
    """Slotine–Li adaptive controller on the nominal model's parameters (numpy reference).

    After each step ``theta_hat`` holds θ̂_{k+1}; ``theta0`` is θ̂(0); ``regressor`` is the
    Y(q, v, v_r, a_r) evaluator.
    """

    name = "slotine-li"
    label = "Slotine-Li"
    colour = "#8c564b"
    Params = SlotineLiParams
    has_sliding_surface = True

    def __init__(self, robot: Robot, params: SlotineLiParams) -> None:
        super().__init__(robot, params)
        n = self.n
        self.lam = per_joint("lam", params.lam, n)
        kd = per_joint("kd", params.kd, n, allow_zero=True)
        if params.kd_units == "mass":
            kd = kd * np.diag(robot.mass_matrix(robot.q_home))
        self.K_D = kd
        self.regressor = SlotineLiRegressor(
            robot, friction=bool(params.friction), friction_eps=float(params.friction_eps)
        )
        p = self.regressor.n_params
        self.theta0 = np.concatenate(
            [inertial_parameters(robot), np.zeros(p - self.regressor.n_inertial)]
        )
        self.Gamma = self._gamma(params, p)
        self.adaptive = bool(np.any(self.Gamma > 0))
        self._radius = params.norm_bound * float(np.linalg.norm(self.theta0))
        lam_min = np.linalg.eigvalsh(pseudo_inertia(self.theta0[: self.regressor.n_inertial]))
        self._floor = params.consistency_margin * np.maximum(lam_min[:, 0], 0.0)
        self.theta_hat = self.theta0.copy()

    def _gamma(self, params: SlotineLiParams, p: int) -> np.ndarray:
        """Γ (p,) from the parameters: broadcast, validate, optionally scale by |θ̂(0)|²."""
        value = params.gamma
        try:
            if has_text(value):
                raise TypeError("text")
            gamma = np.asarray(value, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"gamma must be a number or {p} numbers, got {value!r}") from exc
        if gamma.ndim == 0:
            gamma = np.full(p, float(gamma))
        elif gamma.shape != (p,):
            raise ShapeError(
                f"gamma has {gamma.size} values but θ has {p} parameters (10 per "
                "body + 2 per joint with friction); give one number or "
                f"{p}"
            )
        if not np.all(np.isfinite(gamma)) or np.any(gamma < 0):
            raise ParameterError(f"gamma must be finite and ≥ 0, got {value!r}")
        if params.gamma_scaling == "relative":
            scale = np.abs(self.theta0)
            floor = 1e-3 * float(scale.max()) if scale.size else 0.0
            gamma = gamma * (scale + floor) ** 2
        return gamma

    def reset(self) -> None:
        """θ̂ back to θ̂(0), diagnostics cleared."""
        super().reset()
        self.theta_hat[:] = self.theta0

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
        lam = self.lam
        s = e2 + lam * e1
        self.e1[:], self.s[:] = e1, s
        v_r, a_r = v_ref + lam * e1, a_ref + lam * e2
        if not self.adaptive:  # θ̂ ≡ θ̂(0) (friction entries 0): two RNEAs, no regressor
            return self.regressor.torque(q, v, v_r, a_r) + self.K_D * s
        Y = self.regressor(q, v, v_r, a_r)
        tau = Y @ self.theta_hat + self.K_D * s
        self.theta_hat += self.params.dt * self.Gamma * (Y.T @ s)
        self._project()
        return tau

    def _project(self) -> None:
        """Apply the configured projection to θ̂ in place."""
        kind = self.params.projection
        if kind == "norm":
            delta = self.theta_hat - self.theta0
            norm = float(np.linalg.norm(delta))
            if norm > self._radius:
                self.theta_hat[:] = self.theta0 + delta * (self._radius / norm)
        elif kind == "consistent":
            k = self.regressor.n_inertial
            inertial = self.theta_hat[:k]
            project_consistent(inertial, self._floor)
            np.maximum(self.theta_hat[k:], 0.0, out=self.theta_hat[k:])

    def describe(self) -> dict[str, object]:
        """Parameters plus the size of θ."""
        return {**super().describe(), "n_params": int(self.theta0.size)}
