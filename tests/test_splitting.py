"""Fractional-step splitting and the generic source integrators.

The test problem is advection with a spatially varying decay,
q_t + u q_x = −λ(x) q, λ(x) = 1 + ½ sin(2πx), whose exact solution along
characteristics is q₀(x − ut) exp(−∫₀ᵗ λ(x − u(t − s)) ds). The two
operators do not commute, so Godunov splitting is first order in time and
Strang splitting second order (LeVeque 2002 §17.3-17.5). Observed orders are asserted in
bands around the expected p (p − 0.1 for second order; 1 − 0.2 ... 1 + 0.3 for first
order, which admits the pre-asymptotic range); at commit 03689eb they measured 2.02
(exact, rk2, trbdf2 with Strang), 1.004 (Godunov) and 1.006 (Euler with Godunov).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

import clawlike
from clawlike.problems.simple import SmoothAdvection
from clawlike.source_base import SourceTerm


@dataclass(frozen=True)
class VaryingDecay(SourceTerm):
    """q_t = −λ(x) q with an exact update and a right-hand side."""

    changes = ("q",)
    has_exact = True
    has_rhs = True
    x: np.ndarray = None

    def rate(self, x):
        return 1.0 + 0.5 * np.sin(2.0 * math.pi * x)

    def step_exact(self, ctx, t, dt):
        ctx.q[0] *= np.exp(-self.rate(ctx.x) * dt)

    def rhs(self, q, aux, x, t):
        return -self.rate(x)[None] * q


@dataclass(frozen=True)
class DecayingAdvection(SmoothAdvection):
    defaults = {**SmoothAdvection.defaults, "t_final": 0.5}

    def sources(self, settings):
        return [VaryingDecay(x=self.grid(settings.nx or None).centers)]

    def exact_solution(self, x, t):
        x = np.asarray(x)
        u = self.u
        integral = t - 0.5 / (2 * math.pi * u) * (np.cos(2 * math.pi * x)
                                                  - np.cos(2 * math.pi * (x - u * t)))
        return super().exact_solution(x, t) * np.exp(-integral)[None]


def error(nx, splitting, integrator="exact", cfl=0.9):
    sim = clawlike.simulation(DecayingAdvection(), nx=nx, splitting=splitting,
                              integrator=integrator, frames=1, limiter="none", cfl=cfl)
    result = sim.run()
    exact = sim.problem.cell_average_exact(sim.grid, result.t)
    return np.abs(result.q - exact).sum() * sim.grid.dx


def order(splitting, integrator="exact"):
    e = [error(nx, splitting, integrator) for nx in (100, 400)]
    return math.log(e[0] / e[1]) / math.log(4.0)


# Orders from theory: Strang splitting is second order, Godunov (Lie) splitting first order
# (LeVeque 2002 §17.3-17.4). Observed at commit 27eca94: 2.02 (strang with exact, rk2 and
# trbdf2), 1.004 (godunov), 1.006 (godunov + euler); the bands allow ±0.1 (second order)
# and the first-order band 0.8-1.3.
@pytest.mark.validation
def test_strang_is_second_order():
    assert order("strang") >= 1.9


@pytest.mark.validation
def test_godunov_is_first_order_in_time():
    # theoretical order 1 (LeVeque 2002 §17.3), band 0.8-1.3 (module docstring; 1.004 observed)
    assert 0.8 <= order("godunov") <= 1.3


@pytest.mark.validation
@pytest.mark.parametrize("integrator", ["rk2", "trbdf2"])
def test_second_order_integrators_with_strang(integrator):
    # theoretical order 2 (LeVeque 2002 §17.4), band >= 1.9 (module docstring; 2.02 observed)
    assert order("strang", integrator) >= 1.9


@pytest.mark.validation
def test_euler_integrator_converges():
    # theoretical order 1 (Godunov splitting, forward Euler); band >= 0.8 (module docstring)
    assert order("godunov", "euler") >= 0.8


#: Regression values recorded at commit 03689eb: L1 errors at 200 cells.
ERRORS_200 = {"strang": 1.9890561787777872e-05, "godunov": 0.0008760694324535284}


@pytest.mark.validation
@pytest.mark.regression
def test_strang_is_more_accurate_than_godunov():
    """Strang beats Godunov (second against first order in Δt; validation), both errors
    pinned to 1e-6 relative (ERRORS_200, regression)."""
    strang, godunov = error(200, "strang"), error(200, "godunov")
    assert strang < godunov
    assert strang == pytest.approx(ERRORS_200["strang"], rel=1e-6)
    assert godunov == pytest.approx(ERRORS_200["godunov"], rel=1e-6)
