"""Moved: the gain designer is :mod:`ptc_ndof.design.gains` (this module re-exports it)."""

from ptc_ndof.design.gains import *  # noqa: F403
from ptc_ndof.design.gains import __all__  # noqa: F401
