"""A :class:`~ptc_ndof.simulation.result.Result` as a pandas DataFrame (long format) or an
xarray Dataset, and its one-line summary (the ``repr``).

Both libraries are optional (``pip install "ptc-ndof[pandas]"`` / ``"ptc-ndof[xarray]"``) and
imported only when a conversion is asked for.

Long format: one row per (time, joint) with the URDF joint names, the per-joint arrays as
columns and the per-step scalars (``J_hat``, ``step_time``) repeated on each joint's row, so
``df.pivot(index="t", columns="joint", values="e1")`` or a seaborn ``hue="joint"`` work
directly. ``q`` is the measured joint angle in velocity coordinates (``q_ref ⊖ e1``), which
equals the configuration for revolute and prismatic joints and is an angle for continuous ones.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import MissingDependencyError

if TYPE_CHECKING:
    from ptc_ndof.simulation.result import Result

__all__ = ["JOINT_COLUMNS", "STEP_COLUMNS", "joint_names", "summary_line", "to_pandas", "to_xarray"]

JOINT_COLUMNS = ("q", "v", "q_ref", "v_ref", "e1", "tau", "s", "l_hat", "bellman")
"""Per-joint quantities, one value per (time, joint)."""
STEP_COLUMNS = ("J_hat", "step_time")
"""Per-step quantities, one value per time."""
UNITS = {
    "t": "s",
    "q": "rad",
    "v": "rad/s",
    "q_ref": "rad",
    "v_ref": "rad/s",
    "e1": "rad",
    "tau": "N·m",
    "s": "rad/s",
    "l_hat": "rad/s²",
    "bellman": "-",
    "J_hat": "-",
    "step_time": "s",
}


def joint_names(result: Result) -> list[str]:
    """The URDF names of the run's joints (``meta["joint_names"]``), else joint_1 … joint_n."""
    names = [str(x) for x in result.meta.get("joint_names") or []]
    return names if len(names) == result.n else [f"joint_{j + 1}" for j in range(result.n)]


def _per_joint(result: Result) -> dict[str, np.ndarray]:
    """{column: (T, n) array} of the per-joint quantities (q as the angle q_ref ⊖ e1)."""
    arrays = {name: np.asarray(getattr(result, name)) for name in JOINT_COLUMNS if name != "q"}
    arrays["q"] = result.q_ref - result.e1
    return {name: arrays[name] for name in JOINT_COLUMNS}


def to_pandas(result: Result) -> Any:
    """Long-format DataFrame: columns ``t``, ``joint`` (categorical, URDF names),
    :data:`JOINT_COLUMNS`, :data:`STEP_COLUMNS`; T × n rows; ``df.attrs["meta"]`` holds the
    run's metadata and ``df.attrs["units"]`` the unit of every column.

    Raises:
        MissingDependencyError: pandas is not installed.
    """
    try:
        import pandas as pd
    except ImportError as exc:
        raise MissingDependencyError(
            'Result.to_pandas needs pandas: pip install pandas (or "ptc-ndof[pandas]")'
        ) from exc
    T, n = result.t.size, result.n
    names = joint_names(result)
    data: dict[str, Any] = {
        "t": np.repeat(result.t, n),
        "joint": pd.Categorical(np.tile(np.array(names, dtype=object), T), categories=names),
    }
    data.update({name: arr.reshape(-1) for name, arr in _per_joint(result).items()})
    data.update({name: np.repeat(getattr(result, name), n) for name in STEP_COLUMNS})
    frame = pd.DataFrame(data)
    frame.attrs["meta"] = dict(result.meta)
    frame.attrs["units"] = dict(UNITS)
    return frame


def to_xarray(result: Result) -> Any:
    """Dataset with dimensions ``t`` (s) and ``joint`` (URDF names): the per-joint arrays on
    (t, joint), ``J_hat`` and ``step_time`` on (t,); every variable carries its ``units``
    attribute; the metadata is in ``attrs`` (scalars as they are, the whole as JSON under
    ``"meta_json"``, so ``to_netcdf`` can write it).

    Raises:
        MissingDependencyError: xarray is not installed.
    """
    try:
        import xarray as xr
    except ImportError as exc:
        raise MissingDependencyError(
            'Result.to_xarray needs xarray: pip install xarray (or "ptc-ndof[xarray]")'
        ) from exc
    variables: dict[str, Any] = {
        name: (("t", "joint"), arr, {"units": UNITS[name]})
        for name, arr in _per_joint(result).items()
    }
    variables.update(
        {
            name: (("t",), np.asarray(getattr(result, name)), {"units": UNITS[name]})
            for name in STEP_COLUMNS
        }
    )
    attrs: dict[str, Any] = {
        k: v
        for k, v in result.meta.items()
        if isinstance(v, (str, int, float)) and not isinstance(v, bool)
    }
    attrs["meta_json"] = json.dumps(result.meta, default=repr)
    return xr.Dataset(
        variables,
        coords={"t": ("t", result.t, {"units": "s"}), "joint": joint_names(result)},
        attrs=attrs,
    )


def summary_line(result: Result) -> str:
    """``Result(ptc-rlc on two-link, sine: 1001 steps, t = 0–1 s, 2 joints, complete,
    ‖e1‖ final 0.012 rad)``: what the run is, without its arrays."""
    meta = result.meta
    what = f"{meta.get('controller', '?')} on {meta.get('robot', '?')}"
    if meta.get("reference") is not None:
        what += f", {meta['reference']}"
    if result.t.size == 0:
        return f"Result({what}: 0 steps, {result.n} joints, {meta.get('status', '?')})"
    final = float(result.error_norm[-1])
    final_text = f"{final:.3g} rad" if math.isfinite(final) else str(final)
    return (
        f"Result({what}: {result.t.size} steps, t = {result.t[0]:g}–{result.t[-1]:g} s, "
        f"{result.n} joints, {meta.get('status', 'complete')}, ‖e1‖ final {final_text})"
    )
