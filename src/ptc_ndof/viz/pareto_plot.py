"""The Pareto figure: error against effort, one row of panels per robot (error against torque
TV, error against peak torque), one front per controller in the library's palette. Every
complete trial is a faint dot, the front (the controller's non-dominated gain sets, its
defaults included) a step line,
the gain set chosen at each effort weight a marker, the default gains a cross. Matplotlib's
Figure API on an Agg canvas, no pyplot."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ptc_ndof.errors import VisualizationError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_pareto"]

_AXES = (("torque_tv", "torque TV, N·m/s"), ("peak_torque", "peak |τ|, N·m"))


def _xy(rows: list[dict[str, Any]], x: str) -> tuple[list[float], list[float]]:
    xs, ys = [], []
    for r in rows:
        a, b = r.get(x), r.get("ss_rms")
        ok = r.get("status") == "complete" and all(
            isinstance(v, (int, float)) and math.isfinite(v) and v > 0 for v in (a, b)
        )
        if ok:
            xs.append(float(a))  # type: ignore[arg-type]
            ys.append(float(b))  # type: ignore[arg-type]
    return xs, ys


def _front(xs: list[float], ys: list[float]) -> tuple[list[float], list[float]]:
    best, fx, fy = math.inf, [], []
    for a, b in sorted(zip(xs, ys, strict=True)):
        if b < best:
            fx.append(a)
            fy.append(b)
            best = b
    return fx, fy


def _panel(ax: Axes, rows: list[dict[str, Any]], x: str, label: str) -> None:
    from ptc_ndof.viz.palette import controller_colour, controller_label

    for ctrl in dict.fromkeys(str(r.get("controller")) for r in rows):
        law = ctrl.split(":", 1)[0]
        colour = controller_colour(law)
        mine = [r for r in rows if str(r.get("controller")) == ctrl]
        trials = [r for r in mine if r.get("effort") is not None]
        xs, ys = _xy(trials, x)
        ax.scatter(xs, ys, s=6, color=colour, alpha=0.25, linewidths=0, zorder=2)
        fx, fy = _front(*_xy(mine, x))  # the default gains are a point of the front too
        ax.step(
            fx,
            fy,
            where="post",
            color=colour,
            linewidth=1.5,
            zorder=3,
            label=controller_label(law) + ctrl[len(law) :],
        )
        cx, cy = _xy([r for r in trials if r.get("chosen")], x)
        ax.scatter(cx, cy, s=26, color=colour, edgecolors="black", linewidths=0.5, zorder=4)
        dx, dy = _xy([r for r in mine if r.get("effort") is None], x)
        ax.scatter(dx, dy, s=40, color=colour, marker="x", linewidths=1.4, zorder=4)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
    ax.set_xlabel(label + " (← less effort)")


def plot_pareto(table: Any, path: str | Path | None = None, *, dpi: int | None = None) -> Figure:
    """Draw a Pareto table (:func:`ptc_ndof.studies.benchmark.pareto.pareto`); save it when
    ``path`` is given.

    Raises:
        VisualizationError: the table has no complete trial, or the figure cannot be written.
    """
    from ptc_ndof.viz.canvas import DPI, _canvas, save_figure

    rows = list(getattr(table, "rows", table))
    if not any(r.get("status") == "complete" for r in rows):
        raise VisualizationError("nothing to plot: the Pareto table has no complete trial")
    robots = list(dict.fromkeys(r.get("robot") for r in rows))
    fig = _canvas(10.0, 3.4 * len(robots) + 0.8)
    grid = fig.subplots(len(robots), len(_AXES), squeeze=False)
    for axes, robot in zip(grid, robots, strict=True):
        mine = [r for r in rows if r.get("robot") == robot]
        for ax, (x, label) in zip(axes, _AXES, strict=True):
            _panel(ax, mine, x, label)
            ax.set_title(f"{robot}: error against {label.split(',')[0]}", fontsize=10)
        axes[0].set_ylabel("ss_rms ‖e1‖, rad (↓ better)")
    handles, labels = grid[0][0].get_legend_handles_labels()
    fig.legend(
        handles,
        labels,
        loc="outside lower center",
        ncols=min(len(labels), 7),
        fontsize=8,
        frameon=False,
    )
    return save_figure(fig, path, dpi=dpi or DPI)
