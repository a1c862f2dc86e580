"""Scene and animation: load the robot (and its ghost) into a meshcat viewer, place the
camera, size the ground grid and record one keyframe per animation frame."""

from __future__ import annotations

from collections.abc import Iterator

import coal
import meshcat
import numpy as np
import pinocchio as pin
import zmq
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from ptc_ndof.errors import VisualizationError
from ptc_ndof.viz.meshcat_geometry import (
    ghost_geometry,
    ghost_rgba,
    has_geometry,
    skeleton_geometry,
)
from ptc_ndof.viz.meshcat_server import request

__all__ = ["GHOST_ROOT", "ROBOT_ROOT", "frame_indices", "populate"]

ROBOT_ROOT = "robot"
"""Meshcat node (under ``/meshcat``) holding the robot."""
GHOST_ROOT = "reference"
"""Meshcat node (under ``/meshcat``) holding the reference ghost."""

_LOOP_REPETITIONS = 1_000_000
_VIEW_DIR = np.array([1.0, -1.2, 0.7])
_MESHCAT_GRID_HALF = 10.0  # m, half-width of meshcat's default /Grid (THREE.GridHelper(20, 40))
_GRID_FILL = 0.55  # grid half-width / horizontal distance of the camera from the base


def frame_indices(t: np.ndarray, fps: float) -> np.ndarray:
    """Pick the samples nearest to the frame times t[0], t[0] + 1/fps, ... (<= t[-1])."""
    n_frames = int(np.floor((t[-1] - t[0]) * fps + 1e-6)) + 1
    if t.size == 1:
        return np.zeros(n_frames, dtype=int)
    times = t[0] + np.arange(n_frames) / fps
    hi = np.clip(np.searchsorted(t, times), 1, t.size - 1)
    lo = hi - 1
    return np.where(np.abs(t[hi] - times) < np.abs(times - t[lo]), hi, lo)


def populate(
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
    frames = frame_indices(t, fps)
    visual = visual_model if has_geometry(visual_model) else skeleton_geometry(model)
    tracks = [(_load(vis, model, visual, collision_model, ROBOT_ROOT), q[frames])]
    if q_ref is not None:
        rgba = ghost_rgba(visual_model)
        ghost = ghost_geometry(model, visual_model, rgba)
        tracks.append((_load(vis, model, ghost, None, GHOST_ROOT, rgba), q_ref[frames]))
    anim = Animation(default_framerate=fps)
    for viz, qs in tracks:
        _set_static(vis, viz, qs[0])
        _record(anim, vis, viz, qs)
    points = np.vstack([_frame_positions(model, qs) for _, qs in tracks])
    link = max((float(np.linalg.norm(m.translation)) for m in model.jointPlacements), default=0.0)
    eye = _set_camera(vis, points, link)
    _set_grid(vis, eye)
    repetitions = _LOOP_REPETITIONS if loop else 1
    request(lambda: vis.set_animation(anim, play=True, repetitions=repetitions))


def _frame_positions(model: pin.Model, qs: np.ndarray) -> np.ndarray:
    """World positions of every frame of ``model`` at every configuration, shape (N, 3)."""
    data = model.createData()
    points: list[np.ndarray] = []
    for q in qs:
        pin.framesForwardKinematics(model, data, q)
        points.extend(oMf.translation.copy() for oMf in data.oMf)
    return np.array(points)


def _set_camera(vis: meshcat.Visualizer, points: np.ndarray, link: float) -> np.ndarray:
    """Place the default camera so that it sees the swept volume diagonally from the front-right.

    meshcat 0.3.2 keeps the orbit target at the world origin; the camera position is given in
    the y-up ``rotated`` frame, where world (x, y, z) is (x, z, -y).

    Args:
        vis: Viewer.
        points: World positions of the robot's frames over the motion, shape (N, 3).
        link: Margin for bodies beyond the last frame (the longest link length), m.

    Returns:
        The camera position in world coordinates, m.
    """
    low, high = points.min(axis=0), points.max(axis=0)
    reach = max(float(np.max(np.linalg.norm(points, axis=1))) + link, 0.3)
    eye = (low + high) / 2.0 + 1.3 * reach * _VIEW_DIR / np.linalg.norm(_VIEW_DIR)
    camera = vis["/Cameras/default/rotated/<object>"]
    request(camera.set_property, "position", [float(eye[0]), float(eye[2]), float(-eye[1])])
    return eye


def _set_grid(vis: meshcat.Visualizer, eye: np.ndarray) -> None:
    """Shrink meshcat's 20 m ground grid (z = 0, centred on the base) to a square of half-width
    ``_GRID_FILL`` × the camera's horizontal distance, in 0.1 m steps.

    The default grid reaches 10 m past the camera on every side; its lines then cross the
    camera plane and the viewer draws only their far ends, a band near the horizon behind the
    robot. Sized this way the whole grid lies in front of the camera, under the robot.
    """
    half = max(0.1, round(_GRID_FILL * float(np.hypot(eye[0], eye[1])), 1))
    scale = half / _MESHCAT_GRID_HALF
    request(vis["/Grid"].set_property, "scale", [scale, scale, scale])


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
        request(vis[name].set_transform, pose @ np.diag(np.append(scale, 1.0)))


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
