"""The friction sources' own compiled integrators (euler, rk2, trbdf2).

Validation: Coulomb friction with constant coefficients has the exact
(Filippov) solution :func:`coulomb_velocity_update`; Pouliquen friction is
checked against SciPy's Radau integrator at tight tolerance.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import clawlike
from clawlike.errors import NonFiniteStateError
from clawlike.source_base import SourceContext, advance_source, tr_bdf2_step
from clawlike.sources.friction import (
    POULIQUEN_BETA,
    CoulombFriction,
    PouliquenFriction,
    coulomb_velocity_update,
)

G = 9.81


def _layer(h, hu):
    q = np.array([h, hu], dtype=float)
    return SourceContext(q, np.zeros((0, q.shape[1])), np.arange(q.shape[1], dtype=float), 1.0,
                         slice(0, q.shape[1]))


@pytest.mark.validation
@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize("integrator", ["euler", "rk2", "trbdf2"])
def test_coulomb_integrators_are_exact_while_friction_holds(integrator, compiled):
    """With |a| ≤ f the exact solution is u + (a − f sgn u)Δt until u reaches 0, then 0.

    Each integrator is exact on a constant right-hand side, and treats the
    sign at rest as set-valued, so euler and rk2 must reproduce the exact update
    to round-off (|Δu| ≤ 1e-12 m/s on velocities of order 1) for every start:
    moving on, stopping within the step, at rest. So must trbdf2 on a flat bed
    (a = 0); on a slope its trapezoidal stage averages the accelerations before
    and after the stop, so in the one step where a cell stops it may miss by at
    most one step's worth of acceleration, (|a| + f)Δt, and stops a step later."""
    rng = np.random.default_rng(5)
    u0 = np.concatenate([rng.uniform(-1.0, 1.0, 200), [0.0, 1e-3, -1e-3]])
    h = rng.uniform(0.01, 0.5, u0.size)
    for slope, mu in ((0.0, 0.4), (10.0, 0.5), (-15.0, 0.3)):
        src = CoulombFriction(g=G, slope=slope, mu=mu)
        assert abs(src.drive) <= src.resist
        for dt in (1e-3, 0.05, 0.4):
            ctx = _layer(h, h * u0)
            ctx.compiled = compiled
            advance_source(src, ctx, 0.0, dt, integrator)
            expected = coulomb_velocity_update(u0, src.drive, src.resist, dt)
            stops = (expected == 0.0) & (u0 != 0.0)
            exact_everywhere = integrator != "trbdf2" or slope == 0.0
            atol = np.where(stops & (not exact_everywhere),
                            (abs(src.drive) + src.resist) * dt, 1e-12)
            assert np.all(np.abs(ctx.q[1] / h - expected) <= atol)
            assert np.array_equal(ctx.q[0], h)


@pytest.mark.validation
@pytest.mark.parametrize("integrator", ["euler", "rk2", "trbdf2"])
def test_coulomb_integrators_converge_when_the_slope_drives(integrator):
    """|a| > f (the layer slides): u(T) = u0 + (a − f)T for u0 ≥ 0 (exact). A start
    moving uphill (u0 < 0) stops and turns; the error of the turn is at most
    one step's worth, (|a| + f)Δt, so it falls at least linearly with Δt."""
    src = CoulombFriction(g=G, slope=30.0, mu=0.2)
    u0, T = -1.0, 1.0
    errors = []
    for steps in (20, 40, 80):
        ctx = _layer([0.1], [0.1 * u0])
        for k in range(steps):
            advance_source(src, ctx, k * T / steps, T / steps, integrator)
        exact = coulomb_velocity_update(np.array([u0]), src.drive, src.resist, T)[0]
        errors.append(abs(ctx.q[1, 0] / 0.1 - exact))
    bound = (abs(src.drive) + src.resist) * T / np.array([20, 40, 80])
    assert np.all(np.array(errors) <= bound), errors


def _pouliquen_reference(src, h, m0, T):
    """m(T) of m' = ψ_hu(m; h) by Radau at rtol 1e-12 (an independent integrator)."""
    def rhs(_t, m):
        return src.rhs(np.array([[h], [m[0]]]), np.zeros((0, 1)), np.zeros(1), 0.0)[1]
    sol = solve_ivp(rhs, (0.0, T), [m0], method="Radau", rtol=1e-12, atol=1e-14)
    return sol.y[0, -1]


@pytest.mark.validation
def test_pouliquen_trbdf2_is_second_order_against_radau():
    """TR-BDF2 is second order (LeVeque 2007 §8.5): the error against a tight Radau
    solution falls by ≈ 4 per halving of Δt (observed order ≥ 1.8), on a thin fast
    layer (stiff: ∂ψ/∂m large) and a thick one."""
    src = PouliquenFriction(g=G, slope=25.0, velocity_scale=1e-3)
    for h, u0 in ((0.005, 0.8), (0.05, 2.0)):
        T = 0.2
        reference = _pouliquen_reference(src, h, h * u0, T)
        errors = []
        for steps in (10, 20, 40):
            ctx = _layer([h], [h * u0])
            for k in range(steps):
                advance_source(src, ctx, k * T / steps, T / steps, "trbdf2")
            errors.append(abs(ctx.q[1, 0] - reference))
        rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
        assert np.all(rates >= 1.8), (h, errors, rates)


def _trbdf2_by_root_finding(src, h, m0, dt):
    """One TR-BDF2 step of m' = ψ(m; h) with each implicit stage solved by Brent's
    method to round-off (an independent solver for the same two stage equations)."""
    def psi(m):
        return src.rhs(np.array([[h], [m]]), None, np.zeros(1), 0.0)[1, 0]

    def root(coef, rhs):
        bound = abs(coef) * h * G * 2.0  # |ψ| ≤ h g (|sinθ| + tanθ2 cosθ) < 2 h g here
        return brentq(lambda m: m - coef * psi(m) - rhs, rhs - bound, rhs + bound,
                      xtol=1e-300, rtol=1e-15)

    gamma = 2.0 - math.sqrt(2.0)
    m_star = root(0.5 * gamma * dt, m0 + 0.5 * gamma * dt * psi(m0))
    bdf = m_star / (gamma * (2 - gamma)) - (1 - gamma) ** 2 / (gamma * (2 - gamma)) * m0
    return root((1 - gamma) / (2 - gamma) * dt, bdf)


@pytest.mark.validation
def test_pouliquen_trbdf2_stages_are_solved_to_round_off():
    """The compiled TR-BDF2 step equals the same two stage equations solved by Brent's
    method, to 1e-12 relative, for thin and thick, slow and fast cells, including
    those where the regularised sign makes ∂ψ/∂m ~ 1/u_r large (plain Newton cycles
    there; the generic block-Newton then stops the run, see the next test).

    Tolerance: round-off of two solutions of the same stage equations (Brent to 1e-15
    relative; the compiled Newton to its convergence test), 1e-12 relative leaving ~1e3 ε
    for the conditioning 1/(1 - γΔt ∂ψ/∂m) where ∂ψ/∂m is large; atol 1e-16 for m ≈ 0."""
    src = PouliquenFriction(g=G, slope=22.0)
    rng = np.random.default_rng(1)
    h = rng.uniform(0.002, 0.2, 50)
    hu = h * rng.uniform(-1.5, 1.5, 50)
    ctx = _layer(h, hu)
    advance_source(src, ctx, 0.0, 0.01, "trbdf2")
    expected = [_trbdf2_by_root_finding(src, hk, mk, 0.01) for hk, mk in zip(h, hu, strict=True)]
    np.testing.assert_allclose(ctx.q[1], expected, rtol=1e-12, atol=1e-16)


@pytest.mark.validation
def test_pouliquen_trbdf2_over_many_cells_is_each_cells_own_solve():
    """The kernel iterates all wet cells together, in passes over arrays, and moves the
    cells still iterating to the front when fewer than half are left; each cell gets the
    numbers of its own solve: a layer of 51 cells with dry ones among them equals,
    bitwise, the kernel applied cell by cell, and the stage equations solved by Brent's
    method to 1e-12."""
    src = PouliquenFriction(g=G, slope=10.0)
    rng = np.random.default_rng(7)
    h = rng.uniform(0.002, 0.2, 51)
    h[[0, 5, 6, 30, 50]] = 0.0  # dry cells between the pairs, and at both ends
    hu = h * rng.uniform(-1.5, 1.5, 51)
    ctx = _layer(h, hu)
    advance_source(src, ctx, 0.0, 0.01, "trbdf2")
    together = ctx.q
    alone = _layer(h, hu)
    for i in range(51):
        alone.active = slice(i, i + 1)
        advance_source(src, alone, 0.0, 0.01, "trbdf2")
    assert np.array_equal(together, alone.q)
    wet = h > src.dry_tolerance
    expected = [_trbdf2_by_root_finding(src, hk, mk, 0.01) for hk, mk in
                zip(h[wet], hu[wet], strict=True)]
    np.testing.assert_allclose(together[1, wet], expected, rtol=1e-12, atol=1e-16)
    assert np.all(together[1, ~wet] == 0.0)


@pytest.mark.validation
def test_pouliquen_trbdf2_cells_stopping_below_the_friction_angle_against_brent():
    """Slow cells (|u| ≤ 1.5 cm/s) on a slope below θ1 (10° < 21°), a sharp regularised
    sign (u_r = 1e-6 m/s) and a long step (Δt = 0.1 s): the compiled step equals the two
    stage equations solved by Brent's method, to 1e-12 relative (atol 1e-16), as above.

    These are stages the tests above do not reach. A cell that stops within the step ends
    at the creep velocity of the regularised sign, where tanθ = tanθ1 s(u), that is
    u_c = u_r s/√(1 − s²) with s = tanθ/tanθ1 (0.52 u_r): the root is tiny (|m| ~ h u_r, and
    the stop rules are relative to it) and lies where ∂ψ/∂m ~ 1/u_r, so Newton steps leave
    the bracket and the solve goes on by bisection, some cells until the bracket is narrow.
    (The other cells, started uphill, are carried past rest by the trapezoidal stage, which
    averages the accelerations before and after the stop, to u ≈ 5 cm/s.) The second
    assertion checks that a third of the cells are of the first kind: Brent's roots within
    10 % of u_c."""
    src = PouliquenFriction(g=G, slope=10.0, velocity_scale=1e-6)
    rng = np.random.default_rng(4)
    h = rng.uniform(0.002, 0.2, 60)
    hu = h * rng.uniform(-0.015, 0.015, 60)
    ctx = _layer(h, hu)
    advance_source(src, ctx, 0.0, 0.1, "trbdf2")
    expected = np.array([_trbdf2_by_root_finding(src, hk, mk, 0.1)
                         for hk, mk in zip(h, hu, strict=True)])
    np.testing.assert_allclose(ctx.q[1], expected, rtol=1e-12, atol=1e-16)
    s = math.tan(math.radians(src.slope)) / math.tan(math.radians(src.theta1))
    creep = src.velocity_scale * s / math.sqrt(1.0 - s * s)
    assert np.sum(np.abs(expected / h - creep) <= 0.1 * creep) >= 20


def test_generic_trbdf2_refuses_to_return_an_unconverged_stage():
    """The generic block-Newton (user sources) on the same cell as above, where its
    plain Newton cycles: it must stop the run with a message, not return a value
    whose stage residual is 1e-3 (cell 21 of the draw above: h = 0.0575 m,
    u = −0.053 m/s)."""
    src = PouliquenFriction(g=G, slope=22.0)
    rng = np.random.default_rng(1)
    h = rng.uniform(0.002, 0.2, 50)
    hu = h * rng.uniform(-1.5, 1.5, 50)
    with pytest.raises(NonFiniteStateError, match="did not converge"):
        tr_bdf2_step(src, np.array([h, hu]), np.zeros((0, 50)), np.zeros(50), 0.0, 0.01)


def test_pouliquen_analytic_derivative_matches_a_difference_quotient():
    """The analytic ∂ψ/∂m used by Newton equals a central difference (h = 1e-7·m)."""
    from clawlike.sources.pouliquen_trbdf2 import pouliquen_rhs

    src = PouliquenFriction(g=G, slope=20.0, theta1=21.0, theta2=33.0)
    theta = math.radians(src.slope)
    c = (G, math.sin(theta), math.cos(theta), math.tan(math.radians(21.0)),
         math.tan(math.radians(33.0)), src.velocity_scale)
    for h, u in ((0.01, 0.3), (0.1, -0.05), (0.02, 2e-3)):
        k = POULIQUEN_BETA / (src.L_d * src.d) * h * math.sqrt(G * h)
        m, step = h * u, 1e-7 * abs(h * u)
        plus = pouliquen_rhs(m + step, h, k, c)[0]
        minus = pouliquen_rhs(m - step, h, k, c)[0]
        psi, dpsi = pouliquen_rhs(m, h, k, c)
        assert psi == pytest.approx(
            src.rhs(np.array([[h], [m]]), None, np.zeros(1), 0.0)[1, 0], rel=1e-13)
        assert dpsi == pytest.approx((plus - minus) / (2 * step), rel=1e-5)


@pytest.mark.validation
@pytest.mark.parametrize("integrator", ["euler", "rk2", "trbdf2"])
def test_every_integrator_stops_a_coulomb_collapse(integrator):
    """On a horizontal bed (a = 0 ≤ f) each integrator's friction step is the exact
    Filippov update (test above), so the collapse comes to rest and the run stops
    itself, as with the exact integrator, at the same time to within 1 % (a few
    steps: round-off differences move the last cells' stopping step)."""
    common = dict(nx=200, frames=1, t_final=5.0)
    exact = clawlike.run("larrieu-collapse", integrator="exact", **common).summary
    other = clawlike.run("larrieu-collapse", integrator=integrator, **common).summary
    assert exact["static_time_s"] < 5.0
    assert other["t_final_s"] < 5.0
    assert other["static_time_s"] == pytest.approx(exact["static_time_s"], rel=1e-2)
    assert other["runout_m"] == pytest.approx(exact["runout_m"], rel=1e-2)
