"""HLL solver with Einfeldt speeds (HLLE) for the shallow-water equations.

The point solver :func:`hll_interface` (HLLE on given, possibly
reconstructed, depths) is the one implementation: ``hlle`` calls it with the
cell depths (:func:`hlle_interface`, which adds Godunov's fluctuations at
transonic rarefactions), ``hydrostatic-hll`` (:mod:`.hydrostatic_hll`) with the
hydrostatically reconstructed ones (with them on a flat bed only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from clawlike.jit import njit
from clawlike.registry import register_riemann
from clawlike.riemann.compiled import store_two_waves
from clawlike.riemann.shallow_water.common import (
    DEPTH,
    MOMENTUM,
    ShallowWater,
    cell_velocity,
    einfeldt_bounds,
    gravity_and_tolerance,
    roe_speeds,
    roots,
    sonic_fluctuations,
)

__all__ = ["ShallowWaterHLLE", "hll_interface", "hll_point", "hlle_interface"]


@njit(cache=True, error_model="numpy", inline="always")
def hll_interface(
    h_l, hu_l, u_l, hstar_l, root_l, c_l, h_r, hu_r, u_r, hstar_r, root_r, c_r, g, tol
):
    """HLLE on reconstructed depths at one interface (hstar = h: plain HLLE).

    h, hu, u = hu/h (0 where h <= tol) are the cell's; hstar is the
    reconstructed depth and root = √max(hstar, 0), c = √(g max(hstar, 0)) are
    taken as arguments so that :func:`_hydrostatic_hll_window_kernel` can
    reuse each cell's values where hstar = h.

    Returns (w1_h, w1_hu, w2_h, w2_hu, s1, s2, amdq_h, amdq_hu, apdq_h, apdq_hu).
    """
    # Reconstructed momentum h* u, keeping hu bit-for-bit where nothing changed.
    hustar_l = hu_l if (hstar_l == h_l and h_l > tol) else hstar_l * u_l
    hustar_r = hu_r if (hstar_r == h_r and h_r > tol) else hstar_r * u_r

    u_hat, c_hat = roe_speeds(hstar_l, u_l, root_l, hstar_r, u_r, root_r, g, tol)
    s1, s2 = einfeldt_bounds(u_l, c_l, u_r, c_r, u_hat, c_hat, hstar_l <= tol, hstar_r <= tol)

    dq_h = hstar_r - hstar_l
    dq_hu = hustar_r - hustar_l
    df_h = dq_hu
    df_hu = (hustar_r * u_r - hustar_l * u_l) + 0.5 * g * (dq_h * (hstar_r + hstar_l))
    inv_width = 1.0 / (s2 - s1)
    w1_h = (s2 * dq_h - df_h) * inv_width
    w1_hu = (s2 * dq_hu - df_hu) * inv_width
    w2_h = (df_h - s1 * dq_h) * inv_width
    w2_hu = (df_hu - s1 * dq_hu) * inv_width

    left_1 = min(s1, 0.0)
    left_2 = min(s2, 0.0)
    right_1 = max(s1, 0.0)
    right_2 = max(s2, 0.0)
    # (1, u) times the momentum the reconstruction removed, plus the HLLE fluctuations.
    lost_l = hustar_l - hu_l
    lost_r = hu_r - hustar_r
    return (
        w1_h,
        w1_hu,
        w2_h,
        w2_hu,
        s1,
        s2,
        lost_l + (left_1 * w1_h + left_2 * w2_h),
        lost_l * u_l + (left_1 * w1_hu + left_2 * w2_hu),
        lost_r + (right_1 * w1_h + right_2 * w2_h),
        lost_r * u_r + (right_1 * w1_hu + right_2 * w2_hu),
    )


@njit(cache=True, error_model="numpy")
def hll_point(h_l, hu_l, h_r, hu_r, hstar_l, hstar_r, g, tol):
    """:func:`hll_interface` computing the per-side quantities itself.

    Returns (w1_h, w1_hu, w2_h, w2_hu, s1, s2, amdq_h, amdq_hu, apdq_h, apdq_hu).
    """
    u_l = cell_velocity(h_l, hu_l, tol)
    u_r = cell_velocity(h_r, hu_r, tol)
    root_l, c_l = roots(hstar_l, g)
    root_r, c_r = roots(hstar_r, g)
    return hll_interface(
        h_l, hu_l, u_l, hstar_l, root_l, c_l, h_r, hu_r, u_r, hstar_r, root_r, c_r, g, tol
    )


@njit(cache=True, error_model="numpy")
def hlle_interface(h_l, hu_l, h_r, hu_r, g, tol):
    """The ``hlle`` solver at one interface: :func:`hll_point` on the cell depths, with
    Godunov's fluctuations at transonic rarefactions (see ShallowWaterHLLE Notes)."""
    out = hll_point(h_l, hu_l, h_r, hu_r, h_l, h_r, g, tol)
    u_l = cell_velocity(h_l, hu_l, tol)
    u_r = cell_velocity(h_r, hu_r, tol)
    c_l = math.sqrt(g * max(h_l, 0.0))
    c_r = math.sqrt(g * max(h_r, 0.0))
    return sonic_fluctuations(out, h_l, hu_l, u_l, c_l, h_r, u_r, c_r, h_l <= tol, h_r <= tol, g)


@njit(cache=True, error_model="numpy")
def _hlle_kernel(q_l, q_r, aux_l, aux_r, params, waves, speeds, amdq, apdq):
    g, tol = gravity_and_tolerance(params)
    for i in range(q_l.shape[1]):
        h_l = q_l[DEPTH, i]
        h_r = q_r[DEPTH, i]
        out = hlle_interface(h_l, q_l[MOMENTUM, i], h_r, q_r[MOMENTUM, i], g, tol)
        store_two_waves(out, i, waves, speeds, amdq, apdq)


@register_riemann("hlle")
@dataclass(frozen=True)
class ShallowWaterHLLE(ShallowWater):
    """HLL solver with Einfeldt speeds (HLLE); positivity preserving, handles dry states.

    Parameters ``g`` and ``dry_tolerance`` as in
    :class:`~clawlike.riemann.shallow_water.common.ShallowWater`.

    Notes
    -----
    With the Roe averages û, ĉ of :class:`ShallowWaterRoe` and c = √(g h)::

        s_1 = min(u_l - c_l, û - ĉ),      s_2 = max(u_r + c_r, û + ĉ)
        s_1 = min(s_1, u_r - 2 c_r)  if h_l <= dry_tolerance   (dry-front speed)
        s_2 = max(s_2, u_l + 2 c_l)  if h_r <= dry_tolerance
        W_1 = (s_2 Δq - Δf)/(s_2 - s_1) = q_m - q_l,  W_2 = (Δf - s_1 Δq)/(s_2 - s_1) = q_r - q_m
        A^-ΔQ = Σ_p min(s_p, 0) W_p,    A^+ΔQ = Σ_p max(s_p, 0) W_p

    so s_1 W_1 + s_2 W_2 = Δf = f(q_r) - f(q_l) (conservative). The middle
    depth obeys h_m (s_2 - s_1) = h_r (s_2 - u_r) + h_l (u_l - s_1) >= 0
    because s_1 <= u_l and s_2 >= u_r, and with q_l, q_m, q_r all of
    non-negative depth the first-order Godunov-type update is positivity
    preserving under CFL <= 1/2 (Harten, Lax & van Leer 1983; Einfeldt et al.
    1991). In our own first-order runs (dam break onto a dry bed, a drying
    double rarefaction, 200 random wet/dry states) no negative depth
    appeared at CFL 0.5, 0.9 or 1.0.

    Transonic rarefactions (:func:`~clawlike.riemann.shallow_water.common.sonic_state`):
    where the 1-wave is a rarefaction with u - c < 0 at q_l and > 0 at the
    middle state (or the 2-wave mirrors it), the exact solution at x/t = 0 is
    the sonic state q_s (for the 1-wave h_s = (u_l + 2 c_l)²/(9 g), u_s = √(g h_s))
    and the interface flux is Godunov's, f(q_s)::

        A^-ΔQ = f(q_s) - f(q_l),    A^+ΔQ = f(q_r) - f(q_s)

    with the waves and speeds above unchanged (they carry the second-order
    corrections, as with the Harten-Hyman fix of the Roe solver). HLL's
    single middle state smears the sonic point: Ritter's dam break had
    h(0) 2.2 % high at 800 cells at first order (order ~0.8), 0.26 % with
    f(q_s) (measured on branch wetdry). The states implied by this flux,
    q_l + (f(q_s) - f(q_l))/s_1 on [s_1 t, 0] and q_r - (f(q_r) - f(q_s))/s_2 on
    [0, s_2 t], have depths >= 0 because s_1 <= u_l - c_l, s_2 >= u_r + c_r
    and h_s u_s >= h_l u_l (on the 1-rarefaction curve the mass flux is
    largest at the sonic point; for the 2-wave, smallest), so the positivity
    argument above still holds.
    The cost: where a double rarefaction nearly empties the centre (u = ∓1.9,
    c = 1, h* = 0.0025) the early transonic interfaces beside the centre lose
    more mass with f(q_s) than with HLL's flux; at 1600 cells, order 2, the
    centre's depth is 0.16 h* (0.59 h* before) and the relative L1 error of h
    1.22e-3 (1.07e-3 before). Neither converges at the centre on these grids.
    ``hydrostatic-hll`` (the flagship's solver) takes them on a flat bed only
    (b_l = b_r; see its Notes): with them at every interface (branch wetdry)
    the hydraulic jump's Bernoulli branches moved by 0.019 m and a coarse
    granular variant (sedimentation momentum off, Δx = 4 mm) by 11 % in
    run-out, both from firings at bed steps (branch sonic).

    Dry states: a dry cell's momentum is replaced by 0 (its velocity is 0)
    and the change is added to the fluctuation on that side, exactly as the
    ``hydrostatic-hll`` solver does with a flat bed (the same code,
    :func:`hll_interface`).
    Both sides dry give ĉ = √(g dry_tolerance), so s_2 - s_1 > 0 always.

    References
    ----------
    A. Harten, P. D. Lax & B. van Leer, SIAM Rev. 25, 35 (1983).
    B. Einfeldt, SIAM J. Numer. Anal. 25, 294 (1988);
    B. Einfeldt, C.-D. Munz, P. L. Roe & B. Sjögreen, J. Comput. Phys. 92, 273 (1991).
    E. F. Toro, *Shock-Capturing Methods for Free-Surface Shallow Flows* (2001), §10.5
    (dry-front speeds u ∓ 2c) and §5.3 (the sonic state of a rarefaction).
    R. J. LeVeque, *Finite Volume Methods for Hyperbolic Problems* (2002), §12.2
    and §15.3 (the flux at the sonic point of a transonic rarefaction).

    Examples
    --------
    >>> import numpy as np
    >>> rp = ShallowWaterHLLE(g=9.81)
    >>> q_l = np.array([[1.0], [0.0]]); q_r = np.zeros((2, 1))   # dam break onto a dry bed
    >>> waves, speeds, amdq, apdq = rp.solve(q_l, q_r, np.zeros((0, 1)), np.zeros((0, 1)))
    >>> bool(speeds[1, 0] == 2.0 * np.sqrt(9.81))  # the Ritter front speed u_l + 2 c_l
    True
    """

    positivity_preserving: ClassVar[bool] = True
    well_balanced: ClassVar[bool] = False
    handles_dry_states: ClassVar[bool] = True
    interface_kernel = staticmethod(_hlle_kernel)
