"""Robots from example-robot-data: names it knows, its fixed-base arms, RobotWrapper conversion."""

from __future__ import annotations

import functools
import warnings
from pathlib import Path

import numpy as np

from ptc_ndof.errors import RobotLoadError
from ptc_ndof.model.robot import Robot


def load_example_robot_data(name: str) -> Robot:
    import example_robot_data as erd

    if name in FIXED_BASE_ERD:  # erd.load would build (and mesh) the free-flyer model first
        return fixed_base_erd(name, erd_urdf(name))
    try:
        wrapper = erd.load(name)
    except Exception as exc:
        raise RobotLoadError(f"example-robot-data could not load {name!r}: {exc}") from exc
    model = wrapper.model
    if model.joints[1].shortname() == "JointModelFreeFlyer":
        from ptc_ndof.model.registry import EXAMPLE_ROBOT_DATA_ARMS

        raise RobotLoadError(
            f"{name!r} is a floating-base robot; ptc_ndof controls fixed-base arms (try "
            f"{', '.join(EXAMPLE_ROBOT_DATA_ARMS[:5])}, or give the arm's own URDF)"
        )
    robot = from_wrapper(wrapper, name)
    robot.spec = name
    return robot


FIXED_BASE_ERD = ("so100", "so101")
"""example-robot-data arms it loads with a free-flyer root that are fixed-base arms: their URDF
is loaded without the free flyer."""


def erd_urdf(name: str) -> Path:
    """The URDF file of example-robot-data's ``name``, found without loading the robot."""
    from os.path import join

    from example_robot_data.robots_loader import ROBOTS, getModelPath

    loader = ROBOTS[name]
    sub = join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    try:
        return Path(join(loader.model_path or getModelPath(sub), sub))
    except Exception as exc:  # IOError when the data files are missing
        raise RobotLoadError(f"example-robot-data could not find {name!r}: {exc}") from exc


def fixed_base_erd(name: str, urdf: Path) -> Robot:
    """The arm of example-robot-data's ``name`` from its URDF, fixed base (no root joint)."""
    dirs = [str(parent) for parent in urdf.resolve().parents[:5]]  # package:// roots
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # mesh look-ups: the geometry is optional
        robot = Robot.from_urdf(urdf, package_dirs=dirs, name=name, check=False)
    robot.spec = name
    return robot


def from_wrapper(wrapper: object, name: str | None = None) -> Robot:
    """A Robot from a ``pinocchio.RobotWrapper``: model, geometry, ``q0`` and URDF file."""
    model = wrapper.model  # type: ignore[attr-defined]
    label = name or model.name or "robot"
    robot = Robot.from_model(model, name=label)  # checks: floating base, masses
    q0 = getattr(wrapper, "q0", None)
    urdf = getattr(wrapper, "urdf", None)
    return Robot(
        model=model,
        name=label,
        spec=robot.spec,
        visual_model=getattr(wrapper, "visual_model", None),
        collision_model=getattr(wrapper, "collision_model", None),
        q_home=np.zeros(0) if q0 is None else np.asarray(q0, dtype=float),
        urdf_path=Path(urdf).resolve() if isinstance(urdf, (str, Path)) and urdf else None,
    )


@functools.cache
def erd_arms() -> dict[str, tuple[int, int]]:
    """{name: (nq, nv)} of every fixed-base example-robot-data model whose URDF builds (its
    kinematics only: no mesh is read, so the whole list takes a fraction of a second and
    needs no network), in example-robot-data's order; computed once per process."""
    try:
        import pinocchio as pin
        from example_robot_data.robots_loader import ROBOTS
    except Exception:  # pragma: no cover - example-robot-data is a dependency
        return {}
    arms: dict[str, tuple[int, int]] = {}
    for name, loader in ROBOTS.items():
        if getattr(loader, "free_flyer", False) and name not in FIXED_BASE_ERD:
            continue
        try:
            model = pin.buildModelFromUrdf(str(erd_urdf(name)))
        except Exception:  # a model that does not build is not listed
            continue
        if model.nv > 0:
            arms[name] = (int(model.nq), int(model.nv))
    return arms


def erd_names() -> set[str]:
    """Names example-robot-data knows (without loading any)."""
    try:
        from example_robot_data.robots_loader import ROBOTS
    except Exception:  # pragma: no cover - layout changed between versions
        from ptc_ndof.model.registry import EXAMPLE_ROBOT_DATA_ARMS

        return set(EXAMPLE_ROBOT_DATA_ARMS)
    return set(ROBOTS)
