"""The n-link serial-chain generator: :func:`chain` writes the URDF of a generated arm.

The arm is built with yourdfpy's object model (imported on first use: it pulls in trimesh,
~2 s) with physically consistent cylinder links and load-scaled effort limits.
"""

from __future__ import annotations

import hashlib
import math
import numbers
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import ParameterError

if TYPE_CHECKING:
    import yourdfpy
    from yourdfpy.urdf import Joint, Link, Material
    from yourdfpy.urdf import Robot as URDFRobot

__all__ = ["GRAVITY", "MAX_CHAIN_LINKS", "TIP_FRAME", "chain"]

MAX_CHAIN_LINKS = 500
"""Largest ``n`` accepted by :func:`chain`."""

GRAVITY = 9.81
"""Gravity used to size the effort limits, m/s^2."""

_DEFAULT_LINK_LENGTH = 0.3
_DEFAULT_LINK_MASS = 2.0
_MASS_TAPER = 0.85  # m_i = m_0 * 0.85**i ...
_MIN_TIP_FRACTION = 0.2  # ... but long chains taper more gently: m_tip >= 0.2 * m_0.
_RADIUS_PER_LENGTH = 1.0 / 7.5  # first-link radius: 0.04 m for a 0.3 m link.
_POSITION_LIMIT = 0.9 * math.pi
_VELOCITY_LIMIT = 3.0  # rad/s
_EFFORT_SAFETY = 3.0  # effort = 3 x static gravity torque at full horizontal stretch.
_LINK_COLORS = (
    ("ptc_orange", (0.93, 0.53, 0.13, 1.0)),
    ("ptc_grey", (0.62, 0.64, 0.68, 1.0)),
)
_BASE_COLOR = ("ptc_dark", (0.2, 0.2, 0.22, 1.0))
TIP_FRAME = "tip"
"""Name of the fixed end-effector frame at the end of every generated chain."""


def _yd() -> Any:
    """yourdfpy's URDF object model (``yourdfpy.urdf``), imported on first use."""
    import yourdfpy.urdf

    return yourdfpy.urdf


def _sig(x: float, digits: int = 10) -> float:
    """Round ``x`` to ``digits`` significant digits so the written URDF is short and stable."""
    return float(f"{x:.{digits}g}")


def _validate_n(n: object) -> int:
    """Return ``n`` as an int, or raise ParameterError if it is not an integer in range."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        raise ParameterError(
            f"chain(n): n must be an integer number of links, got {n!r} "
            f"({type(n).__name__}); pass e.g. chain(3) or 'chain:3'."
        )
    if not 1 <= int(n) <= MAX_CHAIN_LINKS:
        raise ParameterError(
            f"chain(n): n must be between 1 and {MAX_CHAIN_LINKS}, got {n}; "
            "choose a number of links in that range."
        )
    return int(n)


def _validate_positive(name: str, value: float | None) -> None:
    """Raise ParameterError unless ``value`` is None or a finite number > 0."""
    if value is None:
        return
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        raise ParameterError(
            f"chain(): {name} must be a finite number > 0, got {value!r}; "
            f"pass a positive value or leave it as None for the default."
        )


def _link_masses(n: int, first_mass: float) -> list[float]:
    """Masses from base to tip: geometric taper 0.85 per link, at most 5x over the chain."""
    ratio = _MASS_TAPER if n == 1 else max(_MASS_TAPER, _MIN_TIP_FRACTION ** (1.0 / (n - 1)))
    return [_sig(first_mass * ratio**i, 6) for i in range(n)]


def _link_radii(masses: list[float], link_length: float) -> list[float]:
    """Cylinder radii giving every link the same density as the first one."""
    r0 = link_length * _RADIUS_PER_LENGTH
    return [_sig(r0 * math.sqrt(m / masses[0]), 6) for m in masses]


def _cylinder_inertia(mass: float, radius: float, length: float) -> np.ndarray:
    """Inertia of a uniform solid cylinder along z about its centre of mass, kg m^2."""
    i_xx = _sig(mass * (3.0 * radius**2 + length**2) / 12.0)
    i_zz = _sig(mass * radius**2 / 2.0)
    return np.diag([i_xx, i_xx, i_zz])


def _effort_limits(masses: list[float], link_length: float) -> list[float]:
    """Per-joint effort: 3 x gravity torque of the outboard links at full stretch, rounded up."""
    efforts = []
    for i in range(len(masses)):
        arm = sum(
            m * ((k - i) * link_length + 0.5 * link_length) for k, m in enumerate(masses) if k >= i
        )
        efforts.append(float(max(1, math.ceil(_EFFORT_SAFETY * GRAVITY * arm))))
    return efforts


def _translation(x: float, y: float, z: float) -> np.ndarray:
    """Homogeneous 4x4 transform with a pure translation."""
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def _material(name: str, rgba: tuple[float, ...]) -> Material:
    """Return a named material with an inline colour (meshcat shows it via Pinocchio)."""
    yd = _yd()
    return yd.Material(name=name, color=yd.Color(rgba=np.array(rgba)))


def _base_link(radius: float) -> Link:
    """Massless root link with a small pedestal drawn just below the first joint."""
    yd = _yd()
    height = _sig(0.5 * radius)
    visual = yd.Visual(
        name="base_visual",
        origin=_translation(0.0, 0.0, -0.5 * height),
        geometry=yd.Geometry(cylinder=yd.Cylinder(radius=_sig(1.5 * radius), length=height)),
        material=_material(*_BASE_COLOR),
    )
    return yd.Link(name="base_link", visuals=[visual])


def _arm_link(i: int, mass: float, radius: float, length: float) -> Link:
    """Link ``i`` (1-based): a solid cylinder along its local z axis, COM at mid-link."""
    yd = _yd()
    mid = _translation(0.0, 0.0, 0.5 * length)
    inertial = yd.Inertial(origin=mid, mass=mass, inertia=_cylinder_inertia(mass, radius, length))
    visual = yd.Visual(
        name=f"link_{i}_visual",
        origin=mid.copy(),
        geometry=yd.Geometry(cylinder=yd.Cylinder(radius=radius, length=length)),
        material=_material(*_LINK_COLORS[(i - 1) % len(_LINK_COLORS)]),
    )
    return yd.Link(name=f"link_{i}", inertial=inertial, visuals=[visual])


def _arm_joint(i: int, axis: tuple[float, float, float], offset: float, effort: float) -> Joint:
    """Revolute joint ``i`` (1-based) between link i-1 and link i, ``offset`` above link i-1."""
    yd = _yd()
    parent = "base_link" if i == 1 else f"link_{i - 1}"
    limit = yd.Limit(
        effort=effort,
        velocity=_VELOCITY_LIMIT,
        lower=_sig(-_POSITION_LIMIT),
        upper=_sig(_POSITION_LIMIT),
    )
    return yd.Joint(
        name=f"joint_{i}",
        type="revolute",
        parent=parent,
        child=f"link_{i}",
        origin=_translation(0.0, 0.0, offset),
        axis=np.array(axis, dtype=float),
        limit=limit,
    )


def _joint_axis(i: int, planar: bool) -> tuple[float, float, float]:
    """Axis of joint ``i`` (0-based): all y when planar, else alternating z, y, z, y..."""
    if planar or i % 2 == 1:
        return (0.0, 1.0, 0.0)
    return (0.0, 0.0, 1.0)


def _chain_robot(
    n: int, planar: bool, length: float, first_mass: float, effort: float | None
) -> URDFRobot:
    """Build the yourdfpy robot of an n-link chain (see :func:`chain`)."""
    yd = _yd()
    masses = _link_masses(n, first_mass)
    radii = _link_radii(masses, length)
    efforts = [float(effort)] * n if effort is not None else _effort_limits(masses, length)
    links = [_base_link(radii[0])]
    joints = []
    for i in range(1, n + 1):
        links.append(_arm_link(i, masses[i - 1], radii[i - 1], length))
        offset = 0.0 if i == 1 else length
        joints.append(_arm_joint(i, _joint_axis(i - 1, planar), offset, efforts[i - 1]))
    links.append(yd.Link(name=TIP_FRAME))
    joints.append(
        yd.Joint(
            name="tip_joint",
            type="fixed",
            parent=f"link_{n}",
            child=TIP_FRAME,
            origin=_translation(0.0, 0.0, length),
        )
    )
    name = f"chain_{n}{'_planar' if planar else ''}"
    return yd.Robot(name=name, links=links, joints=joints)


def _default_chain_path(
    n: int, planar: bool, length: float, first_mass: float, effort: float | None
) -> Path:
    """Cache-file path; non-default parameters add a short hash so files never collide."""
    stem = f"chain_{n}{'_planar' if planar else ''}"
    if (length, first_mass, effort) != (_DEFAULT_LINK_LENGTH, _DEFAULT_LINK_MASS, None):
        key = f"{length!r}|{first_mass!r}|{effort!r}".encode()
        stem += "_" + hashlib.sha1(key).hexdigest()[:10]
    return Path(tempfile.gettempdir()) / "ptc_ndof" / f"{stem}.urdf"


def _write_if_changed(model: yourdfpy.URDF, path: Path) -> None:
    """Write ``model`` to ``path`` atomically, leaving an identical existing file untouched."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        model.write_xml_file(str(tmp))
        tmp.chmod(0o644)  # mkstemp creates 0600; cache and shipped files are world-readable.
        if path.is_file() and path.read_bytes() == tmp.read_bytes():
            return
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def chain(
    n: int,
    *,
    planar: bool = False,
    link_length: float = _DEFAULT_LINK_LENGTH,
    link_mass: float | None = None,
    path: str | Path | None = None,
    effort: float | None = None,
) -> Path:
    """Write the URDF of an n-link serial arm and return its path.

    At q = 0 the arm points straight up (+z). Link ``i`` is a uniform solid cylinder of length
    ``link_length`` along its local z axis (centre of mass at mid-link); masses taper from the
    base, ``m_i = link_mass * 0.85**i`` (for chains longer than 10 links the taper is gentler,
    so the tip keeps 20 % of the base mass) and radii follow so all links share one density.
    Joints are revolute with limits +-0.9 pi rad, 3 rad/s and an effort of 3 x the gravity
    torque of the outboard links at full horizontal stretch (rounded up to 1 N m). Axes
    alternate z, y, z, y... (a genuinely 3-D arm) or are all y when ``planar`` (a vertical
    planar arm moving against gravity along -z). A fixed frame named ``"tip"`` marks the end.

    Args:
        n: Number of links / revolute joints, 1 to 500.
        planar: If True all joint axes are y (motion in the x-z plane).
        link_length: Length of every link, m.
        link_mass: Mass of the first (base) link, kg; default 2.0.
        path: Output file; default a deterministic cache file under
            ``<tempdir>/ptc_ndof/`` (e.g. ``chain_6.urdf``, ``chain_6_planar.urdf``).
        effort: Effort limit applied to every joint, N m; default load-scaled (see above).

    Returns:
        Path of the written URDF. The content depends only on the arguments, and an
        identical existing file is left untouched (safe for concurrent workers).

    Raises:
        ParameterError: If ``n`` is not an integer in [1, 500] or a length, mass or effort
            is not a finite positive number.
    """
    n = _validate_n(n)
    for name, value in (("link_length", link_length), ("link_mass", link_mass), ("effort", effort)):
        _validate_positive(name, value)
    length = float(link_length)
    first_mass = _DEFAULT_LINK_MASS if link_mass is None else float(link_mass)
    robot = _chain_robot(n, bool(planar), length, first_mass, effort)
    out = (
        Path(path)
        if path is not None
        else _default_chain_path(n, bool(planar), length, first_mass, effort)
    )
    model = _yd().URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    _write_if_changed(model, out)
    return out
