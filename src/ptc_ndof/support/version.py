"""The package version (one place; ``ptc_ndof.__version__`` and the build read it)."""

__version__ = "0.1.0"
