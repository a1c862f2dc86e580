"""Progress bars: when to show one, and a tqdm bar across several runs.

The rule (shared with :func:`ptc_ndof.simulate.simulate`): ``enabled=True`` always shows a bar,
``False`` never does, ``None`` shows one only on an interactive terminal, i.e. when stderr is
a TTY and the ``CI`` environment variable is unset. tqdm is imported only when a bar is shown.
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


def progress_bar(total: int, enabled: bool | None, *, unit: str = "run",
                 desc: str | None = None, leave: bool = True) -> Any:
    """A tqdm bar of ``total`` items, or None when progress is disabled.

    Args:
        total: Number of items (runs, figures...).
        enabled: True, False or None (only on an interactive terminal).
        unit: Label of one item.
        desc: Text shown before the bar.
        leave: Keep the finished bar on screen.

    Returns:
        A ``tqdm.tqdm`` instance (call ``update``, ``set_postfix_str``, ``close``) or None.
    """
    if not progress_enabled(enabled):
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit=unit, desc=desc, leave=leave, dynamic_ncols=True)
