"""The compiled Pouliquen TR-BDF2 kernel against a plain scalar reference, bit for bit.

The kernel (``sources/pouliquen_trbdf2.py``) iterates all wet cells at once, in passes
over arrays with branch-free Newton steps, and moves the cells still iterating to the
front of its arrays. It claims that each cell still gets the numbers of its own
safeguarded Newton solve. The reference here is that solve written as plain scalar
Python: one cell at a time, with branches, no Numba. Both take the same IEEE operations
in the same order and the same exponential (the kernel's own, written out again here),
so the claim is bitwise equality. It would fail if a pass changed a cell's iterations,
if the branch-free step differed from the branching one in any case (a zero residual, a
step outside the bracket, a narrow bracket), or if the kernel's vectorised exponential
differed from its scalar form. That exponential is checked against libm's ``exp`` below.

Whether the stages are solved correctly at all is checked against Brent's method in
``tests/test_friction_integrators.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from clawlike.sources.friction import PouliquenFriction
from clawlike.sources.pouliquen_trbdf2 import pouliquen_trbdf2

GAMMA = 2.0 - math.sqrt(2.0)  # TR-BDF2's γ
ITERATIONS, TOLERANCE, PREDICTED = 200, 1e-13, 1e-16  # the kernel's documented stop rules
CUTOFF = 708.0  # e^(−a) is taken as 0 from here on (below the smallest normal double)


def _negative_exponential(a):
    """e^(−a) as the kernel's Notes write it: n = round(a/ln 2), r = n ln 2 − a (ln 2
    in two parts, the high one exact times n), Taylor's series of e^r to r^13."""
    if a >= CUTOFF:
        return 0.0
    shifter = 1.5 * 2.0**52  # rounds a/ln2 to an integer as the kernel does
    n = (a * (1.0 / math.log(2.0)) + shifter) - shifter
    r = (n * 6.93147180369123816490e-01 - a) + n * 1.90821492927058770002e-10
    p = 1.0 / math.factorial(13)
    for j in range(12, 1, -1):
        p = p * r + 1.0 / math.factorial(j)
    return math.ldexp(1.0 + (r + r * r * p), -int(n))


def _law(m, h, k, c):
    """ψ_hu and ∂ψ/∂m of the Pouliquen law at momentum m (see PouliquenFriction.rhs)."""
    g, sin_t, cos_t, tan1, tan2, u_r = c
    u = m / h
    inv_root = 1.0 / math.sqrt(u * u + u_r * u_r)
    sign = u * inv_root
    dsign = u_r * u_r * inv_root * inv_root * inv_root
    if u != 0.0:
        inv_speed = 1.0 / abs(u)
        a = k * inv_speed
        e = (tan2 - tan1) * _negative_exponential(a)
        mu = tan1 + e
        dmu_sign = e * k * inv_speed * inv_speed * abs(sign)
    else:
        mu, dmu_sign = tan1, 0.0
    return h * g * (sin_t - mu * cos_t * sign), -g * cos_t * (dmu_sign + mu * dsign)


def _solve(rhs, coef, guess, known, h, k, c):
    """m − coef ψ(m) = rhs by Newton's method safeguarded by bisection, one cell.

    Returns the root and where the next stage starts: (m, (ψ, ∂ψ/∂m)) where ψ was
    last evaluated (or taken from ``known``, the values at ``guess``), or (+inf,
    None) when the iterations ran out (the kernel's mark for "evaluate afresh").
    """
    bound = coef * h * c[0] * (abs(c[1]) + c[4] * c[2])
    lower, upper = rhs - bound, rhs + bound
    m = min(max(guess, lower), upper)
    use_known = known is not None and m == guess
    previous = 0.0
    for _ in range(ITERATIONS):
        psi, dpsi = known if use_known else _law(m, h, k, c)
        evaluated = (m, (psi, dpsi))
        use_known = False
        residual = m - coef * psi - rhs
        if residual > 0.0:
            upper = m
        elif residual < 0.0:
            lower = m
        else:
            return m, evaluated  # a root, or a NaN residual
        correction = residual / (1.0 - coef * dpsi)
        step = m - correction
        if not lower < step < upper:
            m, previous = 0.5 * (lower + upper), 0.0
        else:
            size, scale = abs(correction), max(abs(step), 1e-12)
            if size <= TOLERANCE * scale or (
                    size * size * size <= PREDICTED * scale * previous * previous):
                return step, evaluated
            m, previous = step, size
        if upper - lower <= 4e-16 * max(abs(lower), abs(upper)):
            return m, evaluated
    return m, (math.inf, None)


def _reference_step(h, m0, dt, c, beta_over_ld):
    """One TR-BDF2 step of one wet cell (the equations of pouliquen_trbdf2's Notes)."""
    k = beta_over_ld * h * math.sqrt(c[0] * h)
    half = 0.5 * GAMMA * dt
    psi0 = _law(m0, h, k, c)
    m_star, (m_last, known) = _solve(m0 + half * psi0[0], half, m0, psi0, h, k, c)
    bdf = m_star / (GAMMA * (2.0 - GAMMA)) - (1.0 - GAMMA) ** 2 / (GAMMA * (2.0 - GAMMA)) * m0
    # the second stage starts where the first last evaluated ψ, with ψ and ∂ψ/∂m known
    return _solve(bdf, (1.0 - GAMMA) / (2.0 - GAMMA) * dt, m_last, known, h, k, c)[0]


def _layer(rng, n, dry_tolerance):
    """Depths and momenta with the hard cases among them: dry cells, u = ±0 exactly,
    |u| so small that exp(−k/|u|) is skipped, slow cells where the regularised sign is
    steep, and fast ones."""
    h = rng.uniform(0.002, 0.2, n)
    u = rng.uniform(-1.5, 1.5, n)
    kind = rng.integers(0, 6, n)
    u[kind == 1] = 0.0
    u[kind == 2] = -0.0
    u[kind == 3] = rng.uniform(-1e-9, 1e-9, (kind == 3).sum())
    u[kind == 4] = rng.uniform(-5e-3, 5e-3, (kind == 4).sum())
    h[kind == 5] = rng.uniform(0.0, dry_tolerance, (kind == 5).sum())
    return h, h * u


@pytest.mark.validation
@pytest.mark.parametrize("slope, velocity_scale, dt", [
    (22.0, 1e-3, 1e-3),   # the README's collapse: a moderate step
    (22.0, 1e-3, 0.3),    # a long step: guesses clipped to the bracket, bisections
    (-35.0, 1e-6, 0.01),  # a steep regularised sign (∂ψ/∂m ~ 1/u_r), uphill flow
    (0.0, 0.1, 1e-4),     # a flat bed, a wide regularisation, a short step
])
def test_kernel_is_the_scalar_solve_cell_by_cell(slope, velocity_scale, dt):
    """Every cell's new momentum equals, bitwise, the plain scalar solve of that cell,
    on layers of 0, 1, 7 and 300 cells (dry cells get hu = 0, their depth unchanged)."""
    src = PouliquenFriction(slope=slope, velocity_scale=velocity_scale)
    constants, beta_over_ld = src._kernel_constants
    rng = np.random.default_rng(11)
    for n in (0, 1, 7, 300):
        h, hu = _layer(rng, n, src.dry_tolerance)
        q = np.array([h, hu])
        pouliquen_trbdf2(q, 0, n, constants, beta_over_ld, src.dry_tolerance, dt)
        wet = h > src.dry_tolerance
        expected = np.array([_reference_step(hj, mj, dt, constants, beta_over_ld) if w else 0.0
                             for hj, mj, w in zip(h, hu, wet, strict=True)])
        assert np.array_equal(q[0], h)
        assert np.array_equal(q[1].view(np.int64), expected.view(np.int64)), (
            n, np.flatnonzero(q[1] != expected))


@pytest.mark.validation
def test_kernel_brackets_each_stage_as_documented():
    """A cell where the width of the bracket [rhs − coef B, rhs + coef B], with
    B = h g (|sinθ| + tanθ2 cosθ), decides the last bit: a wider one (tanθ2/cosθ,
    mutation run 9's survivor 88:49) ends one ulp away. Found by comparing that mutant
    with the kernel on 9,650 cells: 3 differed, this is one of them."""
    src = PouliquenFriction(g=9.81, slope=35.0)
    constants, beta_over_ld = src._kernel_constants
    h, hu, dt = 0.1007463943917728, 0.03887248206616245, 0.1
    q = np.array([[h], [hu]])
    pouliquen_trbdf2(q, 0, 1, constants, beta_over_ld, src.dry_tolerance, dt)
    assert q[1, 0] == _reference_step(h, hu, dt, constants, beta_over_ld)


@pytest.mark.validation
def test_negative_exponential_is_within_an_ulp_of_libm():
    """The kernel's e^(−a) against libm's exp(−a) (glibc's, itself within an ulp of e^(−a)):
    at most 1 ulp apart on 400,000 points of [0, 708), the multiples of ln2/2 (the edges
    of the range reduction) and their neighbours; 0 from the cutoff on. The scalar form
    and the kernel's vectorised loops agree bit for bit (the kernel test above)."""
    from clawlike.sources.pouliquen_trbdf2 import EXP_CUTOFF, negative_exponential

    rng = np.random.default_rng(3)
    edges = np.arange(0.0, EXP_CUTOFF, math.log(2.0) / 2)
    a = np.concatenate([rng.uniform(0.0, EXP_CUTOFF, 200_000), rng.uniform(0.0, 2.0, 100_000),
                        rng.uniform(0.0, 40.0, 100_000), edges, np.nextafter(edges, 0.0),
                        np.nextafter(edges, np.inf), [0.0, 1e-300, EXP_CUTOFF - 1e-9]])
    ours = np.array([negative_exponential(x) for x in a])
    libm = np.array([math.exp(-x) for x in a])
    ulps = np.abs(ours - libm) / np.spacing(libm)
    assert ulps.max() <= 1.0, a[np.argmax(ulps)]
    assert negative_exponential(0.0) == 1.0
    assert negative_exponential(EXP_CUTOFF) == 0.0 and negative_exponential(np.inf) == 0.0
    python = np.array([_negative_exponential(x) for x in a[:20_000]])
    assert np.array_equal(python, ours[:20_000])  # this file's reference is the kernel's formula
