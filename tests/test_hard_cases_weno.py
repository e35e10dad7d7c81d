"""The wet/dry hard cases (issue #9) with ``scheme=weno5``: the weno5 rows of issue #14.

The cases, grids and criteria of tests/test_hard_cases.py and tests/test_hard_cases_bed.py
(exact solutions: Ritter 1892, Stoker 1957, Toro 2001 ch. 5; SWASHES §3.1 and §4.2.2 for
the bump and the bowl; a lake at rest is its own solution), run by the WENO5 method of lines
(clawlike.mol_shallow: hydrostatic reconstruction, Zhang-Shu positivity limiter) with
ssp-rk104 at the Courant number of the positivity theorem (6 · 1/24 = 0.25, Zhang & Shu 2010),
for every shallow-water solver. A solver blind to the bed is refused there (exit 2: skipped).

The whole module is marked ``slow``: at the positivity limiter's Courant number these runs
took about 300 s of a 1080 s default suite on a loaded machine (``--durations``, 2026-12-18),
so they run in CI's second call (``pytest -m slow``, see .ci/run), not in the default suite.
The tests of 1600/3200 cells and of 30 s steady flows are ``expensive`` (run by hand).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_hard_cases_bed import REFERENCE_CELLS, WAVE, wave_reference  # noqa: F401 (a fixture)
from test_hard_cases_tools import (
    DRY_TOLERANCE,
    SHALLOW_WATER_SOLVERS,
    mass,
    observed_order,
    relative_l1,
    simulate,
)

from clawlike.registry import riemann_solvers

pytestmark = [pytest.mark.validation, pytest.mark.slow]

WENO = {"scheme": "weno5", "time_integrator": "ssp-rk104", "cfl": 0.22, "cfl_max": 0.25}
#: Ritter's dam break (g = 1, h_l = 1, dam at 0, t = 1): h = 4/9 at the dam (Ritter 1892).
RITTER = {"h_left": 1.0, "g": 1.0, "x_dam": 0.0, "t_final": 1.0, "frames": 4, **WENO}
solvers = pytest.mark.parametrize("solver", SHALLOW_WATER_SOLVERS)


def weno(problem: str, **values):
    return simulate(problem, **{**WENO, **values})


def dam_height(result) -> float:
    """Mean of the two cells beside the dam at x = 0 [m]."""
    right = int(np.searchsorted(result.grid.centers, 0.0))
    return float(0.5 * (result.q[0, right - 1] + result.q[0, right]))


def largest_jump(result, lo: float, hi: float) -> float:
    x = result.grid.centers
    return float(np.abs(np.diff(result.q[0, (x > lo) & (x < hi)])).max())


def assert_mass_closed(result, outflow=None) -> None:
    """∫h dx = its start minus the exact outflow (zero by default), to 1e-12 relative."""
    expected = mass(result)[0] - (0.0 if outflow is None else outflow(result.times))
    np.testing.assert_allclose(mass(result), expected, rtol=1e-12)


# -- flat bed ------------------------------------------------------------------------------------
@solvers
def test_weno5_ritter_dam_break(solver):
    """h(0) = 4/9 within 1 % at 800 cells; the largest jump in the fan halves at least from
    200 to 800 cells (an expansion shock keeps it); h >= 0 in every frame; mass exact."""
    runs = {nx: weno("dam-break", h_right=0.0, nx=nx, solver=solver, **RITTER)
            for nx in (200, 800)}
    for _, result in runs.values():
        assert result.frames_q[:, 0].min() >= 0.0
        assert_mass_closed(result)  # the fan [-1, 2] reaches neither end of [-5, 5] by t = 1
    coarse, fine = runs[200][1], runs[800][1]
    np.testing.assert_allclose(dam_height(fine), 4.0 / 9.0, rtol=0.01)
    assert largest_jump(fine, -0.8, 1.8) < 0.5 * largest_jump(coarse, -0.8, 1.8)


def _thin_layer(solver, h_right, sizes):
    """Stoker's dam break onto h_right: h >= -dry tolerance, mass exact, h(0) the exact one
    within 1 % on the finest grid, L1 error falling."""
    errors = []
    for nx in sizes:
        sim, result = weno("dam-break", h_right=h_right, nx=nx, solver=solver, **RITTER)
        assert result.frames_q[:, 0].min() >= -DRY_TOLERANCE
        assert_mass_closed(result)
        errors.append(relative_l1(sim, result))
    exact = sim.problem.exact_solution(np.array([0.0]), result.t)[0, 0]
    np.testing.assert_allclose(dam_height(result), exact, rtol=0.01)
    assert errors[-1] < errors[0], errors


@solvers
@pytest.mark.parametrize("h_right", [1e-3, 1e-6])
def test_weno5_dam_break_depth_ratios(solver, h_right):
    """h_l / h_r = 1e3 and 1e6 (the middle state is supercritical: h(0) = 4/9 exactly)."""
    _thin_layer(solver, h_right, (200, 400, 800))


@pytest.mark.expensive  # weno5 at 1600 and 3200 cells, Courant 0.22: many minutes a solver
@solvers
def test_weno5_dam_break_onto_1e_minus_8(solver):
    """h_r = 1e-8, at 1600 and 3200 cells (the table's grids)."""
    _thin_layer(solver, 1e-8, (1600, 3200))


#: h = 1, u = ∓3, g = 1: a vacuum opens in |x| < (u_r − 2 c_r) t (Toro 2001 §5.4). On
#: [-3, 3] instead of the classic test's [-2, 2], with the same Δx (300 and 1200 cells): the
#: fans' heads stop at ±1.6 m, but WENO5's stencils reach 3 cells further per stage (30 per
#: step), and the small precursor they carry ahead of the heads reaches x = ±2 at 200 cells
#: (the budget below then misses by 1.8e-9, measured on branch weno); at ±3 it does not.
VACUUM = {"h_left": 1.0, "u_left": -3.0, "h_right": 1.0, "u_right": 3.0, "g": 1.0,
          "half_width": 3.0, "t_final": 0.4, "frames": 4}


@solvers
def test_weno5_double_rarefaction_to_vacuum(solver):
    """h >= -dry tolerance; mass = start − 2 h u t (the outer states leave by both ends);
    L1 error against the exact solution falls from 300 to 1200 cells."""
    errors = []
    for nx in (300, 1200):
        sim, result = weno("shallow-riemann", nx=nx, solver=solver, **VACUUM)
        assert result.frames_q[:, 0].min() >= -DRY_TOLERANCE
        assert_mass_closed(result, lambda t: 2 * 1.0 * 3.0 * t)
        errors.append(relative_l1(sim, result))
    assert errors[1] < errors[0], errors


#: A pure 1-rarefaction with its sonic point at x = 0 (Toro 2001 §5.3).
TRANSONIC = {"h_left": 1.0, "u_left": 0.5, "h_right": 0.3, "u_right": 2.5 - 2.0 * math.sqrt(0.3),
             "g": 1.0, "half_width": 2.0, "t_final": 0.5, "frames": 1}


@solvers
def test_weno5_transonic_rarefaction_has_no_expansion_shock(solver):
    """h' = -1.11 at the sonic point, so the largest jump there is O(Δx): under half of it
    at 4x the cells (an expansion shock keeps an O(1) jump); L1 error falls."""
    runs = {nx: weno("shallow-riemann", nx=nx, solver=solver, **TRANSONIC) for nx in (200, 800)}
    assert largest_jump(runs[800][1], -0.1, 0.1) < 0.5 * largest_jump(runs[200][1], -0.1, 0.1)
    assert relative_l1(*runs[800]) < relative_l1(*runs[200])


# -- over a bed ----------------------------------------------------------------------------------
@solvers
def test_weno5_lake_at_rest_with_an_emerged_bump_stays_at_rest(solver):
    """u = 0, h + b = η with a bed block above the surface: at rest to round-off (the
    hydrostatic states are equal at every interface and the bed source balances the
    pressure exactly, module docstring of clawlike.mol_shallow); the island stays dry."""
    sim, result = weno("lake-at-rest", dry_island=True, solver=solver, frames=1)
    q0, _ = sim.problem.initial_state(sim.grid)
    assert np.abs(result.q[1]).max() <= 1e-13
    assert np.abs(result.q[0] - q0[0]).max() <= 1e-13
    assert np.all(result.q[0][q0[0] == 0.0] == 0.0)


def _well_balanced(solver):
    if not getattr(riemann_solvers.get(solver), "well_balanced", False):
        pytest.skip(f"{solver} does not declare itself well_balanced")


@pytest.mark.expensive  # 30 s of flow at Courant number 0.22: about a minute per run
@solvers
@pytest.mark.parametrize("flow", ["subcritical", "transcritical"])
def test_weno5_steady_bump_flow_converges(solver, flow):
    """Observed order >= 1.8 of h against the exact (Bernoulli) cell averages, 200/400 cells,
    t = 30 s: the classic rows' criterion (WENO5 with this bed source is higher)."""
    _well_balanced(solver)
    errors = []
    for nx in (200, 400):
        sim, result = weno("bump", flow=flow, solver=solver, nx=nx, t_final=30.0)
        errors.append(relative_l1(sim, result))
    assert observed_order(errors) >= 1.8, errors


@solvers
def test_weno5_wave_over_the_bump_converges(solver, wave_reference):  # noqa: F811
    """Observed order >= 1.8 of h against the fine classic reference of
    tests/test_hard_cases_bed.py (3200 cells) averaged onto 200 and 400 cells."""
    def error(nx):
        result = weno("bump", nx=nx, solver=solver, **WAVE)[1]
        reference = wave_reference.reshape(nx, REFERENCE_CELLS // nx).mean(axis=1)
        return float(np.abs(result.q[0] - reference).sum() / reference.sum())

    errors = [error(nx) for nx in (200, 400)]
    assert observed_order(errors) >= 1.8, errors


@solvers
def test_weno5_bowl_moving_shorelines(solver):
    """One period of Thacker's bowl: h >= 0 in every frame, mass to 1e-12 (walls), L1 error
    of h against the exact cell averages falling over 100, 200, 400 cells."""
    errors = []
    for nx in (100, 200, 400):
        sim, result = weno("bowl", nx=nx, solver=solver)
        assert result.frames_q[:, 0].min() >= 0.0
        assert_mass_closed(result)
        errors.append(relative_l1(sim, result))
    assert errors[0] > errors[1] > errors[2], errors
