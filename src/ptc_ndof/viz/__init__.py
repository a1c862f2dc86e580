"""Visualisation helpers.

meshcat (and its ZMQ / tornado stack) is imported only when a viewer function is called, so
``import ptc_ndof`` stays fast. See :mod:`ptc_ndof.viz.meshcat` for the implementation.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    import pinocchio as pin

__all__ = ["close_viewers", "save_html", "show"]


def save_html(
    model: pin.Model,
    visual_model: pin.GeometryModel | None,
    t: np.ndarray,
    q: np.ndarray,
    path: str | Path,
    *,
    q_ref: np.ndarray | None = None,
    fps: float = 30.0,
    collision_model: pin.GeometryModel | None = None,
    loop: bool = True,
) -> Path:
    """Write a self-contained HTML animation; see :func:`ptc_ndof.viz.meshcat.save_html`."""
    from ptc_ndof.viz import meshcat as _mc

    return _mc.save_html(
        model, visual_model, t, q, path,
        q_ref=q_ref, fps=fps, collision_model=collision_model, loop=loop,
    )


def show(
    model: pin.Model,
    visual_model: pin.GeometryModel | None,
    t: np.ndarray,
    q: np.ndarray,
    *,
    q_ref: np.ndarray | None = None,
    fps: float = 30.0,
    zmq_url: str | None = None,
    loop: bool = False,
) -> str:
    """Play the motion in a live meshcat viewer; see :func:`ptc_ndof.viz.meshcat.show`."""
    from ptc_ndof.viz import meshcat as _mc

    return _mc.show(
        model, visual_model, t, q, q_ref=q_ref, fps=fps, zmq_url=zmq_url, loop=loop,
    )


def close_viewers() -> None:
    """Stop the meshcat server started by :func:`show`, if any."""
    import sys

    module = sys.modules.get("ptc_ndof.viz.meshcat")
    if module is not None:
        module.close_viewers()
