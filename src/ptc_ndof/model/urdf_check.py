"""URDF sanity checks: :func:`check_urdf` reads a URDF with yourdfpy before Pinocchio does.

It raises :class:`~ptc_ndof.errors.URDFError` for models Pinocchio would reject or silently
corrupt (negative mass, indefinite inertia, missing limits...) and returns warnings
(:class:`~ptc_ndof.errors.URDFWarning`) for the merely incomplete ones.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ptc_ndof.errors import URDFError, URDFWarning
from ptc_ndof.model import urdf_guard

if TYPE_CHECKING:  # yourdfpy pulls in trimesh (~2 s): import it only when a URDF is checked
    import yourdfpy
    from yourdfpy.urdf import Joint, Link
    from yourdfpy.urdf import Robot as URDFRobot

__all__ = ["check_urdf"]

_ACTUATED = ("revolute", "prismatic", "continuous")
_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _fail(path: Path, what: str, fix: str) -> URDFError:
    """Build a URDFError naming the file, the problem and the fix."""
    return URDFError(f"URDF {path}: {what}; {fix}")


def _require_file(path: Path) -> None:
    """Raise URDFError if ``path`` is not an existing file."""
    if not path.exists():
        raise _fail(
            path,
            "path does not exist",
            "check the spelling, or pass the absolute path of a .urdf file",
        )
    if not path.is_file():
        raise _fail(path, "path is not a file", "pass the path of a .urdf file, not a directory")


def _parse_strict(path: Path) -> ET.Element:
    """Parse the XML strictly (yourdfpy silently 'recovers' from broken XML)."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        line, col = getattr(exc, "position", (None, None))
        where = f" at line {line}, column {col}" if line is not None else ""
        raise _fail(
            path,
            f"malformed XML{where}: {exc}",
            "fix the XML syntax (unclosed tag, stray character...)",
        ) from exc
    if root.tag != "robot":
        raise _fail(
            path,
            f"root element is <{root.tag}>, not <robot>",
            "a URDF must have a single <robot name=...> root element",
        )
    return root


def _float_attr(path: Path, elem: ET.Element, attr: str, owner: str) -> float:
    """Return the float value of ``elem``'s attribute ``attr`` or raise URDFError."""
    raw = elem.get(attr)
    if raw is None:
        raise _fail(
            path,
            f"{owner}: <{elem.tag}> has no '{attr}' attribute",
            f'add {attr}="..." (Pinocchio would otherwise drop the element silently)',
        )
    try:
        return float(raw)
    except ValueError as exc:
        raise _fail(
            path,
            f'{owner}: <{elem.tag} {attr}="{raw}"> is not a number',
            "write a plain decimal number",
        ) from exc


def _check_raw_inertial(path: Path, link: ET.Element) -> None:
    """Check that an <inertial> has a numeric <mass value> and a complete <inertia>."""
    owner = f"link '{link.get('name')}'"
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass = inertial.find("mass")
    if mass is None:
        raise _fail(
            path,
            f"{owner}: <inertial> has no <mass>",
            'add <mass value="..."/> in kg (Pinocchio would make the link massless)',
        )
    _float_attr(path, mass, "value", owner)
    inertia = inertial.find("inertia")
    if inertia is None:
        raise _fail(
            path,
            f"{owner}: <inertial> has no <inertia>",
            "add <inertia ixx=.. ixy=.. ixz=.. iyy=.. iyz=.. izz=../> in kg m^2",
        )
    for key in _INERTIA_KEYS:
        _float_attr(path, inertia, key, owner)


def _check_raw_joint(path: Path, joint: ET.Element) -> None:
    """Check a <joint> has a name, a known type and <parent>/<child> links."""
    name = joint.get("name")
    if not name:
        raise _fail(path, "a <joint> has no 'name' attribute", "give every joint a unique name")
    jtype = joint.get("type")
    if jtype not in _JOINT_TYPES:
        raise _fail(
            path, f"joint '{name}' has type {jtype!r}", f"use one of {', '.join(_JOINT_TYPES)}"
        )
    for tag in ("parent", "child"):
        elem = joint.find(tag)
        if elem is None or not elem.get("link"):
            raise _fail(
                path,
                f"joint '{name}' has no <{tag} link=...>",
                f'add <{tag} link="..."/> naming an existing link',
            )


def _check_raw(path: Path, root: ET.Element) -> None:
    """Structural checks on the raw XML that give better messages than yourdfpy's."""
    for link in root.findall("link"):
        if not link.get("name"):
            raise _fail(path, "a <link> has no 'name' attribute", "give every link a unique name")
        _check_raw_inertial(path, link)
    for joint in root.findall("joint"):
        _check_raw_joint(path, joint)


def _load_yourdfpy(path: Path) -> yourdfpy.URDF:
    """Load with yourdfpy (no meshes, no scene graph), wrapping any failure in URDFError."""
    import yourdfpy

    try:
        return yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises bare KeyError/ValueError/AttributeError
        raise _fail(
            path,
            f"yourdfpy could not read it ({type(exc).__name__}: {exc})",
            "check the URDF against the specification",
        ) from exc


def _unique(path: Path, names: list[str], kind: str) -> None:
    """Raise URDFError if a link or joint name is used twice."""
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise _fail(path, f"{kind} name '{name}' is used twice", f"rename one of the {kind}s")
        seen.add(name)


def _check_tree(path: Path, robot: URDFRobot) -> None:
    """Check the links and joints form one tree: known links, one parent each, one root."""
    link_names = [link.name for link in robot.links]
    _unique(path, link_names, "link")
    _unique(path, [joint.name for joint in robot.joints], "joint")
    known = set(link_names)
    parent_of: dict[str, str] = {}
    for joint in robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in known:
                raise _fail(
                    path,
                    f"joint '{joint.name}' has {role} link '{link}' which does not exist",
                    f'add <link name="{link}"/> or fix the name',
                )
        if joint.child in parent_of:
            raise _fail(
                path,
                f"link '{joint.child}' is the child of joints "
                f"'{parent_of[joint.child]}' and '{joint.name}'",
                "a link may have only one parent joint",
            )
        parent_of[joint.child] = joint.name
    roots = [name for name in link_names if name not in parent_of]
    if len(roots) != 1:
        raise _fail(
            path,
            f"expected one root link, found {len(roots)} ({', '.join(roots)})",
            "connect every link to the tree with a joint (and break any loop)",
        )
    if not any(joint.type in _ACTUATED for joint in robot.joints):
        raise _fail(
            path,
            "no actuated (revolute, prismatic or continuous) joints",
            "ptc_ndof controls joint torques; the model needs at least one such joint",
        )


def _children(robot: URDFRobot) -> dict[str, list[str]]:
    """Map each link name to its child link names."""
    out: dict[str, list[str]] = {link.name: [] for link in robot.links}
    for joint in robot.joints:
        out[joint.parent].append(joint.child)
    return out


def _subtree_mass(name: str, links: dict[str, Link], children: dict[str, list[str]]) -> float:
    """Total declared mass of link ``name`` and everything below it."""
    total, stack = 0.0, [name]
    while stack:
        link = links[stack.pop()]
        if link.inertial is not None and link.inertial.mass is not None:
            total += max(float(link.inertial.mass), 0.0)
        stack.extend(children[link.name])
    return total


def _missing_inertial_warning(path: Path, name: str, parent: Joint, subtree: float) -> str:
    """Warning text for a link moved by a joint but lacking an <inertial>."""
    msg = f"URDF {path}: link '{name}' has no <inertial>; Pinocchio will treat it as massless"
    if subtree <= 0.0:
        msg += (
            f", and nothing below joint '{parent.name}' has mass, so the joint-space "
            "inertia matrix will be singular; add an <inertial> to the link"
        )
    return msg


def _inertia_tolerance(eig: np.ndarray) -> float:
    """Numerical tolerance for eigenvalue signs and the triangle inequality."""
    return 1e-12 + 1e-9 * float(np.max(np.abs(eig)))


def _check_inertia(path: Path, name: str, inertia: np.ndarray) -> str | None:
    """Raise for a tensor with a negative principal moment; warn (return the message) for one
    that violates the triangle inequality; None for a legal one.

    Zero or positive semi-definite tensors are legal: a point mass (all zero), a thin rod (one
    zero moment). Pinocchio handles them; M(q) stays positive definite as long as every joint
    moves some mass off its axis.
    """
    if not np.all(np.isfinite(inertia)):
        raise _fail(
            path,
            f"link '{name}' has a non-finite inertia tensor",
            "write finite ixx..izz values in kg m^2",
        )
    eig = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    tol = _inertia_tolerance(eig)
    if eig[0] < -tol:
        raise _fail(
            path,
            f"link '{name}' has an inertia tensor that is not positive "
            "semi-definite (a negative principal moment: eigenvalues "
            f"{np.array2string(eig, precision=4)})",
            "check the signs of ixy/ixz/iyz and that ixx, iyy, izz are >= 0 "
            "(principal moments of a real body are >= 0; all zero is a point mass)",
        )
    if eig[0] + eig[1] < eig[2] - tol:
        return (
            f"URDF {path}: link '{name}' violates the triangle inequality of principal "
            f"moments ({eig[0]:.4g} + {eig[1]:.4g} < {eig[2]:.4g}); no real body has "
            "this inertia, check the CAD export"
        )
    return None


def _check_mass(path: Path, link: Link, moving: bool) -> bool:
    """Raise for an impossible mass; return False for a massless fixed frame (skip inertia)."""
    mass = float(link.inertial.mass)
    inertia = link.inertial.inertia
    if not math.isfinite(mass) or mass < 0.0:
        raise _fail(
            path, f"link '{link.name}' has mass {mass}", "the mass must be a finite number > 0 kg"
        )
    if mass > 0.0:
        return True
    if moving or inertia is None or np.any(inertia != 0.0):
        raise _fail(
            path,
            f"link '{link.name}' has mass 0",
            "give it a positive mass, or, if it is only a frame, remove its "
            "<inertial> and attach it with a fixed joint",
        )
    return False


def _check_links(path: Path, robot: URDFRobot) -> list[str]:
    """Mass / inertia errors and missing-inertial warnings, link by link."""
    parent_joint = {joint.child: joint for joint in robot.joints}
    children = _children(robot)
    links = {link.name: link for link in robot.links}
    issues: list[str] = []
    for link in robot.links:
        joint = parent_joint.get(link.name)
        moving = joint is not None and joint.type != "fixed"
        if link.inertial is None:
            if moving:
                subtree = _subtree_mass(link.name, links, children)
                issues.append(_missing_inertial_warning(path, link.name, joint, subtree))
            continue
        if not _check_mass(path, link, moving):
            continue
        inertia = link.inertial.inertia if link.inertial.inertia is not None else np.zeros((3, 3))
        warning = _check_inertia(path, link.name, inertia)
        if warning:
            issues.append(warning)
    return issues


def _check_limit(path: Path, joint: Joint) -> list[str]:
    """Limit errors (what Pinocchio's URDF parser rejects) and warnings for one joint."""
    limit = joint.limit
    if limit is None:
        if joint.type in ("revolute", "prismatic"):
            raise _fail(
                path,
                f"joint '{joint.name}' is {joint.type} but has no <limit>",
                "add <limit lower=.. upper=.. effort=.. velocity=../> (or make it continuous)",
            )
        message = (
            f"URDF {path}: joint '{joint.name}' has no effort limit; torque saturation "
            "will be disabled for it"
        )
        return [message]
    for attr in ("effort", "velocity"):
        if getattr(limit, attr) is None:
            raise _fail(
                path,
                f"joint '{joint.name}' has a <limit> without '{attr}'",
                f'add {attr}="..." to its <limit> (Pinocchio rejects the file)',
            )
    issues = []
    if limit.effort <= 0:
        issues.append(
            f"URDF {path}: joint '{joint.name}' has effort limit {limit.effort} "
            "(<= 0); set a positive effort or torque saturation will be meaningless"
        )
    if joint.type in ("revolute", "prismatic") and (limit.lower is None or limit.upper is None):
        issues.append(
            f"URDF {path}: joint '{joint.name}' <limit> has no lower/upper; "
            "Pinocchio uses 0 for the missing bound"
        )
    return issues


def _check_joints(path: Path, robot: URDFRobot) -> list[str]:
    """Limit checks for actuated joints and warnings for floating/planar joints."""
    issues: list[str] = []
    for joint in robot.joints:
        if joint.type in _ACTUATED:
            issues.extend(_check_limit(path, joint))
        elif joint.type in ("floating", "planar"):
            issues.append(
                f"URDF {path}: joint '{joint.name}' is {joint.type}; ptc_ndof "
                "controls fixed-base arms, so this joint will not be actuated"
            )
    return issues


def check_urdf(path: str | Path, *, warn: bool = True) -> list[str]:
    """Check a URDF with yourdfpy before it is handed to Pinocchio.

    Errors (raised) are models Pinocchio would reject or silently corrupt: missing file,
    malformed XML, broken link/joint tree, mass < 0 or non-finite, mass 0 on a moving link,
    incomplete <inertial>, an inertia tensor with a negative principal moment (zero and
    positive semi-definite tensors are legal: point masses, thin rods), revolute/prismatic
    joints without
    <limit>, <limit> without effort/velocity, and no actuated joint at all.

    Warnings (returned) are usable but incomplete models: a moving link without <inertial>,
    a continuous joint without effort limit, a non-positive effort limit, missing position
    bounds, triangle-inequality violations of the principal moments, floating/planar joints.
    Links that are only frames (the root, links on fixed joints) may omit <inertial>.

    Args:
        path: The URDF file.
        warn: Also emit every warning with ``warnings.warn(..., URDFWarning)``.

    Returns:
        The warning messages (empty for a clean file).

    Raises:
        URDFError: With a message naming the file, the offending link/joint and the fix.
    """
    file = Path(path)
    _require_file(file)
    urdf_guard.check_size(file)  # before any parser: size, encoding (urdf_guard's docstring)
    urdf_guard.check_encoding(file)
    root = _parse_strict(file)
    _check_raw(file, root)
    urdf_guard.check_numbers(file, root)
    urdf_guard.check_depth(file, root)
    robot = _load_yourdfpy(file).robot
    _check_tree(file, robot)
    issues = _check_links(file, robot) + _check_joints(file, robot)
    if warn:
        for message in issues:
            warnings.warn(message, URDFWarning, stacklevel=2)
    return issues
