"""hydrostatic-hll at order 2 over a bed: MUSCL method of lines with Audusse's centred source.

The kernels against hand-written formulas (one cell, one edge), the choice of
the update from the solver's metadata, and the steady state's independence of
Δt. Its accuracy on the bump flows (Bernoulli solutions) and the lake at rest
are tested with every solver in tests/test_hard_cases_bed.py.
"""

from __future__ import annotations

import numpy as np
import pytest

import clawlike
from clawlike.limiters import LIMITERS
from clawlike.muscl import muscl_surface_edges
from clawlike.registry import riemann_solvers
from clawlike.riemann.shallow_water.hydrostatic_hll import centred_source_cell

G = 9.81
TOL = 1e-6


def _flux(h, hu):
    """(hu, hu²/h + ½ g h²), written out here (not the solver's)."""
    return np.array([hu, hu * hu / h + 0.5 * G * h * h])


def test_centred_source_cell_is_flux_difference_minus_the_trapezoidal_source():
    """f(q⁺) − f(q⁻) − (0, g (h⁻ + h⁺)/2 (b⁻ − b⁺)) (Audusse et al. 2004, §2.3), random cells."""
    rng = np.random.default_rng(9)
    for _ in range(50):
        h_m, h_p = rng.uniform(0.1, 2.0, 2)
        hu_m, hu_p = rng.uniform(-2.0, 2.0, 2)
        b_m, b_p = rng.uniform(-0.5, 0.5, 2)
        expected = _flux(h_p, hu_p) - _flux(h_m, hu_m)
        expected[1] -= G * 0.5 * (h_m + h_p) * (b_m - b_p)
        got = np.array(centred_source_cell(h_m, hu_m, b_m, h_p, hu_p, b_p, G, TOL))
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_centred_source_cell_vanishes_on_a_flat_surface_and_in_a_dry_cell():
    """Lake at rest: h + b equal at both edges, u = 0 -> exactly 0; a dry cell -> 0."""
    assert centred_source_cell(0.7, 0.0, 0.3, 0.5, 0.0, 0.5, G, TOL) == (0.0, 0.0)
    assert centred_source_cell(0.0, 0.0, 0.3, 0.0, 0.0, 0.9, G, TOL) == (0.0, 0.0)


def _edges(h, hu, b, limiter="minmod"):
    q = np.array([h, hu], dtype=float)
    aux = np.array([b], dtype=float)
    out = [np.zeros_like(q), np.zeros_like(q), np.zeros_like(aux), np.zeros_like(aux)]
    muscl_surface_edges(q, aux, 0, LIMITERS[limiter], TOL, *out)
    return out


def test_muscl_edges_of_one_cell_by_hand():
    """Middle cell of three, minmod: h = 1 (σ_h = 0), hu = 1, 1.1, 1.4 (σ_hu = 0.1, edge
    velocities 1.05, 1.15 inside [1, 1.4]), η = h + b = 1.2, 1.1, 1.05 (σ_η = −0.05)."""
    q_left, q_right, b_left, b_right = _edges([1.0, 1.0, 1.0], [1.0, 1.1, 1.4],
                                              [0.2, 0.1, 0.05])
    assert (q_left[0, 1], q_right[0, 1]) == (1.0, 1.0)
    # hand values (docstring); abs 1e-15: round-off of one product and one sum of O(1) numbers
    assert q_left[1, 1] == pytest.approx(1.05, abs=1e-15)
    assert q_right[1, 1] == pytest.approx(1.15, abs=1e-15)
    assert b_left[0, 1] == pytest.approx(1.125 - 1.0, abs=1e-15)
    assert b_right[0, 1] == pytest.approx(1.075 - 1.0, abs=1e-15)


def test_muscl_edges_fall_back_to_the_velocity_where_momentum_would_leave_its_range():
    """Minmod, middle cell, by hand. Depths 1, 1, 0.2 and momenta 0.5, 1, 3 (u = 0.5, 1, 15):
    σ_h = 0, σ_hu = minmod(0.5, 2) = 0.5, hu^+ = 1.25 on h^+ = 1: inside the range, kept.
    Depths 2, 1, 0 and momenta 0.2, 1, 3 (a dry cell's stray momentum: u = 0): u = 0.1, 1, 0, range
    [0, 1] widened by its width to [−1, 2]; σ_h = −1 (h^± = 1.5, 0.5), σ_hu = minmod(0.8, 2)
    = 0.8 would give u^+ = 1.4/0.5 = 2.8, outside: h^± (u ± ½ σ_u) with σ_u = minmod(0.9, −1)
    = 0 gives 1.5, 0.5. A dry cell between wet ones has dry edges with zero momentum.
    Exact values by hand; abs 1e-15 is the round-off of 1 + ½ · 0.5."""
    _, q_right, _, _ = _edges([1.0, 1.0, 0.2], [0.5, 1.0, 3.0], [0.0, 0.0, 0.0])
    assert q_right[1, 1] == pytest.approx(1.25, abs=1e-15)
    q_left, q_right, _, _ = _edges([2.0, 1.0, 0.0], [0.2, 1.0, 3.0], [0.0, 0.0, 0.0])
    assert (q_left[0, 1], q_right[0, 1]) == (1.5, 0.5)
    assert (q_left[1, 1], q_right[1, 1]) == (1.5, 0.5)
    q_left, q_right, _, _ = _edges([1.0, 0.0, 1.0], [0.3, 0.0, -0.3], [0.0, 0.0, 0.0])
    assert q_left[:, 1].tolist() == [0.0, 0.0] and q_right[:, 1].tolist() == [0.0, 0.0]


def test_lake_at_rest_edges_keep_the_surface_flat():
    """η = 1 over a varying bed: σ_η = 0, so h^± + b^± = 1 (to round-off) at every edge."""
    b = np.array([0.0, 0.3, 0.5, 0.2, 0.1])
    q_left, q_right, b_left, b_right = _edges(1.0 - b, np.zeros(5), b, limiter="mc")
    np.testing.assert_allclose((q_left[0] + b_left[0])[1:-1], 1.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose((q_right[0] + b_right[0])[1:-1], 1.0, rtol=0, atol=1e-15)


# -- the update chosen from the solver's metadata --------------------------------------------
def _scheme(problem, **values):
    scheme = clawlike.simulation(problem, **values).scheme
    return None if scheme is None else scheme.scheme


def test_order_2_over_a_varying_bed_takes_the_muscl_method_of_lines():
    """hydrostatic-hll declares ``bed_second_order_scheme = "muscl"``: order 2 over the bump
    takes it, by name or as an instance; order 1, a flat bed, or a solver that does not
    declare it keep the wave propagation (so the flagship, order 1, is unchanged)."""
    assert riemann_solvers.get("hydrostatic-hll").bed_second_order_scheme == "muscl"
    assert _scheme("bump", solver="hydrostatic-hll", order=2) == "muscl"
    instance = riemann_solvers.get("hydrostatic-hll")(g=9.81, dry_tolerance=TOL)
    sim = clawlike.simulation("bump", riemann_solver=instance, order=2)
    assert sim.scheme is not None and sim.scheme.scheme == "muscl"
    assert _scheme("bump", solver="hydrostatic-hll", order=1) is None
    assert _scheme("bump", solver="fwave", order=2) is None
    assert _scheme("dam-break-manning", solver="hydrostatic-hll", order=2) is None  # flat bed
    assert _scheme("sedimenting-collapse") is None  # order 1 (and an outflow budget)


def test_steady_state_does_not_depend_on_the_time_step():
    """Subcritical bump, 100 cells, minmod slopes, run until the residual max|ΔQ|/Δt < 1e-10
    at cfl 0.9 and at 0.45: the method of lines' equilibrium solves L(Q) = 0, whatever Δt
    (the wave propagation's moved h by 2e-4 m between two such runs, issue #9). Measured on
    this branch: both stop at t = 227 s, 7e-13 m apart in h; 1e-10 m bounds the residual's
    reach. (With mc slopes the iteration ends in a limit cycle at the crest: see README.)"""
    states = []
    for cfl in (0.9, 0.45):
        sim = clawlike.simulation("bump", solver="hydrostatic-hll", order=2, nx=100,
                                  cfl=cfl, cfl_max=1.0, t_final=400.0, frames=1,
                                  limiter="minmod", steady_tolerance=1e-10)
        result = sim.run()
        assert result.t < 400.0  # stopped by the residual, not by t_final
        states.append(result.q[0])
    difference = float(np.abs(states[0] - states[1]).max())
    assert difference <= 1e-10, difference


def test_lake_at_rest_with_an_emerged_bump_stays_at_rest_with_muscl():
    """The island's dry cells make the simulation refuse cfl_max > 0.25 for MUSCL, so the
    order-2 default keeps the wave propagation there; asked for at cfl 0.22, the MUSCL method
    of lines keeps the lake at rest to round-off too (700+ steps; 1.6e-14 relative L1 measured,
    the convex combinations of SSP-RK3 rounding), and the island dry."""
    sim = clawlike.simulation("lake-at-rest", dry_island=True, solver="hydrostatic-hll",
                              scheme="muscl", cfl=0.22, cfl_max=0.25, frames=1)
    assert sim.scheme.scheme == "muscl"
    q0, _ = sim.problem.initial_state(sim.grid)
    result = sim.run()
    assert np.abs(result.q[1]).max() <= 1e-13
    assert np.abs(result.q[0] - q0[0]).max() <= 1e-13
    assert np.all(result.q[0][q0[0] == 0.0] == 0.0)
