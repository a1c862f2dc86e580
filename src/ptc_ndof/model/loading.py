"""Loading a robot from a spec: a shipped name, an example-robot-data name, ``chain:N``, a
URDF path, a :class:`~ptc_ndof.model.robot.Robot`, a ``pin.Model`` or a ``RobotWrapper``
(the list is in :mod:`ptc_ndof.model.robot`'s docstring), with the default locks.

A spec given by name or path is parsed once per process: :func:`load_robot` keeps the loaded
robot (keyed by spec, locks, package folders and, for a file, its size and modification
time) and hands every caller a :meth:`~ptc_ndof.model.robot.Robot.copy` of its own, so a
sweep, a tune or a benchmark reads the URDF and its meshes once. The warnings of the first
load are repeated on every later one. :func:`clear_robot_cache` empties it.
"""

from __future__ import annotations

import threading
import warnings
from collections import OrderedDict
from collections.abc import Hashable, Sequence
from pathlib import Path

import pinocchio as pin

from ptc_ndof.errors import UnknownNameError
from ptc_ndof.model import generator, registry
from ptc_ndof.model.erd import erd_arms, erd_names, from_wrapper, load_example_robot_data
from ptc_ndof.model.robot import Robot

RobotSpec = str | Path | Robot | pin.Model
"""What names a robot: a registry or example-robot-data name, ``chain:N``, a URDF path, a
loaded :class:`Robot` or a ``pin.Model`` (:func:`load_robot` also takes a RobotWrapper)."""

# Fingers carry no load in the tracking task; lock them by default (7-DOF Panda arm).
DEFAULT_LOCKS: dict[str, tuple[str, ...]] = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
}


def is_robot_wrapper(obj: object) -> bool:
    """True for a ``pinocchio.RobotWrapper`` (what ``example_robot_data.load`` returns)."""
    wrapper = getattr(pin, "RobotWrapper", None)
    return wrapper is not None and isinstance(obj, wrapper)


def robot_name(text: str) -> str:
    """A shipped or example-robot-data name in its registry spelling, whatever the case
    ("UR5" → "ur5", "Panda" → "panda", "CHAIN:6" → "chain:6"); a path or an unknown name is
    returned as it is."""
    text = text.strip()
    if text.lower().startswith("chain:"):
        return text.lower()
    if text in registry.SHIPPED or is_path_spec(text):
        return text
    names = {name.lower(): name for name in (*registry.SHIPPED, *sorted(erd_names()))}
    return names.get(text.lower(), text)


def is_path_spec(text: str) -> bool:
    """A spec that names a file (a .urdf/.xml name, a path with a separator, an existing
    file), not a registry, example-robot-data or generated robot."""
    return text.endswith((".urdf", ".xml")) or "/" in text or "\\" in text or _exists(text)


def robot_label(spec: object) -> str:
    """A JSON-able label of a robot spec: the string itself, or a Robot's spec / name."""
    if isinstance(spec, Robot):
        return spec.spec or spec.name
    if isinstance(spec, pin.Model):
        return spec.name or "pin.Model"
    return str(spec)


_CACHE_SIZE = 32  # robots kept (least recently used dropped first)
_cache: OrderedDict[Hashable, tuple[Robot, list[warnings.WarningMessage]]] = OrderedDict()
_cache_lock = threading.Lock()
_warned: dict[
    str | tuple[str, type[Warning], int], int
] = {}  # warn_explicit's registry: a repeated warning shows once


def _rewarn(w: warnings.WarningMessage) -> None:
    """Issue a recorded warning again, once per message under the default filter."""
    warnings.warn_explicit(
        str(w.message), w.category, w.filename, w.lineno, module=__name__, registry=_warned
    )


def clear_robot_cache() -> None:
    """Forget every robot :func:`load_robot` has parsed (the next load reads the files)."""
    with _cache_lock:
        _cache.clear()


def _cache_key(
    text: str, lock: Sequence[str] | None, package_dirs: Sequence[str] | None
) -> Hashable | None:
    """The key of a name or path spec, or None when it cannot be cached (unhashable locks)."""
    stamp: tuple[int, int] | None = None
    path = Path(text)
    try:
        if path.is_file():
            info = path.stat()
            stamp = (info.st_mtime_ns, info.st_size)
            text = str(path.resolve())
        locks = None if lock is None else ((lock,) if isinstance(lock, str) else tuple(lock))
        dirs = None if package_dirs is None else tuple(str(d) for d in package_dirs)
        key = (text, locks, dirs, stamp)
        hash(key)
    except (OSError, TypeError, ValueError):
        return None
    return key


def load_robot(
    spec: str | Path | Robot | pin.Model | pin.RobotWrapper = "two-link",
    lock: Sequence[str] | None = None,
    package_dirs: Sequence[str] | None = None,
) -> Robot:
    """Load a robot from a spec (see module docstring) and lock the requested joints.

    Args:
        spec: Shipped name, example-robot-data name, ``chain:N[:planar]``, URDF path, a
            :class:`Robot` (returned as is), a ``pin.Model`` or a ``pinocchio.RobotWrapper``.
        lock: Joint names to lock at the home configuration (a single name may be a
            string). ``None`` uses the robot's default (the Panda's two fingers); ``[]``
            locks nothing.
        package_dirs: Folders where ``package://`` mesh URIs are resolved.

    Raises:
        UnknownNameError: ``spec`` is neither a known name nor an existing file.
        RobotLoadError: the file or model is unusable, or a lock names no joint.
    """
    if isinstance(spec, Robot):
        return spec.locked(lock) if lock else spec
    if isinstance(spec, pin.Model):
        robot = Robot.from_model(spec)
        return robot.locked(lock) if lock else robot
    if is_robot_wrapper(spec):
        robot = from_wrapper(spec)
        return robot.locked(lock) if lock else robot
    text = robot_name(str(spec))
    key = _cache_key(text, lock, package_dirs)
    with _cache_lock:
        hit = _cache.get(key) if key is not None else None
        if hit is not None:
            _cache.move_to_end(key)
    if hit is not None:
        for w in hit[1]:
            _rewarn(w)
        return hit[0].copy()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = _load_text(text, lock, package_dirs)
    for w in caught:
        _rewarn(w)
    if key is not None:
        with _cache_lock:
            _cache[key] = (robot.copy(), list(caught))
            while len(_cache) > _CACHE_SIZE:
                _cache.popitem(last=False)
    return robot


def _load_text(text: str, lock: Sequence[str] | None, package_dirs: Sequence[str] | None) -> Robot:
    """Parse a name or path spec (no cache)."""
    if text.startswith("chain:"):
        robot = _load_chain(text)
    elif text in registry.SHIPPED:
        robot = Robot.from_urdf(registry.shipped_path(text), name=text, check=False)
        robot.spec = text
    elif is_path_spec(text):
        robot = Robot.from_urdf(text, package_dirs=package_dirs)
    elif text in erd_names():
        robot = load_example_robot_data(text)
    else:
        raise UnknownNameError(_unknown_robot(text))
    locks = (
        DEFAULT_LOCKS.get(text, ())
        if lock is None
        else ((lock,) if isinstance(lock, str) else tuple(lock))
    )
    return robot.locked(locks) if locks else robot


def robot_dofs() -> dict[str, tuple[int, int, int]]:
    """{name: (DOF as loaded, joints locked by default, nq)} of the shipped robots and of
    every fixed-base example-robot-data model that builds (kinematics only: no mesh is read,
    no network is asked, the list takes well under a second)."""
    out = {}
    for name in registry.SHIPPED:
        model = pin.buildModelFromUrdf(str(registry.shipped_path(name)))
        out[name] = (int(model.nv), 0, int(model.nq))
    for name, (nq, nv) in erd_arms().items():
        locked = len(DEFAULT_LOCKS.get(name, ()))
        out[name] = (nv - locked, locked, nq)
    return out


def _unknown_robot(text: str) -> str:
    """The message for a robot name that is neither registered nor a file."""
    import difflib

    known = sorted(registry.available_robots())
    close = difflib.get_close_matches(text.lower(), [*known, *sorted(erd_names())], n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    arms = erd_arms()
    others = [name for name in ("kinova", "ur5_limited", "bravo7_no_ee", "baxter") if name in arms]
    return (
        f"unknown robot {text!r}{hint}. Known names: {', '.join(known)}. Any fixed-base "
        f"example-robot-data arm works too (e.g. {', '.join(others)}; `ptc-ndof robots` lists "
        "them all with their DOF), or give a path to a .urdf file"
    )


def _exists(text: str) -> bool:
    """Path(text).exists(), False for a name no file system accepts (too long, NUL byte)."""
    try:
        return Path(text).exists()
    except (OSError, ValueError):
        return False


def _load_chain(text: str) -> Robot:
    parts = text.split(":")
    planar = len(parts) == 3 and parts[2] == "planar"
    if len(parts) not in (2, 3) or (len(parts) == 3 and not planar) or not parts[1].isdigit():
        raise UnknownNameError(
            f"bad chain spec {text!r}: write chain:N (e.g. chain:7) or chain:N:planar"
        )
    path = generator.chain(int(parts[1]), planar=planar)
    robot = Robot.from_urdf(path, name=text, check=False)
    robot.spec = text
    return robot
