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
conventions (local frames, motion = [linear, angular], liMi = placement · joint(q), a0 = -g):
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


@njit(cache=True, inline="always")
def _act_inv(fw: np.ndarray, r: int, p: int, src: int, dst: int) -> None:
    """Motion fw[dst:dst+6] = M⁻¹ · fw[src:src+6], M = (R at r, row-major; p at p):
    ω' = Rᵀ ω, v' = Rᵀ (v - p × ω)."""
    wx, wy, wz = fw[src + 3], fw[src + 4], fw[src + 5]
    px, py, pz = fw[p], fw[p + 1], fw[p + 2]
    ux = fw[src] - (py * wz - pz * wy)
    uy = fw[src + 1] - (pz * wx - px * wz)
    uz = fw[src + 2] - (px * wy - py * wx)
    for j in range(3):
        fw[dst + j] = fw[r + j] * ux + fw[r + 3 + j] * uy + fw[r + 6 + j] * uz
        fw[dst + 3 + j] = fw[r + j] * wx + fw[r + 3 + j] * wy + fw[r + 6 + j] * wz


@njit(cache=True, inline="always")
def _inertia_times(fw: np.ndarray, th: int, y: tuple) -> tuple:
    """I(θ) y for θ = fw[th:th+10] (m, m c, I about the frame origin: xx, xy, yy, xz, yz, zz):
    f = m y_l - h × y_a, n = h × y_l + Ī y_a."""
    m, hx, hy, hz = fw[th], fw[th + 1], fw[th + 2], fw[th + 3]
    ixx, ixy, iyy = fw[th + 4], fw[th + 5], fw[th + 6]
    ixz, iyz, izz = fw[th + 7], fw[th + 8], fw[th + 9]
    lx, ly, lz, ax, ay, az = y
    return (
        m * lx - (hy * az - hz * ay),
        m * ly - (hz * ax - hx * az),
        m * lz - (hx * ay - hy * ax),
        (hy * lz - hz * ly) + (ixx * ax + ixy * ay + ixz * az),
        (hz * lx - hx * lz) + (ixy * ax + iyy * ay + iyz * az),
        (hx * ly - hy * lx) + (ixz * ax + iyz * ay + izz * az),
    )


@njit(cache=True, inline="always")
def _body_force(fw: np.ndarray, th: int, v: int, a: int) -> tuple:
    """f = I a + v ×* (I v) for the body velocity fw[v:v+6] and acceleration fw[a:a+6]."""
    ia = _inertia_times(fw, th, (fw[a], fw[a + 1], fw[a + 2], fw[a + 3], fw[a + 4], fw[a + 5]))
    vl = (fw[v], fw[v + 1], fw[v + 2])
    w = (fw[v + 3], fw[v + 4], fw[v + 5])
    g = _inertia_times(fw, th, (vl[0], vl[1], vl[2], w[0], w[1], w[2]))
    return (
        ia[0] + (w[1] * g[2] - w[2] * g[1]),
        ia[1] + (w[2] * g[0] - w[0] * g[2]),
        ia[2] + (w[0] * g[1] - w[1] * g[0]),
        ia[3] + (w[1] * g[5] - w[2] * g[4]) + (vl[1] * g[2] - vl[2] * g[1]),
        ia[4] + (w[2] * g[3] - w[0] * g[5]) + (vl[2] * g[0] - vl[0] * g[2]),
        ia[5] + (w[0] * g[4] - w[1] * g[3]) + (vl[0] * g[1] - vl[1] * g[0]),
    )


@njit(cache=True, inline="always")
def _phi(fw: np.ndarray, out: int, c: float, x: tuple, y: tuple) -> None:
    """fw[out:out+10] += c Φ(x, y), Φ(x, y)·θ = xᵀ I(θ) y:
    [x_l·y_l, y_l × x_a - y_a × x_l, the six products of x_a and y_a]."""
    xl0, xl1, xl2, xa0, xa1, xa2 = x
    yl0, yl1, yl2, ya0, ya1, ya2 = y
    fw[out] += c * (xl0 * yl0 + xl1 * yl1 + xl2 * yl2)
    fw[out + 1] += c * ((yl1 * xa2 - yl2 * xa1) - (ya1 * xl2 - ya2 * xl1))
    fw[out + 2] += c * ((yl2 * xa0 - yl0 * xa2) - (ya2 * xl0 - ya0 * xl2))
    fw[out + 3] += c * ((yl0 * xa1 - yl1 * xa0) - (ya0 * xl1 - ya1 * xl0))
    fw[out + 4] += c * (xa0 * ya0)
    fw[out + 5] += c * (xa0 * ya1 + xa1 * ya0)
    fw[out + 6] += c * (xa1 * ya1)
    fw[out + 7] += c * (xa0 * ya2 + xa2 * ya0)
    fw[out + 8] += c * (xa1 * ya2 + xa2 * ya1)
    fw[out + 9] += c * (xa2 * ya2)


@njit(cache=True, inline="always")
def _adjoint(fw: np.ndarray, out: int, c: float, w: int, v: int, a: int) -> None:
    """fw[out:out+10] += c ∂(wᵀ f)/∂θ = c [Φ(w, a) - Φ(v × w, v)]."""
    wv = (fw[w], fw[w + 1], fw[w + 2], fw[w + 3], fw[w + 4], fw[w + 5])
    vv = (fw[v], fw[v + 1], fw[v + 2], fw[v + 3], fw[v + 4], fw[v + 5])
    _phi(fw, out, c, wv, (fw[a], fw[a + 1], fw[a + 2], fw[a + 3], fw[a + 4], fw[a + 5]))
    vl0, vl1, vl2, om0, om1, om2 = vv
    wl0, wl1, wl2, wa0, wa1, wa2 = wv
    cross = (  # v × w (motion): (ω × w_l + v_l × w_a, ω × w_a)
        (om1 * wl2 - om2 * wl1) + (vl1 * wa2 - vl2 * wa1),
        (om2 * wl0 - om0 * wl2) + (vl2 * wa0 - vl0 * wa2),
        (om0 * wl1 - om1 * wl0) + (vl0 * wa1 - vl1 * wa0),
        om1 * wa2 - om2 * wa1,
        om2 * wa0 - om0 * wa2,
        om0 * wa1 - om1 * wa0,
    )
    _phi(fw, out, -c, cross, vv)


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
    o_gains, o_grav, o_joints, o_th0, o_gam, o_th, o_diag, o_dof, o_tmp, o_scr, _ = _offsets(
        n, n_params
    )
    e1_given, adapt = fw[SlSlot.E1_GIVEN] != 0.0, fw[SlSlot.ADAPT] != 0.0
    for i in range(n):  # errors, s, and the polarisation points of the joint rates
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
    for j in range(n):  # forward: placements, the three velocities, two accelerations, forces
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
                _act_inv(fw, r, p, o_scr + parent * _S + SlScratch.V1 + 6 * k, dst)
            else:
                for c in range(6):
                    fw[dst + c] = 0.0
            lin = 0 if prismatic else 3
            fw[dst + lin] += ux * x
            fw[dst + lin + 1] += uy * x
            fw[dst + lin + 2] += uz * x
        for k in range(2):  # A1, A2: parent's acceleration (a0 = -g) moved here + S b + v × S x
            dst, vel = scr + SlScratch.A1 + 6 * k, scr + SlScratch.V1 + 6 * k
            src = o_scr + parent * _S + SlScratch.A1 + 6 * k if parent >= 0 else o_grav
            _act_inv(fw, r, p, src, dst)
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
        f1 = _body_force(fw, th, scr + SlScratch.V1, scr + SlScratch.A1)
        f2 = _body_force(fw, th, scr + SlScratch.V2, scr + SlScratch.A2)
        for c in range(6):
            fw[scr + SlScratch.F + c] = 2.0 * f1[c] - f2[c]
        if adapt:  # this body's Yᵀ s, then its θ̂ (its forces above used θ̂_k)
            for c in range(10):
                fw[o_tmp + c] = 0.0
            w = scr + SlScratch.W
            _adjoint(fw, o_tmp, 2.0, w, scr + SlScratch.V1, scr + SlScratch.A1)
            _adjoint(fw, o_tmp, -1.0, w, scr + SlScratch.V2, scr + SlScratch.A2)
            dt = fw[SlSlot.DT]
            for c in range(10):
                fw[th + c] += dt * fw[o_gam + 10 * j + c] * fw[o_tmp + c]
    for j in range(n - 1, -1, -1):  # backward: τ = Sᵀ F, F_parent += liMi · F
        row, scr = o_joints + j * _W, o_scr + j * _S
        f = scr + SlScratch.F
        u0, u1, u2 = fw[row + SlJoint.AXIS], fw[row + SlJoint.AXIS + 1], fw[row + SlJoint.AXIS + 2]
        lin = 0 if fw[row + SlJoint.PRISMATIC] != 0.0 else 3
        tau[int(fw[row + SlJoint.IV])] = (
            u0 * fw[f + lin] + u1 * fw[f + lin + 1] + u2 * fw[f + lin + 2]
        )
        parent = int(fw[row + SlJoint.PARENT]) - 1
        if parent >= 0:
            _add_act_force(
                fw, scr + SlScratch.R, scr + SlScratch.P, f, o_scr + parent * _S + SlScratch.F
            )
    _friction_and_damping(v, fw, tau, n, n_params, o_gains, o_th, o_gam, o_dof, adapt)
    if adapt and fw[SlSlot.NORM] != 0.0:
        _project_norm(fw, o_th, o_th0, n_params, fw[SlSlot.RADIUS])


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
def _add_act_force(fw: np.ndarray, r: int, p: int, src: int, dst: int) -> None:
    """fw[dst:dst+6] += M · fw[src:src+6] (force): f' = R f, n' = R n + p × f'."""
    f0, f1, f2 = fw[src], fw[src + 1], fw[src + 2]
    n0, n1, n2 = fw[src + 3], fw[src + 4], fw[src + 5]
    g = (
        fw[r] * f0 + fw[r + 1] * f1 + fw[r + 2] * f2,
        fw[r + 3] * f0 + fw[r + 4] * f1 + fw[r + 5] * f2,
        fw[r + 6] * f0 + fw[r + 7] * f1 + fw[r + 8] * f2,
    )
    px, py, pz = fw[p], fw[p + 1], fw[p + 2]
    fw[dst] += g[0]
    fw[dst + 1] += g[1]
    fw[dst + 2] += g[2]
    fw[dst + 3] += fw[r] * n0 + fw[r + 1] * n1 + fw[r + 2] * n2 + (py * g[2] - pz * g[1])
    fw[dst + 4] += fw[r + 3] * n0 + fw[r + 4] * n1 + fw[r + 5] * n2 + (pz * g[0] - px * g[2])
    fw[dst + 5] += fw[r + 6] * n0 + fw[r + 7] * n1 + fw[r + 8] * n2 + (px * g[1] - py * g[0])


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
