"""Hydrostatic reconstruction (Audusse et al. 2004) with HLLE: well balanced and positive.

The interface states are reconstructed (:func:`hydrostatic_depths`) and
solved by the HLLE point solver :func:`~clawlike.riemann.shallow_water.hlle.hll_interface`;
on a flat bed with Godunov's fluctuations at transonic rarefactions
(:func:`hydrostatic_interface`), which makes it ``hlle`` there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.jit import njit
from clawlike.layout import fortran_flat, is_view
from clawlike.registry import register_riemann
from clawlike.riemann.compiled import (
    dispatcher,
    largest_speed,
    store_two_waves,
)
from clawlike.riemann.shallow_water.common import (
    BED,
    DEPTH,
    MOMENTUM,
    ShallowWater,
    cell_velocity,
    gravity_and_tolerance,
    roots,
    sonic_fluctuations,
)
from clawlike.riemann.shallow_water.hlle import hll_interface

__all__ = ["ShallowWaterHydrostaticHLL", "hydrostatic_depths", "hydrostatic_interface",
           "centred_source_cell"]


@njit(cache=True, error_model="numpy", inline="always")
def hydrostatic_depths(h_l, h_r, b_l, b_r):
    """Reconstructed depths h_l* = max(0, h_l - max(0, b_r - b_l)), h_r* likewise."""
    return max(0.0, h_l - max(0.0, b_r - b_l)), max(0.0, h_r - max(0.0, b_l - b_r))


@njit(cache=True, error_model="numpy")
def hydrostatic_interface(
    h_l, hu_l, u_l, hstar_l, root_l, c_l, h_r, hu_r, u_r, hstar_r, root_r, c_r, flat, g, tol
):
    """The ``hydrostatic-hll`` solver at one interface (arguments as :func:`hll_interface`).

    :func:`hll_interface` on the reconstructed depths; where the bed is flat
    (``flat``: b_l = b_r, so hstar = max(h, 0)) with Godunov's fluctuations at
    a transonic rarefaction (:func:`~clawlike.riemann.shallow_water.common.sonic_fluctuations`,
    as ``hlle``). Returns the 10-tuple of :func:`hll_interface`.
    """
    out = hll_interface(
        h_l, hu_l, u_l, hstar_l, root_l, c_l, h_r, hu_r, u_r, hstar_r, root_r, c_r, g, tol
    )
    if not flat:
        return out
    return sonic_fluctuations(out, h_l, hu_l, u_l, c_l, h_r, u_r, c_r,
                              hstar_l <= tol, hstar_r <= tol, g)


@njit(cache=True, error_model="numpy")
def _hydrostatic_hll_kernel(q_l, q_r, aux_l, aux_r, params, waves, speeds, amdq, apdq):
    g, tol = gravity_and_tolerance(params)
    for i in range(q_l.shape[1]):
        b_l = aux_l[BED, i]
        b_r = aux_r[BED, i]
        h_l = q_l[DEPTH, i]
        h_r = q_r[DEPTH, i]
        hu_l = q_l[MOMENTUM, i]
        hu_r = q_r[MOMENTUM, i]
        hstar_l, hstar_r = hydrostatic_depths(h_l, h_r, b_l, b_r)
        u_l = cell_velocity(h_l, hu_l, tol)
        u_r = cell_velocity(h_r, hu_r, tol)
        root_l, c_l = roots(hstar_l, g)
        root_r, c_r = roots(hstar_r, g)
        out = hydrostatic_interface(h_l, hu_l, u_l, hstar_l, root_l, c_l,
                                    h_r, hu_r, u_r, hstar_r, root_r, c_r, b_l == b_r, g, tol)
        store_two_waves(out, i, waves, speeds, amdq, apdq)


@njit(cache=True, error_model="numpy")
def _cell_rows(qf, bed, tol):
    """Rows h, hu, u = hu/h (0 where h <= tol), b of the m cells of a window, (4, m).

    ``qf`` is the window's (h, hu) in Fortran order (cell i's h at 2i, hu at 2i + 1),
    ``bed`` its bed row. Copied into contiguous rows, which the solve's loop reads.
    """
    m = bed.shape[0]
    cells = np.empty((4, m))
    h, hu, u, b = cells[0], cells[1], cells[2], cells[3]
    for i in range(m):
        depth, momentum = qf[2 * i], qf[2 * i + 1]
        h[i] = depth
        hu[i] = momentum
        u[i] = cell_velocity(depth, momentum, tol)
        b[i] = bed[i]
    return cells


@njit(cache=True, error_model="numpy")
def _hll_solves(cells, wf, sf, af, pf, g, tol):
    """:func:`hll_interface` on the reconstructed depths of interfaces i+1/2 (cells i, i+1).

    Writes interface i's waves, speeds and fluctuations into the Fortran-order flat
    outputs (``wf[4 i + 2 p + k]`` = waves[k, p, i], ``sf[2 i + p]``, ``af[2 i + k]``,
    ``pf[2 i + k]``). Every function called here is inlined (``inline="always"``) and
    branch free, so LLVM vectorises the loop (four interfaces per AVX2 instruction,
    interleaved stores); √h* and √(g h*) are computed from h* on both sides
    (:func:`roots`), which where h* = h is the cell's own value.
    """
    h, hu, u, bed = cells[0], cells[1], cells[2], cells[3]
    for i in range(cells.shape[1] - 1):
        h_l = h[i]
        h_r = h[i + 1]
        hstar_l, hstar_r = hydrostatic_depths(h_l, h_r, bed[i], bed[i + 1])
        root_l, c_l = roots(hstar_l, g)
        root_r, c_r = roots(hstar_r, g)
        (wf[4 * i], wf[4 * i + 1], wf[4 * i + 2], wf[4 * i + 3], sf[2 * i], sf[2 * i + 1],
         af[2 * i], af[2 * i + 1], pf[2 * i], pf[2 * i + 1]) = hll_interface(
            h_l, hu[i], u[i], hstar_l, root_l, c_l, h_r, hu[i + 1], u[i + 1], hstar_r,
            root_r, c_r, g, tol)


@njit(cache=True, error_model="numpy")
def _flat_bed_sonic_pass(cells, sf, af, pf, g, tol):
    """The flat-bed sonic part of :func:`hydrostatic_interface`, as a pass after the HLL solves.

    Where b_i = b_{i+1} and s_1 < 0 < s_2 the fluctuations (flat outputs as in
    :func:`_hll_solves`) go through
    :func:`~clawlike.riemann.shallow_water.common.sonic_fluctuations` with the arguments
    :func:`hydrostatic_interface` gives it, so the result is the same bit for bit.

    A separate pass, as the sonic branch slows the HLL loop (it would stop it being
    vectorised). Session 5's measurements of the window solve per flagship step
    (``benchmarks/profile_collapse.py``, quiet machine, scalar HLL loop): 20.6-22.0 µs with
    it merged into the loop's tuple, 15.1-16.1 as a pass after it.
    """
    h, hu, u, bed = cells[0], cells[1], cells[2], cells[3]
    for i in range(cells.shape[1] - 1):
        if bed[i] != bed[i + 1] or not (sf[2 * i] < 0.0 < sf[2 * i + 1]):
            continue
        hstar_l, hstar_r = hydrostatic_depths(h[i], h[i + 1], bed[i], bed[i + 1])
        out = sonic_fluctuations(
            (0.0, 0.0, 0.0, 0.0, sf[2 * i], sf[2 * i + 1], af[2 * i], af[2 * i + 1],
             pf[2 * i], pf[2 * i + 1]),
            h[i], hu[i], u[i], roots(hstar_l, g)[1], h[i + 1], u[i + 1],
            roots(hstar_r, g)[1], hstar_l <= tol, hstar_r <= tol, g,
        )
        af[2 * i], af[2 * i + 1], pf[2 * i], pf[2 * i + 1] = out[6], out[7], out[8], out[9]


@njit(cache=True, error_model="numpy")
def _hydrostatic_hll_window_kernel(q, aux, params, waves, speeds, amdq, apdq):
    """:func:`_hydrostatic_hll_kernel` on interfaces i+1/2 of a window (cells i, i+1).

    Returns max|s| (NaN if a speed is NaN). The same numbers as the per-interface kernel,
    bit for bit (``tests/test_fast_paths.py``), computed in passes: the cells' h, hu, u, b
    into rows (:func:`_cell_rows`), the HLL solves (:func:`_hll_solves`, vectorised), the
    flat-bed sonic fluctuations (:func:`_flat_bed_sonic_pass`) and the largest speed
    (:func:`largest_speed`). The arrays are read and written through their Fortran-order
    flat views (:func:`~clawlike.layout.fortran_flat`): no copy for a Simulation's
    arrays; where a flat array is a copy (:func:`~clawlike.layout.is_view`) the results
    are copied back.
    """
    g, tol = gravity_and_tolerance(params)
    cells = _cell_rows(fortran_flat(q), aux[BED], tol)
    wf, sf = fortran_flat(waves), fortran_flat(speeds)
    af, pf = fortran_flat(amdq), fortran_flat(apdq)
    _hll_solves(cells, wf, sf, af, pf, g, tol)
    _flat_bed_sonic_pass(cells, sf, af, pf, g, tol)
    if not (is_view(wf, waves) and is_view(sf, speeds) and is_view(af, amdq)
            and is_view(pf, apdq)):
        _unflatten_two_wave_results(wf, sf, af, pf, waves, speeds, amdq, apdq)
    return largest_speed(speeds[0], speeds[1])


@njit(cache=True, error_model="numpy")
def _unflatten_two_wave_results(wf, sf, af, pf, waves, speeds, amdq, apdq):
    """Copy the Fortran-order flat results into output arrays of another layout."""
    for i in range(speeds.shape[1]):
        store_two_waves((wf[4 * i], wf[4 * i + 1], wf[4 * i + 2], wf[4 * i + 3], sf[2 * i],
                         sf[2 * i + 1], af[2 * i], af[2 * i + 1], pf[2 * i], pf[2 * i + 1]),
                        i, waves, speeds, amdq, apdq)


@njit(cache=True, error_model="numpy")
def centred_source_cell(h_m, hu_m, b_m, h_p, hu_p, b_p, g, tol):
    """Flux difference minus Audusse's centred source inside one cell, (mass, momentum).

    ``_m`` is the cell's left edge (x_{i−1/2}⁺), ``_p`` its right edge (x_{i+1/2}⁻)::

        f(q⁺) − f(q⁻) − Sc,   Sc = (0, g (h⁻ + h⁺)/2 (b⁻ − b⁺))
        = (hu⁺ − hu⁻,  hu⁺ u⁺ − hu⁻ u⁻ + g (h⁻ + h⁺)/2 ((h⁺ + b⁺) − (h⁻ + b⁻)))

    (Audusse et al. 2004, §2.3); u = hu/h above ``tol``, else 0. The second
    form has no ½ g h² cancellation: a flat surface gives 0 up to the rounding of h + b.
    """
    u_m = hu_m / h_m if h_m > tol else 0.0
    u_p = hu_p / h_p if h_p > tol else 0.0
    pressure = 0.5 * g * (h_m + h_p) * ((h_p + b_p) - (h_m + b_m))
    return hu_p - hu_m, hu_p * u_p - hu_m * u_m + pressure


@njit(cache=True, error_model="numpy")
def _centred_source_kernel(q_l, q_r, aux_l, aux_r, params, waves, speeds, amdq, apdq):
    """The method of lines' in-cell term (:func:`centred_source_cell`) as a kernel.

    ``q_l``/``aux_l`` are the left edges of the n cells, ``q_r``/``aux_r`` their
    right edges; the whole term goes into ``amdq`` (``apdq``, waves and speeds are 0).
    """
    g, tol = gravity_and_tolerance(params)
    for i in range(q_l.shape[1]):
        amdq[DEPTH, i], amdq[MOMENTUM, i] = centred_source_cell(
            q_l[DEPTH, i], q_l[MOMENTUM, i], aux_l[BED, i],
            q_r[DEPTH, i], q_r[MOMENTUM, i], aux_r[BED, i], g, tol)
        for k in range(2):
            apdq[k, i] = 0.0
            speeds[k, i] = 0.0
            for p in range(2):
                waves[k, p, i] = 0.0


@register_riemann("hydrostatic-hll")
@dataclass(frozen=True)
class ShallowWaterHydrostaticHLL(ShallowWater):
    """Hydrostatic reconstruction (Audusse et al. 2004) with HLLE; well balanced and positive.

    Parameters ``g`` and ``dry_tolerance`` as in
    :class:`~clawlike.riemann.shallow_water.common.ShallowWater`.

    Notes
    -----
    aux = (b,): bed elevation [m]. Reconstruction at the interface
    (Audusse et al. 2004, eq. 2.11), velocities kept::

        b* = max(b_l, b_r)
        h_l* = max(0, h_l + b_l - b*) = max(0, h_l - max(0, b_r - b_l))
        h_r* = max(0, h_r + b_r - b*) = max(0, h_r - max(0, b_l - b_r))
        q_l* = (h_l*, h_l* u_l),   q_r* = (h_r*, h_r* u_r)

    (the second form keeps h* = h bit-for-bit on the higher side). F* is
    the HLLE flux of (q_l*, q_r*) (:class:`ShallowWaterHLLE`), i.e.
    F* = f(q_l*) + Σ_p min(s_p,0) W_p with the HLLE waves W_1 = q_m - q_l*,
    W_2 = q_r* - q_m and speeds s_1, s_2 of the reconstructed states, which
    are also the returned waves and speeds. The fluctuations::

        A^-ΔQ = F* + (0, ½ g (h_l² - h_l*²)) - f(q_l)
              = (h_l* u_l - hu_l) (1, u_l) + Σ_p min(s_p, 0) W_p
        A^+ΔQ = f(q_r) - F* - (0, ½ g (h_r² - h_r*²))
              = (hu_r - h_r* u_r) (1, u_r) + Σ_p max(s_p, 0) W_p

    The second forms are what is computed: they contain no ½ g h²
    cancellation, so a lake at rest (u = 0, h + b constant, including a
    wet cell against a dry cell whose bed is above the surface, where
    h_l* = h_r* = 0) gives q_l* = q_r*, zero waves and zero fluctuations up
    to the rounding of h + b itself. With b_l = b_r, h* = h and
    amdq + apdq = f(q_r) - f(q_l) (conservative for a flat bed). A dry
    cell's momentum is replaced by 0 as in ``hlle``.

    Transonic rarefactions on a flat bed (b_l = b_r): Godunov's fluctuations
    at the sonic state, A^-ΔQ = f(q_s) - f(q_l), A^+ΔQ = f(q_r) - f(q_s),
    waves and speeds unchanged, exactly as ``hlle`` (see
    :class:`~clawlike.riemann.shallow_water.hlle.ShallowWaterHLLE`), so on a
    flat bed the two solvers agree. Ritter's h(0) at 800 cells, order 1:
    2.2 % high without them, 0.26 % with them. Over a bed step (b_l ≠ b_r) they
    are not taken, as in ``augmented``: the reconstructed states then often
    look like a transonic rarefaction (a steady transcritical crest, a flow
    down the deposit's step) whose homogeneous sonic state is not the
    interface state. Measured on branch sonic with them at every interface:
    the hydraulic jump's Bernoulli branches 4.7x further from the exact ones
    (max error 4.0e-3 -> 1.9e-2 m at 250 cells, 2.1e-3 -> 9.6e-3 at 500), and
    of the firings in a granular collapse 85 % were at bed steps (wet on both
    sides). The flagship moves by < 0.04 % either way.

    Positivity: h* <= h and the HLLE middle state has non-negative depth,
    so the first-order scheme keeps h >= 0 under the CFL condition of the
    homogeneous HLLE scheme (Audusse et al. 2004, Theorem 2.1; CFL <= 1/2 by
    the Harten-Lax-van Leer averaging argument). In our own first-order
    runs (dam break onto a dry bed, run-up onto a dry step and a beach, a
    drying double rarefaction, 200 random wet/dry states over random beds)
    no negative depth appeared at CFL 0.9; at CFL 1.0 the worst was
    -2e-22 m (round-off).

    Second order over a bed (Audusse et al. 2004, §2.3): the wave limiters leave
    this solver first order where b varies (its interface source falls on one
    side), so it declares ``bed_second_order_scheme = "muscl"`` and at order 2
    over an uneven bed the Simulation runs the MUSCL method of lines
    (:mod:`clawlike.mol`, :mod:`clawlike.muscl`): these fluctuations at the
    reconstructed edge states, and inside each cell :meth:`cell_kernel`'s
    f(q⁺) − f(q⁻) − Sc with Audusse's centred source, so that
    dQ_i/dt = −(F⁻_{i+1/2} − F⁺_{i−1/2} − Sc_i)/Δx.

    References
    ----------
    E. Audusse, F. Bouchut, M.-O. Bristeau, R. Klein & B. Perthame, SIAM J.
    Sci. Comput. 25, 2050 (2004).
    B. Einfeldt, SIAM J. Numer. Anal. 25, 294 (1988).

    Examples
    --------
    >>> import numpy as np
    >>> rp = ShallowWaterHydrostaticHLL(g=9.81)
    >>> q = np.array([[0.4, 0.0], [0.0, 0.0]]); b = np.array([[0.0, 0.5]])  # wet | dry step
    >>> waves, speeds, amdq, apdq = rp.solve(q[:, :1], q[:, 1:], b[:, :1], b[:, 1:])
    >>> bool(np.all(amdq == 0.0) and np.all(apdq == 0.0) and np.all(waves == 0.0))
    True
    """

    num_aux: ClassVar[int] = 1
    aux_components: ClassVar[tuple[str, ...]] = ("b",)
    fwave: ClassVar[bool] = False
    conservative: ClassVar[bool] = True  # for a flat bed, b_l = b_r

    positivity_preserving: ClassVar[bool] = True
    well_balanced: ClassVar[bool] = True
    handles_dry_states: ClassVar[bool] = True
    #: Its second order over a varying bed needs the MUSCL method of lines (h, u and h + b
    #: reconstructed, SSP-RK3, :mod:`clawlike.mol`): the wave limiters leave it first order
    #: there, with a steady state that depends on Δt. The Simulation reads this at order 2.
    bed_second_order_scheme: ClassVar[str] = "muscl"
    #: Lake at rest exactly (``well_balanced``), but at order 1 a moving steady state over a
    #: bed is only first-order accurate: the HLL diffusion s_l s_r (q*_r − q*_l)/(s_r − s_l)
    #: is O(Δx) wherever the state varies, as in any first-order HLL scheme.
    moving_steady_states_first_order: ClassVar[bool] = True
    interface_kernel = staticmethod(_hydrostatic_hll_kernel)
    window_interface_kernel = staticmethod(_hydrostatic_hll_window_kernel)

    def cell_kernel(self):
        """``(kernel, params)`` of the method of lines' in-cell term: Audusse's centred source.

        The MUSCL method of lines calls it on the (left edge, right edge) states of each
        cell in place of a Riemann problem inside the cell (:func:`centred_source_cell`).
        """
        return dispatcher(_centred_source_kernel), self.kernel_params()
