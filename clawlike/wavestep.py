"""The wave-propagation update (LeVeque 2002, eqs. 6.59-6.61 and 15.8).

Given the waves, speeds and fluctuations at every interface of a window of
``m`` cells (ghost cells included), cell ``i`` is updated by

    Q_i ← Q_i − (Δt/Δx) (A⁺ΔQ_{i−1/2} + A⁻ΔQ_{i+1/2})
              − (Δt/Δx) (F̃_{i+1/2} − F̃_{i−1/2})

with the high-resolution correction flux

    F̃_{i−1/2} = ½ Σ_p |s_p| (1 − (Δt/Δx)|s_p|) W̃_p          (waves)
    F̃_{i−1/2} = ½ Σ_p sgn(s_p) (1 − (Δt/Δx)|s_p|) Z̃_p       (f-waves)

where W̃_p = φ(θ_p) W_p is the limited wave. Indices in a window::

     cell j:    0     1     2    ...    m-3   m-2   m-1
              |-----|-----|-----|     |-----|-----|-----|
    interface:      0     1     2     m-3   m-2
                       updated cells: 2 .. m-3  (two ghosts each side)

Two implementations of the same scheme: :func:`update_compiled` (Numba, the
default) and :func:`update_numpy` (plain NumPy, the reference and the
benchmark baseline).
"""

from __future__ import annotations

import numpy as np

from clawlike.jit import njit
from clawlike.layout import fortran_flat, is_view
from clawlike.limiters import limiter_id, phi_of_projection, phi_of_projections

__all__ = ["update_compiled", "update_capacity_compiled", "update_numpy", "max_cfl"]

NUM_GHOST = 2


@njit(cache=True, error_model="numpy")
def wet_bounds(row: np.ndarray, lo: int, hi: int, threshold: float) -> tuple[int, int]:
    """First index and one past the last index in [lo, hi) with row > threshold.

    Returns (lo, lo) when there is none; scans inward from both ends.
    """
    first = lo
    while first < hi and not row[first] > threshold:
        first += 1
    if first == hi:
        return lo, lo
    end = hi
    while not row[end - 1] > threshold:
        end -= 1
    return first, end


@njit(cache=True, error_model="numpy")
def max_cfl(speeds: np.ndarray, dtdx: float) -> float:
    """Largest Courant number (Δt/Δx) max|s| over the given speeds."""
    smax = 0.0
    for p in range(speeds.shape[0]):
        for j in range(speeds.shape[1]):
            s = abs(speeds[p, j])
            if s > smax:
                smax = s
    return smax * dtdx


@njit(cache=True, error_model="numpy")
def update_compiled(q, waves, speeds, amdq, apdq, dtdx, second_order, limiter, fwave,
                    positive=-1):
    """Apply the wave-propagation update to the window ``q`` in place (Numba).

    Parameters
    ----------
    q : ndarray, shape (num_eqn, m)
        Window of the ghosted state; cells 2 .. m-3 are updated.
    waves : ndarray, shape (num_eqn, num_waves, m-1)
    speeds : ndarray, shape (num_waves, m-1)
    amdq, apdq : ndarray, shape (num_eqn, m-1)
        Outputs of the Riemann solver for the m-1 interfaces of the window.
    dtdx : float
        Δt/Δx [s/m].
    second_order : bool
        Add the limited correction flux.
    limiter : int
        Limiter id (:data:`clawlike.limiters.LIMITERS`).
    fwave : bool
        The waves are f-waves.
    positive : int
        Index of a component that must stay non-negative (the depth), or −1.
        Where the second-order update makes it negative, the correction fluxes
        at that cell's interfaces are withdrawn (see :func:`withdraw_corrections`).

    Returns
    -------
    bool
        True when every updated value is finite.
    """
    num_eqn, m = q.shape
    num_waves = speeds.shape[0]
    first, last = NUM_GHOST, m - NUM_GHOST  # updated cells: first .. last-1
    if second_order and num_eqn == 2 and num_waves == 2:
        finite, negative = _update_two_by_two(q, waves, speeds, amdq, apdq, dtdx, limiter,
                                              fwave, positive)
        if negative:
            withdraw_corrections(q, waves, speeds, dtdx, limiter, fwave, positive)
        return finite
    if second_order:
        correction = np.zeros((num_eqn, m - 1))
        for j in range(first - 1, last):  # interfaces touching updated cells
            _correction_at(waves, speeds, j, dtdx, limiter, fwave, correction[:, j])
        for i in range(first, last):
            for k in range(num_eqn):
                q[k, i] -= dtdx * (
                    apdq[k, i - 1] + amdq[k, i] + correction[k, i] - correction[k, i - 1]
                )
        if positive >= 0:
            withdraw_corrections(q, waves, speeds, dtdx, limiter, fwave, positive)
    else:
        for i in range(first, last):
            for k in range(num_eqn):
                q[k, i] -= dtdx * (apdq[k, i - 1] + amdq[k, i])
    bad = False
    for i in range(first, last):
        for k in range(num_eqn):
            value = q[k, i]
            bad |= (value - value) != 0.0  # NaN for NaN or inf
    return not bad


@njit(cache=True, error_model="numpy")
def _correction_at(waves, speeds, j, dtdx, limiter, fwave, out):
    """Correction flux F̃ at interface j into ``out`` (num_eqn,), as in the update."""
    num_eqn, num_waves = waves.shape[0], waves.shape[1]
    for k in range(num_eqn):
        out[k] = 0.0
    for p in range(num_waves):
        s = speeds[p, j]
        wnorm2 = 0.0
        for k in range(num_eqn):
            wnorm2 += waves[k, p, j] * waves[k, p, j]
        if wnorm2 == 0.0:
            continue
        upwind = j - 1 if s > 0.0 else j + 1
        dot = 0.0
        for k in range(num_eqn):
            dot += waves[k, p, upwind] * waves[k, p, j]
        phi = phi_of_projection(dot, wnorm2, limiter)
        factor = 1.0 - dtdx * abs(s)
        if fwave:
            factor *= 0.5 * phi * (1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0))
        else:
            factor *= 0.5 * phi * abs(s)
        for k in range(num_eqn):
            out[k] += factor * waves[k, p, j]


@njit(cache=True, error_model="numpy")
def withdraw_corrections(q, waves, speeds, dtdx, limiter, fwave, positive):
    """Withdraw the correction fluxes around cells whose ``positive`` component went negative.

    Notes
    -----
    The second-order update is first order plus the flux differences of the
    correction fluxes F̃. Where it leaves q[positive, i] < 0, F̃ at interfaces
    i−1/2 and i+1/2 is taken back from both neighbours (Δt/Δx F̃ added to
    the cell on its left, subtracted from the cell on its right), which leaves
    those cells first order. Each interface's flux stays single-valued, so the
    update stays conservative; a positivity-preserving first-order solver
    (hlle, hydrostatic-hll) then keeps the depth non-negative. Repeated while
    withdrawing makes a neighbour negative, until nothing changes (at most once per
    interface, so it ends; what is left negative then is the first-order update's). This
    is an a-posteriori local fallback in the spirit of MOOD (Clain, Diot &
    Loubère 2011, J. Comput. Phys. 230).

    Returns the number of interfaces whose correction was withdrawn.
    """
    num_eqn, m = q.shape
    first, last = NUM_GHOST, m - NUM_GHOST
    withdrawn = np.zeros(m - 1, dtype=np.bool_)
    flux = np.empty(num_eqn)
    count = 0
    changed = True
    while changed:
        changed = False
        for i in range(first, last):
            if not q[positive, i] < 0.0:
                continue
            for j in (i - 1, i):
                if withdrawn[j]:
                    continue
                withdrawn[j] = True
                changed = True
                count += 1
                _correction_at(waves, speeds, j, dtdx, limiter, fwave, flux)
                for k in range(num_eqn):
                    if j >= first:
                        q[k, j] += dtdx * flux[k]
                    if j + 1 < last:
                        q[k, j + 1] -= dtdx * flux[k]
    return count


@njit(cache=True, error_model="numpy")
def _limited_factor(w_h, w_hu, left_h, left_hu, right_h, right_hu, s, dtdx, limiter, fwave):
    """½ φ(θ) |s| (1 − Δt/Δx |s|) (or with sgn(s) for f-waves) for one wave of a 2-system.

    The upwind wave is the one on the left (``left_*``) when s > 0, else on the right.
    Written without branches on the data (both neighbours loaded, the results selected)
    so that the loop of :func:`_update_two_by_two` can be vectorised; the arithmetic of
    each value is unchanged.
    """
    upwind = s > 0.0
    up_h = left_h if upwind else right_h
    up_hu = left_hu if upwind else right_hu
    wnorm2 = w_h * w_h + w_hu * w_hu
    phi = phi_of_projection(up_h * w_h + up_hu * w_hu, wnorm2, limiter)
    sign = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
    size = abs(s)
    weight = sign if fwave else size
    factor = 0.5 * phi * weight * (1.0 - dtdx * abs(s))
    return 0.0 if wnorm2 == 0.0 else factor


@njit(cache=True, error_model="numpy")
def _wave_rows(waves, speeds):
    """Rows w1_h, w1_hu, w2_h, w2_hu, s1, s2 (a 6-tuple of (n,) arrays) of a 2×2 window.

    Read through the flat (Fortran-order) views, where interface j's four wave values and two
    speeds are adjacent: LLVM vectorises the loop as interleaved loads, which it does not on
    the 3-D index of an array of unknown strides (0.74 against 1.13 µs on the flagship's windows
    of about 470 interfaces). A copy, and the same values, for other layouts.
    """
    n = waves.shape[2]
    rows = np.empty((6, n))
    wf = fortran_flat(waves)
    sf = fortran_flat(speeds)
    w1h, w1hu, w2h, w2hu, s1, s2 = rows[0], rows[1], rows[2], rows[3], rows[4], rows[5]
    for j in range(n):
        w1h[j] = wf[4 * j]
        w1hu[j] = wf[4 * j + 1]
        w2h[j] = wf[4 * j + 2]
        w2hu[j] = wf[4 * j + 3]
        s1[j] = sf[2 * j]
        s2[j] = sf[2 * j + 1]
    return w1h, w1hu, w2h, w2hu, s1, s2


@njit(cache=True, error_model="numpy")
def _corrections(waves, speeds, first, last, dtdx, limiter, fwave, corr_h, corr_hu):
    """Limited correction flux F̃ of interfaces ``first - 1 .. last - 1`` of a 2×2 window.

    The waves and speeds are first copied into contiguous rows (:func:`_wave_rows`): the
    limiter's loop then reads each quantity with unit stride and no branch on the data,
    which lets it run on vector registers (the interleaved layout of the arrays kept it
    scalar).
    """
    w1h, w1hu, w2h, w2hu, s1, s2 = _wave_rows(waves, speeds)
    for j in range(first - 1, last):
        a_h, a_hu, b_h, b_hu = w1h[j], w1hu[j], w2h[j], w2hu[j]
        factor_1 = _limited_factor(a_h, a_hu, w1h[j - 1], w1hu[j - 1], w1h[j + 1],
                                   w1hu[j + 1], s1[j], dtdx, limiter, fwave)
        factor_2 = _limited_factor(b_h, b_hu, w2h[j - 1], w2hu[j - 1], w2h[j + 1],
                                   w2hu[j + 1], s2[j], dtdx, limiter, fwave)
        corr_h[j] = (0.0 + factor_1 * a_h) + factor_2 * b_h
        corr_hu[j] = (0.0 + factor_1 * a_hu) + factor_2 * b_hu


@njit(cache=True, error_model="numpy")
def _cell_update(qf, amdq_f, apdq_f, corr_h, corr_hu, first, last, dtdx, positive):
    """Q_i ← Q_i − Δt/Δx (A⁺ΔQ_{i−1/2} + A⁻ΔQ_{i+1/2} + F̃_{i+1/2} − F̃_{i−1/2}) on flat
    (Fortran-order) views, cells ``first .. last - 1``; (all finite, some q[positive] < 0)."""
    bad = False
    negative = False
    # Views starting at cell ``first`` (first >= 1), so that every index below is k or 2k + c
    # with k >= 0: LLVM then bounds the accesses and vectorises the loop (0.95 against 1.62 µs
    # with the indices 2i - 2 of a run-time ``first`` on the flagship's windows).
    q_cells = qf[2 * first:2 * last]
    right = amdq_f[2 * first:2 * last]  # A⁻ΔQ at interface i (right of cell i)
    left = apdq_f[2 * first - 2:2 * last - 2]  # A⁺ΔQ at interface i - 1
    corr_h_r, corr_h_l = corr_h[first:last], corr_h[first - 1:last - 1]
    corr_hu_r, corr_hu_l = corr_hu[first:last], corr_hu[first - 1:last - 1]
    for k in range(last - first):  # cell i = first + k lies between interfaces i-1 and i
        h = q_cells[2 * k] - dtdx * (left[2 * k] + right[2 * k] + corr_h_r[k] - corr_h_l[k])
        hu = q_cells[2 * k + 1] - dtdx * (left[2 * k + 1] + right[2 * k + 1] + corr_hu_r[k]
                                          - corr_hu_l[k])
        q_cells[2 * k] = h
        q_cells[2 * k + 1] = hu
        pair = h + hu
        bad |= (pair - pair) != 0.0  # NaN for NaN or inf: a cheap non-finite test
        negative |= ((positive == 0) & (h < 0.0)) | ((positive == 1) & (hu < 0.0))
    return not bad, negative


@njit(cache=True, error_model="numpy")
def _update_two_by_two(q, waves, speeds, amdq, apdq, dtdx, limiter, fwave, positive):
    """:func:`update_compiled` for two equations and two waves (shallow water), unrolled.

    Two passes: the limited correction flux of every interface (each limited
    once, iterations independent: :func:`_corrections`), then the cell update
    (:func:`_cell_update`), both on flat views (no copy for the Fortran-ordered
    arrays of a Simulation; a copy of ``q`` is written back otherwise). Returns
    (all finite, some q[positive] < 0).
    """
    m = q.shape[1]
    first, last = NUM_GHOST, m - NUM_GHOST
    corr_h = np.empty(m - 1)
    corr_hu = np.empty(m - 1)
    _corrections(waves, speeds, first, last, dtdx, limiter, fwave, corr_h, corr_hu)
    qf = fortran_flat(q)
    result = _cell_update(qf, fortran_flat(amdq), fortran_flat(apdq), corr_h, corr_hu, first,
                          last, dtdx, positive)
    if not is_view(qf, q):  # qf was a copy
        for i in range(first, last):
            q[0, i] = qf[2 * i]
            q[1, i] = qf[2 * i + 1]
    return result


@njit(cache=True, error_model="numpy")
def update_capacity_compiled(q, waves, speeds, amdq, apdq, dtdx, capacity, second_order,
                             limiter, fwave):
    """:func:`update_compiled` with a capacity function κ (LeVeque 2002 §6.17), in place.

    Parameters
    ----------
    capacity : ndarray, shape (m,)
        κ_i > 0 of the window's cells (the physical width of cell i over Δx).
    Others as :func:`update_compiled` (without ``positive``: a capacity is not combined
    with the positivity fallback).

    Notes
    -----
    Cell i is updated with Δt/(κ_i Δx) in place of Δt/Δx, and the correction
    flux at interface j uses the mean ½(Δt/(κ_j Δx) + Δt/(κ_{j+1} Δx)) in its
    factor (1 − Δt/(κΔx)|s|), as Clawpack's ``step1`` does::

        Q_i ← Q_i − Δt/(κ_i Δx) (A⁺ΔQ_{i−1/2} + A⁻ΔQ_{i+1/2} + F̃_{i+1/2} − F̃_{i−1/2})

    Returns True when every updated value is finite.
    """
    num_eqn, m = q.shape
    first, last = NUM_GHOST, m - NUM_GHOST
    correction = np.zeros((num_eqn, m - 1))
    if second_order:
        for j in range(first - 1, last):
            dtdx_face = 0.5 * (dtdx / capacity[j] + dtdx / capacity[j + 1])
            _correction_at(waves, speeds, j, dtdx_face, limiter, fwave, correction[:, j])
    bad = False
    for i in range(first, last):
        dtdx_cell = dtdx / capacity[i]
        for k in range(num_eqn):
            q[k, i] -= dtdx_cell * (
                apdq[k, i - 1] + amdq[k, i] + correction[k, i] - correction[k, i - 1]
            )
            value = q[k, i]
            bad |= (value - value) != 0.0
    return not bad


def update_numpy(q, waves, speeds, amdq, apdq, dtdx, second_order, limiter_name, fwave,
                 positive=-1, capacity=None):
    """The same update as :func:`update_compiled` in vectorised NumPy.

    ``limiter_name`` is a name (``"mc"``), not an id. With ``capacity`` (κ of
    the window's cells, shape (m,)) it is :func:`update_capacity_compiled` instead.
    """
    inner = slice(NUM_GHOST, q.shape[1] - NUM_GHOST)
    if capacity is not None:  # Δt/(κΔx): per interface in the correction, per cell in the update
        dtdx_face = (0.5 * (dtdx / capacity[:-1] + dtdx / capacity[1:]))[1:-1]
        dtdx_cell = dtdx / capacity[inner]
    else:
        dtdx_face = dtdx_cell = dtdx
    du = apdq[:, :-1] + amdq[:, 1:]  # cell i uses interfaces i-1 and i
    if second_order:
        wnorm2 = np.einsum("kpj,kpj->pj", waves, waves)
        up_left = np.einsum("kpj,kpj->pj", waves[:, :, :-2], waves[:, :, 1:-1])
        up_right = np.einsum("kpj,kpj->pj", waves[:, :, 2:], waves[:, :, 1:-1])
        s = speeds[:, 1:-1]
        dot = np.where(s > 0.0, up_left, up_right)
        phi = phi_of_projections(dot, wnorm2[:, 1:-1], limiter_id(limiter_name))
        weight = np.sign(s) if fwave else np.abs(s)
        factor = 0.5 * phi * weight * (1.0 - dtdx_face * np.abs(s))
        correction = np.zeros_like(amdq)
        correction[:, 1:-1] = np.einsum("pj,kpj->kj", factor, waves[:, :, 1:-1])
        du = du + correction[:, 1:] - correction[:, :-1]
    q[:, inner] -= dtdx_cell * du[:, NUM_GHOST - 1 : du.shape[1] - NUM_GHOST + 1]
    if second_order and positive >= 0:
        _withdraw_numpy(q, correction, dtdx, positive)
    return bool(np.isfinite(q[:, inner]).all())


def _withdraw_numpy(q, correction, dtdx, positive):
    """NumPy twin of :func:`withdraw_corrections` (same rule, whole passes at once)."""
    m = q.shape[1]
    first, last = NUM_GHOST, m - NUM_GHOST
    withdrawn = np.zeros(m - 1, dtype=bool)
    while True:
        negative = np.flatnonzero(q[positive, first:last] < 0.0) + first
        if negative.size == 0:
            return
        interfaces = np.unique(np.concatenate([negative - 1, negative]))
        interfaces = interfaces[~withdrawn[interfaces]]
        if interfaces.size == 0:
            return
        withdrawn[interfaces] = True
        for j in interfaces:  # few cells: the fallback is rare and local
            if j >= first:
                q[:, j] += dtdx * correction[:, j]
            if j + 1 < last:
                q[:, j + 1] -= dtdx * correction[:, j]
