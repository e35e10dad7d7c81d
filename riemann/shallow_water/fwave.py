"""f-wave Roe solver for the shallow-water equations with a bed (Bale et al. 2002).

The point solver :func:`fwave_interface` is the one implementation; the
kernel and :meth:`ShallowWaterFWave.solve` call it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.jit import njit
from clawlike.registry import register_riemann
from clawlike.riemann.compiled import store_two_waves
from clawlike.riemann.shallow_water.common import (
    BED,
    DEPTH,
    MOMENTUM,
    ShallowWater,
    bounded_depth_jump,
    cell_velocity,
    einfeldt_speeds,
    fwave_split,
    gravity_and_tolerance,
    roe_average,
    split_fwaves,
    wall_ahead,
)

__all__ = ["ShallowWaterFWave", "fwave_interface"]


@njit(cache=True, error_model="numpy")
def transonic_split(z_h, z_hu, w_h, w_hu, lam_l, lam_r, left):
    """Left part of f-wave Z (jump wave W): λ_l (λ_r W - Z)/(λ_r - λ_l) where λ_l < 0 < λ_r.

    Returns ``(left_h, left_hu)``; the right part is Z minus it,
    λ_r (Z - λ_l W)/(λ_r - λ_l), so the two sum to Z exactly (the HLL split of
    the one wave with speeds λ_l, λ_r; Harten-Hyman when Z = s W, flat bed).
    Not transonic: ``left`` (φ(s)) times Z.
    """
    if lam_l < 0.0 < lam_r:
        weight = lam_l / (lam_r - lam_l)
        return weight * (lam_r * w_h - z_h), weight * (lam_r * w_hu - z_hu)
    return left * z_h, left * z_hu


@njit(cache=True, error_model="numpy")
def fwave_interface(h_l, hu_l, b_l, h_r, hu_r, b_r, g, tol):
    """f-waves, speeds and fluctuations at one interface (see ShallowWaterFWave Notes).

    Returns (Z1_h, Z1_hu, Z2_h, Z2_hu, s1, s2, amdq_h, amdq_hu, apdq_h, apdq_hu).
    """
    h_l = max(h_l, 0.0)  # a negative depth (from a non-positive step) counts as dry
    h_r = max(h_r, 0.0)
    if h_l <= tol and h_r <= tol:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    mass_l, mass_r = hu_l, hu_r  # the cells' own mass fluxes
    wall_r = h_r <= tol and wall_ahead(h_l, hu_l, b_l, b_r, g, tol, -1.0)
    wall_l = h_l <= tol and wall_ahead(h_r, hu_r, b_r, b_l, g, tol, 1.0)
    if wall_r:  # the mirror state of the wet side
        h_r, hu_r, b_r = h_l, -hu_l, b_l
    elif wall_l:
        h_l, hu_l, b_l = h_r, -hu_r, b_r
    u_l = cell_velocity(h_l, hu_l, tol)
    u_r = cell_velocity(h_r, hu_r, tol)
    h_bar = 0.5 * (h_l + h_r)
    d_eta = (h_r - h_l) + (b_r - b_l)
    delta_h = hu_r - hu_l
    delta_hu = (hu_r * u_r - hu_l * u_l) + g * h_bar * d_eta
    u_hat, c_hat = roe_average(h_l, u_l, h_r, u_r, g, tol)
    s1 = u_hat - c_hat
    s2 = u_hat + c_hat
    half_inv_c = 0.5 / c_hat  # s2 - s1 = 2 ĉ
    alpha_1 = (s2 * d_eta - delta_h) * half_inv_c  # jump waves W_p = α_p (1, s_p)
    alpha_2 = (delta_h - s1 * d_eta) * half_inv_c
    h_m = h_l + alpha_1  # middle depth over the left bed (1-wave) ...
    h_m_r = h_r - alpha_2  # ... and over the right bed (2-wave); same surface and hu
    if h_l <= tol or h_r <= tol or h_m <= tol or h_m_r <= tol:
        return _einfeldt_fwaves(h_l, hu_l, u_l, h_r, hu_r, u_r, b_r - b_l, delta_h, delta_hu,
                                g, tol, wall_l, wall_r, mass_l, mass_r)
    beta_1 = (s2 * delta_h - delta_hu) * half_inv_c
    beta_2 = (delta_hu - s1 * delta_h) * half_inv_c
    z1_hu = beta_1 * s1
    z2_hu = beta_2 * s2
    hu_m = hu_l + alpha_1 * s1  # = hu_r - alpha_2 s2
    c_l = math.sqrt(g * h_l)
    c_r = math.sqrt(g * h_r)
    l1_h, l1_hu = transonic_split(beta_1, z1_hu, alpha_1, alpha_1 * s1, u_l - c_l,
                                  hu_m / h_m - math.sqrt(g * h_m), fwave_split(s1))
    l2_h, l2_hu = transonic_split(beta_2, z2_hu, alpha_2, alpha_2 * s2,
                                  hu_m / h_m_r + math.sqrt(g * h_m_r), u_r + c_r,
                                  fwave_split(s2))
    if wall_l:  # nothing moves into the dry cell
        beta_1, z1_hu, l1_h, l1_hu, s1 = 0.0, 0.0, 0.0, 0.0, 0.0
    if wall_r:
        beta_2, z2_hu, l2_h, l2_hu, s2 = 0.0, 0.0, 0.0, 0.0, 0.0
    amdq_h = l1_h + l2_h
    apdq_h = (beta_1 - l1_h) + (beta_2 - l2_h)
    if wall_l or wall_r:  # no mass through a wall: each side keeps its own mass flux
        amdq_h, apdq_h = -mass_l, mass_r
    elif (s1 < 0.0 and h_l + amdq_h / s1 < 0.0) or (s2 > 0.0 and h_r - apdq_h / s2 < 0.0):
        # the Roe f-waves would take more mass out of a side than it holds
        return _einfeldt_fwaves(h_l, hu_l, u_l, h_r, hu_r, u_r, b_r - b_l, delta_h, delta_hu,
                                g, tol, wall_l, wall_r, mass_l, mass_r)
    return (beta_1, z1_hu, beta_2, z2_hu, s1, s2, amdq_h, l1_hu + l2_hu,
            apdq_h, (z1_hu - l1_hu) + (z2_hu - l2_hu))


@njit(cache=True, error_model="numpy")
def _einfeldt_fwaves(h_l, hu_l, u_l, h_r, hu_r, u_r, d_b, delta_h, delta_hu, g, tol,
                     wall_l, wall_r, mass_l, mass_r):
    """HLLE in f-wave form with a bounded bed jump (see ShallowWaterFWave Notes)."""
    s1, s2 = einfeldt_speeds(h_l, u_l, h_r, u_r, g, tol)
    inv_width = 1.0 / (s2 - s1)
    h_hll = max((hu_l - hu_r + s2 * h_r - s1 * h_l) * inv_width, 0.0)
    dd_h = bounded_depth_jump(-d_b, h_hll, s1, s2, h_l, h_r)
    w1_h = (s2 * ((h_r - h_l) - dd_h) - delta_h) * inv_width
    w1_hu = (s2 * (hu_r - hu_l) - delta_hu) * inv_width
    z1_h, z1_hu = s1 * w1_h, s1 * w1_hu
    z2_h, z2_hu = delta_h - z1_h, delta_hu - z1_hu  # Z_1 + Z_2 = δ
    return split_fwaves(z1_h, z1_hu, z2_h, z2_hu, s1, s2, wall_l, wall_r, mass_l, mass_r)


# The same loop as augmented.py _augmented_kernel on purpose: one loop taking the interface
# function as an argument would not be cached on disk (Numba cannot cache a kernel
# that receives a jitted function as argument), so each solver keeps its own
# cached loop and its compile time stays paid once.
@njit(cache=True, error_model="numpy")
def _fwave_kernel(q_l, q_r, aux_l, aux_r, params, waves, speeds, amdq, apdq):
    g, tol = gravity_and_tolerance(params)
    for i in range(q_l.shape[1]):
        out = fwave_interface(q_l[DEPTH, i], q_l[MOMENTUM, i], aux_l[BED, i],
                              q_r[DEPTH, i], q_r[MOMENTUM, i], aux_r[BED, i], g, tol)
        store_two_waves(out, i, waves, speeds, amdq, apdq)


@register_riemann("fwave")
@dataclass(frozen=True)
class ShallowWaterFWave(ShallowWater):
    """f-wave Roe solver with bathymetry, entropy fix and dry fronts; well balanced.

    Parameters ``g`` and ``dry_tolerance`` as in
    :class:`~clawlike.riemann.shallow_water.common.ShallowWater`.

    Notes
    -----
    aux = (b,): bed elevation [m]. With the Roe speeds s_1 = û - ĉ,
    s_2 = û + ĉ of :class:`ShallowWaterRoe` and h̄ = (h_l + h_r)/2, the jump in
    flux minus the integrated source ψ = (0, -g h̄ Δb) is split on the Roe
    eigenvectors r_p = (1, s_p) (LeVeque 2002 §15.5, Bale et al. 2002)::

        δ = f(q_r) - f(q_l) - ψ
          = (Δ(hu),  Δ(hu u) + g h̄ Δη),    η = h + b      [½ g Δ(h²) = g h̄ Δh]
        β_1 = (s_2 δ_1 - δ_2)/(s_2 - s_1),   β_2 = (δ_2 - s_1 δ_1)/(s_2 - s_1)
        Z_p = β_p r_p,     Σ_p Z_p = δ                               (the sum rule)
        A^-ΔQ = Σ_p φ(s_p) Z_p,   A^+ΔQ = Σ_p (1 - φ(s_p)) Z_p,
        φ(s) = 1 if s < 0,  1/2 if s = 0,  0 if s > 0.

    A lake at rest (u = 0, η constant) has δ = 0, hence Z_p = 0.

    Entropy fix. A stationary discontinuity with f(q_l) = f(q_r) (for
    example a subcritical state next to a supercritical one, which a dam
    break produces at the dam) has δ = 0 and would never open into a
    rarefaction. So the jump itself is decomposed too, with the surface in
    place of the depth, ΔQ = (Δη, Δ(hu)) = Σ_p α_p r_p, giving the middle
    state q_m = q_l + α_1 r_1 = q_r - α_2 r_2 (surface η_m and hu_m; depth
    h_l + α_1 over the left bed for the 1-wave, h_r - α_2 over the right bed
    for the 2-wave); where a wave is transonic (λ_l < 0 < λ_r with
    λ = u - c at q_l and q_m for the 1-wave, u + c at q_m and q_r for the
    2-wave) it is split as one HLL wave with speeds λ_l, λ_r, jump
    W_p = α_p r_p and flux jump Z_p: left part λ_l (λ_r W_p - Z_p)/(λ_r - λ_l),
    right part λ_r (Z_p - λ_l W_p)/(λ_r - λ_l), which sum to Z_p (the sum rule
    holds) and are each other's mirror image (LeVeque 2002 §15.3.6; on a flat
    bed Z_p = s_p α_p r_p and this is exactly Harten-Hyman).

    Dry fronts, near vacuum and shorelines (a side at or below
    dry_tolerance, a middle depth h_l + α_1 or h_r - α_2 <= dry_tolerance, or
    Roe f-waves that would take more mass out of a side than it holds:
    h_l + A^-ΔQ_h / s_1 < 0 with s_1 < 0, or h_r - A^+ΔQ_h / s_2 < 0 with
    s_2 > 0): the f-waves are those of HLLE with
    the Einfeldt speeds s_1 = min(u_l - c_l, û - ĉ), s_2 = max(u_r + c_r, û + ĉ)
    and the dry-front speeds u_r - 2 c_r (left dry), u_l + 2 c_l (right dry)
    (Einfeldt 1988; Clawpack's ``shallow_fwave_1d`` uses the same bounds),
    with the hydrostatic depth jump δh = -Δb across the bed step bounded as
    in George (2008, §4.3) (:func:`~clawlike.riemann.shallow_water.common.bounded_depth_jump`)::

        ΔQ' = (Δh - δh, Δ(hu)),   W_1 = (s_2 ΔQ' - δ)/(s_2 - s_1),
        Z_1 = s_1 W_1,  Z_2 = δ - Z_1

    which satisfies the sum rule, keeps a lake at rest (δh = -Δb, so
    ΔQ' = δ = 0) and is HLLE on a flat bed. The bound keeps both middle
    depths, h_l + W_1[h] and h_r - W_2[h], >= 0, so a side loses at most
    s Δt/Δx of its depth through the interface, as in HLLE: on Thacker's
    bowl the unbounded Roe f-waves drained the last wet cell of a receding
    shoreline below zero (h = -7e-4 m after 2 steps at 100 cells, every
    resolution failed); with this fallback no depth is negative, and mass is
    kept to 3e-16 (branch wetdry). A negative depth counts as dry (0) in the
    Riemann problem; both sides dry give zero waves.

    Wall at a dry step (George 2008, §5.2): a dry cell is a wall when its bed
    stands above the wet neighbour's predicted middle surface
    h* + b_wet with h* = h - hu/s, s the Einfeldt speed of the wall
    problem (:func:`wall_ahead`). The dry side is then replaced by the mirror
    state (h, -hu, b) of the wet side, the f-wave moving into the dry cell is
    set to zero (speed 0), and the mass fluctuations are those of a zero mass
    flux through the interface, A^-ΔQ_h = -hu_l, A^+ΔQ_h = hu_r, which sum to
    the mass flux difference exactly (with the dry cell's momentum zeroed
    after each step, hu_r = 0): mass is conserved. A lake at rest against a
    dry step stays exactly at rest. Not positivity preserving in general.

    References
    ----------
    D. S. Bale, R. J. LeVeque, S. Mitran & J. A. Rossmanith, SIAM J. Sci.
    Comput. 24, 955 (2002).
    R. J. LeVeque, *Finite Volume Methods for Hyperbolic Problems* (2002), §15.5 and §17.
    D. L. George, J. Comput. Phys. 227, 3089 (2008) (wall at a dry step).
    B. Einfeldt, SIAM J. Numer. Anal. 25, 294 (1988).
    A. Harten & J. M. Hyman, J. Comput. Phys. 50, 235 (1983).

    Examples
    --------
    >>> import numpy as np
    >>> rp = ShallowWaterFWave(g=9.81)
    >>> b = np.array([[0.0, 0.25]]); q = np.array([[1.0, 0.75], [0.0, 0.0]])  # lake at rest
    >>> waves, speeds, amdq, apdq = rp.solve(q[:, :1], q[:, 1:], b[:, :1], b[:, 1:])
    >>> bool(np.all(waves == 0.0)), bool(np.all(amdq == 0.0))
    (True, True)
    """

    num_aux: ClassVar[int] = 1
    aux_components: ClassVar[tuple[str, ...]] = ("b",)
    fwave: ClassVar[bool] = True
    conservative: ClassVar[bool] = False

    def fwave_sum(self, q_l, q_r, aux_l, aux_r) -> np.ndarray:
        """What Σ_p Z_p equals: f(q_r) - f(q_l) + (0, g h̄ (b_r - b_l)), shape (2, n).

        This is the sum rule the contract tests check. It holds at every
        interface with a wet side except at a wall (a dry cell whose bed is
        above the wet neighbour's surface; see the class Notes), where only
        its mass component holds.
        """
        q_l = np.asarray(q_l, dtype=float)
        q_r = np.asarray(q_r, dtype=float)
        target = self.flux(q_r, aux_r) - self.flux(q_l, aux_l)
        h_bar = 0.5 * (q_l[DEPTH] + q_r[DEPTH])
        target[MOMENTUM] += self.g * h_bar * (aux_r[BED] - aux_l[BED])
        return target

    positivity_preserving: ClassVar[bool] = False
    well_balanced: ClassVar[bool] = True
    handles_dry_states: ClassVar[bool] = True
    second_order_bed_term: ClassVar[bool] = True
    interface_kernel = staticmethod(_fwave_kernel)
