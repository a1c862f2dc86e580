"""Calling a compiled kernel without numba's per-call type dispatch.

A call through a numba dispatcher inspects every argument's type to pick the compiled
overload (≈ 0.1 µs an argument); on a 2-DOF control step of ≈ 2.5 µs that is a measurable
share. :func:`entry_point` returns the compiled function itself for one fixed signature.
It is used at exactly two call sites whose argument types are guaranteed: ``ptc_critic``
(a torque just returned by ``pin.rnea`` and our workspace) and the plant's ``euler_update``
(arrays made by the plant and ``pin.aba``).
"""

from __future__ import annotations

from typing import Any

from numba import types


def entry_point(kernel: Any, n_arrays: int, n_floats: int = 0) -> Any:
    """The compiled function behind ``kernel`` for ``n_floats`` float scalars then
    ``n_arrays`` contiguous 1-D float64 arrays, called without type dispatch.

    The compiled code reads arrays of any other dtype or rank wrongly (numba's own unboxing
    only checks the item size): only for call sites whose argument types are guaranteed.
    """
    array = types.Array(types.float64, 1, "C")
    signature = (types.float64,) * n_floats + (array,) * n_arrays
    kernel.compile(signature)  # loads it from the cache when it is there
    return kernel.overloads[signature].entry_point
