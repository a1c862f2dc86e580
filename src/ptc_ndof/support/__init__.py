"""Shared tooling: input checks, atomic writes, memory limits, progress bars, type aliases.

Every part of the package may import it; it imports nothing of ptc_ndof but
:mod:`ptc_ndof.errors`. Modules: :mod:`~ptc_ndof.support.validation` (every scalar, per-joint,
seed and flag check), :mod:`~ptc_ndof.support.atomic` (every file the library writes),
:mod:`~ptc_ndof.support.limits` (memory estimates before allocation),
:mod:`~ptc_ndof.support.progress` (progress bars), :mod:`~ptc_ndof.support.types` (aliases),
:mod:`~ptc_ndof.support.version`.
"""
