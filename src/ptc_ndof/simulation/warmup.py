"""Compile every kernel of the loop once: the controllers' and the true plant's."""

from __future__ import annotations

from typing import Any

from ptc_ndof.controllers import kernels as controller_kernels
from ptc_ndof.plant import kernel as plant_kernel

__all__ = ["dispatchers", "warm_up_all"]


def dispatchers() -> tuple[Any, ...]:
    """The kernels called from Python on both sides of the loop (callees are compiled in)."""
    return (*controller_kernels.DISPATCHERS, *plant_kernel.dispatchers())


def warm_up_all() -> None:
    """Compile (or load from numba's cache) every kernel, on tiny two-joint workspaces."""
    controller_kernels.warm_up()
    plant_kernel.warm_up()
