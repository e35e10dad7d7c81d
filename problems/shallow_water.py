"""Shallow-water validation problems: dam break (exact) and lake at rest."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from clawlike.boundaries import Extrapolation, Wall
from clawlike.errors import ClawlikeInputError
from clawlike.exact import dam_break
from clawlike.problem import Problem, parameter
from clawlike.registry import register_problem

__all__ = ["DamBreak", "LakeAtRest"]

DRY_TOLERANCE = 1e-6  # m, as in docs/model.md §5


@register_problem("dam-break")
@dataclass(frozen=True)
class DamBreak(Problem):
    """The Stoker (wet, h_r > 0) or Ritter (dry, h_r = 0) dam break on a flat bed.

    Default as Clawpack's shallow-water example: x ∈ [−5, 5], h_l = 3, h_r = 1,
    g = 1, t = 2.
    """

    title = "Dam break (Stoker / Ritter)"
    references = ("Stoker (1957), Water Waves; Ritter (1892), Z. Ver. Dtsch. Ing. 36; "
                  "LeVeque (2002) §13.9")
    defaults = {"solver": "roe", "nx": 400, "t_final": 2.0, "limiter": "vanleer"}
    components = ("h", "hu")

    h_left: float = parameter(3.0, units="m", help="depth left of the dam", minimum=0.0,
                              exclusive_minimum=True)
    h_right: float = parameter(1.0, units="m", help="depth right of the dam (0: dry bed)",
                               minimum=0.0)
    x_dam: float = parameter(0.0, units="m", help="dam position")
    g: float = parameter(1.0, units="m s-2", help="gravity", minimum=0.0,
                         exclusive_minimum=True)
    lower: float = parameter(-5.0, units="m", help="left end of the channel")
    upper: float = parameter(5.0, units="m", help="right end of the channel")

    def validate(self):
        if self.h_right >= self.h_left:
            raise ClawlikeInputError(
                f"h_right ({self.h_right}) must be below h_left ({self.h_left})")
        if not self.lower < self.upper:
            raise ClawlikeInputError(
                f"lower ({self.lower}) must be below upper ({self.upper})")
        if not self.lower < self.x_dam < self.upper:
            raise ClawlikeInputError(f"x_dam ({self.x_dam}) must lie inside "
                                     f"[{self.lower}, {self.upper}]")

    def domain(self):
        return self.lower, self.upper

    def solver_parameters(self):
        return {"g": self.g, "dry_tolerance": DRY_TOLERANCE}

    def exact_solution(self, x, t):
        return dam_break(x, t, self.h_left, self.h_right, self.g, self.x_dam)

    def initial_state(self, grid):
        q = self.cell_average_exact(grid, 0.0)
        return q, np.zeros((1, grid.num_cells))

    def boundaries(self):
        return Extrapolation(), Extrapolation()


@register_problem("lake-at-rest")
@dataclass(frozen=True)
class LakeAtRest(Problem):
    """Still water (u = 0, h + b = η) over a bed with steps and slopes.

    A well-balanced solver keeps it at rest to round-off. With ``dry_island``
    a bed step rises above the surface, so wet and dry cells meet.
    """

    title = "Lake at rest over steps and slopes"
    references = "LeVeque (1998), J. Comput. Phys. 146; Audusse et al. (2004), SIAM J. Sci. Comput."
    defaults = {"solver": "hydrostatic-hll", "nx": 200, "t_final": 1.0, "limiter": "mc"}
    components = ("h", "hu")
    required_aux = ("b",)

    surface: float = parameter(1.0, units="m", help="still free-surface elevation η",
                               minimum=0.0, exclusive_minimum=True)
    step_height: float = parameter(0.4, units="m", help="height of the bed steps", minimum=0.0)
    dry_island: bool = parameter(False, units="", help="add a bed block above the surface")
    g: float = parameter(9.81, units="m s-2", help="gravity", minimum=0.0,
                         exclusive_minimum=True)

    def validate(self):
        if self.step_height * 1.5 >= self.surface:
            raise ClawlikeInputError("step_height must stay below 2/3 of the surface "
                                     "(the island option is the way to make dry cells)")

    def domain(self):
        return 0.0, 1.0

    def solver_parameters(self):
        return {"g": self.g, "dry_tolerance": DRY_TOLERANCE}

    def bed(self, x):
        """Bed elevation b(x) [m]: two steps, a linear ramp, and optionally an island."""
        b = np.zeros_like(x)
        b[(x > 0.1) & (x < 0.25)] = self.step_height
        b[(x >= 0.25) & (x < 0.3)] = 0.5 * self.step_height
        ramp = (x >= 0.4) & (x < 0.6)
        b[ramp] = 1.5 * self.step_height * (x[ramp] - 0.4) / 0.2
        b[(x >= 0.6) & (x < 0.7)] = 1.5 * self.step_height
        if self.dry_island:
            b[(x >= 0.8) & (x < 0.85)] = 1.2 * self.surface
        return b

    def initial_state(self, grid):
        b = self.bed(grid.centers)
        h = np.maximum(self.surface - b, 0.0)
        return np.array([h, np.zeros_like(h)]), b[None]

    def boundaries(self):
        return Wall(reflect=(1,)), Wall(reflect=(1,))


@register_problem("shallow-riemann")
@dataclass(frozen=True)
class ShallowRiemann(Problem):
    """A general shallow-water Riemann problem on a flat bed, with its exact solution.

    Covers shocks, rarefactions, dry states and the formation of a vacuum (a
    double rarefaction with u_r − u_l >= 2(c_l + c_r)).
    """

    title = "Shallow-water Riemann problem (exact, dry states and vacuum)"
    references = "Toro (2001), Shock-Capturing Methods for Free-Surface Shallow Flows, ch. 5"
    defaults = {"solver": "hlle", "nx": 400, "t_final": 0.5, "limiter": "mc"}
    components = ("h", "hu")

    h_left: float = parameter(1.0, units="m", help="depth left of x = 0", minimum=0.0)
    u_left: float = parameter(-1.9, units="m s-1", help="velocity left of x = 0")
    h_right: float = parameter(1.0, units="m", help="depth right of x = 0", minimum=0.0)
    u_right: float = parameter(1.9, units="m s-1", help="velocity right of x = 0")
    g: float = parameter(1.0, units="m s-2", help="gravity", minimum=0.0,
                         exclusive_minimum=True)
    half_width: float = parameter(2.0, units="m", help="domain is [-half_width, half_width]",
                                  minimum=0.0, exclusive_minimum=True)

    def validate(self):
        if self.h_left == 0 and self.h_right == 0:
            raise ClawlikeInputError("h_left and h_right cannot both be 0")

    def domain(self):
        return -self.half_width, self.half_width

    def solver_parameters(self):
        return {"g": self.g, "dry_tolerance": DRY_TOLERANCE}

    def exact_solution(self, x, t):
        from clawlike.exact import shallow_water_riemann

        return shallow_water_riemann(x, t, self.h_left, self.u_left, self.h_right,
                                     self.u_right, self.g)

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((1, grid.num_cells))

