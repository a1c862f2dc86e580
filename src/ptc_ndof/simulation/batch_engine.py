"""The lockstep loop of :func:`ptc_ndof.simulation.batch.run_batch`: B variants of one world,
one time step of all of them at a time.

Each side of the loop takes its batched path when every variant allows it, else a per-variant
loop with the very same numbers:

- the laws: compiled PTC-RLC / Baseline / NTSMC (the "numba" steppers) run as
  :func:`~ptc_ndof.simulation.batch_kernels.laws_pre` → one ``pin.rneaInParallel`` over the
  batch → :func:`~ptc_ndof.simulation.batch_kernels.laws_post`; any other controller calls its
  own ``step_unchecked`` per variant;
- the plant: Pinocchio's compiled Euler step (ideal sensors, no delay, no user disturbance,
  one true model for the batch) runs as plant_forces → one ``pin.abaInParallel`` → Euler; any
  other plant (MuJoCo, sensors, delay, RK4, a user disturbance) calls its own ``step``.

Every step is checked (the guard of :class:`~ptc_ndof.simulation.loop.DivergenceGuard`, in the
single loop's causal order) and every logged row feeds the metrics accumulators
(:func:`~ptc_ndof.simulation.batch_kernels.observe`); a variant that diverges stops there, the
others go on. Logs of every variant are kept only when asked (``keep_logs``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ptc_ndof.controllers.base import DIAGNOSTICS, Controller
from ptc_ndof.controllers.compiled import NumbaNtsmcStepper, NumbaPtcStepper
from ptc_ndof.controllers.kernels.layout import PtcScalar
from ptc_ndof.plant import Plant
from ptc_ndof.simulation import batch_kernels as bk
from ptc_ndof.simulation.loop import (
    _CHUNK,
    DivergenceGuard,
    _check_reference,
    _law,
    _sample_reference,
)
from ptc_ndof.simulation.metrics import CHATTER_CUTOFF, SETTLE_BAND, SS_START

if TYPE_CHECKING:
    from ptc_ndof.simulation.world import World

__all__ = ["Lane", "Lockstep", "LockstepOutcome", "compiled_law", "path_of"]

WHAT = ("q", "v", "e1", "l_hat", "tau", "state after the plant step")


@dataclass
class Lane:
    """One variant of the batch: its own controller, plant, initial state and windows."""

    controller: Controller
    plant: Plant
    q0: np.ndarray
    v0: np.ndarray
    Tc: float
    window_start: float


@dataclass
class LockstepOutcome:
    """What the loop leaves: accumulators (see batch_kernels), per-variant logs if kept."""

    acc: np.ndarray
    accj: np.ndarray
    dft_re: np.ndarray
    dft_im: np.ndarray
    times: np.ndarray  # (R,) the logged rows' t
    window_row: int
    window_rows: int
    ss_start: float
    bins: int
    steps_done: int
    interrupted: bool
    wall_time: float
    control_time: float
    paths: tuple[str, str]
    e_at_rows: np.ndarray  # (B,) the logged row nearest each variant's Tc (-1: after the end)
    logs: dict[str, np.ndarray] = field(default_factory=dict)


def _offset(view: np.ndarray, base: np.ndarray) -> int:
    """Index of ``view``'s first element in the 1-D array ``base`` it is a view of."""
    return (view.__array_interface__["data"][0] - base.__array_interface__["data"][0]) // 8


def compiled_law(controller: Controller) -> tuple[np.ndarray, list[int]] | None:
    """(fw, [law, after, u offset, diag offset, Ĵ slot]) of a compiled stepper, else None."""
    stepper = getattr(controller, "stepper", None)
    if "step" in vars(controller):  # a hook on the instance must see every call
        return None
    if isinstance(stepper, NumbaPtcStepper):
        work = stepper.work
        after = {
            (False, False): bk.After.NONE,
            (False, True): bk.After.CRITIC,
            (True, False): bk.After.SATURATE,
            (True, True): bk.After.SATURATE_CRITIC,
        }[(work.limited, stepper.with_critic)]
        law = [bk.Law.PTC, after, _offset(work.u, work.fw), _offset(work.diagnostics, work.fw)]
        return work.fw, [*law, int(PtcScalar.J)]
    if isinstance(stepper, NumbaNtsmcStepper):
        nt = stepper.work
        law = [bk.Law.NTSMC, bk.After.NONE, _offset(nt.u, nt.fw)]
        return nt.fw, [*law, _offset(nt.diagnostics, nt.fw), -1]
    return None


class Lockstep:
    """Build the batch's arrays for ``lanes`` on ``world`` and run them (:meth:`run`).

    Args:
        world: The shared world (robot, nominal model, reference, dt, duration).
        lanes: One per variant.
        guard: Divergence bounds (every step of every variant is checked).
        log_every: Logged rows are steps 0, k, 2k... (metrics use the logged rows).
        threads: Threads of Pinocchio's batched calls.
        keep_logs: Keep every variant's logged rows (B × rows × n each).
    """

    def __init__(
        self,
        world: World,
        lanes: list[Lane],
        guard: DivergenceGuard,
        log_every: int,
        threads: int,
        keep_logs: bool,
    ) -> None:
        self.world, self.lanes, self.guard = world, lanes, guard
        self.log_every, self.threads, self.keep_logs = log_every, threads, keep_logs
        self.B, self.n, self.nq = len(lanes), world.robot.nv, world.robot.nq
        self.dt = world.dt
        self.steps = max(round(world.duration / self.dt), 1)
        for lane in lanes:
            lane.controller.reset()
            lane.plant.reset(lane.q0, lane.v0)
        self._laws()
        self._plants()
        self._metrics_arrays()

    # -- set-up ---------------------------------------------------------------------------
    def _laws(self) -> None:
        compiled = [compiled_law(lane.controller) for lane in self.lanes]
        self.compiled_laws = all(path_of(lane, self.lanes[0])[0] for lane in self.lanes)
        B, n = self.B, self.n
        self.imeta = np.zeros((B, len(bk.Meta)), dtype=np.int64)
        self.imeta[:, bk.Meta.ACTIVE] = 1
        self.imeta[:, bk.Meta.J_SLOT] = -1
        self.u, self.tau = np.zeros((B, n)), np.zeros((B, n))
        self.diag = np.zeros((B, len(DIAGNOSTICS), n))
        self.j_hat = np.zeros(B)
        # the step each variant's law runs on the per-variant path (the single loop's rule)
        self.steppers = [_law(lane.controller) for lane in self.lanes]
        if self.compiled_laws:
            width = max(c[0].shape[0] for c in compiled if c is not None)
            self.fw = np.zeros((B, width))
            for b, c in enumerate(compiled):
                assert c is not None
                fw, cols = c
                self.fw[b, : fw.shape[0]] = fw
                for col, value in zip(
                    (bk.Meta.LAW, bk.Meta.AFTER, bk.Meta.U_OFF, bk.Meta.DIAG_OFF, bk.Meta.J_SLOT),
                    cols,
                    strict=True,
                ):
                    self.imeta[b, col] = value
            self.nominal_pool = pin.ModelPool(self.world.nominal.model, B) if B > 1 else None
            self.nominal_data = self.world.nominal.model.createData()
        else:
            self.fw = np.zeros((B, 1))

    def _plants(self) -> None:
        plants = [lane.plant for lane in self.lanes]
        model = plants[0].model
        self.compiled_plant = all(path_of(lane, self.lanes[0])[1] for lane in self.lanes)
        B, n = self.B, self.n
        self.q = np.stack([np.asarray(p.q, dtype=float) for p in plants])
        self.v = np.stack([np.asarray(p.v, dtype=float) for p in plants])
        measured = [p.measured() for p in plants]
        self.q_meas = np.stack([np.asarray(m[0], dtype=float) for m in measured])
        self.v_meas = np.stack([np.asarray(m[1], dtype=float) for m in measured])
        self.a, self.force, self.applied = np.zeros((B, n)), np.zeros((B, n)), np.zeros((B, n))
        if self.compiled_plant:
            self.pw = np.stack([p._fast[2] for p in plants])  # type: ignore[index]
            self.true_pool = pin.ModelPool(model, B) if B > 1 else None
            self.true_data = model.createData()
            self.q_meas, self.v_meas = self.q, self.v  # ideal sensors: one state
        else:
            self.pw = np.zeros((B, 1))

    def _metrics_arrays(self) -> None:
        B, n, dt, every = self.B, self.n, self.dt, self.log_every
        rows = -(-self.steps // every)
        self.times = np.arange(0, self.steps, every) * dt
        t_last = float(self.times[-1])
        ss_start = SS_START if t_last >= SS_START else 0.5 * t_last
        self.ss_start = float(ss_start)
        self.window_row = int(np.searchsorted(self.times, ss_start, side="left"))
        size = rows - self.window_row
        sample_dt = dt * every
        freq = np.fft.rfftfreq(size, d=sample_dt) if size > 0 else np.zeros(1)
        self.bins = int(np.count_nonzero(freq[1:] <= CHATTER_CUTOFF))
        m = np.arange(max(size, 1))
        angle = 2.0 * np.pi * m / max(size, 1)
        self.twiddle = np.ascontiguousarray(np.stack([np.cos(angle), -np.sin(angle)]))
        self.window_rows = size
        self.fmeta = np.zeros((B, len(bk.Bound)))
        self.acc = np.zeros((B, len(bk.Acc)))
        self.acc[:, bk.Acc.LAST_OUTSIDE] = -1.0
        self.acc[:, bk.Acc.BAD_ROW] = -1.0
        self.accj = np.zeros((B, len(bk.Joint), n))
        lo, hi = self.world.robot.position_limits
        for b, lane in enumerate(self.lanes):
            self.fmeta[b] = (
                self.guard.max_velocity,
                self.guard.max_error,
                ss_start,
                lane.window_start,
                lane.Tc,
                lane.Tc,
                SETTLE_BAND,
            )
            self.accj[b, bk.Joint.LIMIT] = lane.plant.effort
            if self.world.robot.is_euclidean:  # (limit_violations counts Euclidean arms only)
                self.accj[b, bk.Joint.LOWER], self.accj[b, bk.Joint.UPPER] = lo, hi
            near = int(np.argmin(np.abs(self.times - lane.Tc)))
            late = lane.Tc > t_last + 0.5 * sample_dt
            self.imeta[b, bk.Meta.E_AT_ROW] = -1 if late else near
        self.dft_re = np.zeros((B, n, self.bins))
        self.dft_im = np.zeros((B, n, self.bins))
        if self.keep_logs:
            self.logs = {
                "q": np.zeros((B, rows, self.nq)),
                "v": np.zeros((B, rows, n)),
                "tau": np.zeros((B, rows, n)),
                "tau_applied": np.zeros((B, rows, n)),
                "q_ref": np.zeros((rows, n)),
                "v_ref": np.zeros((rows, n)),
                "diag": np.zeros((B, rows, len(DIAGNOSTICS), n)),
                "J_hat": np.zeros((B, rows)),
                "step_time": np.zeros((B, rows)),
            }

    # -- the loop -------------------------------------------------------------------------
    def run(self) -> LockstepOutcome:
        """Step every variant to the end (or until it stops); Ctrl-C ends the batch early."""
        start = time.perf_counter()
        control_time, k, interrupted = 0.0, 0, False
        perf = time.perf_counter
        reference, dt, n = self.world.reference, self.dt, self.n
        euclidean = self.world.robot.is_euclidean
        try:
            for c0 in range(0, self.steps, _CHUNK):
                c1 = min(c0 + _CHUNK, self.steps)
                t_chunk = np.arange(c0, c1) * dt
                q_ref, v_ref, a_ref = _sample_reference(reference, t_chunk)
                _check_reference(q_ref, v_ref, a_ref, c1 - c0, n, c0)
                q_cfg = q_ref if euclidean else self.world.robot.angles_to_q(q_ref)
                if self.compiled_laws and self.compiled_plant and not self.keep_logs:
                    k, spent, stopped = self._fused_chunk(c0, t_chunk, q_cfg, v_ref, a_ref)
                    control_time += spent
                    if stopped:
                        break
                    continue
                for r, tk in enumerate(t_chunk.tolist()):
                    k = c0 + r
                    logged = k % self.log_every == 0
                    tic = perf()
                    self._control(k, tk, q_cfg[r], v_ref[r], a_ref[r])
                    control_time += perf() - tic
                    self._observe_and_force(k, tk, logged)
                    elapsed = perf() - tic
                    if logged and self.keep_logs:
                        self._log(k // self.log_every, q_ref[r], v_ref[r], elapsed)
                    self._advance(k, tk)
                    if logged and self.keep_logs:  # the torque the joints got this step
                        self.logs["tau_applied"][:, k // self.log_every] = self.applied
                    if not self.imeta[:, bk.Meta.ACTIVE].any():
                        break
                else:
                    continue
                break
            if self.compiled_plant and self.compiled_laws:  # the last step's deferred update
                bk.euler_all(self.q, self.v, self.a, dt, self.imeta)
                bk.check_state(k, self.q, self.v, self.imeta, self.acc)
        except KeyboardInterrupt:
            interrupted = True
        return LockstepOutcome(
            acc=self.acc,
            accj=self.accj,
            dft_re=self.dft_re,
            dft_im=self.dft_im,
            times=self.times,
            window_row=self.window_row,
            window_rows=self.window_rows,
            ss_start=self.ss_start,
            bins=self.bins,
            steps_done=k + 1,
            interrupted=interrupted,
            wall_time=perf() - start,
            control_time=control_time,
            paths=(
                "compiled" if self.compiled_laws else "per-variant",
                "compiled" if self.compiled_plant else "per-variant",
            ),
            e_at_rows=self.imeta[:, bk.Meta.E_AT_ROW].copy(),
            logs=self.logs if self.keep_logs else {},
        )

    def _fused_chunk(
        self,
        c0: int,
        t_chunk: np.ndarray,
        q_ref: np.ndarray,
        v_ref: np.ndarray,
        a_ref: np.ndarray,
    ) -> tuple[int, float, bool]:
        """The steps of one reference chunk on the all-compiled path, with the calls of
        :meth:`_control`, :meth:`_observe_and_force` and :meth:`_advance` inlined (the
        Python loop is most of a step's cost at small B). Returns (last step, control time,
        every variant stopped)."""
        pre, mid, perf = bk.lockstep_pre, bk.lockstep_mid, time.perf_counter
        q, v, a, u, tau, force = self.q, self.v, self.a, self.u, self.tau, self.force
        qT, vT, aT, uT, tauT, forceT = q.T, v.T, a.T, u.T, tau.T, force.T
        fw, diag, imeta, fmeta, acc, accj = (
            self.fw, self.diag, self.imeta, self.fmeta, self.acc, self.accj
        )  # fmt: skip
        re, im, tw, wrow, pw, applied = (
            self.dft_re, self.dft_im, self.twiddle, self.window_row, self.pw, self.applied
        )  # fmt: skip
        dt, every, threads = self.dt, self.log_every, self.threads
        single = self.nominal_pool is None
        nominal, nominal_data = self.world.nominal.model, self.nominal_data
        true, true_data = self.lanes[0].plant.model, self.true_data
        pools = (self.nominal_pool, self.true_pool)
        rnea_all, aba_all, rnea, aba = pin.rneaInParallel, pin.abaInParallel, pin.rnea, pin.aba
        spent, k = 0.0, c0
        for r, tk in enumerate(t_chunk.tolist()):
            k = c0 + r
            tic = perf()
            pre(k == 0, tk, q, v, a, dt, q_ref[r], v_ref[r], a_ref[r], fw, u, imeta)
            if single:
                tau[0] = rnea(nominal, nominal_data, q[0], v[0], u[0])
            else:
                rnea_all(threads, pools[0], qT, vT, uT, tauT)
            spent += perf() - tic
            mid(
                k, tk, k % every == 0, q, v, tau, fw, diag, imeta, fmeta, acc, accj, re, im,
                tw, wrow, pw, applied, force,
            )  # fmt: skip
            if single:
                a[0] = aba(true, true_data, q[0], v[0], force[0], _WORLD)
            else:
                aba_all(threads, pools[1], qT, vT, forceT, aT)
            if r % 64 == 63 and not imeta[:, bk.Meta.ACTIVE].any():
                return k, spent, True
        return k, spent, not imeta[:, bk.Meta.ACTIVE].any()

    def _control(
        self, k: int, t: float, q_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray
    ) -> None:
        """τ of every running variant for the measured state at step k."""
        if self.compiled_laws:
            if self.compiled_plant:  # the last step's Euler update fused in
                bk.lockstep_pre(
                    k == 0, t, self.q, self.v, self.a, self.dt, q_ref, v_ref, a_ref,
                    self.fw, self.u, self.imeta,
                )  # fmt: skip
            else:
                bk.laws_pre(
                    t, self.q_meas, self.v_meas, q_ref, v_ref, a_ref, self.fw, self.u, self.imeta
                )
            self._rnea()
            if not self.compiled_plant:
                bk.laws_post(self.tau, self.fw, self.diag, self.imeta)
            return
        active = self.imeta[:, bk.Meta.ACTIVE]
        for b, (lane, law) in enumerate(zip(self.lanes, self.steppers, strict=True)):
            if active[b]:
                ctrl = lane.controller
                self.tau[b] = law(t, self.q_meas[b], self.v_meas[b], q_ref, v_ref, a_ref)
                self.diag[b] = ctrl.diagnostics
                self.j_hat[b] = ctrl.J_hat

    def _rnea(self) -> None:
        if self.nominal_pool is None:
            model, data = self.world.nominal.model, self.nominal_data
            self.tau[0] = pin.rnea(model, data, self.q_meas[0], self.v_meas[0], self.u[0])
        else:
            pin.rneaInParallel(
                self.threads, self.nominal_pool, self.q_meas.T, self.v_meas.T, self.u.T, self.tau.T
            )

    def _observe_and_force(self, k: int, t: float, logged: bool) -> None:
        if self.compiled_laws and self.compiled_plant:
            bk.lockstep_mid(
                k, t, logged, self.q, self.v, self.tau, self.fw, self.diag, self.imeta,
                self.fmeta, self.acc, self.accj, self.dft_re, self.dft_im, self.twiddle,
                self.window_row, self.pw, self.applied, self.force,
            )  # fmt: skip
            return
        bk.observe(
            k, t, logged, self.q, self.v, self.tau, self.diag, self.imeta, self.fmeta,
            self.acc, self.accj, self.dft_re, self.dft_im, self.twiddle, self.window_row,
            self.world.robot.is_euclidean,
        )  # fmt: skip
        if self.compiled_plant:
            bk.plant_forces_all(t, self.v, self.tau, self.pw, self.applied, self.force, self.imeta)
            bk.observe_applied(logged, self.applied, self.imeta, self.acc)

    def _advance(self, k: int, t: float) -> None:
        """The plant step of every running variant (the compiled Euler update of the
        compiled plant happens at the start of the next step)."""
        if self.compiled_plant:
            if self.true_pool is None:
                model, data = self.lanes[0].plant.model, self.true_data
                self.a[0] = pin.aba(model, data, self.q[0], self.v[0], self.force[0], _WORLD)
            else:
                pin.abaInParallel(
                    self.threads, self.true_pool, self.q.T, self.v.T, self.force.T, self.a.T
                )
            if not self.compiled_laws:  # no fused Euler in the next step: update now
                bk.euler_all(self.q, self.v, self.a, self.dt, self.imeta)
                bk.check_state(k, self.q, self.v, self.imeta, self.acc)
            return
        active = self.imeta[:, bk.Meta.ACTIVE]
        for b, lane in enumerate(self.lanes):
            if active[b]:
                plant = lane.plant
                plant.step(self.tau[b], t)
                self.q[b], self.v[b] = plant.q, plant.v
                self.q_meas[b], self.v_meas[b] = plant.measured()
                self.applied[b] = plant.tau_applied
        bk.observe_applied(k % self.log_every == 0, self.applied, self.imeta, self.acc)
        bk.check_state(k, self.q, self.v, self.imeta, self.acc)

    def _log(self, row: int, q_ref: np.ndarray, v_ref: np.ndarray, elapsed: float) -> None:
        logs = self.logs
        logs["q"][:, row] = self.q
        logs["v"][:, row] = self.v
        logs["tau"][:, row] = self.tau
        logs["diag"][:, row] = self.diag
        logs["q_ref"][row] = q_ref
        logs["v_ref"][row] = v_ref
        if self.compiled_laws:
            slots = self.imeta[:, bk.Meta.J_SLOT]
            has = slots >= 0
            logs["J_hat"][has, row] = self.fw[np.flatnonzero(has), slots[has]]
        else:
            logs["J_hat"][:, row] = self.j_hat
        logs["step_time"][:, row] = elapsed / self.B


_WORLD = pin.Convention.WORLD


def path_of(lane: Lane, first: Lane) -> tuple[bool, bool]:
    """(compiled law, compiled plant) of a lane: whether its law runs on the batched kernels
    (a compiled stepper on an arm without continuous joints) and its plant on the batched
    Euler step (the plant's compiled fast path, on ``first``'s true model)."""
    law = compiled_law(lane.controller) is not None and lane.controller.nominal.euclidean
    model, other = lane.plant.model, first.plant.model
    plant = getattr(lane.plant, "_fast", None) is not None and (model is other or model == other)
    return law, plant


def bad_sample(acc_row: np.ndarray) -> tuple[int, str, int, float] | None:
    """(step, what, joint, value) where a variant stopped, or None."""
    row = int(acc_row[bk.Acc.BAD_ROW])
    if row < 0:
        return None
    what = WHAT[int(acc_row[bk.Acc.BAD_WHAT])]
    return row, what, int(acc_row[bk.Acc.BAD_JOINT]), float(acc_row[bk.Acc.BAD_VALUE])
