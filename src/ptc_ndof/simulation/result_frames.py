"""A :class:`~ptc_ndof.simulation.result.Result` as a pandas DataFrame (long or wide format)
or an xarray Dataset, and its one-line summary (the ``repr``).

Both libraries are optional (``pip install "ptc-ndof[pandas]"`` / ``"ptc-ndof[xarray]"``) and
imported only when a conversion is asked for.

Long format: one row per (time, joint) with the URDF joint names, the per-joint arrays as
columns and the per-step scalars (``J_hat``, ``step_time``) repeated on each joint's row, so
``df.pivot(index="t", columns="joint", values="e1")`` or a seaborn ``hue="joint"`` work
directly. Wide format (``wide=True``): one row per time (index ``t``), columns
(quantity, joint), so ``df["e1"]`` is a frame of the joints' errors and ``df["q", "elbow"]``
one series; ``J_hat`` and ``step_time`` are the columns (name, ""). ``q`` is the joint angle
(the same coordinates as ``q_ref`` on every arm, continuous joints included).
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import MissingDependencyError

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr

    from ptc_ndof.simulation.result import Result

__all__ = ["JOINT_COLUMNS", "STEP_COLUMNS", "joint_names", "summary_line", "to_pandas", "to_xarray"]

JOINT_COLUMNS = ("q", "v", "q_ref", "v_ref", "e1", "tau", "tau_applied", "s", "l_hat", "bellman")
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
    "tau_applied": "N·m",
    "s": "rad/s",
    "l_hat": "rad/s²",
    "bellman": "-",
    "J_hat": "-",
    "step_time": "s",
}


def joint_names(result: Result) -> list[str]:
    """The URDF names of the run's joints (:attr:`Result.joint_names`)."""
    return result.joint_names


def _per_joint(result: Result) -> dict[str, np.ndarray]:
    """{column: (T, n) array} of the per-joint quantities."""
    return {name: np.asarray(getattr(result, name)) for name in JOINT_COLUMNS}


def to_pandas(result: Result, wide: bool = False) -> pd.DataFrame:
    """Long-format DataFrame: columns ``t``, ``joint`` (categorical, URDF names),
    :data:`JOINT_COLUMNS`, :data:`STEP_COLUMNS`; T × n rows. ``wide=True``: T rows indexed
    by ``t``, columns (quantity, joint). ``df.attrs["meta"]`` holds the run's metadata and
    ``df.attrs["units"]`` the unit of every quantity.

    Raises:
        MissingDependencyError: pandas is not installed.
    """
    try:
        import pandas as pd
    except ImportError as exc:
        raise MissingDependencyError(
            'Result.to_pandas needs pandas: pip install pandas (or "ptc-ndof[pandas]")'
        ) from exc
    if wide:
        return _wide(pd, result)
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


def _wide(pd: Any, result: Result) -> pd.DataFrame:
    """One row per t; columns (quantity, joint), then (J_hat, "") and (step_time, "")."""
    names = joint_names(result)
    blocks = [
        pd.DataFrame(arr, columns=pd.MultiIndex.from_product([[name], names]))
        for name, arr in _per_joint(result).items()
    ]
    blocks += [
        pd.DataFrame({(name, ""): np.asarray(getattr(result, name))}) for name in STEP_COLUMNS
    ]
    frame = pd.concat(blocks, axis=1)
    frame.columns.names = ["quantity", "joint"]
    frame.index = pd.Index(result.t, name="t")
    frame.attrs["meta"] = dict(result.meta)
    frame.attrs["units"] = dict(UNITS)
    return frame


def to_xarray(result: Result) -> xr.Dataset:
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
