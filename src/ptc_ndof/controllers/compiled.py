"""The "numba" steppers: PTC-RLC and NTSMC on the compiled kernels of :mod:`ptc_ndof.kernels`.

Each stepper owns one workspace (:class:`~ptc_ndof.controllers.kernels.ptc.PTCWorkspace`,
:class:`~ptc_ndof.controllers.kernels.ntsmc.NTSMCWorkspace`) holding the whole run state; the
controller's ``diagnostics`` (and, for PTC-RLC, ``actor.W``, ``critic.w``) are views of it.
A step is the law's kernel, exactly one ``pin.rnea`` call, and for PTC-RLC with its Critic
or its own torque limit one more kernel (which needs τ). The results match the numpy
steppers (the reference, beside each law) within 1e-12 of the peak torque
(``tests/test_kernels.py``).

The hot path is a closure (:func:`_hot_step`) built from the workspace: no attribute look-up
per step. Closures do not pickle, so each stepper drops it in ``__getstate__`` and rebuilds it
in ``__setstate__``. numba is imported when a stepper is built, not with this module.

Each stepper also gives the controller its checked step (``checked_step``): the same kernels
behind the step guard, fused (:mod:`ptc_ndof.controllers.guarded`), and the snapshot hooks of
the generic checked step (:class:`GuardedWork`) on the guard's backup of the workspace.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import ParameterError
from ptc_ndof.laws.surface import DelayBuffer

Step = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


class GuardedWork:
    """The snapshot hooks of a compiled stepper whose workspace ``work`` has a step guard
    (``work.fw``, ``work.guard``): the guard's own backup of the law's words, in Python."""

    work: Any

    def snapshot(self) -> Any:
        """Copies of the law's mutable words."""
        from ptc_ndof.controllers.kernels.guard import save_words

        return save_words(self.work.fw, self.work.guard)

    def restore(self, saved: Any) -> None:
        """Put the copied words back."""
        from ptc_ndof.controllers.kernels.guard import load_words

        load_words(self.work.fw, self.work.guard, saved)

    def state_finite(self) -> bool:
        """The law's state and diagnostics are finite."""
        from ptc_ndof.controllers.kernels.guard import words_finite

        return words_finite(self.work.fw, self.work.guard)


def fused_rnea_step(
    control: Callable[..., int], after: Callable[..., int] | None, work: Any, nominal: Any
) -> Step | None:
    """The fused checked step of ``control`` → ``pin.rnea`` → ``after`` (after-kernel called
    through its entry point: τ comes from ``pin.rnea``, fw is ours; None: no after-kernel);
    None for continuous joints (pin.difference comes first there: the generic checked step)."""
    from ptc_ndof.controllers.guarded import rnea_step
    from ptc_ndof.controllers.kernels.guard import one_signature
    from ptc_ndof.numerics.dispatch import entry_point

    if not nominal.euclidean:
        return None
    finish = entry_point(after, 2) if after is not None else None
    return rnea_step(one_signature(control, 6), finish, work.fw, work.u, work.guard, nominal)


class NumbaPtcStepper(GuardedWork):
    """PTC-RLC (and Baseline, ``actor=False``) on
    :func:`~ptc_ndof.controllers.kernels.ptc.ptc_control`, one ``pin.rnea`` and
    :func:`~ptc_ndof.controllers.kernels.ptc.ptc_critic`.

    Args:
        ctrl: the :class:`~ptc_ndof.controllers.ptc_rlc.PTCRLC` whose params, gains, delay
            gain, Actor, Critic and nominal model the workspace is built from.
    """

    def __init__(self, ctrl: Any) -> None:
        from ptc_ndof.controllers.kernels.layout import ActorInput, PtcScalar
        from ptc_ndof.controllers.kernels.ptc import PTCWorkspace

        p, g, critic, delay = ctrl.params, ctrl.gains, ctrl.critic, ctrl.delay_gain
        ring = DelayBuffer(0, delay.h, p.dt)  # the reference's ring geometry h / dt = L + f
        scalars = {
            PtcScalar.A: p.a,
            PtcScalar.DT: p.dt,
            PtcScalar.H: delay.h,
            PtcScalar.WIN_LO: 2.0 * delay.h,
            PtcScalar.WIN_HI: 3.0 * delay.h,
            PtcScalar.MB: p.Mb,
            PtcScalar.LOG_W: delay.log_W,
            PtcScalar.FRAC: ring.frac,
            # the reference's exact denominators: 2 ω² (rbf.gaussian_features), σ² and 2 σ²
            PtcScalar.ACTOR_DEN: 2.0 * float(np.square(p.width)),
            PtcScalar.CRITIC_W2: critic.width**2,
            PtcScalar.CRITIC_DEN: 2.0 * critic.width**2,
            PtcScalar.ETA_C: critic.eta,
            PtcScalar.GAMMA_D: critic.gamma_d,
        }
        self.work = PTCWorkspace(
            np.stack(
                [g.k, g.lam, g.mu, g.eps, g.eta_a, g.W_bar, g.Q, g.R, g.reach_slope, g.torque_limit]
            ),
            _grid_axis(ctrl.actor.centres, p.nodes),
            critic.centres,
            ring.lag,
            scalars,
            actor=bool(p.actor),
            critic=bool(p.critic),
            input_map=ActorInput.STATE if p.actor_input == "state" else ActorInput.ERRORS,
            e1_given=not ctrl.nominal.euclidean,
            antiwindup=bool(p.antiwindup),
            nq=ctrl.robot.nq,
        )
        self.actor, self.critic, self.nominal = ctrl.actor, critic, ctrl.nominal
        self.with_critic = bool(p.critic)
        self.work.warm_up()
        self._bind()

    def _bind(self) -> None:
        """Point the weights and diagnostics at the workspace; build the hot step."""
        from ptc_ndof.controllers.kernels.ptc import (
            ptc_control,
            ptc_critic,
            ptc_saturate,
            ptc_saturate_critic,
        )
        from ptc_ndof.numerics.dispatch import entry_point

        self.actor.W, self.critic.w = self.work.W, self.work.w
        self.diagnostics = self.work.diagnostics
        # the after-kernel's arguments are always a pin.rnea result and our workspace
        after_kernel = {
            (False, True): ptc_critic,
            (True, False): ptc_saturate,
            (True, True): ptc_saturate_critic,
        }.get((self.work.limited, self.with_critic))
        after = entry_point(after_kernel, 2) if after_kernel is not None else None
        self.step = _hot_step(ptc_control, after, self.work.fw, self.work.u, self.nominal)

    @property
    def J_hat(self) -> float:
        """Critic estimate Ĵ of the last step (in the workspace)."""
        return self.work.J_hat

    def checked_step(self) -> Step | None:
        """The fused checked step on the guarded kernels of
        :mod:`~ptc_ndof.controllers.kernels.ptc_guarded`."""
        from ptc_ndof.controllers.kernels.ptc_guarded import (
            ptc_after_checked,
            ptc_control_checked,
        )

        return fused_rnea_step(ptc_control_checked, ptc_after_checked, self.work, self.nominal)

    def reset(self) -> None:
        """Zero the workspace's history, weights and diagnostics."""
        self.work.reset()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "step"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)  # the workspace rebuilt its views; re-point ours at them
        self._bind()


class NumbaNtsmcStepper(GuardedWork):
    """NTSMC on :func:`~ptc_ndof.controllers.kernels.ntsmc.ntsmc_control` and one ``pin.rnea``.

    Args:
        ctrl: the :class:`~ptc_ndof.controllers.ntsmc.NTSMC` (params, per-joint gains,
            nominal model).
    """

    J_hat = 0.0

    def __init__(self, ctrl: Any) -> None:
        from ptc_ndof.controllers.kernels.ntsmc import NTSMCWorkspace

        p = ctrl.params
        gains = np.stack(
            [ctrl.alpha, ctrl.beta, ctrl.k1, ctrl.k2, ctrl.alpha / (ctrl.beta * p.gamma)]
        )
        self.work = NTSMCWorkspace(
            gains,
            float(p.gamma),
            float(p.boundary_layer),
            e1_given=not ctrl.nominal.euclidean,
            dt=float(p.dt),
            nq=ctrl.robot.nq,
        )
        self.nominal = ctrl.nominal
        self.work.warm_up()
        self._bind()

    def _bind(self) -> None:
        from ptc_ndof.controllers.kernels.ntsmc import ntsmc_control

        self.diagnostics = self.work.diagnostics
        self.step = _hot_step(ntsmc_control, None, self.work.fw, self.work.u, self.nominal)

    def checked_step(self) -> Step | None:
        """The fused checked step on the guarded NTSMC kernels."""
        from ptc_ndof.controllers.kernels.ntsmc import ntsmc_control_checked

        return fused_rnea_step(ntsmc_control_checked, None, self.work, self.nominal)

    def reset(self) -> None:
        """Zero the diagnostics and the last u."""
        self.work.reset()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "step"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()


def _hot_step(
    control: Callable[..., None],
    after: Callable[..., None] | None,
    fw: np.ndarray,
    u: np.ndarray,
    nominal: Any,
) -> Step:
    """The hot path as a closure: ``control`` (fills u in fw), exactly one ``pin.rnea``, then
    ``after(tau, fw)`` if given.

    e1 is computed in the kernel (q_ref - q), or by ``pin.difference`` for continuous joints
    and then passed in q_ref's place (the workspace's E1_GIVEN flag).
    """
    model, data, rnea, difference = nominal.model, nominal.data, pin.rnea, pin.difference
    euclidean = nominal.euclidean

    def step(
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> np.ndarray:
        if not euclidean:
            q_ref = difference(model, q, q_ref)
        control(t, q, v, q_ref, v_ref, a_ref, fw)
        tau = rnea(model, data, q, v, u)
        if after is not None:
            after(tau, fw)
        return tau

    return step


def _grid_axis(centres: np.ndarray, nodes: int) -> np.ndarray:
    """The axis g of a grid_centres grid ((g_j, g_k) at row j·nodes + k): the kernel factorises
    the 2-D Gaussian along it."""
    axis = centres[:nodes, 1].copy()
    grid = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1).reshape(-1, 2)
    if not np.array_equal(grid, centres):
        raise ParameterError(
            "the numba backend needs Actor centres on a square grid "
            "(rbf.grid_centres); use backend='numpy' for other centres"
        )
    return axis
