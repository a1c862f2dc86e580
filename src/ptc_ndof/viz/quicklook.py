"""The figures of :meth:`Result.plot <ptc_ndof.simulation.result.Result.plot>`: the quick look
at one run (:func:`plot_result`) and one signal of chosen joints of several runs on one axes
(:func:`plot_signal`), which composes: pass the axes of a figure to draw into it.

    fig = ptc_ndof.viz.plot_signal({"PTC-RLC": r1, "CT-PD": r2}, "e1", joints=["joint2"])
    r3.plot(ax=fig.axes[0], joints=["joint2"], signal="e1")      # one more run on top

Joints are named as in the URDF (``result.joint_names``) or given by index.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ptc_ndof.errors import VisualizationError
from ptc_ndof.viz.canvas import DPI, _canvas, _figure, save_figure
from ptc_ndof.viz.parts import (
    DASHES,
    REF_STYLE,
    effort_limits,
    joint_columns,
    joint_name,
    legend_label,
    legend_outside,
    log_norm,
    mark_Tc,
    robot_name,
    runs_of,
    styles,
    timed_Tc,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ptc_ndof.simulation.result import Result

__all__ = ["SIGNALS", "plot_result", "plot_signal"]

SIGNALS = {
    "q": "q [rad]",
    "e1": "e1 [rad]",
    "v": "v [rad/s]",
    "tau": "τ commanded [N·m]",
    "tau_applied": "τ applied [N·m]",
}
"""The signals :func:`plot_signal` draws, with their axis labels."""


def plot_signal(
    results: Mapping[str, Result] | Result,
    signal: str = "q",
    joints: Sequence[str | int] | str | int | None = None,
    *,
    ax: Axes | None = None,
    path: str | Path | None = None,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """One signal of the chosen joints of several runs, on one axes.

    Args:
        results: {legend label: Result} (or one Result); each run's joints are looked up
            by name in that run, so runs of different arms that share joint names overlay.
        signal: A key of :data:`SIGNALS`; "q" also draws each joint's reference once.
        joints: URDF joint names or indices (None: all of the first run's).
        ax: Draw into these axes (e.g. ``fig.axes[0]`` of an earlier call); None: a new
            figure.
        path: Save the figure there when given.
        title: Axes title.
        dpi: Resolution of the saved file.

    Returns:
        The figure the axes belong to.
    """
    if signal not in SIGNALS:
        raise VisualizationError(f"unknown signal {signal!r}; choose one of {', '.join(SIGNALS)}")
    runs = runs_of(results)
    if ax is None:
        fig = _canvas(8.0, 3.4)
        ax = fig.add_subplot()
    first = next(iter(runs.values()))
    names = [first.joint_names[j] for j in joint_columns(first, joints)]
    drawn = {line.get_label() for line in ax.get_lines()}
    for style, (label, res) in zip(styles(runs), runs.items(), strict=True):
        cols = joint_columns(res, names if joints is None else joints)
        for k, j in enumerate(cols):
            name = res.joint_names[j]
            colour = f"C{k % 10}" if len(runs) == 1 and len(cols) > 1 else style["color"]
            dash = style["linestyle"] if len(cols) == 1 else DASHES[k % len(DASHES)]
            text = legend_label(label, res)
            text = name if len(runs) == 1 and len(cols) > 1 else text
            text = f"{text}, {name}" if len(runs) > 1 and len(cols) > 1 else text
            ax.plot(
                res.t, getattr(res, signal)[:, j], color=colour, linestyle=dash, lw=1.0, label=text
            )
            ref = "reference" if len(cols) == 1 else f"reference, {name}"
            if signal == "q" and ref not in drawn:
                ax.plot(res.t, res.q_ref[:, j], **{**REF_STYLE, "label": ref, "linewidth": 0.8})
                drawn.add(ref)
    if len(names) == 1:
        ax.set_ylabel(f"{names[0]}\n{SIGNALS[signal]}")
    else:
        ax.set_ylabel(SIGNALS[signal])
    ax.set_xlabel("t [s]")
    if title is not None:
        ax.set_title(title, fontsize="medium")
    legend_outside(ax, fontsize="small")
    figure = ax.get_figure(root=True)
    if figure is None:  # pragma: no cover - axes always belong to a figure here
        raise VisualizationError("the axes belong to no figure")
    return save_figure(figure, path, dpi)


def plot_result(
    result: Result,
    path: str | Path | None = None,
    *,
    ax: Axes | None = None,
    joints: Sequence[str | int] | None = None,
    signal: str = "q",
    dpi: int = DPI,
) -> Figure:
    """Quick look at one run: tracking per joint, ‖e1‖ (log) with Tc, and the torques (the
    applied torque solid, the commanded one dashed where the actuator clipped or delayed it,
    and the effort limits when the plant saturates).

    Args:
        result: The run.
        path: Save the figure there (PNG, PDF, SVG… by suffix) when given.
        ax: Draw only ``signal`` of ``joints`` into these axes (:func:`plot_signal`).
        joints: Joint names or indices to draw (default: all).
        signal: The signal drawn into ``ax``.
        dpi: Resolution of the saved file.

    Returns:
        The figure (rows: one per joint for tracking, then ‖e1‖, then τ).
    """
    if ax is not None:
        return plot_signal(result, signal, joints, ax=ax, path=path, dpi=dpi)
    runs = runs_of(result)
    ((label, res),) = runs.items()
    cols = joint_columns(res, joints)
    (style,) = styles(runs)
    colour = style["color"]
    label = legend_label(label, res)
    fig, axes = _figure(len(cols) + 2, width=8.5, height=1.6 if len(cols) > 3 else 2.0)
    for row, j in enumerate(cols):
        ax = axes[row, 0]
        ax.plot(res.t, res.q_ref[:, j], **REF_STYLE)
        ax.plot(res.t, res.q[:, j], color=colour, linewidth=1.0, label=label)
        ax.set_ylabel(f"{joint_name(res, j)}\nq [rad]", fontsize="small")
    legend_outside(axes[0, 0], fontsize="small")
    ax = axes[len(cols), 0]
    ax.semilogy(res.t, log_norm(res), color=colour, linewidth=1.0)
    Tc = timed_Tc(res)
    mark_Tc(ax, Tc if Tc is not None and Tc <= res.t[-1] else None)
    ax.set_ylabel("‖e1‖ [rad]")
    legend_outside(ax, fontsize="small")
    _torque_panel(axes[len(cols) + 1, 0], res, cols)
    fig.suptitle(
        f"{label} · {robot_name(res.meta)} · {res.meta.get('reference', '')} · "
        f"status {res.meta.get('status', '?')}",
        fontsize="medium",
    )
    return save_figure(fig, path, dpi)


def _torque_panel(ax: Axes, res: Result, cols: list[int]) -> None:
    """Applied torque per joint; the commanded one dashed where it differs; the limits."""
    clipped = not np.array_equal(res.tau, res.tau_applied)
    limits = effort_limits(res)
    for k, j in enumerate(cols):
        colour = f"C{k % 10}"
        ax.plot(res.t, res.tau_applied[:, j], color=colour, lw=0.8, label=joint_name(res, j))
        if clipped:
            ax.plot(res.t, res.tau[:, j], color=colour, lw=0.6, ls="--", alpha=0.6)
    if limits is not None:
        for limit in sorted({float(x) for x in limits[cols] if np.isfinite(x)}):
            for sign in (1.0, -1.0):
                ax.axhline(sign * limit, color="0.3", lw=0.8, ls="-.")
    if clipped:
        ax.plot([], [], color="0.3", lw=0.6, ls="--", label="commanded")
    if limits is not None and np.isfinite(limits[cols]).any():
        ax.plot([], [], color="0.3", lw=0.8, ls="-.", label="effort limit")
    ax.set_ylabel("τ applied [N·m]")
    ax.set_xlabel("t [s]")
    legend_outside(ax, fontsize="x-small", ncols=1 if len(cols) <= 8 else 2)
