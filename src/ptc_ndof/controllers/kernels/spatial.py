"""Spatial-vector algebra on a flat float array, compiled: the pieces of the Slotine–Li kernel.

Pinocchio's conventions: a motion is [linear, angular], a force [force, moment], a placement
M = (R, p) maps its frame to the parent's (R row-major in 9 slots); spatial inertias are the
10 dynamic parameters θ = (m, m c, I about the frame origin: xx, xy, yy, xz, yz, zz) of
``Inertia.toDynamicParameters``. Each function reads and writes slots of the workspace ``fw``
by offset, or takes and returns tuples of scalars (kept in registers), and is inlined into the
kernel.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def act_inv(fw: np.ndarray, r: int, p: int, src: int, dst: int) -> None:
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
def add_act_force(fw: np.ndarray, r: int, p: int, src: int, dst: int) -> None:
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
def inertia_times(fw: np.ndarray, th: int, y: tuple) -> tuple:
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
def body_force(fw: np.ndarray, th: int, v: int, a: int) -> tuple:
    """f = I a + v ×* (I v) for the body velocity fw[v:v+6] and acceleration fw[a:a+6]."""
    ia = inertia_times(fw, th, (fw[a], fw[a + 1], fw[a + 2], fw[a + 3], fw[a + 4], fw[a + 5]))
    vl = (fw[v], fw[v + 1], fw[v + 2])
    w = (fw[v + 3], fw[v + 4], fw[v + 5])
    g = inertia_times(fw, th, (vl[0], vl[1], vl[2], w[0], w[1], w[2]))
    return (
        ia[0] + (w[1] * g[2] - w[2] * g[1]),
        ia[1] + (w[2] * g[0] - w[0] * g[2]),
        ia[2] + (w[0] * g[1] - w[1] * g[0]),
        ia[3] + (w[1] * g[5] - w[2] * g[4]) + (vl[1] * g[2] - vl[2] * g[1]),
        ia[4] + (w[2] * g[3] - w[0] * g[5]) + (vl[2] * g[0] - vl[0] * g[2]),
        ia[5] + (w[0] * g[4] - w[1] * g[3]) + (vl[0] * g[1] - vl[1] * g[0]),
    )


@njit(cache=True, inline="always")
def phi(fw: np.ndarray, out: int, c: float, x: tuple, y: tuple) -> None:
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
def adjoint(fw: np.ndarray, out: int, c: float, w: int, v: int, a: int) -> None:
    """fw[out:out+10] += c ∂(wᵀ f)/∂θ = c [Φ(w, a) - Φ(v × w, v)]."""
    wv = (fw[w], fw[w + 1], fw[w + 2], fw[w + 3], fw[w + 4], fw[w + 5])
    vv = (fw[v], fw[v + 1], fw[v + 2], fw[v + 3], fw[v + 4], fw[v + 5])
    phi(fw, out, c, wv, (fw[a], fw[a + 1], fw[a + 2], fw[a + 3], fw[a + 4], fw[a + 5]))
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
    phi(fw, out, -c, cross, vv)
