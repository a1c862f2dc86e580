"""Compiled fast path (numba, ``cache=True``): the per-joint arithmetic of one control step.

The numpy steppers of :mod:`ptc_ndof.controllers` are the reference; the kernels repeat their
equations in compiled loops writing into one pre-allocated workspace per controller. They
differ from the reference only in the last bits (loop-order sums, libm exp/pow);
``tests/test_kernels.py`` bounds the torque difference at 1e-12 of its peak.

Modules, one concept each:

- :mod:`~ptc_ndof.controllers.kernels.layout`: the workspace layouts (IntEnums; no numba import);
- :mod:`~ptc_ndof.controllers.kernels.ptc`: PTC-RLC / Baseline kernels and :class:`PTCWorkspace`;
- :mod:`~ptc_ndof.controllers.kernels.ntsmc`: the NTSMC kernel and :class:`NTSMCWorkspace`;

The true plant's kernels live next to the plant, in :mod:`ptc_ndof.plant.kernel`.

Importing this package does not import numba (``import ptc_ndof`` stays light): the names
below load their module on first access (PEP 562 ``__getattr__``).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ptc_ndof.controllers.kernels.layout import Diag

if TYPE_CHECKING:
    from ptc_ndof.controllers.kernels.ntsmc import NTSMCWorkspace, ntsmc_control
    from ptc_ndof.controllers.kernels.ptc import PTCWorkspace, ptc_control, ptc_critic

_LAZY = {
    "PTCWorkspace": "ptc",
    "ptc_control": "ptc",
    "ptc_critic": "ptc",
    "NTSMCWorkspace": "ntsmc",
    "ntsmc_control": "ntsmc",
}

__all__ = [
    "DISPATCHERS",
    "Diag",
    "NTSMCWorkspace",
    "PTCWorkspace",
    "ntsmc_control",
    "ptc_control",
    "ptc_critic",
    "warm_up",
]


def __getattr__(name: str) -> Any:
    if name == "DISPATCHERS":
        return _dispatchers()
    if name in _LAZY:
        return getattr(importlib.import_module(f"ptc_ndof.controllers.kernels.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'ptc_ndof.controllers.kernels' has no attribute {name!r}")


def _dispatchers() -> tuple[Any, ...]:
    """The kernels called from Python (their callees are compiled into them)."""
    from ptc_ndof.controllers.kernels.ntsmc import ntsmc_control
    from ptc_ndof.controllers.kernels.ptc import ptc_control, ptc_critic

    return (ptc_control, ptc_critic, ntsmc_control)


def warm_up() -> None:
    """Compile (or load from numba's cache) every controller kernel, on two-joint workspaces."""
    import numpy as np

    from ptc_ndof.controllers.kernels.layout import ActorInput, NtsmcGain, PtcGain, PtcScalar
    from ptc_ndof.controllers.kernels.ntsmc import NTSMCWorkspace
    from ptc_ndof.controllers.kernels.ptc import PTCWorkspace

    axis = np.linspace(-1.0, 1.0, 5)
    scalars = {
        PtcScalar.A: 1.5,
        PtcScalar.DT: 1e-3,
        PtcScalar.FRAC: 0.5,
        PtcScalar.ACTOR_DEN: 0.32,
        PtcScalar.CRITIC_W2: 0.16,
        PtcScalar.CRITIC_DEN: 0.32,
        PtcScalar.ETA_C: 30.0,
        PtcScalar.GAMMA_D: 1.0,
    }
    PTCWorkspace(
        np.ones((len(PtcGain), 2)),
        axis,
        axis,
        3,
        scalars,
        actor=True,
        critic=True,
        input_map=ActorInput.ERRORS,
        e1_given=False,
    ).warm_up()
    NTSMCWorkspace(np.ones((len(NtsmcGain), 2)), 5.0 / 3.0, 0.0, e1_given=False).warm_up()
