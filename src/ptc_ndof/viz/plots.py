"""Matplotlib figures of :class:`~ptc_ndof.simulation.result.Result` objects (the paper's
Figures 3–10).

Every function builds a :class:`matplotlib.figure.Figure` on an Agg canvas (no pyplot, no GUI,
no global backend switch), saves it when ``path`` is given, and returns it. matplotlib is
imported when a function is called, never by ``import ptc_ndof``.

Runs are passed as a mapping ``{legend label: Result}``; a joint is given by its URDF name
(``result.joint_names``) or its index. Each run is drawn in its controller's colour
(:mod:`ptc_ndof.viz.palette`, found from ``result.meta["controller"]``, whatever the label):
a second run of the same controller keeps the colour and gets a dashed line. A label that is
a registry name ("ptc-rlc") is shown as the controller's display name ("PTC-RLC"). Axes name
the joints as the URDF does (``result.meta["joint_names"]``). Legends sit outside the data;
a later run is drawn thinner on top of an earlier one, so two runs that coincide both show.

- :func:`plot_result`: quick look at one run (tracking per joint, ‖e1‖ with Tc, torques);
  :func:`plot_signal`: one signal of chosen joints of several runs on one (given) axes
  (both in :mod:`ptc_ndof.viz.quicklook`).
- :func:`plot_tracking`: reference and measured angle of one joint, and its error (Figs 3, 4).
- :func:`plot_error_norm`: ‖e1(t)‖ on a log axis with Tc marked (Figs 5, 8).
- :func:`plot_torques`: torques per joint, full run and a zoomed window (Figs 6, 9).
- :func:`plot_joint_error`: one joint's error for several runs (Fig. 7).
- :func:`plot_tc_sweep`: one joint's error and ‖e1‖ for several Tc, deadlines drawn (Fig. 10).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ptc_ndof.errors import VisualizationError
from ptc_ndof.viz.canvas import DPI, _canvas, _figure, save_figure
from ptc_ndof.viz.palette import controller_colour, controller_label, controller_of, shades
from ptc_ndof.viz.parts import (
    REF_STYLE,
    effort_limits,
    joint_columns,
    joint_name,
    legend_label,
    legend_outside,
    log_norm,
    mark_Tc,
    runs_of,
    styles,
    timed_Tc,
    zoom_window,
)
from ptc_ndof.viz.quicklook import plot_result, plot_signal

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ptc_ndof.simulation.result import Result

__all__ = [
    "DPI",
    "controller_label",
    "joint_name",
    "plot_error_norm",
    "plot_joint_error",
    "plot_result",
    "plot_signal",
    "plot_tc_sweep",
    "plot_torques",
    "plot_tracking",
    "save_figure",
]

# --------------------------------------------------------------------------- paper figures


def _column(res: Result, joint: str | int) -> int:
    (j,) = joint_columns(res, [joint])
    return j


def plot_tracking(
    results: Mapping[str, Result] | Result,
    joint: str | int = 0,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """Reference and measured angle of one joint for several controllers, and the error.

    The paper's Figures 3 (joint 1) and 4 (joint 2): top, q_ref and q; bottom left, the error
    e1 = q_ref - q of that joint over the whole run; bottom right, the same error after Tc
    (after the first fifth of the run for controllers without Tc), where it is small.

    Args:
        results: {legend label: Result}, all on the same robot.
        joint: URDF joint name or index (0-based).
        path: Save the figure there when given.
        title: Figure title (default names the joint).
        dpi: Resolution of the saved file.
    """
    runs = runs_of(results)
    first = next(iter(runs.values()))
    j = _column(first, joint)
    fig = _canvas(10.0, 5.4)
    axes = fig.subplot_mosaic([["q", "q"], ["e", "ss"]])
    top, full, steady = axes["q"], axes["e"], axes["ss"]
    Tc = timed_Tc(first)
    t_ss = Tc if Tc is not None and Tc < first.t[-1] else 0.2 * float(first.t[-1])
    top.plot(first.t, first.q_ref[:, j], **REF_STYLE)
    name = joint_name(first, j)
    for style, (label, res) in zip(styles(runs), runs.items(), strict=True):
        top.plot(res.t, res.q[:, j], label=legend_label(label, res), **style)
        full.plot(res.t, res.e1[:, j], **style)
        after = res.t >= t_ss
        steady.plot(res.t[after], res.e1[after, j], **style)
    mark_Tc(full, Tc)
    top.set_ylabel(f"q, {name} [rad]")
    top.set_xlabel("t [s]")
    full.set_ylabel(f"e1, {name} [rad]")
    steady.set_ylabel(f"e1, {name} [rad]")
    for ax in (full, steady):
        ax.set_xlabel("t [s]")
        ax.axhline(0.0, color="0.6", linewidth=0.6)
    steady.set_title(f"after t = {t_ss:g} s", fontsize="small")
    handles, labels = top.get_legend_handles_labels()
    extra, extra_labels = full.get_legend_handles_labels()  # the Tc line
    top.legend(
        handles + extra,
        labels + extra_labels,
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        borderaxespad=0.0,
        fontsize="small",
    )
    fig.suptitle(title or f"Tracking of {joint_name(first, j)}", fontsize="medium")
    return save_figure(fig, path, dpi)


def plot_error_norm(
    results: Mapping[str, Result] | Result,
    path: str | Path | None = None,
    *,
    Tc: float | None = None,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """‖e1(t)‖ of several runs on a log axis, with the predefined time Tc marked.

    The paper's Figures 5 (three controllers) and 8 (high-frequency and step cases).

    Args:
        results: {legend label: Result}.
        path: Save the figure there when given.
        Tc: s, deadline to draw (default: the Tc of the first PTC-RLC/Baseline run).
        title: Figure title.
        dpi: Resolution of the saved file.
    """
    runs = runs_of(results)
    fig, axes = _figure(1, height=3.4)
    ax = axes[0, 0]
    for style, (label, res) in zip(styles(runs), runs.items(), strict=True):
        ax.semilogy(res.t, log_norm(res), label=legend_label(label, res), **style)
    if Tc is None:
        Tc = next((tc for r in runs.values() if (tc := timed_Tc(r)) is not None), None)
    mark_Tc(ax, Tc)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖e1‖ [rad]")
    ax.grid(True, which="major", alpha=0.3)
    legend_outside(ax, fontsize="small")
    fig.suptitle(title or "Tracking error norm", fontsize="medium")
    return save_figure(fig, path, dpi)


def plot_torques(
    results: Mapping[str, Result] | Result,
    path: str | Path | None = None,
    *,
    joints: Sequence[str | int] | None = None,
    zoom: tuple[float, float] | None = None,
    zoom_width: float = 0.3,
    clip_percentile: float | None = 99.5,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """Torques of several runs, one row per joint: the whole run (left) and a zoom (right).

    The paper's Figures 6 and 9, as small multiples: every joint gets its row (a 7-DOF arm
    gets 7), named as in the URDF. The zoom (default: the last ``zoom_width`` seconds) shows
    switching chatter that the full-run view compresses into a band. The lines are the
    torque the joints received (``tau_applied``); where the actuator clipped or delayed the
    command, the commanded torque is drawn dashed and faint, and the effort limits the plant
    saturates at as dash-dotted lines. The legend gives each run's peak |τ| (commanded, and
    applied when they differ) and torque total variation (max over joints, N·m/s); the
    roughest run is drawn at the back, thickest, so the smooth ones stay visible. A y range
    that cuts off a peak says so in its label. When ``joints`` picks a subset, the title says
    which joints of how many are shown.

    Args:
        results: {legend label: Result}.
        path: Save the figure there when given.
        joints: URDF joint names or indices to draw (default: all).
        zoom: (t0, t1) s of the zoomed window.
        zoom_width: s, width of the default zoom window.
        clip_percentile: The left panels' y range covers this percentile of |τ| so that one
            run's start-up spike does not flatten the others (None: full range).
        title: Figure title.
        dpi: Resolution of the saved file.
    """
    from ptc_ndof.simulation.metrics import peak_torque, peak_torque_applied, torque_tv

    runs = runs_of(results)
    first = next(iter(runs.values()))
    cols = joint_columns(first, joints)
    t0, t1 = zoom if zoom is not None else zoom_window(runs, zoom_width)
    fig, axes = _figure(
        len(cols),
        2,
        width=10.0,
        height=2.3 if len(cols) <= 4 else 1.5,
        sharex="col",
        gridspec_kw={"width_ratios": [2.2, 1.0]},
    )
    tvs = [float(torque_tv(r)) for r in runs.values()]
    order = np.argsort(np.argsort(tvs))  # rank by roughness: roughest gets the lowest zorder
    drawn = [
        {
            **style,
            "zorder": 2 + len(runs) - int(order[i]),
            "linewidth": 0.6 + 0.35 * int(order[i]),
        }
        for i, style in enumerate(styles(runs))
    ]
    small = "small" if len(cols) <= 4 else "x-small"
    handles: list[Any] = []
    for row, j in enumerate(cols):
        lines, clipped = _torque_row(axes[row], runs, j, drawn, (t0, t1), clip_percentile)
        handles = handles or lines  # the legend points at the first row's lines
        name = joint_name(first, j)
        note = f"\n(clipped; peak {clipped:.3g})" if clipped is not None else ""
        axes[row, 0].set_ylabel(f"τ, {name} [N·m]{note}", fontsize=small)
        axes[row, 1].set_ylabel(f"τ, {name} [N·m]", fontsize=small)
    for line, (label, res), tv in zip(handles, runs.items(), tvs, strict=True):
        peak, applied = peak_torque(res), peak_torque_applied(res)
        peaks = f"peak {peak:.3g} N·m" + (
            f" commanded, {applied:.3g} applied"
            if not np.array_equal(res.tau, res.tau_applied)
            else ""
        )
        line.set_label(f"{legend_label(label, res)}: {peaks}, TV {tv:.3g} N·m/s")
    handles += _torque_keys(runs)
    axes[0, 1].set_title(f"zoom {t0:.4g}–{t1:.4g} s", fontsize="small")
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.legend(handles=handles, loc="outside lower center", fontsize="small", ncols=1)
    if title is None:
        title = "Torques applied to the joints"
    if len(cols) < first.n:
        shown = ", ".join(joint_name(first, j) for j in cols)
        title = f"{title} ({shown}; {len(cols)} of {first.n} joints)"
    fig.suptitle(title, fontsize="medium")
    return save_figure(fig, path, dpi)


def _torque_keys(runs: Mapping[str, Result]) -> list[Any]:
    """Legend entries of the commanded-torque and effort-limit lines, when drawn."""
    from matplotlib.lines import Line2D

    keys = []
    if any(not np.array_equal(r.tau, r.tau_applied) for r in runs.values()):
        keys.append(Line2D([], [], color="0.4", ls="--", lw=0.8, label="commanded (clipped)"))
    if any(effort_limits(r) is not None for r in runs.values()):
        keys.append(Line2D([], [], color="0.2", ls="-.", lw=0.9, label="effort limit"))
    return keys


def _torque_row(
    axes: np.ndarray,
    runs: dict[str, Result],
    j: int,
    drawn: list[dict[str, Any]],
    window: tuple[float, float],
    clip_percentile: float | None,
) -> tuple[list[Any], float | None]:
    """Draw joint ``j``'s torque of every run into (full, zoom); returns the full-run lines
    and the peak |τ| the y range leaves out (None when nothing is cut off)."""
    full, detail = axes
    t0, t1 = window
    bound, peak = 0.0, 0.0
    lines = []
    for style, res in zip(drawn, runs.values(), strict=True):
        tau, cmd = res.tau_applied[:, j], res.tau[:, j]
        both = np.abs(np.concatenate([tau, cmd]))
        bound = max(
            bound,
            float(np.percentile(both, clip_percentile))
            if clip_percentile is not None
            else float(np.max(both)),
        )
        peak = max(peak, float(np.max(both)))
        (line,) = full.plot(res.t, tau, **style)
        lines.append(line)
        inside = (res.t >= t0) & (res.t <= t1)
        detail.plot(res.t[inside], tau[inside], **style)
        if not np.array_equal(tau, cmd):
            faint = {**style, "linestyle": "--", "alpha": 0.5, "zorder": 1}
            full.plot(res.t, cmd, **faint)
            detail.plot(res.t[inside], cmd[inside], **faint)
        limits = effort_limits(res)
        if limits is not None and np.isfinite(limits[j]):
            for ax in (full, detail):
                for sign in (1.0, -1.0):
                    ax.axhline(sign * limits[j], color="0.2", ls="-.", lw=0.9, zorder=1)
    if bound > 0:
        full.set_ylim(-1.1 * bound, 1.1 * bound)
    full.axvspan(t0, t1, color="0.85", zorder=0)
    return lines, (peak if peak > 1.1 * bound > 0 else None)


def plot_joint_error(
    results: Mapping[str, Result] | Result,
    joint: str | int = 0,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """One joint's position error e1 for several runs (the paper's Figure 7); ``joint``: its
    URDF name or index."""
    runs = runs_of(results)
    first = next(iter(runs.values()))
    j = _column(first, joint)
    fig, axes = _figure(1, height=3.2)
    ax = axes[0, 0]
    for style, (label, res) in zip(styles(runs), runs.items(), strict=True):
        ax.plot(res.t, res.e1[:, j], label=legend_label(label, res), **style)
    mark_Tc(ax, timed_Tc(first))
    ax.axhline(0.0, color="0.6", linewidth=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"e1, {joint_name(first, j)} [rad]")
    legend_outside(ax, fontsize="small")
    fig.suptitle(title or f"Position error of {joint_name(first, j)}", fontsize="medium")
    return save_figure(fig, path, dpi)


def plot_tc_sweep(
    results: Mapping[float, Result],
    joint: str | int = 0,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """Joint error (top) and ‖e1‖ (bottom, log) for several Tc, each deadline drawn.

    The paper's Figure 10: vertical dotted lines in each run's colour mark its Tc. The runs
    are drawn in shades of their controller's palette colour (light: shortest Tc).

    Args:
        results: {Tc in s: Result}.
        joint: URDF joint name or index of the top panel.
        path: Save the figure there when given.
        title: Figure title.
        dpi: Resolution of the saved file.
    """
    if not results:
        raise VisualizationError("nothing to plot: give at least one Result")
    runs = {float(tc): res for tc, res in results.items()}
    runs_of({f"Tc = {tc:g} s": r for tc, r in runs.items()})
    first = next(iter(runs.values()))
    j = _column(first, joint)
    fig, axes = _figure(2, height=2.8)
    top, bottom = axes[0, 0], axes[1, 0]
    name = controller_of("", first.meta)
    colours = shades(controller_colour(name) if name else "#7f7f7f", len(runs))
    for colour, (tc, res) in zip(colours, sorted(runs.items()), strict=True):
        label = legend_label(f"Tc = {tc:g} s", res)
        top.plot(res.t, res.e1[:, j], color=colour, linewidth=1.0, label=label)
        bottom.semilogy(res.t, log_norm(res), color=colour, linewidth=1.0)
        for ax in (top, bottom):
            mark_Tc(ax, tc, colour, label="_nolegend_")
    top.axhline(0.0, color="0.6", linewidth=0.6)
    top.set_ylabel(f"e1, {joint_name(first, j)} [rad]")
    bottom.set_ylabel("‖e1‖ [rad]")
    bottom.set_xlabel("t [s]")
    bottom.grid(True, which="major", alpha=0.3)
    legend_outside(top, fontsize="small")
    fig.suptitle(
        title or f"Predefined time: error of {joint_name(first, j)}; dotted lines mark each Tc",
        fontsize="medium",
    )
    return save_figure(fig, path, dpi)
