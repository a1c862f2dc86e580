"""Visualisation: matplotlib figures (:mod:`ptc_ndof.viz.plots`) and meshcat animations
(:mod:`ptc_ndof.viz.meshcat`).

Neither matplotlib nor meshcat (and its ZMQ / tornado stack) is imported until a function is
called, so ``import ptc_ndof`` and ``import ptc_ndof.viz`` stay fast.

- ``save_html(result, path)`` / ``show(result)``: animate a simulation :class:`Result`
  (robot reloaded from ``result.meta`` unless given, reference drawn as a ghost).
- ``save_html_model(model, visual_model, t, q, path)`` / ``show_model(...)``: the same for
  any Pinocchio model and trajectory arrays.
- ``plot_result(result)`` (also ``result.plot()``), ``plot_signal(results, "e1",
  joints=[...], ax=...)`` to overlay runs by joint name, and the paper's figures:
  ``plot_tracking``, ``plot_error_norm``, ``plot_torques``, ``plot_joint_error``,
  ``plot_tc_sweep``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ptc_ndof.simulation.result import register_plotter

if TYPE_CHECKING:
    from collections.abc import Sequence

    import numpy as np
    import pinocchio as pin
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ptc_ndof.model.robot import Robot
    from ptc_ndof.simulation.result import Result

__all__ = [
    "close_viewers",
    "plot_error_norm",
    "plot_joint_error",
    "plot_result",
    "plot_signal",
    "plot_tc_sweep",
    "plot_torques",
    "plot_tracking",
    "save_html",
    "save_html_model",
    "show",
    "show_model",
]

_PLOTS = (
    "plot_error_norm",
    "plot_joint_error",
    "plot_signal",
    "plot_tc_sweep",
    "plot_torques",
    "plot_tracking",
)


def save_html(
    result: Result,
    path: str | Path,
    robot: Robot | None = None,
    *,
    fps: float = 30.0,
    ghost: bool = True,
    collision: bool = False,
    loop: bool = True,
) -> Path:
    """Write a self-contained HTML animation of a run; see :func:`.meshcat.save_html`."""
    from ptc_ndof.viz import meshcat as _mc

    return _mc.save_html(result, path, robot, fps=fps, ghost=ghost, collision=collision, loop=loop)


def show(
    result: Result,
    robot: Robot | None = None,
    *,
    fps: float = 30.0,
    ghost: bool = True,
    zmq_url: str | None = None,
    loop: bool = False,
) -> str:
    """Play a run in a live meshcat viewer, return the URL; see :func:`.meshcat.show`."""
    from ptc_ndof.viz import meshcat as _mc

    return _mc.show(result, robot, fps=fps, ghost=ghost, zmq_url=zmq_url, loop=loop)


def save_html_model(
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
    """Write a self-contained HTML animation; see :func:`ptc_ndof.viz.meshcat.save_html_model`."""
    from ptc_ndof.viz import meshcat as _mc

    return _mc.save_html_model(
        model,
        visual_model,
        t,
        q,
        path,
        q_ref=q_ref,
        fps=fps,
        collision_model=collision_model,
        loop=loop,
    )


def show_model(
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
    """Play the motion in a live meshcat viewer; see :func:`ptc_ndof.viz.meshcat.show_model`."""
    from ptc_ndof.viz import meshcat as _mc

    return _mc.show_model(
        model,
        visual_model,
        t,
        q,
        q_ref=q_ref,
        fps=fps,
        zmq_url=zmq_url,
        loop=loop,
    )


def close_viewers() -> None:
    """Stop the meshcat server started by :func:`show`, if any."""
    import sys

    module = sys.modules.get("ptc_ndof.viz.meshcat")
    if module is not None:
        module.close_viewers()


def plot_result(
    result: Result,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
    joints: Sequence[str | int] | None = None,
    signal: str = "q",
    dpi: int = 110,
) -> Figure:
    """Quick look at one run, or one signal of some joints into ``ax``; see
    :func:`ptc_ndof.viz.quicklook.plot_result`."""
    from ptc_ndof.viz import quicklook

    return quicklook.plot_result(result, path, ax=ax, joints=joints, signal=signal, dpi=dpi)


register_plotter(plot_result)


def __getattr__(name: str) -> Any:
    """The paper-figure functions of :mod:`ptc_ndof.viz.plots`, imported on first use."""
    if name in _PLOTS:
        from ptc_ndof.viz import plots as _plots

        return getattr(_plots, name)
    raise AttributeError(f"module 'ptc_ndof.viz' has no attribute {name!r}")
