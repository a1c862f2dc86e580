"""Validation of user numbers, shared by controllers and the plant (errors, not asserts).

Text and booleans are rejected as numbers: numpy would silently parse "9.9" or True.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ptc_ndof.errors import ParameterError, ShapeError


def per_joint(name: str, value: Any, n: int, *, positive: bool = True,
              allow_zero: bool = False) -> np.ndarray:
    """Broadcast a scalar or length-n gain to an (n,) float array, with a clear error."""
    try:
        if has_text(value):
            raise TypeError("text is not a number")
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be a number or a list of {n} numbers, got {value!r}") \
            from exc
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    elif arr.shape != (n,):
        raise ShapeError(
            f"{name} has {arr.size} values but the robot has {n} joints; give one number or {n}"
        )
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    if positive and (np.any(arr < 0) if allow_zero else np.any(arr <= 0)):
        bound = "≥ 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {bound} for every joint, got {value!r}")
    return arr


def positive_scalar(name: str, value: Any, unit: str = "") -> float:
    """A finite float > 0, or ParameterError naming it (text and booleans are not numbers)."""
    try:
        if isinstance(value, (str, bytes, bool, np.bool_)):
            raise TypeError("not a number")
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f"{name} must be a number (int or float, not {type(value).__name__}), got {value!r}"
        ) from exc
    if not (math.isfinite(x) and x > 0):
        raise ParameterError(f"{name} must be finite and > 0{(' ' + unit) if unit else ''}, "
                             f"got {value!r}")
    return x


def has_text(value: Any) -> bool:
    """True for a string or a (nested) sequence holding one: numpy would parse "9.9" silently."""
    if isinstance(value, (str, bytes)):
        return True
    if isinstance(value, (list, tuple)):
        return any(has_text(v) for v in value)
    return isinstance(value, np.ndarray) and value.dtype.kind in "SUO" and any(
        has_text(v) for v in value.ravel().tolist())
