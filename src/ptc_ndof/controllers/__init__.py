"""Controller registry: ``make_controller(name, robot, **params)``.

Names: ``ptc-rlc`` (the paper's controller), ``baseline`` (PTC-RLC without the Actor),
``ntsmc`` (non-singular terminal SMC), ``ctpd`` (computed-torque PD). ``robot`` is the model
the controller believes in (the nominal robot); it never sees the true plant.
"""

from __future__ import annotations

from typing import Any, cast

from ptc_ndof.controllers.base import Controller, NominalModel
from ptc_ndof.controllers.ctpd import CTPD, CTPDParams
from ptc_ndof.controllers.ctpid import CTPID
from ptc_ndof.controllers.ntsmc import NTSMC, NTSMCParams
from ptc_ndof.controllers.ptc_rlc import PTCRLC, Baseline, PTCParams
from ptc_ndof.controllers.ptsmc import PTSMC
from ptc_ndof.controllers.slotine_li import SlotineLi
from ptc_ndof.errors import (
    ParameterWarning,  # re-exported: it used to live here
    UnknownNameError,
)
from ptc_ndof.model.robot import Robot

# The laws define ``step``; Controller.__init_subclass__ makes it their ``step_unchecked``,
# which mypy cannot follow (it would call them abstract): hence the cast.
CONTROLLERS: dict[str, type[Controller]] = cast(
    "dict[str, type[Controller]]",
    {
        "ptc-rlc": PTCRLC,
        "baseline": Baseline,
        "ntsmc": NTSMC,
        "ctpd": CTPD,
        "slotine-li": SlotineLi,  # adaptive (Slotine & Li 1987)
        "ctpid": CTPID,  # computed-torque PID with anti-windup
        "ptsmc": PTSMC,  # predefined-time SMC (takes Tc)
    },
)


def _folded(name: str) -> str:
    """A controller name as compared: case, dashes (en dash too), spaces and underscores
    ignored ("CT-PD", "Slotine–Li" and "slotine_li" are "ctpd", "slotineli")."""
    return "".join(c for c in name.lower() if c not in "-–— _")


def controller_class(name: str) -> type[Controller]:
    """The class registered under ``name`` or under its display name (``label``), in any
    case and with any dashes ("CT-PD", "Slotine–Li"), or UnknownNameError listing the names."""
    cls = CONTROLLERS.get(name)
    if cls is None and isinstance(name, str):
        aliases = {_folded(cls.label or key): cls for key, cls in CONTROLLERS.items()}
        aliases.update({_folded(key): cls for key, cls in CONTROLLERS.items()})
        cls = aliases.get(_folded(name))
    if cls is None:
        raise UnknownNameError(
            f"unknown controller {name!r}; known: {', '.join(CONTROLLERS)} (or their display "
            f"names: {', '.join(c.label or k for k, c in CONTROLLERS.items())})"
        )
    return cls


def make_controller(name: str, robot: Robot, **params: Any) -> Controller:
    """Build the controller ``name`` for the nominal ``robot`` with parameter overrides."""
    return controller_class(name).build(robot, **params)


__all__ = [
    "CONTROLLERS",
    "CTPD",
    "NTSMC",
    "PTCRLC",
    "Baseline",
    "CTPDParams",
    "Controller",
    "NTSMCParams",
    "NominalModel",
    "PTCParams",
    "ParameterWarning",
    "controller_class",
    "make_controller",
]
