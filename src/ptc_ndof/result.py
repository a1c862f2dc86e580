"""Moved: :class:`Result` is in :mod:`ptc_ndof.simulation.result` (re-exported here)."""

from ptc_ndof.simulation.result import *  # noqa: F403
from ptc_ndof.simulation.result import __all__  # noqa: F401
