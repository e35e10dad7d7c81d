"""Compiled TR-BDF2 of the Pouliquen friction law, all wet cells of a step at once.

The depth is constant over a friction step, so each wet cell is a scalar ODE
``m' = ψ(m; h)`` for its momentum m = hu, and each of the two implicit stages
of TR-BDF2 is a scalar equation ``m − c ψ(m) = r``, solved by Newton's method
on the analytic ∂ψ/∂m, safeguarded by bisection.

The cells are independent, so the kernel iterates all wet cells together, in
passes over arrays: a pass evaluates ψ where a cell is still iterating (in
loops LLVM vectorises, the law's exponential included: the kernel's own
:func:`negative_exponential`) and then takes one Newton step of every cell,
branch-free. When
fewer than half of the cells are still iterating, those are moved to the front
of the arrays, so that later passes cost only what is left.
Each cell goes through exactly the iterations it would alone: the passes only
change the order in which cells are worked on, never a cell's numbers.
"""

from __future__ import annotations

import math

import numpy as np

from clawlike.jit import njit
from clawlike.sources.friction_integrators import (
    NEWTON_ITERATIONS,
    NEWTON_TOLERANCE,
    PREDICTED_TOLERANCE,
    TRBDF2_GAMMA,
)

__all__ = ["EXP_CUTOFF", "negative_exponential", "pouliquen_rhs", "pouliquen_trbdf2"]

DEPTH, MOMENTUM = 0, 1
#: The Newton state of a cell, rows of the (4, n) state arrays: the iterate, the bracket,
#: and the size of the last correction while the cell iterates; once it is done, that row
#: holds the momentum where ψ was last evaluated (a fifth row for it measured 1.38x the
#: kernel's time).
M, LOWER, UPPER, PREVIOUS = 0, 1, 2, 3
EVALUATED = PREVIOUS


@njit(cache=True, error_model="numpy", inline="always")
def _exponent(m, h, k):
    """(u, a, 1/|u|) at momentum m: u = m/h and the exponent a = k/|u| of the law."""
    u = m / h
    inv_speed = 1.0 / abs(u)
    return u, k * inv_speed, inv_speed


# -- e^(−a), in loops LLVM vectorises ------------------------------------------------------
#: e^(−a) is taken as 0 for a ≥ 708: e^(−708) ≈ 3.3e-308 is about the smallest normal
#: double, so 2^(−n) below stays normal (and μ = tanθ1 + e is tanθ1 long before).
EXP_CUTOFF = 708.0
#: 1.5·2^52: adding it to a double of magnitude below 2^51 rounds it to an integer, which
#: then sits in the low bits of the sum (the bits of the sum less those of the shifter).
_SHIFTER = 6755399441055744.0
_SHIFTER_BITS = 0x4338000000000000
_INV_LN2 = 1.4426950408889634
#: ln 2 = _LN2_HI + _LN2_LO, with _LN2_HI's low 32 bits zero, so that n·_LN2_HI is exact
#: for n < 2^11 (Cody & Waite's range reduction; the split is fdlibm's).
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
#: 1/j! for j = 2 .. 13: Taylor's series of e^r to r^13, whose remainder for |r| ≤ ln2/2 is
#: below 4.2e-18 relative (a twentieth of an ulp).
_T2, _T3, _T4, _T5, _T6, _T7, _T8, _T9, _T10, _T11, _T12, _T13 = (
    1.0 / math.factorial(j) for j in range(2, 14))


@njit(cache=True, error_model="numpy", inline="always")
def _reduce(a):
    """(t, n, r) for 0 ≤ a ≤ EXP_CUTOFF: n = round(a/ln2) as a double, t = n + _SHIFTER,
    and r = n ln2 − a, |r| ≤ ln2/2, so that e^(−a) = 2^(−n) e^r."""
    t = a * _INV_LN2 + _SHIFTER
    n = t - _SHIFTER
    return t, n, (n * _LN2_HI - a) + n * _LN2_LO


@njit(cache=True, error_model="numpy", inline="always")
def _exp_reduced(r):
    """e^r for |r| ≤ ln2/2: 1 + (r + r² P(r)), P Taylor's 1/2! + r/3! + ... + r^11/13!."""
    p = _T13
    p = p * r + _T12
    p = p * r + _T11
    p = p * r + _T10
    p = p * r + _T9
    p = p * r + _T8
    p = p * r + _T7
    p = p * r + _T6
    p = p * r + _T5
    p = p * r + _T4
    p = p * r + _T3
    p = p * r + _T2
    return 1.0 + (r + r * r * p)


@njit(cache=True, error_model="numpy", inline="always")
def negative_exponential(a):
    """e^(−a) for a ≥ 0, within 1 ulp of libm's exp (tested); 0 for a ≥ EXP_CUTOFF.

    The scalar form of what :func:`_evaluate` computes in three vectorised loops
    (there 2^(−n) is built from its bits): the same operations, the same result.

    Notes
    -----
    With n = round(a/ln 2) and r = n ln 2 − a (|r| ≤ ln2/2, Cody-Waite)::

        e^(−a) = 2^(−n) · (1 + r + r²/2! + ... + r^13/13!)
    """
    if a >= EXP_CUTOFF:
        return 0.0
    _, n, r = _reduce(a)
    return math.ldexp(_exp_reduced(r), -int(n))


@njit(cache=True, error_model="numpy", inline="always")
def _exponential(a, c):
    """(tanθ2 − tanθ1) e^(−a) (:func:`negative_exponential`)."""
    return (c[4] - c[3]) * negative_exponential(a)


@njit(cache=True, error_model="numpy", inline="always")
def _law(u, e, inv_speed, h, k, c):
    """ψ_hu and ∂ψ/∂m given u, e = (tanθ2 − tanθ1) exp(−k/|u|) and 1/|u|.

    ``c`` holds (g, sinθ, cosθ, tanθ1, tanθ2, u_r); k = β h √(g h)/(L d) [m s-1].
    At u = 0, μ = tanθ1 and ∂μ/∂u = 0 (``e`` and ``inv_speed`` are not used).
    """
    g, sin_t, cos_t, tan1, _, u_r = c
    inv_root = 1.0 / math.sqrt(u * u + u_r * u_r)
    sign = u * inv_root
    dsign = u_r * u_r * inv_root * inv_root * inv_root
    moving = u != 0.0
    mu = tan1 + e if moving else tan1
    dmu_sign = e * k * inv_speed * inv_speed * abs(sign) if moving else 0.0  # (∂μ/∂u)·s ≥ 0
    psi = h * g * (sin_t - mu * cos_t * sign)
    dpsi = -g * cos_t * (dmu_sign + mu * dsign)  # = (1/h) ∂ψ/∂u
    return psi, dpsi


@njit(cache=True, error_model="numpy")
def pouliquen_rhs(m, h, k, c):
    """ψ_hu(m; h) and ∂ψ/∂m of the Pouliquen law for one wet cell (see :func:`_law`)."""
    u, a, inv_speed = _exponent(m, h, k)
    return _law(u, _exponential(a, c) if u != 0.0 else 0.0, inv_speed, h, k, c)


@njit(cache=True, error_model="numpy", inline="always")
def _bracket(rhs, coef, guess, h, c):
    """(start, lower, upper) of the solve of ``m − coef ψ(m) = rhs``.

    ∂ψ/∂m ≤ 0 (μ grows with |u|, s(u) increases), so the residual is strictly
    increasing in m, and |ψ| ≤ B = h g (|sinθ| + tanθ2 cosθ) brackets the root
    in [rhs − coef B, rhs + coef B]; the start is the guess clipped to it.
    """
    bound = coef * h * c[0] * (abs(c[1]) + c[4] * c[2])
    lower, upper = rhs - bound, rhs + bound
    return min(max(guess, lower), upper), lower, upper


@njit(cache=True, error_model="numpy", inline="always")
def _newton_update(m, lower, upper, previous, psi, dpsi, rhs, coef):
    """One iteration for ``m − coef ψ(m) = rhs`` from ψ, ∂ψ/∂m at m, branch-free.

    Returns (done, m, lower, upper, previous). Newton's method safeguarded by
    bisection: plain Newton cycles where the regularised sign is steep (u_r
    small, ∂ψ/∂m ~ 1/u_r), so a step leaving the bracket is replaced by a
    bisection (``previous``, the size of the last Newton correction, is then 0).
    Done when the residual is 0, when a correction is ≤ NEWTON_TOLERANCE or the
    next one, predicted from the quadratic convergence (c³/c_prev²), is ≤
    PREDICTED_TOLERANCE (relative to the step), or when the bracket is at round-off.
    """
    residual = m - coef * psi - rhs
    above, below = residual > 0.0, residual < 0.0
    upper = m if above else upper
    lower = m if below else lower
    correction = residual / (1.0 - coef * dpsi)
    step = m - correction
    inside = (lower < step) & (step < upper)
    size, scale = abs(correction), max(abs(step), 1e-12)
    converged = inside & ((size <= NEWTON_TOLERANCE * scale)
                          | (size * size * size <= PREDICTED_TOLERANCE * scale * previous
                             * previous))
    root = not (above | below)
    new_m = m if root else (step if inside else 0.5 * (lower + upper))
    new_previous = previous if (root | converged) else (size if inside else 0.0)
    narrow = upper - lower <= 4e-16 * max(abs(lower), abs(upper))
    return root | converged | narrow, new_m, lower, upper, new_previous


@njit(cache=True, error_model="numpy")
def _evaluate(n, m, h, k, need, work, psi, dpsi, c):
    """ψ and ∂ψ/∂m at ``m[:n]`` where ``need`` (the other entries of psi, dpsi are kept).

    ``work`` (4, ≥ n) takes u, 1/|u|, e^r and 2^(−n) of :func:`negative_exponential`,
    computed for every cell in three loops LLVM vectorises (libm's exp, a call per
    cell, took 5 ns of a cell's 7.4 ns); the law is a fourth.
    """
    u, inv_speed, exp_r, scale = work[0], work[1], work[2], work[3]
    for j in range(n):
        u[j], a, inv_speed[j] = _exponent(m[j], h[j], k[j])
        shifted, _, r = _reduce(min(a, EXP_CUTOFF))  # u = 0: a = inf, e is not used
        scale[j], exp_r[j] = shifted, _exp_reduced(r)
    bits = scale[:n].view(np.int64)
    for j in range(n):  # n + _SHIFTER's bits -> 2^(−n)'s: exponent field 1023 − n
        bits[j] = (1023 - (bits[j] - _SHIFTER_BITS)) << 52
    for j in range(n):
        a = k[j] * inv_speed[j]
        e = 0.0 if a >= EXP_CUTOFF else (c[4] - c[3]) * (exp_r[j] * scale[j])
        p, d = _law(u[j], e, inv_speed[j], h[j], k[j], c)
        psi[j] = p if need[j] else psi[j]
        dpsi[j] = d if need[j] else dpsi[j]


@njit(cache=True, error_model="numpy")
def _newton_pass(n, state, new_state, done, psi, dpsi, rhs, coef):
    """One iteration of each of the first n cells not yet done, ``new_state`` from
    ``state``; returns how many are not done."""
    left = 0
    for j in range(n):
        m, lower, upper, previous = state[M, j], state[LOWER, j], state[UPPER, j], \
            state[PREVIOUS, j]
        finished, new_m, new_lower, new_upper, new_previous = _newton_update(
            m, lower, upper, previous, psi[j], dpsi[j], rhs[j], coef)
        was = done[j]
        # stores of selects, not masked stores (slow on some processors): a second buffer
        new_state[M, j] = m if was else new_m
        new_state[LOWER, j] = lower if was else new_lower
        new_state[UPPER, j] = upper if was else new_upper
        # a cell done here keeps, in place of the correction, where psi[j] was evaluated
        new_state[PREVIOUS, j] = previous if was else (m if finished else new_previous)
        done[j] = was | finished
        left += 0 if was | finished else 1
    return left


@njit(cache=True, error_model="numpy", inline="always")
def _finish(j, finished, state, cells, result, psi, dpsi, last, record):
    """Write out cell j: its root and, if ``record``, where ψ was last evaluated with ψ
    and ∂ψ/∂m there; +inf there for a cell stopped by the iteration limit (no such
    point: +inf lies outside any bracket, so the next stage evaluates ψ itself)."""
    cell = cells[j]
    result[cell] = state[M, j]
    if record:
        last[0, cell] = state[EVALUATED, j] if finished else np.inf
        last[1, cell], last[2, cell] = psi[j], dpsi[j]


@njit(cache=True, error_model="numpy")
def _compact(n, state, done, cells, result, rhs, h, k, psi, dpsi, last, record):
    """Write out the done cells among the first n (:func:`_finish`), move the others to
    the front (state, rhs, h, k and their positions ``cells``); returns their number."""
    kept = 0
    for j in range(n):
        if done[j]:
            _finish(j, True, state, cells, result, psi, dpsi, last, record)
        else:
            for row in range(4):
                state[row, kept] = state[row, j]
            rhs[kept], h[kept], k[kept], cells[kept] = rhs[j], h[j], k[j], cells[j]
            done[kept] = False
            kept += 1
    return kept


@njit(cache=True, error_model="numpy")
def _solve_stage(rhs, coef, guess, known, psi, dpsi, h, k, c, result, last, record):
    """``result`` = m with ``m − coef ψ(m) = rhs`` for every cell, from ``guess``.

    Where ``known``, psi and dpsi hold ψ and ∂ψ/∂m at the guess, used if the
    guess lies in its bracket (psi and dpsi are scratch afterwards). If
    ``record``, ``last`` (3, n) receives, for each cell, the momentum where ψ was
    last evaluated and ψ, ∂ψ/∂m there (the start of the next stage; see
    :func:`_finish`). Each pass iterates every cell not done; when fewer than
    half are left, they are moved to the front of the arrays, so that a pass
    costs what the cells left need.
    """
    n = rhs.size
    state, new_state, work = np.empty((4, n)), np.empty((4, n)), np.empty((4, n))
    rhs, h, k, cells = rhs.copy(), h.copy(), k.copy(), np.arange(n)
    done, need = np.zeros(n, np.bool_), np.empty(n, np.bool_)
    any_need = False
    for j in range(n):
        m, lower, upper = _bracket(rhs[j], coef, guess[j], h[j], c)
        state[M, j], state[LOWER, j], state[UPPER, j], state[PREVIOUS, j] = m, lower, upper, 0.0
        need[j] = not (known and m == guess[j])
        any_need |= need[j]
    size = n
    for _ in range(NEWTON_ITERATIONS):
        if any_need:
            _evaluate(size, state[M], h, k, need, work, psi, dpsi, c)
        left = _newton_pass(size, state, new_state, done, psi, dpsi, rhs, coef)
        state, new_state = new_state, state
        if left == 0:
            break
        if 2 * left < size:
            size = _compact(size, state, done, cells, result, rhs, h, k, psi, dpsi, last,
                            record)
        for j in range(size):
            need[j] = not done[j]
        any_need = True
    for j in range(size):
        _finish(j, done[j], state, cells, result, psi, dpsi, last, record)


@njit(cache=True, error_model="numpy")
def _wet_cells(q, lo, hi, dry_tolerance):
    """Indices of the cells lo:hi with h > h_dry; hu = 0 in the others."""
    cells = np.empty(hi - lo, np.int64)
    n = 0
    for i in range(lo, hi):
        if q[DEPTH, i] > dry_tolerance:
            cells[n] = i
            n += 1
        else:
            q[MOMENTUM, i] = 0.0
    return cells[:n]


@njit(cache=True, error_model="numpy")
def pouliquen_trbdf2(q, lo, hi, constants, beta_over_ld, dry_tolerance, dt):
    """One TR-BDF2 step of Pouliquen friction on cells ``lo:hi`` of ``q`` in place.

    Parameters
    ----------
    q : ndarray, shape (2, num_cells)
        (h, hu) [m, m2 s-1]; only hu changes.
    lo, hi : int
        Cells to advance.
    constants : tuple of 6 float
        (g, sinθ, cosθ, tanθ1, tanθ2, u_r) [m s-2, 1, 1, 1, 1, m s-1].
    beta_over_ld : float
        β/(L d) [m-1], so that K = β h √(g h)/(L d) [m s-1].
    dry_tolerance : float
        Cells with h ≤ h_dry get hu = 0 [m].
    dt : float
        Step [s].

    Notes
    -----
    With γ = 2 − √2 (LeVeque 2007 §8.5), for each wet cell::

        m* − (γΔt/2) ψ(m*) = mⁿ + (γΔt/2) ψ(mⁿ)
        mⁿ⁺¹ − ((1−γ)/(2−γ)) Δt ψ(mⁿ⁺¹) = m*/(γ(2−γ)) − ((1−γ)²/(γ(2−γ))) mⁿ

    each stage solved by Newton's method on the analytic ∂ψ/∂m
    (:func:`_newton_update`), the first from mⁿ, the second from the momentum
    where the first last evaluated ψ (within a correction of m*): both start
    where ψ and ∂ψ/∂m are known already, so each stage's first Newton step costs
    no evaluation. (Before NUMERICS_VERSION 6 the second started from the
    extrapolation mⁿ + (m* − mⁿ)/γ and evaluated ψ there: 2.23 evaluations per
    cell in that stage on the README's collapse, now 1.25; stiff cells, nearly
    static with |u| < u_r, gain most, the extrapolation overshooting their decay.)
    All wet cells iterate together (see the module); each cell's numbers are
    those of its own solve.
    """
    cells = _wet_cells(q, lo, hi, dry_tolerance)
    n = cells.size
    h, m0, k = np.empty(n), np.empty(n), np.empty(n)
    for j in range(n):
        h[j], m0[j] = q[DEPTH, cells[j]], q[MOMENTUM, cells[j]]
        k[j] = beta_over_ld * h[j] * math.sqrt(constants[0] * h[j])
    psi, dpsi, rhs = np.empty(n), np.empty(n), np.empty(n)
    _evaluate(n, m0, h, k, np.ones(n, np.bool_), np.empty((4, n)), psi, dpsi, constants)
    g = TRBDF2_GAMMA
    half = 0.5 * g * dt
    for j in range(n):
        rhs[j] = m0[j] + half * psi[j]
    m_star, m_new, last = np.empty(n), np.empty(n), np.empty((3, n))
    _solve_stage(rhs, half, m0, True, psi, dpsi, h, k, constants, m_star, last, True)
    for j in range(n):
        rhs[j] = m_star[j] / (g * (2.0 - g)) - (1.0 - g) ** 2 / (g * (2.0 - g)) * m0[j]
    # the second stage starts where the first last evaluated ψ, with ψ and ∂ψ/∂m known
    _solve_stage(rhs, (1.0 - g) / (2.0 - g) * dt, last[0], True, last[1], last[2], h, k,
                 constants, m_new, last, False)
    for j in range(n):
        q[MOMENTUM, cells[j]] = m_new[j]
