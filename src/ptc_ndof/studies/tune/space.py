"""What the tuner searches: one log-scaled range per gain, per controller class.

:data:`SPACES` maps a controller *class* to a function ``(params, scenario) -> {name: Range}``
that reads the centre of each range from the controller's resolved parameters (the
scenario's defaults: Table 1 on the paper's case, :func:`ptc_ndof.suggest_gains` elsewhere).
A subclass uses its nearest registered base class (the Baseline is a PTC-RLC; without the
Actor, η_a and W̄ are not searched). Per-joint gains are searched as one number applied to
every joint, centred on the largest joint's value.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import numpy as np

from ptc_ndof.controllers import CTPD, CTPID, NTSMC, PTCRLC, PTSMC, SlotineLi
from ptc_ndof.errors import ParameterError

__all__ = ["SPACES", "Range", "search_space"]


class Range(NamedTuple):
    """A searched interval [low, high], log-scaled by default."""

    low: float
    high: float
    log: bool = True


def _centre(value: Any) -> float:
    return float(np.max(np.asarray(value, dtype=float)))


def _around(params: Any, spec: Mapping[str, tuple[float, float]]) -> dict[str, Range]:
    """name → [centre / down, centre · up] for each (down, up) factor pair."""
    return {
        name: Range(_centre(getattr(params, name)) / down, _centre(getattr(params, name)) * up)
        for name, (down, up) in spec.items()
    }


def _ptc_space(params: Any, scenario: Any) -> dict[str, Range]:
    """PTC-RLC / Baseline: k, ϵ ×/÷ 10; λ ×/÷ 2 to 4; μ ×/÷ 10 to 3; a ×/÷ 3; with the
    Actor η_a ×/÷ 100 and W̄ ×/÷ 10."""
    spec: dict[str, tuple[float, float]] = {
        "k": (10, 10),
        "lam": (2, 4),
        "mu": (10, 3),
        "eps": (10, 10),
        "a": (3, 3),
    }
    if params.actor:
        spec.update(eta_a=(100, 100), W_bar=(10, 10))
    return _around(params, spec)


def _gains(*names: str, factor: float = 10.0) -> Callable[[Any, Any], dict[str, Range]]:
    def space(params: Any, scenario: Any) -> dict[str, Range]:
        return _around(params, {name: (factor, factor) for name in names})

    space.__doc__ = f"{', '.join(names)} ×/÷ {factor:g}."
    return space


SPACES: dict[type, Callable[[Any, Any], dict[str, Range]]] = {
    PTCRLC: _ptc_space,
    NTSMC: _gains("alpha", "k1", "k2"),
    CTPD: _gains("kp", "kd"),
    CTPID: _gains("kp", "ki", "kd"),
    PTSMC: _gains("lam", "k"),
    SlotineLi: _gains("lam", "kd", "gamma"),
}
"""Controller class → its search space (add an entry for a new law)."""


def _space_of(cls: type) -> Callable[[Any, Any], dict[str, Range]]:
    for base in cls.__mro__:
        if base in SPACES:
            return SPACES[base]
    raise ParameterError(
        f"no tuning search space for {cls.__name__}; add one to "
        "ptc_ndof.studies.tune.space.SPACES or pass space={name: (low, high)}"
    )


def search_space(
    controller: Any,
    scenario: Any,
    space: Mapping[str, Any] | None = None,
    fixed: Mapping[str, Any] | None = None,
) -> dict[str, Range]:
    """The ranges to search for a built ``controller``: the class's defaults, overridden or
    extended by ``space`` ({name: (low, high)} or Range), minus the ``fixed`` names.

    Raises:
        ParameterError: a name that is not a parameter of the controller, or a bad range.
    """
    known = set(type(controller.params).__dataclass_fields__)
    out = dict(_space_of(type(controller))(controller.params, scenario))
    for name, value in (space or {}).items():
        if name not in known:
            raise ParameterError(
                f"space: {name!r} is not a parameter of "
                f"{type(controller).__name__}; known: {', '.join(sorted(known))}"
            )
        out[name] = _range(name, value)
    for name in fixed or {}:
        if name not in known:
            raise ParameterError(
                f"fixed: {name!r} is not a parameter of "
                f"{type(controller).__name__}; known: {', '.join(sorted(known))}"
            )
        out.pop(name, None)
    if not out:
        raise ParameterError("nothing to tune: every parameter of the space is fixed")
    return out


def _range(name: str, value: Any) -> Range:
    try:
        rng = value if isinstance(value, Range) else Range(*value)
        low, high = float(rng.low), float(rng.high)
    except (TypeError, ValueError):
        raise ParameterError(
            f"space[{name!r}] must be (low, high) or (low, high, log), got {value!r:.80}"
        ) from None
    if not isinstance(rng.log, (bool, np.bool_)):
        raise ParameterError(
            f"space[{name!r}] = {value!r:.80}: the third value (log) must be True or False"
        )
    if not (math.isfinite(low) and math.isfinite(high) and low < high) or (rng.log and low <= 0):
        raise ParameterError(
            f"space[{name!r}] = {value!r:.80}: need finite low < high (and low > 0 for a log range)"
        )
    return Range(low, high, bool(rng.log))
