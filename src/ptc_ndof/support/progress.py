"""Progress bars: the one rule for when to show one, and the tqdm bar itself.

The rule: ``enabled=True`` always shows a bar, ``False`` never does, ``None`` shows one only
on an interactive terminal, i.e. when stderr is a TTY and the ``CI`` environment variable is
unset. Every bar of the library goes through :func:`progress_bar`: the steps of one run
(:func:`ptc_ndof.simulation.loop.simulate`), the runs of a comparison or figure set, and the runs
of a sweep (:func:`run_counter`, the ``progress`` callback of :func:`ptc_ndof.studies.sweep.sweep`).
tqdm is imported only when a bar is shown.
"""

from __future__ import annotations

import os
import sys
from typing import Any


def progress_enabled(enabled: bool | None) -> bool:
    """Resolve the tri-state ``enabled`` flag (see the module docstring)."""
    if enabled is not None:
        return bool(enabled)
    if os.environ.get("CI"):
        return False
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


def progress_bar(
    total: int,
    enabled: bool | None,
    *,
    unit: str = "run",
    desc: str | None = None,
    leave: bool = True,
    **tqdm_kw: Any,
) -> Any:
    """A tqdm bar of ``total`` items, or None when progress is disabled.

    Args:
        total: Number of items (runs, figures...).
        enabled: True, False or None (only on an interactive terminal).
        unit: Label of one item.
        desc: Text shown before the bar.
        leave: Keep the finished bar on screen.
        **tqdm_kw: Further ``tqdm`` options (e.g. ``unit_scale=True``, ``mininterval=0.5``).

    Returns:
        A ``tqdm.tqdm`` instance (call ``update``, ``set_postfix_str``, ``close``) or None.
    """
    if not progress_enabled(enabled):
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc=desc, leave=leave, dynamic_ncols=True, **tqdm_kw)


def run_counter(total: int, enabled: bool | None) -> tuple[Any, Any]:
    """A bar of sweep runs and its callback ``update(done, total, row)``, or (None, None).

    The callback advances the bar by one run and shows how many runs failed (rows whose
    ``status`` is not "complete"); pass it as ``sweep(..., progress=callback)`` and close the
    bar afterwards.
    """
    bar = progress_bar(total, enabled)
    if bar is None:
        return None, None
    failed = [0]

    def update(done: int, total: int, row: dict[str, Any]) -> None:
        failed[0] += row.get("status") != "complete"
        bar.update(1)
        if failed[0]:
            bar.set_postfix_str(f"{failed[0]} failed")

    return update, bar
