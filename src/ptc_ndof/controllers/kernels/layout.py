"""Memory layouts of the compiled controllers' workspaces, each defined once as IntEnums.

A compiled controller keeps all its numbers in one float64 array ``fw`` (one array to pass
keeps numba's per-call argument handling, ≈ 0.1 µs an array, small). Its parts, in order:

    PTC-RLC / Baseline:  [PtcScalar] [int64 words: PtcHeader, then one offset per PtcSection]
                         [the sections of :func:`ptc_layout`, the step guard last]
    NTSMC:               [NtsmcScalar] [int64 words: NtsmcHeader]
                         [gains (len(NtsmcGain), n)] [diagnostics (len(Diag), n)] [u (n,)]

Every workspace ends with the step guard of the checked ``Controller.step``
(:class:`Guard`, :mod:`ptc_ndof.controllers.kernels.guard`): its slots, then a backup of the
law's mutable words, so a refused step leaves the state as it was.

The int64 words are read through a view, ``iw = fw[INT_AT : INT_AT + length].view(np.int64)``.
Per-joint blocks are (rows, n), row r of a block at ``offset + r * n``; the rows are named by
:class:`PtcGain`, :class:`NtsmcGain` and :class:`Diag`. numba reads IntEnum members as
compile-time constants.

This module does not import numba: :mod:`ptc_ndof.controllers.base` takes :class:`Diag` (the
rows of ``Controller.diagnostics``) from here.
"""

from __future__ import annotations

from enum import IntEnum


class Diag(IntEnum):
    """Rows of ``Controller.diagnostics`` (len(Diag), n), also a block of each workspace."""

    E1 = 0
    S = 1
    L_HAT = 2
    BELLMAN = 3


class ActorInput(IntEnum):
    """The Actor's input map: z = [e1, e2] or z = [q, v]."""

    ERRORS = 0
    STATE = 1


# --- the step guard --------------------------------------------------------------------------


class Guard(IntEnum):
    """float64 slots of the step guard, at the end of a workspace (after its law's sections).

    The law's mutable words are fw[A_LO : A_HI] (header words: counters, Ĵ) and fw[LO : HI]
    (weights, integrals, estimates, diagnostics); the guard copies them to BACKUP before the
    law runs and checks fw[LO : HI] finite after it. Integers are stored as floats (exact
    below 2⁵³).
    """

    T_LAST = 0  # s, t of the last accepted checked step
    STARTED = 1  # 1 once a checked step was accepted since the reset (any first t before)
    T_NEXT = 2  # s, t of the step in progress (becomes T_LAST when its result is finite)
    BUSY = 3  # 1 from the checks of a checked step until it returns or is rolled back
    T_PREV = 4  # T_LAST and STARTED before the step in progress (for a roll-back)
    STARTED_PREV = 5
    DT = 6  # s, control period
    LIMIT = 7  # largest |input| accepted
    NQ = 8
    NV = 9
    A_LO = 10
    A_HI = 11
    LO = 12
    HI = 13
    BACKUP = 14  # offset of the backup, (A_HI - A_LO) + (HI - LO) slots


GUARD_LEN = len(Guard)


U_LIMIT = 1e100
"""Largest |u| a guarded kernel hands to ``pin.rnea``: with |v| ≤ 1e9 it keeps
τ = rnea0(q, v, u) finite for any model with inertias below 1e100."""


class Status(IntEnum):
    """What a guarded kernel returns (0: the step was taken)."""

    OK = 0
    TYPE = 1  # an argument is not a writable C-contiguous float64 1-D array (numba refused it)
    SHAPE = 2  # an array has the wrong length
    VALUE = 3  # NaN, inf or a magnitude above Guard.LIMIT
    TIME = 4  # t is not finite or not the last t + dt
    RESULT = 5  # the law produced a non-finite torque or state (the state is restored)
    BUSY = 6  # another thread's checked step on this workspace is in progress


def guard_length(header_words: int, state_words: int) -> int:
    """Slots of a guard backing up that many header and state words: its own, the backup."""
    return GUARD_LEN + header_words + state_words


# --- PTC-RLC / Baseline ----------------------------------------------------------------------


class PtcScalar(IntEnum):
    """float64 slots at the start of a PTC workspace."""

    A = 0  # 1/s, surface rate a
    DT = 1  # s, control period
    H = 2  # s, delay h = Tc / 3
    WIN_LO = 3  # the (2h, 3h) window where K0 ≠ 0
    WIN_HI = 4
    MB = 5  # bump sharpness M
    LOG_W = 6  # log W of the delay gain
    FRAC = 7  # fractional part f of h / dt (linear interpolation in the ring)
    ACTOR_DEN = 8  # 2 ω² of the Actor's Gaussians
    CRITIC_W2 = 9  # σ² of the Critic's Gaussians
    CRITIC_DEN = 10  # 2 σ²
    ETA_C = 11  # Critic learning rate
    GAMMA_D = 12  # s, Critic discount time constant
    J = 13  # output: Ĵ of the last step


class PtcHeader(IntEnum):
    """int64 words of a PTC workspace (from ``PTC_INT_AT``); OFFSETS is the first of the
    len(PtcSection) section offsets."""

    N = 0  # joints
    NODES = 1  # Actor grid nodes per axis
    NA = 2  # Actor weights per joint, nodes²
    NC = 3  # Critic centres
    SIZE = 4  # ring slots, LAG + 2
    LAG = 5  # L = floor(h / dt)
    STEP = 6  # steps since reset (the ring's write position)
    ACTOR = 7  # flags (0 / 1)
    CRITIC = 8
    INPUT = 9  # an ActorInput
    E1_GIVEN = 10  # the caller passes e1 = q_ref ⊖ q in q_ref's place (continuous joints)
    SHARE = 11  # the Critic's φ(e1) is the Actor's e1-axis row (same centres and width)
    CAP = 12  # |u_rob| ≤ reach_slope |s| (PtcGain.SLOPE) is applied
    LIMIT = 13  # τ is clipped to ±PtcGain.TAU_LIM (ptc_saturate)
    ANTIWINDUP = 14  # the Actor's update is frozen on joints whose last τ was clipped
    OFFSETS = 15


class PtcSection(IntEnum):
    """Sections of a PTC workspace, in memory order (END: the total length)."""

    GAINS = 0  # (len(PtcGain), n)
    AXIS = 1  # (nodes,) the Actor grid axis g: centres (g_j, g_k) at index j·nodes + k
    CRITIC_CENTRES = 2  # (Nc,)
    RING = 3  # (SIZE, 2, n): e1 then e2 of past steps
    # the run state, ACTOR_W .. SAT: what the step guard backs up and checks finite
    ACTOR_W = 4  # (n, nodes²)
    CRITIC_W = 5  # (n, Nc)
    DIAG = 6  # (len(Diag), n)
    SAT = 7  # (n,) sign of the clipping of the last τ (+1 / -1 / 0), for the anti-windup
    # scratch of one step
    EXP = 8  # (n, row): the step's exponentials, per joint [e1 axis, e2 axis][Critic's own]
    OMEGA = 9  # (n, Nc) the Critic regressor Ω of the step
    CRITIC_SUMS = 10  # (2, n): wᵀΩ, ΩᵀΩ
    E2 = 11  # (n,)
    U = 12  # (n,) the desired acceleration handed to rnea
    GUARD = 13  # the step guard (Guard): backs up Ĵ, the step counter and the run state
    END = 14


class PtcGain(IntEnum):
    """Rows of the per-joint gain block."""

    K = 0
    LAM = 1
    MU = 2
    EPS = 3
    ETA_A = 4
    W_BAR = 5  # weight-norm bound W̄
    Q = 6
    R = 7
    SLOPE = 8  # 1/s, cap of the reaching term's slope |u_rob| / |s| (inf: the paper's law)
    TAU_LIM = 9  # N·m, the controller's own torque limit (inf: none)


PTC_INT_AT = len(PtcScalar)
PTC_INT_LEN = PtcHeader.OFFSETS + len(PtcSection)
PTC_DATA_AT = PTC_INT_AT + PTC_INT_LEN
PTC_HEAD = (PtcScalar.J, PTC_INT_AT + PtcHeader.STEP + 1)
"""The header words a step changes, fw[PTC_HEAD[0] : PTC_HEAD[1]]: Ĵ, the int words up to the
step counter (the guard backs them up)."""


def ptc_layout(n: int, nodes: int, n_critic: int, size: int) -> dict[PtcSection, int]:
    """Offset into fw of each section (END: the total length)."""
    sizes = {
        PtcSection.GAINS: len(PtcGain) * n,
        PtcSection.AXIS: nodes,
        PtcSection.CRITIC_CENTRES: n_critic,
        PtcSection.RING: size * 2 * n,
        PtcSection.ACTOR_W: n * nodes * nodes,
        PtcSection.CRITIC_W: n * n_critic,
        PtcSection.EXP: n * (2 * nodes + n_critic),
        PtcSection.OMEGA: n * n_critic,
        PtcSection.CRITIC_SUMS: 2 * n,
        PtcSection.DIAG: len(Diag) * n,
        PtcSection.E2: n,
        PtcSection.U: n,
        PtcSection.SAT: n,
    }
    offsets, at = {}, PTC_DATA_AT
    for section in PtcSection:
        offsets[section] = at
        if section == PtcSection.GUARD:
            lo, hi = offsets[PtcSection.ACTOR_W], offsets[PtcSection.EXP]
            sizes[section] = guard_length(PTC_HEAD[1] - PTC_HEAD[0], hi - lo)
        at += sizes.get(section, 0)
    return offsets


# --- NTSMC -----------------------------------------------------------------------------------


class NtsmcScalar(IntEnum):
    """float64 slots at the start of an NTSMC workspace."""

    GAMMA = 0  # terminal exponent γ
    GAMMA2 = 1  # 2 - γ
    PHI = 2  # boundary layer φ (0: sign switching)


class NtsmcHeader(IntEnum):
    """int64 words of an NTSMC workspace (from ``NTSMC_INT_AT``)."""

    N = 0
    E1_GIVEN = 1


class NtsmcGain(IntEnum):
    """Rows of the per-joint gain block."""

    ALPHA = 0
    BETA = 1
    K1 = 2
    K2 = 3
    COEF = 4  # α / (β γ)


# Lengths as plain ints: numba cannot take len() of an IntEnum class inside a kernel.
N_DIAG = len(Diag)
NTSMC_INT_AT = len(NtsmcScalar)
NTSMC_INT_LEN = len(NtsmcHeader)
NTSMC_N_GAINS = len(NtsmcGain)
NTSMC_GAINS_AT = NTSMC_INT_AT + NTSMC_INT_LEN


def ntsmc_layout(n: int) -> tuple[int, int, int, int]:
    """Offsets into fw of the gains, the diagnostics, u, and the total length."""
    diag = NTSMC_GAINS_AT + len(NtsmcGain) * n
    u = diag + len(Diag) * n
    return NTSMC_GAINS_AT, diag, u, u + n


# --- the rivals: CT-PID, PT-SMC, Slotine–Li ---------------------------------------------------
# Their workspaces keep every number, counts and flags too, as float64 (exact below 2⁵³):
# [slots] [per-joint gains (rows, n)] [sections...] [the step guard].


class CtpidSlot(IntEnum):
    """Leading slots of a CT-PID workspace."""

    N = 0
    E1_GIVEN = 1
    LIMITED = 2  # a torque limit is set: conditional integration and clipping
    DT = 3


class CtpidGain(IntEnum):
    """Rows of the CT-PID gain block."""

    KP = 0
    KI = 1
    KD = 2
    I_LIM = 3  # rad·s, |z| bound (inf: none)
    TAU_LIM = 4  # N·m (inf: none)


def ctpid_layout(n: int) -> tuple[int, int, int, int, int]:
    """Offsets of the gains, the diagnostics, the integral z, u, and the guard."""
    gains = len(CtpidSlot)
    diag = gains + len(CtpidGain) * n
    z = diag + len(Diag) * n
    u = z + n
    return gains, diag, z, u, u + n


class PtsmcSlot(IntEnum):
    """Leading slots of a PT-SMC workspace."""

    N = 0
    E1_GIVEN = 1
    RATE = 2  # 1/s, 1 / (p Tc)
    P = 3
    ONE_MINUS_P = 4
    PHI = 5  # boundary layer φ (0: sign switching)
    PHI_NEG_P = 6  # φ^(-p), the slope of the linear core inside the layer


class PtsmcGain(IntEnum):
    """Rows of the PT-SMC gain block."""

    LAM = 0
    K = 1


def ptsmc_layout(n: int) -> tuple[int, int, int, int]:
    """Offsets of the gains, the diagnostics, u, and the guard."""
    gains = len(PtsmcSlot)
    diag = gains + len(PtsmcGain) * n
    u = diag + len(Diag) * n
    return gains, diag, u, u + n


class SlSlot(IntEnum):
    """Leading slots of a Slotine–Li workspace (:mod:`ptc_ndof.controllers.kernels.slotine_li`)."""

    N = 0  # nv = the number of (one-DOF) joints
    NP = 1  # parameters: 10 per body, then 2 n friction coefficients if FRICTION
    E1_GIVEN = 2
    ADAPT = 3  # Γ ≠ 0: θ̂ is integrated (else the torque of θ̂(0), no adjoint pass)
    FRICTION = 4
    EPS = 5  # rad/s, ε of the smoothed Coulomb column tanh(v / ε)
    DT = 6
    NORM = 7  # 1: project θ̂ back onto ‖θ̂ - θ̂(0)‖ ≤ RADIUS
    RADIUS = 8


class SlJoint(IntEnum):
    """One joint's row of the kinematic table: where it hangs and how it moves."""

    PARENT = 0  # the parent joint (0: the base)
    PRISMATIC = 1  # 0: revolute, 1: prismatic
    UNBOUNDED = 2  # 1: a continuous joint, q = (cos θ, sin θ)
    IQ = 3
    IV = 4
    AXIS = 5  # (3,) unit axis in the joint frame
    R = 8  # (3, 3) row-major rotation of the joint placement (parent frame ← joint frame)
    P = 17  # (3,) translation of the joint placement
    WIDTH = 20


class SlScratch(IntEnum):
    """One joint's row of the step's scratch: its placement now and its spatial vectors
    (motion: linear then angular; force: force then moment), in the joint frame."""

    R = 0  # (3, 3) liMi rotation
    P = 9  # (3,) liMi translation
    V1 = 12  # body velocity of the first polarisation point, x1 = (v + v_r/4)/√2
    V2 = 18  # of the second, x2 = v - v_r/4
    W = 24  # of the sliding variable s (the adjoint pass)
    A1 = 30  # body accelerations of the two points (with gravity)
    A2 = 36
    F = 42  # 2 f1 - f2, then the subtree's sum
    WIDTH = 48


SL_SECTIONS = ("gains", "gravity", "joints", "theta0", "gamma", "theta", "diag", "dof", "temp")
"""The Slotine–Li sections in memory order, then the per-joint scratch and the guard."""


def sl_layout(n: int, n_params: int) -> dict[str, int]:
    """Offsets of the Slotine–Li sections (``guard``: the step guard)."""
    sizes = {
        "gains": 2 * n,  # Λ, K_D
        "gravity": 6,  # a0 = -g, a spatial motion
        "joints": SlJoint.WIDTH * n,
        "theta0": n_params,
        "gamma": n_params,
        "theta": n_params,  # θ̂: the run state, with the diagnostics after it
        "diag": len(Diag) * n,
        "dof": 4 * n,  # per velocity index: x1, a_r / 2, x2, s
        "temp": 10,  # one body's Yᵀs
        "scratch": SlScratch.WIDTH * n,
    }
    offsets, at = {}, len(SlSlot)
    for name, size in sizes.items():
        offsets[name] = at
        at += size
    offsets["guard"] = at
    return offsets
