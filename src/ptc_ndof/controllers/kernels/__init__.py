"""Compiled fast path (numba, ``cache=True``): the per-joint arithmetic of one control step.

The numpy steppers of :mod:`ptc_ndof.controllers` are the reference; the kernels repeat their
equations in compiled loops writing into one pre-allocated workspace per controller. They
differ from the reference only in the last bits (loop-order sums, libm exp/pow);
``tests/test_kernels.py`` bounds the torque difference at 1e-12 of its peak.

Modules, one concept each:

- :mod:`~ptc_ndof.controllers.kernels.layout`: the workspace layouts (IntEnums; no numba import);
- :mod:`~ptc_ndof.controllers.kernels.ptc`: PTC-RLC / Baseline kernels and :class:`PTCWorkspace`;
- :mod:`~ptc_ndof.controllers.kernels.ntsmc`: the NTSMC kernel and :class:`NTSMCWorkspace`;
- :mod:`~ptc_ndof.controllers.kernels.ctpid`, :mod:`~ptc_ndof.controllers.kernels.ptsmc`,
  :mod:`~ptc_ndof.controllers.kernels.slotine_li`: the rivals' kernels (CT-PID and CT-PD,
  PT-SMC, Slotine–Li) and their workspaces; :mod:`~ptc_ndof.controllers.kernels.spatial`:
  the spatial-vector algebra of the Slotine–Li kernel;
- :mod:`~ptc_ndof.controllers.kernels.guard` (the step guard of the checked
  ``Controller.step``) and :mod:`~ptc_ndof.controllers.kernels.ptc_guarded` (PTC-RLC behind it);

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
    """The kernels the simulation loop calls from Python (their callees are compiled into
    them; the guarded kernels of the checked step compile when a checked step is first built)."""
    from ptc_ndof.controllers.kernels.ctpid import ctpid_control, ctpid_integrate
    from ptc_ndof.controllers.kernels.ntsmc import ntsmc_control
    from ptc_ndof.controllers.kernels.ptc import ptc_control, ptc_critic
    from ptc_ndof.controllers.kernels.ptsmc import ptsmc_control
    from ptc_ndof.controllers.kernels.slotine_li import sl_control

    return (
        ptc_control,
        ptc_critic,
        ntsmc_control,
        ctpid_control,
        ctpid_integrate,
        ptsmc_control,
        sl_control,
    )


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
    _warm_up_rivals()


def _warm_up_rivals() -> None:
    """CT-PID, PT-SMC and Slotine–Li kernels on two-joint workspaces (a two-link model)."""
    import numpy as np
    import pinocchio as pin

    from ptc_ndof.controllers.kernels.ctpid import CtpidWorkspace
    from ptc_ndof.controllers.kernels.layout import CtpidGain, PtsmcGain
    from ptc_ndof.controllers.kernels.ptsmc import PtsmcWorkspace
    from ptc_ndof.controllers.kernels.slotine_li import SlWorkspace, joint_table

    CtpidWorkspace(np.ones((len(CtpidGain), 2)), 1e-3, e1_given=False).warm_up()
    PtsmcWorkspace(
        np.ones((len(PtsmcGain), 2)), Tc=1.0, p=0.5, boundary_layer=0.05, dt=1e-3, e1_given=False
    ).warm_up()
    model, parent = pin.Model(), 0
    for i in range(2):
        parent = model.addJoint(parent, pin.JointModelRZ(), pin.SE3.Identity(), f"j{i}")
        model.appendBodyToJoint(parent, pin.Inertia.Identity(), pin.SE3.Identity())
    theta, ones, joints = np.ones(20), np.ones(2), joint_table(model)
    assert joints is not None  # two revolute joints
    SlWorkspace(
        joints,
        model.gravity,
        ones,
        ones,
        theta,
        theta,
        friction=False,
        friction_eps=0.01,
        dt=1e-3,
        radius=None,
        e1_given=False,
        nq=2,
    ).warm_up(np.zeros(2))
