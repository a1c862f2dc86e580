"""Compiled numerics shared by both sides of the loop (numba, ``cache=True``).

The controllers' kernels and the true plant's step both use them; neither side's registry
re-exports them. It imports nothing of ptc_ndof. Modules: :mod:`~ptc_ndof.numerics.fastmath`
(the vectorised exp, signs, unsigned indexing) and :mod:`~ptc_ndof.numerics.dispatch` (calling
a kernel without numba's type dispatch). Importing this package does not import numba.
"""
