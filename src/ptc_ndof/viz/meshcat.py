"""Meshcat animation of joint trajectories, live or as a self-contained HTML file.

Live viewing (:func:`show`) starts, or connects to, a meshcat server and sends it the robot and a
keyframe animation; open the returned URL in a browser while the Python process is alive (the
animation also plays when the browser connects later). Static viewing (:func:`save_html`) records
the same scene into one HTML file with the three.js viewer, meshes and keyframes inlined, which
plays offline in any browser. A reference trajectory is drawn as a translucent "ghost" robot.

Two levels:

- :func:`save_html` / :func:`show` take a :class:`~ptc_ndof.simulation.result.Result` (the robot is
  reloaded from ``result.meta["robot"]`` unless given; the reference is the ghost).
- :func:`save_html_model` / :func:`show_model` take a Pinocchio model, its visual geometry and
  arrays ``t`` (T,), ``q`` (T, nq), for trajectories that do not come from a simulation.

This module is the public API and checks the inputs; the work is done by
:mod:`~ptc_ndof.viz.meshcat_scene` (scene and animation), :mod:`~ptc_ndof.viz.meshcat_geometry`
(skeleton and ghost geometry) and :mod:`~ptc_ndof.viz.meshcat_server` (the meshcat server).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ptc_ndof.errors import VisualizationError
from ptc_ndof.viz.meshcat_geometry import GHOST_RGBA
from ptc_ndof.viz.meshcat_scene import GHOST_ROOT, ROBOT_ROOT, populate
from ptc_ndof.viz.meshcat_server import (
    close_viewer,
    close_viewers,
    offline_viewer,
    request,
    shared_viewer,
)

if TYPE_CHECKING:
    from ptc_ndof.model.robot import Robot
    from ptc_ndof.simulation.result import Result

__all__ = [
    "GHOST_RGBA",
    "GHOST_ROOT",
    "ROBOT_ROOT",
    "close_viewers",
    "result_robot",
    "save_html",
    "save_html_model",
    "show",
    "show_model",
]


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
    """Write a self-contained HTML file that plays the trajectory offline.

    Args:
        model: Kinematic model of the robot.
        visual_model: Visual geometry; when None or empty, spheres and cylinders are drawn
            at the joints and along the links instead.
        t: Sample times, shape (T,), seconds, non-decreasing.
        q: Configurations, shape (T, model.nq).
        path: Output file (parent directories are created).
        q_ref: Optional reference configurations, shape (T, model.nq), shown as a ghost.
        fps: Frames per second of simulated time in the animation.
        collision_model: Optional collision geometry, animated too but hidden by default
            (toggle it in the viewer's control panel).
        loop: Repeat the animation (True) or play it once and hold the last frame.

    Returns:
        The path of the written file.

    Raises:
        VisualizationError: Bad trajectory shapes, or meshcat could not start.
    """
    t, q, q_ref = _validate(model, t, q, q_ref, fps)
    fps = capped_fps(t, fps)
    out = Path(path)
    vis = offline_viewer()  # records the scene in memory: no server, no loopback needed
    try:
        populate(vis, model, visual_model, collision_model, t, q, q_ref, fps, loop)
        html = request(vis.static_html)
    finally:
        close_viewer(vis)
    from ptc_ndof.support.atomic import write_text

    return write_text(out, html, kind="HTML animation")  # atomic: never a half-written page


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
    """Play the trajectory in a live meshcat viewer (never opens a browser).

    Without ``zmq_url`` a meshcat server is started on localhost and reused by later calls;
    it lives until :func:`close_viewers` or interpreter exit. A previous scene is replaced.

    Args:
        model: Kinematic model of the robot.
        visual_model: Visual geometry, or None for the sphere-and-cylinder skeleton.
        t: Sample times, shape (T,), seconds.
        q: Configurations, shape (T, model.nq).
        q_ref: Optional reference configurations, shape (T, model.nq), shown as a ghost.
        fps: Frames per second of simulated time in the animation.
        zmq_url: ZMQ address of a running ``meshcat-server`` (e.g. ``tcp://127.0.0.1:6000``).
        loop: Repeat the animation instead of playing it once.

    Returns:
        The URL of the viewer page.

    Raises:
        VisualizationError: Bad trajectory shapes, or the server could not be reached.
    """
    t, q, q_ref = _validate(model, t, q, q_ref, fps)
    fps = capped_fps(t, fps)
    vis = shared_viewer(zmq_url)
    try:
        for root in (ROBOT_ROOT, GHOST_ROOT):
            request(vis[root].delete)
        populate(vis, model, visual_model, None, t, q, q_ref, fps, loop)
        return str(vis.url())
    finally:
        if zmq_url is not None:
            close_viewer(vis)  # the external server keeps the scene; drop our socket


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
    """Write a self-contained HTML animation of a simulation run (plays offline).

    Args:
        result: The run; ``result.q_config`` (T, nq) is animated.
        path: Output file (parent directories are created).
        robot: The robot that was simulated; None reloads it from ``result.meta``
            (see :func:`result_robot`).
        fps: Frames per second of simulated time in the animation.
        ghost: Draw the reference ``result.q_ref`` as a translucent ghost robot.
        collision: Include the collision geometry (hidden by default in the viewer).
        loop: Repeat the animation (True) or play it once and hold the last frame.

    Returns:
        The path of the written file.

    Raises:
        VisualizationError: Not a Result, the robot cannot be reloaded or does not match the
            run, or meshcat could not start.
    """
    robot = result_robot(result, robot)
    t, q, q_ref = _result_arrays(result, robot, ghost)
    return save_html_model(
        robot.model,
        robot.visual_model,
        t,
        q,
        path,
        q_ref=q_ref,
        fps=fps,
        loop=loop,
        collision_model=robot.collision_model if collision else None,
    )


def show(
    result: Result,
    robot: Robot | None = None,
    *,
    fps: float = 30.0,
    ghost: bool = True,
    zmq_url: str | None = None,
    loop: bool = False,
) -> str:
    """Play a simulation run in a live meshcat viewer and return its URL (no browser opened).

    The server started here lives until :func:`close_viewers` or interpreter exit.

    Args:
        result: The run; ``result.q_config`` (T, nq) is animated.
        robot: The robot that was simulated; None reloads it from ``result.meta``.
        fps: Frames per second of simulated time in the animation.
        ghost: Draw the reference ``result.q_ref`` as a translucent ghost robot.
        zmq_url: ZMQ address of a running ``meshcat-server``; None starts one on localhost.
        loop: Repeat the animation instead of playing it once.

    Raises:
        VisualizationError: As :func:`save_html`, or the server could not be reached.
    """
    robot = result_robot(result, robot)
    t, q, q_ref = _result_arrays(result, robot, ghost)
    return show_model(
        robot.model, robot.visual_model, t, q, q_ref=q_ref, fps=fps, zmq_url=zmq_url, loop=loop
    )


def result_robot(
    result: Result, robot: Robot | None = None, *, package_dirs: Sequence[str] | None = None
) -> Robot:
    """The robot a Result was simulated on: ``robot`` if given, else reloaded from its meta.

    The spec ``result.meta["robot"]`` is loaded with :func:`ptc_ndof.load_robot`; joints not
    in ``result.meta["joint_names"]`` (e.g. the Panda's fingers) are locked at home, so the
    reloaded model matches the run. ``package_dirs`` are the folders where a URDF's
    ``package://`` mesh URIs are resolved (default: the URDF's folder).

    Raises:
        VisualizationError: ``result`` is not a Result, names no robot, the robot cannot be
            loaded, or its configuration size differs from ``result.q_config``.
    """
    from ptc_ndof.errors import PtcError
    from ptc_ndof.model.loading import load_robot
    from ptc_ndof.simulation.result import Result

    if not isinstance(result, Result):
        hint = (
            " (for a model and arrays use save_html_model / show_model)"
            if isinstance(result, pin.Model)
            else ""
        )
        raise VisualizationError(f"expected a ptc_ndof Result, got {type(result).__name__}{hint}")
    if robot is None:
        spec = result.meta.get("robot")
        if not isinstance(spec, str) or not spec:
            raise VisualizationError(
                "the Result does not say which robot it ran on (meta['robot'] is missing); "
                "pass robot=ptc_ndof.load_robot(...)"
            )
        try:
            names = result.meta.get("joint_names")
            robot = load_robot(spec, lock=[] if names else None, package_dirs=package_dirs)
            extra = [j for j in robot.joint_names if names and j not in names]
            if extra:
                robot = robot.locked(extra)
        except PtcError as exc:
            raise VisualizationError(
                f"cannot reload the robot {spec!r} of this Result: {exc}; pass robot=..."
            ) from exc
    if result.q_config.ndim != 2 or result.q_config.shape[1] != robot.nq:
        raise VisualizationError(
            f"the Result's q_config has shape {result.q_config.shape} but the robot "
            f"{robot.name!r} has "
            f"nq = {robot.nq}; pass the robot that was simulated (robot=...)"
        )
    return robot


def _result_arrays(
    result: Result, robot: Robot, ghost: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(t, q, q_ref as configurations or None) of a Result."""
    if result.t.size == 0:
        raise VisualizationError("the Result is empty (0 samples); nothing to animate")
    q_ref = robot.angles_to_q(result.q_ref) if ghost else None
    return result.t, result.q_config, q_ref


# --------------------------------------------------------------------------- validation


def _validate(
    model: pin.Model, t: np.ndarray, q: np.ndarray, q_ref: np.ndarray | None, fps: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Check and convert the trajectory arrays.

    Returns:
        t as float (T,), q and q_ref as float (T, nq).
    """
    if not np.isfinite(fps) or fps <= 0:
        raise VisualizationError(f"fps must be a positive number, got {fps!r}.")
    t = _as_float(t, "t")
    if t.ndim != 1:
        raise VisualizationError(f"t must have shape (T,), got {t.shape}.")
    if t.size == 0:
        raise VisualizationError("The trajectory is empty (len(t) == 0); nothing to animate.")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) < 0):
        raise VisualizationError("t must be finite and non-decreasing.")
    q = _check_q(model, q, t.size, "q")
    if q_ref is not None:
        q_ref = _check_q(model, q_ref, t.size, "q_ref")
    return t, q, q_ref


def capped_fps(t: np.ndarray, fps: float) -> float:
    """``fps``, lowered to the sample rate of ``t``: frames = duration × fps would otherwise
    grow without bound (``--fps 1e9`` asked for 24 GB) while showing no new sample."""
    span = float(t[-1] - t[0]) if t.size else 0.0
    if t.size > 1 and span > 0 and span * fps + 1 > t.size:
        return (t.size - 1) / span
    return float(fps)


def _as_float(values: object, name: str) -> np.ndarray:
    """Convert to a float array, or raise VisualizationError."""
    try:
        return np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise VisualizationError(f"{name} must be a numeric array: {exc}") from exc


def _check_q(model: pin.Model, q: np.ndarray, n: int, name: str) -> np.ndarray:
    """Check that ``q`` is a finite (n, nq) array."""
    q = _as_float(q, name)
    if q.ndim != 2 or q.shape != (n, model.nq):
        hint = " (use q.reshape(-1, 1) for a 1-DOF robot)" if q.ndim == 1 else ""
        raise VisualizationError(
            f"{name} must have shape (len(t), model.nq) = ({n}, {model.nq}), got {q.shape}{hint}."
        )
    if not np.all(np.isfinite(q)):
        raise VisualizationError(f"{name} contains NaN or infinite values.")
    return q
