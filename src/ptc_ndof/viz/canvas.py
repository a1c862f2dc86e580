"""Figures without pyplot: an Agg-backed Figure, and the one (atomic, memory-checked) way
figures are written to disk. Every figure family (plots, studies, tuning, benchmark) uses it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ptc_ndof.errors import MissingDependencyError, OutputError, VisualizationError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

DPI = 110
"""Default resolution of saved figures, dots per inch."""


def _canvas(width: float, height: float) -> Figure:
    """An empty Figure on an Agg canvas (no pyplot state, no GUI backend)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
        raise MissingDependencyError("plotting needs matplotlib: pip install matplotlib") from exc
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _figure(
    rows: int,
    cols: int = 1,
    *,
    width: float = 7.5,
    height: float = 2.3,
    sharex: bool | Literal["none", "all", "row", "col"] = True,
    **kw: Any,
) -> tuple[Figure, np.ndarray]:
    """A Figure with a (rows, cols) array of axes, ``height`` inches per row."""
    fig = _canvas(width, max(height * rows, 2.6))
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False, **kw)
    return fig, axes


def require_figure_memory(fig: Figure, dpi: float) -> None:
    """ResourceLimitError before Agg allocates a raster over the memory limit (--dpi 100000)."""
    from ptc_ndof.support.limits import require_memory

    width, height = fig.get_size_inches()
    pixels = float(width) * float(dpi) * float(height) * float(dpi)
    require_memory(
        8.0 * pixels,
        f"figure would need {{size}} for {pixels:.3g} pixels at dpi {dpi:g}",
        "use a smaller --dpi (300 is print quality)",
    )


def figure_formats() -> tuple[str, ...]:
    """The file suffixes Matplotlib can write (png, pdf, svg, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def check_figure_path(path: str | Path, kind: str = "figure") -> Path:
    """Before any work: ``path`` can be written and its suffix names a format Matplotlib
    writes (none: PNG).

    Raises:
        OutputError: an unknown format, or a path that cannot be written.
    """
    from ptc_ndof.support.atomic import check_writable

    path = check_writable(path, kind)
    suffix = path.suffix[1:].lower()
    if suffix and suffix not in figure_formats():
        raise OutputError(
            f"the {kind} {str(path)!r} ends in .{suffix}, not a figure format; use one of "
            f"{', '.join(figure_formats())} (e.g. {path.with_suffix('.png').name})"
        )
    return path


def save_figure(fig: Figure, path: str | Path | None, dpi: int = DPI) -> Figure:
    """Write ``fig`` to ``path`` (format from the suffix, parents created) if a path is given."""
    if path is not None:
        from ptc_ndof.support.atomic import atomic_write

        path = Path(path)
        fmt = path.suffix[1:].lower() or "png"
        if fmt not in figure_formats():
            raise VisualizationError(str(check_figure_path(path)))  # raises the OutputError
        require_figure_memory(fig, dpi)
        try:  # atomic: a failure or Ctrl-C leaves the previous file intact
            atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt), kind="figure")
        except OutputError as exc:
            raise VisualizationError(str(exc)) from exc
        except (OSError, ValueError) as exc:
            raise VisualizationError(f"cannot write the figure to {str(path)!r}: {exc}") from exc
    return fig
