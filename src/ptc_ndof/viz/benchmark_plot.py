"""The benchmark figure: error (ss_rms) against torque smoothness (torque TV), one panel per
robot, one marker per run, coloured by controller with the library's palette
(:mod:`ptc_ndof.viz.palette`). Matplotlib's Figure API on an Agg canvas, no pyplot."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ptc_ndof.errors import VisualizationError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_benchmark"]

_SHAPES = ("o", "s", "^", "D", "v", "P", "X")  # one per plant, in the table's order


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def _law(label: str) -> str:
    """Registry name of a controller spec ("ctpd:kp=400" → "ctpd")."""
    return str(label).split(":", 1)[0]


def _style(name: str) -> tuple[str, str]:
    """(colour, display label) of a controller registry name."""
    from ptc_ndof.viz.palette import controller_colour, controller_label

    return controller_colour(name), controller_label(name)


def _unique(rows: list[dict[str, Any]], key: str) -> list[Any]:
    return list(dict.fromkeys(row.get(key) for row in rows))


_Labels = tuple[list[tuple[str, float, float, str]], list[tuple[float, float]]]


def _panel(ax: Axes, rows: list[dict[str, Any]], plants: list[Any]) -> _Labels:
    """Draw one robot's markers; returns the labels to place and every marker's position."""
    failed, named = [], set()
    points: list[tuple[float, float]] = []
    labels: list[tuple[str, float, float, str]] = []
    for row in rows:
        ctrl = str(row.get("controller"))
        colour, label = _style(_law(ctrl))
        name = label + ctrl[len(_law(ctrl)) :]
        x: Any = row.get("torque_tv")
        y: Any = row.get("ss_rms")
        if row.get("status") != "complete" or not (_finite(x) and _finite(y)):
            when = row.get("diverged_at")
            where = f" ({row.get('plant')})" if len(plants) > 1 else ""
            failed.append(
                f"{name}{where}: {row.get('status')}"
                + (f" at t = {when:.3g} s" if isinstance(when, float) else "")
            )
            continue
        tuned = row.get("gains") == "tuned"
        ax.scatter(
            [x],
            [y],
            s=46,
            marker=_SHAPES[plants.index(row.get("plant")) % len(_SHAPES)],
            facecolors="none" if tuned else colour,
            edgecolors=colour,
            linewidths=1.4,
            zorder=3,
        )
        points.append((x, y))
        if name not in named:  # one label per controller and panel
            named.add(name)
            labels.append((name, x, y, colour))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", linewidth=0.3, alpha=0.5)
    ax.set_xlabel("torque TV, N·m/s (← smoother)")
    if failed:
        ax.text(
            0.02,
            0.02,
            "\n".join(failed),
            transform=ax.transAxes,
            fontsize=7,
            va="bottom",
            ha="left",
            color="0.3",
        )
    return labels, points


_FONT = 7  # pt, label size
_OFFSETS = [(5, 3), (5, -10), (-5, 3), (-5, -10), (5, 11), (5, -18), (-5, 11), (-5, -18)]
"""Label positions tried around a marker, points (x right, y up; negative x: text to the
left of the marker)."""


def _place_labels(
    ax: Axes, labels: list[tuple[str, float, float, str]], points: list[tuple[float, float]]
) -> None:
    """Annotate each (name, x, y, colour) at the first of :data:`_OFFSETS` whose text box
    overlaps no label placed before, no marker and stays inside the axes (the first offset
    if none does), so that labels of close markers do not cover each other."""
    fig = ax.get_figure(root=True)
    if fig is None or not labels:  # pragma: no cover - axes always belong to a figure here
        return
    scale = fig.dpi / 72.0  # pixels per point
    to_px = ax.transData.transform
    frame = ax.get_window_extent()
    marker = 5.0 * scale  # half size of a marker box, px
    taken = [(px - marker, py - marker, px + marker, py + marker) for px, py in to_px(points)]
    for name, x, y, colour in labels:
        px, py = to_px((x, y))
        width, height = 0.6 * _FONT * len(name) * scale, 1.1 * _FONT * scale
        best = _OFFSETS[0]
        for dx, dy in _OFFSETS:
            x0 = px + dx * scale - (width if dx < 0 else 0.0)
            y0 = py + dy * scale
            box = (x0, y0, x0 + width, y0 + height)
            inside = frame.x0 <= box[0] and box[2] <= frame.x1 and frame.y0 <= box[1]
            if inside and box[3] <= frame.y1 and not any(_overlap(box, b) for b in taken):
                best = (dx, dy)
                taken.append(box)
                break
        ax.annotate(
            name,
            (x, y),
            xytext=best,
            textcoords="offset points",
            ha="right" if best[0] < 0 else "left",
            fontsize=_FONT,
            color=colour,
        )


def _overlap(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _legend(fig: Figure, rows: list[dict[str, Any]], plants: list[Any]) -> None:
    from matplotlib.lines import Line2D

    handles = []
    for law in dict.fromkeys(_law(str(r.get("controller"))) for r in rows):
        colour, label = _style(law)
        handles.append(Line2D([], [], marker="o", linestyle="", color=colour, label=label))
    if len(plants) > 1:
        handles += [
            Line2D(
                [], [], marker=_SHAPES[i % len(_SHAPES)], linestyle="", color="0.3", label=str(p)
            )
            for i, p in enumerate(plants)
        ]
    if "tuned" in _unique(rows, "gains"):
        handles += [
            Line2D([], [], marker="o", linestyle="", color="0.3", label="default gains"),
            Line2D(
                [],
                [],
                marker="o",
                linestyle="",
                color="0.3",
                markerfacecolor="none",
                label="tuned gains",
            ),
        ]
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncols=min(len(handles), 4),
        fontsize=8,
        frameon=False,
    )


def plot_benchmark(table: Any, path: str | Path | None = None, *, dpi: int | None = None) -> Figure:
    """Draw a benchmark table (see :func:`ptc_ndof.benchmark`); save it when ``path`` is given.

    Raises:
        VisualizationError: the table has no rows, or the figure cannot be written.
    """
    from ptc_ndof.viz.parts import robot_title
    from ptc_ndof.viz.plots import DPI, _canvas, save_figure

    rows = list(getattr(table, "rows", table))
    if not rows:
        raise VisualizationError("nothing to plot: the benchmark table has no rows")
    robots, plants = _unique(rows, "robot"), _unique(rows, "plant")
    refs = _unique(rows, "reference")
    fig = _canvas(max(3.6 * len(robots) + 0.6, 6.0), 4.2)
    axes = fig.subplots(1, len(robots), squeeze=False)[0]
    placed = []
    for ax, robot in zip(axes, robots, strict=True):
        placed.append(_panel(ax, [r for r in rows if r.get("robot") == robot], plants))
        ax.set_title(
            robot_title(robot) + (f" ({refs[0]} reference)" if len(refs) == 1 else ""),
            fontsize=10,
        )
    axes[0].set_ylabel("ss_rms ‖e1‖, rad (↓ better)")
    _legend(fig, rows, plants)
    fig.draw_without_rendering()  # the layout first: labels are placed in its pixels
    for ax, (labels, points) in zip(axes, placed, strict=True):
        _place_labels(ax, labels, points)
    return save_figure(fig, path, dpi=dpi or DPI)
