"""Designed starting gains and search ranges for every controller class, from a built World.

A search (``ptc_ndof.tune``) only searches: what it searches, where it starts and how far it
looks come from here, from three numbers of the world: the lumped-uncertainty bound δ
(:func:`~ptc_ndof.design.bound.uncertainty_bound`, rad/s² per joint, δ̄ its largest entry),
the acceleration ratio c (:func:`~ptc_ndof.design.bound.acceleration_ratio`) and the control
period dt. Every gain is searched as one number for every joint (log-scaled).

- **PTC-RLC / Baseline** (reaching law + Actor): the start is
  :func:`~ptc_ndof.design.gains.suggest_gains` of the world (the largest joint's value); k and
  ϵ ×/÷ 10, λ ÷ 2 to × 4, μ ÷ 10 to × 3, a ×/÷ 3, with the Actor η_a ×/÷ 100 and W̄ ×/÷ 10.
- **PT-SMC** (predefined-time reaching law + switching term k sat(σ/φ)): k from δ̄ (its
  switching gain must exceed the uncertainty) to 20 δ̄, start 1.2 δ̄; the boundary layer φ
  starts where one control period keeps c dt k/φ = ρ = 0.5 (no sign change of σ in a step)
  and spans ×/÷ 10; Λ from 1 1/s to the sampled-loop limit ω_max = 1 / (10 dt) (ten samples
  a time constant: 100 1/s at 1 kHz), starting a decade below the layer's rate c k/φ (50 1/s
  at 1 kHz).
- **NTSMC**: k2 (switching) as PT-SMC's k; k1 and α ×/÷ 10 around the paper's 30 and 10; the
  boundary layer φ from 1e-3 to 1 (start 0.05; the class default 0, true sign switching,
  stays the default row).
- **CT-PD, CT-PID**: the closed loop's poles, not the gains. With B ≈ c I the error obeys
  e'' + c kd e' + c kp e = ..., so CT-PD searches the natural frequency ω (1 rad/s to ω_max)
  and damping ratio ζ (0.3 to 3): kp = ω²/c, kd = 2ζω/c. CT-PID places
  (s + αω)(s² + 2ζωs + ω²): kd = (2ζ + α)ω/c, kp = (1 + 2ζα)ω²/c, ki = αω³/c, α from 0.05
  (a slow integral) to 10 (the defaults' 100/200/20 put the real pole 9× beyond the pair).
  The start is the class defaults' own poles.
- **Slotine–Li**: Λ (1 1/s to ω_max), K_D (``kd`` in mass units, 1/s: the loop's s' ≈ -c kd s,
  from 1 to ω_max / c) and Γ (relative, ×/÷ 100 around 1). Γ = 0 (no adaptation) is the
  ablation, not a point of the log range.

:func:`search_design` returns a :class:`SearchDesign`: the searched quantities with their
starts and ranges and, for CT-PD and CT-PID, the map from (ω, ζ[, α]) to the gains.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.controllers import CTPD, CTPID, NTSMC, PTCRLC, PTSMC, SlotineLi
from ptc_ndof.design.bound import acceleration_ratio, uncertainty_bound
from ptc_ndof.design.gains import suggest_gains
from ptc_ndof.errors import ParameterError, PtcError

if TYPE_CHECKING:
    from ptc_ndof.controllers import Controller
    from ptc_ndof.simulation.world import World

__all__ = ["DESIGNS", "ModalPD", "ModalPID", "SearchDesign", "Searched", "search_design"]

MARGIN = 1.2
"""Safety factor of a switching gain over the bound δ̄."""
RHO = 0.5
"""Largest per-step contraction c dt k/φ of a boundary layer (as suggest_gains' rho)."""


@dataclass(frozen=True)
class Searched:
    """One searched quantity: the designed start and the range [low, high]."""

    start: float
    low: float
    high: float
    log: bool = True


@dataclass(frozen=True)
class ModalPD:
    """(ω, ζ) → CT-PD gains for an acceleration ratio c: kp = ω²/c, kd = 2ζω/c."""

    c: float
    targets: tuple[str, ...] = ("kp", "kd")

    def __call__(self, values: Mapping[str, float]) -> dict[str, float]:
        omega, zeta = float(values["omega"]), float(values["zeta"])
        return {"kp": omega**2 / self.c, "kd": 2.0 * zeta * omega / self.c}

    def poles(self, params: Any) -> dict[str, float]:
        """(ω, ζ) of a CT-PD parameter set (its largest joint)."""
        kp, kd = _top(params.kp), _top(params.kd)
        omega = math.sqrt(max(self.c * kp, 1e-12))
        return {"omega": omega, "zeta": self.c * kd / (2.0 * omega)}


@dataclass(frozen=True)
class ModalPID:
    """(ω, ζ, α) → CT-PID gains placing (s + αω)(s² + 2ζωs + ω²) for a ratio c."""

    c: float
    targets: tuple[str, ...] = ("kp", "ki", "kd")

    def __call__(self, values: Mapping[str, float]) -> dict[str, float]:
        w, z, a = float(values["omega"]), float(values["zeta"]), float(values["alpha"])
        return {
            "kp": (1.0 + 2.0 * z * a) * w**2 / self.c,
            "ki": a * w**3 / self.c,
            "kd": (2.0 * z + a) * w / self.c,
        }

    def poles(self, params: Any) -> dict[str, float]:
        """(ω, ζ, α) of a CT-PID parameter set: the roots of s³ + c kd s² + c kp s + c ki,
        the slowest real one as -αω, the other two as the pair."""
        c = self.c
        roots = np.roots([1.0, c * _top(params.kd), c * _top(params.kp), c * _top(params.ki)])
        real = [i for i, r in enumerate(roots) if abs(r.imag) < 1e-9 * max(1.0, abs(r))]
        slow = min(real or range(3), key=lambda i: abs(roots[i]))
        pair = np.delete(roots, slow)
        omega = math.sqrt(abs(float((pair[0] * pair[1]).real)))
        zeta = -float((pair[0] + pair[1]).real) / (2.0 * omega)
        return {"omega": omega, "zeta": zeta, "alpha": abs(float(roots[slow].real)) / omega}


Transform = Callable[[Mapping[str, float]], dict[str, float]]


@dataclass(frozen=True)
class SearchDesign:
    """What a search of one controller on one world explores.

    Attributes:
        quantities: Searched name → :class:`Searched` (start and range).
        transform: Searched values → controller parameters (None: the names are the
            controller's parameters), e.g. :class:`ModalPD`.
        direct: The same search over the controller's own parameters (``transform``'s
            targets), used when the user sets one of them.
    """

    quantities: dict[str, Searched]
    transform: Transform | None = None
    direct: dict[str, Searched] = field(default_factory=dict)

    def params(self, values: Mapping[str, float]) -> dict[str, Any]:
        """The controller parameters of searched ``values``."""
        return dict(values) if self.transform is None else self.transform(values)

    @property
    def start(self) -> dict[str, float]:
        """The designed start by searched name."""
        return {name: q.start for name, q in self.quantities.items()}


def _top(value: Any) -> float:
    return float(np.max(np.asarray(value, dtype=float)))


def _around(start: float, down: float, up: float) -> Searched:
    return Searched(start, start / down, start * up)


def _omega_max(dt: float) -> float:
    """rad/s (1/s), the fastest loop rate a period dt carries: ten samples a time constant."""
    return 1.0 / (10.0 * dt)


@dataclass(frozen=True)
class WorldNumbers:
    """δ̄ (rad/s², the largest joint's bound), c and dt of a world."""

    delta: float
    c: float
    dt: float

    @classmethod
    def of(cls, world: World) -> WorldNumbers:
        delta = np.asarray(uncertainty_bound(world), dtype=float)
        return cls(float(np.max(delta)), acceleration_ratio(world), float(world.dt))


def _ptc(world: World, params: Any) -> SearchDesign:
    actor = bool(params.actor)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gains: Mapping[str, Any] = suggest_gains(scenario=world, actor=actor)
    except PtcError:
        gains = {}
    factors = {"k": (10, 10), "lam": (2, 4), "mu": (10, 3), "eps": (10, 10), "a": (3, 3)}
    if actor:
        factors.update(eta_a=(100, 100), W_bar=(10, 10))
    return SearchDesign(
        {
            name: _around(_top(gains.get(name, getattr(params, name))), down, up)
            for name, (down, up) in factors.items()
        }
    )


def _switching(numbers: WorldNumbers) -> Searched:
    """A switching gain above the bound: [δ̄, 20 δ̄], start 1.2 δ̄."""
    bound = max(numbers.delta, 1e-6)
    return Searched(MARGIN * bound, bound, 20.0 * bound)


def _ptsmc(world: World, params: Any) -> SearchDesign:
    numbers = WorldNumbers.of(world)
    k = _switching(numbers)
    phi = max(float(params.boundary_layer), numbers.c * numbers.dt * k.start / RHO)
    # σ settles at the layer's rate c k/φ; e1 follows at Λ, a decade slower
    w_max = _omega_max(numbers.dt)
    lam = Searched(min(w_max, numbers.c * k.start / phi / 10.0), 1.0, w_max)
    return SearchDesign({"lam": lam, "k": k, "boundary_layer": _around(phi, 10, 10)})


def _ntsmc(world: World, params: Any) -> SearchDesign:
    numbers = WorldNumbers.of(world)
    return SearchDesign(
        {
            "alpha": _around(_top(params.alpha), 10, 10),
            "k1": _around(_top(params.k1), 10, 10),
            "k2": _switching(numbers),
            "boundary_layer": Searched(0.05, 1e-3, 1.0),
        }
    )


def _modal(transform: ModalPD | ModalPID, params: Any, dt: float) -> SearchDesign:
    spans = {"omega": (1.0, _omega_max(dt)), "zeta": (0.3, 3.0), "alpha": (0.05, 10.0)}
    quantities = {
        name: Searched(float(np.clip(value, *spans[name])), *spans[name])
        for name, value in transform.poles(params).items()
    }
    # every gain grows with ω, ζ and α: the direct box spans the all-low and all-high corners
    first = transform({n: q.start for n, q in quantities.items()})
    low = transform({n: q.low for n, q in quantities.items()})
    high = transform({n: q.high for n, q in quantities.items()})
    direct = {n: Searched(first[n], low[n], high[n]) for n in transform.targets}
    return SearchDesign(quantities, transform, direct)


def _ctpd(world: World, params: Any) -> SearchDesign:
    return _modal(ModalPD(acceleration_ratio(world)), params, world.dt)


def _ctpid(world: World, params: Any) -> SearchDesign:
    return _modal(ModalPID(acceleration_ratio(world)), params, world.dt)


def _slotine_li(world: World, params: Any) -> SearchDesign:
    w_max, c = _omega_max(world.dt), acceleration_ratio(world)
    return SearchDesign(
        {
            "lam": Searched(_top(params.lam), 1.0, w_max),
            "kd": Searched(_top(params.kd), 1.0, w_max / c),
            "gamma": _around(max(_top(params.gamma), 1e-6), 100, 100),
        }
    )


DESIGNS: dict[type, Callable[[World, Any], SearchDesign]] = {
    PTCRLC: _ptc,
    PTSMC: _ptsmc,
    NTSMC: _ntsmc,
    CTPD: _ctpd,
    CTPID: _ctpid,
    SlotineLi: _slotine_li,
}
"""Controller class → its search design (a subclass uses its nearest registered base)."""


def search_design(world: World, controller: Controller) -> SearchDesign:
    """The search of ``controller`` (built for ``world``'s nominal model) on ``world``.

    Raises:
        ParameterError: no design for the controller's class (add one to :data:`DESIGNS`).
    """
    for base in type(controller).__mro__:
        if base in DESIGNS:
            return DESIGNS[base](world, controller.params)
    raise ParameterError(
        f"no search design for {type(controller).__name__}; add one to "
        "ptc_ndof.design.ranges.DESIGNS or pass space={name: (low, high)}"
    )
