"""Scalar and linear validation problems with exact solutions: advection, acoustics, Burgers."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from clawlike.boundaries import Periodic
from clawlike.exact import burgers_riemann
from clawlike.problem import Problem, parameter
from clawlike.registry import register_problem

__all__ = ["SmoothAdvection", "AcousticPulse", "BurgersProblem"]


@register_problem("advection")
@dataclass(frozen=True)
class SmoothAdvection(Problem):
    """Advection of a smooth periodic profile q₀(x) = 1 + ½ sin(2πk x) on [0, 1].

    Exact solution q(x, t) = q₀(x − u t) (periodic).
    """

    title = "Linear advection of a smooth periodic profile"
    references = "LeVeque (2002), Finite Volume Methods for Hyperbolic Problems, ch. 6"
    defaults = {"solver": "advection", "nx": 200, "t_final": 1.0, "limiter": "mc"}

    u: float = parameter(1.0, units="m s-1", help="advection speed")
    wavenumber: int = parameter(1, units="1", help="periods of the sine in [0, 1]", minimum=1)
    amplitude: float = parameter(0.5, units="1", help="amplitude of the sine", minimum=0.0)

    def domain(self):
        return 0.0, 1.0

    def solver_parameters(self):
        return {"u": self.u}

    def boundaries(self):
        return Periodic(), Periodic()

    def _profile(self, x):
        return 1.0 + self.amplitude * np.sin(2.0 * math.pi * self.wavenumber * x)

    def exact_solution(self, x, t):
        return self._profile(np.mod(np.asarray(x) - self.u * t, 1.0))[None]

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((0, grid.num_cells))


@register_problem("acoustics")
@dataclass(frozen=True)
class AcousticPulse(Problem):
    """A Gaussian pressure pulse at rest splitting into two acoustic waves on [−1, 1].

    Exact solution: p = ½(p₀(x − ct) + p₀(x + ct)), u = (p₀(x − ct) − p₀(x + ct))/(2Z),
    with c = √(K/ρ) and Z = ρc; the domain is periodic.
    """

    title = "Acoustic pulse"
    references = "LeVeque (2002) §2.8, §3.9"
    defaults = {"solver": "acoustics", "nx": 200, "t_final": 0.5, "limiter": "mc"}

    rho: float = parameter(1.0, units="kg m-3", help="density", minimum=0.0,
                           exclusive_minimum=True)
    bulk: float = parameter(1.0, units="Pa", help="bulk modulus", minimum=0.0,
                            exclusive_minimum=True)
    width: float = parameter(0.1, units="m", help="Gaussian half-width of the pulse",
                             minimum=0.0, exclusive_minimum=True)

    def domain(self):
        return -1.0, 1.0

    def solver_parameters(self):
        return {"rho": self.rho, "bulk": self.bulk}

    def boundaries(self):
        return Periodic(), Periodic()

    def _pulse(self, x):
        x = np.mod(np.asarray(x) + 1.0, 2.0) - 1.0
        return np.exp(-((x / self.width) ** 2))

    def exact_solution(self, x, t):
        c = math.sqrt(self.bulk / self.rho)
        impedance = self.rho * c
        right, left = self._pulse(x - c * t), self._pulse(x + c * t)
        return np.array([0.5 * (right + left), 0.5 * (right - left) / impedance])

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((0, grid.num_cells))


@register_problem("burgers")
@dataclass(frozen=True)
class BurgersProblem(Problem):
    """Burgers' equation: a Riemann problem (shock or rarefaction) on [−1, 1].

    ``q_left > q_right`` gives a shock moving at (q_l + q_r)/2, otherwise a
    rarefaction fan q = x/t (transonic when q_l < 0 < q_r).
    """

    title = "Burgers' equation Riemann problem"
    references = "LeVeque (2002) §11.2, §12.2"
    defaults = {"solver": "burgers", "nx": 200, "t_final": 0.5, "limiter": "mc"}

    q_left: float = parameter(1.0, units="1", help="state left of x0")
    q_right: float = parameter(0.0, units="1", help="state right of x0")
    x0: float = parameter(0.0, units="m", help="initial discontinuity")

    def domain(self):
        return -1.0, 1.0

    def exact_solution(self, x, t):
        return burgers_riemann(x, t, self.q_left, self.q_right, self.x0)

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((0, grid.num_cells))
