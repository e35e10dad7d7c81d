"""What the shallow-water solvers share: indices, parameters, dry states, Roe averages.

The equations are ``h_t + (hu)_x = 0`` and
``(hu)_t + (hu² / h + ½ g h²)_x = -g h b_x`` with the *effective* gravity g
(g cosθ on a slope). Interface ``i-1/2`` has left state ``q_l = Q_{i-1}``
and right state ``q_r = Q_i`` (see :mod:`clawlike.riemann_base`).

Dry states (GeoClaw's dry tolerance, George 2008 §5): every solver takes
the velocity as ``u = hu / h`` where ``h > dry_tolerance`` and ``u = 0``
elsewhere (:func:`cell_velocity`), takes square roots of ``max(h, 0)`` and
floors the Roe sound speed at ``sqrt(g dry_tolerance)``, so ``h = 0`` on one
or both sides never gives NaN or inf. The framework zeroes the momentum of
cells at or below the dry tolerance after each hyperbolic step
(:func:`clawlike.riemann.shallow_water.after_step.zero_dry_momentum`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.errors import ClawlikeInputError
from clawlike.jit import njit
from clawlike.riemann.compiled import CompiledSolve, dispatcher
from clawlike.riemann_base import RiemannSolver

__all__ = [
    "DEPTH", "MOMENTUM", "BED", "WAVE_1", "WAVE_2",
    "PARAM_GRAVITY", "PARAM_DRY_TOLERANCE", "PARAM_EXTRA",
    "ShallowWater", "checked_number", "cell_velocity", "roots", "cell_quantities",
    "roe_speeds", "roe_average", "gravity_and_tolerance", "einfeldt_speeds", "einfeldt_bounds",
    "wall_ahead", "sonic_state", "flux_from", "sonic_fluctuations", "CRITICAL_TOLERANCE",
    "bounded_depth_jump",
    "fwave_split", "split_fwaves",
]

#: Component indices in q.
DEPTH = 0
MOMENTUM = 1
#: Index of the bed elevation b in aux.
BED = 0
#: Wave indices: the 1-wave (speed u - c family) and the 2-wave (u + c).
WAVE_1 = 0
WAVE_2 = 1
#: Indices in the kernels' params array (PARAM_EXTRA: the first solver-specific one).
PARAM_GRAVITY = 0
PARAM_DRY_TOLERANCE = 1
PARAM_EXTRA = 2


def checked_number(name: str, value, *, positive: bool) -> float:
    """``float(value)``, finite (and > 0 if ``positive``), else ClawlikeInputError."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ClawlikeInputError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number) or (positive and number <= 0.0):
        raise ClawlikeInputError(f"{name} must be finite and > 0, got {value!r}")
    return number


@njit(cache=True, error_model="numpy", inline="always")
def cell_velocity(h, hu, dry_tolerance):
    """u = hu / h where h > dry_tolerance, else 0."""
    return hu / h if h > dry_tolerance else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def roots(h, g):
    """√max(h, 0) and c = √(g max(h, 0)) of one depth."""
    return math.sqrt(max(h, 0.0)), math.sqrt(g * max(h, 0.0))


@njit(cache=True, error_model="numpy", inline="always")
def cell_quantities(h, hu, g, dry_tolerance):
    """Per-cell u, √max(h, 0) and √(g max(h, 0))."""
    root, c = roots(h, g)
    return cell_velocity(h, hu, dry_tolerance), root, c


@njit(cache=True, error_model="numpy", inline="always")
def roe_speeds(h_l, u_l, root_l, h_r, u_r, root_r, g, dry_tolerance):
    """Roe û = (√h_l u_l + √h_r u_r)/(√h_l + √h_r) and ĉ = √(g max(h̄, dry_tolerance)).

    ``root = √max(h, 0)`` of each side is an argument so that window kernels
    compute it once per cell. Both sides dry give û = 0.
    """
    denominator = root_l + root_r
    u_hat = (root_l * u_l + root_r * u_r) / denominator if denominator > 0.0 else 0.0
    c_hat = math.sqrt(g * max(0.5 * (h_l + h_r), dry_tolerance))
    return u_hat, c_hat


@njit(cache=True, error_model="numpy")
def roe_average(h_l, u_l, h_r, u_r, g, dry_tolerance):
    """:func:`roe_speeds` computing the roots itself."""
    root_l = math.sqrt(max(h_l, 0.0))
    root_r = math.sqrt(max(h_r, 0.0))
    return roe_speeds(h_l, u_l, root_l, h_r, u_r, root_r, g, dry_tolerance)


@njit(cache=True, error_model="numpy")
def wall_ahead(h_wet, hu_wet, b_wet, b_dry, g, tol, sign):
    """True when a dry neighbour's bed stands above the wet side's predicted middle surface.

    GeoClaw's test (George 2008, §5.2): with the Einfeldt speed of the wall
    problem s = sign · max(√(g h), sign · u + √(g h)) (sign = -1 for a dry
    cell on the right), the HLL middle depth h* = h - hu/s; the dry cell is a
    wall if h* + b_wet < b_dry. ``sign`` = -1: dry cell on the right, +1: on the left.
    """
    if h_wet <= tol:
        return False
    c = math.sqrt(g * h_wet)
    u = hu_wet / h_wet
    speed = sign * max(c, sign * u + c)
    return h_wet - hu_wet / speed + b_wet < b_dry


@njit(cache=True, error_model="numpy")
def einfeldt_speeds(h_l, u_l, h_r, u_r, g, tol):
    """Einfeldt speeds s_1 = min(u_l - c_l, û - ĉ), s_2 = max(u_r + c_r, û + ĉ).

    With the dry-front speeds: s_1 <= u_r - 2 c_r if h_l <= tol, s_2 >= u_l + 2 c_l
    if h_r <= tol (Einfeldt 1988; Toro 2001 §10.5). Depths must be >= 0.
    """
    c_l = math.sqrt(g * h_l)
    c_r = math.sqrt(g * h_r)
    u_hat, c_hat = roe_average(h_l, u_l, h_r, u_r, g, tol)
    return einfeldt_bounds(u_l, c_l, u_r, c_r, u_hat, c_hat, h_l <= tol, h_r <= tol)


@njit(cache=True, error_model="numpy", inline="always")
def einfeldt_bounds(u_l, c_l, u_r, c_r, u_hat, c_hat, dry_l, dry_r):
    """(s_1, s_2) of :func:`einfeldt_speeds` from the side and Roe speeds."""
    s1 = min(u_l - c_l, u_hat - c_hat)
    s2 = max(u_r + c_r, u_hat + c_hat)
    if dry_l:
        s1 = min(s1, u_r - 2.0 * c_r)
    if dry_r:
        s2 = max(s2, u_l + 2.0 * c_l)
    return s1, s2


@njit(cache=True, error_model="numpy")
def sonic_state(u_l, c_l, u_r, c_r, dry_l, dry_r, g):
    """The sonic state (found, h_s, hu_s) of a transonic rarefaction, or (False, 0, 0).

    The 1-wave is a transonic rarefaction when u - c < 0 on the left and > 0
    at its tail. Along it u + 2c = u_l + 2 c_l, so u - c = 0 at
    c_s = (u_l + 2 c_l)/3, h_s = c_s²/g, u_s = c_s (Toro 2001 §5.3; the
    Godunov flux at x/t = 0 is then f(q_s)). It is taken as transonic when
    c_m < c_s < c_l (u - c < 0 at q_l, > 0 at the middle state), with the
    middle sound speed c_m of the two-rarefaction solution
    c_m = max(0, (u_l - u_r)/4 + (c_l + c_r)/2) (exact when both waves are
    rarefactions; 0 with a dry side, whose state is the vacuum). Mirror image
    for the 2-wave: u - 2c = u_r - 2 c_r, c_s = (2 c_r - u_r)/3, u_s = -c_s,
    when c_m < c_s < c_r. The two cases exclude each other (the first needs
    u_m - c_m > 0, the second u_m + c_m < 0). ``dry_l``, ``dry_r``: the side is at or below
    the dry tolerance (its u and c are then 0).
    """
    if dry_l or dry_r:
        c_m = 0.0
    else:
        c_m = max(0.0, 0.25 * (u_l - u_r) + 0.5 * (c_l + c_r))
    c_s = (u_l + 2.0 * c_l) / 3.0
    if not dry_l and c_m < c_s < c_l:
        h_s = c_s * c_s / g
        return True, h_s, h_s * c_s
    c_s = (2.0 * c_r - u_r) / 3.0
    if not dry_r and c_m < c_s < c_r:
        h_s = c_s * c_s / g
        return True, h_s, -h_s * c_s
    return False, 0.0, 0.0


@njit(cache=True, error_model="numpy")
def flux_from(h_from, hu_from, u_from, h_to, hu_to, g):
    """f(q_to) - f(q_from) of the shallow-water flux, q_to wet: (Δ(hu), Δ(hu u) + g h̄ Δh).

    ``u_from`` is the (desingularised) velocity of q_from; ½ g Δ(h²) is
    written g h̄ Δh so that equal depths give exactly zero.
    """
    return (hu_to - hu_from,
            (hu_to * hu_to / h_to - hu_from * u_from)
            + 0.5 * g * (h_to - h_from) * (h_to + h_from))


@njit(cache=True, error_model="numpy")
def sonic_fluctuations(out, h_l, hu_l, u_l, c_l, h_r, u_r, c_r, dry_l, dry_r, g):
    """A point solver's 10-tuple ``out`` with Godunov's fluctuations at a transonic rarefaction.

    Where :func:`sonic_state` finds one (and the speeds s_1 = out[4] < 0 < s_2 = out[5]),
    A^-ΔQ = f(q_s) - f(q_l) and A^+ΔQ = (A^-ΔQ + A^+ΔQ of ``out``) - A^-ΔQ, so their sum
    is unchanged; the waves and speeds are kept. Elsewhere ``out`` itself. f(q_l) is
    (hu_l, hu_l u_l + ½ g h_l²) with the desingularised u_l (:func:`flux_from`).
    """
    if not (out[4] < 0.0 < out[5]):
        return out
    found, h_s, hu_s = sonic_state(u_l, c_l, u_r, c_r, dry_l, dry_r, g)
    if not found:
        return out
    left_h, left_hu = flux_from(h_l, hu_l, u_l, h_s, hu_s, g)
    return (out[0], out[1], out[2], out[3], out[4], out[5], left_h, left_hu,
            (out[6] + out[8]) - left_h, (out[7] + out[9]) - left_hu)


#: Speeds [m/s] below which the bounds of :func:`bounded_depth_jump` treat a speed as zero
#: (GeoClaw's ``criticaltol``).
CRITICAL_TOLERANCE = 1e-6


@njit(cache=True, error_model="numpy")
def bounded_depth_jump(dd_h, h_hll, s1, s2, h_l, h_r):
    """The steady depth jump δh across a bed step, bounded so that the middle depths are >= 0.

    George (2008, §4.3): with Einfeldt-type speeds s_1 < s_2 and the HLL
    middle depth h_hll = (hu_l - hu_r + s_2 h_r - s_1 h_l)/(s_2 - s_1) >= 0, a
    decomposition of (Δh - δh, Δ(hu)) on (1, s_1), (1, s_2) has the middle
    depths h_hll - s_2 δh/(s_2 - s_1) and h_hll - s_1 δh/(s_2 - s_1), both
    >= 0 when, for s_1 < 0 < s_2::

        h_hll (s_2 - s_1)/s_1  <=  δh  <=  h_hll (s_2 - s_1)/s_2

    (for s_1 > 0: between -h_l and h_hll (s_2 - s_1)/s_1; for s_2 < 0:
    between h_hll (s_2 - s_1)/s_2 and h_r).
    """
    crit = CRITICAL_TOLERANCE
    width = s2 - s1
    if s1 < -crit and s2 > crit:
        return max(min(dd_h, h_hll * width / s2), h_hll * width / s1)
    if s1 >= crit:
        return max(min(dd_h, h_hll * width / s1), -h_l)
    if s2 <= -crit:
        return max(min(dd_h, h_r), h_hll * width / s2)
    return dd_h


@njit(cache=True, error_model="numpy")
def fwave_split(speed):
    """Fraction of an f-wave sent left: 1 if s < 0, 1/2 if s = 0, 0 if s > 0."""
    if speed < 0.0:
        return 1.0
    if speed > 0.0:
        return 0.0
    return 0.5


@njit(cache=True, error_model="numpy")
def split_fwaves(z1_h, z1_hu, z2_h, z2_hu, s1, s2, wall_l, wall_r, mass_l, mass_r):
    """The 10-tuple of a point solver from two f-waves, split by :func:`fwave_split`.

    At a wall on the left (``wall_l``) the 1-wave, on the right the 2-wave is
    dropped (it would move into the dry cell), and no mass crosses the
    interface: A^-ΔQ_h = -mass_l, A^+ΔQ_h = mass_r, the cells' own mass
    fluxes hu, which sum to the mass flux difference exactly.
    """
    if wall_l:
        z1_h, z1_hu, s1 = 0.0, 0.0, 0.0
    if wall_r:
        z2_h, z2_hu, s2 = 0.0, 0.0, 0.0
    left_1 = fwave_split(s1)
    left_2 = fwave_split(s2)
    amdq_h = left_1 * z1_h + left_2 * z2_h
    apdq_h = (1.0 - left_1) * z1_h + (1.0 - left_2) * z2_h
    if wall_l or wall_r:
        amdq_h, apdq_h = -mass_l, mass_r
    return (z1_h, z1_hu, z2_h, z2_hu, s1, s2, amdq_h, left_1 * z1_hu + left_2 * z2_hu,
            apdq_h, (1.0 - left_1) * z1_hu + (1.0 - left_2) * z2_hu)


@dataclass(frozen=True)
class ShallowWater(CompiledSolve, RiemannSolver):
    """Shared parameters, validation and physical flux of the shallow-water solvers.

    Parameters
    ----------
    g : float
        Effective gravity [m/s²], > 0 (g cosθ on a slope).
    dry_tolerance : float
        Depth [m] at or below which a cell counts as dry (velocity 0), > 0.
    """

    num_eqn: ClassVar[int] = 2
    num_waves: ClassVar[int] = 2
    components: ClassVar[tuple[str, ...]] = ("h", "hu")
    positive_component: ClassVar[int] = DEPTH

    g: float = 1.0
    dry_tolerance: float = 1e-6

    def __post_init__(self) -> None:
        object.__setattr__(self, "g", checked_number("gravity g", self.g, positive=True))
        object.__setattr__(self, "dry_tolerance",
                           checked_number("dry_tolerance", self.dry_tolerance, positive=True))

    def velocity(self, q: np.ndarray) -> np.ndarray:
        """Desingularised velocity u [m/s], shape (n,): hu/h where h > dry_tolerance, else 0."""
        q = np.asarray(q, dtype=float)
        u = np.zeros(q.shape[1])
        np.divide(q[MOMENTUM], q[DEPTH], out=u, where=q[DEPTH] > self.dry_tolerance)
        return u

    def flux(self, q, aux):
        """Physical flux (hu, hu u + ½ g h²), shape (2, n); aux (the bed) is not used."""
        q = np.asarray(q, dtype=float)
        h, hu = q[DEPTH], q[MOMENTUM]
        return np.stack([hu, hu * self.velocity(q) + 0.5 * self.g * h * h])

    #: The compiled kernels of the solver's module, set by each solver as
    #: ``staticmethod(_its_kernel)`` (a window kernel is optional).
    interface_kernel: ClassVar = None
    window_interface_kernel: ClassVar = None

    def extra_params(self) -> tuple[float, ...]:
        """Solver-specific kernel parameters after g and dry_tolerance (none here)."""
        return ()

    def solve_kernel(self):
        """The interface kernel and ``params = [g, dry_tolerance, *extra_params()]``."""
        return dispatcher(self.interface_kernel), self.kernel_params()

    def window_kernel(self):
        """The window kernel (same numbers as :meth:`kernel`) and its params, or None."""
        if self.window_interface_kernel is None:
            return None
        return dispatcher(self.window_interface_kernel), self.kernel_params()

    #: Apply the bed source's Lax-Wendroff term after second-order steps (f-wave solvers
    #: with a bed; :func:`~clawlike.riemann.shallow_water.after_step.bed_source_time_term`).
    second_order_bed_term: ClassVar[bool] = False

    def after_step(self):
        """The after-step fix (:mod:`clawlike.riemann.shallow_water.after_step`) and params."""
        from clawlike.riemann.shallow_water import after_step

        fix = after_step.bed_source_fix if self.second_order_bed_term else after_step.dry_state_fix
        return dispatcher(fix), self.kernel_params()

    def kernel_params(self) -> np.ndarray:
        """``[g, dry_tolerance, *extra_params()]`` as the float64 params array of the kernels."""
        return np.array([self.g, self.dry_tolerance, *self.extra_params()], dtype=np.float64)


@njit(cache=True, error_model="numpy")
def gravity_and_tolerance(params):
    """(g, dry_tolerance) from a kernel's params array."""
    return params[PARAM_GRAVITY], params[PARAM_DRY_TOLERANCE]
