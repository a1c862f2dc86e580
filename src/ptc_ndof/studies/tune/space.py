"""What the tuner searches: the designer's ranges (:mod:`ptc_ndof.design.ranges`), as Optuna
ranges, with the user's overrides.

Every controller class has a search design that follows from the world (the lumped-uncertainty
bound δ, the acceleration ratio c, the control period): PTC-RLC around
:func:`ptc_ndof.suggest_gains`, PT-SMC's and NTSMC's switching gains above δ, CT-PD and CT-PID
by the natural frequency and damping of their closed loop, Slotine–Li by Λ, K_D and Γ. A
subclass uses its nearest registered base class (the Baseline is a PTC-RLC; without the Actor,
η_a and W̄ are not searched). Per-joint gains are searched as one number applied to every joint.

CT-PD and CT-PID search (ω, ζ[, α]), not their gains: :meth:`Space.params` maps a trial's
values to kp, kd (ki). A user range or fixed value for one of those gains searches the gains
themselves instead, over the box the pole ranges span.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ptc_ndof.design.ranges import DESIGNS, Transform, search_design
from ptc_ndof.errors import ParameterError

if TYPE_CHECKING:
    from ptc_ndof.controllers import Controller
    from ptc_ndof.simulation.world import World

__all__ = ["SPACES", "Range", "Space", "search_space"]

SPACES = DESIGNS
"""Controller class → its search design (add an entry for a new law)."""


class Range(NamedTuple):
    """A searched interval [low, high], log-scaled by default."""

    low: float
    high: float
    log: bool = True


class Space(dict[str, Range]):
    """The searched ranges by name, the designed start, and the map to the controller's
    parameters.

    Attributes:
        start: Designed first trial by searched name.
        transform: The design's searched values → parameters (None: the names are
            parameters); names it does not read pass through as parameters.
    """

    def __init__(
        self,
        ranges: Mapping[str, Range],
        start: Mapping[str, float] | None = None,
        transform: Transform | None = None,
    ) -> None:
        super().__init__(ranges)
        self.start = dict(start or {})
        self.transform = transform
        self._inputs = frozenset(ranges) if transform is not None else frozenset()

    def params(self, values: Mapping[str, float]) -> dict[str, Any]:
        """The controller parameters of one trial's searched ``values``."""
        out = {k: v for k, v in values.items() if k not in self._inputs}
        if self.transform is not None:
            out.update(self.transform({k: values[k] for k in self._inputs}))
        return out

    @property
    def targets(self) -> tuple[str, ...]:
        """The controller parameters the search writes."""
        own = tuple(getattr(self.transform, "targets", ()))
        return (*(k for k in self if k not in self._inputs), *own)


def search_space(
    controller: Controller,
    world: World,
    space: Mapping[str, Any] | None = None,
    fixed: Mapping[str, Any] | None = None,
) -> Space:
    """The ranges to search for a built ``controller`` on its ``world``: the class's design,
    overridden or extended by ``space`` ({name: (low, high)} or Range), minus the ``fixed``
    names.

    Raises:
        ParameterError: a name that is not a parameter of the controller (nor a searched
            quantity), or a bad range.
    """
    known = set(type(controller.params).__dataclass_fields__)
    design = search_design(world, controller)
    quantities, transform = design.quantities, design.transform
    given = set(space or {}) | set(fixed or {})
    if transform is not None and given & set(getattr(transform, "targets", ())):
        quantities, transform = design.direct, None  # the user names a gain: search gains
    out = Space(
        {name: Range(q.low, q.high, q.log) for name, q in quantities.items()},
        {name: q.start for name, q in quantities.items()},
        transform,
    )
    searchable = known | set(out)
    for name, value in (space or {}).items():
        if name not in searchable:
            raise ParameterError(
                f"space: {name!r} is not a parameter of "
                f"{type(controller).__name__}; known: {', '.join(sorted(searchable))}"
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
