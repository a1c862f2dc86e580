"""PTC-RLC: predefined-time delayed sliding surface + Lemma 1 reaching law + Actor (+ Critic).

    τ = rnea0(q, v, u_eq + u_rob - l̂)   ⇒   s' = -u_rob - (l - l̂)

"baseline" is the same law with the Actor off (l̂ ≡ 0), as in the paper's comparison.

One controller class; the backend is a stepper from :data:`STEPPERS`: ``"numpy"``
(:class:`NumpyPtcStepper`, the plain-numpy reference, here) or ``"numba"``
(:class:`ptc_ndof.controllers.compiled.NumbaPtcStepper`, the compiled fast path of
:mod:`ptc_ndof.controllers.kernels.ptc`, within 1e-12 of the peak torque of the reference).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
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
from ptc_ndof.controllers.compiled import NumbaPtcStepper
from ptc_ndof.errors import ParameterError, ParameterWarning
from ptc_ndof.laws.actor import INPUT_MAPS, Actor
from ptc_ndof.laws.critic import Critic
from ptc_ndof.laws.rbf import grid_centres
from ptc_ndof.laws.reaching import cap_reaching, chi, reaching_law
from ptc_ndof.laws.surface import DelayBuffer, DelayGain, equivalent_control, sliding_surface
from ptc_ndof.model.robot import Robot
from ptc_ndof.support.types import Gain


@dataclass(frozen=True)
class PTCParams:
    """PTC-RLC parameters; defaults are the paper's Table 1. Gains may be scalars or (n,).

    Attributes:
        Tc: s, predefined convergence time (h = Tc / 3).
        a: 1/s, sliding-surface rate.
        k: rad/s², robust gain of the reaching law (per joint allowed).
        lam: -, reaching-law exponent gain λ.
        mu: -, reaching-law exponent saturation μ (χ = λ/(1+μ) must exceed 1).
        eps: rad/s, boundary layer ϵ of sat(s/ϵ).
        eta_a: Actor learning rate η_a.
        eta_c: Critic learning rate η_c.
        W_bar: Weight-norm bound W̄ of Actor and Critic.
        nodes: Actor RBF grid nodes per input axis (N = nodes²; the paper's N = 25 → 5).
        width: Actor RBF width ω.
        grid_range: Actor centres span [-grid_range, grid_range]² in z.
        Mb: Bump sharpness M of R_h.
        dt: s, control period (sets the delay-buffer length h/dt; interpolated if fractional).
        actor: Use the Actor (False gives the paper's Baseline).
        actor_input: "errors" (z = [e1, e2]), "state" (z = [q, v]) or f(e1, e2, q, v) -> (n, 2).
        critic: Run the Critic (reported Ĵ and Bellman residual; never fed to the torque).
        critic_nodes: Critic RBF nodes on e1_i (per joint).
        critic_width: rad, Critic RBF width.
        Q: Critic utility weight on e1².
        R: Critic utility weight on τ².
        gamma_d: s, Critic discount time constant.
        reach_slope: 1/s, cap κ_max of the reaching term, |u_rob,i| ≤ κ_max,i |s_i|
            (inf, the default: the paper's law). In a loop sampled at dt the reaching term
            alone moves s by about -c dt u_rob in one step (c: the true/nominal acceleration
            ratio), so κ_max ≤ 1 / (c dt) means it can never overshoot s = 0 in a step,
            whatever k, λ, μ are (docs/algorithm.md §2, "sampled loop").
        torque_limit: N·m, the controller clips its own command to ±torque_limit (one number,
            one per joint, or "urdf": the nominal robot's effort limits); None: no clipping.
        antiwindup: With a torque limit, freeze the Actor's update on joint i while the last
            τ_i was clipped and the update would push it further (conditional integration:
            σ_i s_i > 0, σ_i = ±1 the side it was clipped on).
        backend: "numba" (compiled kernels, :mod:`ptc_ndof.controllers.kernels.ptc`) or "numpy" (the
            plain reference). A callable ``actor_input`` always runs on "numpy".
    """

    Tc: float = 4.5
    a: float = 1.5
    k: Gain = 9.9
    lam: Gain = 3.0
    mu: Gain = 1.2
    eps: Gain = 0.05
    eta_a: Gain = 10.0
    eta_c: float = 30.0
    W_bar: Gain = 50.0
    nodes: int = 5
    width: float = 0.4
    grid_range: float = 1.0
    Mb: float = 1.0
    dt: float = 1e-3
    actor: bool = True
    actor_input: str | Callable[..., Any] = "errors"
    critic: bool = True
    critic_nodes: int = 5
    critic_width: float = 0.4
    Q: Gain = 1.0
    R: Gain = 1e-3
    gamma_d: float = 1.0
    reach_slope: Gain = math.inf
    torque_limit: Gain | str | None = None
    antiwindup: bool = True
    backend: str = "numba"

    def __post_init__(self) -> None:
        check_backend(self.backend)
        positive_scalar("Tc", self.Tc, "s (the predefined convergence time)")
        positive_scalar("a", self.a, "1/s")
        positive_scalar("Mb", self.Mb)
        positive_scalar("dt", self.dt, "s")
        positive_scalar("width", self.width, "(RBF width ω)")
        positive_scalar("critic_width", self.critic_width)
        positive_scalar("grid_range", self.grid_range)
        positive_scalar("eta_c", self.eta_c)
        positive_scalar("gamma_d", self.gamma_d, "s")
        if self.dt >= self.Tc / 3.0:
            raise ParameterError(
                f"dt = {self.dt} s must be smaller than h = Tc/3 = {self.Tc / 3:.6g} s; "
                "use a smaller dt or a larger Tc"
            )
        for name in ("nodes", "critic_nodes"):
            value = getattr(self, name)
            if isinstance(value, (float, np.floating)) and float(value).is_integer():
                object.__setattr__(self, name, int(value))  # "--param nodes=7" parses as 7.0
                value = int(value)
            if isinstance(value, bool) or not (isinstance(value, (int, np.integer)) and value >= 1):
                raise ParameterError(f"{name} must be an integer ≥ 1, got {value!r}")
        for name in ("actor", "critic", "antiwindup"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ParameterError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not callable(self.actor_input) and self.actor_input not in INPUT_MAPS:
            raise ParameterError(
                f"actor_input must be one of {INPUT_MAPS} or a callable, got {self.actor_input!r}"
            )


@dataclass(frozen=True)
class JointGains:
    """PTCParams broadcast to (n,) arrays and checked against the robot."""

    k: np.ndarray
    lam: np.ndarray
    mu: np.ndarray
    eps: np.ndarray
    eta_a: np.ndarray
    W_bar: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    reach_slope: np.ndarray
    torque_limit: np.ndarray

    @classmethod
    def from_params(cls, p: PTCParams, n: int, effort: np.ndarray | None = None) -> JointGains:
        """Broadcast and check; ``effort`` (the nominal robot's effort limits) resolves
        ``torque_limit="urdf"``."""
        gains = cls(
            k=per_joint("k", p.k, n),
            lam=per_joint("lam", p.lam, n),
            mu=per_joint("mu", p.mu, n, allow_zero=True),
            eps=per_joint("eps", p.eps, n),
            eta_a=per_joint("eta_a", p.eta_a, n, allow_zero=True),
            W_bar=per_joint("W_bar", p.W_bar, n),
            Q=per_joint("Q", p.Q, n, allow_zero=True),
            R=per_joint("R", p.R, n, allow_zero=True),
            reach_slope=_bound("reach_slope", p.reach_slope, n, "1/s"),
            torque_limit=_torque_limit(p.torque_limit, n, effort),
        )
        bad = chi(gains.lam, gains.mu) <= 1.0
        if np.any(bad):
            warnings.warn(
                f"χ = λ/(1+μ) ≤ 1 on joints {np.flatnonzero(bad).tolist()}: Lemma 1's fixed-time "
                "reaching is not guaranteed; raise lam or lower mu",
                ParameterWarning,
                stacklevel=4,
            )
        return gains


def _bound(name: str, value: Any, n: int, unit: str) -> np.ndarray:
    """A per-joint bound > 0 where inf (no bound) is allowed."""
    arr = np.asarray(value, dtype=float) if not isinstance(value, str) else np.array(math.nan)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,) or not np.all(arr > 0):  # nan fails too
        raise ParameterError(
            f"{name} must be one number > 0 or {n} of them, {unit} (inf: no bound), got {value!r}"
        )
    return arr


def _torque_limit(value: Any, n: int, effort: np.ndarray | None) -> np.ndarray:
    """torque_limit as (n,) N·m (inf: no clipping)."""
    if value is None:
        return np.full(n, math.inf)
    if isinstance(value, str):
        if value != "urdf" or effort is None:
            raise ParameterError(
                f"torque_limit must be None, N·m (one or {n} numbers) or "
                f"'urdf' (the nominal robot's effort limits), got {value!r}"
            )
        return np.asarray(effort, dtype=float).copy()
    return _bound("torque_limit", value, n, "N·m")


class NumpyPtcStepper:
    """The plain-numpy reference step of PTC-RLC; owns the delay buffers of e1 and e2.

    The weights are the controller's ``actor.W`` and ``critic.w``.
    """

    def __init__(self, ctrl: PTCRLC) -> None:
        p, n = ctrl.params, ctrl.n
        self.params, self.gains, self.nominal = p, ctrl.gains, ctrl.nominal
        self.delay_gain, self.actor, self.critic = ctrl.delay_gain, ctrl.actor, ctrl.critic
        self.buf_e1 = DelayBuffer(n, self.delay_gain.h, p.dt)
        self.buf_e2 = DelayBuffer(n, self.delay_gain.h, p.dt)
        # K0 and K0' are only nonzero on (2h, 3h): skip the exp outside it.
        self.window = (2.0 * self.delay_gain.h, 3.0 * self.delay_gain.h)
        self.diagnostics = np.zeros((len(Diag), n))
        self.J_hat = 0.0
        self.capped = bool(np.any(np.isfinite(self.gains.reach_slope)))
        self.limited = bool(np.any(np.isfinite(self.gains.torque_limit)))
        self.sat = np.zeros(n)  # sign of the last clipping per joint (anti-windup)

    def reset(self) -> None:
        """Zero the delay buffers, the weights and the diagnostics."""
        for state in (self.buf_e1, self.buf_e2, self.actor, self.critic):
            state.reset()
        self.diagnostics[:] = 0.0
        self.J_hat = 0.0
        self.sat[:] = 0.0

    def snapshot(self) -> Any:
        """The run state: buffer positions (the slot a step writes is not read again before
        the same step rewrites it), weights, clipping signs, Ĵ and the diagnostics."""
        return (
            self.buf_e1.k,
            self.buf_e2.k,
            self.actor.W.copy(),
            self.critic.w.copy(),
            self.sat.copy(),
            self.J_hat,
            self.diagnostics.copy(),
        )

    def restore(self, saved: Any) -> None:
        """Put back what :meth:`snapshot` copied."""
        self.buf_e1.k, self.buf_e2.k, W, w, sat, self.J_hat, diag = saved
        self.actor.W[...], self.critic.w[...], self.diagnostics[...] = W, w, diag
        self.sat = sat

    def state_finite(self) -> bool:
        """Weights finite."""
        return bool(np.isfinite(self.actor.W).all() and np.isfinite(self.critic.w).all())

    def gain_at(self, t: float) -> tuple[float, float]:
        """(K0(t), K0'(t)); exactly (0, 0) outside (2h, 3h)."""
        if self.window[0] < t < self.window[1]:
            return self.delay_gain.K0_and_dot(t)
        return 0.0, 0.0

    def step(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        """τ = rnea0(q, v, u_eq + u_rob - l̂), then the Critic update (reported only)."""
        p, g, diag = self.params, self.gains, self.diagnostics
        e1 = self.nominal.position_error(q, q_ref)
        e2 = v_ref - v
        e1_d, e2_d = self.buf_e1.delayed(), self.buf_e2.delayed()
        self.buf_e1.push(e1)
        self.buf_e2.push(e2)
        K0, K0_dot = self.gain_at(t)
        s = sliding_surface(e1, e2, e1_d, p.a, K0)
        u_eq = equivalent_control(a_ref, e2, e1_d, e2_d, p.a, K0, K0_dot)
        u_rob = reaching_law(s, g.k, g.lam, g.mu, g.eps)
        if self.capped:
            u_rob = cap_reaching(u_rob, s, g.reach_slope)
        if p.actor:
            psi = self.actor.features(self.actor.inputs(e1, e2, q, v))
            l_hat = self.actor.output(psi)
            frozen = (self.sat * s > 0.0) if p.antiwindup else False
            self.actor.update(np.where(frozen, 0.0, s), psi, p.dt)
        else:
            l_hat = np.zeros(len(e1))
        tau = self.nominal.torque(q, v, u_eq + u_rob - l_hat)
        if self.limited:
            lim = g.torque_limit
            self.sat = np.where(tau > lim, 1.0, np.where(tau < -lim, -1.0, 0.0))
            tau = np.clip(tau, -lim, lim)
        if p.critic:
            self.J_hat, diag[Diag.BELLMAN] = self.critic.update(e1, e2, tau, p.dt)
        diag[Diag.E1], diag[Diag.S], diag[Diag.L_HAT] = e1, s, l_hat
        return tau


class PTCRLC(SteppedController):
    """PTC-RLC controller: the law's gains, delay gain, Actor and Critic, stepped by the
    backend of ``params.backend`` (:data:`STEPPERS`)."""

    name = "ptc-rlc"
    label = "PTC-RLC"
    colour = "#d62728"
    Params = PTCParams
    takes_Tc = True
    has_sliding_surface = True
    uses_reaching_law = True
    steppers: ClassVar[dict[str, Any]] = {"numpy": NumpyPtcStepper, "numba": NumbaPtcStepper}

    def __init__(self, robot: Robot, params: PTCParams) -> None:
        super().__init__(robot, params)
        p, n = params, self.n
        self.gains = JointGains.from_params(p, n, robot.effort_limit)
        self.delay_gain = DelayGain(p.Tc, p.a, p.Mb)
        self.actor = Actor(
            n,
            grid_centres(p.nodes, 2, -p.grid_range, p.grid_range),
            p.width,
            self.gains.eta_a,
            self.gains.W_bar,
            p.actor_input,
        )
        self.critic = Critic(
            n,
            np.linspace(-1.0, 1.0, p.critic_nodes),
            p.critic_width,
            p.eta_c,
            self.gains.W_bar,
            self.gains.Q,
            self.gains.R,
            p.gamma_d,
        )
        self._start()

    def backend_for(self, params: PTCParams) -> str:
        """``params.backend``, except "numpy" for a callable ``actor_input`` (only Python can
        call it)."""
        return "numpy" if callable(params.actor_input) else params.backend


class Baseline(PTCRLC):
    """The paper's Baseline: PTC-RLC with the Actor off (l̂ ≡ 0)."""

    name = "baseline"
    label = "Baseline"
    colour = "#1f77b4"
    defaults: ClassVar[dict[str, Any]] = {"actor": False}


STEPPERS = PTCRLC.steppers
"""PTC-RLC's backends by name."""
