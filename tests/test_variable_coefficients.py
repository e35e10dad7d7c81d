"""Variable coefficients: acoustics in a heterogeneous medium and a capacity function.

Sources of the asserted numbers: the exact reflection and transmission
coefficients R = (Z_r − Z_l)/(Z_l + Z_r), T = 2 Z_r/(Z_l + Z_r) (LeVeque 2002
§9.8) with the pulse integrals they imply; the uniform-medium solver
(:class:`~clawlike.riemann.acoustics.Acoustics`, written separately); the
exact solution of advection (order of convergence, issue 14: ≥ 1.9 with
order 2); conservation of Σ κ Q Δξ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

import clawlike
from clawlike.errors import ClawlikeInputError
from clawlike.registry import problems, riemann_solvers
from clawlike.riemann.acoustics import Acoustics
from clawlike.riemann.acoustics_variable import VariableAcoustics

PRESSURE = 0


@pytest.mark.validation
@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_interface_reflects_and_transmits_with_the_exact_coefficients(kernel):
    """Once the pulses have separated, ∫_{x<0} p dx = R ∫ f and ∫_{x>0} p dx = T (c_r/c_l) ∫ f
    (the transmitted pulse is stretched by c_r/c_l); R = 0.6, T = 1.6 by default."""
    result = clawlike.run("acoustics-interface", nx=350, kernel=kernel, frames=1)
    problem = result.problem
    (c_l, _), (c_r, _) = problem.medium()
    reflection, transmission = problem.coefficients()
    assert (reflection, transmission) == pytest.approx((0.6, 1.6), rel=1e-15)
    left = result.grid.centers < 0.0
    incident = result.frames_q[0][PRESSURE].sum()
    measured_r = result.q[PRESSURE][left].sum() / incident
    measured_t = result.q[PRESSURE][~left].sum() / incident / (c_r / c_l)
    # the measured pulse integrals converge to R and T: errors 2.0e-4, 3.6e-5, 5.1e-6 (R)
    # and 1.3e-4, 2.4e-5, 3.4e-6 (T) at 175, 350, 700 cells (d330f6b, compiled kernel),
    # order ~2.5, the leakage of the second-order scheme's smeared pulses across x = 0;
    # 1e-4 at 350 cells bounds it (factor 2.8) and catches a coefficient off by 1e-4
    assert abs(measured_r - reflection) <= 1e-4
    assert abs(measured_t - transmission) <= 1e-4


@pytest.mark.validation
def test_interface_converges_to_the_exact_pulses():
    errors = []
    for nx in (175, 350):
        result = clawlike.run("acoustics-interface", nx=nx, frames=1)
        exact = result.problem.cell_average_exact(result.grid, result.t)
        errors.append(np.abs(result.q[PRESSURE] - exact[PRESSURE]).sum() * result.grid.dx)
    assert errors[1] < errors[0] / 2.0  # above first order on a smooth pulse


@pytest.mark.validation
def test_middle_state_carries_the_transmitted_pressure():
    """A unit right-going wave (Z_l, 1) meeting rest: the state between the two waves has
    p = T Z_l and the reflected wave carries R (LeVeque 2002 §9.8)."""
    aux_l, aux_r = np.array([[1.0], [1.0]]), np.array([[2.0], [8.0]])  # Z = 1 | 4
    q_l, q_r = np.array([[1.0], [1.0]]), np.zeros((2, 1))
    waves, speeds, _, _ = VariableAcoustics().solve(q_l, q_r, aux_l, aux_r)
    z_l, z_r = 1.0, 4.0
    transmission, reflection = 2 * z_r / (z_l + z_r), (z_r - z_l) / (z_l + z_r)
    middle = q_l[:, 0] + waves[:, 0, 0]
    assert middle[PRESSURE] == pytest.approx(transmission * z_l, rel=1e-14)
    assert waves[1, 0, 0] == pytest.approx(-reflection, rel=1e-14)  # W_1 = α_1 (−Z_l, 1)
    np.testing.assert_allclose(speeds[:, 0], [-1.0, 2.0], rtol=1e-15)


@pytest.mark.validation
def test_uniform_medium_reduces_to_the_acoustics_solver(rng):
    n = 40
    q_l, q_r = rng.normal(size=(2, 2, n))
    rho, bulk = 1.7, 3.1
    aux = np.array([np.full(n, rho), np.full(n, bulk)])
    got = VariableAcoustics().solve(q_l, q_r, aux, aux)
    expected = Acoustics(rho=rho, bulk=bulk).solve(q_l, q_r, np.zeros((0, n)), np.zeros((0, n)))
    # the same eigen-decomposition (LeVeque 2002 §9.6 with equal sides); round-off of a few
    # operations on O(1) values
    for a, b in zip(got, expected, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-14)


def test_plain_acoustics_is_refused_for_the_interface(capsys):
    from clawlike.cli import main

    assert main(["run", "acoustics-interface", "--solver", "acoustics"]) == 2
    assert "acoustics-variable" in capsys.readouterr().err


# ---------------------------------------------------------------------------
# Capacity function
# ---------------------------------------------------------------------------


def weighted_error(result) -> float:
    """L1 error over the physical cells, Σ κ_i |Q_i − exact_i| Δξ."""
    exact = result.problem.cell_average_exact(result.grid, result.t)
    return float((result.aux[0] * np.abs(result.q[0] - exact[0])).sum() * result.grid.dx)


def observed_order(kernel: str = "compiled", **values) -> float:
    errors = [weighted_error(clawlike.run("stretched-advection", nx=nx, kernel=kernel,
                                          frames=1, **values)) for nx in (100, 400)]
    return math.log(errors[0] / errors[1]) / math.log(4.0)


@pytest.mark.validation
@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
def test_stretched_grid_converges_at_the_uniform_order(kernel):
    """Issue 14: order ≥ 1.9 with the classic second-order scheme on the stretched grid
    (cell widths vary by a factor 3), as on the uniform one (stretch 0).

    Band: the theoretical order 2 of the classic scheme on a smooth solution (LeVeque 2002
    §6.16 for the capacity form), observed within 0.1 below it, and the two orders within
    0.2 of each other (the stretching may change the error's constant, not its order)."""
    stretched, uniform = observed_order(kernel), observed_order(kernel, stretch=0.0)
    assert stretched >= 1.9 and uniform >= 1.9
    assert abs(stretched - uniform) < 0.2


@pytest.mark.validation
def test_capacity_update_conserves_the_physical_integral():
    result = clawlike.run("stretched-advection", nx=64, frames=3)
    mass = result.diagnostics["mass"][0]
    # conservation law (capacity-form update, LeVeque 2002 §6.16): summation round-off only
    np.testing.assert_allclose(mass, mass[0], rtol=1e-13)
    assert mass[0] == pytest.approx(1.0, rel=1e-13)  # ∫₀¹ (1 + A sin 2πx) dx = 1


@dataclass(frozen=True)
class WithoutCapacity(problems.get("stretched-advection")):
    """The same stretched grid with the capacity left out of the update."""

    capacity_aux = None


@pytest.mark.validation
def test_leaving_the_capacity_out_does_not_converge():
    """Without κ the scheme advects at u/κ in physical space: an O(1) error that refinement
    does not reduce (the check that the capacity hook is really used)."""
    errors = [weighted_error(clawlike.run(WithoutCapacity(), nx=nx, frames=1))
              for nx in (100, 400)]
    # the property: an O(1) error that refinement does not halve (a converging run would
    # fall by 4-16 from 100 to 400 cells); 1e-2 is far above a converged run's error
    assert errors[1] > 0.5 * errors[0] and errors[1] > 1e-2


def test_a_non_positive_capacity_is_refused():
    @dataclass(frozen=True)
    class BadCapacity(problems.get("stretched-advection")):
        def initial_state(self, grid):
            q, aux = super().initial_state(grid)
            aux[0, 3] = 0.0
            return q, aux

    with pytest.raises(ClawlikeInputError, match="capacity"):
        clawlike.simulation(BadCapacity())


def test_capacity_is_refused_with_the_positivity_fallback():
    """A solver with a positive component (the depth) withdraws corrections in a way that
    ignores κ, so the combination is refused rather than run wrongly."""
    assert riemann_solvers.get("hlle").positive_component is not None

    @dataclass(frozen=True)
    class StretchedWater(problems.get("stretched-advection")):
        def solver_parameters(self):  # the shallow-water solver's own (issue #12 contract)
            return {"g": 9.81, "dry_tolerance": 1e-6}

        def initial_state(self, grid):
            q, aux = super().initial_state(grid)
            return np.stack([q[0], np.zeros_like(q[0])]), aux

    with pytest.raises(ClawlikeInputError, match="capacity"):
        clawlike.simulation(StretchedWater(), solver="hlle")
