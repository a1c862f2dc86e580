"""Guards a URDF passes before any parser that can hang, crash or mislead sees it.

* :func:`check_size`: files above :func:`ptc_ndof.support.limits.max_urdf_bytes` (parsing is
  superlinear: 200 MB took 5 minutes).
* :func:`check_encoding`: UTF-8 (or ASCII) only: urdfdom reads bytes as UTF-8, so a file in
  ISO-8859-1 or UTF-16 fails with a traceback or a bare "XML_ERROR_PARSING".
* :func:`check_numbers`: every number of a joint (origin, axis, limit) and of an inertial is
  finite, a joint axis is not zero, a mass or inertia is not absurd (1e308 kg overflows to
  NaN in the nominal model), and lower <= upper; urdfdom's own message for these is a
  multi-line "joint xml is not initialized correctly".
* :func:`check_depth`: every link is reachable from the root (a loop of links detached from
  the tree is otherwise silently dropped) and the tree is at most
  :func:`ptc_ndof.support.limits.max_depth` links deep (4000 links overflow Pinocchio's stack).
* :func:`check_mass_matrix`: the loaded model's M(q) is finite and positive definite (what a
  gain designer needs; names the joint whose subtree has no mass).
"""

from __future__ import annotations

import codecs
import math
import re
import xml.etree.ElementTree as ET
from collections import deque
from pathlib import Path

import numpy as np

from ptc_ndof.errors import RobotLoadError, URDFError
from ptc_ndof.support.limits import DEPTH_ENV, URDF_SIZE_ENV, max_depth, max_urdf_bytes

__all__ = [
    "MAX_MASS",
    "check_depth",
    "check_encoding",
    "check_mass_matrix",
    "check_numbers",
    "check_size",
]

MAX_MASS = 1e6  # kg (and kg m² for inertia): no arm link weighs more; larger is a units error
_UTF8 = ("utf-8", "utf8", "us-ascii", "ascii")


def _fail(path: Path, what: str, fix: str) -> URDFError:
    return URDFError(f"URDF {path}: {what}; {fix}")


def check_size(path: Path) -> None:
    """URDFError when the file is larger than the limit (``PTC_NDOF_MAX_URDF_MB``)."""
    size, limit = path.stat().st_size, max_urdf_bytes()
    if size > limit:
        raise _fail(
            path,
            f"the file is {size / 1e6:.3g} MB, over the {limit / 1e6:.3g} MB limit "
            "(parsing takes minutes at this size)",
            f"split or simplify it, or raise the limit with {URDF_SIZE_ENV}=<MB>",
        )


def check_encoding(path: Path) -> None:
    """URDFError unless the file is UTF-8 (what urdfdom reads), with the conversion to do."""
    raw = path.read_bytes()
    for bom, name in (
        (codecs.BOM_UTF32_LE, "UTF-32"),
        (codecs.BOM_UTF32_BE, "UTF-32"),
        (codecs.BOM_UTF16_LE, "UTF-16"),
        (codecs.BOM_UTF16_BE, "UTF-16"),
    ):
        if raw.startswith(bom):
            raise _fail(path, f"the file is encoded in {name}", _convert(path, name))
    if raw[:2] in (b"<\x00", b"\x00<"):
        raise _fail(
            path, "the file is encoded in UTF-16 (no byte-order mark)", _convert(path, "UTF-16")
        )
    declared = re.match(rb"\s*<\?xml[^>]*encoding\s*=\s*[\"']([A-Za-z0-9._-]+)[\"']", raw)
    name = declared.group(1).decode("ascii") if declared else "utf-8"
    if name.lower() not in _UTF8:
        raise _fail(
            path,
            f'the file declares encoding="{name}"; Pinocchio reads UTF-8 only',
            _convert(path, name),
        )
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _fail(
            path,
            f"the file is not valid UTF-8 (byte {exc.start})",
            _convert(path, "its encoding (e.g. ISO-8859-1)"),
        ) from exc


def _convert(path: Path, encoding: str) -> str:
    return (
        f"convert it, e.g. `iconv -f {encoding.split(' ')[0]} -t UTF-8 {path.name} > "
        f'{path.stem}_utf8.urdf`, and set encoding="UTF-8" in its <?xml ...?> line'
    )


def _numbers(
    path: Path, owner: str, elem: ET.Element | None, attr: str, count: int
) -> np.ndarray | None:
    """The ``count`` numbers of an attribute (None if absent); URDFError if not finite."""
    if elem is None or elem.get(attr) is None:
        return None
    raw = elem.get(attr, "")
    try:
        values = np.array([float(x) for x in raw.split()], dtype=float)
    except ValueError as exc:
        raise _fail(
            path,
            f'{owner}: <{elem.tag} {attr}="{raw}"> is not {count} number(s)',
            "write plain decimal numbers",
        ) from exc
    if values.size != count or not np.all(np.isfinite(values)):
        raise _fail(
            path,
            f'{owner}: <{elem.tag} {attr}="{raw}"> must be {count} finite number(s)',
            "replace nan/inf by the real value",
        )
    return values


def _finite_or_none(elem: ET.Element | None, attr: str) -> float | None:
    """The attribute as a finite float, or None (absent, not a number, NaN or inf)."""
    try:
        value = float(elem.get(attr, "nan")) if elem is not None else math.nan
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _check_joint_numbers(path: Path, joint: ET.Element) -> None:
    owner = f"joint '{joint.get('name')}'"
    origin, limit = joint.find("origin"), joint.find("limit")
    _numbers(path, owner, origin, "xyz", 3)
    _numbers(path, owner, origin, "rpy", 3)
    axis_tag = joint.find("axis")
    axis = _numbers(path, owner, axis_tag, "xyz", 3)
    if (
        axis is not None
        and axis_tag is not None
        and joint.get("type") != "fixed"
        and float(np.linalg.norm(axis)) < 1e-12
    ):
        raise _fail(
            path,
            f'{owner} has the zero axis "{axis_tag.get("xyz")}"',
            'give the direction it turns or slides about, e.g. xyz="0 0 1"',
        )
    values = {
        attr: _numbers(path, owner, limit, attr, 1)
        for attr in ("lower", "upper", "effort", "velocity")
    }
    lower, upper = values["lower"], values["upper"]
    if (
        joint.get("type") in ("revolute", "prismatic")
        and lower is not None
        and upper is not None
        and lower[0] > upper[0]
    ):
        raise _fail(
            path,
            f"{owner} has lower limit {lower[0]:g} > upper limit {upper[0]:g}",
            "swap them (lower must be <= upper)",
        )


def _check_inertial_numbers(path: Path, link: ET.Element) -> None:
    inertial = link.find("inertial")
    if inertial is None:
        return
    owner = f"link '{link.get('name')}'"
    origin = inertial.find("origin")
    _numbers(path, owner, origin, "xyz", 3)
    _numbers(path, owner, origin, "rpy", 3)
    mass = _finite_or_none(inertial.find("mass"), "value")  # NaN: urdf_check names it
    if mass is not None and abs(mass) > MAX_MASS:
        raise _fail(
            path,
            f"{owner} has mass {mass:g} kg, more than any arm link ({MAX_MASS:g} kg)",
            "check the units (kg) and the exporter",
        )
    inertia = inertial.find("inertia")
    for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        value = _finite_or_none(inertia, key)
        if value is not None and abs(value) > MAX_MASS:
            raise _fail(
                path,
                f"{owner} has {key} = {value:g} kg m², more than any arm link",
                "check the units (kg m²) and the exporter",
            )


def check_numbers(path: Path, root: ET.Element) -> None:
    """URDFError for a NaN/inf number, a zero axis, an absurd mass, or lower > upper."""
    for joint in root.findall("joint"):
        _check_joint_numbers(path, joint)
    for link in root.findall("link"):
        _check_inertial_numbers(path, link)


def check_depth(path: Path, root: ET.Element) -> None:
    """URDFError for links detached from the root (a loop) or a tree deeper than the limit.

    Call after the tree check (one root, one parent per link, known link names).
    """
    names = [link.get("name", "") for link in root.findall("link")]
    children: dict[str, list[str]] = {name: [] for name in names}
    has_parent: set[str] = set()
    for joint in root.findall("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is None or child is None:
            continue
        children.setdefault(parent.get("link", ""), []).append(child.get("link", ""))
        has_parent.add(child.get("link", ""))
    roots = [name for name in names if name not in has_parent]
    if len(roots) != 1:
        return  # the tree check names the problem
    depth, queue, limit = {roots[0]: 0}, deque([roots[0]]), max_depth()
    while queue:
        name = queue.popleft()
        for kid in children.get(name, []):
            if kid in depth:
                continue
            depth[kid] = depth[name] + 1
            if depth[kid] > limit:
                raise _fail(
                    path,
                    f"the kinematic tree is deeper than {limit} links (link "
                    f"'{kid}' is {depth[kid]} joints from the root); Pinocchio's "
                    "recursive algorithms would overflow the stack",
                    f"use a shallower model, or raise the limit with {DEPTH_ENV}=<links>",
                )
            queue.append(kid)
    detached = [name for name in names if name not in depth]
    if detached:
        shown = ", ".join(f"'{n}'" for n in detached[:5]) + (" ..." if len(detached) > 5 else "")
        raise _fail(
            path,
            f"links {shown} are not connected to the root '{roots[0]}' (their joints form a loop)",
            "URDF is a tree: break the loop and attach them to the tree with a joint",
        )


def check_mass_matrix(robot: object, q: np.ndarray | None = None) -> None:
    """RobotLoadError when M(q) of ``robot`` is not finite or not positive definite.

    The message names the first joint whose diagonal entry is zero or not finite: nothing it
    moves has mass (a link without <inertial>), its axis is zero, or a mass overflowed.
    """
    import pinocchio as pin

    model = robot.model  # type: ignore[attr-defined]
    q = robot.q_home if q is None else q  # type: ignore[attr-defined]
    with np.errstate(all="ignore"):
        M = pin.crba(model, model.createData(), q)
        M = np.triu(M) + np.triu(M, 1).T
        ok = bool(np.all(np.isfinite(M)))
        eig = np.linalg.eigvalsh(M) if ok else np.array([math.nan])
    scale = float(np.max(np.abs(np.diag(M)))) if ok and M.size else 1.0
    if ok and eig[0] > 1e-12 * max(scale, 1e-300):
        return
    diag = np.diag(M)
    bad = np.flatnonzero(~np.isfinite(diag) | (diag <= 1e-12 * max(scale, 1e-300)))
    names = [model.names[i] for i in range(1, model.njoints)]
    joint = names[int(bad[0])] if bad.size and len(names) == len(diag) else "?"
    what = "is not finite" if not ok else "is singular (not positive definite)"
    raise RobotLoadError(
        f"the joint-space inertia M(q) of {getattr(robot, 'name', 'the robot')!r} {what}, "
        f"first at joint {joint!r}: nothing it moves has mass (a link without <inertial>), its "
        "axis is zero, or a mass is absurd; fix the URDF (or pass every gain yourself)"
    )
