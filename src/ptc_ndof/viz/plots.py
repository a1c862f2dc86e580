"""Matplotlib figures of :class:`~ptc_ndof.simulation.result.Result` objects (the paper's
Figures 3–10).

Every function builds a :class:`matplotlib.figure.Figure` on an Agg canvas (no pyplot, no GUI,
no global backend switch), saves it when ``path`` is given, and returns it. matplotlib is
imported when a function is called, never by ``import ptc_ndof``.

Runs are passed as a mapping ``{legend label: Result}``; the joint angle of a run is recovered
as ``q_ref - e1`` (in velocity coordinates, so it works for continuous joints too). Each run is
drawn in its controller's colour (:mod:`ptc_ndof.viz.palette`, found from
``result.meta["controller"]``, whatever the label): a second run of the same controller keeps
the colour and gets a dashed line. A label that is a registry name ("ptc-rlc") is shown as the
controller's display name ("PTC-RLC"). Axes name the joints as the URDF does
(``result.meta["joint_names"]``).

- :func:`plot_result`: quick look at one run (tracking per joint, ‖e1‖ with Tc, torques).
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

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ptc_ndof.simulation.result import Result

__all__ = [
    "DPI",
    "controller_label",
    "joint_name",
    "plot_error_norm",
    "plot_joint_error",
    "plot_result",
    "plot_tc_sweep",
    "plot_torques",
    "plot_tracking",
    "save_figure",
]

_DASHES = ("-", "--", "-.", ":")  # 1st, 2nd, ... run of the same controller
_REF_STYLE: dict[str, Any] = {
    "color": "black",
    "linestyle": "--",
    "linewidth": 1.0,
    "label": "reference",
}
_FLOOR = 1e-7  # rad, lower clip of ‖e1‖ on log axes (log(0) is not drawable)


# --------------------------------------------------------------------------- helpers


def _runs(results: Mapping[str, Result] | Result) -> dict[str, Result]:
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


def _styles(runs: Mapping[str, Result]) -> list[dict[str, Any]]:
    """Line style per run: the controller's palette colour; the k-th run of one controller
    (k = 0, 1, ...) gets the k-th dash pattern, so variants stay apart in one colour."""
    seen: dict[str, int] = {}
    out = []
    for label, res in runs.items():
        name = controller_of(label, res.meta)
        key = name if name is not None else label
        k = seen.get(key, 0)
        seen[key] = k + 1
        out.append(
            {
                "color": controller_colour(name) if name is not None else "0.4",
                "linestyle": _DASHES[k % len(_DASHES)],
            }
        )
    return out


def _legend_label(label: str, res: Result) -> str:
    label = controller_label(label)  # "ptc-rlc" → "PTC-RLC"; other labels unchanged
    status = res.meta.get("status", "complete")
    if status == "complete":
        return label
    return f"{label} ({status} at t = {res.t[-1]:.2f} s)"


def _angles(res: Result) -> np.ndarray:
    """(T, nv) measured joint angles, q_ref ⊖ e1 (valid for continuous joints too)."""
    return res.q_ref - res.e1


def _joint(res: Result, joint: int) -> int:
    if not -res.n <= joint < res.n:
        raise VisualizationError(
            f"joint {joint} does not exist: the run has {res.n} joints (0 … {res.n - 1})"
        )
    return joint % res.n


def joint_name(res: Result, joint: int) -> str:
    """The URDF name of joint ``joint`` (0-based) of a run, or "joint <joint + 1>" when the
    run did not record names."""
    names = res.meta.get("joint_names") or []
    return str(names[joint]) if 0 <= joint < len(names) else f"joint {joint + 1}"


def _timed_Tc(res: Result) -> float | None:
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


def _mark_Tc(ax: Axes, Tc: float | None, colour: str = "0.3", label: str | None = None) -> None:
    if Tc is not None and np.isfinite(Tc):
        ax.axvline(
            Tc,
            color=colour,
            linestyle=":",
            linewidth=1.4,
            label=label if label is not None else f"Tc = {Tc:g} s",
        )


def _log_norm(res: Result) -> np.ndarray:
    return np.maximum(res.error_norm, _FLOOR)


def _zoom_window(runs: dict[str, Result], width: float) -> tuple[float, float]:
    """A window of ``width`` s in the steady state, shared by all runs (ends at the shortest)."""
    end = min(float(r.t[-1]) for r in runs.values())
    start = max(0.0, end - width)
    return start, end


# --------------------------------------------------------------------------- quick look


def plot_result(result: Result, path: str | Path | None = None, *, dpi: int = DPI) -> Figure:
    """Quick look at one run: tracking per joint, ‖e1‖ (log) with Tc, and the torques.

    Args:
        result: The run.
        path: Save the figure there (PNG, PDF, SVG… by suffix) when given.
        dpi: Resolution of the saved file.

    Returns:
        The figure (rows: one per joint for tracking, then ‖e1‖, then τ).
    """
    runs = _runs(result)
    ((label, res),) = runs.items()
    n = res.n
    (style,) = _styles(runs)
    colour = style["color"]
    label = _legend_label(label, res)
    fig, axes = _figure(n + 2, height=1.6 if n > 3 else 2.0)
    angles = _angles(res)
    for j in range(n):
        ax = axes[j, 0]
        ax.plot(res.t, res.q_ref[:, j], **_REF_STYLE)
        ax.plot(res.t, angles[:, j], color=colour, linewidth=1.0, label=label)
        ax.set_ylabel(f"{joint_name(res, j)}\nq [rad]", fontsize="small")
    axes[0, 0].legend(loc="upper right", fontsize="small", ncols=2)
    ax = axes[n, 0]
    ax.semilogy(res.t, _log_norm(res), color=colour, linewidth=1.0)
    _mark_Tc(ax, _timed_Tc(res))
    ax.set_ylabel("‖e1‖ [rad]")
    if _timed_Tc(res) is not None:
        ax.legend(loc="upper right", fontsize="small")
    ax = axes[n + 1, 0]
    for j in range(n):
        ax.plot(res.t, res.tau[:, j], linewidth=0.8, label=joint_name(res, j))
    ax.set_ylabel("τ [N·m]")
    ax.set_xlabel("t [s]")
    ax.legend(loc="upper right", fontsize="x-small", ncols=min(n, 4))
    meta = res.meta
    fig.suptitle(
        f"{label} · {meta.get('robot', '')} · {meta.get('reference', '')} · "
        f"status {meta.get('status', '?')}",
        fontsize="medium",
    )
    return save_figure(fig, path, dpi)


# --------------------------------------------------------------------------- paper figures


def plot_tracking(
    results: Mapping[str, Result] | Result,
    joint: int = 0,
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
        joint: Joint index (0-based).
        path: Save the figure there when given.
        title: Figure title (default names the joint).
        dpi: Resolution of the saved file.
    """
    runs = _runs(results)
    first = next(iter(runs.values()))
    j = _joint(first, joint)
    fig = _canvas(9.0, 5.4)
    axes = fig.subplot_mosaic([["q", "q"], ["e", "ss"]])
    top, full, steady = axes["q"], axes["e"], axes["ss"]
    Tc = _timed_Tc(first)
    t_ss = Tc if Tc is not None and Tc < first.t[-1] else 0.2 * float(first.t[-1])
    top.plot(first.t, first.q_ref[:, j], **_REF_STYLE)
    name = joint_name(first, j)
    for style, (label, res) in zip(_styles(runs), runs.items(), strict=True):
        top.plot(res.t, _angles(res)[:, j], linewidth=1.0, label=_legend_label(label, res), **style)
        full.plot(res.t, res.e1[:, j], linewidth=0.9, **style)
        after = res.t >= t_ss
        steady.plot(res.t[after], res.e1[after, j], linewidth=0.9, **style)
    _mark_Tc(full, Tc)
    top.set_ylabel(f"q, {name} [rad]")
    top.set_xlabel("t [s]")
    full.set_ylabel(f"e1, {name} [rad]")
    steady.set_ylabel(f"e1, {name} [rad]")
    for ax in (full, steady):
        ax.set_xlabel("t [s]")
        ax.axhline(0.0, color="0.6", linewidth=0.6)
    steady.set_title(f"after t = {t_ss:g} s", fontsize="small")
    top.legend(loc="upper right", fontsize="small", ncols=2)
    if Tc is not None:
        full.legend(loc="lower right", fontsize="small")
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
    runs = _runs(results)
    fig, axes = _figure(1, height=3.4)
    ax = axes[0, 0]
    for style, (label, res) in zip(_styles(runs), runs.items(), strict=True):
        ax.semilogy(res.t, _log_norm(res), linewidth=0.9, label=_legend_label(label, res), **style)
    if Tc is None:
        Tc = next((tc for r in runs.values() if (tc := _timed_Tc(r)) is not None), None)
    _mark_Tc(ax, Tc)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖e1‖ [rad]")
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(loc="upper right", fontsize="small", ncols=2)
    fig.suptitle(title or "Tracking error norm", fontsize="medium")
    return save_figure(fig, path, dpi)


def plot_torques(
    results: Mapping[str, Result] | Result,
    path: str | Path | None = None,
    *,
    joints: Sequence[int] | None = None,
    zoom: tuple[float, float] | None = None,
    zoom_width: float = 0.3,
    clip_percentile: float | None = 99.5,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """Torques of several runs, one row per joint: the whole run (left) and a zoom (right).

    The paper's Figures 6 and 9, as small multiples: every joint gets its row (a 7-DOF arm
    gets 7), named as in the URDF. The zoom (default: the last ``zoom_width`` seconds) shows
    switching chatter that the full-run view compresses into a band. The legend gives each
    run's peak |τ| and torque total variation (max over joints, N·m/s); the roughest run is
    drawn at the back so the smooth ones stay visible. When ``joints`` picks a subset, the
    title says which joints of how many are shown.

    Args:
        results: {legend label: Result}.
        path: Save the figure there when given.
        joints: Joint indices to draw (default: all).
        zoom: (t0, t1) s of the zoomed window.
        zoom_width: s, width of the default zoom window.
        clip_percentile: The left panels' y range covers this percentile of |τ| so that one
            run's start-up spike does not flatten the others (None: full range).
        title: Figure title.
        dpi: Resolution of the saved file.
    """
    from ptc_ndof.simulation.metrics import peak_torque, torque_tv

    runs = _runs(results)
    first = next(iter(runs.values()))
    joints = list(range(first.n)) if joints is None else [_joint(first, j) for j in joints]
    t0, t1 = zoom if zoom is not None else _zoom_window(runs, zoom_width)
    fig, axes = _figure(
        len(joints),
        2,
        width=10.0,
        height=2.3 if len(joints) <= 4 else 1.5,
        sharex="col",
        gridspec_kw={"width_ratios": [2.2, 1.0]},
    )
    tvs = [float(torque_tv(r)) for r in runs.values()]
    order = np.argsort(np.argsort(tvs))  # rank by roughness: roughest gets the lowest zorder
    styles = [
        {**style, "zorder": 2 + len(runs) - int(order[i]), "linewidth": 0.7}
        for i, style in enumerate(_styles(runs))
    ]
    small = "small" if len(joints) <= 4 else "x-small"
    handles: list[Any] = []
    for row, j in enumerate(joints):
        lines = _torque_row(axes[row], runs, j, styles, (t0, t1), clip_percentile)
        handles = handles or lines  # the legend points at the first row's lines
        name = joint_name(first, j)
        axes[row, 0].set_ylabel(f"τ, {name} [N·m]", fontsize=small)
        axes[row, 1].set_ylabel(f"τ, {name} [N·m]", fontsize=small)
    for line, (label, res), tv in zip(handles, runs.items(), tvs, strict=True):
        line.set_label(
            f"{_legend_label(label, res)}: peak {peak_torque(res):.3g} N·m, TV {tv:.3g} N·m/s"
        )
    axes[0, 1].set_title(f"zoom {t0:.4g}–{t1:.4g} s", fontsize="small")
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.legend(
        handles=handles,
        loc="outside lower center",
        fontsize="small",
        ncols=1 if len(handles) > 2 else len(handles),
    )
    if title is None:
        title = "Control torques"
    if len(joints) < first.n:
        shown = ", ".join(joint_name(first, j) for j in joints)
        title = f"{title} ({shown}; {len(joints)} of {first.n} joints)"
    fig.suptitle(title, fontsize="medium")
    return save_figure(fig, path, dpi)


def _torque_row(
    axes: np.ndarray,
    runs: dict[str, Result],
    j: int,
    styles: list[dict[str, Any]],
    window: tuple[float, float],
    clip_percentile: float | None,
) -> list[Any]:
    """Draw joint ``j``'s torque of every run into (full, zoom); returns the full-run lines."""
    full, detail = axes
    t0, t1 = window
    limit = 0.0
    lines = []
    for style, res in zip(styles, runs.values(), strict=True):
        tau = res.tau[:, j]
        bound = (
            float(np.percentile(np.abs(tau), clip_percentile))
            if clip_percentile is not None
            else float(np.max(np.abs(tau)))
        )
        limit = max(limit, bound)
        (line,) = full.plot(res.t, tau, **style)
        inside = (res.t >= t0) & (res.t <= t1)
        detail.plot(res.t[inside], tau[inside], **style)
        lines.append(line)
    if limit > 0:
        full.set_ylim(-1.1 * limit, 1.1 * limit)
    full.axvspan(t0, t1, color="0.85", zorder=0)
    return lines


def plot_joint_error(
    results: Mapping[str, Result] | Result,
    joint: int = 0,
    path: str | Path | None = None,
    *,
    title: str | None = None,
    dpi: int = DPI,
) -> Figure:
    """One joint's position error e1 for several runs (the paper's Figure 7)."""
    runs = _runs(results)
    first = next(iter(runs.values()))
    j = _joint(first, joint)
    fig, axes = _figure(1, height=3.2)
    ax = axes[0, 0]
    for style, (label, res) in zip(_styles(runs), runs.items(), strict=True):
        ax.plot(res.t, res.e1[:, j], linewidth=1.0, label=_legend_label(label, res), **style)
    _mark_Tc(ax, _timed_Tc(first))
    ax.axhline(0.0, color="0.6", linewidth=0.6)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"e1, {joint_name(first, j)} [rad]")
    ax.legend(loc="upper right", fontsize="small")
    fig.suptitle(title or f"Position error of {joint_name(first, j)}", fontsize="medium")
    return save_figure(fig, path, dpi)


def plot_tc_sweep(
    results: Mapping[float, Result],
    joint: int = 0,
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
        joint: Joint index of the top panel.
        path: Save the figure there when given.
        title: Figure title.
        dpi: Resolution of the saved file.
    """
    if not results:
        raise VisualizationError("nothing to plot: give at least one Result")
    runs = {float(tc): res for tc, res in results.items()}
    _runs({f"Tc = {tc:g} s": r for tc, r in runs.items()})
    first = next(iter(runs.values()))
    j = _joint(first, joint)
    fig, axes = _figure(2, height=2.8)
    top, bottom = axes[0, 0], axes[1, 0]
    name = controller_of("", first.meta)
    colours = shades(controller_colour(name) if name else "#7f7f7f", len(runs))
    for colour, (tc, res) in zip(colours, sorted(runs.items()), strict=True):
        label = _legend_label(f"Tc = {tc:g} s", res)
        top.plot(res.t, res.e1[:, j], color=colour, linewidth=1.0, label=label)
        bottom.semilogy(res.t, _log_norm(res), color=colour, linewidth=1.0)
        for ax in (top, bottom):
            _mark_Tc(ax, tc, colour, label="_nolegend_")
    top.axhline(0.0, color="0.6", linewidth=0.6)
    top.set_ylabel(f"e1, {joint_name(first, j)} [rad]")
    bottom.set_ylabel("‖e1‖ [rad]")
    bottom.set_xlabel("t [s]")
    bottom.grid(True, which="major", alpha=0.3)
    top.legend(loc="upper right", fontsize="small")
    fig.suptitle(
        title or f"Predefined time: error of {joint_name(first, j)}; dotted lines mark each Tc",
        fontsize="medium",
    )
    return save_figure(fig, path, dpi)
