"""Compiled per-cell integrators of the basal-friction sources.

The friction sources change only the momentum ``m = hu``; the depth ``h`` is
constant over a source step, so each cell is a scalar ODE ``m' = ψ(m; h)``.
The kernels here advance it with the integrators a run can ask for
(``euler``, ``rk2``, ``trbdf2``), one cell at a time, with closed forms or a
scalar Newton iteration on the analytic derivative instead of the generic
block-Newton with finite-difference Jacobians of :mod:`clawlike.source_base`.

Coulomb friction has a set-valued sign at rest (Filippov): the integrators
here stop a cell whose velocity would change sign within a step while the
friction can hold it (|a| ≤ f), so every integrator sees that material is
static, as the exact update does.

Pouliquen friction is smooth (regularised sign); its TR-BDF2 kernel
(:mod:`clawlike.sources.pouliquen_trbdf2`) takes the Newton constants below.
"""

from __future__ import annotations

import math

from clawlike.jit import njit

__all__ = ["TRBDF2_GAMMA", "coulomb_integrate"]

DEPTH, MOMENTUM = 0, 1
#: γ = 2 − √2 of TR-BDF2 (the same constant as clawlike.source_base).
TRBDF2_GAMMA = 2.0 - math.sqrt(2.0)
#: Newton (safeguarded by bisection): at most this many iterations per implicit stage,
#: enough for a bisection to narrow the initial bracket to round-off ...
NEWTON_ITERATIONS = 200
#: ... stopping when a Newton correction is ≤ NEWTON_TOLERANCE · max(|m|, 1e-12), or when
#: the next one, predicted from the quadratic convergence of the last two (c³/c_prev²), is
#: ≤ PREDICTED_TOLERANCE · max(|m|, 1e-12): below half an ulp, so that one more iteration
#: would not change m beyond round-off.
NEWTON_TOLERANCE = 1e-13
PREDICTED_TOLERANCE = 1e-16

#: exp(−a) rounds to 0.0 for a ≥ 745.14 (below half the smallest subnormal double).
EXP_UNDERFLOW = 746.0

EULER, RK2, TRBDF2 = 0, 1, 2
INTEGRATOR_CODES = {"euler": EULER, "rk2": RK2, "trbdf2": TRBDF2}


@njit(cache=True, error_model="numpy")
def _coulomb_accel(u, drive, resist, from_rest):
    """ψ/h of Coulomb friction: a − f sgn(u), and sgn(a)·max(|a| − f, 0) at rest."""
    if u > 0.0:
        return drive - resist
    if u < 0.0:
        return drive + resist
    return from_rest


@njit(cache=True, error_model="numpy")
def _coulomb_implicit(v, c, drive, resist):
    """Solve the inclusion ``u − c (a − f Sgn(u)) ∋ v`` for u (c > 0).

    With w = v + c a: u = 0 where |w| ≤ c f (the friction holds the cell),
    else u = w − c f sgn(w).
    """
    w = v + c * drive
    if abs(w) <= c * resist:
        return 0.0
    return w - c * resist if w > 0.0 else w + c * resist


@njit(cache=True, error_model="numpy")
def _coulomb_cell(u0, dt, drive, resist, from_rest, integrator):
    """One step of ``du/dt = a − f Sgn(u)`` for one cell with the chosen integrator."""
    holds = abs(drive) <= resist
    if integrator == EULER:
        u1 = u0 + dt * _coulomb_accel(u0, drive, resist, from_rest)
        crossed = u0 * u1 <= 0.0 and u0 != 0.0
        return 0.0 if crossed and holds else u1
    if integrator == RK2:
        k1 = _coulomb_accel(u0, drive, resist, from_rest)
        u_pred = u0 + dt * k1
        k2 = _coulomb_accel(u_pred, drive, resist, from_rest)
        u1 = u0 + 0.5 * dt * (k1 + k2)
        crossed = u0 != 0.0 and (u0 * u_pred <= 0.0 or u0 * u1 <= 0.0)
        return 0.0 if crossed and holds else u1
    g = TRBDF2_GAMMA
    half = 0.5 * g * dt
    u_star = _coulomb_implicit(u0 + half * _coulomb_accel(u0, drive, resist, from_rest),
                               half, drive, resist)
    bdf = u_star / (g * (2.0 - g)) - (1.0 - g) ** 2 / (g * (2.0 - g)) * u0
    return _coulomb_implicit(bdf, (1.0 - g) / (2.0 - g) * dt, drive, resist)


@njit(cache=True, error_model="numpy")
def coulomb_integrate(q, lo, hi, drive, resist, from_rest, dry_tolerance, dt, integrator):
    """Advance Coulomb friction on cells ``lo:hi`` of ``q`` in place.

    Parameters
    ----------
    q : ndarray, shape (2, num_cells)
        (h, hu) [m, m2 s-1]; only hu changes.
    lo, hi : int
        Cells to advance.
    drive, resist, from_rest : float
        a = g sinθ, f = μ g cosθ and sgn(a)·max(|a| − f, 0) [m s-2].
    dry_tolerance : float
        Cells with h ≤ h_dry get hu = 0 [m].
    dt : float
        Step [s].
    integrator : int
        ``EULER``, ``RK2`` or ``TRBDF2``.

    Notes
    -----
    Per cell, u = hu/h and, with ψ/h = a − f Sgn(u):

    - euler: u¹ = u + Δt ψ(u)/h;
    - rk2 (Heun): u¹ = u + Δt (k₁ + k₂)/2, k₁ = ψ(u)/h, k₂ = ψ(u + Δt k₁)/h;
    - trbdf2: both implicit stages solved exactly as inclusions
      (:func:`_coulomb_implicit`).

    For the explicit ones, a velocity that changes sign within the step while
    |a| ≤ f is set to 0 (the Filippov solution reaches rest and stays there).
    """
    for i in range(lo, hi):
        h = q[DEPTH, i]
        if h > dry_tolerance:
            u1 = _coulomb_cell(q[MOMENTUM, i] / h, dt, drive, resist, from_rest, integrator)
            q[MOMENTUM, i] = h * u1
        else:
            q[MOMENTUM, i] = 0.0
