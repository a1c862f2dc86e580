"""Predefined-time sliding-mode control (PTSMC) on the nominal model.

The reaching law is the predefined-time stable system of Sánchez-Torres, Gómez-Gutiérrez,
López & Loukianov, "A class of predefined-time stable dynamical systems", IMA J. Math.
Control Inf. 35 (2018), whose Lyapunov characterisation is Jiménez-Rodríguez, Muñoz-Vázquez,
Sánchez-Torres, Defoort & Loukianov, "A Lyapunov-like characterization of predefined-time
stability", IEEE TAC 65(11) (2020):

    x' = −(1 / (p Tc)) exp(|x|^p) sig(x)^(1−p),   0 < p ≤ 1,

which reaches x = 0 at T(x0) = Tc (1 − exp(−|x0|^p)) < Tc for every x0 (Tc is the least upper
bound of the settling time, set by the user). Per joint, with a linear sliding variable
(this library's choice; e1 = q_ref ⊖ q, e2 = v_ref − v):

    σ = e2 + Λ e1
    u = a_ref + Λ e2 + (1 / (p Tc)) exp(|σ|^p) sig_φ(σ)^(1−p) + k sw(σ),   τ = rnea0(q, v, u)

so that on the nominal model σ' = −(1/(p Tc)) exp(|σ|^p) sig(σ)^(1−p) − k sw(σ): σ reaches 0
before Tc (the k term, for bounded model error and disturbance |l| < k, only speeds it up),
then e1 decays as exp(−Λ t). sig(x)^r = |x|^r sign(x). With a boundary layer φ > 0,
sw(σ) = sat(σ/φ) and sig_φ(σ)^(1−p) = φ^(−p) σ inside |σ| < φ (continuous at φ, no infinite
gain at 0); φ = 0 is the exact law (sign switching, it chatters at the sampling rate).

One controller class; the backend is a stepper from :data:`STEPPERS`: ``"numpy"``
(:class:`NumpyPtsmcStepper`, the reference, here) or ``"numba"``
(:class:`ptc_ndof.controllers.compiled_rivals.NumbaPtsmcStepper`,
:mod:`ptc_ndof.controllers.kernels.ptsmc`: one kernel, one ``pin.rnea``).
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
from ptc_ndof.controllers.compiled_rivals import NumbaPtsmcStepper
from ptc_ndof.errors import ParameterError
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain


@dataclass(frozen=True)
class PTSMCParams:
    """PTSMC parameters. Gains may be scalars or (n,).

    Attributes:
        Tc: s, predefined time: σ reaches 0 before Tc on the nominal model.
        p: -, exponent of the reaching law, 0 < p ≤ 1.
        lam: 1/s, Λ of the sliding variable σ = e2 + Λ e1.
        k: rad/s², robust switching gain (≥ the bound of the lumped uncertainty in
            acceleration units; 0 = none).
        boundary_layer: rad/s, φ of sat(σ/φ) and of the linear core of sig(σ)^(1−p);
            0 = exact switching.
        dt: s, control period (unused by the law; kept for a uniform interface).
        backend: "numba" (compiled kernel, :mod:`ptc_ndof.controllers.kernels.ptsmc`) or
            "numpy" (the reference).
    """

    Tc: float = 4.5
    p: float = 0.5
    lam: Gain = 10.0
    k: Gain = 5.0
    boundary_layer: float = 0.05
    dt: float = 1e-3
    backend: str = "numba"

    def __post_init__(self) -> None:
        check_backend(self.backend)
        positive_scalar("Tc", self.Tc, "s (the predefined time)")
        p = positive_scalar("p", self.p)
        if p > 1.0:
            raise ParameterError(
                f"p must satisfy 0 < p ≤ 1 for a predefined-time reaching law, got {self.p!r}"
            )
        if self.boundary_layer != 0:
            positive_scalar("boundary_layer", self.boundary_layer, "rad/s (0 = sign switching)")
        positive_scalar("dt", self.dt, "s")


class NumpyPtsmcStepper:
    """The plain-numpy reference step of PT-SMC (stateless but for its diagnostics)."""

    J_hat = 0.0

    def __init__(self, ctrl: PTSMC) -> None:
        self.nominal, self.lam, self.reaching = ctrl.nominal, ctrl.lam, ctrl.reaching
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
        """τ = rnea0(q, v, a_ref + Λ e2 + reaching(σ)), σ = e2 + Λ e1."""
        e1 = self.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        sigma = e2 + self.lam * e1
        u = a_ref + self.lam * e2 + self.reaching(sigma)
        self.diagnostics[Diag.E1], self.diagnostics[Diag.S] = e1, sigma
        return self.nominal.torque(q, v, u)


class PTSMC(SteppedController):
    """Predefined-time SMC: linear surface, predefined-time reaching law, stepped by the
    backend of ``params.backend`` (:data:`STEPPERS`)."""

    name = "ptsmc"
    label = "PTSMC"
    colour = "#ff7f0e"
    Params = PTSMCParams
    takes_Tc = True
    has_sliding_surface = True
    steppers: ClassVar[dict[str, Any]] = {"numpy": NumpyPtsmcStepper, "numba": NumbaPtsmcStepper}

    def __init__(self, robot: Robot, params: PTSMCParams) -> None:
        super().__init__(robot, params)
        self.lam = per_joint("lam", params.lam, self.n)
        self.k = per_joint("k", params.k, self.n, allow_zero=True)
        self._rate = 1.0 / (float(params.p) * float(params.Tc))
        self._start()

    def reaching(self, sigma: np.ndarray) -> np.ndarray:
        """The predefined-time term (1/(p Tc)) exp(|σ|^p) sig_φ(σ)^(1−p) + k sw(σ)."""
        p, phi = float(self.params.p), float(self.params.boundary_layer)
        mag = np.abs(sigma)
        if phi == 0.0:
            core = mag ** (1.0 - p) * np.sign(sigma)
            switch = np.sign(sigma)
        else:
            core = np.where(
                mag < phi, phi**-p * sigma, np.maximum(mag, phi) ** (1.0 - p) * np.sign(sigma)
            )
            switch = np.clip(sigma / phi, -1.0, 1.0)
        return self._rate * np.exp(mag**p) * core + self.k * switch


STEPPERS = PTSMC.steppers
"""PT-SMC's backends by name."""
