"""The :class:`Problem` base class (the typed parameters are in :mod:`clawlike.parameters`).

A problem is a frozen dataclass whose fields are its physical parameters,
each declared with :func:`~clawlike.parameters.parameter` (default, units,
one-line help and the allowed range). It builds the grid, the initial state, the Riemann solver,
the boundaries and the sources of one scene, and optionally an exact
solution, per-frame diagnostics, a per-step monitor and a stop condition.

Examples
--------
A new problem in a dozen lines (this example is run by the test suite):

>>> from dataclasses import dataclass
>>> import numpy as np
>>> from clawlike import Problem, parameter, register_problem, run
>>> from clawlike.boundaries import Periodic
>>> @register_problem("square-wave-doc")
... @dataclass(frozen=True)
... class SquareWave(Problem):
...     '''Advection of a square wave around a periodic domain.'''
...     speed: float = parameter(1.0, units="m s-1", help="advection speed")
...     defaults = {"solver": "advection", "t_final": 1.0, "nx": 50}
...     def domain(self):
...         return 0.0, 1.0
...     def solver_parameters(self):
...         return {"u": self.speed}
...     def initial_state(self, grid):
...         x = grid.centers
...         return np.where(abs(x - 0.5) < 0.25, 1.0, 0.0)[None], np.zeros((0, x.size))
...     def boundaries(self):
...         return Periodic(), Periodic()
>>> result = run("square-wave-doc", order=1)
>>> bool(np.isclose(result.q.sum(), result.frames_q[0].sum(), rtol=1e-13))  # conserved
True
"""

from __future__ import annotations

import abc
import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from clawlike.boundaries import Boundary, Extrapolation
from clawlike.errors import ClawlikeInputError, suggest
from clawlike.grid import Grid
from clawlike.parameters import check_range, coerce_value, field_type, parameter, value_type

#: parameter, coerce_value and value_type live in clawlike.parameters (re-exported here)
__all__ = ["Problem", "parameter", "coerce_value", "value_type", "Monitor",
           "checked_initial_state"]


class Monitor:
    """Per-step diagnostics of a run (optional hook of a problem).

    ``memory`` is a dict of JSON-serialisable scalars, saved with each frame
    so that a resumed run continues exactly.
    """

    memory: dict

    def after_step(self, t: float, q: np.ndarray, aux: np.ndarray, dt: float = 0.0) -> bool:
        """Update after an accepted step of length ``dt`` [s] ending at time t.

        Return True to stop the run. A monitor whose ``after_step`` takes only
        ``(t, q, aux)`` is called without the step length.
        """
        return False

    def summary(self) -> dict[str, float]:
        """Scalars for the run summary."""
        return {}


@dataclass(frozen=True)
class Problem(abc.ABC):
    """Base class of every problem.

    A problem says what the scene is; what depends on the numerics (the
    positivity clip, the active window, which solvers fit) the simulation decides
    from the solver's and the sources' metadata and these declarations.

    Subclass as a frozen dataclass whose fields are :func:`parameter` s.
    The scene: :meth:`domain` and :meth:`initial_state` (mandatory),
    :meth:`boundaries` (extrapolation both sides), :meth:`sources` (the physics
    the scene needs; none), :meth:`solver_parameters` (the physical parameters of
    the Riemann solver; every float field of the solver must be given),
    :meth:`exact_solution` (None). What to report: :meth:`frame_diagnostics`,
    :meth:`make_monitor` (per-step diagnostics, stop condition), :meth:`summary`.

    Class attributes: ``defaults`` (run-setting defaults such as ``solver``,
    ``nx``, ``t_final``, ``dt_max``), ``title``, ``references``, and the
    declarations ``components``, ``required_aux``, ``nonnegative_depth``,
    ``track_outflow``.
    """

    name: ClassVar[str] = "unnamed"
    title: ClassVar[str] = ""
    references: ClassVar[str] = ""
    defaults: ClassVar[dict[str, Any]] = {}
    #: Accumulate in ``budget["outflow"]`` the depth (component 0) integral that the
    #: hyperbolic steps carry out through the domain ends [m² for shallow water].
    track_outflow: ClassVar[bool] = False
    #: The state's components (e.g. ``("h", "hu")``); a Riemann solver with other
    #: components is refused. None accepts any solver with the right ``num_eqn``.
    components: ClassVar[tuple[str, ...] | None] = None
    #: Auxiliary fields the solver must read (e.g. ``("b",)`` where the bed matters).
    required_aux: ClassVar[tuple[str, ...]] = ()
    #: The depth (component 0) is a thickness that must stay >= 0. The simulation then
    #: puts the counted positivity clip (source ``positivity-clip``) first among the
    #: sources, unless the solver is ``positivity_preserving`` and the run is first order.
    nonnegative_depth: ClassVar[bool] = False
    #: ``{field: (units, long_name, standard_name)}`` replacing the water words of
    #: :data:`clawlike.fields.FIELD_METADATA` (e.g. a granular layer).
    output_metadata: ClassVar[dict[str, tuple[str, str, str | None]]] = {}
    #: The problem's mass budget: ``((diagnostic, sign), ...)`` whose signed sum is
    #: conserved (e.g. flowing + deposit + rain still to come + outflow − clipped).
    #: Empty: the budget is the ``mass`` diagnostic alone.
    mass_budget: ClassVar[tuple[tuple[str, int], ...]] = ()
    #: The solution comes near a vacuum or dry state: a Riemann solver whose
    #: ``positivity_preserving`` is False is refused.
    positivity_required: ClassVar[bool] = False
    #: Index of the aux row holding a capacity κ > 0 (mapped or non-uniform grids,
    #: LeVeque 2002 §6.17: cell i is updated with Δt/(κ_i Δx)), or None.
    capacity_aux: ClassVar[int | None] = None

    def __post_init__(self) -> None:
        type(self).check_is_dataclass()
        for f, kind, constrained in _typed_fields(type(self)):
            value = getattr(self, f.name)
            if not _kept_as_given(value, kind):
                value = coerce_value(f.name, value, kind)
                object.__setattr__(self, f.name, value)
            if constrained:
                check_range(f, value)
        self.validate()

    def validate(self) -> None:
        """Cross-parameter checks; raise ClawlikeInputError. Override as needed."""
        return None  # optional hook: nothing to check by default

    # -- construction from user input ---------------------------------------------------
    @classmethod
    @functools.cache  # per class: every construction checks it (0.1 ms of a sweep member)
    def check_is_dataclass(cls) -> None:
        """Refuse a subclass that declares parameters but is not a dataclass itself.

        Without ``@dataclass`` the :func:`parameter` s of a subclass stay plain
        class attributes: they are not fields, so ``--set`` would not know them.
        A class that passes is remembered (a refusal is not: it raises each time).

        Raises
        ------
        ClawlikeInputError
            Naming the class, its undeclared parameters and the fix.
        """
        for klass in cls.__mro__:
            if klass is Problem or not issubclass(klass, Problem):
                continue
            known = klass.__dict__.get("__dataclass_fields__", {})
            loose = [name for name, value in vars(klass).items()
                     if isinstance(value, dataclasses.Field) and name not in known]
            if loose:
                raise ClawlikeInputError(
                    f"problem class {klass.__name__} declares parameters "
                    f"({', '.join(loose)}) but is not a dataclass: decorate it with "
                    "@dataclass(frozen=True) (under @register_problem)")

    @classmethod
    def parameter_names(cls) -> list[str]:
        """Names of the problem's parameters (its dataclass fields), in declaration order.

        Returns
        -------
        list of str
            The keys ``--set`` and :meth:`from_mapping` accept besides the run settings.
        """
        cls.check_is_dataclass()
        return [f.name for f, *_ in _typed_fields(cls)]

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> Problem:
        """Build from a mapping of parameter names to values (strings allowed).

        Unknown names are errors that suggest the closest parameter.
        """
        known = cls.parameter_names()
        for key in values:
            if key not in known:
                raise ClawlikeInputError(
                    f"unknown parameter {key!r} for problem {cls.name!r}{suggest(key, known)}; "
                    f"known: {', '.join(known)}")
        return cls(**dict(values))

    @classmethod
    def describe_parameters(cls) -> list[dict[str, Any]]:
        """Name, default, units, help and range of each parameter."""
        rows = []
        for f in dataclasses.fields(cls):
            rows.append({"name": f.name, "default": f.default, "units": f.metadata.get("units", ""),
                         "help": f.metadata.get("help", ""),
                         "minimum": f.metadata.get("minimum"),
                         "exclusive_minimum": f.metadata.get("exclusive_minimum", False),
                         "maximum": f.metadata.get("maximum"),
                         "choices": f.metadata.get("choices")})
        return rows

    def parameters(self) -> dict[str, Any]:
        """The parameter values as a plain dict."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    # -- hooks ---------------------------------------------------------------------------
    @abc.abstractmethod
    def domain(self) -> tuple[float, float]:
        """Lower and upper ends of the domain [m]."""

    def grid(self, nx: int | None = None, dx: float | None = None) -> Grid:
        """The grid for ``nx`` cells or spacing ``dx`` (default ``defaults["nx"]``)."""
        lower, upper = self.domain()
        if nx is not None and dx is not None:
            raise ClawlikeInputError("give nx or dx, not both")
        if dx is not None:
            return Grid.from_spacing(lower, upper, dx)
        return Grid(lower, upper, nx if nx is not None else int(self.defaults.get("nx", 100)))

    @abc.abstractmethod
    def initial_state(self, grid: Grid) -> tuple[np.ndarray, np.ndarray]:
        """Initial q, shape (num_eqn, num_cells), and aux, shape (num_aux, num_cells)."""

    def solver_parameters(self) -> dict[str, Any]:
        """Keyword arguments for the Riemann solver's constructor (e.g. ``{"g": 9.81}``)."""
        return {}

    def boundaries(self) -> tuple[Boundary, Boundary]:
        """Lower and upper boundary conditions."""
        return Extrapolation(), Extrapolation()

    def sources(self, settings: Any) -> list:
        """Source terms of this scene (only those it needs)."""
        return []

    def exact_solution(self, x: np.ndarray, t: float) -> np.ndarray | None:
        """Exact q at cell centres ``x`` and time ``t``, or None if unknown."""
        return None

    def cell_average_exact(self, grid: Grid, t: float, points: int = 8) -> np.ndarray | None:
        """Exact cell averages by Gauss-Legendre quadrature of :meth:`exact_solution`."""
        nodes, weights = np.polynomial.legendre.leggauss(points)
        xs = grid.centers[:, None] + 0.5 * grid.dx * nodes[None, :]
        values = self.exact_solution(xs.ravel(), t)
        if values is None:
            return None
        values = np.asarray(values).reshape(values.shape[0], grid.num_cells, points)
        return 0.5 * (values * weights).sum(axis=-1)

    def frame_diagnostics(self, grid: Grid, q: np.ndarray, aux: np.ndarray,
                          ) -> dict[str, tuple[float, str, str]]:
        """Per-frame scalars: ``{name: (value, units, long_name)}``."""
        return {}

    def budget_diagnostics(self, grid: Grid, q: np.ndarray, aux: np.ndarray, budget: dict,
                           ) -> dict[str, tuple[float, str, str]]:
        """Per-frame terms of :attr:`mass_budget` read from the running ``budget``
        (``added``, ``outflow``, ``clipped`` ...): ``{name: (value, units, long_name)}``."""
        return {}

    def make_monitor(self, grid: Grid) -> Monitor | None:
        """Per-step monitor (diagnostics and stop condition), or None."""
        return None

    def summary(self, result: Any) -> dict[str, Any]:
        """Extra scalars for the run summary."""
        return {}


#: Types whose values :func:`~clawlike.parameters.coerce_value` returns unchanged.
_AS_GIVEN = (str, bool)


def _kept_as_given(value: Any, kind: type) -> bool:
    """Whether :func:`~clawlike.parameters.coerce_value` would return ``value`` itself:
    a ``str`` or ``bool`` of that exact type, or a finite ``float`` (the common case of a
    problem built from Python values; each call costs about 1.5 µs, 37 per problem)."""
    return type(value) is kind and (kind in _AS_GIVEN
                                    or (kind is float and math.isfinite(value)))

#: The metadata keys :func:`~clawlike.parameters.check_range` reads.
_RANGE_KEYS = ("minimum", "maximum", "choices")


@functools.cache
def _typed_fields(cls: type) -> tuple[tuple[dataclasses.Field, type, bool], ...]:
    """Each dataclass field of ``cls``, its concrete type, and whether it has a range or
    choices to check (read once per class: a sweep builds a problem per member)."""
    return tuple((f, field_type(cls, f), any(f.metadata.get(k) is not None for k in _RANGE_KEYS))
                 for f in dataclasses.fields(cls))


def checked_initial_state(problem: Problem, grid: Grid, components: tuple[str, ...],
                          positive: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Call ``problem.initial_state(grid)`` and check what it returns.

    Parameters
    ----------
    problem : Problem
    grid : Grid
    components : tuple of str
        The solver's components (``("h", "hu")`` for shallow water).
    positive : int, optional
        Index of a component that must not be negative (a depth); shallow water
        (first component ``h``) implies 0.

    Returns
    -------
    q : ndarray, shape (num_eqn, num_cells)
    aux : ndarray, shape (num_aux, num_cells)

    Raises
    ------
    ClawlikeInputError
        ``initial_state`` did not return the pair ``(q, aux)``, or a depth is negative.
    """
    state = problem.initial_state(grid)
    if not isinstance(state, tuple | list) or len(state) != 2:
        got = f"an array of shape {np.shape(state)}" if hasattr(state, "shape") else (
            type(state).__name__)
        raise ClawlikeInputError(
            f"{type(problem).__name__}.initial_state must return a pair (q, aux): q of shape "
            f"(num_eqn, num_cells) and aux of shape (num_aux, num_cells), e.g. "
            f"`return q, np.zeros((0, grid.num_cells))` when there is no aux; it returned {got}")
    q, aux = (np.asarray(part, dtype=float) for part in state)
    if positive is None and components and components[0] == "h":
        positive = 0
    if positive is not None and q.ndim == 2 and q.shape[0] > positive:
        negative = np.flatnonzero(q[positive] < 0)
        if negative.size:
            cell = int(negative[0])
            raise ClawlikeInputError(
                f"problem {problem.name!r}: the initial {components[positive]} is negative in "
                f"{negative.size} cells (first: cell {cell}, x = {grid.centers[cell]:.6g} m, "
                f"{components[positive]} = {q[positive, cell]:.6g}); a depth must be >= 0")
    return q, aux
