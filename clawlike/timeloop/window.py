"""The active window: the cells a step updates, chosen so that the result is exact.

The simulation steps a run on a window of cells ``[lo, hi)`` instead of the
whole grid when :func:`material_measure` says so (the solver has a
``positive_component``, such as a depth, and the initial state has dry cells).
The window is *exact*: a run with it is bitwise the same as a run on the whole
domain. Three invariants make it so.

1. Every interface outside the window's solve range, and the two interfaces
   at each of its edges, is *quiet*: its waves and both fluctuations are
   exactly zero. Then a full-domain step would not change the cells outside
   either (a cell changes only through the fluctuations and the correction
   fluxes of its own two interfaces, and a correction flux is a multiple of
   the interface's waves). Still water over a bed is *not* quiet for a solver
   whose balanced fluctuations are only zero to round-off: the window then
   holds it.
2. When the run has sources, the cells outside hold no material for them
   (``q[component] <= threshold`` and not negative), so the sources, which act
   on the window only, would not change them either.
3. The time step uses the largest speed over the window *and* over the
   frozen interfaces outside (recorded when they leave the window), so it is
   the full domain's.

Indices (``G = NUM_GHOST = 2``; the window's solve covers ghosted cells
``lo .. hi + 3`` and ghosted interfaces ``lo .. hi + 2``)::

    interior cell:   lo-2  lo-1 | lo   ...   hi-1 | hi   hi+1
    window interface:   I0    I1   I2 ...      I(c-2)  I(c-1)      c = hi - lo + 3

After each solve :meth:`ActiveWindow.inspect` finds the first and last loud
(not quiet) interface; if one of the two interfaces at an edge is loud, the
window grows on that side and the solve is repeated. After each step
:meth:`ActiveWindow.propose` keeps the cells beside a loud interface and the
cells with material, plus :data:`MARGIN` cells (waves move at most one cell
per step at Courant number <= 1), and :meth:`ActiveWindow.move` records the
speeds of the interfaces that leave. A side whose ghost cells are not a copy
of its interior cells (a time-dependent or user boundary, periodic) stays
inside the window.
"""

from __future__ import annotations

import numpy as np

from clawlike.boundaries import KIND_EXTRAPOLATION, KIND_MIRROR, Boundary
from clawlike.jit import njit
from clawlike.wavestep import NUM_GHOST

__all__ = ["ActiveWindow", "MARGIN", "GROWTH", "loud_range", "interface_is_quiet", "freezable",
           "material_measure", "propose_bounds", "freeze_speeds"]

#: Cells kept beyond the last cell that can change in the next step.
MARGIN = 2
#: Cells added on a side whose edge interfaces turned out loud.
GROWTH = 8


@njit(cache=True, error_model="numpy")
def interface_is_quiet(waves, amdq, apdq, j):
    """True when interface j carries no wave and no fluctuation (all exactly zero)."""
    for k in range(waves.shape[0]):
        if amdq[k, j] != 0.0 or apdq[k, j] != 0.0:  # NaN counts as loud
            return False
        for p in range(waves.shape[1]):
            if waves[k, p, j] != 0.0:
                return False
    return True


@njit(cache=True, error_model="numpy")
def loud_range(waves, amdq, apdq, count):
    """First and last of interfaces ``0 .. count-1`` that carry a nonzero wave or fluctuation.

    Parameters
    ----------
    waves : ndarray, shape (num_eqn, num_waves, >= count)
    amdq, apdq : ndarray, shape (num_eqn, >= count)
    count : int

    Returns
    -------
    (int, int)
        ``(first, last)``; ``(count, -1)`` when every interface is quiet. The scan
        runs inward from both ends, so its cost is that of the quiet margins.
    """
    first = 0
    while first < count and interface_is_quiet(waves, amdq, apdq, first):
        first += 1
    if first == count:
        return count, -1
    last = count - 1
    while interface_is_quiet(waves, amdq, apdq, last):
        last -= 1
    return first, last


def material_measure(rp, q0: np.ndarray) -> tuple[int, float] | None:
    """What the window takes as material: ``(component, threshold)``, or None (no window).

    Decided from the solver's metadata and the initial state, not by the problem:
    the component is the solver's ``positive_component`` (a depth, a density), and
    the window opens only when the initial state has dry cells, i.e. cells whose
    component is at or below the solver's ``dry_tolerance`` (0 for a solver without
    one). The threshold is then the driest initial value: the scene's background (a
    bare bed, 0, or a prelayer at rest such as the collapse's ε <= h_dry). Cells at or
    below it hold no material, and the sources leave them alone (they treat depths at
    or below h_dry as dry: no velocity, no sedimentation; rain declares
    ``forced_cells``): invariant 2 of the module docstring.

    Parameters
    ----------
    rp : RiemannSolver
    q0 : ndarray, shape (num_eqn, num_cells)
        The initial state.

    Returns
    -------
    (int, float) or None
        None when the solver has no positive component or no initial cell is dry:
        every cell then holds material, and a window would only cost bookkeeping.

    Examples
    --------
    >>> from clawlike.riemann.shallow_water import ShallowWaterHLLE
    >>> rp = ShallowWaterHLLE(g=9.81, dry_tolerance=1e-6)
    >>> material_measure(rp, np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 0.0]]))
    (0, 0.0)
    >>> material_measure(rp, np.array([[1.0, 0.5], [0.0, 0.0]])) is None  # wet everywhere
    True
    """
    component = getattr(rp, "positive_component", None)
    if component is None or q0.shape[1] == 0:
        return None
    driest = float(np.min(q0[component]))
    if not 0.0 <= driest <= float(getattr(rp, "dry_tolerance", 0.0)):
        return None
    return int(component), driest


def freezable(boundary: Boundary, num_eqn: int) -> bool:
    """True when the boundary's ghost cells copy (or mirror) its interior cells only."""
    form = boundary.compiled_form(num_eqn)
    return form is not None and form[0] in (KIND_EXTRAPOLATION, KIND_MIRROR)


class ActiveWindow:
    """Bookkeeping of an exact active window (see the module docstring).

    Parameters
    ----------
    num_cells : int
    component : int
        Index of the component that measures material (the depth).
    threshold : float
        Cells with ``0 <= q[component] <= threshold`` hold no material.
    pin_lower, pin_upper : bool
        Keep that end of the domain inside the window.
    track_material : bool
        Keep the cells with material inside (the run has sources).

    Attributes
    ----------
    bounds : (int, int)
        Interior cells ``[lo, hi)`` updated by the next step.
    frozen : ndarray, shape (2, num_cells + 2 G - 1)
        Row 0: max |s| at each ghosted interface, valid outside the window [m/s]; row 1:
        maxima of blocks of row 0 (see :func:`_freeze`).
    outside_speed : float
        Largest entry of ``frozen`` outside the window [m/s].
    """

    def __init__(self, num_cells: int, component: int, threshold: float, pin_lower: bool,
                 pin_upper: bool, track_material: bool = True):
        self.num_cells = num_cells
        self.track_material = track_material
        self.component = component
        self.threshold = threshold
        self.pin_lower, self.pin_upper = pin_lower, pin_upper
        self.frozen = frozen_speeds(num_cells + 2 * NUM_GHOST - 1)
        self.outside_speed = 0.0
        self.bounds = (0, num_cells)
        self.loud = (0, num_cells + 2 * NUM_GHOST - 2)

    def count(self) -> int:
        """Number of interfaces in the window's solve."""
        lo, hi = self.bounds
        return hi - lo + 2 * NUM_GHOST - 1

    def inspect(self, waves, amdq, apdq) -> tuple[int, int] | None:
        """Record the loud interfaces of a solve on the window.

        Returns the grown bounds when an edge interface is loud (then solve
        again on them), else None.
        """
        lo, hi = self.bounds
        count = self.count()
        first, last = loud_range(waves, amdq, apdq, count)
        self.loud = (first, last)
        new_lo = max(0, lo - GROWTH) if lo > 0 and first <= 1 else lo
        new_hi = min(self.num_cells, hi + GROWTH) if hi < self.num_cells and last >= count - 2 \
            else hi
        return None if (new_lo, new_hi) == (lo, hi) else (new_lo, new_hi)

    def advance(self, qbc: np.ndarray, forcing, grid, t: float,
                speeds: np.ndarray) -> tuple[int, int]:
        """After a step: the bounds for the next one; freeze the speeds that leave.

        Keeps the cells beside the last solve's loud interfaces, the cells with
        material (when tracked) and the cells the sources force (``forcing`` holds
        the (source, memory) pairs with ``forced_cells(grid, t, memory)``), plus
        :data:`MARGIN`. ``speeds`` (num_waves, count) are those of the last solve on
        the current bounds; the interfaces leaving are quiet, so their cells did not
        change since.
        """
        forced_lo, forced_hi = self.num_cells, 0
        for src, memory in forcing:
            cells = src.forced_cells(grid, t, memory)
            if cells is not None and cells[1] > cells[0]:
                forced_lo, forced_hi = min(forced_lo, cells[0]), max(forced_hi, cells[1])
        lo, hi = self.bounds
        new = _propose_bounds(qbc[self.component], lo, hi, self.loud[0], self.loud[1],
                              self.threshold, self.track_material, self.num_cells,
                              forced_lo, forced_hi, self.pin_lower, self.pin_upper)
        if new != self.bounds:
            self.move(new, speeds)
        return self.bounds

    def move(self, new: tuple[int, int], speeds: np.ndarray) -> None:
        """Set the bounds to ``new``, freezing the speeds of the interfaces that leave."""
        lo, hi = self.bounds
        self.outside_speed = _freeze(self.frozen, speeds, lo, hi, new[0], new[1],
                                     self.outside_speed)
        self.bounds = (int(new[0]), int(new[1]))


@njit(cache=True, error_model="numpy")
def _propose_bounds(row, lo, hi, first, last, threshold, track_material, n, forced_lo,
                    forced_hi, pin_lower, pin_upper):
    """The next bounds (see :meth:`ActiveWindow.advance`); ``first > last``: nothing loud."""
    new_lo, new_hi = n, -1
    if forced_hi > forced_lo:
        new_lo, new_hi = forced_lo, forced_hi
    if last >= first:  # window interface j lies between interior cells lo+j-2 and lo+j-1
        new_lo = min(new_lo, lo + first - NUM_GHOST)
        new_hi = max(new_hi, lo + last)
    if track_material:
        wet_first, wet_end = _material_bounds(row, lo + NUM_GHOST, hi + NUM_GHOST, threshold)
        if wet_end > wet_first:
            new_lo = min(new_lo, wet_first - NUM_GHOST)
            new_hi = max(new_hi, wet_end - NUM_GHOST)
    if new_hi >= 0:
        new_lo = max(0, new_lo - MARGIN)
        new_hi = min(n, new_hi + MARGIN)
    else:
        new_lo = new_hi = lo
    if pin_lower:
        new_lo = 0
    if pin_upper:
        new_hi = n
    return new_lo, max(new_lo, new_hi)


@njit(cache=True, error_model="numpy")
def _freeze(frozen, speeds, lo, hi, new_lo, new_hi, outside):
    """Record max |s| of the interfaces leaving [lo, hi) for [new_lo, new_hi); return the
    largest frozen speed outside the new window (recomputed when some rejoined).

    ``frozen[0]`` holds the speeds, ``frozen[1, b]`` the largest of block b of
    :data:`FROZEN_BLOCK` entries of ``frozen[0]`` (kept for the blocks written here), so that
    the recomputation reads whole blocks outside the window by their maxima: its cost is
    that of the window's edges and the number of blocks, not of the domain (a 20 m channel's
    collapse spent 3.9 µs a step here scanning every entry, against 0.45 µs at 2 m). The
    largest of a set does not depend on how it is grouped, so the result is the same number.
    """
    values, blocks = frozen[0], frozen[1]
    end = 2 * NUM_GHOST - 1  # the window's solve covers ghosted interfaces lo .. hi + 2
    left_stop, right_start = min(new_lo, hi + end), max(new_hi + end, lo)
    for g in range(lo, left_stop):
        values[g] = _max_abs_speed(speeds, g - lo)
        outside = max(outside, values[g])
    for g in range(right_start, hi + end):
        values[g] = _max_abs_speed(speeds, g - lo)
        outside = max(outside, values[g])
    _refresh_blocks(values, blocks, lo, left_stop)
    _refresh_blocks(values, blocks, right_start, hi + end)
    if new_lo < lo or new_hi > hi:  # some frozen interfaces rejoined the window
        outside = max(_range_max(values, blocks, 0, new_lo),
                      _range_max(values, blocks, new_hi + end, values.shape[0]))
    return outside


#: Entries of the frozen speeds per block maximum (see :func:`_freeze`).
FROZEN_BLOCK = 64


def frozen_speeds(num_interfaces: int) -> np.ndarray:
    """The zeroed (2, num_interfaces) array of :func:`_freeze`: speeds, block maxima."""
    return np.zeros((2, num_interfaces))


@njit(cache=True, error_model="numpy")
def _refresh_blocks(values, blocks, start, stop):
    """Set the maxima of the blocks holding entries ``start .. stop - 1`` of ``values``."""
    if stop <= start:
        return
    n = values.shape[0]
    for b in range(start // FROZEN_BLOCK, (stop - 1) // FROZEN_BLOCK + 1):
        largest = 0.0
        for g in range(b * FROZEN_BLOCK, min(n, (b + 1) * FROZEN_BLOCK)):
            largest = max(largest, values[g])
        blocks[b] = largest


@njit(cache=True, error_model="numpy")
def _range_max(values, blocks, start, stop):
    """max(0, values[start:stop]), whole blocks read by their maxima."""
    largest = 0.0
    g = start
    while g < stop and g % FROZEN_BLOCK != 0:
        largest = max(largest, values[g])
        g += 1
    while g + FROZEN_BLOCK <= stop:
        largest = max(largest, blocks[g // FROZEN_BLOCK])
        g += FROZEN_BLOCK
    while g < stop:
        largest = max(largest, values[g])
        g += 1
    return largest


@njit(cache=True, error_model="numpy")
def _max_abs_speed(speeds, j):
    smax = 0.0
    for p in range(speeds.shape[0]):
        smax = max(smax, abs(speeds[p, j]))
    return smax


@njit(cache=True, error_model="numpy")
def _material_bounds(row, lo, hi, threshold):
    """First and one past the last index in [lo, hi) holding material (q > threshold or q < 0).

    Returns (lo, lo) when there is none; scans inward from both ends.
    """
    first = lo
    while first < hi and not (row[first] > threshold or row[first] < 0.0):
        first += 1
    if first == hi:
        return lo, lo
    end = hi
    while not (row[end - 1] > threshold or row[end - 1] < 0.0):
        end -= 1
    return first, end


#: The window's compiled steps under public names, for the compiled step driver
#: (:mod:`clawlike.timeloop.compiled_step`), which calls them by name.
propose_bounds = _propose_bounds
freeze_speeds = _freeze
