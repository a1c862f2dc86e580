"""Validation of user numbers: the one place the positive / finite / integer checks live.

Controllers, the plant, the scenario, the simulation loop, references, gains, certificates and
figures call these functions; every failure is a :class:`~ptc_ndof.errors.ParameterError` (or
:class:`~ptc_ndof.errors.ShapeError`) naming the value and the accepted range. Text and
booleans are rejected as numbers: numpy would silently parse "9.9" or True.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ptc_ndof.errors import ParameterError, ShapeError


def _numbers(name: str, value: Any, sequence: str) -> np.ndarray:
    """``value`` as a float array; ParameterError for text, booleans and non-numbers
    ("{name} must be a number or {sequence}, got ...")."""
    try:
        if has_text(value) or has_bool(value):
            raise TypeError("text and booleans are not numbers")
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{name} must be a number or {sequence}, got {short(value)}") from exc


def per_joint(
    name: str, value: Any, n: int, *, positive: bool = True, allow_zero: bool = False
) -> np.ndarray:
    """Broadcast a scalar or length-n gain to an (n,) float array, with a clear error."""
    arr = _numbers(name, value, f"a list of {n} numbers")
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    elif arr.ndim != 1:
        raise ShapeError(
            f"{name} must be 1-D (one number or a flat list of {n}), got shape {arr.shape}: "
            f"{short(value)}"
        )
    elif arr.shape != (n,):
        raise ShapeError(
            f"{name} has {arr.size} values but the robot has {n} joints; give one number or {n}"
        )
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, got {short(value)}")
    if positive and (np.any(arr < 0) if allow_zero else np.any(arr <= 0)):
        bound = "≥ 0" if allow_zero else "> 0"
        raise ParameterError(f"{name} must be {bound} for every joint, got {short(value)}")
    return arr


def short(value: Any, limit: int = 80) -> str:
    """``repr(value)`` (``str`` for an exception) cut to ``limit`` characters, on one line:
    what an error message quotes of a user's value (a 5 MB string stays a few words)."""
    try:
        text = str(value) if isinstance(value, BaseException) else repr(value)
    except Exception as exc:  # a user object whose repr raises
        text = f"<{type(value).__name__} whose repr raised {type(exc).__name__}>"
    text = " ".join(text[: 4 * limit].split())
    return text if len(text) <= limit else text[: limit - 1] + "…"


def real_array(value: Any) -> np.ndarray | str:
    """``value`` as a fresh float array, or the reason it is none: text, booleans, complex
    numbers and objects are not real numbers (numpy would parse "9.9", read True as 1.0 and
    drop an imaginary part)."""
    try:
        raw = np.asarray(value)
    except Exception as exc:  # ragged nesting, a user object whose __array__ raises
        return f"not an array of numbers ({type(exc).__name__}: {short(exc)})"
    if raw.dtype.kind == "c":
        return "complex numbers (the imaginary part would be dropped)"
    if raw.dtype.kind == "b" or has_bool(value):
        return "booleans, not numbers"
    if raw.dtype.kind not in "fiu":
        if raw.dtype.kind in "SU" or has_text(value):
            return "text, not numbers"
        try:
            raw = raw.astype(float)
        except (TypeError, ValueError):
            return "not numbers"
    return np.array(raw, dtype=float)


def finite_or_none(value: Any) -> float | None:
    """``value`` as a finite float, or None when it is text, a bool, non-numeric or not finite."""
    if isinstance(value, (str, bytes, bool, np.bool_)):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _float(name: str, value: Any, what: str) -> float:
    """``value`` as a float (inf and nan allowed), or ParameterError saying it is no number."""
    try:
        if isinstance(value, (str, bytes, bool, np.bool_)):
            raise TypeError("not a number")
        return float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(
            f"{name} must be {what}, got {short(value)} (a {type(value).__name__}: give an int "
            "or a float)"
        ) from exc


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def finite_scalar(name: str, value: Any, unit: str = "") -> float:
    """A finite float (any sign), or ParameterError naming it."""
    x = _float(name, value, f"a finite number{_unit(unit)}")
    if not math.isfinite(x):
        raise ParameterError(f"{name} must be a finite number{_unit(unit)}, got {short(value)}")
    return x


def positive_scalar(name: str, value: Any, unit: str = "") -> float:
    """A finite float > 0, or ParameterError naming it (text and booleans are not numbers)."""
    x = _float(name, value, f"a finite number > 0{_unit(unit)}")
    if not (math.isfinite(x) and x > 0):
        raise ParameterError(f"{name} must be finite and > 0{_unit(unit)}, got {short(value)}")
    return x


def nonnegative_scalar(name: str, value: Any, unit: str = "") -> float:
    """A finite float ≥ 0, or ParameterError naming it."""
    x = _float(name, value, f"a number ≥ 0{_unit(unit)}")
    if not (math.isfinite(x) and x >= 0):
        raise ParameterError(f"{name} must be a number ≥ 0{_unit(unit)}, got {short(value)}")
    return x


def positive_bound(name: str, value: Any, unit: str = "") -> float:
    """A float > 0 where inf is allowed (it disables the bound), or ParameterError."""
    what = f"a number > 0{_unit(unit)} (inf disables it)"
    x = _float(name, value, what)
    if not x > 0:  # nan fails too
        raise ParameterError(f"{name} must be {what}, got {short(value)}")
    return x


def integer(
    name: str, value: Any, minimum: int = 0, unit: str = "", *, integral_floats: bool = False
) -> int:
    """An int ≥ ``minimum`` (bools are not integers), or ParameterError naming it.

    Args:
        name: What the value is, for the message.
        value: The value.
        minimum: Smallest accepted value.
        unit: Appended to the range in the message, e.g. "(steps)".
        integral_floats: Also accept 2.0 (the CLI parses ``--plant delay_steps=2`` as a float).
    """
    if integral_floats and isinstance(value, (float, np.floating)) and float(value).is_integer():
        value = int(value)
    if isinstance(value, bool) or not (isinstance(value, (int, np.integer)) and value >= minimum):
        raise ParameterError(
            f"{name} must be an integer ≥ {minimum}{_unit(unit)}, got {short(value)}"
        )
    return int(value)


def seed(value: Any, name: str = "seed") -> int:
    """A random seed: an integer ≥ 0 (the one seed check of Scenario, Plant and sweeps)."""
    return integer(name, value, 0)


def nonnegative_values(name: str, value: Any) -> np.ndarray:
    """A number or a 1-D sequence of numbers, all finite and ≥ 0, as a float array."""
    arr = _numbers(name, value, "a list of numbers (one per joint)")
    if arr.ndim > 1 or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError(
            f"{name} must be finite and ≥ 0 (one number or one per joint), got {short(value)}"
        )
    return arr


def boolean(name: str, value: Any) -> bool:
    """True or False (numpy booleans too), or ParameterError naming it."""
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name} must be True or False, got {short(value)}")
    return bool(value)


def has_text(value: Any) -> bool:
    """True for a string or a (nested) sequence holding one: numpy would parse "9.9" silently."""
    if isinstance(value, (str, bytes)):
        return True
    if isinstance(value, (list, tuple)):
        return any(has_text(v) for v in value)
    return (
        isinstance(value, np.ndarray)
        and value.dtype.kind in "SUO"
        and any(has_text(v) for v in value.ravel().tolist())
    )


def has_bool(value: Any) -> bool:
    """True for a bool or a (nested) sequence / array holding one: numpy reads True as 1.0."""
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, (list, tuple)):
        return any(has_bool(v) for v in value)
    return (
        isinstance(value, np.ndarray)
        and value.dtype.kind in "bO"
        and (value.dtype.kind == "b" or any(has_bool(v) for v in value.ravel().tolist()))
    )
