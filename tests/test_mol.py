"""The WENO5 method of lines (``scheme=weno5``): order, conservation, every solver, bad settings.

Sources of the asserted numbers:
- WENO5 is fifth-order accurate for smooth data (Jiang & Shu 1996, J. Comput. Phys.
  126, §2), and SSP(10,4) is fourth order in time (Ketcheson 2008); at a Courant
  number <= 1 the spatial error dominates, so the observed order of the pair is >= 4.5
  (issue #14's acceptance bound); at SharpClaw's default 2.45 the time error shows.
- A linear function's cell averages are reconstructed exactly (its smoothness indicators
  are equal, so the weights are the linear ones, exact for polynomials of degree <= 4).
- The update is a flux difference (module docstring of clawlike.mol): on a periodic
  domain the integral of every component is conserved to round-off.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import pytest

import clawlike
from clawlike.boundaries import Periodic
from clawlike.cli import main
from clawlike.errors import ClawlikeInputError
from clawlike.problem import Problem, parameter
from clawlike.registry import riemann_solvers
from clawlike.weno import limit_positivity, weno5_edges

from conftest import run_with_error


@dataclass(frozen=True)
class EntropyWave(Problem):
    """Euler equations: ρ = 1 + ρ' sin(2πx), u = 1, p = 1 on periodic [0, 1].

    Pressure and velocity are uniform, so the exact solution is the density profile
    advected at u (a smooth contact wave): ρ(x, t) = ρ₀(x − t), E = p/(γ − 1) + ρu²/2.
    """

    defaults = {"t_final": 0.2}
    components = ("rho", "rhou", "E")

    gamma: float = parameter(1.4, units="1", help="ratio of specific heats")
    amplitude: float = parameter(0.2, units="kg m-3", help="density amplitude")

    def domain(self):
        return 0.0, 1.0

    def solver_parameters(self):
        return {"gamma": self.gamma}

    def boundaries(self):
        return Periodic(), Periodic()

    def exact_solution(self, x, t):
        rho = 1.0 + self.amplitude * np.sin(2.0 * np.pi * (np.asarray(x) - t))
        return np.array([rho, rho, 1.0 / (self.gamma - 1.0) + 0.5 * rho])

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((0, grid.num_cells))


WENO_AT_CFL_ONE = {"scheme": "weno5", "time_integrator": "ssp-rk104", "cfl": 0.9,
                   "cfl_max": 1.0, "frames": 1}
#: A smooth periodic problem of each system (by the solver's components) and its settings.
SMOOTH_PROBLEM = {
    ("q",): ("advection", {"t_final": 0.2}),
    ("pressure", "velocity"): ("acoustics-packet", {"t_final": 0.5}),
    ("h", "hu"): ("shallow-simple-wave", {"t_final": 0.2}),
    ("rho", "rhou", "E"): (EntropyWave(), {"t_final": 0.2}),
}


def observed_orders(problem, ladder, component=0, **values):
    errors = [run_with_error(problem, component, nx=nx, **values)[2] for nx in ladder]
    return [math.log(a / b) / math.log(2.0) for a, b in zip(errors, errors[1:], strict=False)]


def test_linear_data_is_reconstructed_exactly():
    x_edges = np.linspace(0.0, 1.0, 11)
    slope, offset = 3.0, -1.5
    averages = offset + slope * 0.5 * (x_edges[:-1] + x_edges[1:])  # exact for a line
    q = averages[None].copy(order="F")
    left, right = np.full_like(q, np.nan), np.full_like(q, np.nan)
    weno5_edges(q, left, right)
    inner = slice(2, 8)
    np.testing.assert_allclose(right[0, inner], offset + slope * x_edges[3:9], rtol=0, atol=1e-14)
    np.testing.assert_allclose(left[0, inner], offset + slope * x_edges[2:8], rtol=0, atol=1e-14)
    assert np.isnan(left[0, :2]).all() and np.isnan(right[0, -2:]).all()  # out of the stencil


def test_edge_values_converge_at_fifth_order_on_smooth_data():
    errors = []
    for n in (20, 40, 80):
        edges = np.linspace(0.0, 1.0, n + 1)
        dx = edges[1] - edges[0]
        averages = (np.cos(2 * np.pi * edges[:-1]) - np.cos(2 * np.pi * edges[1:])) / (
            2 * np.pi * dx)  # exact cell averages of sin(2πx)
        q = averages[None].copy(order="F")
        left, right = np.zeros_like(q), np.zeros_like(q)
        weno5_edges(q, left, right)
        errors.append(np.abs(right[0, 2:-2] - np.sin(2 * np.pi * edges[3:-2])).max())
    orders = [math.log2(a / b) for a, b in zip(errors, errors[1:], strict=False)]
    assert min(orders) > 4.5, orders


def test_weno5_order_on_the_advected_sine():
    orders = observed_orders("advection", (40, 80, 160), **WENO_AT_CFL_ONE)
    # order 5 (Jiang & Shu 1996) in the band >= 4.5 of issue #14 (module docstring)
    assert min(orders) >= 4.5, orders


def test_weno5_order_on_the_acoustics_wave_packet():
    # packet of half-width 0.25 m and wavelength 1 m: 10 cells per half-width at 80 cells
    orders = observed_orders("acoustics-packet", (80, 160, 320), **WENO_AT_CFL_ONE,
                             t_final=1.0, width=0.25, wavelength=1.0)
    # order 5 (Jiang & Shu 1996) in the band >= 4.5 of issue #14 (module docstring)
    assert min(orders) >= 4.5, orders


def test_sharpclaw_default_cfl_shows_the_time_error():
    """At CFL 2.45 the fourth-order time error lowers the observed order (issue #14: 4.2)."""
    values = {**WENO_AT_CFL_ONE, "cfl": 2.45, "cfl_max": 2.5}
    orders = observed_orders("advection", (80, 160), **values)
    assert 3.5 < orders[0] < 4.5, orders


def test_ssp_rk3_is_third_order_in_time():
    # at a fixed Courant number the time error (order 3, Shu & Osher 1988) dominates
    # WENO5's space error; the band 3 ± 0.3 (+0.5 above: the space error, order 5, adds)
    orders = observed_orders("advection", (80, 160), scheme="weno5",
                             time_integrator="ssp-rk3", cfl=0.9, frames=1)
    assert 2.7 < orders[0] < 3.5, orders


@pytest.mark.parametrize("name", riemann_solvers.names())
def test_every_registered_solver_runs_with_weno5(name):
    """Finite, conservative to round-off on a periodic domain, and converging (self-refinement)."""
    components = tuple(riemann_solvers.get(name).components)
    if components not in SMOOTH_PROBLEM:
        pytest.fail(f"no smooth test problem for solver {name!r} ({components}): add one")
    problem, values = SMOOTH_PROBLEM[components]
    finals = {}
    for nx in (40, 80, 320):
        result = clawlike.run(problem, solver=name, nx=nx, **WENO_AT_CFL_ONE, **values)
        assert np.isfinite(result.q).all()
        np.testing.assert_allclose(result.q.sum(axis=1), result.frames_q[0].sum(axis=1),
                                   rtol=1e-13, atol=1e-13 * nx)
        finals[nx] = result.q
    reference = finals[320]

    def distance(nx):  # to the fine run's averages over the same coarse cells
        coarse = reference.reshape(reference.shape[0], nx, -1).mean(axis=2)
        return np.abs(finals[nx] - coarse).sum() / nx

    assert distance(80) < distance(40) / 8, (distance(40), distance(80))  # order > 3


@pytest.mark.parametrize("problem", ["advection", "acoustics-packet", "shallow-simple-wave"])
def test_weno5_conserves_on_periodic_domains(problem):
    result = clawlike.run(problem, nx=64, scheme="weno5", frames=2)
    start, end = result.frames_q[0].sum(axis=1), result.q.sum(axis=1)
    # conservation law (flux-difference update, module docstring): summation round-off
    np.testing.assert_allclose(end, start, rtol=1e-13, atol=1e-12)


def test_classic_is_the_default_and_unchanged():
    default = clawlike.run("dam-break", nx=50, t_final=0.3, frames=1)
    explicit = clawlike.run("dam-break", nx=50, t_final=0.3, frames=1, scheme="classic")
    assert default.settings.scheme == "classic" and default.settings.cfl == 0.9
    assert np.array_equal(default.q, explicit.q)


def test_integrator_defaults_follow_sharpclaw():
    settings = clawlike.configure("advection", {"scheme": "weno5"})[1]
    assert (settings.time_integrator, settings.cfl, settings.cfl_max) == ("ssp-rk104", 2.45, 2.5)
    settings = clawlike.configure("advection", {"scheme": "weno5",
                                                "time_integrator": "ssp-rk3"})[1]
    assert (settings.cfl, settings.cfl_max) == (0.9, 1.0)


BAD_SETTINGS = [
    (["--set", "time_integrator=ssp-rk3"], "needs scheme=weno5"),
    (["--set", "scheme=weno7"], "did you mean 'weno5'"),
    (["--set", "scheme=weno5", "--set", "time_integrator=rk4"], "unknown time_integrator"),
    (["--set", "scheme=weno5", "--set", "cfl_max=3"], "cfl_max must be in (0, 2.5]"),
    (["--set", "scheme=weno5", "--set", "time_integrator=ssp-rk3", "--set", "cfl_max=2"],
     "cfl_max must be in (0, 1]"),
]


@pytest.mark.parametrize(("extra", "fragment"), BAD_SETTINGS)
def test_bad_scheme_settings_exit_2(extra, fragment, capsys):
    assert main(["run", "advection", "--nx", "20", "--quiet", *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and len(err.splitlines()) == 1, err


def test_weno5_refuses_what_it_does_not_do():
    with pytest.raises(ClawlikeInputError, match="outflow budget"):
        clawlike.simulation("larrieu-collapse", scheme="weno5", nx=50)



@pytest.mark.parametrize("solver", ["fwave", "hydrostatic-hll", "augmented"])
@pytest.mark.parametrize("integrator", ["ssp-rk3", "ssp-rk104"])
def test_lake_at_rest_stays_at_rest_over_steps_and_slopes(solver, integrator):
    """Well balanced: the free surface h + b is reconstructed, so a lake at rest (u = 0,
    h + b = 1) over the steps and ramp of ``lake-at-rest`` stays at rest to round-off."""
    result = clawlike.run("lake-at-rest", solver=solver, scheme="weno5",
                          time_integrator=integrator, nx=200, frames=1)
    assert np.abs(result.q[1]).max() < 1e-13
    assert np.abs(result.q[0] + result.aux[0] - 1.0).max() < 1e-13


@pytest.mark.parametrize("solver", ["hlle", "hydrostatic-hll"])
def test_dry_dam_break_keeps_depth_non_negative_and_converges(solver):
    """Ritter's dam break onto a dry bed: the Zhang-Shu limiter at Courant number <= 6/24
    (ssp-rk104's SSP coefficient times half the Gauss-Lobatto weight: HLL-type fluxes)
    keeps h >= 0 at every frame (Zhang & Shu 2010, Theorem 3.2), and the error against
    the exact Ritter solution falls with the grid."""
    values = {"h_right": 0.0, "solver": solver, "scheme": "weno5", "cfl": 0.22, "cfl_max": 0.25,
              "frames": 4, "t_final": 1.0}
    errors = []
    for nx in (100, 200):
        sim, result, error = run_with_error("dam-break", relative=True, nx=nx, **values)
        assert result.frames_q[:, 0].min() >= 0.0
        errors.append(error)
    assert errors[1] < 0.75 * errors[0], errors


def test_positivity_limiter_scales_only_what_is_negative():
    qbc = np.array([[1.0, 0.1, 0.5], [0.3, 0.2, -0.1]], order="F")
    left = np.array([[0.9, -0.2, 0.5], [0.2, 0.4, -0.1]], order="F")
    right = np.array([[1.1, 0.4, 0.5], [0.4, 0.0, -0.1]], order="F")
    before = (left.copy(), right.copy())
    assert limit_positivity(qbc, left, right, 0, 0, 3, -1.0, 0.0) == 1
    # cell 1: h⁻ = -0.2 is the minimum (ξ = (0.1 - (-0.2 + 0.4)/12)/(5/6) > 0), so
    # θ = 0.1 / (0.1 + 0.2) = 1/3 and every component moves towards its mean by 2/3
    theta = 0.1 / 0.3  # the exact θ of Zhang & Shu (2010); tolerances: round-off (1e-15)
    np.testing.assert_allclose(left[:, 1], qbc[:, 1] + theta * (before[0][:, 1] - qbc[:, 1]),
                               atol=1e-15)
    np.testing.assert_allclose(right[:, 1], qbc[:, 1] + theta * (before[1][:, 1] - qbc[:, 1]),
                               atol=1e-15)
    assert left[0, 1] >= -1e-16 and np.array_equal(left[:, 0], before[0][:, 0])


def test_wet_dry_refuses_a_courant_number_above_the_positivity_bound(capsys):
    assert main(["run", "dam-break", "--set", "h_right=0", "--set", "scheme=weno5",
                 "--nx", "20", "--quiet"]) == 2
    assert "cfl_max <= 0.25" in capsys.readouterr().err


def test_convergence_command_compares_schemes(capsys):
    """`clawlike convergence --scheme classic,weno5`: one row per scheme and grid; the
    observed orders are those of the schemes (2 for classic; about 5 for WENO5 at CFL 0.9,
    Jiang & Shu 1996)."""
    argv = ["convergence", "advection", "--nx", "40,80", "--scheme", "classic,weno5",
            "--set", "cfl=0.9", "--set", "cfl_max=1", "--json"]
    assert main(argv) == 0
    rows = json.loads(capsys.readouterr().out)
    orders = {r["scheme"]: r["observed_order"] for r in rows if r["observed_order"] is not None}
    assert [r["scheme"] for r in rows] == ["classic", "classic", "weno5", "weno5"]
    assert 1.8 < orders["classic"] < 2.5 and orders["weno5"] > 4.5, orders


@pytest.mark.parametrize(("problem", "values"), [
    ("advection", {}),
    ("shallow-simple-wave", {"solver": "hlle"}),
    ("lake-at-rest", {"solver": "fwave", "t_final": 0.1}),
])
def test_numpy_path_matches_the_compiled_path(problem, values):
    """kernel=numpy: the solvers' NumPy ``solve`` and the boundary objects' Python fill
    instead of the compiled kernels and fill; the same scheme, so the same numbers to
    round-off (the kernels and ``solve`` are checked against each other in the solver tests)."""
    common = {"scheme": "weno5", "nx": 64, "frames": 1, **values}
    compiled = clawlike.run(problem, **common)
    plain = clawlike.run(problem, kernel="numpy", **common)
    assert compiled.summary["steps"] == plain.summary["steps"]
    np.testing.assert_allclose(plain.q, compiled.q, rtol=1e-12, atol=1e-13)
