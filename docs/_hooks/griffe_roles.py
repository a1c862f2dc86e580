"""Griffe extension: the docstrings' Sphinx roles (``:func:`x```) become site links.

The docstrings are written for Sphinx-style reading (``:class:`~ptc_ndof.model.robot.Robot```,
``:meth:`read_csv```). mkdocstrings renders Markdown, so each role is turned into an optional
autorefs link to the object's page: ``~`` keeps only the last name as the text, a relative name
is looked up from the object, its class, its module and the package; a target the site does not
render (numpy, Pinocchio, ...) stays as code without a link instead of failing the build.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|attr|data|exc|obj|const):`(?P<body>[^`]+)`")
TITLED = re.compile(r"^(?P<title>.+?)\s*<(?P<target>[^>]+)>$")


def _resolve(obj: griffe.Object, target: str) -> str:
    """Canonical path of ``target`` seen from ``obj`` (``target`` itself if nothing matches)."""
    scopes = [obj, obj.parent, obj.module, obj.package]
    candidates = [target] + [f"{scope.path}.{target}" for scope in scopes if scope is not None]
    for path in candidates:
        try:
            found = obj.modules_collection[path]
        except (KeyError, ValueError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            continue
        try:
            return found.final_target.path if found.is_alias else found.path
        except (griffe.AliasResolutionError, griffe.CyclicAliasError):
            return path
    return target


def _convert(obj: griffe.Object, text: str) -> str:
    def link(m: re.Match[str]) -> str:
        body = m["body"].strip()
        titled = TITLED.match(body)
        if titled:
            title, target = titled["title"], titled["target"]
        else:
            target = body.lstrip("~")
            title = target.rsplit(".", 1)[-1] if body.startswith("~") else target
        path = _resolve(obj, target.lstrip("."))
        return f'<autoref identifier="{path}" optional><code>{title}</code></autoref>'

    return ROLE.sub(link, text)


def _walk(obj: griffe.Object, seen: set[int]) -> None:
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if obj.docstring is not None and ":" in obj.docstring.value:
        obj.docstring.value = _convert(obj, obj.docstring.value)
    for member in obj.members.values():
        if not member.is_alias and isinstance(member, griffe.Object):
            _walk(member, seen)


class SphinxRoles(griffe.Extension):
    """Rewrite Sphinx cross-reference roles once the whole package is loaded."""

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        """Convert the roles of every docstring in the package."""
        _walk(pkg, set())
