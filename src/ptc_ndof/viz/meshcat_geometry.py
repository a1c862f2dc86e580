"""Geometry drawn by the meshcat viewers: the sphere-and-cylinder skeleton of a model
without visuals, and the translucent ghost of the reference."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

__all__ = [
    "GHOST_CHOICES",
    "GHOST_RGBA",
    "ghost_geometry",
    "ghost_rgba",
    "has_geometry",
    "skeleton_geometry",
]

GHOST_CHOICES = (
    (0.1, 0.8, 0.25, 0.35),  # green
    (0.85, 0.1, 0.75, 0.35),  # magenta
    (0.0, 0.8, 0.9, 0.35),  # cyan
    (0.95, 0.85, 0.1, 0.35),  # yellow
    (0.15, 0.35, 1.0, 0.35),  # blue
)
"""Colours (and opacity) the reference ghost may take: :func:`ghost_rgba` picks the one
farthest from every link colour of the robot shown beside it."""
GHOST_RGBA = GHOST_CHOICES[0]
"""The ghost's colour beside the skeleton drawn for a model without visuals."""

_LINK_RGBA = (0.55, 0.6, 0.7, 1.0)
_JOINT_RGBA = (0.95, 0.55, 0.1, 1.0)


def ghost_rgba(visual_model: pin.GeometryModel | None) -> tuple[float, ...]:
    """The colour of :data:`GHOST_CHOICES` whose smallest RGB distance to the link colours
    (``meshColor``) of ``visual_model`` is largest; without visuals, to the skeleton's link
    and joint colours."""
    if visual_model is None or not has_geometry(visual_model):
        links = np.array([_LINK_RGBA[:3], _JOINT_RGBA[:3]])
    else:
        links = np.array([obj.meshColor[:3] for obj in visual_model.geometryObjects], float)
    gaps = [float(np.min(np.linalg.norm(links - np.array(c[:3]), axis=1))) for c in GHOST_CHOICES]
    return GHOST_CHOICES[int(np.argmax(gaps))]


_EPS = 1e-9


def has_geometry(geom_model: pin.GeometryModel | None) -> bool:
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


def skeleton_geometry(model: pin.Model, rgba: tuple[float, ...] | None = None) -> pin.GeometryModel:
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
        geom.addGeometryObject(
            _geometry_object(
                f"skel_link_{_clean(name)}",
                parent,
                _cylinder_placement(end),
                shape,
                rgba or _LINK_RGBA,
            )
        )
        if name.endswith("_tip"):
            geom.addGeometryObject(
                _geometry_object(
                    f"skel_tip_{_clean(name)}",
                    parent,
                    pin.SE3(np.eye(3), end),
                    coal.Sphere(1.2 * radius),
                    rgba or _JOINT_RGBA,
                )
            )
    for j in range(1, model.njoints):
        geom.addGeometryObject(
            _geometry_object(
                f"skel_joint_{_clean(model.names[j])}",
                j,
                pin.SE3.Identity(),
                coal.Sphere(1.6 * radius),
                rgba or _JOINT_RGBA,
            )
        )
    return geom


def ghost_geometry(
    model: pin.Model,
    visual_model: pin.GeometryModel | None,
    rgba: tuple[float, ...] | None = None,
) -> pin.GeometryModel:
    """Translucent copy of the visual model (or of the skeleton), in ``rgba`` (default
    :func:`ghost_rgba` of the visual model).

    meshcat 0.3.2 ignores material overrides of Collada (.dae) meshes, so those are sent as
    plain triangle meshes (their coal BVH, whose vertices already include the mesh scale).
    """
    rgba = ghost_rgba(visual_model) if rgba is None else rgba
    if visual_model is None or not has_geometry(visual_model):
        return skeleton_geometry(model, rgba)
    ghost = pin.GeometryModel()
    for obj in visual_model.geometryObjects:
        copy = pin.GeometryObject(obj)
        if copy.meshPath.lower().endswith(".dae") and isinstance(copy.geometry, coal.BVHModelBase):
            copy.meshPath = ""
            copy.meshScale = np.ones(3)
        copy.meshColor = np.array(rgba, dtype=float)
        ghost.addGeometryObject(copy)
    return ghost
