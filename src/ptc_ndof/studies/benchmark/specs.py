"""Benchmark specs: a controller or a plant as text, ``NAME[:OPTION=VALUE[:OPTION=VALUE...]]``.

- a controller: a registry name, optionally with parameter overrides, e.g. ``ctpd:kp=400``
  (a value ``a/b/c`` is per joint);
- a plant: an engine (``pinocchio`` or ``mujoco``) with :class:`~ptc_ndof.plant.PlantParams`
  overrides, e.g. ``mujoco:damping=0.5:armature=0.01``. In a comma-separated list an option
  may also follow a comma: ``mujoco:damping=0.5,armature=0.01`` is one plant.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from ptc_ndof.controllers import CONTROLLERS, controller_class
from ptc_ndof.errors import ParameterError, UnknownNameError
from ptc_ndof.plant import ENGINES, PlantParams

__all__ = ["Spec", "names", "parse_specs"]

_SEP = ":"


@dataclass(frozen=True)
class Spec:
    """One parsed controller or plant spec.

    Attributes:
        label: The normalised text, ``name:opt=value:...`` (the row's cell).
        name: Registry name (controller) or engine (plant).
        options: Parameter overrides (controller Params fields, PlantParams fields).
    """

    label: str
    name: str
    options: dict[str, Any]


def _value(text: str) -> Any:
    """'0.5' → 0.5, '1/2/3' → [1.0, 2.0, 3.0] (per joint), 'true' → True, else the text."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        values = [float(p) for p in text.split("/")]
    except ValueError:
        return text.strip()
    return values[0] if len(values) == 1 else values


def _pieces(specs: str | Iterable[str], kind: str) -> list[str]:
    """The specs as a list of texts, options after a comma joined to the spec before it."""
    if isinstance(specs, str):
        specs = specs.split(",")
    elif not isinstance(specs, Iterable):
        raise ParameterError(
            f"{kind}s must be a comma-separated string or a list of specs, got {specs!r}"
        )
    out: list[str] = []
    for raw in specs:
        if not isinstance(raw, str):
            raise ParameterError(
                f"each {kind} spec must be text like 'name:option=value', got {raw!r}"
            )
        piece = raw.strip()
        if not piece:
            continue
        head = piece.split(_SEP, 1)[0]
        if "=" in head and out:  # "mujoco:damping=0.5,armature=0.01": an option of the last
            out[-1] += _SEP + piece
        else:
            out.append(piece)
    if not out:
        raise ParameterError(f"no {kind} given; name at least one")
    return out


def _fields(kind: str, name: str) -> tuple[str, ...]:
    if kind == "plant":
        return tuple(f.name for f in dataclasses.fields(PlantParams) if f.name != "engine")
    return tuple(f.name for f in dataclasses.fields(controller_class(name).Params))


def parse_specs(specs: str | Iterable[str], kind: str) -> list[Spec]:
    """Parse controller or plant specs (``kind``: "controller" or "plant").

    Raises:
        UnknownNameError: unknown controller or engine name.
        ParameterError: an option that is not ``NAME=VALUE``, names no parameter of that
            controller (or PlantParams field), is set twice, or a spec is listed twice.
    """
    known = tuple(CONTROLLERS) if kind == "controller" else tuple(ENGINES)
    out: list[Spec] = []
    for text in _pieces(specs, kind):
        name, *items = (part.strip() for part in text.split(_SEP))
        if name not in known:
            raise UnknownNameError(
                f"unknown {kind} {name!r} in {text!r}; known: {', '.join(known)}"
            )
        fields = _fields(kind, name)
        options: dict[str, Any] = {}
        written: list[str] = []
        for item in items:
            key, eq, value = item.partition("=")
            key = key.strip()
            if not eq or not key or not value.strip():
                raise ParameterError(
                    f"{kind} spec {text!r}: {item!r} is not OPTION=VALUE "
                    f"(e.g. {name}{_SEP}{fields[0]}=1.0)"
                )
            if key not in fields:
                raise ParameterError(
                    f"{kind} spec {text!r}: {key!r} is not a parameter of "
                    f"{name}; known: {', '.join(fields)}"
                )
            if key in options:
                raise ParameterError(f"{kind} spec {text!r} sets {key!r} twice")
            options[key] = _value(value)
            written.append(f"{key}={value.strip()}")
        label = _SEP.join([name, *written])
        if any(s.label == label for s in out):
            raise ParameterError(f"{kind} {label!r} is listed twice")
        out.append(Spec(label, name, options))
    return out


def names(values: str | Iterable[str], kind: str, known: Sequence[str] | None) -> list[str]:
    items = _pieces(values, kind)
    if known is not None:
        bad = [v for v in items if v not in known]
        if bad:
            raise UnknownNameError(f"unknown {kind} {bad[0]!r}; known: {', '.join(known)}")
    if len(set(items)) != len(items):
        raise ParameterError(f"a {kind} is listed twice in {items}")
    return items
