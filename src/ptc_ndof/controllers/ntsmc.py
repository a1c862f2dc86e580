"""Non-singular terminal sliding-mode control (the paper's comparator; docs/algorithm.md §6).

Per joint, sig(x)^p = |x|^p sign(x), 1 < γ < 2:

    s = α e1 + β sig(e2)^γ
    u = a_ref + (α / (β γ)) sig(e2)^(2-γ) + k1 s + k2 sw(s),   τ = rnea0(q, v, u)

so that s' = β γ |e2|^(γ-1) (-k1 s - k2 sw(s) - l). sw is sign (true switching, it chatters)
or sat(s/φ) with a boundary layer φ > 0.

One controller class; the backend is a stepper from :data:`STEPPERS`: ``"numpy"``
(:class:`NumpyNtsmcStepper`, the reference, here) or ``"numba"``
(:class:`ptc_ndof.controllers.compiled.NumbaNtsmcStepper`,
:mod:`ptc_ndof.controllers.kernels.ntsmc`).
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
from ptc_ndof.controllers.compiled import NumbaNtsmcStepper
from ptc_ndof.errors import ParameterError
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain


def sig(x: np.ndarray, p: float) -> np.ndarray:
    """sig(x)^p = |x|^p sign(x)."""
    return np.abs(x) ** p * np.sign(x)


@dataclass(frozen=True)
class NTSMCParams:
    """NTSMC parameters (paper values). Gains may be scalars or (n,).

    Attributes:
        alpha: 1/s, surface weight on e1.
        beta: s^(γ-1), surface weight on sig(e2)^γ.
        gamma: -, terminal exponent, 1 < γ < 2.
        k1: 1/s (in acceleration units), linear reaching gain.
        k2: rad/s², switching gain.
        boundary_layer: φ of sat(s/φ); 0 means true sign switching (the paper's form).
        dt: s, control period (unused by the law; kept for a uniform interface).
        backend: "numba" (compiled kernel, :mod:`ptc_ndof.controllers.kernels.ntsmc`) or "numpy"
            (the reference).
    """

    alpha: Gain = 10.0
    beta: Gain = 1.0 / 3.0
    gamma: float = 5.0 / 3.0
    k1: Gain = 30.0
    k2: Gain = 10.0
    boundary_layer: float = 0.0
    dt: float = 1e-3
    backend: str = "numba"

    def __post_init__(self) -> None:
        check_backend(self.backend)
        gamma = positive_scalar("gamma", self.gamma)
        if not (1.0 < gamma < 2.0):
            raise ParameterError(
                f"gamma must satisfy 1 < gamma < 2 for a non-singular surface, got {self.gamma!r}"
            )
        if self.boundary_layer != 0:
            positive_scalar("boundary_layer", self.boundary_layer, "(0 = sign switching)")
        positive_scalar("dt", self.dt, "s")


class NumpyNtsmcStepper:
    """The plain-numpy reference step of NTSMC (stateless but for its diagnostics)."""

    J_hat = 0.0

    def __init__(self, ctrl: NTSMC) -> None:
        self.params, self.nominal = ctrl.params, ctrl.nominal
        self.alpha, self.beta, self.k1, self.k2 = ctrl.alpha, ctrl.beta, ctrl.k1, ctrl.k2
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
        """τ = rnea0(q, v, u) of the module docstring's law."""
        p = self.params
        e1 = self.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        s = self.alpha * e1 + self.beta * sig(e2, p.gamma)
        phi = p.boundary_layer
        switch = np.sign(s) if phi == 0.0 else np.clip(s / phi, -1.0, 1.0)
        u = (
            a_ref
            + self.alpha / (self.beta * p.gamma) * sig(e2, 2.0 - p.gamma)
            + self.k1 * s
            + self.k2 * switch
        )
        self.diagnostics[Diag.E1], self.diagnostics[Diag.S] = e1, s
        return self.nominal.torque(q, v, u)


class NTSMC(SteppedController):
    """Non-singular terminal SMC on the nominal model, stepped by the backend of
    ``params.backend`` (:data:`STEPPERS`)."""

    name = "ntsmc"
    label = "NTSMC"
    colour = "#2ca02c"
    Params = NTSMCParams
    has_sliding_surface = True
    steppers: ClassVar[dict[str, Any]] = {"numpy": NumpyNtsmcStepper, "numba": NumbaNtsmcStepper}

    def __init__(self, robot: Robot, params: NTSMCParams) -> None:
        super().__init__(robot, params)
        n = self.n
        self.alpha = per_joint("alpha", params.alpha, n)
        self.beta = per_joint("beta", params.beta, n)
        self.k1 = per_joint("k1", params.k1, n, allow_zero=True)
        self.k2 = per_joint("k2", params.k2, n, allow_zero=True)
        self._start()


STEPPERS = NTSMC.steppers
"""NTSMC's backends by name."""
