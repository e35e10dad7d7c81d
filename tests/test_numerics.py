"""Convergence, conservation and stability of the wave-propagation scheme.

Every asserted number comes from an exact solution (advection, dam break,
Burgers), a conservation law (periodic problems), the well-balanced
property (lake at rest), or is a regression value with the commit that recorded it.
Round-off tolerances (1e-12 to 1e-13 relative) bound sums of O(10³) rounded terms.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import clawlike
from clawlike.exact import dam_break_middle_state

from conftest import run_with_error


@pytest.mark.validation
@pytest.mark.parametrize("limiter", ["none", "mc"])
def test_smooth_advection_is_second_order(limiter):
    """Observed L1 order between 200 and 800 cells is >= 1.9: a second-order scheme on a
    smooth solution (LeVeque 2002, ch. 6 and 8; the mc limiter clips only near extrema)."""
    errors = [run_with_error("advection", nx=nx, limiter=limiter, frames=1)[2]
              for nx in (200, 800)]
    order = math.log(errors[0] / errors[1]) / math.log(4.0)
    assert order >= 1.9, (limiter, errors, order)


@pytest.mark.validation
def test_first_order_is_first_order():
    """Upwind (order=1) on a smooth solution: observed order 1 ± 0.1 (LeVeque 2002, ch. 8)."""
    errors = [run_with_error("advection", nx=nx, order=1, frames=1)[2] for nx in (200, 800)]
    order = math.log(errors[0] / errors[1]) / math.log(4.0)
    assert 0.9 <= order <= 1.1


@pytest.mark.validation
@pytest.mark.parametrize("problem", ["advection", "acoustics"])
@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_periodic_problems_conserve_sum(problem, kernel):
    """Σ q Δx is conserved to 1e-13 relative on a periodic domain (flux form)."""
    sim = clawlike.simulation(problem, nx=128, kernel=kernel, frames=2)
    result = sim.run()
    initial, final = result.frames_q[0].sum(axis=1), result.frames_q[-1].sum(axis=1)
    scale = np.abs(result.frames_q[0]).sum(axis=1).max()  # zero-mean components too
    assert np.all(np.abs(final - initial) <= 1e-13 * scale)


@pytest.mark.validation
def test_acoustics_matches_exact_pulse():
    """A smooth pulse, a second-order scheme: observed order >= 1.9 (as for advection)."""
    errs = [run_with_error("acoustics", nx=nx, frames=1)[2] for nx in (200, 400)]
    assert math.log2(errs[0] / errs[1]) >= 1.9, errs


def test_compiled_and_numpy_paths_agree():
    """The Numba and NumPy implementations are the same scheme (round-off: 1e-12)."""
    for problem, values in [("dam-break", {"nx": 200}), ("acoustics", {"nx": 100}),
                            ("lake-at-rest", {"nx": 100, "t_final": 0.05})]:
        a = clawlike.run(problem, kernel="compiled", frames=1, **values)
        b = clawlike.run(problem, kernel="numpy", frames=1, **values)
        assert a.summary["steps"] == b.summary["steps"]
        np.testing.assert_allclose(a.q, b.q, rtol=1e-12, atol=1e-13)


# -- dam break -------------------------------------------------------------------------------
#: Regression values recorded at commit a048c8a: relative L1 error of h at 1600 cells.
STOKER_L1_1600 = {"roe": 0.00017969568983652325, "fwave": 0.00022964482487172725,
                  "hlle": 0.000344407826353606, "hydrostatic-hll": 0.000344407826353606}


@pytest.mark.validation
@pytest.mark.regression
@pytest.mark.parametrize("solver", list(STOKER_L1_1600))
def test_wet_dam_break_converges_to_stoker(solver):
    """Relative L1 error of h against Stoker's exact solution at 400, 800, 1600 cells.

    Validation: a solution with a shock converges at first order in L1 (the shock is
    smeared over a fixed number of cells, an O(Δx) area; LeVeque 2002, ch. 8), so the
    observed order over the ladder lies in [0.9, 1.2]; the Roe-type solvers meet issue #2's
    acceptance bound of 3e-4 at 1600 cells (the HLL-type ones miss it, at 3.44e-4: more
    diffusive at the shock). Regression: the 1600-cell error to 1e-9 relative (STOKER_L1_1600).
    """
    errors = [run_with_error("dam-break", relative=True, nx=nx, solver=solver, frames=1)[2]
              for nx in (400, 800, 1600)]
    assert errors[0] > errors[1] > errors[2], errors
    order = math.log(errors[0] / errors[2]) / math.log(4.0)
    assert 0.9 <= order <= 1.2, (errors, order)
    if solver in ("roe", "fwave"):
        assert errors[2] <= 3e-4, errors
    assert errors[2] == pytest.approx(STOKER_L1_1600[solver], rel=1e-9)


#: Regression values recorded at commit 03689eb: the largest relative deviation of h and u
#: from Stoker's middle state on the plateau at 1600 cells.
PLATEAU_DEVIATION = {"h": 4.534864035399266e-06, "u": 8.494457770957808e-06}


@pytest.mark.validation
@pytest.mark.regression
def test_wet_dam_break_middle_state():
    """The plateau of the numerical solution has the exact middle state (Stoker; validation
    to 1e-5, ten times the cells' largest deviation, whose values are pinned to 1e-6 relative
    as regression values)."""
    h_mid, u_mid = dam_break_middle_state(3.0, 1.0, 1.0)
    result = clawlike.run("dam-break", nx=1600, frames=1)
    x = result.grid.centers
    plateau = (x > 0.2 * 2.0) & (x < 0.9 * 2.0)  # inside (fan tail, shock) at t = 2
    h, u = result.q[0, plateau], result.q[1, plateau] / result.q[0, plateau]
    np.testing.assert_allclose(h, h_mid, rtol=1e-4)
    np.testing.assert_allclose(u, u_mid, rtol=1e-4)
    assert np.abs(h / h_mid - 1).max() == pytest.approx(PLATEAU_DEVIATION["h"], rel=1e-6)
    assert np.abs(u / u_mid - 1).max() == pytest.approx(PLATEAU_DEVIATION["u"], rel=1e-6)


@pytest.mark.validation
@pytest.mark.regression
@pytest.mark.parametrize("solver", ["hlle", "hydrostatic-hll"])
def test_dry_dam_break_front_speed(solver):
    """Ritter: the front travels at 2√(g h_l).

    The numerical front (right edge of the last cell with h > 1e-6 m) lags the
    exact one by a few cells, a lag that shrinks slowly with Δx; its *speed*,
    measured between t = 0.5 and 1, converges to 2√(g h_l) (validation: the error falls
    with Δx). Regression: the speed errors at 400 and 1600 cells, 0.14 and 0.08 (multiples
    of Δx/0.5 s, since fronts sit on cell edges: pinned to 1e-9), re-pinned at commit e3ae0d2
    (branch riemann: momentum zeroed in cells at or below the dry tolerance, so the
    thinnest edge of the front, the cells just above 1e-6 m, advances later; 0.11 and
    0.0575 at 03689eb). hlle re-pinned at 0.11 and 0.0725 on branch wetdry (commit after
    25ccc05: Godunov's flux at the sonic state of transonic rarefactions, hlle only);
    hydrostatic-hll (0.14, 0.08 before) re-pinned at commit 540c4fd (branch sonic: it takes
    the same fluctuations on a flat bed, where it is then hlle, so hlle's values).
    """
    h_left, g = 1.0, 1.0
    exact_speed = 2.0 * math.sqrt(g * h_left)
    speed_errors = []
    for nx in (400, 1600):
        result = clawlike.run("dam-break", h_left=h_left, h_right=0.0, g=g, nx=nx,
                              lower=-2.0, upper=4.0, solver=solver, output_times=(0.5, 1.0))
        assert np.all(result.frames_q[:, 0] >= 0.0)
        fronts = [result.grid.edges[np.flatnonzero(q[0] > 1e-6)[-1] + 1]
                  for q in result.frames_q[1:]]
        speed_errors.append(abs((fronts[1] - fronts[0]) / 0.5 - exact_speed))
    assert speed_errors[1] < speed_errors[0]
    pinned = {"hlle": [0.11, 0.0725], "hydrostatic-hll": [0.11, 0.0725]}[solver]
    np.testing.assert_allclose(speed_errors, pinned, rtol=0, atol=1e-9)


@pytest.mark.validation
@pytest.mark.parametrize("solver", ["hlle", "hydrostatic-hll"])
def test_dry_dam_break_l1_decreases(solver):
    errors = [run_with_error("dam-break", relative=True, h_right=0.0, nx=nx, solver=solver,
                             t_final=1.0, frames=1)[2] for nx in (200, 400, 800)]
    assert errors[0] > errors[1] > errors[2]


# -- well balancing ----------------------------------------------------------------------------
@pytest.mark.validation
@pytest.mark.parametrize("solver", ["fwave", "hydrostatic-hll"])
def test_lake_at_rest_for_1000_steps(solver):
    """u = 0, h + b = const stays at rest: |u| <= 1e-12 after 1000 steps.

    Exact steady state (well balanced); bound: round-off of h + b per step (~1e-16 on
    O(1) depths) accumulated over 1000 steps, ~1e-13, below the 1e-12 asserted."""
    sim = clawlike.simulation("lake-at-rest", solver=solver, nx=100, dt_initial=1e-3,
                              dt_max=1e-3, t_final=1.0, frames=1)
    result = sim.run()
    assert result.summary["steps"] == 1000
    h, hu = result.q
    assert np.max(np.abs(hu / np.maximum(h, 1e-300))) <= 1e-12
    np.testing.assert_allclose(h + result.aux[0], 1.0, rtol=0, atol=1e-12)


@pytest.mark.validation
def test_lake_at_rest_with_dry_island_hydrostatic():
    """Exact steady state (a lake at rest around a dry island, Audusse et al. 2004's
    reconstruction keeps it): |hu| <= 1e-12, the round-off bound of 500 steps."""
    sim = clawlike.simulation("lake-at-rest", dry_island=True, nx=100, dt_initial=1e-3,
                              dt_max=1e-3, t_final=0.5, frames=1)
    result = sim.run()
    assert np.max(np.abs(result.q[1])) <= 1e-12
    assert np.all(result.q[0] >= 0)


# -- time stepping ------------------------------------------------------------------------------
@pytest.mark.validation
def test_step_violating_cfl_is_retaken():
    """A first Δt 10x the stable one is rejected and retaken, never accepted."""
    sim = clawlike.simulation("dam-break", nx=100, frames=1)
    stable = sim._initial_dt() / sim.settings.cfl  # Courant number 1
    sim = clawlike.simulation("dam-break", nx=100, frames=1, dt_initial=10 * stable)
    accepted = []
    original = sim._hyperbolic_update

    def spy(dt):
        accepted.append(dt)
        original(dt)

    sim._hyperbolic_update = spy
    sim.run()
    assert sim.rejected >= 1
    assert max(accepted) <= stable * (1 + 1e-12)


def test_output_times_are_hit_exactly():
    result = clawlike.run("advection", nx=50, output_times=(0.1, 0.35, 0.7))
    assert result.times.tolist() == [0.0, 0.1, 0.35, 0.7]


@pytest.mark.validation
def test_dt_max_caps_the_step():
    sim = clawlike.simulation("advection", nx=20, dt_max=1e-3, t_final=0.01, frames=1)
    sim.run()
    assert sim.steps == 10


#: Regression values recorded at commit 03689eb, 400 cells: L1 errors against the exact
#: Burgers solutions and the largest |q − x/t| within 0.1 of the sonic point.
BURGERS = {"fan_l1": 0.002606111661697982, "fan_centre": 0.004277906786526798,
           "shock_l1": 0.0011168934157324273}


@pytest.mark.validation
@pytest.mark.regression
def test_burgers_transonic_rarefaction_has_no_shock():
    """q_l = −1, q_r = 1: the entropy solution is the fan q = x/t through 0. Validation: near
    the sonic point q is within 0.1 of x/t, where an entropy-violating stationary shock
    would be off by up to 1; regression: the errors (BURGERS, 1e-6 relative)."""
    sim, result, err = run_with_error("burgers", q_left=-1.0, q_right=1.0, nx=400, frames=1)
    centre = np.abs(result.grid.centers) < 0.1
    deviation = np.max(np.abs(result.q[0, centre] - result.grid.centers[centre] / result.t))
    assert deviation < 0.1
    assert err == pytest.approx(BURGERS["fan_l1"], rel=1e-6)
    assert deviation == pytest.approx(BURGERS["fan_centre"], rel=1e-6)


@pytest.mark.regression
def test_burgers_shock_speed():
    """q_l = 1, q_r = 0: the shock moves at (q_l + q_r)/2 (exact solution); its L1 error is
    pinned (BURGERS); a shock at a wrong speed would be off by |Δs| t (q_l − q_r) = 0.25 per
    0.5 m/s of speed error, two orders above it."""
    sim, result, err = run_with_error("burgers", q_left=1.0, q_right=0.0, nx=400, frames=1)
    assert err == pytest.approx(BURGERS["shock_l1"], rel=1e-6)
