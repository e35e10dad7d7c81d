"""Granular source terms (MODEL.md §3) against exact solutions and conservation laws.

Tolerances of 1e-12 to 1e-15 relative are round-off: each value is a handful of rounded
operations (or, over a loop of steps, a sum of that many) on O(1) numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest

import clawlike
from clawlike.boundaries import Periodic
from clawlike.problem import Problem, parameter
from clawlike.source_base import SourceContext, SourceTerm, advance_source
from clawlike.sources.granular import (
    CoulombFriction,
    PositivityClip,
    RainingColumn,
    Sedimentation,
    WedgeRemoval,
    lock_weights,
    wedge_profile,
)

G = 9.81
pytestmark = pytest.mark.validation


def context(h, hu=None, b=None, dx=1.0, lower=0.0, memory=None):
    h = np.asarray(h, dtype=float)
    n = h.size
    q = np.array([h, np.zeros(n) if hu is None else np.asarray(hu, dtype=float)])
    aux = np.array([np.zeros(n) if b is None else np.asarray(b, dtype=float)])
    x = lower + dx * (np.arange(n) + 0.5)
    return SourceContext(
        q, aux, x, dx, slice(0, n), {} if memory is None else memory, {"added": 0.0}
    )


# -- Coulomb friction and slope gravity -------------------------------------------------------
SLOPE, MU_STOPS, MU_SLIDES, U0 = 20.0, 0.6, 0.2, 1.5


def _accel(mu, slope=SLOPE):
    th = math.radians(slope)
    return G * (math.sin(th) - mu * math.cos(th))


def test_friction_decelerates_stops_at_exact_time_and_stays_at_rest():
    """du/dt = g(sinθ − μ cosθ) until t_stop = u0 / (g(μ cosθ − sinθ)), then u ≡ 0 (μ > tanθ).

    Exact solution; tolerance 1e-13 U0: round-off of <= 38 exact steps, a few ε each."""
    src = CoulombFriction(g=G, slope=SLOPE, mu=MU_STOPS)
    ctx = context(np.full(4, 0.3), np.full(4, 0.3 * U0))
    t_stop = -U0 / _accel(MU_STOPS)
    dt = t_stop / 37.5  # the stop falls inside a step
    t = 0.0
    while t + dt < t_stop:
        src.step_exact(ctx, t, dt)
        t += dt
        np.testing.assert_allclose(
            ctx.q[1] / ctx.q[0], U0 + _accel(MU_STOPS) * t, rtol=0, atol=1e-13 * U0
        )
    for _ in range(200):
        src.step_exact(ctx, t, dt)
        t += dt
        assert np.all(ctx.q[1] == 0.0)  # to the bit
    assert np.all(ctx.q[0] == 0.3)


def test_friction_accelerates_when_slope_exceeds_friction_angle():
    """μ < tanθ: u = u0 + g(sinθ − μ cosθ) t exactly (constant acceleration)."""
    src = CoulombFriction(g=G, slope=SLOPE, mu=MU_SLIDES)
    ctx = context(np.full(3, 0.2), np.zeros(3))
    for k in range(50):
        src.step_exact(ctx, k * 0.01, 0.01)
    np.testing.assert_allclose(ctx.q[1] / ctx.q[0], _accel(MU_SLIDES) * 0.5, rtol=1e-13)


def test_friction_rest_is_exact_below_friction_angle_and_dry_cells_have_no_velocity():
    """|g sinθ| ≤ μ g cosθ: a cell at rest stays exactly at rest; h ≤ h_dry gets hu = 0."""
    src = CoulombFriction(g=G, slope=SLOPE, mu=MU_STOPS)
    ctx = context([0.1, 1e-7], [0.0, 1e-7])
    src.step_exact(ctx, 0.0, 0.1)
    assert ctx.q[1].tolist() == [0.0, 0.0]


def test_friction_rhs_matches_exact_for_constant_acceleration():
    """With rk2 and the rhs, a sliding layer gets u0 + a t (exact for constant a)."""
    src = CoulombFriction(g=G, slope=SLOPE, mu=MU_SLIDES)
    ctx = context(np.full(3, 0.2), np.full(3, 0.2 * U0))
    for k in range(20):
        advance_source(src, ctx, 0.01 * k, 0.01, "rk2")
    np.testing.assert_allclose(ctx.q[1] / ctx.q[0], U0 + _accel(MU_SLIDES) * 0.2, rtol=1e-13)


@dataclass(frozen=True)
class SlidingLayer(Problem):
    """A uniform layer on a periodic slope: the hyperbolic part does nothing."""

    mu: float = parameter(MU_STOPS, units="1", help="Coulomb coefficient")
    defaults = {"solver": "hydrostatic-hll", "nx": 8, "frames": 1}

    def domain(self):
        return 0.0, 1.0

    def solver_parameters(self):
        return {"g": G * math.cos(math.radians(SLOPE)), "dry_tolerance": 1e-6}

    def initial_state(self, grid):
        h = np.full(grid.num_cells, 0.25)
        return np.array([h, h * U0]), np.zeros((1, grid.num_cells))

    def boundaries(self):
        return Periodic(), Periodic()

    def sources(self, settings):
        return [CoulombFriction(g=G, slope=SLOPE, mu=self.mu)]


@pytest.mark.parametrize("integrator", ["exact", "euler"])
def test_friction_in_a_whole_run(integrator):
    """Through Simulation: the layer's u follows the exact deceleration, then rests exactly
    (exact integrator) or, sliding (μ < tanθ), accelerates at g(sinθ − μ cosθ)."""
    t_stop = -U0 / _accel(MU_STOPS)
    half = clawlike.run(
        SlidingLayer(), t_final=0.5 * t_stop, dt_max=t_stop / 64, integrator=integrator
    )
    np.testing.assert_allclose(half.q[1] / half.q[0], 0.5 * U0, rtol=1e-12)
    slide = clawlike.run(
        SlidingLayer(mu=MU_SLIDES), t_final=0.4, dt_max=0.01, integrator=integrator
    )
    np.testing.assert_allclose(slide.q[1] / slide.q[0], U0 + _accel(MU_SLIDES) * 0.4, rtol=1e-12)
    if integrator == "exact":
        rest = clawlike.run(SlidingLayer(), t_final=4 * t_stop, dt_max=t_stop / 64)
        assert np.all(rest.q[1] == 0.0) and rest.summary["steps"] >= 200


# -- rain ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("momentum", [True, False])
def test_rain_volume_is_exact_and_stops_at_rain_time(momentum):
    """Rained volume = (h0 − h_i) x0 to 1e-12 on a grid where x0 is not a multiple of Δx;
    nothing rains after t_r = sqrt(2 (h0 − h_i)/g) (MODEL.md §3.2).

    Exact volume; tolerances: round-off of summing 40 cells over some 50 steps (1e-12
    relative), and of u = hu/h with both scaled by one factor (1e-13)."""
    dx, x0, depth = 0.007, 0.09, 0.621
    src = RainingColumn(lock_width=x0, rain_depth=depth, g=G, momentum=momentum)
    ctx = context(np.full(40, 0.01), np.full(40, 0.005), dx=dx)
    rng = np.random.default_rng(1)
    t = 0.0
    while t < 1.5 * src.rain_time:
        if src.is_idle(t, ctx.memory):
            assert t >= src.rain_time
            t += 0.01
            continue
        dt = float(rng.uniform(1e-3, 2e-2))
        src.step_exact(ctx, t, dt)
        t += dt
    volume = (ctx.q[0] - 0.01).sum() * dx
    assert volume == pytest.approx(depth * x0, rel=1e-12)
    assert ctx.budget["added"] == pytest.approx(depth * x0, rel=1e-12)
    assert np.all(ctx.q[0, 13:] == 0.01)  # the lock ends inside cell 12
    u = ctx.q[1] / ctx.q[0]
    if momentum:
        np.testing.assert_allclose(u, 0.5, rtol=1e-13)  # u unchanged
    else:
        assert np.all(ctx.q[1] == 0.005)  # hu unchanged


def test_lock_weights_cover_exactly_x0():
    """Σ w_i Δx = x0 for any grid (the partial cell is weighted by its covered fraction).

    Exact; tolerance: round-off of a sum of <= 16 weights times Δx (1e-13 relative)."""
    for n in (7, 50, 333):
        grid = clawlike.Grid(0.0, 2.0, n)
        lo, hi, w = lock_weights(grid.centers, grid.dx, 0.0, 0.09)
        assert w.sum() * grid.dx == pytest.approx(0.09, rel=1e-13)
        assert lo == 0


def _lock_weights_by_definition(centers, dx, start, width):
    """The covered fraction of each cell, one cell at a time (an independent reference)."""
    end = start + width
    fractions = [(min(c + 0.5 * dx, end) - max(c - 0.5 * dx, start)) / dx for c in centers]
    covered = [k for k, f in enumerate(fractions) if f > 0.0]
    lo, hi = covered[0], covered[-1] + 1
    return lo, hi, [min(max(f, 0.0), 1.0) for f in fractions[lo:hi]]


def test_lock_weights_remembered_for_a_grid_are_its_own_and_independent():
    """Asked again for the same grid (a build asks three times), the answer is the same
    (bitwise, and the per-cell definition's), and a caller's change to the weights it got
    does not reach the next caller; a writeable array of centres is never remembered."""
    grid = clawlike.Grid(0.0, 1.0, 333)
    first = lock_weights(grid.centers, grid.dx, 0.0, 0.09)
    lo, hi, reference = _lock_weights_by_definition(grid.centers, grid.dx, 0.0, 0.09)
    assert first[:2] == (lo, hi) and first[2].tolist() == reference
    first[2][:] = -1.0
    again = lock_weights(grid.centers, grid.dx, 0.0, 0.09)
    assert again[:2] == (lo, hi) and again[2].tolist() == reference
    assert again[2].flags.writeable  # as a fresh answer (kernels take it)
    again[2][:] = -1.0
    third = lock_weights(grid.centers, grid.dx, 0.0, 0.09)
    assert third[2].tolist() == reference
    other = lock_weights(grid.centers, grid.dx, 0.0, 0.2)  # another lock on the same grid
    assert other[2].sum() * grid.dx == pytest.approx(0.2, rel=1e-13)
    centers = np.array(grid.centers)  # writeable: it could change between two calls
    lock_weights(centers, grid.dx, 0.0, 0.09)
    centers -= 0.05  # the lock now starts inside the domain: other cells, other weights
    moved = lock_weights(centers, grid.dx, 0.0, 0.09)
    expected = _lock_weights_by_definition(centers, grid.dx, 0.0, 0.09)
    assert moved[:2] == expected[:2] and moved[2].tolist() == expected[2]
    base = np.array(grid.centers)  # a read-only view of an array changed in place
    view = base.view()
    view.flags.writeable = False
    lock_weights(view, grid.dx, 0.0, 0.09)
    base -= 0.05
    assert lock_weights(view, grid.dx, 0.0, 0.09)[:2] == expected[:2]
    listed = lock_weights(list(grid.centers), grid.dx, 0.0, 0.09)  # a list, as before
    assert listed[:2] == (lo, hi) and listed[2].tolist() == reference


# -- sedimentation ---------------------------------------------------------------------------
def test_sedimentation_moves_ls_dt_where_thick_and_keeps_h_nonnegative():
    """Thick cells lose exactly L_s Δt to b; thin ones lose all (never h < 0); h + b conserved;
    a remainder thinner than h_dry goes to the deposit; h ≤ h_dry is untouched (MODEL.md §3.3)."""
    ls, dt = 0.2, 1e-3
    h = np.array([0.1, 0.05, 1.5e-4, 2e-4 + 5e-7, 5e-7, 0.0])
    ctx = context(h, hu=h * 0.7, b=np.full(6, 0.01))
    Sedimentation(rate=ls, rate_fall=ls).step_exact(ctx, 0.0, dt)
    expected = np.array([0.1 - ls * dt, 0.05 - ls * dt, 0.0, 0.0, 5e-7, 0.0])
    np.testing.assert_allclose(ctx.q[0], expected, rtol=1e-14, atol=0)
    assert np.all(ctx.q[0] >= 0.0)
    np.testing.assert_allclose(ctx.q[0] + ctx.aux[0], h + 0.01, rtol=1e-15)
    np.testing.assert_allclose(ctx.q[1][:2] / ctx.q[0][:2], 0.7, rtol=1e-14)  # momentum on
    assert np.all(ctx.q[1][2:4] == 0.0)


def test_sedimentation_momentum_off_keeps_hu():
    """Exact: h = 0.1 − rate Δt = 0.1 − 0.2 · 1e-2 = 0.098 (a constant settling rate), hu
    untouched; tolerance: round-off of one product and difference (1e-14 relative)."""
    ctx = context([0.1], hu=[0.07])
    Sedimentation(rate=0.2, rate_fall=0.2, momentum=False).step_exact(ctx, 0.0, 1e-2)
    assert ctx.q[1, 0] == 0.07 and ctx.q[0, 0] == pytest.approx(0.098, rel=1e-14)


def test_two_stage_rate_integrates_exactly_across_rain_time():
    """L_s1 before t_r and L_s after: ∫ over a step straddling t_r is exact."""
    src = Sedimentation(rate=0.175, rate_fall=0.35, fall_time=0.3)
    assert src.depth_lost(0.1, 0.01) == pytest.approx(0.35 * 0.01, rel=1e-14)
    assert src.depth_lost(0.29, 0.02) == pytest.approx(0.35 * 0.01 + 0.175 * 0.01, rel=1e-12)
    assert src.depth_lost(0.4, 0.01) == pytest.approx(0.175 * 0.01, rel=1e-14)


# -- static wedge ----------------------------------------------------------------------------
X0, THETA_W = 0.09, 61.0
H_C = X0 * math.tan(math.radians(THETA_W))


def _column(dx=1e-3, n=400, wall_height=H_C, length=0.3):
    x = dx * (np.arange(n) + 0.5)
    h = np.where(x < length, wall_height * (1.0 - x / length) + 0.01, 0.0)
    return context(h, hu=0.4 * h, dx=dx)


def test_wedge_not_triggered_below_critical_height():
    """h(cell 0) < h_c = x0 tanθ_w: nothing happens (a short column never removes a wedge)."""
    src = WedgeRemoval(lock_width=X0, angle=THETA_W, shape="straight")
    ctx = _column(wall_height=0.95 * H_C - 0.01)
    before = ctx.q.copy()
    src.apply(ctx, 0.0, 1e-3)
    assert np.array_equal(ctx.q, before) and ctx.memory.get("wedge_time") is None


@pytest.mark.parametrize("momentum", [True, False])
def test_straight_wedge_matches_formula_and_triggers_once(momentum):
    """W_s = (x0 − x) tanθ_w on [0, x0], moved from h to b at t_w = t + Δt; with the wedge
    momentum on u is unchanged (hu scaled by (h − W)/h), off hu is unchanged, so the layer
    left on the wedge is faster by the factor h/(h − W) (MODEL.md §3.5). Tolerances: round-off
    of one product or quotient (1e-13 relative)."""
    src = WedgeRemoval(lock_width=X0, angle=THETA_W, shape="straight", momentum=momentum)
    ctx = _column(wall_height=H_C)
    ctx.memory.update(src.initial_memory())
    h0, hu0 = ctx.q[0].copy(), ctx.q[1].copy()
    src.step_exact(ctx, 0.5, 1e-3)
    wedge = np.clip((X0 - ctx.x) * math.tan(math.radians(THETA_W)), 0.0, None)
    np.testing.assert_allclose(ctx.aux[0], np.minimum(wedge, h0), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(ctx.q[0] + ctx.aux[0], h0, rtol=1e-15)
    wet = ctx.q[0] > 1e-6  # h_dry: drier cells carry no velocity
    assert (wedge[wet] > 0.0).sum() >= 50  # cells on the wedge keep a layer
    expected_u = 0.4 if momentum else 0.4 * h0[wet] / ctx.q[0][wet]
    np.testing.assert_allclose(ctx.q[1][wet] / ctx.q[0][wet], expected_u, rtol=1e-13)
    if not momentum:
        np.testing.assert_array_equal(ctx.q[1][wet], hu0[wet])
    assert ctx.memory["wedge_time"] == 0.501
    assert src.is_idle(0.6, ctx.memory)


def test_curved_wedge_matches_formula_and_is_limited_by_what_cells_hold():
    """Curved wedge to the flow front x_wf = x_f(t_w) (MODEL.md §3.4, §5); moved = min(W_s, h).

    Exact formula evaluated here; tolerances: round-off of the same formula in another
    order of operations (tan, products: 1e-13 relative, 1e-15 absolute at the wedge's end)."""
    src = WedgeRemoval(lock_width=X0, angle=THETA_W, shape="curved", curvature=0.25)
    ctx = _column(wall_height=H_C)
    ctx.q[0, 150:250] = 0.005  # thinner than the wedge there
    h0 = ctx.q[0].copy()
    src.apply(ctx, 0.0, 1e-3)
    x_wf = 0.3  # the column profile is > h_front up to x = 0.3 (cell edge)
    assert ctx.memory["wedge_front"] == pytest.approx(x_wf, rel=1e-12)
    theta0 = math.atan(H_C / x_wf)
    angle = theta0 - (theta0 - 0.25 * theta0) * ctx.x / x_wf
    wedge = np.where(ctx.x <= x_wf, (x_wf - ctx.x) * np.tan(angle), 0.0)
    np.testing.assert_allclose(ctx.aux[0], np.minimum(wedge, h0), rtol=1e-13, atol=1e-15)
    assert np.all(ctx.q[0] >= 0.0)
    assert (wedge > h0).any()  # the limit was exercised
    np.testing.assert_allclose(wedge_profile(np.array([0.0]), H_C, x_wf, 0.25), [H_C], rtol=1e-14)


def test_sedimentation_with_wedge_waits_for_the_wedge():
    """With a wedge, sedimentation starts right after the removal (MODEL.md §3.3)."""
    wedge = WedgeRemoval(lock_width=X0, angle=THETA_W, shape="straight")
    src = Sedimentation(rate=0.2, rate_fall=0.2, wedge=wedge)
    ctx = _column(wall_height=0.5 * H_C)
    ctx.memory.update(src.initial_memory())
    src.step_exact(ctx, 0.0, 1e-3)
    assert np.all(ctx.aux[0] == 0.0)  # below h_c: no wedge, no sedimentation
    ctx.q[0, 0] = H_C
    src.step_exact(ctx, 1e-3, 1e-3)  # wedge now, sedimentation not yet
    deposit = ctx.aux[0].copy()
    assert ctx.memory["wedge_time"] == 2e-3
    assert deposit[0] == pytest.approx((X0 - ctx.x[0]) * math.tan(math.radians(THETA_W)), rel=1e-13)
    thick = ctx.q[0] > 0.01
    h_before = ctx.q[0].copy()
    src.step_exact(ctx, 2e-3, 1e-3)
    # L_s Δt = 2e-4 m as a difference of O(0.1) m depths: round-off of ~1e-16·0.1/2e-4
    np.testing.assert_allclose(h_before[thick] - ctx.q[0][thick], 2e-4, rtol=1e-9)


def test_positivity_clip_counts_what_it_adds():
    """Exact: the clip adds (2e-7 + 1e-7) · Δx = 1.5e-7 m²; round-off of a sum (1e-12)."""
    ctx = context([0.1, -2e-7, -1e-7, 0.0], hu=[0.0, 1e-8, 0.0, 0.0], dx=0.5)
    PositivityClip().step_exact(ctx, 0.0, 1.0)
    assert ctx.q[0].tolist() == [0.1, 0.0, 0.0, 0.0] and ctx.q[1, 1] == 0.0
    assert ctx.budget["clipped"] == pytest.approx(1.5e-7, rel=1e-12)


# -- TR-BDF2 -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class StiffRelaxation(SourceTerm):
    """q' = −λ (q − cos t): exact q = (λ² cos t + λ sin t)/(λ² + 1) + C e^{−λt}."""

    changes: ClassVar[tuple[str, ...]] = ("q",)
    has_rhs: ClassVar[bool] = True
    lam: float = 1e4

    def rhs(self, q, aux, x, t):
        return -self.lam * (q - math.cos(t))

    def exact(self, t):
        lam = self.lam
        return (lam * lam * math.cos(t) + lam * math.sin(t)) / (lam * lam + 1.0)


def _trbdf2_error(steps, src):
    t, dt = 0.0, 1.0 / steps
    ctx = SourceContext(
        np.array([[src.exact(0.0)]]), np.zeros((0, 1)), np.zeros(1), 1.0, slice(0, 1)
    )
    for k in range(steps):
        advance_source(src, ctx, k * dt, dt, "trbdf2")
        t += dt
    return abs(ctx.q[0, 0] - src.exact(1.0))


@pytest.mark.regression
def test_trbdf2_second_order_on_stiff_relaxation():
    """Errors of TR-BDF2 fall by ≈ 4 per halving of Δt on a stiff problem (λΔt ≫ 1)
    (LeVeque 2007 §8.5: L-stable, second order): observed rates > 1.8 (2.0 measured);
    the finest error is a regression value."""
    src = StiffRelaxation(lam=1e4)
    errors = [_trbdf2_error(n, src) for n in (10, 20, 40, 80)]
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.8), (errors, rates)
    # regression value recorded at commit 03689eb
    assert errors[-1] == pytest.approx(8.732385925469544e-10, rel=1e-6)
