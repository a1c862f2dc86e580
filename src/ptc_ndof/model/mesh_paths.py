"""Mesh paths of a URDF checked before any mesh is read: they stay in their package, and they
name mesh files.

Pinocchio resolves ``package://NAME/rest`` as ``DIR/NAME/rest`` and a relative path as
``DIR/path`` for each package folder DIR (``package_dirs``, ``--package-dir``; by default the
URDF's folder), and reads whatever file that is; ``view --html`` then embeds it in the page.
So a URDF could read ``package://../../secret/file.stl`` or ``/etc/passwd``. Before the
geometry is built, every ``<mesh filename>`` must:

- for ``package://`` (or ``model://``) and relative paths: stay inside its package folder
  (``NAME`` a plain folder name, no ``..`` climbing out of it or of DIR);
- for every path (``file://`` and absolute ones too): end in a mesh format's suffix
  (:data:`MESH_SUFFIXES`), and so must the file a symbolic link points to.

Otherwise :class:`~ptc_ndof.errors.URDFError` names the mesh and says how to fix it.
"""

from __future__ import annotations

import os
import posixpath
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from ptc_ndof.errors import URDFError

__all__ = ["MESH_SUFFIXES", "check_mesh_paths", "mesh_filenames"]

MESH_SUFFIXES = (
    ".stl",
    ".dae",
    ".obj",
    ".ply",
    ".glb",
    ".gltf",
    ".fbx",
    ".3ds",
    ".off",
    ".x3d",
    ".wrl",
)
"""Suffixes of the mesh formats the loaders read (case does not matter)."""


def mesh_filenames(urdf: Path) -> list[str]:
    """Every ``<mesh filename="...">`` of the URDF, in file order."""
    try:
        root = ET.parse(urdf).getroot()
    except (ET.ParseError, OSError):
        return []  # the URDF checks and Pinocchio report a broken file
    return [m.get("filename", "") for m in root.iter("mesh")]


def _climbs(path: str) -> bool:
    """True when ``path`` (relative, '/'-separated) leaves its folder: '..', '/x', 'a/../..'."""
    norm = posixpath.normpath(path.replace("\\", "/"))
    return norm.startswith("/") or norm == ".." or norm.startswith("../")


def _problem(name: str) -> str | None:
    """What is wrong with one mesh filename (None: nothing)."""
    scheme, sep, rest = name.partition("://")
    if not sep:
        scheme, rest = "", name
    if scheme in ("package", "model"):
        package, _, inside = rest.partition("/")
        if package in ("", ".", "..") or "\\" in package or _climbs(inside or "."):
            return "resolves outside its package folder"
    elif scheme == "" and not os.path.isabs(rest) and _climbs(rest):
        return "resolves outside the package folders"
    elif scheme not in ("", "file", "package", "model"):
        return f"uses the scheme {scheme}://, not package://, model:// or file://"
    if not rest.lower().endswith(MESH_SUFFIXES):
        return f"is not a mesh file (a mesh ends in {', '.join(MESH_SUFFIXES)})"
    return None


def _target(name: str, urdf: Path, dirs: Sequence[str]) -> Path | None:
    """The file Pinocchio would read for ``name`` (None when none exists)."""
    scheme, sep, rest = name.partition("://")
    if not sep:
        rest = name
    if (sep and scheme == "file") or os.path.isabs(rest):
        return Path(rest) if Path(rest).exists() else None
    for folder in dirs:
        candidate = Path(folder) / rest
        if candidate.exists():
            return candidate
    return None


def check_mesh_paths(urdf: Path, package_dirs: Sequence[str]) -> None:
    """URDFError for the first mesh path of ``urdf`` that escapes its package or is no mesh
    (module docstring); nothing is read but the URDF itself."""
    for name in mesh_filenames(urdf):
        problem = _problem(name)
        target = None if problem else _target(name, urdf, package_dirs)
        if target is not None and not str(target.resolve()).lower().endswith(MESH_SUFFIXES):
            problem = f"is a link to {str(target.resolve())!r}, which is not a mesh file"
        if problem:
            shown = name if len(name) <= 120 else name[:119] + "…"
            raise URDFError(
                f"URDF {urdf.name}: the mesh {shown!r} {problem}; meshes are read only "
                f"inside the package folders ({', '.join(package_dirs)[:200]}): fix the path, "
                "or give the folder that holds the package with package_dirs= (--package-dir)"
            )
