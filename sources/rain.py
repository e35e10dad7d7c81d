"""The raining column of Larrieu et al. (2006) (docs/model.md §3.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.driver_codes import BUDGET_ADDED, BUDGET_HAS_ADDED, DriverForm
from clawlike.errors import ClawlikeInputError
from clawlike.grid import Grid
from clawlike.jit import njit
from clawlike.registry import register_source
from clawlike.source_base import SourceContext, SourceTerm

__all__ = ["RainingColumn", "lock_weights", "rain_driver_step"]

DEPTH, MOMENTUM = 0, 1


def lock_weights(
    centers: np.ndarray,
    dx: float,
    start: float,
    width: float,
) -> tuple[int, int, np.ndarray]:
    """Covered fractions of the cells overlapping the lock ``[start, start + width]``.

    Parameters
    ----------
    centers : ndarray, shape (n,)
        Cell centres [m], increasing.
    dx : float
        Cell width [m].
    start, width : float
        Lock position and width x0 [m].

    Returns
    -------
    lo, hi : int
        The lock cells are ``lo:hi``.
    weights : ndarray, shape (hi - lo,)
        Fraction of each of those cells inside the lock, in (0, 1]; the cell
        containing the lock's end is weighted by its covered fraction, so that
        ``weights.sum() * dx == width`` to round-off on any grid.

    Examples
    --------
    >>> lo, hi, w = lock_weights(np.array([0.5, 1.5, 2.5]), 1.0, 0.0, 1.25)
    >>> lo, hi, w.tolist()
    (0, 2, [1.0, 0.25])
    """
    centers = np.asarray(centers)
    last = _LAST_LOCK[0]
    if last is not None and last[0] is centers and last[1] == (dx, start, width):
        (lo, hi, weights), (low, high, near) = last[2], last[3]
        if np.array_equal(centers[low:high], near):
            return lo, hi, weights.copy()
    end = start + width
    lo = int(centers.searchsorted(start - 0.5 * dx, side="right"))
    hi = int(centers.searchsorted(end + 0.5 * dx, side="left"))
    left = np.maximum(centers[lo:hi] - 0.5 * dx, start)
    right = np.minimum(centers[lo:hi] + 0.5 * dx, end)
    weights = np.minimum(np.maximum((right - left) / dx, 0.0), 1.0)
    kept = (weights > 0.0).nonzero()[0]
    first, final = (int(kept[0]), int(kept[-1])) if kept.size else (0, -1)
    found = lo + first, lo + final + 1, weights[first : final + 1]
    low, high = max(lo - 1, 0), hi + 1  # the centres that decide lo, hi and the weights
    _LAST_LOCK[0] = (centers, (dx, start, width), (found[0], found[1], found[2].copy()),
                     (low, high, centers[low:high].copy()))
    return found


#: The last call of :func:`lock_weights` and its answer: a run's build asks three
#: times for the same grid (the initial state, the monitor's and the rain's), about
#: 70 µs each, once per member of a sweep. The answer is reused for the same array
#: (by identity) only where its centres around the lock are still the same values:
#: with increasing centres those decide ``lo``, ``hi`` and the weights.
_LAST_LOCK: list = [None]


@njit(cache=True)
def _rain_kernel(q, lo, weights, depth, momentum, dry_tolerance):
    """:meth:`RainingColumn.step_exact` on the lock cells ``lo:lo + len(weights)`` (Numba)."""
    for k in range(weights.shape[0]):
        i = lo + k
        h = q[DEPTH, i]
        h_new = h + depth * weights[k]
        if momentum and h > dry_tolerance:
            q[MOMENTUM, i] = q[MOMENTUM, i] * (h_new / h)
        q[DEPTH, i] = h_new


@njit(cache=True)
def rain_driver_step(q, aux, lo, hi, t, dt, dx, params, state, budget):
    """:meth:`RainingColumn.step_exact` for the compiled step driver (the same operations).

    ``params = (t_r, g, first lock cell, Σ weights, momentum, h_dry, weights...)``.
    """
    if t >= params[0]:  # is_idle
        return 0
    t1 = t + dt
    if params[0] < t1:  # rained_depth(t, t + dt)
        t1 = params[0]
    if t1 <= t:
        return 0
    depth = 0.5 * params[1] * (t1 - t) * (t1 + t)
    if depth == 0.0:
        return 0
    budget[BUDGET_ADDED] = budget[BUDGET_ADDED] + depth * params[3] * dx
    budget[BUDGET_HAS_ADDED] = 1.0
    _rain_kernel(q, int(params[2]), params[6:], depth, params[4] != 0.0, params[5])
    return 0


@register_source("raining-column")
@dataclass(frozen=True)
class RainingColumn(SourceTerm):
    """Mass raining into the lock, q(x, t) = g t H(x0 − x) H(t_r − t) (docs/model.md §3.2).

    Parameters
    ----------
    lock_width : float
        x0 [m]: the lock is ``[lock_start, lock_start + x0]``.
    rain_depth : float
        h0 − h_i [m]: the depth rained in until t_r; the rained volume per unit
        width is ``rain_depth · lock_width``.
    g : float
        Gravity of the free fall [m s-2].
    momentum : bool
        Rain momentum switch (docs/model.md §3.5). On: the rain carries the local
        velocity (h changes, u unchanged). Off: hu unchanged.
    lock_start : float
        Back of the lock [m].
    dry_tolerance : float
        h_dry [m]; with momentum on, hu is rescaled only where the old h exceeds it.

    Notes
    -----
    The rate is integrated exactly over each step: with t₁ = min(t + Δt, t_r),
    each lock cell i receives ``w_i · g (t₁² − t²) / 2`` where w_i is its covered
    fraction of the lock (:func:`lock_weights`); so Σ w_i Δx = x0 and the total
    rained volume is g t_r² x0 / 2 = (h0 − h_i) x0 to round-off on any grid.
    The volume added is accumulated in ``ctx.budget["added"]``.

    References
    ----------
    Larrieu, Staron & Hinch (2006), J. Fluid Mech. 554, 259, §4.
    """

    changes: ClassVar[tuple[str, ...]] = ("h", "hu")
    has_exact: ClassVar[bool] = True

    lock_width: float = 0.09
    rain_depth: float = 0.621
    g: float = 9.81
    momentum: bool = True
    lock_start: float = 0.0
    dry_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        if not (self.lock_width > 0 and self.rain_depth >= 0 and self.g > 0):
            raise ClawlikeInputError("lock_width and g must be positive, rain_depth >= 0")
        # per-run constants (the dataclass is frozen): t_r, and the lock cells and
        # weights of each grid seen, computed once instead of every step
        object.__setattr__(self, "_rain_time", math.sqrt(2.0 * self.rain_depth / self.g))
        object.__setattr__(self, "_lock_cache", {})

    @property
    def rain_time(self) -> float:
        """t_r = sqrt(2 (h0 − h_i) / g) [s]."""
        return self._rain_time

    def lock(self, x: np.ndarray, dx: float) -> tuple[int, int, np.ndarray, float]:
        """``(lo, hi, weights, weights.sum())`` of :func:`lock_weights` on this grid (cached)."""
        key = (x.shape[0], float(x[0]), dx)
        cached = self._lock_cache.get(key)
        if cached is None:
            lo, hi, weights = lock_weights(x, dx, self.lock_start, self.lock_width)
            cached = (lo, hi, np.ascontiguousarray(weights), float(weights.sum()))
            self._lock_cache[key] = cached
        return cached

    def rained_depth(self, t0: float, t1: float) -> float:
        """Depth rained over [t0, t1]: ∫ g t dt over [t0, min(t1, t_r)] [m]."""
        t1 = min(t1, self._rain_time)
        if t1 <= t0:
            return 0.0
        return 0.5 * self.g * (t1 - t0) * (t1 + t0)

    def is_idle(self, t: float, memory: dict) -> bool:
        return t >= self._rain_time

    def forced_cells(self, grid: Grid, t: float, memory: dict) -> tuple[int, int] | None:
        """The lock cells while it rains (so the active window holds them)."""
        if t >= self._rain_time:
            return None
        # cells overlapping [start, start + x0], by arithmetic (no centres array per call)
        lo = max(0, math.floor((self.lock_start - grid.lower) / grid.dx))
        hi = min(
            grid.num_cells, math.ceil((self.lock_start + self.lock_width - grid.lower) / grid.dx)
        )
        return lo, hi

    def driver_form(self, grid: Grid, memory: dict) -> DriverForm:
        """The exact step in the compiled step driver (:func:`rain_driver_step`); it forces
        the lock cells into the window while it rains."""
        lo, _, weights, weight_sum = self.lock(grid.centers, grid.dx)
        params = np.concatenate([[self._rain_time, self.g, lo, weight_sum,
                                  float(self.momentum), self.dry_tolerance], weights])
        forced = self.forced_cells(grid, 0.0, memory) or (0, 0)
        return DriverForm(rain_driver_step, params, np.zeros(1),
                          (forced[0], forced[1], self._rain_time))

    def step_exact(self, ctx: SourceContext, t: float, dt: float) -> None:
        depth = self.rained_depth(t, t + dt)
        if depth == 0.0:
            return
        lo, hi, weights, weight_sum = self.lock(ctx.x, ctx.dx)
        added = ctx.budget.get("added", 0.0) + depth * weight_sum * ctx.dx
        if ctx.compiled:
            _rain_kernel(ctx.q, lo, weights, depth, self.momentum, self.dry_tolerance)
            ctx.budget["added"] = added
            return
        h = ctx.q[DEPTH, lo:hi]
        h_new = h + depth * weights
        if self.momentum:
            hu = ctx.q[MOMENTUM, lo:hi]
            wet = h > self.dry_tolerance
            hu[...] = np.where(wet, hu * (h_new / np.where(wet, h, 1.0)), hu)
        h[...] = h_new
        ctx.budget["added"] = added
