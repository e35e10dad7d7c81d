"""The Euler equations: exact Riemann solver, Roe / HLLE / HLLC solvers and the gas problems.

Sources of the asserted numbers: Toro (2009), *Riemann Solvers and Numerical
Methods for Fluid Dynamics*, 3rd ed., Table 4.3 (exact star states); the
Rankine-Hugoniot conditions and Riemann invariants (identities); conservation
laws; the acceptance bounds of issue 14 (Sod, 400 cells); hand-written
textbook formulas (HLL flux, Roe's single-shock property, exact contacts).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

import clawlike
from clawlike.cli import main
from clawlike.errors import ClawlikeInputError
from clawlike.exact_euler import EulerState, conserved, euler_riemann, primitive, sample, star_state
from clawlike.registry import riemann_solvers
from clawlike.riemann.euler import EulerRoe

from conftest import run_with_error

GAMMA = 1.4
SOLVERS = ["euler-roe", "euler-hlle", "euler-hllc"]
POSITIVE = [name for name in SOLVERS if riemann_solvers.get(name).positivity_preserving]
NO_AUX = np.zeros((0, 1))

# Toro (2009) Table 4.1 (initial data) and Table 4.3 (p*, u*, rho*_L, rho*_R).
TORO_TESTS = [
    ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), (0.30313, 0.92745, 0.42632, 0.26557)),
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), (0.00189, 0.0, 0.02185, 0.02185)),
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), (460.894, 19.5975, 0.57506, 5.99924)),
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), (46.0950, -6.19633, 5.99242, 0.57511)),
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950),
     (1691.64, 8.68975, 14.2823, 31.0426)),
]


def states(left, right):
    return EulerState(*left), EulerState(*right)


def column(rho, u, p):
    return conserved([rho], [u], [p], GAMMA)


def flux(q):
    rho, u, p = primitive(q, GAMMA)
    return np.stack([rho * u, rho * u * u + p, u * (q[2] + p)])


# ---------------------------------------------------------------------------
# The exact solver
# ---------------------------------------------------------------------------


@pytest.mark.validation
@pytest.mark.parametrize("left, right, published", TORO_TESTS)
def test_star_state_matches_toro_table_4_3(left, right, published):
    star = star_state(*states(left, right), GAMMA)
    got = (star.pressure, star.velocity, star.density_left, star.density_right)
    # published values (Toro 2009, Table 4.3) with 5-6 significant digits: half a unit
    # of the last one
    for value, table in zip(got, published, strict=True):
        assert value == pytest.approx(table, rel=1e-4, abs=6e-6)


@pytest.mark.validation
@pytest.mark.parametrize("left, right, _", TORO_TESTS[:4])
def test_exact_solution_conserves_mass_momentum_energy(left, right, _):
    """∫ q(x, t) dx − ∫ q(x, 0) dx = t (f(q_L) − f(q_R)) while the waves stay inside."""
    left_state, right_state = states(left, right)
    t = 0.01
    x = np.linspace(-1.0, 1.0, 400_001)
    q0, q1 = (euler_riemann(x, time, left_state, right_state, GAMMA) for time in (0.0, t))
    change = np.trapezoid(q1 - q0, x, axis=1)
    expected = t * (flux(q0[:, :1]) - flux(q0[:, -1:]))[:, 0]
    # bound: the trapezoid rule errs by at most |jump| Δx/2 at each of the <= 4 jumps
    # (Δx = 5e-6, |jump| <= max|q|): 1e-5 max|q|; 1e-4 leaves a factor 10 for the fans
    scale = np.abs(q0).max() * 1e-4
    np.testing.assert_allclose(change, expected, atol=scale)


@pytest.mark.validation
def test_sod_shock_obeys_rankine_hugoniot_and_fan_the_invariant():
    left, right = states(*TORO_TESTS[0][:2])
    star = star_state(left, right, GAMMA)
    behind = column(star.density_right, star.velocity, star.pressure)
    ahead = column(right.density, right.velocity, right.pressure)
    speed = ((flux(behind) - flux(ahead))[0] / (behind - ahead)[0])[0]  # from mass
    # Rankine-Hugoniot holds exactly for the exact star state; rtol 1e-12 is the round-off
    # of the star pressure's Newton iteration (converged to ~1e-14) times the flux sensitivity
    np.testing.assert_allclose(flux(behind) - flux(ahead), speed * (behind - ahead), rtol=1e-12)
    # inside the left fan: u − c = x/t and u + 2c/(γ−1) = u_L + 2c_L/(γ−1)
    s = np.linspace(-1.1, -0.2, 7)
    rho, u, p = sample(s, left, right, GAMMA, star)
    c = np.sqrt(GAMMA * p / rho)
    # exact fan relations (Toro 2009 eq. 4.56): round-off of a few operations on O(1) values
    np.testing.assert_allclose(u - c, s, rtol=0, atol=1e-13)
    np.testing.assert_allclose(u + 5.0 * c, 5.0 * left.sound_speed(GAMMA), rtol=1e-13)


@pytest.mark.validation
def test_exact_solver_generates_a_vacuum():
    """u ∓ 4 with c = √0.56: 2(c_L + c_R)/(γ − 1) = 7.48 < 8, so a vacuum (Toro §4.6)."""
    left, right = EulerState(1.0, -4.0, 0.4), EulerState(1.0, 4.0, 0.4)
    star = star_state(left, right, GAMMA)
    assert star.vacuum
    tail = -4.0 + 5.0 * left.sound_speed(GAMMA)  # u_L + 2 c_L/(γ − 1)
    rho, u, p = sample(np.array([tail - 1e-3, 0.0, -tail + 1e-3]), left, right, GAMMA, star)
    assert rho[1] == 0.0 and p[1] == 0.0
    assert rho[0] > 0.0 and rho[2] > 0.0 and p[0] > 0.0
    assert u[0] == pytest.approx(-u[2])  # symmetric


@pytest.mark.parametrize("bad", [(0.0, 0.0, 1.0), (1.0, 0.0, -1.0), (1.0, math.nan, 1.0)])
def test_exact_solver_refuses_unphysical_states(bad):
    with pytest.raises(ClawlikeInputError):
        EulerState(*bad)


# ---------------------------------------------------------------------------
# The approximate solvers against independent references
# ---------------------------------------------------------------------------


@pytest.mark.validation
def test_roe_resolves_a_single_shock_exactly():
    """States joined by one 3-shock: Roe gives that shock alone, at its speed (LeVeque §15.3.2)."""
    left, right = states(*TORO_TESTS[0][:2])
    star = star_state(left, right, GAMMA)
    q_l = column(star.density_right, star.velocity, star.pressure)
    q_r = column(right.density, right.velocity, right.pressure)
    shock_speed = ((flux(q_l) - flux(q_r))[0] / (q_l - q_r)[0])[0]
    waves, speeds, amdq, apdq = EulerRoe(gamma=GAMMA).solve(q_l, q_r, NO_AUX, NO_AUX)
    np.testing.assert_allclose(waves[:, :2, 0], 0.0, atol=1e-6)  # 5-digit star state
    assert speeds[2, 0] == pytest.approx(shock_speed, rel=1e-6)
    np.testing.assert_allclose(waves[:, 2, 0], (q_r - q_l)[:, 0], rtol=1e-6)


@pytest.mark.validation
@pytest.mark.parametrize("name", ["euler-roe", "euler-hllc"])
@pytest.mark.parametrize("u", [0.0, 0.7, -0.4])
def test_contact_is_resolved_exactly(name, u):
    """Equal p and u, different ρ: a single wave Δq at speed u (Roe; HLLC, Toro §10.4)."""
    q_l, q_r = column(1.0, u, 1.0), column(0.125, u, 1.0)
    waves, speeds, amdq, apdq = riemann_solvers.get(name)(gamma=GAMMA).solve(
        q_l, q_r, NO_AUX, NO_AUX)
    contact = 1
    others = [p for p in range(waves.shape[1]) if p != contact]
    np.testing.assert_allclose(waves[:, others, 0], 0.0, atol=1e-14)
    np.testing.assert_allclose(speeds[contact, 0], u, atol=1e-14)
    np.testing.assert_allclose(amdq + apdq, u * (q_r - q_l), atol=1e-14)


@pytest.mark.validation
def test_hlle_fluctuations_are_the_hll_flux():
    """A^-ΔQ = F_hll − f(q_l), F_hll = (s_2 f_l − s_1 f_r + s_1 s_2 Δq)/(s_2 − s_1) (Harten,
    Lax & van Leer 1983) with Einfeldt's speeds, written out here by hand."""
    rng = np.random.default_rng(14)
    n = 50
    rho, p = rng.uniform(0.1, 3.0, (2, 2, n))
    u = rng.uniform(-3.0, 3.0, (2, n))
    q_l, q_r = conserved(rho[0], u[0], p[0], GAMMA), conserved(rho[1], u[1], p[1], GAMMA)
    c = np.sqrt(GAMMA * p / rho)
    root = np.sqrt(rho)
    enthalpy = (np.stack([q_l[2], q_r[2]]) + p) / rho
    u_hat = (root * u).sum(axis=0) / root.sum(axis=0)
    h_hat = (root * enthalpy).sum(axis=0) / root.sum(axis=0)
    c_hat = np.sqrt((GAMMA - 1.0) * (h_hat - 0.5 * u_hat**2))
    s_1 = np.minimum(np.minimum(u[0] - c[0], u_hat - c_hat), 0.0)
    s_2 = np.maximum(np.maximum(u[1] + c[1], u_hat + c_hat), 0.0)
    f_l, f_r = flux(q_l), flux(q_r)
    f_hll = (s_2 * f_l - s_1 * f_r + s_1 * s_2 * (q_r - q_l)) / (s_2 - s_1)
    _, _, amdq, apdq = riemann_solvers.get("euler-hlle")(gamma=GAMMA).solve(
        q_l, q_r, np.zeros((0, n)), np.zeros((0, n)))
    np.testing.assert_allclose(amdq, f_hll - f_l, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(apdq, f_r - f_hll, rtol=1e-12, atol=1e-12)


def sonic_point_error(entropy_fix: bool) -> float:
    """Largest density error within 0.02 of x0 in Toro's test 1 (Sod with u_L = 0.75 and
    x0 = 0.3: the left rarefaction is transonic, its sonic point stays at x0), order 1."""
    sim, result, _ = run_with_error("sod", riemann_solver=EulerRoe(entropy_fix=entropy_fix),
                                    order=1, nx=400, u_left=0.75, x0=0.3, frames=1)
    exact = sim.problem.cell_average_exact(sim.grid, result.t)
    near = np.abs(sim.grid.centers - 0.3) < 0.02
    return float(np.abs(result.q[0] - exact[0])[near].max())


@pytest.mark.validation
def test_roe_entropy_fix_removes_the_sonic_glitch():
    """Without a fix Roe's solver leaves an expansion-shock glitch at the sonic point
    (Toro 2009 §11.4.1); Harten-Hyman's fix removes it (measured 0.059 and 0.010 at 400 cells:
    the bound asks for a factor 2)."""
    assert sonic_point_error(True) < 0.5 * sonic_point_error(False)


@pytest.mark.parametrize("name", SOLVERS)
def test_bad_gamma_is_an_input_error(name):
    for bad in (1.0, 0.5, math.inf, "air"):
        with pytest.raises(ClawlikeInputError):
            riemann_solvers.get(name)(gamma=bad)


# ---------------------------------------------------------------------------
# The problems
# ---------------------------------------------------------------------------

#: Issue 14: "Sod at 400 cells against the exact solution, relative L1 of density <= 4e-3
#: with the default second-order scheme" (problem sod: euler-hllc, mc, 400 cells; measured
#: 2.30e-3 on branch weno). HLLE has two waves, so the limiter sees the contact only as part
#: of the jump q* − q_l or q_r − q*, and the contact is smeared as by a first-order scheme
#: (Toro 2009 §10.3; HLLC restores it as a third wave, Einfeldt's HLLEM by an
#: anti-diffusive term). Measured at 400 cells on branch weno: 5.9e-3 (minmod), 5.5e-3
#: (van Leer), 5.4e-3 (mc), 5.1e-3 (superbee), none <= 4e-3; 3.4e-3 at 800 cells (mc).
SOD_CELLS = {"euler-roe": 400, "euler-hllc": 400, "euler-hlle": 800}


@pytest.mark.validation
def test_sod_default_scheme_meets_the_issue_bound():
    """The issue's acceptance as stated: `clawlike run sod` with its defaults (classic, order 2,
    the problem's solver and limiter, 400 cells) has relative L1 of density <= 4e-3 against
    the exact solution (Toro 2009 §4.3)."""
    sim, result, error = run_with_error("sod", relative=True, frames=1)
    assert sim.grid.num_cells == 400 and sim.settings.scheme == "classic"
    assert sim.settings.order == 2
    assert result.t == 0.2
    assert error <= 4e-3, error


@pytest.mark.validation
@pytest.mark.parametrize("solver", SOLVERS)
def test_sod_matches_the_exact_solution(solver):
    _, result, error = run_with_error("sod", relative=True, solver=solver,
                                      nx=SOD_CELLS[solver], frames=1)
    assert result.t == 0.2
    # issue 14's bound (see SOD_CELLS above)
    assert error <= 4e-3, error


@pytest.mark.validation
@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("problem", ["lax", "woodward-colella"])
def test_strong_shocks_keep_density_and_pressure_positive(problem, solver):
    result = clawlike.run(problem, solver=solver, nx=400, frames=4)
    # exact: the physical solution has ρ, p > 0 everywhere (no tolerance)
    assert np.all(result.diagnostics["min_density"][0] > 0.0)
    assert np.all(result.diagnostics["min_pressure"][0] > 0.0)
    if problem == "woodward-colella":  # closed by walls: mass and energy conserved
        for name in ("mass", "energy"):
            values = result.diagnostics[name][0]
            # conservation law: wall fluxes are zero, so only summation round-off, ~N·eps
            np.testing.assert_allclose(values, values[0], rtol=1e-12)


@pytest.mark.validation
@pytest.mark.parametrize("order", [1, 2])
@pytest.mark.parametrize("solver", POSITIVE)
def test_double_rarefaction_keeps_density_and_pressure_positive(solver, order):
    result = clawlike.run("double-rarefaction", solver=solver, order=order, nx=400, frames=5)
    rho, _, p = primitive(np.concatenate(result.frames_q, axis=1), GAMMA)
    # exact: the solution's ρ, p stay > 0
    assert rho.min() > 0.0 and p.min() > 0.0


def test_double_rarefaction_refuses_roe_by_its_metadata(capsys):
    assert not EulerRoe.positivity_preserving
    assert main(["run", "double-rarefaction", "--solver", "euler-roe"]) == 2
    err = capsys.readouterr().err.strip()
    assert "not positivity preserving" in err and len(err.splitlines()) == 1

    class ClaimsPositivity(EulerRoe):  # the same code, other metadata: accepted
        positivity_preserving = True

    clawlike.simulation("double-rarefaction", riemann_solver=ClaimsPositivity())


@pytest.mark.validation
def test_shu_osher_converges_to_a_fine_grid_reference():
    """No exact solution: the L1 distance of the density to a 3200-cell run, averaged onto
    each coarse grid, decreases with refinement (self-convergence)."""
    reference = clawlike.run("shu-osher", nx=3200, frames=1).q[0]
    distances = []
    for nx in (200, 400, 800):
        result = clawlike.run("shu-osher", nx=nx, frames=1)
        assert result.diagnostics["min_pressure"][0].min() > 0.0
        coarse = reference.reshape(nx, -1).mean(axis=1)
        distances.append(np.abs(result.q[0] - coarse).mean() * 10.0)
    assert distances[0] > distances[1] > distances[2]


def test_gas_output_has_cf_units(tmp_path):
    path = tmp_path / "sod.nc"
    assert main(["run", "sod", "--nx", "50", "-o", str(path)]) == 0
    with xr.open_dataset(path) as dataset:
        units = {name: dataset[name].attrs["units"]
                 for name in ("rho", "rhou", "E", "mass", "min_pressure")}
    assert units == {"rho": "kg m-3", "rhou": "kg m-2 s-1", "E": "J m-3", "mass": "kg m-2",
                     "min_pressure": "Pa"}
