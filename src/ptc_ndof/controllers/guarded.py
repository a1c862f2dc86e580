"""The checked ``Controller.step``: the contract's checks, one step at a time, the state kept.

Every call of :meth:`Controller.step <ptc_ndof.controllers.base.Controller.step>` checks its
inputs (:mod:`ptc_ndof.controllers.contract`), runs the law and accepts the step only if the
torque and the law's state came out finite; a refused call leaves the state (and the expected
next t) exactly as it was. Two ways to get there:

- **fused** (a compiled law on an arm without continuous joints): the checks are compiled into
  the law's own kernel (:mod:`ptc_ndof.controllers.kernels.guard`), which also backs up the
  law's mutable words before it changes them; the after-kernel checks the result. A step costs
  the law plus a few comparisons and one copy of its state. Anything the compiled check does
  not take (a t that is not a float, integer or strided arrays, a refusal) goes to the slow
  path, which converts what the contract converts and raises the contract's messages;
- **generic** (the numpy references, continuous joints, a user's subclass): the same checks in
  Python, with the state saved by the controller's ``snapshot()`` and put back by
  ``restore()``.

Thread safety: calls of ``step`` on one controller from several threads are serialised, by
the controller's lock (generic) or by the guard's claim on the workspace (fused: a call that
finds another in progress waits for it). So each t is accepted once: a second call with the
same t, from any thread, is refused as a repeated t, and an accepted call returns the torque a
single thread would get. ``step_unchecked`` (what the simulation loop calls) neither waits
nor checks: one thread at a time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from ptc_ndof.controllers.contract import check_inputs, check_time, result_error, result_finite
from ptc_ndof.controllers.kernels.layout import Guard, Status
from ptc_ndof.errors import ControllerInputError

Step = Callable[..., np.ndarray]
Slow = Callable[..., np.ndarray]

BUSY_WAIT = 10.0
"""s, how long a checked step waits for another thread's step on the same controller."""

_F64_SCALAR = np.float64
_UNSET = -1


def rnea_step(
    control: Callable[..., int],
    after: Callable[[np.ndarray, np.ndarray], int] | None,
    fw: np.ndarray,
    u: np.ndarray,
    tail: int,
    nominal: Any,
) -> Step:
    """The fused checked step of a law shaped ``control`` → one ``pin.rnea`` → ``after``.

    Args:
        control: the guarded control kernel, (t, q, v, q_ref, v_ref, a_ref, fw) → Status;
            numba raises TypeError for arguments of another type, before any work.
        after: the guarded after-kernel's entry point, (τ, fw) → Status (τ from ``pin.rnea``);
            it releases the claim. None: the control kernel checked everything (u too) and
            the claim is released here once ``pin.rnea`` has read u.
        fw: the workspace; u its desired acceleration, handed to ``pin.rnea``.
        tail: the guard's offset in fw.
        nominal: the controller's NominalModel.
    """
    model, data, rnea = nominal.model, nominal.data, pin.rnea
    slow = slow_path(fw, tail)
    real, f64 = float, _F64_SCALAR  # closure cells: faster than global look-ups
    busy = tail + Guard.BUSY

    def step(
        t: Any, q: Any, v: Any, q_ref: Any, v_ref: Any, a_ref: Any, again: bool = True
    ) -> np.ndarray:
        if type(t) is not real and type(t) is not f64:
            return slow(step, t, q, v, q_ref, v_ref, a_ref, Status.TYPE, again)
        status = -1  # _UNSET
        try:
            try:
                status = control(t, q, v, q_ref, v_ref, a_ref, fw)
            except TypeError:  # not float64 C-contiguous writable 1-D arrays: nothing ran
                status = Status.TYPE
            if not status:
                tau = rnea(model, data, q, v, u)
                if after is None:
                    fw[busy] = 0.0
                    return tau
                status = after(tau, fw)
                if not status:
                    return tau
        except BaseException:
            release(fw, tail, status, t)
            raise
        return slow(step, t, q, v, q_ref, v_ref, a_ref, status, again)

    return step


def direct_step(control: Callable[..., int], fw: np.ndarray, tail: int) -> Step:
    """The fused checked step of a law whose kernel computes τ itself (no ``pin.rnea``):
    ``control(t, q, v, q_ref, v_ref, a_ref, fw, tau)`` → Status, τ written into ``tau``, the
    claim released by the kernel."""
    empty, slow = np.empty, slow_path(fw, tail)
    n = int(fw[tail + Guard.NV])
    real, f64 = float, _F64_SCALAR

    def step(
        t: Any, q: Any, v: Any, q_ref: Any, v_ref: Any, a_ref: Any, again: bool = True
    ) -> np.ndarray:
        if type(t) is not real and type(t) is not f64:
            return slow(step, t, q, v, q_ref, v_ref, a_ref, Status.TYPE, again)
        tau = empty(n)
        status = -1  # _UNSET
        try:
            try:
                status = control(t, q, v, q_ref, v_ref, a_ref, fw, tau)
            except TypeError:
                status = Status.TYPE
            if not status:
                return tau
        except BaseException:
            release(fw, tail, status, t)
            raise
        return slow(step, t, q, v, q_ref, v_ref, a_ref, status, again)

    return step


def release(fw: np.ndarray, tail: int, status: int, t: Any) -> None:
    """After an exception inside a fused step: roll the state back if this call holds the
    claim (its kernel accepted it, or an exception came between the kernel's return and the
    assignment of its status: then the claim is the one for this t)."""
    from ptc_ndof.controllers.kernels.guard import rollback

    if status == Status.OK or (status == _UNSET and fw[tail + Guard.T_NEXT] == t):
        rollback(fw, tail)


def slow_path(fw: np.ndarray, tail: int) -> Slow:
    """What a fused step does with a call its kernel refused: wait while another thread's
    step holds the workspace; otherwise the contract's checks in Python (they raise the
    contract's messages, or convert integer, float32, strided or read-only arrays and a
    non-float t), then the fused step ``fast`` once more on the converted arguments
    (``again=False``: a second refusal of the same kind is not retried).
    """
    from ptc_ndof.controllers.kernels.guard import last_time, rollback

    nq, nv = int(fw[tail + Guard.NQ]), int(fw[tail + Guard.NV])
    sizes, dt = (nq, nv, nq, nv, nv), float(fw[tail + Guard.DT])

    def slow(
        fast: Step,
        t: Any,
        q: Any,
        v: Any,
        q_ref: Any,
        v_ref: Any,
        a_ref: Any,
        status: int,
        again: bool,
    ) -> np.ndarray:
        arrays = (q, v, q_ref, v_ref, a_ref)
        if status == Status.BUSY:  # another thread's step: wait for it, then try again
            wait_idle(fw, tail)
            return fast(t, *arrays, again=again)
        if status == Status.RESULT:  # the law ran and overflowed: this call holds the claim
            rollback(fw, tail)
            raise result_error(arrays)
        t = check_time(t, last_time(fw, tail), dt)
        converted = tuple(exact(x) for x in check_inputs(sizes, arrays))
        if not again:
            raise ControllerInputError(
                f"the compiled check refused inputs the contract accepts ({Status(status).name})"
            )
        return fast(t, *converted, again=False)

    return slow


def wait_idle(fw: np.ndarray, tail: int) -> None:
    """Yield the GIL until no step holds the workspace (at most :data:`BUSY_WAIT`)."""
    deadline = time.monotonic() + BUSY_WAIT
    while fw[tail + Guard.BUSY] != 0.0:
        if time.monotonic() > deadline:
            raise ControllerInputError(
                f"another thread's step on this controller has not finished after {BUSY_WAIT} s "
                "(a step takes microseconds: is that thread stopped? reset() frees the controller)"
            )
        time.sleep(0)


def exact(x: np.ndarray) -> np.ndarray:
    """``x`` itself, or a copy numba's float64[::1] takes (writable and aligned)."""
    return x if x.flags.writeable and x.flags.aligned else x.copy()


def generic_step(ctrl: Any, t: Any, arrays: tuple[Any, ...]) -> np.ndarray:
    """The checked step in Python (see the module docstring), under the caller's lock."""
    t = check_time(t, ctrl._t_last, ctrl.params.dt)
    checked = check_inputs(ctrl._sizes, arrays)
    saved = ctrl.snapshot()
    try:
        tau = ctrl.step_unchecked(t, *checked)
    except BaseException:
        ctrl.restore(saved)
        raise
    if not (result_finite(tau, ctrl.diagnostics, ctrl.J_hat) and ctrl.state_finite()):
        ctrl.restore(saved)
        raise result_error(checked)
    ctrl._t_last = t
    return tau
