"""Meshcat animation of joint trajectories, live or as a self-contained HTML file.

Live viewing (:func:`show`) starts, or connects to, a meshcat server and sends it the robot and a
keyframe animation; open the returned URL in a browser while the Python process is alive (the
animation also plays when the browser connects later). Static viewing (:func:`save_html`) records
the same scene into one HTML file with the three.js viewer, meshes and keyframes inlined, which
plays offline in any browser. A reference trajectory is drawn as a translucent "ghost" robot.

Two levels:

- :func:`save_html` / :func:`show` take a :class:`~ptc_ndof.result.Result` (the robot is
  reloaded from ``result.meta["robot"]`` unless given; the reference is the ghost).
- :func:`save_html_model` / :func:`show_model` take a Pinocchio model, its visual geometry and
  arrays ``t`` (T,), ``q`` (T, nq), for trajectories that do not come from a simulation.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

import coal
import meshcat
import numpy as np
import pinocchio as pin
import zmq
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from ptc_ndof.errors import VisualizationError

if TYPE_CHECKING:
    from ptc_ndof.result import Result
    from ptc_ndof.robot import Robot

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

ROBOT_ROOT = "robot"
"""Meshcat node (under ``/meshcat``) holding the robot."""
GHOST_ROOT = "reference"
"""Meshcat node (under ``/meshcat``) holding the reference ghost."""
GHOST_RGBA = (0.15, 0.55, 1.0, 0.35)
"""Colour and opacity of the reference ghost."""

_LINK_RGBA = (0.55, 0.6, 0.7, 1.0)
_JOINT_RGBA = (0.95, 0.55, 0.1, 1.0)
_LOOP_REPETITIONS = 1_000_000
_TIMEOUT_MS = 60_000
_PROBE_TIMEOUT_MS = 3_000
_EPS = 1e-9
_VIEW_DIR = np.array([1.0, -1.2, 0.7])

_T = TypeVar("_T")
_live_viewer: meshcat.Visualizer | None = None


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
    out = Path(path)
    vis = _start_viewer(None)
    try:
        _populate(vis, model, visual_model, collision_model, t, q, q_ref, fps, loop)
        html = _request(vis.static_html)
    finally:
        _close_viewer(vis)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(html, encoding="utf-8")
    return out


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
    vis = _live(zmq_url)
    try:
        for root in (ROBOT_ROOT, GHOST_ROOT):
            _request(vis[root].delete)
        _populate(vis, model, visual_model, None, t, q, q_ref, fps, loop)
        return str(vis.url())
    finally:
        if zmq_url is not None:
            _close_viewer(vis)  # the external server keeps the scene; drop our socket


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
        result: The run; ``result.q`` (T, nq) is animated.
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
        robot.model, robot.visual_model, t, q, path, q_ref=q_ref, fps=fps, loop=loop,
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
        result: The run; ``result.q`` (T, nq) is animated.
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
    return show_model(robot.model, robot.visual_model, t, q, q_ref=q_ref, fps=fps,
                      zmq_url=zmq_url, loop=loop)


def result_robot(result: Result, robot: Robot | None = None) -> Robot:
    """The robot a Result was simulated on: ``robot`` if given, else reloaded from its meta.

    The spec ``result.meta["robot"]`` is loaded with :func:`ptc_ndof.load_robot`; joints not
    in ``result.meta["joint_names"]`` (e.g. the Panda's fingers) are locked at home, so the
    reloaded model matches the run.

    Raises:
        VisualizationError: ``result`` is not a Result, names no robot, the robot cannot be
            loaded, or its configuration size differs from ``result.q``.
    """
    from ptc_ndof.errors import PtcError
    from ptc_ndof.result import Result
    from ptc_ndof.robot import load_robot

    if not isinstance(result, Result):
        hint = (" (for a model and arrays use save_html_model / show_model)"
                if isinstance(result, pin.Model) else "")
        raise VisualizationError(f"expected a ptc_ndof Result, got {type(result).__name__}{hint}")
    if robot is None:
        spec = result.meta.get("robot")
        if not isinstance(spec, str) or not spec:
            raise VisualizationError(
                "the Result does not say which robot it ran on (meta['robot'] is missing); "
                "pass robot=ptc_ndof.load_robot(...)")
        try:
            names = result.meta.get("joint_names")
            robot = load_robot(spec, lock=[] if names else None)
            extra = [j for j in robot.joint_names if names and j not in names]
            if extra:
                robot = robot.locked(extra)
        except PtcError as exc:
            raise VisualizationError(
                f"cannot reload the robot {spec!r} of this Result: {exc}; pass robot=...") from exc
    if result.q.ndim != 2 or result.q.shape[1] != robot.nq:
        raise VisualizationError(
            f"the Result's q has shape {result.q.shape} but the robot {robot.name!r} has "
            f"nq = {robot.nq}; pass the robot that was simulated (robot=...)")
    return robot


def _result_arrays(result: Result, robot: Robot, ghost: bool
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(t, q, q_ref as configurations or None) of a Result."""
    if result.t.size == 0:
        raise VisualizationError("the Result is empty (0 samples); nothing to animate")
    q_ref = robot.angles_to_q(result.q_ref) if ghost else None
    return result.t, result.q, q_ref


def close_viewers() -> None:
    """Stop the meshcat server started by :func:`show` / :func:`show_model`, if any."""
    global _live_viewer
    if _live_viewer is not None:
        _close_viewer(_live_viewer)
        _live_viewer = None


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
            f"{name} must have shape (len(t), model.nq) = ({n}, {model.nq}), "
            f"got {q.shape}{hint}."
        )
    if not np.all(np.isfinite(q)):
        raise VisualizationError(f"{name} contains NaN or infinite values.")
    return q


def _frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Pick the samples nearest to the frame times t[0], t[0] + 1/fps, ... (<= t[-1])."""
    n_frames = int(np.floor((t[-1] - t[0]) * fps + 1e-6)) + 1
    if t.size == 1:
        return np.zeros(n_frames, dtype=int)
    times = t[0] + np.arange(n_frames) / fps
    hi = np.clip(np.searchsorted(t, times), 1, t.size - 1)
    lo = hi - 1
    return np.where(np.abs(t[hi] - times) < np.abs(times - t[lo]), hi, lo)


# --------------------------------------------------------------------------- geometry


def _has_geometry(geom_model: pin.GeometryModel | None) -> bool:
    """Tell whether ``geom_model`` holds at least one geometry object."""
    return geom_model is not None and geom_model.ngeoms > 0


def _clean(name: str) -> str:
    """Meshcat splits paths on '/': keep names flat."""
    return name.replace("/", "_")


def _segments(model: pin.Model) -> list[tuple[int, str, np.ndarray]]:
    """Link segments as (parent joint, name, end point in the parent joint frame).

    One segment per joint (from its parent joint's origin to its own origin) plus, for leaf
    joints, one to the farthest frame attached to them (the tool / end-effector frame).
    """
    segs = [
        (model.parents[j], model.names[j], model.jointPlacements[j].translation.copy())
        for j in range(1, model.njoints)
    ]
    has_child = {model.parents[j] for j in range(1, model.njoints)}
    for j in range(1, model.njoints):
        if j in has_child:
            continue
        tips = [f for f in model.frames if f.parentJoint == j and f.type != pin.FrameType.JOINT]
        if tips:
            tip = max(tips, key=lambda f: np.linalg.norm(f.placement.translation))
            segs.append((j, f"{model.names[j]}_tip", tip.placement.translation.copy()))
    return [s for s in segs if np.linalg.norm(s[2]) > _EPS]


def _cylinder_placement(end: np.ndarray) -> pin.SE3:
    """Placement of a z-aligned cylinder spanning the origin to ``end``."""
    length = float(np.linalg.norm(end))
    quat = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), end / length)
    return pin.SE3(quat.toRotationMatrix(), end / 2.0)


def _geometry_object(
    name: str, joint: int, placement: pin.SE3, shape: coal.ShapeBase, rgba: tuple[float, ...]
) -> pin.GeometryObject:
    """Build a coloured primitive geometry object."""
    obj = pin.GeometryObject(name, int(joint), placement, shape)
    obj.meshColor = np.array(rgba, dtype=float)
    return obj


def _skeleton_geometry(
    model: pin.Model, rgba: tuple[float, ...] | None = None
) -> pin.GeometryModel:
    """Spheres at the joints and cylinders along the links, for models without visuals.

    Args:
        model: Kinematic model.
        rgba: Single colour for everything (the ghost), or None for the default colours.
    """
    segs = _segments(model)
    size = max((float(np.linalg.norm(s[2])) for s in segs), default=0.2)
    radius = 0.04 * size
    geom = pin.GeometryModel()
    for parent, name, end in segs:
        shape = coal.Cylinder(radius, float(np.linalg.norm(end)))
        geom.addGeometryObject(_geometry_object(
            f"skel_link_{_clean(name)}", parent, _cylinder_placement(end), shape,
            rgba or _LINK_RGBA,
        ))
        if name.endswith("_tip"):
            geom.addGeometryObject(_geometry_object(
                f"skel_tip_{_clean(name)}", parent, pin.SE3(np.eye(3), end),
                coal.Sphere(1.2 * radius), rgba or _JOINT_RGBA,
            ))
    for j in range(1, model.njoints):
        geom.addGeometryObject(_geometry_object(
            f"skel_joint_{_clean(model.names[j])}", j, pin.SE3.Identity(),
            coal.Sphere(1.6 * radius), rgba or _JOINT_RGBA,
        ))
    return geom


def _ghost_geometry(model: pin.Model, visual_model: pin.GeometryModel | None) -> pin.GeometryModel:
    """Translucent copy of the visual model (or of the skeleton).

    meshcat 0.3.2 ignores material overrides of Collada (.dae) meshes, so those are sent as
    plain triangle meshes (their coal BVH, whose vertices already include the mesh scale).
    """
    if not _has_geometry(visual_model):
        return _skeleton_geometry(model, GHOST_RGBA)
    ghost = pin.GeometryModel()
    for obj in visual_model.geometryObjects:
        copy = pin.GeometryObject(obj)
        if copy.meshPath.lower().endswith(".dae") and isinstance(copy.geometry, coal.BVHModelBase):
            copy.meshPath = ""
            copy.meshScale = np.ones(3)
        copy.meshColor = np.array(GHOST_RGBA, dtype=float)
        ghost.addGeometryObject(copy)
    return ghost


# --------------------------------------------------------------------------- meshcat server


def _start_viewer(zmq_url: str | None) -> meshcat.Visualizer:
    """Start a meshcat server on localhost (or connect to ``zmq_url``), silently."""
    if zmq_url is not None:
        _probe(zmq_url)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            vis = meshcat.Visualizer(zmq_url=zmq_url)
    except (RuntimeError, OSError, ValueError, zmq.ZMQError) as exc:
        raise VisualizationError(f"Could not start the meshcat server: {exc}") from exc
    vis.window.zmq_socket.setsockopt(zmq.RCVTIMEO, _TIMEOUT_MS)
    vis.window.zmq_socket.setsockopt(zmq.LINGER, 0)
    return vis


def _probe(zmq_url: str) -> None:
    """Fail fast (instead of hanging) when no meshcat server answers at ``zmq_url``."""
    sock = zmq.Context.instance().socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, _PROBE_TIMEOUT_MS)
    try:
        sock.connect(zmq_url)
        sock.send(b"url")
        sock.recv()
    except zmq.ZMQError as exc:
        raise VisualizationError(
            f"No meshcat server answers at {zmq_url!r} ({exc}); start one with `meshcat-server` "
            "or pass zmq_url=None to start one automatically."
        ) from exc
    finally:
        sock.close()


def _live(zmq_url: str | None) -> meshcat.Visualizer:
    """Viewer for :func:`show`: a new connection, or the reusable local server."""
    global _live_viewer
    if zmq_url is not None:
        return _start_viewer(zmq_url)
    if _live_viewer is not None and _live_viewer.window.server_proc.poll() is not None:
        close_viewers()  # the server died: forget it and start a new one
    if _live_viewer is None:
        _live_viewer = _start_viewer(None)
    return _live_viewer


def _close_viewer(vis: meshcat.Visualizer) -> None:
    """Close the ZMQ socket and stop the server process if this viewer started it."""
    window = vis.window
    window.zmq_socket.close(linger=0)
    proc = getattr(window, "server_proc", None)
    if proc is None:
        return
    if proc.poll() is None:
        proc.kill()
    proc.wait(timeout=10)
    for pipe in (proc.stdout, proc.stderr):
        if pipe is not None:
            pipe.close()


def _request(func: Callable[..., _T], *args: object) -> _T:
    """Call a meshcat command, turning ZMQ failures into VisualizationError."""
    try:
        return func(*args)
    except zmq.ZMQError as exc:
        raise VisualizationError(f"The meshcat server did not answer: {exc}") from exc


# --------------------------------------------------------------------------- scene + animation


def _populate(
    vis: meshcat.Visualizer,
    model: pin.Model,
    visual_model: pin.GeometryModel | None,
    collision_model: pin.GeometryModel | None,
    t: np.ndarray,
    q: np.ndarray,
    q_ref: np.ndarray | None,
    fps: float,
    loop: bool,
) -> None:
    """Load the robot (and ghost) into ``vis`` and send the animation."""
    frames = _frame_indices(t, fps)
    visual = visual_model if _has_geometry(visual_model) else _skeleton_geometry(model)
    tracks = [(_load(vis, model, visual, collision_model, ROBOT_ROOT), q[frames])]
    if q_ref is not None:
        ghost = _ghost_geometry(model, visual_model)
        tracks.append((_load(vis, model, ghost, None, GHOST_ROOT, GHOST_RGBA), q_ref[frames]))
    anim = Animation(default_framerate=fps)
    for viz, qs in tracks:
        _set_static(vis, viz, qs[0])
        _record(anim, vis, viz, qs)
    points = np.vstack([_frame_positions(model, qs) for _, qs in tracks])
    link = max((float(np.linalg.norm(m.translation)) for m in model.jointPlacements), default=0.0)
    _set_camera(vis, points, link)
    repetitions = _LOOP_REPETITIONS if loop else 1
    _request(lambda: vis.set_animation(anim, play=True, repetitions=repetitions))


def _frame_positions(model: pin.Model, qs: np.ndarray) -> np.ndarray:
    """World positions of every frame of ``model`` at every configuration, shape (N, 3)."""
    data = model.createData()
    points = []
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        points.extend(oMf.translation.copy() for oMf in data.oMf)
    return np.array(points)


def _set_camera(vis: meshcat.Visualizer, points: np.ndarray, link: float) -> None:
    """Place the default camera so that it sees the swept volume diagonally from the front-right.

    meshcat 0.3.2 keeps the orbit target at the world origin; the camera position is given in
    the y-up ``rotated`` frame, where world (x, y, z) is (x, z, -y).

    Args:
        vis: Viewer.
        points: World positions of the robot's frames over the motion, shape (N, 3).
        link: Margin for bodies beyond the last frame (the longest link length), m.
    """
    low, high = points.min(axis=0), points.max(axis=0)
    reach = max(float(np.max(np.linalg.norm(points, axis=1))) + link, 0.3)
    eye = (low + high) / 2.0 + 1.3 * reach * _VIEW_DIR / np.linalg.norm(_VIEW_DIR)
    camera = vis["/Cameras/default/rotated/<object>"]
    _request(camera.set_property, "position", [float(eye[0]), float(eye[2]), float(-eye[1])])


def _load(
    vis: meshcat.Visualizer,
    model: pin.Model,
    visual: pin.GeometryModel,
    collision: pin.GeometryModel | None,
    root: str,
    rgba: tuple[float, ...] | None = None,
) -> MeshcatVisualizer:
    """Create a Pinocchio MeshcatVisualizer on ``vis`` and upload its meshes under ``root``."""
    viz = MeshcatVisualizer(model, collision, visual)
    try:
        viz.initViewer(viewer=vis)
        viz.loadViewerModel(rootNodeName=root, visual_color=None if rgba is None else list(rgba))
    except zmq.ZMQError as exc:
        raise VisualizationError(f"The meshcat server did not answer: {exc}") from exc
    return viz


def _placements(
    viz: MeshcatVisualizer, q: np.ndarray
) -> Iterator[tuple[str, np.ndarray, np.ndarray]]:
    """Yield (node name, pose without scale, mesh scale) of every geometry at ``q``."""
    pin.forwardKinematics(viz.model, viz.data, q)
    groups = [(pin.GeometryType.VISUAL, viz.visual_model, viz.visual_data)]
    if viz.collision_model is not None:
        groups.append((pin.GeometryType.COLLISION, viz.collision_model, viz.collision_data))
    for gtype, geom_model, geom_data in groups:
        pin.updateGeometryPlacements(viz.model, viz.data, geom_model, geom_data)
        for gid, obj in enumerate(geom_model.geometryObjects):
            pose = geom_data.oMg[gid].copy()
            if isinstance(obj.geometry, (coal.Plane, coal.Halfspace)):
                pose.translation += pose.rotation @ (obj.geometry.d * obj.geometry.n)
            yield viz.getViewerNodeName(obj, gtype), pose.homogeneous, np.asarray(obj.meshScale)


def _set_static(vis: meshcat.Visualizer, viz: MeshcatVisualizer, q: np.ndarray) -> None:
    """Place every geometry at ``q`` (the pose shown before / without the animation)."""
    for name, pose, scale in _placements(viz, q):
        _request(vis[name].set_transform, pose @ np.diag(np.append(scale, 1.0)))


def _record(
    anim: Animation, vis: meshcat.Visualizer, viz: MeshcatVisualizer, qs: np.ndarray
) -> None:
    """Add one position + quaternion keyframe per frame for every geometry node.

    The mesh scale is part of the static transform and is not animated, so the keyframes use
    the unscaled pose (a scaled matrix would give a wrong quaternion).
    """
    for k, q in enumerate(qs):
        with anim.at_frame(vis, k) as frame:
            for name, pose, _ in _placements(viz, q):
                frame[name].set_transform(pose)
