"""What every matplotlib figure of runs shares: runs as ``{label: Result}``, their line styles,
legend labels, joint look-up by URDF name or index, the Tc marker, legends placed outside
the data, the effort-limit lines and the robot's name for titles. No matplotlib import here
(the functions draw on axes they are given)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import PtcError, VisualizationError
from ptc_ndof.viz.palette import controller_colour, controller_label, controller_of

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ptc_ndof.simulation.result import Result

__all__ = [
    "FLOOR",
    "REF_STYLE",
    "effort_limits",
    "joint_columns",
    "joint_name",
    "legend_label",
    "legend_outside",
    "log_norm",
    "mark_Tc",
    "robot_name",
    "robot_title",
    "runs_of",
    "styles",
    "timed_Tc",
    "zoom_window",
]

DASHES = ("-", "--", "-.", ":")  # 1st, 2nd, ... run of the same controller
REF_STYLE: dict[str, Any] = {
    "color": "black",
    "linestyle": "--",
    "linewidth": 1.0,
    "label": "reference",
}
FLOOR = 1e-7  # rad, lower clip of ‖e1‖ on log axes (log(0) is not drawable)


def runs_of(results: Mapping[str, Result] | Result) -> dict[str, Result]:
    """Normalise to {label: Result}, checking that there is something to draw."""
    from ptc_ndof.simulation.result import Result

    if isinstance(results, Result):
        results = {str(results.meta.get("controller", "run")): results}
    runs = dict(results)
    if not runs:
        raise VisualizationError("nothing to plot: give at least one Result")
    for label, res in runs.items():
        if not isinstance(res, Result):
            raise VisualizationError(f"{label!r} is a {type(res).__name__}, not a Result")
        if res.t.size == 0:
            raise VisualizationError(f"the run {label!r} is empty (0 samples); nothing to plot")
    return runs


def styles(runs: Mapping[str, Result]) -> list[dict[str, Any]]:
    """Line style per run: the controller's palette colour; the k-th run of one controller
    (k = 0, 1, ...) gets the k-th dash pattern, so variants stay apart in one colour. Each
    later run is drawn thinner and above the earlier ones, so a run that lies on another
    (the Baseline under PTC-RLC) still shows at its edges."""
    seen: dict[str, int] = {}
    out = []
    for i, (label, res) in enumerate(runs.items()):
        name = controller_of(label, res.meta)
        key = name if name is not None else label
        k = seen.get(key, 0)
        seen[key] = k + 1
        out.append(
            {
                "color": controller_colour(name) if name is not None else "0.4",
                "linestyle": DASHES[k % len(DASHES)],
                "linewidth": max(0.6, 1.8 - 0.45 * i),
                "zorder": 2 + i,
            }
        )
    return out


def legend_label(label: str, res: Result) -> str:
    """The run's label as a legend shows it: a registry name as the display name, with the
    status of a run that did not complete."""
    label = controller_label(label)  # "ptc-rlc" → "PTC-RLC"; other labels unchanged
    status = res.meta.get("status", "complete")
    if status == "complete":
        return label
    return f"{label} ({status} at t = {res.t[-1]:.2f} s)"


def joint_columns(res: Result, joints: Sequence[str | int] | str | int | None) -> list[int]:
    """Columns of ``joints`` (URDF names or indices; None: all) in ``res``.

    Raises:
        VisualizationError: a joint the run does not have (the message lists its joints).
    """
    if joints is None:
        return list(range(res.n))
    if isinstance(joints, (str, int, np.integer)):
        joints = [joints]
    try:
        return [res.joint_index(j) for j in joints]
    except PtcError as exc:
        raise VisualizationError(str(exc)) from exc


def joint_name(res: Result, joint: int) -> str:
    """The URDF name of joint ``joint`` (0-based) of a run, or "joint <joint + 1>" when the
    run did not record names."""
    names = res.meta.get("joint_names") or []
    return str(names[joint]) if 0 <= joint < len(names) else f"joint {joint + 1}"


def timed_Tc(res: Result) -> float | None:
    """Tc of a run whose controller has a predefined time (its class's ``takes_Tc``), else None."""
    from ptc_ndof.controllers import controller_class
    from ptc_ndof.errors import UnknownNameError

    try:
        if not controller_class(str(res.meta.get("controller", "ptc-rlc"))).takes_Tc:
            return None
    except UnknownNameError:
        return None
    tc = res.meta.get("Tc")
    return float(tc) if tc is not None else None


def mark_Tc(ax: Axes, Tc: float | None, colour: str = "0.3", label: str | None = None) -> None:
    """A dotted vertical line at Tc (nothing for None)."""
    if Tc is not None and np.isfinite(Tc):
        ax.axvline(
            Tc,
            color=colour,
            linestyle=":",
            linewidth=1.4,
            label=label if label is not None else f"Tc = {Tc:g} s",
        )


def log_norm(res: Result) -> np.ndarray:
    """‖e1‖ floored at :data:`FLOOR` for a log axis."""
    return np.maximum(res.error_norm, FLOOR)


def zoom_window(runs: Mapping[str, Result], width: float) -> tuple[float, float]:
    """A window of ``width`` s in the steady state, shared by all runs (ends at the shortest)."""
    end = min(float(r.t[-1]) for r in runs.values())
    start = max(0.0, end - width)
    return start, end


def legend_outside(ax: Axes, **kw: Any) -> None:
    """The axes' legend to the right of its data (the constrained layout makes room)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kw)


def effort_limits(res: Result) -> np.ndarray | None:
    """(n,) N·m limits the plant clipped the torque to, or None when it did not saturate."""
    plant = res.meta.get("plant") or {}
    limits = res.meta.get("effort_limit")
    if not limits or not (plant.get("saturate") or plant.get("torque_limit") is not None):
        return None
    return np.array([np.inf if x is None else x for x in limits], dtype=float)


def robot_name(meta: Mapping[str, Any]) -> str:
    """The name of a run's robot (``meta["robot"]``) for a title; see :func:`robot_title`."""
    return robot_title(meta.get("robot", ""))


def robot_title(spec: object) -> str:
    """A robot spec as a title shows it: a URDF path becomes its file name without the
    suffix, a loaded robot its name; a registry name stays as it is."""
    name = getattr(spec, "name", None)
    if isinstance(name, str) and not isinstance(spec, (str, Path)):
        return name
    text = str(spec)
    if text.endswith((".urdf", ".xml")) or "/" in text or "\\" in text:
        return Path(text.replace("\\", "/")).stem
    return text
