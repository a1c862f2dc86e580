"""The "numba" steppers of the rivals: CT-PID, CT-PD, PT-SMC and Slotine–Li on compiled kernels.

CT-PID, CT-PD and PT-SMC have the shape of the PTC-RLC stepper: a control kernel writes u into the
workspace ``fw``, exactly one ``pin.rnea(nominal.model, nominal.data, q, v, u)``, and for
CT-PID an after-kernel ``(tau, fw)`` (anti-windup and the integral). Slotine–Li's torque is
not an RNEA of the nominal model (it is the dynamics of the estimate θ̂, polarised), so its one
kernel computes τ itself (:mod:`ptc_ndof.controllers.kernels.slotine_li`). Each matches its
numpy stepper (the reference, beside each law) within 1e-12 of the peak torque over a run
(``tests/test_kernels_rivals.py``). numba is imported when a stepper is built.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ptc_ndof.controllers.compiled import GuardedWork, Step, _hot_step, fused_rnea_step


class NumbaCtpidStepper(GuardedWork):
    """CT-PID on :func:`~ptc_ndof.controllers.kernels.ctpid.ctpid_control`, one ``pin.rnea``
    and :func:`~ptc_ndof.controllers.kernels.ctpid.ctpid_integrate`.

    Args:
        ctrl: the :class:`~ptc_ndof.controllers.ctpid.CTPID` (params, gains, nominal model).
    """

    J_hat = 0.0

    def __init__(self, ctrl: Any) -> None:
        from ptc_ndof.controllers.kernels.ctpid import CtpidWorkspace

        n = ctrl.n
        limit = np.full(n, np.inf) if ctrl.torque_limit is None else ctrl.torque_limit
        gains = np.stack([ctrl.kp, ctrl.ki, ctrl.kd, ctrl.integral_limit, limit])
        self.work = CtpidWorkspace(
            gains, float(ctrl.params.dt), e1_given=not ctrl.nominal.euclidean, nq=ctrl.robot.nq
        )
        self.nominal = ctrl.nominal
        self.work.warm_up()
        self._bind()

    def _bind(self) -> None:
        from ptc_ndof.controllers.kernels.ctpid import ctpid_control, ctpid_integrate
        from ptc_ndof.numerics.dispatch import entry_point

        self.diagnostics, self.z = self.work.diagnostics, self.work.z
        after = entry_point(ctpid_integrate, 2)  # τ from pin.rnea and our workspace
        self.step = _hot_step(ctpid_control, after, self.work.fw, self.work.u, self.nominal)

    def checked_step(self) -> Step | None:
        """The fused checked step on the guarded CT-PID kernels."""
        from ptc_ndof.controllers.kernels.ctpid import ctpid_after_checked, ctpid_control_checked

        return fused_rnea_step(ctpid_control_checked, ctpid_after_checked, self.work, self.nominal)

    def reset(self) -> None:
        """Integral, diagnostics and u back to zero."""
        self.work.reset()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "step"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()


class NumbaCtpdStepper(GuardedWork):
    """CT-PD on CT-PID's control kernel with Ki = 0 (the same torque: Ki z adds an exact 0)
    and one ``pin.rnea``; no after-kernel (nothing integrates).

    Args:
        ctrl: the :class:`~ptc_ndof.controllers.ctpd.CTPD` (gains, nominal model).
    """

    J_hat = 0.0

    def __init__(self, ctrl: Any) -> None:
        from ptc_ndof.controllers.kernels.ctpid import CtpidWorkspace

        n, inf = ctrl.n, np.full(ctrl.n, np.inf)
        gains = np.stack([ctrl.kp, np.zeros(n), ctrl.kd, inf, inf])
        self.work = CtpidWorkspace(
            gains, float(ctrl.params.dt), e1_given=not ctrl.nominal.euclidean, nq=ctrl.robot.nq
        )
        self.nominal = ctrl.nominal
        self.work.warm_up()
        self._bind()

    def _bind(self) -> None:
        from ptc_ndof.controllers.kernels.ctpid import ctpid_control

        self.diagnostics = self.work.diagnostics
        self.step = _hot_step(ctpid_control, None, self.work.fw, self.work.u, self.nominal)

    def checked_step(self) -> Step | None:
        """The fused checked step on
        :func:`~ptc_ndof.controllers.kernels.ctpid.ctpd_control_checked`."""
        from ptc_ndof.controllers.kernels.ctpid import ctpd_control_checked

        return fused_rnea_step(ctpd_control_checked, None, self.work, self.nominal)

    def reset(self) -> None:
        """Diagnostics and u back to zero."""
        self.work.reset()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "step"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()


class NumbaPtsmcStepper(GuardedWork):
    """PT-SMC on :func:`~ptc_ndof.controllers.kernels.ptsmc.ptsmc_control` and one
    ``pin.rnea``.

    Args:
        ctrl: the :class:`~ptc_ndof.controllers.ptsmc.PTSMC` (params, gains, nominal model).
    """

    J_hat = 0.0

    def __init__(self, ctrl: Any) -> None:
        from ptc_ndof.controllers.kernels.ptsmc import PtsmcWorkspace

        p = ctrl.params
        self.work = PtsmcWorkspace(
            np.stack([ctrl.lam, ctrl.k]),
            Tc=float(p.Tc),
            p=float(p.p),
            boundary_layer=float(p.boundary_layer),
            dt=float(p.dt),
            e1_given=not ctrl.nominal.euclidean,
            nq=ctrl.robot.nq,
        )
        self.nominal = ctrl.nominal
        self.work.warm_up()
        self._bind()

    def _bind(self) -> None:
        from ptc_ndof.controllers.kernels.ptsmc import ptsmc_control

        self.diagnostics = self.work.diagnostics
        self.step = _hot_step(ptsmc_control, None, self.work.fw, self.work.u, self.nominal)

    def checked_step(self) -> Step | None:
        """The fused checked step on the guarded PT-SMC kernel (no after-kernel)."""
        from ptc_ndof.controllers.kernels.ptsmc import ptsmc_control_checked

        return fused_rnea_step(ptsmc_control_checked, None, self.work, self.nominal)

    def reset(self) -> None:
        """Diagnostics and u back to zero."""
        self.work.reset()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "step"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()


class NumbaSlotineLiStepper(GuardedWork):
    """Slotine–Li on :func:`~ptc_ndof.controllers.kernels.slotine_li.sl_control`: Y θ̂ + K_D s
    and the update of θ̂ in one O(n) kernel, no Pinocchio call (:meth:`handles` says for which
    arms). The consistency projection, an eigen-decomposition per body, runs after the kernel
    in numpy (:meth:`ptc_ndof.controllers.slotine_li.SlotineLi.project`).

    Args:
        ctrl: the :class:`~ptc_ndof.controllers.slotine_li.SlotineLi` (gains, θ̂(0), Γ, model).
    """

    J_hat = 0.0

    def __init__(self, ctrl: Any) -> None:
        from ptc_ndof.controllers.kernels.slotine_li import SlWorkspace, joint_table

        p, model = ctrl.params, ctrl.nominal.model
        joints = joint_table(model)
        if joints is None:
            raise ValueError("the compiled Slotine-Li step needs one-DOF joints (see handles)")
        self.work = SlWorkspace(
            joints,
            model.gravity,
            ctrl.lam,
            ctrl.K_D,
            ctrl.theta0,
            ctrl.Gamma,
            friction=bool(p.friction),
            friction_eps=float(p.friction_eps),
            dt=float(p.dt),
            radius=ctrl._radius if p.projection == "norm" else None,
            e1_given=not ctrl.nominal.euclidean,
            nq=ctrl.robot.nq,
        )
        consistent = p.projection == "consistent" and ctrl.adaptive
        self.project = ctrl.project if consistent else None
        self.nominal = ctrl.nominal
        self.work.warm_up(np.asarray(ctrl.robot.q_home, dtype=float))
        self._bind()

    @staticmethod
    def handles(robot: Any) -> bool:
        """The kernel knows every joint of ``robot`` (one-DOF revolute, prismatic or
        continuous, any axis but an unaligned continuous one)."""
        from ptc_ndof.controllers.kernels.slotine_li import joint_table

        return joint_table(robot.model) is not None

    def _bind(self) -> None:
        from ptc_ndof.controllers.kernels.slotine_li import sl_control

        self.diagnostics, self.theta_hat = self.work.diagnostics, self.work.theta
        self.step = _direct_hot_step(sl_control, self.work, self.nominal, self.project)

    def checked_step(self) -> Step | None:
        """The fused checked step: guard, law and result check in one kernel call (None for
        continuous joints and for the consistency projection: the generic checked step)."""
        from ptc_ndof.controllers.guarded import direct_step
        from ptc_ndof.controllers.kernels.guard import one_signature
        from ptc_ndof.controllers.kernels.slotine_li import sl_control_checked

        if not self.nominal.euclidean or self.project is not None:
            return None
        return direct_step(one_signature(sl_control_checked, 7), self.work.fw, self.work.guard)

    def reset(self) -> None:
        """θ̂ back to θ̂(0), diagnostics cleared."""
        self.work.reset()

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k != "step"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind()


def _direct_hot_step(control: Any, work: Any, nominal: Any, project: Any) -> Step:
    """The unchecked step of a kernel that computes τ itself: ``control(..., fw, tau)``, then
    ``project(θ̂)`` if given; e1 by ``pin.difference`` for continuous joints (passed in
    q_ref's place, the workspace's E1_GIVEN)."""
    import pinocchio as pin

    fw, n, theta = work.fw, work.n, work.theta
    model, difference, empty = nominal.model, pin.difference, np.empty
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
        tau = empty(n)
        control(t, q, v, q_ref, v_ref, a_ref, fw, tau)
        if project is not None:
            project(theta)
        return tau

    return step
