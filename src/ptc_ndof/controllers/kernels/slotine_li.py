"""Slotine–Li compiled kernel: the passivity torque and the adaptation in one O(n) pass.

The reference (:class:`ptc_ndof.controllers.slotine_li.NumpySlotineLiStepper`) forms the
regressor Y (n, 10 bodies) from two ``pin.computeJointTorqueRegressor`` calls, then Y θ̂ and
Yᵀ s. Both are linear in the bodies' parameters, so neither needs Y:

- Y θ̂ = 2 rnea_θ̂(q, x1, a_r/2) - rnea_θ̂(q, x2, 0), x1 = (v + v_r/4)/√2, x2 = v - v_r/4
  (the polarisation of :mod:`ptc_ndof.laws.regressor`), where rnea_θ̂ is the recursive
  Newton–Euler algorithm with the estimated inertias θ̂: one forward pass per point, one
  backward pass for 2 f1 - f2;
- (Yᵀ s)_body j = ∂(sᵀ Y θ)/∂θ_j = ∂(w_jᵀ f_j)/∂θ_j, w_j the body's velocity when the joints
  move at s (power: sᵀ τ = Σ_j w_jᵀ f_j), and with f = I a + v ×* I v,
  w_jᵀ f_j = Φ(w, a) - Φ(v × w, v), Φ(x, y) = xᵀ I(θ) y linear in θ: 10 numbers per body.

The joints are one-DOF revolute, prismatic or continuous joints (any axis), in Pinocchio's
conventions (local frames, motion = [linear, angular], liMi = placement · joint(q), a0 = -g;
the algebra is :mod:`~ptc_ndof.controllers.kernels.spatial`):
:func:`joint_table` reads them from the model, or returns None for other joints (the
controller then runs the numpy reference). Differences from the reference are rounding
(sums in another order, sin/cos/tanh from libm), ``tests/test_kernels_rivals.py`` bounds them
at 1e-12 of the peak torque.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.guard import guard_begin, guard_end, init_guard, reset_guard
from ptc_ndof.controllers.kernels.layout import (
    N_DIAG,
    Diag,
    SlJoint,
    SlScratch,
    SlSlot,
    guard_length,
    sl_layout,
)
from ptc_ndof.controllers.kernels.spatial import act_inv, add_act_force, adjoint, body_force

_R2 = 1.0 / math.sqrt(2.0)
_HEAD = len(SlSlot)
_W, _S = int(SlJoint.WIDTH), int(SlScratch.WIDTH)
_REVOLUTE = {"RX": (1, 0, 0), "RY": (0, 1, 0), "RZ": (0, 0, 1)}
_PRISMATIC = {"PX": (1, 0, 0), "PY": (0, 1, 0), "PZ": (0, 0, 1)}


@njit(cache=True, inline="always")
def _offsets(n: int, n_params: int) -> tuple:
    """(gains, gravity, joints, theta0, gamma, theta, diag, dof, temp, scratch, guard), as
    :func:`~ptc_ndof.controllers.kernels.layout.sl_layout` lays them out."""
    gains = _HEAD
    gravity = gains + 2 * n
    joints = gravity + 6
    theta0 = joints + _W * n
    gamma = theta0 + n_params
    theta = gamma + n_params
    diag = theta + n_params
    dof = diag + N_DIAG * n
    temp = dof + 4 * n
    scratch = temp + 10
    return gains, gravity, joints, theta0, gamma, theta, diag, dof, temp, scratch, scratch + _S * n


def _sl_law(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    tau: np.ndarray,
) -> None:
    """τ = Y(q, v, v_r, a_r) θ̂ + K_D s into tau, then θ̂ += dt Γ Yᵀ s (and the norm
    projection); e1 and s into the diagnostics (docs of :mod:`ptc_ndof.controllers.slotine_li`)."""
    n, n_params = int(fw[SlSlot.N]), int(fw[SlSlot.NP])
    o = _offsets(n, n_params)
    adapt = fw[SlSlot.ADAPT] != 0.0
    _errors(q, v, q_ref, v_ref, a_ref, fw, n, o[0], o[6], o[7])
    for j in range(n):
        _forward(q, fw, j, n, o, adapt)
    for j in range(n - 1, -1, -1):
        _backward(fw, tau, j, o[2], o[9])
    _friction_and_damping(v, fw, tau, n, n_params, o[0], o[5], o[4], o[7], adapt)
    if adapt and fw[SlSlot.NORM] != 0.0:
        _project_norm(fw, o[5], o[3], n_params, fw[SlSlot.RADIUS])


@njit(cache=True, inline="always")
def _errors(
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    n: int,
    o_gains: int,
    o_diag: int,
    o_dof: int,
) -> None:
    """e1, e2, s = e2 + Λ e1, and per joint the rates of the two polarisation points,
    x1 = (v + v_r/4)/√2 with a_r/2, x2 = v - v_r/4 (v_r = v_ref + Λ e1, a_r = a_ref + Λ e2)."""
    e1_given = fw[SlSlot.E1_GIVEN] != 0.0
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        lam = fw[o_gains + i]
        s = e2 + lam * e1
        w_r = 0.25 * (v_ref[i] + lam * e1)
        fw[o_dof + i] = _R2 * (v[i] + w_r)
        fw[o_dof + n + i] = 0.5 * (a_ref[i] + lam * e2)
        fw[o_dof + 2 * n + i] = v[i] - w_r
        fw[o_dof + 3 * n + i] = s
        fw[o_diag + Diag.E1 * n + i] = e1
        fw[o_diag + Diag.S * n + i] = s


@njit(cache=True, inline="always")
def _forward(q: np.ndarray, fw: np.ndarray, j: int, n: int, o: tuple, adapt: bool) -> None:
    """Joint j's forward step: its placement, the body velocities of x1, x2 and s, the body
    accelerations of the two points (a0 = -g), F = 2 f1 - f2, and θ̂_j += dt Γ (Yᵀ s)_j (its
    forces above used θ̂_k)."""
    o_grav, o_joints, o_gam, o_th, o_dof, o_tmp, o_scr = o[1], o[2], o[4], o[5], o[7], o[8], o[9]
    row, scr = o_joints + j * _W, o_scr + j * _S
    parent = int(fw[row + SlJoint.PARENT]) - 1
    iv, iq = int(fw[row + SlJoint.IV]), int(fw[row + SlJoint.IQ])
    ux, uy, uz = fw[row + SlJoint.AXIS], fw[row + SlJoint.AXIS + 1], fw[row + SlJoint.AXIS + 2]
    prismatic = fw[row + SlJoint.PRISMATIC] != 0.0
    _placement(fw, row, scr, q, iq, prismatic, fw[row + SlJoint.UNBOUNDED] != 0.0)
    r, p = scr + SlScratch.R, scr + SlScratch.P
    for k in range(3):  # V1 (x1), V2 (x2), W (s): parent's velocity moved here + S x
        dst = scr + SlScratch.V1 + 6 * k
        x = fw[o_dof + (2 * n if k == 1 else 3 * n if k == 2 else 0) + iv]
        if parent >= 0:
            act_inv(fw, r, p, o_scr + parent * _S + SlScratch.V1 + 6 * k, dst)
        else:
            for c in range(6):
                fw[dst + c] = 0.0
        lin = 0 if prismatic else 3
        fw[dst + lin] += ux * x
        fw[dst + lin + 1] += uy * x
        fw[dst + lin + 2] += uz * x
    for k in range(2):  # A1, A2: parent's acceleration moved here + S b + v × S x
        dst, vel = scr + SlScratch.A1 + 6 * k, scr + SlScratch.V1 + 6 * k
        src = o_scr + parent * _S + SlScratch.A1 + 6 * k if parent >= 0 else o_grav
        act_inv(fw, r, p, src, dst)
        x = fw[o_dof + (2 * n if k == 1 else 0) + iv]
        b = fw[o_dof + n + iv] if k == 0 else 0.0
        sx, sy, sz = ux * x, uy * x, uz * x
        if prismatic:  # S x = (u x, 0): v × S x = (ω × u x, 0)
            fw[dst] += ux * b + (fw[vel + 4] * sz - fw[vel + 5] * sy)
            fw[dst + 1] += uy * b + (fw[vel + 5] * sx - fw[vel + 3] * sz)
            fw[dst + 2] += uz * b + (fw[vel + 3] * sy - fw[vel + 4] * sx)
        else:  # S x = (0, u x): v × S x = (v_l × u x, ω × u x)
            fw[dst] += fw[vel + 1] * sz - fw[vel + 2] * sy
            fw[dst + 1] += fw[vel + 2] * sx - fw[vel] * sz
            fw[dst + 2] += fw[vel] * sy - fw[vel + 1] * sx
            fw[dst + 3] += ux * b + (fw[vel + 4] * sz - fw[vel + 5] * sy)
            fw[dst + 4] += uy * b + (fw[vel + 5] * sx - fw[vel + 3] * sz)
            fw[dst + 5] += uz * b + (fw[vel + 3] * sy - fw[vel + 4] * sx)
    th = o_th + 10 * j
    f1 = body_force(fw, th, scr + SlScratch.V1, scr + SlScratch.A1)
    f2 = body_force(fw, th, scr + SlScratch.V2, scr + SlScratch.A2)
    for c in range(6):
        fw[scr + SlScratch.F + c] = 2.0 * f1[c] - f2[c]
    if adapt:
        for c in range(10):
            fw[o_tmp + c] = 0.0
        w = scr + SlScratch.W
        adjoint(fw, o_tmp, 2.0, w, scr + SlScratch.V1, scr + SlScratch.A1)
        adjoint(fw, o_tmp, -1.0, w, scr + SlScratch.V2, scr + SlScratch.A2)
        dt = fw[SlSlot.DT]
        for c in range(10):
            fw[th + c] += dt * fw[o_gam + 10 * j + c] * fw[o_tmp + c]


@njit(cache=True, inline="always")
def _backward(fw: np.ndarray, tau: np.ndarray, j: int, o_joints: int, o_scr: int) -> None:
    """Joint j's backward step: τ_j = Sᵀ F_j, F_parent += liMi · F_j."""
    row, scr = o_joints + j * _W, o_scr + j * _S
    f = scr + SlScratch.F
    u0, u1, u2 = fw[row + SlJoint.AXIS], fw[row + SlJoint.AXIS + 1], fw[row + SlJoint.AXIS + 2]
    lin = 0 if fw[row + SlJoint.PRISMATIC] != 0.0 else 3
    tau[int(fw[row + SlJoint.IV])] = u0 * fw[f + lin] + u1 * fw[f + lin + 1] + u2 * fw[f + lin + 2]
    parent = int(fw[row + SlJoint.PARENT]) - 1
    if parent >= 0:
        add_act_force(
            fw, scr + SlScratch.R, scr + SlScratch.P, f, o_scr + parent * _S + SlScratch.F
        )


@njit(cache=True, inline="always")
def _placement(
    fw: np.ndarray, row: int, scr: int, q: np.ndarray, iq: int, prismatic: bool, unbounded: bool
) -> None:
    """liMi = placement · joint(q) into the scratch row: R = R_pl R_j (Rodrigues for a
    revolute joint), p = p_pl (+ R_pl u q for a prismatic one)."""
    ux, uy, uz = fw[row + SlJoint.AXIS], fw[row + SlJoint.AXIS + 1], fw[row + SlJoint.AXIS + 2]
    rp, r = row + SlJoint.R, scr + SlScratch.R
    if prismatic:
        d = q[iq]
        for i in range(3):
            for k in range(3):
                fw[r + 3 * i + k] = fw[rp + 3 * i + k]
            fw[scr + SlScratch.P + i] = fw[row + SlJoint.P + i] + d * (
                fw[rp + 3 * i] * ux + fw[rp + 3 * i + 1] * uy + fw[rp + 3 * i + 2] * uz
            )
        return
    if unbounded:
        ca, sa = q[iq], q[iq + 1]
    else:
        ca, sa = math.cos(q[iq]), math.sin(q[iq])
    oc = 1.0 - ca
    rj = (
        ca + oc * ux * ux,
        oc * ux * uy - sa * uz,
        oc * ux * uz + sa * uy,
        oc * ux * uy + sa * uz,
        ca + oc * uy * uy,
        oc * uy * uz - sa * ux,
        oc * ux * uz - sa * uy,
        oc * uy * uz + sa * ux,
        ca + oc * uz * uz,
    )
    for i in range(3):
        a0, a1, a2 = fw[rp + 3 * i], fw[rp + 3 * i + 1], fw[rp + 3 * i + 2]
        for k in range(3):
            fw[r + 3 * i + k] = a0 * rj[k] + a1 * rj[3 + k] + a2 * rj[6 + k]
        fw[scr + SlScratch.P + i] = fw[row + SlJoint.P + i]


@njit(cache=True, inline="always")
def _friction_and_damping(
    v: np.ndarray,
    fw: np.ndarray,
    tau: np.ndarray,
    n: int,
    n_params: int,
    o_gains: int,
    o_th: int,
    o_gam: int,
    o_dof: int,
    adapt: bool,
) -> None:
    """τ += θ_v v + θ_c tanh(v/ε) (with the friction columns) + K_D s, then the friction
    entries of θ̂ += dt Γ [v s, tanh(v/ε) s]."""
    friction = fw[SlSlot.FRICTION] != 0.0
    eps, dt = fw[SlSlot.EPS], fw[SlSlot.DT]
    fv = o_th + n_params - 2 * n  # viscous entries, then the Coulomb ones
    for i in range(n):
        s = fw[o_dof + 3 * n + i]
        if friction:
            smooth = math.tanh(v[i] / eps)
            tau[i] += fw[fv + i] * v[i] + fw[fv + n + i] * smooth
            if adapt:
                g = o_gam + n_params - 2 * n
                fw[fv + i] += dt * fw[g + i] * (v[i] * s)
                fw[fv + n + i] += dt * fw[g + n + i] * (smooth * s)
        tau[i] += fw[o_gains + n + i] * s


@njit(cache=True, inline="always")
def _project_norm(fw: np.ndarray, o_th: int, o_th0: int, m: int, radius: float) -> None:
    """θ̂ ← θ̂(0) + (θ̂ - θ̂(0)) radius / ‖θ̂ - θ̂(0)‖ when that norm exceeds the radius."""
    norm2 = 0.0
    for c in range(m):
        d = fw[o_th + c] - fw[o_th0 + c]
        norm2 += d * d
    norm = math.sqrt(norm2)
    if norm > radius:
        scale = radius / norm
        for c in range(m):
            fw[o_th + c] = fw[o_th0 + c] + (fw[o_th + c] - fw[o_th0 + c]) * scale


sl_control = njit(cache=True, error_model="numpy")(_sl_law)
_sl_law_inlined = njit(error_model="numpy", inline="always")(_sl_law)


@njit(cache=True, error_model="numpy")
def sl_control_checked(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    tau: np.ndarray,
) -> int:
    """The whole checked step in one kernel: the guard's checks, the law, then τ and θ̂ must
    be finite (the guard is released); a Status."""
    g = _offsets(int(fw[SlSlot.N]), int(fw[SlSlot.NP]))[10]
    status = guard_begin(t, q, v, q_ref, v_ref, a_ref, fw, g)
    if status != 0:
        return status
    _sl_law_inlined(t, q, v, q_ref, v_ref, a_ref, fw, tau)
    return guard_end(tau, fw, g)


def joint_table(model: Any) -> np.ndarray | None:
    """(n, SlJoint.WIDTH) rows of the model's joints, or None if a joint is not a one-DOF
    revolute, prismatic or continuous joint (or velocities are not in joint order)."""
    rows = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind = joint.shortname().removeprefix("JointModel")
        unbounded = kind.startswith("RUB") or kind == "RevoluteUnboundedUnaligned"
        prismatic = kind in _PRISMATIC or kind == "PrismaticUnaligned"
        axis = _REVOLUTE.get(kind.replace("RUB", "R")) or _PRISMATIC.get(kind)
        if kind.endswith("Unaligned"):  # (the Python binding of RevoluteUnboundedUnaligned
            axis = getattr(joint.extract(), "axis", None)  # has no axis: not handled)
        if axis is None or joint.nv != 1 or model.idx_vs[j] != j - 1:
            return None
        placement = model.jointPlacements[j]
        row = np.zeros(_W)
        row[SlJoint.PARENT] = model.parents[j]
        row[SlJoint.PRISMATIC], row[SlJoint.UNBOUNDED] = float(prismatic), float(unbounded)
        row[SlJoint.IQ], row[SlJoint.IV] = model.idx_qs[j], model.idx_vs[j]
        row[SlJoint.AXIS : SlJoint.AXIS + 3] = np.asarray(axis, dtype=float)
        row[SlJoint.R : SlJoint.R + 9] = np.asarray(placement.rotation).reshape(9)
        row[SlJoint.P : SlJoint.P + 3] = placement.translation
        rows.append(row)
    return np.array(rows)


class SlWorkspace:
    """The buffer fw of one compiled Slotine–Li controller, with named views into it.

    Args:
        joints: :func:`joint_table` of the nominal model; gravity: its ``model.gravity``.
        lam, K_D: (n,) Λ and the damping K_D (N·m·s/rad).
        theta0: (p,) θ̂(0); gamma: (p,) the diagonal of Γ.
        friction: the last 2 n parameters are viscous and Coulomb coefficients.
        friction_eps: rad/s, ε of tanh(v/ε); dt: s, the Euler step of θ̂.
        radius: the norm projection's radius (None: no projection in the kernel).
        e1_given: the caller passes e1 = q_ref ⊖ q in q_ref's place; nq: configuration size.
    """

    def __init__(
        self,
        joints: np.ndarray,
        gravity: Any,
        lam: np.ndarray,
        K_D: np.ndarray,
        theta0: np.ndarray,
        gamma: np.ndarray,
        *,
        friction: bool,
        friction_eps: float,
        dt: float,
        radius: float | None,
        e1_given: bool,
        nq: int,
    ) -> None:
        n, m = joints.shape[0], theta0.shape[0]
        self.n, self.n_params = n, m
        self.offsets = sl_layout(n, m)
        self.guard = self.offsets["guard"]
        o_th, o_dof = self.offsets["theta"], self.offsets["dof"]
        self.fw = np.zeros(self.guard + guard_length(0, o_dof - o_th))
        slots = {
            SlSlot.N: n,
            SlSlot.NP: m,
            SlSlot.E1_GIVEN: float(e1_given),
            SlSlot.ADAPT: float(np.any(gamma > 0)),
            SlSlot.FRICTION: float(friction),
            SlSlot.EPS: friction_eps,
            SlSlot.DT: dt,
            SlSlot.NORM: float(radius is not None),
            SlSlot.RADIUS: 0.0 if radius is None else radius,
        }
        for slot, value in slots.items():
            self.fw[slot] = value
        self._bind()
        self.gains[:] = np.stack([lam, K_D])
        self._section("gravity")[:3] = -np.asarray(gravity.linear)
        self._section("gravity")[3:] = -np.asarray(gravity.angular)
        self._section("joints")[:] = joints.reshape(-1)
        self.theta0[:] = theta0
        self._section("gamma")[:] = gamma
        self.theta[:] = theta0
        init_guard(self.fw, self.guard, dt=dt, nq=nq, nv=n, state=(o_th, o_dof))

    def _section(self, name: str) -> np.ndarray:
        names = list(self.offsets)
        return self.fw[self.offsets[name] : self.offsets[names[names.index(name) + 1]]]

    def _bind(self) -> None:
        """Named views of fw (rebuilt after unpickling)."""
        self.gains = self._section("gains").reshape(2, self.n)
        self.theta0 = self._section("theta0")
        self.theta = self._section("theta")
        self.diagnostics = self._section("diag").reshape(len(Diag), self.n)

    def __getstate__(self) -> dict[str, object]:
        return {k: self.__dict__[k] for k in ("fw", "n", "n_params", "offsets", "guard")}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    def reset(self) -> None:
        """θ̂ back to θ̂(0), diagnostics cleared; the guard accepts any first t."""
        self.theta[:] = self.theta0
        self.diagnostics[:] = 0.0
        reset_guard(self.fw, self.guard)

    def warm_up(self, q: np.ndarray) -> None:
        """Compile (or load from the cache) the kernel on a scratch copy of the workspace, at
        the configuration ``q``."""
        z = np.zeros(self.n)
        sl_control(0.0, q, z, z if self.fw[SlSlot.E1_GIVEN] else q, z, z, self.fw.copy(), z.copy())
