"""Granular-flow problems (MODEL.md §6-7): Mangeney's dam break and the column collapses.

- ``mangeney``: granular dam break on an incline with Coulomb friction, exact
  solution of Mangeney, Heinrich & Roche (2000);
- ``larrieu-collapse``: the raining column of Larrieu et al. (2006) with
  Coulomb friction (no sedimentation, no wedge, rain momentum off);
- ``sedimenting-collapse``: the sedimenting shallow-water model of Doyle et
  al. (2007) with its best-match defaults (MODEL.md §6).

The collapses share :class:`ColumnCollapse` (parameters, sources, initial
state) and :class:`CollapseMonitor` (the per-step diagnostics of MODEL.md §5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from clawlike.boundaries import Extrapolation, Wall
from clawlike.errors import ClawlikeInputError
from clawlike.exact import mangeney, mangeney_front
from clawlike.grid import Grid
from clawlike.problem import Monitor, Problem, parameter
from clawlike.registry import register_problem, riemann_solvers
from clawlike.sources.granular import (
    CoulombFriction,
    PositivityClip,
    PouliquenFriction,
    RainingColumn,
    Sedimentation,
    WedgeRemoval,
    front_position,
    lock_weights,
)

__all__ = [
    "Mangeney",
    "ColumnCollapse",
    "LarrieuCollapse",
    "SedimentingCollapse",
    "CollapseMonitor",
    "H_DRY",
    "H_FRONT",
    "PRELAYER",
    "INITIAL_LAYER",
]

H_DRY = 1e-6  #: dry tolerance h_dry [m] (MODEL.md §5)
H_FRONT = 1e-4  #: flowing-layer minimum thickness h_front [m] (MODEL.md §5)
PRELAYER = 1e-8  #: Doyle et al.'s prelayer ε [m] (MODEL.md §2, §5)
INITIAL_LAYER = 0.1  #: initial lock layer h_i / x0 (MODEL.md §3.2)
#: Solvers that keep h ≥ 0 by construction; any other gets a counted positivity clip.
POSITIVE_SOLVERS = ("hydrostatic-hll", "hlle")
DEPTH, MOMENTUM, DEPOSIT = 0, 1, 0
NAN = float("nan")


def _solver_name(problem: Problem, settings: Any) -> str:
    return getattr(settings, "solver", "") or problem.defaults.get("solver", "")


def _needs_clip(name: str, order: int) -> bool:
    """True unless the named solver is positivity preserving at this order.

    At order 2 the wave-propagation step withdraws the correction fluxes around a
    cell they would make negative (:func:`clawlike.wavestep.withdraw_corrections`),
    so a positive solver stays positive; order 2 still gets the counted clip as a
    safety net (its ``clipped_m2`` is 0 for the default scene).
    """
    if order == 2:
        return True
    if name in POSITIVE_SOLVERS:
        return False
    cls = riemann_solvers.get(name) if name in riemann_solvers else None
    return not getattr(cls, "positivity_preserving", False)


# -- Mangeney -------------------------------------------------------------------------------
@register_problem("mangeney")
@dataclass(frozen=True)
class Mangeney(Problem):
    """Granular dam break on an incline with Coulomb friction (MODEL.md §7).

    An infinite reservoir h0 for x < 0 released at t = 0 onto a dry slope θ with
    friction angle δ. The numerical front (``front_position_m``) is the right
    edge of the furthest cell with h > ``front_threshold`` (default h_front =
    1e-4 m, MODEL.md §5); ``l1_error_rel`` is Σ|h − h̄_exact| / Σ h̄_exact over the
    domain, h̄_exact the exact cell averages (8-point Gauss-Legendre).
    The domain must contain the rarefaction tail −c0 t + m t²/2 and the front
    2c0 t + m t²/2 at t_final (checked when the sources are built).
    """

    title = "Granular dam break on an incline (Mangeney et al. 2000)"
    references = (
        "Mangeney, Heinrich & Roche (2000), Pure Appl. Geophys. 157, 1081; "
        "Savage & Hutter (1989), J. Fluid Mech. 199, 177"
    )
    # t = 6 s: the flow then spans ~235 m, so that even the coarsest grid of the
    # convergence table (Δx = 5 m) resolves it with ~47 cells
    components = ("h", "hu")
    defaults = {"solver": "hydrostatic-hll", "nx": 1550, "t_final": 6.0, "frames": 6}

    h0: float = parameter(
        20.0, units="m", help="reservoir thickness", minimum=0.0, exclusive_minimum=True
    )
    theta: float = parameter(30.0, units="degree", help="slope angle θ", minimum=0.0, maximum=89.0)
    delta: float = parameter(
        10.0, units="degree", help="basal friction angle δ (μ = tan δ)", minimum=0.0, maximum=89.0
    )
    g: float = parameter(9.81, units="m s-2", help="gravity", minimum=0.0, exclusive_minimum=True)
    lower: float = parameter(-60.0, units="m", help="left end (inside the reservoir)")
    upper: float = parameter(250.0, units="m", help="right end (downslope)")
    front_threshold: float = parameter(
        H_FRONT,
        units="m",
        help="h above which a cell counts for the front",
        minimum=0.0,
        exclusive_minimum=True,
    )

    def validate(self) -> None:
        if not self.lower < 0.0 < self.upper:
            raise ClawlikeInputError(f"need lower < 0 < upper, got {self.lower}, {self.upper}")
        if self.acceleration <= 0.0:
            raise ClawlikeInputError(
                f"the exact solution needs tan(delta) < tan(theta) (u > 0 everywhere); got "
                f"theta={self.theta}, delta={self.delta}"
            )

    @property
    def acceleration(self) -> float:
        """m = g sinθ − g cosθ tanδ [m s-2]."""
        th, de = math.radians(self.theta), math.radians(self.delta)
        return self.g * (math.sin(th) - math.cos(th) * math.tan(de))

    def domain(self):
        return self.lower, self.upper

    def solver_parameters(self):
        return {"g": self.g * math.cos(math.radians(self.theta)), "dry_tolerance": H_DRY}

    def exact_solution(self, x, t):
        return mangeney(x, t, self.h0, self.theta, self.delta, self.g)

    def initial_state(self, grid):
        return self.cell_average_exact(grid, 0.0), np.zeros((1, grid.num_cells))

    def sources(self, settings):
        t = getattr(settings, "t_final", 0.0)
        c0 = math.sqrt(self.g * math.cos(math.radians(self.theta)) * self.h0)
        tail = -c0 * t + 0.5 * self.acceleration * t * t
        front = mangeney_front(t, self.h0, self.theta, self.delta, self.g)
        if tail < self.lower or front > self.upper:
            raise ClawlikeInputError(
                f"at t_final={t} s the rarefaction spans [{tail:.4g}, {front:.4g}] m, outside "
                f"the domain [{self.lower}, {self.upper}]; enlarge lower/upper"
            )
        return [
            CoulombFriction(
                g=self.g,
                slope=self.theta,
                mu=math.tan(math.radians(self.delta)),
                dry_tolerance=H_DRY,
            )
        ]

    def active_component(self):
        return (DEPTH, H_DRY)

    def front(self, grid: Grid, h: np.ndarray) -> float:
        """Numerical front [m]: right edge of the furthest cell with h > front_threshold."""
        return front_position(h, grid.edges[1:], self.front_threshold)

    def frame_diagnostics(self, grid, q, aux):
        return {"front_position": (self.front(grid, q[DEPTH]), "m", "flow front position")}

    def summary(self, result):
        t = result.t
        exact = self.cell_average_exact(result.grid, t)[DEPTH]
        h = result.q[DEPTH]
        return {
            "front_position_m": self.front(result.grid, h),
            "exact_front_position_m": mangeney_front(t, self.h0, self.theta, self.delta, self.g),
            "l1_error_rel": float(np.abs(h - exact).sum() / exact.sum()),
        }


# -- the column collapses -----------------------------------------------------------------------
#: Cells beyond the material extent looked at each step for new material; the
#: update of a cell reaches two cells on each side (second order), so 4 is ample.
EXTENT_LOOKAHEAD = 4


@numba.njit(cache=True)
def _collapse_scan(q, aux, extent, far_h, far_hu, far_b, front_threshold, rest_speed):
    """One step of :meth:`CollapseMonitor.after_step` over the material extent (Numba).

    Cells ``extent:`` hold the far-field state (far_h, far_hu, far_b) untouched
    since t = 0; the extent first grows over any cell just beyond it that no
    longer does. Returns ``(extent, front_cell, min_h, total_mass / dx,
    any_flowing, any_moving, b_wall, h_wall + b_wall)`` for the whole grid, the
    far field included:
    front_cell the last cell with h + b > front_threshold (or -1), and a cell
    flows where h > front_threshold and moves where also |hu|/h > rest_speed.
    The total is a compensated (Neumaier) sum.
    """
    n = q.shape[1]
    j = extent
    while j < n and j < extent + EXTENT_LOOKAHEAD:
        if q[DEPTH, j] != far_h or q[MOMENTUM, j] != far_hu or aux[DEPOSIT, j] != far_b:
            extent = j + 1
        j += 1
    front = -1
    min_h = np.inf
    total = 0.0
    compensation = 0.0
    flowing = False
    moving = False
    for i in range(extent):
        h = q[DEPTH, i]
        cell_total = h + aux[DEPOSIT, i]
        if cell_total > front_threshold:
            front = i
        if h < min_h:
            min_h = h
        sum_new = total + cell_total
        if abs(total) >= abs(cell_total):
            compensation += (total - sum_new) + cell_total
        else:
            compensation += (cell_total - sum_new) + total
        total = sum_new
        if h > front_threshold:
            flowing = True
            if abs(q[MOMENTUM, i]) / h > rest_speed:
                moving = True
    if extent < n:
        far_total = far_h + far_b
        if far_total > front_threshold:
            front = n - 1
        min_h = min(min_h, far_h)
        total += (n - extent) * far_total
        if far_h > front_threshold:
            flowing = True
            moving = moving or abs(far_hu) / far_h > rest_speed
    back = q[DEPTH, 0] + aux[DEPOSIT, 0]
    return extent, front, min_h, total + compensation, flowing, moving, aux[DEPOSIT, 0], back


def _front_since(since: dict[str, float], cell: int, t: float) -> dict[str, float]:
    """Update ``{F: time since which |front cell − F| <= 1}`` when the front moves to ``cell``.

    Only the candidates F = cell − 1, cell, cell + 1 can be the final front cell's
    neighbourhood from now on; one that was a candidate before keeps its time,
    a new one starts at t. (Keys are strings: the memory is JSON.)

    >>> s = _front_since({}, 10, 0.0)
    >>> s = _front_since(s, 11, 0.5)
    >>> s = _front_since(s, 12, 0.7)
    >>> s["11"], s["12"], s["13"]
    (0.0, 0.5, 0.7)
    """
    return {str(f): since.get(str(f), t) for f in (cell - 1, cell, cell + 1)}


class CollapseMonitor(Monitor):
    """Per-step diagnostics of a column collapse (MODEL.md §5) and its stop condition.

    Parameters
    ----------
    grid : Grid
        The run's grid; cell 0 is at the back wall.
    initial_front_cell : int
        Index of the front cell at t = 0.
    base_mass : float
        h_i x0 + prelayer volume [m²].
    rain : RainingColumn
        The rain (for t_r and the rained volume up to t).
    wedge : bool
        A wedge is on: t_w is the first time the deposit appears at the wall
        (b(cell 0) > 0; with a wedge nothing deposits before it) and t_∞ must
        come after it.
    sedimenting : bool
        L_s > 0: then t_∞ is the first time no cell has h > h_front (MODEL.md §5).
        Without sedimentation (or before a wedge that never comes) the material
        is static when every cell with h > h_front is at rest (|u| ≤ 1e-12 m/s).
    initial_state : (q0, aux0), optional
        The initial arrays. With them each step costs O(material extent), not
        O(grid) (:func:`_collapse_scan`): the cells beyond the last one that
        differs from the far field (the state of the last cell) are skipped
        until the flow reaches them. Without them, or with ``compiled=False``,
        every step scans the whole grid in NumPy (the reference).
    compiled : bool
        Use the compiled scan (default).

    Notes
    -----
    ``memory`` (JSON scalars and lists) holds: ``front_m`` and ``front_cell``
    (current front), ``front_since`` (for each of the three cells F within one
    cell of the current front, the time since which the front has stayed within
    one cell of F: t_xf is ``front_since[x_∞'s cell]`` at the end, and the
    memory stays three entries long however long the run), ``wedge_time``, ``static_time``,
    ``back_height`` (h + b at the wall), ``min_h`` (smallest h seen),
    ``mass_drift`` (largest |∫(h+b) − (h_i x0 + prelayer + rained(t))|, with the
    rained volume from the formula x0 g min(t, t_r)²/2, not from the source) and
    ``extent`` (one past the last cell the material has reached, or None).
    The compiled and the NumPy scans give the same values, except ∫(h+b), a
    compensated sum in one and a pairwise sum in the other (equal to round-off).
    """

    REST_SPEED = 1e-12  # m/s

    def __init__(
        self,
        grid: Grid,
        initial_front_cell: int,
        base_mass: float,
        rain: RainingColumn,
        wedge: bool,
        sedimenting: bool,
        initial_state: tuple[np.ndarray, np.ndarray] | None = None,
        compiled: bool = True,
    ):
        self.dx = grid.dx
        self.edges_right = grid.edges[1:]
        self.base_mass = base_mass
        self.rain = rain
        self.wedge = wedge
        self.sedimenting = sedimenting
        extent = None
        self.far_field = None
        if initial_state is not None and compiled:
            q0, aux0 = initial_state
            self.far_field = (
                float(q0[DEPTH, -1]),
                float(q0[MOMENTUM, -1]),
                float(aux0[DEPOSIT, -1]),
            )
            differs = (
                (q0[DEPTH] != q0[DEPTH, -1])
                | (q0[MOMENTUM] != q0[MOMENTUM, -1])
                | (aux0[DEPOSIT] != aux0[DEPOSIT, -1])
            )
            cells = np.flatnonzero(differs)
            extent = int(cells[-1]) + 1 if cells.size else 0
        self.memory = {
            "front_cell": initial_front_cell,
            "front_m": float(self.edges_right[initial_front_cell])
            if initial_front_cell >= 0
            else None,
            "front_since": _front_since({}, initial_front_cell, 0.0),
            "wedge_time": None,
            "static_time": None,
            "back_height": None,
            "min_h": None,
            "mass_drift": 0.0,
            "t": 0.0,
            "extent": extent,
        }

    def expected_mass(self, t: float) -> float:
        """h_i x0 + prelayer + rained volume up to t [m²]."""
        return self.base_mass + self.rain.lock_width * self.rain.rained_depth(0.0, t)

    def after_step(self, t, q, aux):
        mem = self.memory
        if self.far_field is None or mem.get("extent") is None:
            return self.after_step_numpy(t, q, aux)
        far_h, far_hu, far_b = self.far_field
        extent, cell, low, total, flowing, moving, wall_deposit, back = _collapse_scan(
            q, aux, mem["extent"], far_h, far_hu, far_b, H_FRONT, self.REST_SPEED
        )
        mem["extent"] = extent
        return self._record(t, cell, wall_deposit, back, low, total * self.dx, flowing, moving)

    def after_step_numpy(self, t, q, aux):
        """:meth:`after_step` by NumPy over the whole grid (the reference)."""
        h, b = q[DEPTH], aux[DEPOSIT]
        total = h + b
        cells = np.flatnonzero(total > H_FRONT)
        cell = int(cells[-1]) if cells.size else -1
        wet = h > H_FRONT
        flowing = bool(wet.any())
        moving = bool((np.abs(q[MOMENTUM][wet]) / h[wet] > self.REST_SPEED).any())
        return self._record(
            t,
            cell,
            float(b[0]),
            float(total[0]),
            float(h.min()),
            float(total.sum()) * self.dx,
            flowing,
            moving,
        )

    def _record(self, t, cell, wall_deposit, back, low, mass, flowing, moving) -> bool:
        """Store one step's values in ``memory``; return True when all material is static.

        ``flowing``: some cell has h > h_front; ``moving``: one of those has |u| > REST_SPEED.
        """
        mem = self.memory
        if cell != mem["front_cell"]:
            mem["front_cell"] = cell
            mem["front_m"] = float(self.edges_right[cell]) if cell >= 0 else None
            mem["front_since"] = _front_since(mem["front_since"], cell, float(t))
        if self.wedge and mem["wedge_time"] is None and wall_deposit > 0.0:
            mem["wedge_time"] = float(t)
        mem["t"] = float(t)
        mem["back_height"] = back
        mem["min_h"] = low if mem["min_h"] is None else min(mem["min_h"], low)
        drift = abs(mass - self.expected_mass(t))
        mem["mass_drift"] = max(mem["mass_drift"], drift)
        if t < self.rain.rain_time or mem["static_time"] is not None:
            return mem["static_time"] is not None
        if self.sedimenting and (not self.wedge or mem["wedge_time"] is not None):
            static = not flowing
        else:
            static = not moving
        if static:
            mem["static_time"] = float(t)
        return static

    def front_stop_time(self) -> float:
        """t_xf: the earliest time after which the front stays within one cell of x_∞ [s]."""
        return float(self.memory["front_since"][str(self.memory["front_cell"])])

    def summary(self):
        mem = self.memory
        total = max(self.expected_mass(mem["t"]), 1e-300)

        def number(value):
            return NAN if value is None else float(value)

        return {
            "runout_m": number(mem["front_m"]),
            "front_stop_time_s": self.front_stop_time(),
            "static_time_s": number(mem["static_time"]),
            "back_height_m": number(mem["back_height"]),
            "wedge_time_s": number(mem["wedge_time"]),
            "rain_time_s": self.rain.rain_time,
            "min_h_m": number(mem["min_h"]),
            "mass_drift_max_rel": mem["mass_drift"] / total,
        }


@dataclass(frozen=True)
class ColumnCollapse(Problem):
    """Base of the column-collapse problems: a raining column against a wall (MODEL.md §3).

    The lock ``[0, x0]`` starts with h_i = 0.1 x0 and the rain brings h0 − h_i
    more, h0 = a x0, until t_r = sqrt(2 (h0 − h_i)/g). Lock cells are the
    cells overlapping [0, x0], weighted by their covered fraction (the cell
    containing x0 gets the fraction of it inside the lock) for the initial
    layer and the rain alike, so the initial and rained volumes are exactly
    h_i x0 and (h0 − h_i) x0 on any grid. Outside the lock h = ``prelayer``
    (0 by default; set 1e-8 m to reproduce Doyle et al.'s f-wave set-up —
    the initial state cannot know the solver, so this is a parameter).

    The hyperbolic flux uses g cosθ. Sources, in order, only those the scene
    needs: a positivity clip (only for a solver that is not positivity
    preserving, e.g. ``fwave``; counted in the budget), friction (Coulomb with
    slope gravity, absent for μ = 0 and θ = 0; or Pouliquen), rain, and
    sedimentation (which owns the wedge event when there is one) or the wedge
    alone (L_s = 0).

    The run stops by itself when all material is static (MODEL.md §5, see
    :class:`CollapseMonitor`); ``t_final`` is only an upper bound.
    """

    track_outflow = True  # material can leave through the open end
    components = ("h", "hu")
    required_aux = ("b",)  # the deposit grows under the flow: a well-balanced solver

    references = (
        "Doyle, Huppert, Lube, Mader & Sparks (2007), Phys. Fluids 19, 106601; "
        "Larrieu, Staron & Hinch (2006), J. Fluid Mech. 554, 259"
    )
    defaults = {
        "solver": "hydrostatic-hll",
        "order": 1,
        "dx": 1e-3,
        "t_final": 5.0,
        "dt_max": 1e-2,
        "frames": 100,  # a frame every 0.05 s: about 15 frames before a default run stops
    }

    a: float = parameter(
        7.0, units="1", help="aspect ratio h0/x0 of the column", minimum=0.0, exclusive_minimum=True
    )
    x0: float = parameter(0.09, units="m", help="lock width", minimum=0.0, exclusive_minimum=True)
    mu: float = parameter(0.4, units="1", help="Coulomb friction coefficient tan δ", minimum=0.0)
    Ls: float = parameter(0.20, units="m s-1", help="sedimentation rate L_s (0: none)", minimum=0.0)
    Ls_fall: float = parameter(
        -1.0, units="m s-1", help="sedimentation rate while t < t_r; -1 = same as Ls", minimum=-1.0
    )
    wedge: str = parameter(
        "curved", units="", help="static wedge shape", choices=("curved", "straight", "none")
    )
    wedge_angle: float = parameter(
        61.0,
        units="degree",
        help="wedge angle θ_w",
        minimum=0.0,
        exclusive_minimum=True,
        maximum=89.0,
    )
    wedge_curvature: float = parameter(
        0.25, units="1", help="curved-wedge curvature k_w", minimum=0.0
    )
    theta: float = parameter(
        0.0,
        units="degree",
        help="channel slope θ (positive downstream)",
        minimum=-89.0,
        maximum=89.0,
    )
    length: float = parameter(
        2.0,
        units="m",
        help="channel length (outflow at its end)",
        minimum=0.0,
        exclusive_minimum=True,
    )
    friction: str = parameter(
        "coulomb", units="", help="basal friction law", choices=("coulomb", "pouliquen")
    )
    theta1: float = parameter(
        21.0, units="degree", help="Pouliquen angle θ1 (μ at rest)", minimum=0.0, maximum=89.0
    )
    theta2: float = parameter(
        33.0, units="degree", help="Pouliquen angle θ2 (μ fast)", minimum=0.0, maximum=89.0
    )
    L_d: float = parameter(
        1.0,
        units="1",
        help="Pouliquen length L in grain diameters",
        minimum=0.0,
        exclusive_minimum=True,
    )
    d: float = parameter(
        3e-4, units="m", help="grain diameter (Pouliquen law)", minimum=0.0, exclusive_minimum=True
    )
    rain_momentum: bool = parameter(True, units="", help="rain carries the local velocity")
    sedimentation_momentum: bool = parameter(
        True, units="", help="sedimenting mass carries the local velocity"
    )
    wedge_momentum: bool = parameter(True, units="", help="wedge mass carries the local velocity")
    g: float = parameter(9.81, units="m s-2", help="gravity", minimum=0.0, exclusive_minimum=True)
    prelayer: float = parameter(
        0.0,
        units="m",
        help="stationary prelayer ε outside the lock (1e-8 with fwave)",
        minimum=0.0,
        maximum=H_DRY,
    )

    def validate(self) -> None:
        if not self.x0 < self.length:
            raise ClawlikeInputError(f"x0 ({self.x0}) must be shorter than length ({self.length})")
        if self.a <= 0.1:
            raise ClawlikeInputError(
                f"a must exceed 0.1 (the initial layer h_i = 0.1 x0 must be below the column "
                f"height a x0), got {self.a}")
        if -1.0 < self.Ls_fall < 0.0:
            raise ClawlikeInputError(f"Ls_fall must be >= 0 or -1 (same as Ls), got {self.Ls_fall}")
        if self.friction == "pouliquen" and not self.theta1 < self.theta2:
            raise ClawlikeInputError(f"theta1 ({self.theta1}) must be below theta2 ({self.theta2})")

    # -- derived quantities
    @property
    def column_height(self) -> float:
        """h0 = a x0 [m]."""
        return self.a * self.x0

    @property
    def initial_layer(self) -> float:
        """h_i = 0.1 x0 [m]."""
        return INITIAL_LAYER * self.x0

    @property
    def sedimentation_rate_fall(self) -> float:
        """L_s1, the rate while t < t_r [m s-1]."""
        return self.Ls if self.Ls_fall < 0 else self.Ls_fall

    def rain(self) -> RainingColumn:
        return RainingColumn(
            lock_width=self.x0,
            rain_depth=max(self.column_height - self.initial_layer, 0.0),
            g=self.g,
            momentum=self.rain_momentum,
            dry_tolerance=H_DRY,
        )

    def wedge_source(self) -> WedgeRemoval | None:
        if self.wedge == "none":
            return None
        return WedgeRemoval(
            lock_width=self.x0,
            angle=self.wedge_angle,
            shape=self.wedge,
            curvature=self.wedge_curvature,
            momentum=self.wedge_momentum,
            front_threshold=H_FRONT,
        )

    @property
    def base_mass(self) -> float:
        """h_i x0 + prelayer volume ε (L − x0) [m²]."""
        return self.initial_layer * self.x0 + self.prelayer * (self.length - self.x0)

    # -- hooks
    def domain(self):
        return 0.0, self.length

    def solver_parameters(self):
        return {"g": self.g * math.cos(math.radians(self.theta)), "dry_tolerance": H_DRY}

    def initial_state(self, grid):
        h = np.full(grid.num_cells, self.prelayer)
        lo, hi, weights = lock_weights(grid.centers, grid.dx, 0.0, self.x0)
        h[lo:hi] = self.initial_layer * weights + self.prelayer * (1.0 - weights)
        return np.array([h, np.zeros_like(h)]), np.zeros((1, grid.num_cells))

    def boundaries(self):
        return Wall(reflect=(MOMENTUM,)), Extrapolation()

    def active_component(self):
        # Not h_dry: a cell with 0 < h <= h_dry still exchanges (tiny) fluxes, and
        # a window edge between two such cells leaks mass (~1e-11 of the total
        # here); with threshold = prelayer the cells left out hold exactly the
        # prelayer at rest (or nothing), whose fluxes vanish.
        return (DEPTH, self.prelayer)

    def friction_source(self):
        if self.friction == "pouliquen":
            return PouliquenFriction(
                g=self.g,
                slope=self.theta,
                theta1=self.theta1,
                theta2=self.theta2,
                L_d=self.L_d,
                d=self.d,
                dry_tolerance=H_DRY,
            )
        if self.mu == 0.0 and self.theta == 0.0:
            return None
        return CoulombFriction(g=self.g, slope=self.theta, mu=self.mu, dry_tolerance=H_DRY)

    def deposition_source(self):
        wedge = self.wedge_source()
        if self.Ls == 0.0 and self.sedimentation_rate_fall == 0.0:
            return wedge
        rain = self.rain()
        return Sedimentation(
            rate=self.Ls,
            rate_fall=self.sedimentation_rate_fall,
            fall_time=rain.rain_time,
            momentum=self.sedimentation_momentum,
            wedge=wedge,
            dry_tolerance=H_DRY,
        )

    def sources(self, settings):
        order = getattr(settings, "order", 1)
        clip = PositivityClip() if _needs_clip(_solver_name(self, settings), order) else None
        terms = [clip, self.friction_source(), self.rain(), self.deposition_source()]
        return [term for term in terms if term is not None]

    def make_monitor(self, grid):
        q0, aux0 = self.initial_state(grid)
        cells = np.flatnonzero(q0[DEPTH] + aux0[DEPOSIT] > H_FRONT)
        sedimenting = self.Ls > 0.0  # the rate in force after t_r, when t_∞ is sought
        return CollapseMonitor(
            grid,
            int(cells[-1]) if cells.size else -1,
            self.base_mass,
            self.rain(),
            self.wedge != "none",
            sedimenting,
            initial_state=(q0, aux0),
        )

    def frame_diagnostics(self, grid, q, aux):
        total = q[DEPTH] + aux[DEPOSIT]
        return {
            "front_position": (
                front_position(total, grid.edges[1:], H_FRONT),
                "m",
                "flow front position (h + b > 1e-4 m)",
            ),
            "total_mass": (float(total.sum() * grid.dx), "m2", "integral of h + b over the domain"),
            "back_height": (float(total[0]), "m", "total thickness h + b at the back wall"),
        }

    def summary(self, result):
        budget = result.extra.get("budget", {})
        added, clipped = budget.get("added", 0.0), budget.get("clipped", 0.0)
        outflow = budget.get("outflow", 0.0)
        expected = self.base_mass + added + clipped - outflow
        actual = float((result.q[DEPTH] + result.aux[DEPOSIT]).sum() * result.grid.dx)
        reached_end = bool(result.q[DEPTH, -1] > H_FRONT or result.aux[DEPOSIT, -1] > H_FRONT)
        return {
            "mass_error_rel": (actual - expected) / (self.base_mass + added + clipped),
            "rained_m2": added,
            "clipped_m2": clipped,
            "outflow_m2": outflow,
            # the material reached the channel's end: runout_m is then only a lower bound
            "reached_channel_end": reached_end or outflow > 1e-12 * self.base_mass,
        }


@register_problem("larrieu-collapse")
@dataclass(frozen=True)
class LarrieuCollapse(ColumnCollapse):
    """Raining column with Coulomb friction only (Larrieu et al. 2006; MODEL.md §7).

    No sedimentation, no wedge, and rain without horizontal momentum. The run
    stops when every cell with h > h_front is at rest after t_r.
    """

    title = "Raining granular column collapse (Larrieu et al. 2006)"

    Ls: float = parameter(0.0, units="m s-1", help="sedimentation rate L_s (0: none)", minimum=0.0)
    wedge: str = parameter(
        "none", units="", help="static wedge shape", choices=("curved", "straight", "none")
    )
    rain_momentum: bool = parameter(False, units="", help="rain carries the local velocity")


@register_problem("sedimenting-collapse")
@dataclass(frozen=True)
class SedimentingCollapse(ColumnCollapse):
    """Doyle et al.'s sedimenting column collapse with their best-match defaults (MODEL.md §6).

    x0 = 0.09 m, a = 7, μ = 0.4, L_s = 0.20 m/s, curved wedge (θ_w = 61°,
    k_w = 0.25), θ = 0, a 2 m channel with Δx = 1e-3 m, wall at x = 0 and
    outflow at x = 2 m. Stops by itself when no cell has h > h_front.
    """

    title = "Sedimenting granular column collapse (Doyle et al. 2007)"
