"""The convergence figure of a tuning: objective of every trial and the running best."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

__all__ = ["plot_convergence"]


def plot_convergence(found: Any, path: str | Path | None = None) -> Any:
    """Objective per trial (dots; pruned trials as crosses at the top) and the best so far
    (line), with the defaults' objective dashed; a Matplotlib Figure on an Agg canvas (no
    pyplot), written atomically to ``path`` if given (:func:`ptc_ndof.viz.plots.save_figure`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ptc_ndof.viz.plots import save_figure

    rows = found.meta["_rows"].rows
    fig = Figure(figsize=(6.5, 3.2), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    n = [r["trial"] + 1 for r in rows]
    value = [r["objective"] for r in rows]
    ok = [(i, v) for i, v in zip(n, value, strict=True) if math.isfinite(v)]
    if ok:
        ax.plot(*zip(*ok, strict=True), "o", ms=3.5, color="0.55", label="trial")
    best = [r["best"] if math.isfinite(r["best"]) else math.nan for r in rows]
    ax.step(n, best, where="post", color="C0", lw=1.8, label="best so far")
    if math.isfinite(found.default_objective):
        ax.axhline(found.default_objective, color="C3", ls="--", lw=1.2, label="defaults")
    failed = [i for i, v in zip(n, value, strict=True) if not math.isfinite(v)]
    if failed:
        top = max(
            [v for _, v in ok]
            + [found.default_objective if math.isfinite(found.default_objective) else 1.0]
        )
        ax.plot(failed, [top] * len(failed), "x", color="C1", label="pruned (diverged/failed)")
    ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective")
    ax.set_title(
        f"tuning: best {found.objective:.3g} vs defaults {found.default_objective:.3g}", fontsize=10
    )
    ax.legend(fontsize=8)
    return save_figure(fig, path)
