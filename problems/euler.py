"""Gas-dynamics problems for the Euler equations of an ideal gas, q = (ρ, ρu, E).

Shock tubes with exact solutions (``sod``, ``lax``, ``double-rarefaction``,
from :mod:`clawlike.exact_euler`), the shock–entropy-wave interaction
(``shu-osher``, no exact solution: compare with a fine-grid run) and the two
interacting blast waves between walls (``woodward-colella``). The values are
the dimensionless ones of the literature, read in SI units.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from clawlike.boundaries import Wall
from clawlike.errors import ClawlikeInputError
from clawlike.exact_euler import EulerState, conserved, euler_riemann, primitive
from clawlike.problem import Problem, parameter
from clawlike.registry import register_problem

__all__ = ["EulerProblem", "Sod", "Lax", "DoubleRarefaction", "ShuOsher", "WoodwardColella"]

COMPONENTS = ("rho", "rhou", "E")
MOMENTUM = 1


def _gamma():
    return parameter(1.4, units="1", help="ratio of specific heats", minimum=1.0,
                     exclusive_minimum=True)


def _density(value: float, where: str):
    return parameter(value, units="kg m-3", help=f"density {where}", minimum=0.0,
                     exclusive_minimum=True)


def _velocity(value: float, where: str):
    return parameter(value, units="m s-1", help=f"velocity {where}")


def _pressure(value: float, where: str):
    return parameter(value, units="Pa", help=f"pressure {where}", minimum=0.0,
                     exclusive_minimum=True)


@dataclass(frozen=True)
class EulerProblem(Problem):
    """Shared parts of the gas-dynamics problems: γ, components and diagnostics.

    Diagnostics per frame: the integrals of ρ, ρu and E over the domain
    (per unit cross-section: kg m-2, kg m-1 s-1, J m-2) and the minimum
    density and pressure.
    """

    components: ClassVar[tuple[str, ...]] = COMPONENTS
    defaults: ClassVar[dict] = {"solver": "euler-hllc", "nx": 400, "limiter": "mc"}

    gamma: float = _gamma()

    def solver_parameters(self):
        return {"gamma": self.gamma}

    def frame_diagnostics(self, grid, q, aux):
        rho, _, p = primitive(q, self.gamma)
        dx = grid.dx
        return {
            "mass": (float(q[0].sum() * dx), "kg m-2", "integral of the density"),
            "momentum": (float(q[1].sum() * dx), "kg m-1 s-1", "integral of the momentum"),
            "energy": (float(q[2].sum() * dx), "J m-2", "integral of the total energy"),
            "min_density": (float(rho.min()), "kg m-3", "smallest cell density"),
            "min_pressure": (float(p.min()), "Pa", "smallest cell pressure"),
        }


@register_problem("sod")
@dataclass(frozen=True)
class Sod(EulerProblem):
    """A Riemann problem of gas dynamics: Sod's shock tube by default, exact solution.

    Left and right states (ρ, u, p) meet at ``x0``; the exact solution is
    Toro's (2009, ch. 4), see :func:`clawlike.exact_euler.euler_riemann`.
    Sod: x ∈ [0, 1], (1, 0, 1) | (0.125, 0, 0.1) at x0 = 0.5, t = 0.2.
    """

    title = "Sod's shock tube"
    references = ("G. A. Sod, J. Comput. Phys. 27, 1 (1978); E. F. Toro, Riemann Solvers and "
                  "Numerical Methods for Fluid Dynamics, 3rd ed. (2009), ch. 4")
    defaults = {**EulerProblem.defaults, "t_final": 0.2}
    lower: ClassVar[float] = 0.0
    upper: ClassVar[float] = 1.0

    rho_left: float = _density(1.0, "left of x0")
    u_left: float = _velocity(0.0, "left of x0")
    p_left: float = _pressure(1.0, "left of x0")
    rho_right: float = _density(0.125, "right of x0")
    u_right: float = _velocity(0.0, "right of x0")
    p_right: float = _pressure(0.1, "right of x0")
    x0: float = parameter(0.5, units="m", help="initial discontinuity")

    def validate(self):
        if not self.lower < self.x0 < self.upper:
            raise ClawlikeInputError(f"x0 ({self.x0}) must lie inside [{self.lower}, "
                                     f"{self.upper}]")

    def domain(self):
        return self.lower, self.upper

    def states(self) -> tuple[EulerState, EulerState]:
        """The left and right primitive states."""
        return (EulerState(self.rho_left, self.u_left, self.p_left),
                EulerState(self.rho_right, self.u_right, self.p_right))

    def exact_solution(self, x, t):
        return euler_riemann(x, t, *self.states(), self.gamma, self.x0)

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((0, grid.num_cells))


@register_problem("lax")
@dataclass(frozen=True)
class Lax(Sod):
    """Lax's shock tube: x ∈ [−5, 5], (0.445, 0.698, 3.528) | (0.5, 0, 0.571), t = 1.3."""

    title = "Lax's shock tube"
    references = ("P. D. Lax, Comm. Pure Appl. Math. 7, 159 (1954); C.-W. Shu & S. Osher, "
                  "J. Comput. Phys. 83, 32 (1989), example 7")
    defaults = {**EulerProblem.defaults, "t_final": 1.3}
    lower: ClassVar[float] = -5.0
    upper: ClassVar[float] = 5.0

    rho_left: float = _density(0.445, "left of x0")
    u_left: float = _velocity(0.698, "left of x0")
    p_left: float = _pressure(3.528, "left of x0")
    rho_right: float = _density(0.5, "right of x0")
    u_right: float = _velocity(0.0, "right of x0")
    p_right: float = _pressure(0.571, "right of x0")
    x0: float = parameter(0.0, units="m", help="initial discontinuity")


@register_problem("double-rarefaction")
@dataclass(frozen=True)
class DoubleRarefaction(Sod):
    """Two strong rarefactions leaving a near vacuum (Toro's test 2): p* ≈ 0.00189.

    x ∈ [0, 1], (1, −2, 0.4) | (1, 2, 0.4) at x0 = 0.5, t = 0.15. Needs a
    positivity-preserving solver: the others are refused (exit status 2).
    """

    title = "Double rarefaction (near vacuum)"
    references = ("E. F. Toro, Riemann Solvers and Numerical Methods for Fluid Dynamics, "
                  "3rd ed. (2009), §4.3.3, test 2; Einfeldt et al., J. Comput. Phys. 92, "
                  "273 (1991)")
    defaults = {**EulerProblem.defaults, "t_final": 0.15}
    positivity_required = True

    rho_left: float = _density(1.0, "left of x0")
    u_left: float = _velocity(-2.0, "left of x0")
    p_left: float = _pressure(0.4, "left of x0")
    rho_right: float = _density(1.0, "right of x0")
    u_right: float = _velocity(2.0, "right of x0")
    p_right: float = _pressure(0.4, "right of x0")


@register_problem("shu-osher")
@dataclass(frozen=True)
class ShuOsher(EulerProblem):
    """A Mach-3 shock running into a sinusoidal entropy wave (Shu & Osher 1989, example 8).

    x ∈ [−5, 5]: (ρ, u, p) = (3.857143, 2.629369, 10.33333) for x < −4, and
    (1 + ε sin(k x), 0, 1) beyond; t = 1.8. No exact solution: the reference is
    a run on a much finer grid.
    """

    title = "Shu-Osher shock-entropy wave interaction"
    references = "C.-W. Shu & S. Osher, J. Comput. Phys. 83, 32 (1989), example 8"
    defaults = {**EulerProblem.defaults, "t_final": 1.8}

    amplitude: float = parameter(0.2, units="1", help="relative amplitude ε of the density wave",
                                 minimum=0.0, maximum=0.9)
    wavenumber: float = parameter(5.0, units="m-1", help="wavenumber k of the density wave",
                                  minimum=0.0)

    def domain(self):
        return -5.0, 5.0

    def _state(self, x):
        behind = x < -4.0
        rho = np.where(behind, 3.857143, 1.0 + self.amplitude * np.sin(self.wavenumber * x))
        u = np.where(behind, 2.629369, 0.0)
        p = np.where(behind, 10.33333, 1.0)
        return conserved(rho, u, p, self.gamma)

    def initial_state(self, grid):
        nodes, weights = np.polynomial.legendre.leggauss(8)
        xs = grid.centers[:, None] + 0.5 * grid.dx * nodes[None, :]
        q = self._state(xs.ravel()).reshape(3, grid.num_cells, nodes.size)
        return 0.5 * (q * weights).sum(axis=-1), np.zeros((0, grid.num_cells))


@register_problem("woodward-colella")
@dataclass(frozen=True)
class WoodwardColella(EulerProblem):
    """Two blast waves between reflecting walls (Woodward & Colella 1984).

    x ∈ [0, 1], ρ = 1, u = 0 and p = 1000 for x < 0.1, 0.01 in between and
    100 for x > 0.9; walls at both ends; t = 0.038 (after the collision).
    """

    title = "Woodward-Colella interacting blast waves"
    references = "P. Woodward & P. Colella, J. Comput. Phys. 54, 115 (1984), §IVa"
    defaults = {**EulerProblem.defaults, "t_final": 0.038}

    p_left: float = _pressure(1000.0, "for x < 0.1")
    p_middle: float = _pressure(0.01, "for 0.1 < x < 0.9")
    p_right: float = _pressure(100.0, "for x > 0.9")

    def domain(self):
        return 0.0, 1.0

    def boundaries(self):
        return Wall(reflect=(MOMENTUM,)), Wall(reflect=(MOMENTUM,))

    def initial_state(self, grid):
        edges = grid.edges
        # exact cell averages of the piecewise-constant pressure
        fraction_left = np.clip((0.1 - edges[:-1]) / grid.dx, 0.0, 1.0)
        fraction_right = np.clip((edges[1:] - 0.9) / grid.dx, 0.0, 1.0)
        p = (self.p_left * fraction_left + self.p_right * fraction_right
             + self.p_middle * (1.0 - fraction_left - fraction_right))
        n = grid.num_cells
        return conserved(np.ones(n), np.zeros(n), p, self.gamma), np.zeros((0, n))

