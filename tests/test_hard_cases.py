"""Hard cases on a flat bed (issue #9 item 8), for every shallow-water solver at orders 1 and 2.

Dam breaks onto a dry bed (Ritter), onto 1e-8, at depth ratios 1000 and 1e6, a
double rarefaction to vacuum and a transonic rarefaction, each against its exact
Riemann solution (clawlike.exact: Ritter 1892, Stoker 1957, Toro 2001 ch. 5).
Also the older stability cases of issue #5 (Burgers, the CFL rejection, the
granular hard cases). The bed cases are in test_hard_cases_bed.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_hard_cases_tools import (
    DRY_TOLERANCE,
    SHALLOW_WATER_SOLVERS,
    mass,
    relative_l1,
    simulate,
    solver_order_params,
)

import clawlike
from clawlike.exact import dam_break_middle_state

#: Ritter's dam break, g = 1, h_l = 1 on [-5, 5], dam at 0, t = 1: the fan spans
#: [-√(g h_l) t, 2 √(g h_l) t] = [-1, 2] and h = (2 − x/t)² / 9 in it (Ritter 1892).
RITTER = {"h_left": 1.0, "g": 1.0, "x_dam": 0.0, "t_final": 1.0, "frames": 4}

#: Defects of today's solvers (issue #9): none left on a flat bed. The fwave and roe defects
#: of the issue (no entropy fix, dry fronts, vacuum) were fixed by the riemann branch; hlle
#: and augmented smeared the sonic point of the Ritter fan (h(0) 2.2 % and 2.8 % high at 800
#: cells) until they took Godunov's flux at the sonic state of transonic rarefactions (branch
#: wetdry, common.sonic_fluctuations); hydrostatic-hll (2.2 %, order ~0.8) takes it on a flat
#: bed since branch sonic (hydrostatic_hll.hydrostatic_interface: 0.26 %).


def dam_height(result, x_dam: float = 0.0) -> float:
    """Mean of the two cells beside the dam [m] (a two-cell mean hides an expansion shock)."""
    x = result.grid.centers
    right = int(np.searchsorted(x, x_dam))
    return float(0.5 * (result.q[0, right - 1] + result.q[0, right]))


def largest_jump(result, lo: float, hi: float) -> float:
    """Largest |h_{i+1} − h_i| between neighbours both inside (lo, hi) [m]."""
    x = result.grid.centers
    inside = (x > lo) & (x < hi)
    h = result.q[0, inside]
    return float(np.abs(np.diff(h)).max())


def front(result, threshold: float) -> float:
    """Right edge of the last cell with h > threshold [m]."""
    wet = np.flatnonzero(result.q[0] > threshold)
    return float(result.grid.edges[wet[-1] + 1])


# -- Ritter: dry bed ------------------------------------------------------------------------
RITTER_KNOWN: dict = {}


@pytest.mark.parametrize(("solver", "order"), solver_order_params(RITTER_KNOWN))
def test_ritter_dam_break(solver, order):
    """h at the dam = 4 h_l / 9 within 1 % at 800 cells (Ritter); the largest jump inside
    the fan shrinks with Δx (no expansion shock); the front converges; h >= 0; mass exact."""
    runs = {nx: simulate("dam-break", h_right=0.0, nx=nx, solver=solver, order=order,
                         **RITTER) for nx in (200, 800)}
    for _, result in runs.values():
        assert result.frames_q[:, 0].min() >= 0.0
        # the flow reaches neither end by t = 1 (fan in [-1, 2]): nothing leaves
        np.testing.assert_allclose(mass(result), mass(result)[0], rtol=1e-12)
    coarse, fine = runs[200][1], runs[800][1]
    np.testing.assert_allclose(dam_height(fine), 4.0 / 9.0, rtol=0.01)
    # inside the fan h' = -2(2 - x)/9, so a jump is O(Δx): a quarter of it at 4x the cells
    assert largest_jump(fine, -0.8, 1.8) < 0.5 * largest_jump(coarse, -0.8, 1.8)
    # where h = 1e-3 m: x = 2 - 3 √1e-3 t (Ritter's profile)
    exact_front = 2.0 - 3.0 * math.sqrt(1e-3)
    assert abs(front(fine, 1e-3) - exact_front) < abs(front(coarse, 1e-3) - exact_front)


# -- acceptance: `clawlike run dam-break --set h_right=0` at 800 and 3200 cells -----------------
ACCEPTANCE_KNOWN: dict = {}


def _default_dry_dam_break(solver, order, nx):
    """The command's defaults (h_l = 3, g = 1, [-5, 5], t = 2): ends with h >= 0 throughout."""
    _, result = simulate("dam-break", h_right=0.0, nx=nx, solver=solver, order=order)
    assert np.isfinite(result.frames_q).all()
    # exact: a depth is never negative (positivity of the scheme; 0, no tolerance)
    assert result.frames_q[:, 0].min() >= 0.0


@pytest.mark.parametrize(("solver", "order"), solver_order_params(ACCEPTANCE_KNOWN))
def test_dry_dam_break_command_at_800_cells(solver, order):
    _default_dry_dam_break(solver, order, 800)


@pytest.mark.parametrize(("solver", "order"), solver_order_params(ACCEPTANCE_KNOWN))
def test_dry_dam_break_command_at_3200_cells(solver, order):
    _default_dry_dam_break(solver, order, 3200)


# -- dam breaks onto thin layers -------------------------------------------------------------
THIN_KNOWN = RITTER_KNOWN


def _thin_layer_dam_break(solver, order, h_right, sizes):
    """Stoker's dam break onto h_right: finite, h >= -dry_tolerance, mass exact, h at the dam
    = the exact one within 1 % on the finest grid, L1 error falling with Δx."""
    errors = []
    for nx in sizes:
        sim, result = simulate("dam-break", h_right=h_right, nx=nx, solver=solver,
                               order=order, **RITTER)
        assert result.frames_q[:, 0].min() >= -DRY_TOLERANCE
        np.testing.assert_allclose(mass(result), mass(result)[0], rtol=1e-12)
        errors.append(relative_l1(sim, result))
    exact = sim.problem.exact_solution(np.array([RITTER["x_dam"]]), result.t)[0, 0]
    np.testing.assert_allclose(dam_height(result), exact, rtol=0.01)
    assert errors[-1] < errors[0]


@pytest.mark.parametrize(("solver", "order"), solver_order_params(THIN_KNOWN))
def test_dam_break_depth_ratio_1e3(solver, order):
    """h_l / h_r = 1000 (the middle state is supercritical: h(0) = 4/9 exactly)."""
    _thin_layer_dam_break(solver, order, 1e-3, (200, 400, 800))


@pytest.mark.parametrize(("solver", "order"), solver_order_params(THIN_KNOWN))
def test_dam_break_depth_ratio_1e6(solver, order):
    """h_l / h_r = 1e6 (h_r at the dry tolerance; h(0) = 4/9 exactly)."""
    _thin_layer_dam_break(solver, order, 1e-6, (200, 400, 800))


@pytest.mark.parametrize(("solver", "order"), solver_order_params({}))
def test_dam_break_onto_1e_minus_8_at_3200_cells(solver, order):
    _thin_layer_dam_break(solver, order, 1e-8, (800, 3200))


@pytest.mark.parametrize("limiter", ["minmod", "vanleer", "mc"])
@pytest.mark.parametrize("solver", SHALLOW_WATER_SOLVERS)
def test_strong_shock_depth_ratio_1000(solver, limiter):
    """h_l / h_r = 1000 (h_l = 1000, h_r = 1): the plateau has the exact middle depth (Stoker).

    At second order the correction fluxes are withdrawn around any cell they
    would empty, so even the non-positive first-order solvers stay positive here.
    """
    h_mid, u_mid = dam_break_middle_state(1000.0, 1.0, 1.0)
    t_final = 0.05
    _, result = simulate("dam-break", h_left=1000.0, h_right=1.0, nx=1000, t_final=t_final,
                         solver=solver, limiter=limiter, frames=1)
    assert result.frames_q[:, 0].min() >= 0.0
    np.testing.assert_allclose(mass(result), mass(result)[0], rtol=1e-12)
    fan_tail = (u_mid - math.sqrt(h_mid)) * t_final
    shock = h_mid * u_mid / (h_mid - 1.0) * t_final
    x = result.grid.centers
    plateau = (x > fan_tail + 0.25 * (shock - fan_tail)) & (x < shock - 0.25 * (shock - fan_tail))
    assert plateau.sum() >= 5
    np.testing.assert_allclose(result.q[0, plateau], h_mid, rtol=0.03)


# -- double rarefaction to vacuum -----------------------------------------------------------
#: h = 1, u = ∓3, g = 1: u_r − u_l = 6 > 2 (c_l + c_r) = 4, so a vacuum opens in
#: |x| < (u_r − 2 c_r) t (Toro 2001 §5.4). At t = 0.4 the fans' tails are at ±1.6 m, inside.
VACUUM = {"h_left": 1.0, "u_left": -3.0, "h_right": 1.0, "u_right": 3.0, "g": 1.0,
          "half_width": 2.0, "t_final": 0.4, "frames": 4}


@pytest.mark.parametrize(("solver", "order"), solver_order_params({}))
def test_double_rarefaction_to_vacuum(solver, order):
    """Finite, h >= 0 within the dry tolerance, mass budget = outflow 2 h u t, L1 error falls."""
    errors = []
    for nx in (200, 800):
        sim, result = simulate("shallow-riemann", nx=nx, solver=solver, order=order, **VACUUM)
        assert result.frames_q[:, 0].min() >= -DRY_TOLERANCE
        outflow = 2 * 1.0 * 3.0 * result.times  # h u through each end while the states hold
        # conservation: the budget is exact; rtol 1e-12 is the round-off of summing the cells'
        # masses and the steps' boundary fluxes (a few hundred terms of size 1)
        np.testing.assert_allclose(mass(result), mass(result)[0] - outflow, rtol=1e-12)
        errors.append(relative_l1(sim, result))
    assert errors[1] < errors[0]


@pytest.mark.parametrize(("solver", "order"), solver_order_params({}))
def test_double_rarefaction_near_vacuum(solver, order):
    """u = ∓1.9 with c = 1: the exact middle depth is ((2c − 1.9)/2)²/g = 0.0025 m."""
    errors = []
    for nx in (400, 1600):
        sim, result = simulate("shallow-riemann", solver=solver, order=order, nx=nx, frames=1)
        assert result.frames_q[:, 0].min() >= -DRY_TOLERANCE
        # the outer states (h = 1, u = ±1.9) leave through both ends at a flux of h u each
        outflow = 2 * 1.0 * 1.9 * result.t
        np.testing.assert_allclose(mass(result)[-1], mass(result)[0] - outflow, rtol=1e-12)
        errors.append(relative_l1(sim, result))
    assert errors[1] < errors[0]
    # the centre's depth against h* = 0.0025 m: tests/test_near_vacuum.py


# -- transonic rarefaction ------------------------------------------------------------------
#: A pure 1-rarefaction (u + 2c constant) from h = 1, u = 0.5 (u − c = −0.5) to h = 0.3,
#: u = 2.5 − 2√0.3 (u − c = 0.857): the sonic point u = c sits at x = 0 (Toro 2001 §5.3).
TRANSONIC = {"h_left": 1.0, "u_left": 0.5, "h_right": 0.3, "u_right": 2.5 - 2.0 * math.sqrt(0.3),
             "g": 1.0, "half_width": 2.0, "t_final": 0.5, "frames": 1}


@pytest.mark.parametrize(("solver", "order"), solver_order_params({}))
def test_transonic_rarefaction_has_no_expansion_shock(solver, order):
    """The jump at the sonic point shrinks with Δx (an expansion shock keeps an O(1) jump);
    L1 error falls with Δx."""
    runs = {nx: simulate("shallow-riemann", nx=nx, solver=solver, order=order, **TRANSONIC)
            for nx in (200, 800)}
    coarse, fine = runs[200][1], runs[800][1]
    # in the fan c = (u_l + 2 c_l - x/t)/3, so h' = -2c/(3 g t) = -1.11 at the sonic point:
    # a jump of O(Δx), a quarter of it at 4x the cells
    assert largest_jump(fine, -0.1, 0.1) < 0.5 * largest_jump(coarse, -0.1, 0.1)
    assert relative_l1(*runs[800]) < relative_l1(*runs[200])


# -- issue #5's stability cases -------------------------------------------------------------
def test_burgers_transonic_rarefaction_is_not_a_shock():
    """q_l = −1 < 0 < q_r = 1: the entropy solution is continuous (no jump left at x = 0)."""
    result = clawlike.run("burgers", q_left=-1.0, q_right=1.0, nx=400, frames=1)
    assert np.all(np.isfinite(result.q))
    jumps = np.abs(np.diff(result.q[0]))
    # exact solution q = x/t in the fan: Δx/t = 0.005/0.5 = 0.01 between cells; 0.05 allows
    # the smeared fan edges and is 40 times below the jump of 2 of the entropy-violating shock
    assert jumps.max() < 0.05  # a stationary entropy-violating shock would jump by 2


def test_cfl_above_the_stable_bound_is_rejected_and_retaken():
    """A first step 50x too long is refused; the result matches a normal run's accuracy."""
    normal = clawlike.simulation("dam-break", nx=400, frames=1)
    normal_result = normal.run()
    stable = normal._initial_dt() / normal.settings.cfl
    bold = clawlike.simulation("dam-break", nx=400, frames=1, dt_initial=50 * stable)
    result = bold.run()
    # exact: the 50x step violates the CFL bound, so it is refused
    assert bold.rejected >= 1
    exact = bold.problem.cell_average_exact(bold.grid, result.t)[0]
    err = np.abs(result.q[0] - exact).sum()
    err_normal = np.abs(normal_result.q[0] - exact).sum()
    # the retaken run is the normal run up to the dt sequence: its L1 error against the exact
    # (Stoker/Ritter) cell averages may differ by a few % from the different first steps
    assert err <= 1.05 * err_normal


# -- granular hard cases -----------------------------------------------------------------------
COARSE = {"dx": 4e-3}


def collapse(**values):
    sim = clawlike.simulation("sedimenting-collapse", **{**COARSE, **values})
    result = sim.run()
    assert np.all(np.isfinite(result.frames_q))
    # exact: depths stay non-negative (positivity)
    assert result.frames_q[:, 0].min() >= 0.0
    assert result.summary["min_h_m"] >= 0.0
    # conservation law: the budget (held + deposited + out) closes to round-off, ~steps·eps
    # on O(1) sums (about 1e-13 measured), so 1e-12 is a round-off bound, not a fit
    assert abs(result.summary["mass_error_rel"]) < 1e-12
    return sim, result


def test_low_column_a_half_never_removes_a_wedge():
    """a = 0.5 < tan 61° = 1.80: the flow at the wall never reaches h_c (MODEL.md §3.4)."""
    sim, result = collapse(a=0.5)
    assert result.summary["wedge_time_s"] is None or math.isnan(result.summary["wedge_time_s"])
    assert result.t < sim.settings.t_final  # stopped by itself


def test_tall_column_a_30():
    """a = 30 runs out much further than a = 7 (lab law: (x∞ − x0)/x0 ∝ a^(2/3))."""
    _, tall = collapse(a=30.0, length=6.0)
    _, default = collapse()
    # lab law (Lube et al. 2004): (x∞ − x0)/x0 = 1.9 a^(2/3) puts the a = 30 / a = 7 run-out
    # ratio at 2.43; the model gives 2.39 (1.908/0.8, pinned in test_granular_problems.py);
    # the bound 2 is below both
    assert tall.summary["runout_m"] > 2.0 * default.summary["runout_m"]


def test_friction_extremes_order_the_runout():
    """μ = 0 (no friction term at all) runs furthest, μ = 2 least."""
    _, frictionless = collapse(mu=0.0, length=4.0)
    _, default = collapse()
    _, sticky = collapse(mu=2.0)
    assert (frictionless.summary["runout_m"] > default.summary["runout_m"]
            > sticky.summary["runout_m"])


def test_steep_slope_35_degrees():
    """tan 35° = 0.70 > μ = 0.4: the layer accelerates, so it runs further than on the flat."""
    _, steep = collapse(theta=35.0, length=6.0)
    _, flat = collapse()
    assert steep.summary["runout_m"] > flat.summary["runout_m"]


def test_wedge_removal_on_a_coarse_grid():
    """Δx = 1 cm (9 cells under the column): the wedge still triggers, mass still closes."""
    sim, result = collapse(dx=0.01)
    # exact: the wedge is removed at some t > 0
    assert result.summary["wedge_time_s"] > 0.0
    assert result.summary["wedge_time_s"] < result.summary["rain_time_s"]


def test_material_leaving_the_channel_is_counted_in_the_budget():
    """No friction, no sedimentation: the layer flows out of the 2 m channel. The outflow
    through the open end closes the mass budget, and the run-out is flagged a lower bound.
    Δx = 1 cm: none of the three checks depends on the grid (the budget closes to round-off
    at any Δx), and it runs 6x faster than at 4 mm."""
    sim = clawlike.simulation("sedimenting-collapse", mu=0.0, Ls=0.0, wedge="none", dx=1e-2,
                              t_final=2.0)
    result = sim.run()
    assert result.summary["outflow_m2"] > 0.0
    assert result.summary["reached_channel_end"] is True
    assert abs(result.summary["mass_error_rel"]) < 1e-12


def test_sedimentation_only_while_falling_still_stops():
    """Ls = 0 after t_r (Ls_fall = 0.35 before): friction stops the layer, and the run ends."""
    sim, result = collapse(Ls=0.0, Ls_fall=0.35)
    static = result.summary["static_time_s"]
    assert static is not None and math.isfinite(static)
    assert static < sim.settings.t_final and result.t < sim.settings.t_final
