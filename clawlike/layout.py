"""Flat views of Fortran-ordered arrays, for compiled kernels that write through them.

A Simulation keeps its state and its wave arrays in Fortran order, so the values of one
cell or one interface are adjacent: ``q[k, i]`` is entry ``num_eqn * i + k`` of the flat
view. Kernels that loop over that view let LLVM vectorise loads and stores which it leaves
scalar on the 2-D index of an array of unknown strides. :func:`fortran_flat` is a view only
when the array's memory is Fortran-contiguous *and* Numba's type allows it (a (2, 1) array
is typed C-contiguous, and its transpose is then copied), so a kernel that writes must check
with :func:`is_view` and fall back or copy back.

Examples
--------
>>> import numpy as np
>>> q = np.asfortranarray(np.arange(6.0).reshape(2, 3))
>>> flat = fortran_flat(q)
>>> flat.tolist(), bool(is_view(flat, q))
([0.0, 3.0, 1.0, 4.0, 2.0, 5.0], True)
>>> bool(is_view(fortran_flat(np.ones((2, 3))), np.ones((2, 3))))
False
"""

from __future__ import annotations

import numpy as np

from clawlike.jit import njit

__all__ = ["fortran_flat", "is_view"]


@njit(cache=True, error_model="numpy")
def fortran_flat(a):
    """The elements of ``a`` in Fortran order as a 1-D array: a view or a copy (:func:`is_view`)."""
    return np.ascontiguousarray(a.T).reshape(a.size)


@njit(cache=True, error_model="numpy")
def is_view(flat, a):
    """True when ``flat`` (``fortran_flat(a)``) shares ``a``'s memory, so writes reach ``a``."""
    return a.size == 0 or flat.ctypes.data == a.ctypes.data
