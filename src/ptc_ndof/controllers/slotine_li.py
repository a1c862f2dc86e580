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

One controller class; the backend is a stepper from :data:`STEPPERS`: ``"numpy"``
(:class:`NumpySlotineLiStepper`, the reference, here: Y from two regressor calls) or
``"numba"`` (:class:`ptc_ndof.controllers.compiled_rivals.NumbaSlotineLiStepper`: one O(n)
kernel for Y θ̂ and Yᵀ s without forming Y, :mod:`ptc_ndof.controllers.kernels.slotine_li`),
for arms of one-DOF revolute, prismatic and continuous joints (others run the reference).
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
from ptc_ndof.controllers.compiled_rivals import NumbaSlotineLiStepper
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
        backend: "numba" (the compiled O(n) kernel,
            :mod:`ptc_ndof.controllers.kernels.slotine_li`) or "numpy" (the reference).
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
    backend: str = "numba"

    def __post_init__(self) -> None:
        check_backend(self.backend)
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


class NumpySlotineLiStepper:
    """The plain-numpy reference step of Slotine–Li; owns θ̂. It calls the controller's
    ``regressor`` (Y from two ``pin.computeJointTorqueRegressor`` calls) at every step."""

    J_hat = 0.0

    def __init__(self, ctrl: SlotineLi) -> None:
        self.ctrl = ctrl
        self.diagnostics = np.zeros((len(Diag), ctrl.n))
        self.theta_hat = ctrl.theta0.copy()

    def reset(self) -> None:
        """θ̂ back to θ̂(0), diagnostics cleared."""
        self.theta_hat[:] = self.ctrl.theta0
        self.diagnostics[:] = 0.0

    def snapshot(self) -> Any:
        """θ̂ and the diagnostics."""
        return self.theta_hat.copy(), self.diagnostics.copy()

    def restore(self, saved: Any) -> None:
        """Put back what :meth:`snapshot` copied."""
        self.theta_hat[:], self.diagnostics[...] = saved

    def state_finite(self) -> bool:
        """θ̂ is finite."""
        return bool(np.isfinite(self.theta_hat).all())

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """τ = Y θ̂ + K_D s, then θ̂ += dt Γ Yᵀ s and the projection."""
        c = self.ctrl
        e1 = c.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        lam = c.lam
        s = e2 + lam * e1
        self.diagnostics[Diag.E1], self.diagnostics[Diag.S] = e1, s
        v_r, a_r = v_ref + lam * e1, a_ref + lam * e2
        if not c.adaptive:  # θ̂ ≡ θ̂(0) (friction entries 0): two RNEAs, no regressor
            return c.regressor.torque(q, v, v_r, a_r) + c.K_D * s
        Y = c.regressor(q, v, v_r, a_r)
        tau = Y @ self.theta_hat + c.K_D * s
        self.theta_hat += c.params.dt * c.Gamma * (Y.T @ s)
        c.project(self.theta_hat)
        return tau


class SlotineLi(SteppedController):
    """Slotine–Li adaptive controller on the nominal model's parameters, stepped by the
    backend of ``params.backend`` (:data:`STEPPERS`).

    After each step ``theta_hat`` holds θ̂_{k+1}; ``theta0`` is θ̂(0); ``regressor`` is the
    Y(q, v, v_r, a_r) evaluator (the reference's: assigning another one runs the numpy
    reference, which calls it at every step).
    """

    name = "slotine-li"
    label = "Slotine-Li"
    colour = "#8c564b"
    Params = SlotineLiParams
    has_sliding_surface = True
    steppers: ClassVar[dict[str, Any]] = {
        "numpy": NumpySlotineLiStepper,
        "numba": NumbaSlotineLiStepper,
    }

    def __init__(self, robot: Robot, params: SlotineLiParams) -> None:
        super().__init__(robot, params)
        n = self.n
        self.lam = per_joint("lam", params.lam, n)
        kd = per_joint("kd", params.kd, n, allow_zero=True)
        if params.kd_units == "mass":
            kd = kd * np.diag(robot.mass_matrix(robot.q_home))
        self.K_D = kd
        self._regressor: Any = SlotineLiRegressor(
            robot, friction=bool(params.friction), friction_eps=float(params.friction_eps)
        )
        p = self._regressor.n_params
        self.n_inertial = self._regressor.n_inertial
        self.theta0 = np.concatenate(
            [inertial_parameters(robot), np.zeros(p - self._regressor.n_inertial)]
        )
        self.Gamma = self._gamma(params, p)
        self.adaptive = bool(np.any(self.Gamma > 0))
        self._radius = params.norm_bound * float(np.linalg.norm(self.theta0))
        lam_min = np.linalg.eigvalsh(pseudo_inertia(self.theta0[: self.n_inertial]))
        self._floor = params.consistency_margin * np.maximum(lam_min[:, 0], 0.0)
        self._custom_regressor = False
        self._start()

    def backend_for(self, params: SlotineLiParams) -> str:
        """``params.backend``, except "numpy" for a replaced ``regressor`` (only the reference
        calls it) and for joints the kernel does not handle."""
        if self._custom_regressor or not NumbaSlotineLiStepper.handles(self.robot):
            return "numpy"
        return params.backend

    @property
    def regressor(self) -> Any:
        """Y(q, v, v_r, a_r) (:class:`~ptc_ndof.laws.regressor.SlotineLiRegressor`)."""
        return self._regressor

    @regressor.setter
    def regressor(self, value: Any) -> None:
        theta = self.theta_hat.copy()
        self._regressor, self._custom_regressor = value, True
        if not isinstance(self.stepper, NumpySlotineLiStepper):
            self._start()  # the reference, the one that calls it, from the same θ̂
            self.theta_hat[:] = theta

    @property
    def theta_hat(self) -> np.ndarray:
        """θ̂ after the last step (the stepper's array)."""
        return self.stepper.theta_hat  # type: ignore[attr-defined]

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

    def project(self, theta_hat: np.ndarray) -> None:
        """Apply the configured projection to ``theta_hat`` in place."""
        kind = self.params.projection
        if kind == "norm":
            delta = theta_hat - self.theta0
            norm = float(np.linalg.norm(delta))
            if norm > self._radius:
                theta_hat[:] = self.theta0 + delta * (self._radius / norm)
        elif kind == "consistent":
            k = self.n_inertial
            project_consistent(theta_hat[:k], self._floor)
            np.maximum(theta_hat[k:], 0.0, out=theta_hat[k:])

    def describe(self) -> dict[str, object]:
        """Parameters plus the size of θ."""
        return {**super().describe(), "n_params": int(self.theta0.size)}


STEPPERS = SlotineLi.steppers
"""Slotine–Li's backends by name."""
