"""PTC-RLC / Baseline compiled kernels and their workspace (numba, ``cache=True``).

A compiled control step is

    ptc_control  →  one ``pin.rnea`` call  →  [ptc_saturate]  →  ptc_critic

(``ptc_saturate`` only when the controller has its own torque limit, ``torque_limit``).
The checked ``Controller.step`` runs the same kernels behind the step guard
(:mod:`ptc_ndof.controllers.kernels.ptc_guarded`).

and allocates nothing but the torque ``pin.rnea`` returns. The kernels repeat the equations
of the numpy reference (:class:`ptc_ndof.controllers.ptc_rlc.NumpyPtcStepper`) in loops over
the joints, reading and writing one workspace array ``fw`` whose layout is
:mod:`ptc_ndof.controllers.kernels.layout` (``PtcScalar``, ``PtcHeader``, ``PtcSection``,
``PtcGain``, ``Diag``); :class:`PTCWorkspace` gives named views of it.

Differences from the reference, each in the last bits (``tests/test_kernels.py`` bounds the
torque difference at 1e-12 of its peak): sums run in loop order (numpy sums pairwise); exp is
:func:`~ptc_ndof.numerics.fastmath.exp_nonpositive` and pow libm's (numpy uses its SIMD
routines); the Actor's Gaussian on the grid
(g_j, g_k) is computed as exp(-d0²/2ω²)·exp(-d1²/2ω²), 2·nodes exponentials a joint instead
of nodes². With the default widths and centres the Critic's φ(e1) is exactly the Actor's
e1-axis row (same formula, same inputs), computed once (``PtcHeader.SHARE``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ptc_ndof.controllers.kernels.guard import init_guard, reset_guard
from ptc_ndof.controllers.kernels.layout import (
    PTC_HEAD,
    PTC_INT_AT,
    PTC_INT_LEN,
    ActorInput,
    Diag,
    PtcGain,
    PtcHeader,
    PtcScalar,
    PtcSection,
    ptc_layout,
)
from ptc_ndof.numerics.fastmath import U, clip_unit, exp_nonpositive, project

_OFF = PtcHeader.OFFSETS


@njit(cache=True)
def _delay_gain(t: float, fw: np.ndarray) -> tuple:
    """(K0(t), K0'(t)): K0(t) = K(t - h), exactly (0, 0) outside the window (2h, 3h).

    With t' = t - h and g = (t' - h)(2h - t'):
        log K(t') = -Mb / g - a h + log W + 2 a t',
        K'(t') = K(t') (Mb (3h - 2t') / g² + 2a).
    """
    if not (fw[PtcScalar.WIN_LO] < t < fw[PtcScalar.WIN_HI]):
        return 0.0, 0.0
    h, a, Mb = fw[PtcScalar.H], fw[PtcScalar.A], fw[PtcScalar.MB]
    tt = t - h
    g = (tt - h) * (2.0 * h - tt)
    if not g > 0.0:
        return 0.0, 0.0
    K = math.exp(-Mb / g - a * h + fw[PtcScalar.LOG_W] + 2.0 * a * tt)
    return K, K * (Mb * (3.0 * h - 2.0 * tt) / (g * g) + 2.0 * a)


def _ptc_control(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
) -> None:
    """One PTC-RLC step up to the torque: fills e1, e2, s, l̂ and u = u_eq + u_rob - l̂ in fw.

    Per joint i (docs/algorithm.md §2-3), with e1(t-h), e2(t-h) read from the ring with
    linear interpolation when h/dt = L + f is fractional (zero before t = h):

        e1 = q_ref - q,  e2 = v_ref - v
        s    = e2 + a e1 + K0(t) e1(t-h)
        u_eq = a_ref + a e2 + K0(t) e2(t-h) + K0'(t) e1(t-h)
        u_rob = k |s|^(λ s²/(1+μ s²)) sat(s/ϵ),  |u_rob| ≤ κ_max |s| if capped
        ψ_jk = exp(-(z0-g_j)²/(2ω²)) exp(-(z1-g_k)²/(2ω²))
        l̂ = Wᵀψ,  then  W ← W - dt η_a s ψ  and  ‖W‖ ≤ W̄
              (no update on joint i while σ_i s_i > 0, σ_i the sign of the last clipping)
        u = u_eq + u_rob - l̂       (τ = rnea0(q, v, u) is computed by the caller)

    With the Critic on, it also computes the Critic's τ-free part and Ĵ, leaving
    :func:`ptc_critic` the update once τ is known. When ``PtcHeader.E1_GIVEN`` is set
    (continuous joints), ``q_ref`` holds e1 = q_ref ⊖ q already.
    """
    iw = fw[PTC_INT_AT : PTC_INT_AT + PTC_INT_LEN].view(np.int64)
    n, nodes, nc = iw[PtcHeader.N], iw[PtcHeader.NODES], iw[PtcHeader.NC]
    actor_on, critic_on = iw[PtcHeader.ACTOR] != 0, iw[PtcHeader.CRITIC] != 0
    share = iw[PtcHeader.SHARE] != 0
    # one joint's row of the exponential table: [Actor e1 axis, e2 axis][Critic, unless shared]
    n_ax = 2 * nodes if actor_on else 0
    stride = n_ax + (nc if critic_on and not share else 0)
    o_ex = iw[_OFF + PtcSection.EXP]
    _surface_and_arguments(t, q, v, q_ref, v_ref, a_ref, fw, iw, stride)
    exp_nonpositive(fw, o_ex, n * stride)  # every exponential of the step in one pass

    o_gains, o_wa = iw[_OFF + PtcSection.GAINS], iw[_OFF + PtcSection.ACTOR_W]
    o_diag, o_u = iw[_OFF + PtcSection.DIAG], iw[_OFF + PtcSection.U]
    o_sat, antiwindup = iw[_OFF + PtcSection.SAT], iw[PtcHeader.ANTIWINDUP] != 0
    g_eta, g_wbar = o_gains + PtcGain.ETA_A * n, o_gains + PtcGain.W_BAR * n
    n_actor = nodes * nodes
    dt = fw[PtcScalar.DT]
    J = 0.0
    for i in range(n):
        row = o_ex + i * stride
        l_hat = 0.0
        if actor_on:
            w_row = o_wa + i * n_actor
            s_i = fw[o_diag + Diag.S * n + i]
            step = dt * (fw[g_eta + i] * s_i)
            if antiwindup and fw[o_sat + i] * s_i > 0.0:
                step = 0.0  # the last τ_i was clipped and this update would push it further
            l_hat, norm2 = _actor_update(fw, w_row, row, nodes, step)
            project(fw, w_row, n_actor, fw[g_wbar + i], math.sqrt(norm2))
        if critic_on:
            J += _critic_regressor(fw, iw, i, row if share else row + n_ax)
        fw[o_diag + Diag.L_HAT * n + i] = l_hat
        fw[o_u + i] = fw[o_u + i] - l_hat
    fw[PtcScalar.J] = J
    iw[PtcHeader.STEP] = iw[PtcHeader.STEP] + 1


ptc_control = njit(cache=True, error_model="numpy")(_ptc_control)
# the same law inlined into ptc_control_checked (a call with seven arrays costs ≈ 0.1 µs)
_ptc_control_inlined = njit(error_model="numpy", inline="always")(_ptc_control)


@njit(cache=True, error_model="numpy", inline="always")
def _surface_and_arguments(
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    q_ref: np.ndarray,
    v_ref: np.ndarray,
    a_ref: np.ndarray,
    fw: np.ndarray,
    iw: np.ndarray,
    stride: int,
) -> None:
    """Errors, delayed errors (ring), s, u_eq + u_rob; the arguments of every exponential."""
    n, nodes, nc = iw[PtcHeader.N], iw[PtcHeader.NODES], iw[PtcHeader.NC]
    size, lag, k = iw[PtcHeader.SIZE], iw[PtcHeader.LAG], iw[PtcHeader.STEP]
    o_gains, o_axis = iw[_OFF + PtcSection.GAINS], iw[_OFF + PtcSection.AXIS]
    o_cc, o_ring = iw[_OFF + PtcSection.CRITIC_CENTRES], iw[_OFF + PtcSection.RING]
    o_ex, o_diag = iw[_OFF + PtcSection.EXP], iw[_OFF + PtcSection.DIAG]
    o_e2, o_u = iw[_OFF + PtcSection.E2], iw[_OFF + PtcSection.U]
    g_k, g_lam = o_gains + PtcGain.K * n, o_gains + PtcGain.LAM * n
    g_mu, g_eps = o_gains + PtcGain.MU * n, o_gains + PtcGain.EPS * n
    g_slope, capped = o_gains + PtcGain.SLOPE * n, iw[PtcHeader.CAP] != 0
    e1_given, actor_on = iw[PtcHeader.E1_GIVEN] != 0, iw[PtcHeader.ACTOR] != 0
    own_critic = iw[PtcHeader.CRITIC] != 0 and iw[PtcHeader.SHARE] == 0
    state_input = iw[PtcHeader.INPUT] == ActorInput.STATE
    a, frac = fw[PtcScalar.A], fw[PtcScalar.FRAC]
    den, den_c = fw[PtcScalar.ACTOR_DEN], fw[PtcScalar.CRITIC_DEN]
    n_ax = 2 * nodes if actor_on else 0
    K0, K0_dot = _delay_gain(t, fw)
    row_now = o_ring + (k % size) * 2 * n  # ring slot (2, n): e1 then e2
    row_a = o_ring + ((k - lag) % size) * 2 * n
    row_b = o_ring + ((k - lag - 1) % size) * 2 * n
    have_a, have_b = k >= lag, k >= lag + 1
    for i in range(n):
        e1 = q_ref[i] if e1_given else q_ref[i] - q[i]
        e2 = v_ref[i] - v[i]
        e1_d = fw[row_a + i] if have_a else 0.0
        e2_d = fw[row_a + n + i] if have_a else 0.0
        if frac != 0.0:
            e1_b = fw[row_b + i] if have_b else 0.0
            e2_b = fw[row_b + n + i] if have_b else 0.0
            e1_d = (1.0 - frac) * e1_d + frac * e1_b
            e2_d = (1.0 - frac) * e2_d + frac * e2_b
        fw[row_now + i] = e1
        fw[row_now + n + i] = e2

        s = e2 + a * e1 + K0 * e1_d
        u_eq = a_ref[i] + a * e2 + K0 * e2_d + K0_dot * e1_d
        s2 = s * s
        exponent = fw[g_lam + i] * s2 / (1.0 + fw[g_mu + i] * s2)
        u_rob = fw[g_k + i] * abs(s) ** exponent * clip_unit(s / fw[g_eps + i])
        if capped:  # |u_rob| ≤ κ_max |s| (an inf κ_max gives inf or nan: no cap)
            bound = fw[g_slope + i] * abs(s)
            if abs(u_rob) > bound:
                u_rob = bound if u_rob > 0.0 else -bound
        fw[o_diag + Diag.E1 * n + i] = e1
        fw[o_diag + Diag.S * n + i] = s
        fw[o_e2 + i] = e2
        fw[o_u + i] = u_eq + u_rob

        row = o_ex + i * stride
        if actor_on:
            z0 = q[i] if state_input else e1
            z1 = v[i] if state_input else e2
            for j in range(nodes):
                g = fw[U(o_axis + j)]
                d0, d1 = z0 - g, z1 - g
                fw[U(row + j)] = -(d0 * d0) / den
                fw[U(row + nodes + j)] = -(d1 * d1) / den
        if own_critic:
            for j in range(nc):
                d = e1 - fw[U(o_cc + j)]
                fw[U(row + n_ax + j)] = -d * d / den_c


@njit(cache=True, error_model="numpy", fastmath={"reassoc"})
def _actor_update(
    fw: np.ndarray, w_row: int, ex_row: int, nodes: int, step: float
) -> tuple[float, float]:
    """W ← W - step ψ over one joint's nodes² weights, ψ_jk = ex[j] · ex[nodes + k] (the
    exponentials at ``ex_row``); returns (l̂ = W_oldᵀψ, ‖W_new‖²).

    ``fastmath={"reassoc"}`` lets LLVM reorder the two sums and vectorise them (what the old
    hand-unrolled 8-lane sums did): serial sums made the kernel ~20 % slower (Panda,
    chain:16). Not ``inline="always"``: numba's inlining would compile the body with the
    caller's flags and drop this one.
    """
    l_hat = 0.0
    norm2 = 0.0
    for j in range(nodes):
        ex0 = fw[U(ex_row + j)]
        w_lo = w_row + j * nodes
        for c in range(nodes):
            psi = ex0 * fw[U(ex_row + nodes + c)]
            w_old = fw[U(w_lo + c)]
            w_new = w_old - step * psi
            fw[U(w_lo + c)] = w_new
            l_hat += w_old * psi
            norm2 += w_new * w_new
    return l_hat, norm2


@njit(cache=True, error_model="numpy", inline="always")
def _critic_regressor(fw: np.ndarray, iw: np.ndarray, i: int, phi_lo: int) -> float:
    """Joint i's Critic terms that do not need τ (docs/algorithm.md §4); returns Ĵ_i = wᵀφ.

        φ_j = exp(-(e1 - c_j)² / (2σ²)),  φ'_j = -(e1 - c_j) / σ² φ_j,  Ω = φ' e2 - φ / γ_d
        stores Ω, wᵀΩ and ΩᵀΩ (weights before this step's update).

    φ is read at fw[phi_lo...]: the Critic's own exponentials, or the Actor's e1-axis row
    when the Critic's centres and width equal the Actor's (``PtcHeader.SHARE``).
    """
    n, nc = iw[PtcHeader.N], iw[PtcHeader.NC]
    o_cc, o_wc = iw[_OFF + PtcSection.CRITIC_CENTRES], iw[_OFF + PtcSection.CRITIC_W]
    o_om, o_sums = iw[_OFF + PtcSection.OMEGA], iw[_OFF + PtcSection.CRITIC_SUMS]
    o_diag = iw[_OFF + PtcSection.DIAG]
    w2, gamma_d = fw[PtcScalar.CRITIC_W2], fw[PtcScalar.GAMMA_D]
    e1, e2 = fw[o_diag + Diag.E1 * n + i], fw[iw[_OFF + PtcSection.E2] + i]
    w_row, om_row = o_wc + i * nc, o_om + i * nc
    J = 0.0
    w_omega = 0.0  # wᵀΩ
    omega2 = 0.0  # ΩᵀΩ
    for j in range(nc):
        d = e1 - fw[U(o_cc + j)]
        phi = fw[U(phi_lo + j)]
        w = fw[U(w_row + j)]
        om = -d / w2 * phi * e2 - phi / gamma_d
        fw[U(om_row + j)] = om
        J += w * phi
        w_omega += w * om
        omega2 += om * om
    fw[o_sums + i] = w_omega
    fw[o_sums + n + i] = omega2
    return J


@njit(cache=True, error_model="numpy")
def ptc_saturate(tau: np.ndarray, fw: np.ndarray) -> None:
    """Clip τ in place to ±τ_lim (``PtcGain.TAU_LIM``) and record the sign σ_i of each
    clipping (+1 above, -1 below, 0 inside) for the next step's anti-windup."""
    iw = fw[PTC_INT_AT : PTC_INT_AT + PTC_INT_LEN].view(np.int64)
    n = iw[PtcHeader.N]
    g_lim = iw[_OFF + PtcSection.GAINS] + PtcGain.TAU_LIM * n
    o_sat = iw[_OFF + PtcSection.SAT]
    for i in range(n):
        lim = fw[g_lim + i]
        x = tau[i]
        if x > lim:
            tau[i] = lim
            fw[o_sat + i] = 1.0
        elif x < -lim:
            tau[i] = -lim
            fw[o_sat + i] = -1.0
        else:
            fw[o_sat + i] = 0.0


@njit(cache=True, error_model="numpy")
def ptc_saturate_critic(tau: np.ndarray, fw: np.ndarray) -> None:
    """:func:`ptc_saturate`, then :func:`ptc_critic` on the clipped τ."""
    ptc_saturate(tau, fw)
    ptc_critic(tau, fw)


@njit(cache=True, error_model="numpy")
def ptc_critic(tau: np.ndarray, fw: np.ndarray) -> None:
    """The Critic update once τ is known (Ω, wᵀΩ, ΩᵀΩ come from :func:`ptc_control`):

    r = Q e1² + R τ²,  ε = r + wᵀΩ  (the Bellman residual),
    w ← w - dt η_c ε Ω / (1 + ΩᵀΩ),  then ‖w‖ ≤ W̄
    """
    iw = fw[PTC_INT_AT : PTC_INT_AT + PTC_INT_LEN].view(np.int64)
    n, nc = iw[PtcHeader.N], iw[PtcHeader.NC]
    o_gains, o_wc = iw[_OFF + PtcSection.GAINS], iw[_OFF + PtcSection.CRITIC_W]
    o_om, o_sums = iw[_OFF + PtcSection.OMEGA], iw[_OFF + PtcSection.CRITIC_SUMS]
    o_diag = iw[_OFF + PtcSection.DIAG]
    g_q, g_r = o_gains + PtcGain.Q * n, o_gains + PtcGain.R * n
    g_wbar = o_gains + PtcGain.W_BAR * n
    dt, eta = fw[PtcScalar.DT], fw[PtcScalar.ETA_C]
    for i in range(n):
        e1 = fw[o_diag + Diag.E1 * n + i]
        eps = fw[g_q + i] * e1 * e1 + fw[g_r + i] * tau[i] * tau[i] + fw[o_sums + i]
        step = dt * (eta * eps / (1.0 + fw[o_sums + n + i]))
        w_row, om_row = o_wc + i * nc, o_om + i * nc
        norm2 = 0.0
        for j in range(nc):
            w_new = fw[U(w_row + j)] - step * fw[U(om_row + j)]
            fw[U(w_row + j)] = w_new
            norm2 += w_new * w_new
        project(fw, w_row, nc, fw[g_wbar + i], math.sqrt(norm2))
        fw[o_diag + Diag.BELLMAN * n + i] = eps


class PTCWorkspace:
    """The buffer fw of one compiled PTC-RLC controller, with named views into it.

    Args:
        gains: (len(PtcGain), n) per-joint k, λ, μ, ϵ, η_a, W̄, Q, R, κ_max, τ_lim.
        actor_axis: (nodes,) the Actor grid axis g: centres (g_j, g_k), index j·nodes + k
            (the order of :func:`ptc_ndof.laws.rbf.grid_centres`).
        critic_centres: (Nc,) Critic RBF centres on e1_i.
        lag: L = floor(h / dt); the ring holds L + 2 samples.
        scalars: the values of the PtcScalar slots (FRAC: h / dt - L; J need not be given).
        actor: run the Actor (False: l̂ ≡ 0, the Baseline).
        critic: run the Critic.
        input_map: the Actor's input map.
        e1_given: the caller computes e1 = q_ref ⊖ q itself (continuous joints).
        antiwindup: freeze the Actor's update on clipped joints (with a finite τ_lim).
        nq: configuration size for the step guard (default n: no continuous joints).

    The last section is the step guard (``guard``: its offset): it backs up Ĵ, the step
    counter and the run state (weights, diagnostics, clipping signs).
    When the Critic's centres and width equal the Actor's e1 axis (the defaults: 5 nodes on
    [-1, 1], width 0.4 for both), the Critic reuses the Actor's exponentials.
    """

    def __init__(
        self,
        gains: np.ndarray,
        actor_axis: np.ndarray,
        critic_centres: np.ndarray,
        lag: int,
        scalars: dict[PtcScalar, float],
        *,
        actor: bool,
        critic: bool,
        input_map: ActorInput,
        e1_given: bool,
        antiwindup: bool = True,
        nq: int | None = None,
    ) -> None:
        n = gains.shape[1]
        nodes, n_critic = actor_axis.shape[0], critic_centres.shape[0]
        share = (
            actor
            and critic
            and input_map == ActorInput.ERRORS
            and np.array_equal(actor_axis, critic_centres)
            and scalars[PtcScalar.ACTOR_DEN] == scalars[PtcScalar.CRITIC_DEN]
        )
        self.n = n
        self.offsets = ptc_layout(n, nodes, n_critic, lag + 2)
        self.fw = np.zeros(self.offsets[PtcSection.END])
        header = {
            PtcHeader.N: n,
            PtcHeader.NODES: nodes,
            PtcHeader.NA: nodes * nodes,
            PtcHeader.NC: n_critic,
            PtcHeader.SIZE: lag + 2,
            PtcHeader.LAG: lag,
            PtcHeader.ACTOR: actor,
            PtcHeader.CRITIC: critic,
            PtcHeader.INPUT: input_map,
            PtcHeader.E1_GIVEN: e1_given,
            PtcHeader.SHARE: share,
            PtcHeader.CAP: bool(np.any(np.isfinite(gains[PtcGain.SLOPE]))),
            PtcHeader.LIMIT: bool(np.any(np.isfinite(gains[PtcGain.TAU_LIM]))),
            PtcHeader.ANTIWINDUP: antiwindup,
        }
        self._bind()
        for word, value in header.items():
            self.iw[word] = int(value)
        for section, offset in self.offsets.items():
            self.iw[PtcHeader.OFFSETS + section] = offset
        for slot, value in scalars.items():
            self.fw[slot] = value
        self.gains[:] = gains
        self.actor_axis[:] = actor_axis
        self.critic_centres[:] = critic_centres
        init_guard(
            self.fw,
            self.guard,
            dt=scalars[PtcScalar.DT],
            nq=n if nq is None else nq,
            nv=n,
            state=(self.offsets[PtcSection.ACTOR_W], self.offsets[PtcSection.EXP]),
            header=PTC_HEAD,
        )

    @property
    def guard(self) -> int:
        """Offset of the step guard in fw."""
        return self.offsets[PtcSection.GUARD]

    def _bind(self) -> None:
        """Named views of fw (rebuilt after unpickling: views do not survive it)."""
        fw, n = self.fw, self.n
        self.iw = fw[PTC_INT_AT : PTC_INT_AT + PTC_INT_LEN].view(np.int64)
        sections = list(PtcSection)

        def view(section: PtcSection, *shape: int) -> np.ndarray:
            lo, hi = self.offsets[section], self.offsets[sections[section + 1]]
            return fw[lo:hi].reshape(shape) if shape else fw[lo:hi]

        nodes = self.offsets[PtcSection.CRITIC_CENTRES] - self.offsets[PtcSection.AXIS]
        n_critic = self.offsets[PtcSection.RING] - self.offsets[PtcSection.CRITIC_CENTRES]
        self.gains = view(PtcSection.GAINS, len(PtcGain), n)
        self.actor_axis = view(PtcSection.AXIS)
        self.critic_centres = view(PtcSection.CRITIC_CENTRES)
        self.ring = view(PtcSection.RING, -1, 2, n)
        self.W = view(PtcSection.ACTOR_W, n, nodes * nodes)
        self.w = view(PtcSection.CRITIC_W, n, n_critic)
        self.diagnostics = view(PtcSection.DIAG, len(Diag), n)
        self.e2 = view(PtcSection.E2)
        self.u = view(PtcSection.U)

    def __getstate__(self) -> dict[str, object]:
        return {"fw": self.fw, "n": self.n, "offsets": self.offsets}

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    @property
    def limited(self) -> bool:
        """The controller clips its own torque (a finite τ_lim on some joint)."""
        return bool(self.iw[PtcHeader.LIMIT])

    @property
    def step_count(self) -> int:
        """Steps taken since the last reset (the ring's write position)."""
        return int(self.iw[PtcHeader.STEP])

    @property
    def J_hat(self) -> float:
        """Critic estimate Ĵ of the last step."""
        return float(self.fw[PtcScalar.J])

    def reset(self) -> None:
        """Zero the history, weights, diagnostics, scratch, Ĵ and the step counter; the guard
        accepts any first t."""
        self.fw[self.offsets[PtcSection.RING] : self.guard] = 0.0
        self.fw[PtcScalar.J] = 0.0
        self.iw[PtcHeader.STEP] = 0
        reset_guard(self.fw, self.guard)

    def warm_up(self) -> None:
        """Compile (or load from the cache) both kernels on a scratch copy of the workspace."""
        fw = self.fw.copy()
        z = np.zeros(self.n)
        ptc_control(0.0, z, z, z, z, z, fw)
        ptc_critic(z, fw)
        if self.limited:
            ptc_saturate_critic(z.copy(), fw)
