"""What the compiled step driver and the built-ins that join it agree on (light: no Numba).

The compiled driver (:mod:`clawlike.timeloop.compiled_step`) advances whole steps in
one compiled call when every part of a run is a built-in. A built-in source joins it
by a method ``driver_form(grid, memory) -> DriverForm | None``, a monitor by
``driver_form() -> DriverForm | None`` and ``driver_sync(state)``; the kernels they
name are module-level Numba functions with the signatures below, which the driver
calls by their global names (a jitted function passed as an argument would miss
Numba's disk cache in every new process, issue #11).

Source kernel: ``kernel(q, aux, lo, hi, t, dt, dx, params, state, budget) -> int``
advances the interior state ``q`` (num_eqn, n), ``aux`` (num_aux, n) over [t, t + dt]
on cells ``lo:hi`` exactly as the term's ``step_exact`` would, adds what it brings to
``budget[BUDGET_ADDED]`` (``budget[BUDGET_HAS_ADDED] = 1`` once it did), and returns
:data:`SOURCE_DONE`, or :data:`SOURCE_NEEDS_PYTHON` *without changing anything* when
this step needs its Python path (an event such as the wedge removal): the step is then
finished by the Python path from this term on.

Monitor kernel: ``kernel(q, aux, t, params, state) -> bool`` (True stops the run),
what ``after_step(t, q, aux)`` does, its memory held in the float array ``state``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from clawlike.jit import njit

__all__ = ["DriverForm", "SOURCE_DONE", "SOURCE_NEEDS_PYTHON", "BUDGET_KEYS",
           "BUDGET_ADDED", "BUDGET_HAS_ADDED", "pairwise_sum", "python_min", "python_max"]

SOURCE_DONE = 0
SOURCE_NEEDS_PYTHON = 1

#: The budget array: totals then presence flags (a key the Python path has not created yet).
BUDGET_KEYS = ("added", "clipped", "outflow")
BUDGET_ADDED, BUDGET_CLIPPED, BUDGET_OUTFLOW = 0, 1, 2
BUDGET_HAS_ADDED, BUDGET_HAS_CLIPPED, BUDGET_HAS_OUTFLOW = 3, 4, 5


class DriverForm(NamedTuple):
    """A built-in's part of the compiled step.

    Attributes
    ----------
    kernel : LazyKernel or Dispatcher
        The module-level compiled function (signatures in the module docstring).
    params : ndarray, shape (k,)
        Constant parameters.
    state : ndarray, shape (s,)
        The memory the kernel reads (and, for a monitor, writes).
    forced : tuple of (int, int, float) or None
        A source that forces cells ``lo:hi`` into the active window while t < the float.
    """

    kernel: Any
    params: np.ndarray
    state: np.ndarray
    forced: tuple[int, int, float] | None = None


@njit(cache=True, error_model="numpy")
def pairwise_sum(row, start, n):
    """Σ row[start : start + n] in NumPy's order (``float(row[a:b].sum())`` to the bit).

    NumPy's add.reduce sums 8 running partial sums in blocks of up to 128
    elements and splits longer ranges in halves (a multiple of 8), starting from 0.
    The halving is walked with an explicit stack: Numba's disk cache does not load
    recursive functions safely.
    """
    starts = np.empty(64, dtype=np.int64)
    sizes = np.empty(64, dtype=np.int64)
    phases = np.zeros(64, dtype=np.int64)
    values = np.empty(64)
    depth, count = 1, 0
    starts[0], sizes[0] = start, n
    while depth > 0:
        top = depth - 1
        size = sizes[top]
        if size <= 128:
            values[count] = _pairwise_block(row, starts[top], size)
            count += 1
            depth -= 1
            continue
        half = size // 2
        half -= half % 8
        if phases[top] == 0:
            phases[top] = 1
            starts[depth], sizes[depth], phases[depth] = starts[top], half, 0
            depth += 1
        elif phases[top] == 1:
            phases[top] = 2
            starts[depth], sizes[depth], phases[depth] = starts[top] + half, size - half, 0
            depth += 1
        else:
            count -= 1
            values[count - 1] = values[count - 1] + values[count]
            depth -= 1
    return 0.0 + values[0]


@njit(cache=True, error_model="numpy")
def _pairwise_block(row, start, n):
    """NumPy's pairwise sum of at most 128 elements (8 partial sums)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += row[start + i]
        return res
    # the 8 partial sums in scalars (registers), not an array allocated per block
    r0, r1, r2, r3 = row[start], row[start + 1], row[start + 2], row[start + 3]
    r4, r5, r6, r7 = row[start + 4], row[start + 5], row[start + 6], row[start + 7]
    i = 8
    end = n - n % 8
    while i < end:
        k = start + i
        r0 += row[k]
        r1 += row[k + 1]
        r2 += row[k + 2]
        r3 += row[k + 3]
        r4 += row[k + 4]
        r5 += row[k + 5]
        r6 += row[k + 6]
        r7 += row[k + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += row[start + i]
        i += 1
    return res


@njit(cache=True, error_model="numpy")
def python_min(a, b):
    """``min(a, b)`` of Python floats (the first unless the second is smaller)."""
    return b if b < a else a


@njit(cache=True, error_model="numpy")
def python_max(a, b):
    """``max(a, b)`` of Python floats (the first unless the second is larger)."""
    return b if b > a else a
