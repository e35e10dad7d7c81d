"""Roe solver for the shallow-water equations with a Harten-Hyman entropy fix.

The point solver :func:`roe_interface` is the one implementation: the
interface kernel, the window kernel and :meth:`ShallowWaterRoe.solve` all
call it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.errors import ClawlikeInputError
from clawlike.jit import njit
from clawlike.registry import register_riemann
from clawlike.riemann.compiled import max_speed, store_two_waves
from clawlike.riemann.shallow_water.common import (
    DEPTH,
    MOMENTUM,
    PARAM_EXTRA,
    WAVE_1,
    WAVE_2,
    ShallowWater,
    cell_velocity,
    gravity_and_tolerance,
    roe_speeds,
)
from clawlike.riemann.shallow_water.hlle import hll_point

__all__ = ["ShallowWaterRoe", "roe_interface", "roe_cell", "roe_averages"]

#: Index of the entropy-fix switch (1.0 on, 0.0 off) in the kernels' params array.
PARAM_ENTROPY_FIX = PARAM_EXTRA


@njit(cache=True, error_model="numpy")
def roe_cell(h, hu, tol):
    """Per-cell quantities of the Roe kernels: u and √max(h, 0)."""
    return cell_velocity(h, hu, tol), math.sqrt(max(h, 0.0))


@njit(cache=True, error_model="numpy")
def roe_averages(h_l, u_l, root_l, h_r, u_r, root_r, g, tol):
    """(û, ĉ, ½/ĉ) of one interface: the divisions and square roots of :func:`roe_interface`."""
    u_hat, c_hat = roe_speeds(h_l, u_l, root_l, h_r, u_r, root_r, g, tol)
    return u_hat, c_hat, 0.5 / c_hat


# inline="always" (Numba-IR inlining): left to LLVM, this call was not inlined and
# the Roe kernels ran ~1.5-2x slower; _hll_interface is inlined by LLVM as it is.
@njit(cache=True, error_model="numpy", inline="always")
def roe_interface(h_l, hu_l, u_l, h_r, hu_r, u_r, u_hat, c_hat, half_inv_c, g, tol,
                  entropy_fix):
    """Roe waves, speeds and fluctuations at one interface (see ShallowWaterRoe Notes).

    The per-cell quantities u = hu/h (0 where h <= tol) of each side (from
    :func:`roe_cell`) and the interface's û, ĉ and ½/ĉ (from :func:`roe_averages`,
    on the cells' u and √max(h, 0)) are arguments, so that :func:`_roe_kernel`
    computes them per interface and :func:`_roe_window_kernel` in vectorised passes,
    with the same arithmetic. The sound speeds c = √(g max(h, 0)) are needed only by
    the entropy fix, and only where a wave can be transonic, so they are found there.

    Returns (w1_h, w1_hu, w2_h, w2_hu, s1, s2, amdq_h, amdq_hu, apdq_h, apdq_hu).
    """
    s1 = u_hat - c_hat
    s2 = u_hat + c_hat
    dh = h_r - h_l
    dhu = hu_r - hu_l
    alpha_1 = (s2 * dh - dhu) * half_inv_c
    alpha_2 = (dhu - s1 * dh) * half_inv_c
    h_m = h_l + alpha_1
    if h_l <= tol or h_r <= tol or h_m <= 0.0:
        # A dry side, or a Roe middle state without positive depth (near vacuum, where
        # the linearisation fails; Einfeldt et al. 1991): the positive HLLE solve.
        return hll_point(h_l, hu_l, h_r, hu_r, h_l, h_r, g, tol)
    w1_hu = alpha_1 * s1
    w2_hu = alpha_2 * s2
    left_1 = min(s1, 0.0)
    right_1 = max(s1, 0.0)
    left_2 = min(s2, 0.0)
    right_2 = max(s2, 0.0)
    if entropy_fix:
        hu_m = hu_l + w1_hu
        # |u_m| > c_m  <=>  hu_m² > g h_m³ (h_m > tol): only then can a wave be
        # transonic, so u_m and c_m (a division and a square root) are found only
        # then. Where the test and the full comparison could round differently,
        # u_m ≈ ±c_m and the fix changes the fluctuations continuously from zero.
        if h_m > tol and hu_m * hu_m > g * h_m * h_m * h_m:
            u_m = hu_m / h_m
            c_m = math.sqrt(g * h_m)
            c_l = math.sqrt(g * max(h_l, 0.0))
            c_r = math.sqrt(g * max(h_r, 0.0))
            lam_l = u_l - c_l
            lam_r = u_m - c_m
            if lam_l < 0.0 and lam_r > 0.0:
                beta = (lam_r - s1) / (lam_r - lam_l)
                left_1 = beta * lam_l
                right_1 = (1.0 - beta) * lam_r
            lam_l = u_m + c_m
            lam_r = u_r + c_r
            if lam_l < 0.0 and lam_r > 0.0:
                beta = (lam_r - s2) / (lam_r - lam_l)
                left_2 = beta * lam_l
                right_2 = (1.0 - beta) * lam_r
    return (
        alpha_1,
        w1_hu,
        alpha_2,
        w2_hu,
        s1,
        s2,
        left_1 * alpha_1 + left_2 * alpha_2,
        left_1 * w1_hu + left_2 * w2_hu,
        right_1 * alpha_1 + right_2 * alpha_2,
        right_1 * w1_hu + right_2 * w2_hu,
    )


@njit(cache=True, error_model="numpy")
def _roe_kernel(q_l, q_r, aux_l, aux_r, params, waves, speeds, amdq, apdq):
    g, tol = gravity_and_tolerance(params)
    entropy_fix = params[PARAM_ENTROPY_FIX] != 0.0
    for i in range(q_l.shape[1]):
        h_l = q_l[DEPTH, i]
        hu_l = q_l[MOMENTUM, i]
        h_r = q_r[DEPTH, i]
        hu_r = q_r[MOMENTUM, i]
        u_l, root_l = roe_cell(h_l, hu_l, tol)
        u_r, root_r = roe_cell(h_r, hu_r, tol)
        u_hat, c_hat, half_inv_c = roe_averages(h_l, u_l, root_l, h_r, u_r, root_r, g, tol)
        out = roe_interface(h_l, hu_l, u_l, h_r, hu_r, u_r, u_hat, c_hat, half_inv_c, g, tol,
                            entropy_fix)
        store_two_waves(out, i, waves, speeds, amdq, apdq)


@njit(cache=True, error_model="numpy")
def _roe_rows(q, g, tol):
    """The window's per-cell and per-interface quantities in contiguous rows.

    Rows of the returned (7, m) array: h, hu, u, √max(h, 0) of cell i
    (:func:`roe_cell`), then û, ĉ, ½/ĉ of interface i+1/2 (:func:`roe_averages`,
    entry m-1 unused). Copying h and hu out of the interleaved state first lets
    the two loops with the divisions and square roots run on vector registers.
    """
    m = q.shape[1]
    rows = np.empty((7, m))
    h, hu, u, root = rows[0], rows[1], rows[2], rows[3]
    u_hat, c_hat, half_inv_c = rows[4], rows[5], rows[6]
    for i in range(m):
        h[i] = q[DEPTH, i]
        hu[i] = q[MOMENTUM, i]
    for i in range(m):
        u[i], root[i] = roe_cell(h[i], hu[i], tol)
    for i in range(m - 1):
        u_hat[i], c_hat[i], half_inv_c[i] = roe_averages(h[i], u[i], root[i], h[i + 1],
                                                         u[i + 1], root[i + 1], g, tol)
    return rows


@njit(cache=True, error_model="numpy")
def _roe_window_kernel(q, aux, params, waves, speeds, amdq, apdq):
    """:func:`_roe_kernel` on interfaces i+1/2 of a window ``q`` (cells i, i+1); returns max|s|.

    Both kernels call :func:`roe_interface` with the per-cell quantities
    (u, √h) of :func:`roe_cell` and the averages of :func:`roe_averages`, so the
    results are the same; here these are computed once per cell and per interface in
    vectorised passes (:func:`_roe_rows`). max|s| is NaN if a speed is NaN.

    Quiet water: where both sides of an interface hold the same state as the
    previous such interface (a uniform region), the waves and fluctuations are
    zero and the speeds are those already computed for that state, so they are
    reused. (Zero waves may come out as +0.0 where the full formula gives −0.0.)
    """
    g, tol = gravity_and_tolerance(params)
    entropy_fix = params[PARAM_ENTROPY_FIX] != 0.0
    rows = _roe_rows(q, g, tol)
    h, hu, u = rows[0], rows[1], rows[2]
    u_hat, c_hat, half_inv_c = rows[4], rows[5], rows[6]
    smax = 0.0
    nan_seen = False
    quiet_h = np.nan  # the state of the last uniform interface (NaN: none yet)
    quiet_hu = np.nan
    quiet_s1 = 0.0
    quiet_s2 = 0.0
    for i in range(q.shape[1] - 1):
        h_l, hu_l, h_r, hu_r = h[i], hu[i], h[i + 1], hu[i + 1]
        if h_r == h_l and hu_r == hu_l and h_l == quiet_h and hu_l == quiet_hu:
            for k in range(2):
                for p in range(2):
                    waves[k, p, i] = 0.0
                amdq[k, i] = 0.0
                apdq[k, i] = 0.0
            speeds[WAVE_1, i] = quiet_s1
            speeds[WAVE_2, i] = quiet_s2
            continue
        out = roe_interface(h_l, hu_l, u[i], h_r, hu_r, u[i + 1], u_hat[i], c_hat[i],
                            half_inv_c[i], g, tol, entropy_fix)
        store_two_waves(out, i, waves, speeds, amdq, apdq)
        smax, nan_seen = max_speed(smax, nan_seen, out[4], out[5])
        if h_r == h_l and hu_r == hu_l:
            quiet_h, quiet_hu, quiet_s1, quiet_s2 = h_l, hu_l, out[4], out[5]
    return np.nan if nan_seen else smax


@register_riemann("roe")
@dataclass(frozen=True)
class ShallowWaterRoe(ShallowWater):
    """Roe solver for the shallow-water equations with a Harten-Hyman entropy fix.

    Parameters
    ----------
    g, dry_tolerance : float
        Effective gravity [m/s²] and dry depth [m], both > 0
        (:class:`~clawlike.riemann.shallow_water.common.ShallowWater`).
    entropy_fix : bool
        Apply the Harten-Hyman fix to transonic rarefactions.

    Notes
    -----
    Roe averages (LeVeque 2002, eq. 15.32-15.35), with Δ = (·)_r - (·)_l::

        h̄ = (h_l + h_r)/2,   û = (√h_l u_l + √h_r u_r)/(√h_l + √h_r),   ĉ = √(g h̄)
        s_1 = û - ĉ,  s_2 = û + ĉ,   r_p = (1, s_p)
        α_1 = (s_2 Δh - Δ(hu)) / (2ĉ),   α_2 = (Δ(hu) - s_1 Δh) / (2ĉ),   W_p = α_p r_p
        A^-ΔQ = Σ_p min(s_p, 0) W_p,    A^+ΔQ = Σ_p max(s_p, 0) W_p

    Entropy fix (Harten & Hyman 1983; LeVeque 2002 §15.3.6): with the middle
    state q_m = q_l + W_1, if λ_l = u_l - c_l < 0 < λ_r = u_m - c_m the
    1-wave is a transonic rarefaction and its contributions min(s_1,0) and
    max(s_1,0) are replaced by β λ_l and (1-β) λ_r with
    β = (λ_r - s_1)/(λ_r - λ_l); likewise for the 2-wave with
    λ_l = u_m + c_m, λ_r = u_r + c_r. Since β λ_l + (1-β) λ_r = s_p the
    scheme stays conservative. The reported speeds remain s_1, s_2.

    Dry states and near vacuum: where a side is dry (h <= dry_tolerance) or
    the Roe middle depth h_m = h_l + α_1 is not positive (the linearisation
    fails near vacuum: Einfeldt et al. 1991), the interface is solved by HLLE
    (:func:`~clawlike.riemann.shallow_water.hlle.hll_point`, with the dry-front
    speeds u ∓ 2c), which keeps the depth non-negative there. Elsewhere the
    Roe solver is used unchanged; it is still not positivity preserving in
    general (prefer ``hlle``, ``hydrostatic-hll`` or ``augmented`` for
    wetting and drying over a bed).

    References
    ----------
    P. L. Roe, J. Comput. Phys. 43, 357 (1981).
    A. Harten & J. M. Hyman, J. Comput. Phys. 50, 235 (1983).
    B. Einfeldt, C.-D. Munz, P. L. Roe & B. Sjögreen, J. Comput. Phys. 92, 273 (1991).
    R. J. LeVeque, *Finite Volume Methods for Hyperbolic Problems* (2002), §15.3.

    Examples
    --------
    >>> import numpy as np
    >>> rp = ShallowWaterRoe(g=1.0)
    >>> q_l = np.array([[3.0], [0.0]]); q_r = np.array([[1.0], [0.0]])
    >>> waves, speeds, amdq, apdq = rp.solve(q_l, q_r, np.zeros((0, 1)), np.zeros((0, 1)))
    >>> np.allclose(amdq + apdq, rp.flux(q_r, None) - rp.flux(q_l, None))
    True
    """

    entropy_fix: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.entropy_fix, bool | np.bool_):
            raise ClawlikeInputError(f"entropy_fix must be true or false, got {self.entropy_fix!r}")
        object.__setattr__(self, "entropy_fix", bool(self.entropy_fix))

    positivity_preserving: ClassVar[bool] = False
    well_balanced: ClassVar[bool] = False
    handles_dry_states: ClassVar[bool] = True
    interface_kernel = staticmethod(_roe_kernel)
    window_interface_kernel = staticmethod(_roe_window_kernel)

    def extra_params(self) -> tuple[float, ...]:
        """``(entropy_fix,)`` as 1.0 or 0.0."""
        return (float(self.entropy_fix),)
