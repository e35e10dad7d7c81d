"""Setting up a run's numerics: the Riemann solver, the arrays, the compiled kernels.

Everything here runs once, when a :class:`~clawlike.timeloop.Simulation` is built, but
:func:`flush_subnormals`, which the time loop calls at every output time.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from clawlike.boundaries import Boundary, compiled_ghost_fill
from clawlike.errors import ClawlikeInputError, suggest
from clawlike.jit import njit
from clawlike.parameters import type_hints
from clawlike.problem import Problem, value_type
from clawlike.registry import riemann_solvers
from clawlike.registry import sources as source_registry
from clawlike.riemann_base import RiemannSolver
from clawlike.wavestep import NUM_GHOST

__all__ = ["Arrays", "Kernels", "allocate", "build_riemann_solver", "capacity_row",
           "check_solver_fits", "compiled_boundaries", "friction_from_settings",
           "select_kernels", "solver_fields", "solvers_where", "system_parameters",
           "with_positivity_clip", "flush_subnormals"]


def build_riemann_solver(problem: Problem, name: str) -> RiemannSolver:
    """Instantiate the named Riemann solver with the problem's physical parameters.

    Every key of ``problem.solver_parameters()`` must be a field of the solver (or of
    another registered solver of the same system, for which the problem also gives
    it: then it is left out), and every float field of the solver (a physical
    parameter such as the gravity g) must be given: an unknown or a missing key is
    a ClawlikeInputError naming it and the known ones. Fields of other types
    (switches such as ``entropy_fix``) keep their defaults unless given.
    """
    cls = riemann_solvers.get(name)
    check_solver_fits(cls, name, problem)  # a solver for another system: say that first
    params = dict(problem.solver_parameters())
    fields = solver_fields(cls)
    # a parameter of another solver of the same system (the acoustics problem's rho for the
    # variable-coefficient solver, which reads rho from aux) is not for this one: left out;
    # a key no solver of the system takes (a typo, PyClaw's "grav") is an error
    system = system_parameters(tuple(cls.components))
    unknown = [key for key in params if key not in fields and key not in system]
    if unknown:
        key = unknown[0]
        raise ClawlikeInputError(
            f"problem {problem.name!r} gives the solver {name!r} a parameter {key!r} it does "
            f"not have{suggest(key, fields)}; its parameters: {', '.join(fields) or 'none'}")
    params = {key: value for key, value in params.items() if key in fields}
    missing = [key for key, kind in fields.items() if kind is float and key not in params]
    if missing:
        raise ClawlikeInputError(
            f"problem {problem.name!r} does not give the solver {name!r} its parameter"
            f"{'s' if len(missing) > 1 else ''} {', '.join(missing)} (solver_parameters() "
            f"returns {', '.join(params) or 'nothing'}); its parameters: {', '.join(fields)}")
    return cls(**params)


def solver_fields(cls: type) -> dict[str, type]:
    """The constructor fields of a solver class and their types (``float``: physical)."""
    return dict(_solver_fields(cls))


@functools.cache
def _solver_fields(cls: type) -> tuple[tuple[str, type], ...]:
    """:func:`solver_fields`, read once per class (a sweep builds a solver per member)."""
    hints = type_hints(cls)
    return tuple((f.name, value_type(hints.get(f.name, object))) for f in dataclasses.fields(cls)
                 if f.init) if dataclasses.is_dataclass(cls) else ()


def system_parameters(components: tuple[str, ...]) -> set[str]:
    """Every parameter name of the registered solvers for these components."""
    return {name for _, cls in riemann_solvers.items() if tuple(cls.components) == components
            for name in solver_fields(cls)}


def solvers_where(predicate: Callable[[type], bool], components: tuple[str, ...]) -> str:
    """Names of the registered solvers for these components that satisfy ``predicate``."""
    names = [name for name, cls in riemann_solvers.items()
             if predicate(cls) and tuple(cls.components) == tuple(components)]
    return ", ".join(names) or "none registered"


def check_solver_fits(rp: RiemannSolver | type[RiemannSolver], solver_name: str,
                      problem: Problem) -> None:
    """Refuse a Riemann solver (instance or class) for another system, one blind to
    an aux field that matters (the bed), or one that is not positivity preserving
    where the problem needs it."""
    wanted = problem.components
    if wanted is not None and tuple(rp.components) != tuple(wanted):
        raise ClawlikeInputError(
            f"solver {solver_name!r} solves for {', '.join(rp.components)}, "
            f"problem {problem.name!r} for {', '.join(wanted)}")
    if problem.positivity_required and not rp.positivity_preserving:
        raise ClawlikeInputError(
            f"solver {solver_name!r} is not positivity preserving, which problem "
            f"{problem.name!r} needs; use one of: "
            f"{solvers_where(lambda cls: cls.positivity_preserving, rp.components)}")
    missing = [a for a in problem.required_aux if a not in getattr(rp, "aux_components", ())]
    if missing:
        raise ClawlikeInputError(
            f"solver {solver_name!r} ignores the {', '.join(missing)} field that "
            f"problem {problem.name!r} needs; use one of: " + solvers_where(
                lambda cls: set(problem.required_aux) <= set(cls.aux_components),
                rp.components))


def capacity_row(problem: Problem, auxbc: np.ndarray, positive: int,
                 solver_name: str) -> np.ndarray | None:
    """The ghosted aux row holding the capacity κ (``problem.capacity_aux``), or None.

    Refuses a row that does not exist, a κ that is not finite and > 0 in every
    cell, and a solver with a positive component (``positive >= 0``): its
    withdrawal of corrections does not know κ.
    """
    row = problem.capacity_aux
    if row is None:
        return None
    if not 0 <= row < auxbc.shape[0]:
        raise ClawlikeInputError(f"problem {problem.name!r} names aux row {row} as the "
                                 f"capacity but has {auxbc.shape[0]} aux rows")
    inner = auxbc[row, NUM_GHOST:-NUM_GHOST]
    if not (np.isfinite(inner).all() and (inner > 0.0).all()):
        raise ClawlikeInputError(f"problem {problem.name!r}: the capacity (aux row {row}) "
                                 "must be finite and > 0 in every cell")
    if positive >= 0:
        raise ClawlikeInputError(f"solver {solver_name!r} keeps a component positive by "
                                 "withdrawing corrections, which a capacity does not support")
    return auxbc[row]


def with_positivity_clip(sources: list, rp: RiemannSolver, problem: Problem,
                         order: int) -> list:
    """The problem's sources, with the counted positivity clip first where it is needed.

    Needed for a problem whose depth must stay >= 0 (``nonnegative_depth``) unless
    the solver is ``positivity_preserving`` at first order. At order 2 the
    wave-propagation step withdraws the correction fluxes around a cell they would
    make negative (:func:`clawlike.wavestep.withdraw_corrections`), so a positive
    solver stays positive; the clip is kept there as a counted safety net.
    """
    if problem.nonnegative_depth and (order == 2 or not rp.positivity_preserving):
        return [source_registry.get("positivity-clip")(), *sources]
    return list(sources)


@dataclass
class Arrays:
    """The arrays of one run, ghost cells included (``m = num_cells + 2 NUM_GHOST``).

    Attributes
    ----------
    qbc : ndarray, shape (num_eqn, m), Fortran order
    auxbc : ndarray, shape (num_aux, m), Fortran order
    waves : ndarray, shape (num_eqn, num_waves, m - 1)
    speeds : ndarray, shape (num_waves, m - 1)
    amdq, apdq : ndarray, shape (num_eqn, m - 1)
    """

    qbc: np.ndarray
    auxbc: np.ndarray
    waves: np.ndarray
    speeds: np.ndarray
    amdq: np.ndarray
    apdq: np.ndarray


def allocate(rp: RiemannSolver, solver_name: str, num_cells: int, q0: np.ndarray,
             aux0: np.ndarray) -> Arrays:
    """Check the initial state against the solver and allocate the run's arrays."""
    n, g = num_cells, NUM_GHOST
    if q0.shape != (rp.num_eqn, n):
        raise ClawlikeInputError(f"initial q has shape {q0.shape}, the solver "
                                 f"{solver_name!r} needs {(rp.num_eqn, n)}")
    if aux0.ndim != 2 or aux0.shape[1] != n or aux0.shape[0] < rp.num_aux:
        raise ClawlikeInputError(f"initial aux has shape {aux0.shape}; solver "
                                 f"{solver_name!r} needs {rp.num_aux} aux fields")
    # Fortran order: the components of one cell are adjacent, and every window
    # q[:, lo:hi] (and q[:, :-1], q[:, 1:]) stays contiguous, so the compiled
    # kernels see one fixed memory layout.
    m = n + 2 * g
    qbc = np.zeros((rp.num_eqn, m), order="F")
    auxbc = np.zeros((aux0.shape[0], m), order="F")
    qbc[:, g:-g] = q0
    auxbc[:, g:-g] = aux0
    return Arrays(qbc, auxbc,
                  np.zeros((rp.num_eqn, rp.num_waves, m - 1), order="F"),
                  np.zeros((rp.num_waves, m - 1), order="F"),
                  np.zeros((rp.num_eqn, m - 1), order="F"),
                  np.zeros((rp.num_eqn, m - 1), order="F"))


def compiled_boundaries(kernel: str, lower: Boundary, upper: Boundary,
                        num_eqn: int) -> tuple | None:
    """``(function, args)`` of :func:`~clawlike.boundaries.compiled_ghost_fill` when both
    boundaries have a compiled form (and the run uses compiled kernels); None otherwise."""
    if kernel != "compiled":
        return None
    return compiled_ghost_fill(lower, upper, num_eqn, NUM_GHOST)


def friction_from_settings(settings, rp, solver_name: str) -> list:
    """Manning friction asked for by the ``manning`` setting (shallow water only)."""
    if not settings.manning:
        return []
    if tuple(rp.components) != ("h", "hu") or not hasattr(rp, "g"):
        raise ClawlikeInputError(f"manning friction needs a shallow-water solver, not "
                                 f"{solver_name!r}")
    manning = source_registry.get("manning-friction")
    return [manning(n=settings.manning, g=rp.g,
                    dry_tolerance=getattr(rp, "dry_tolerance", 1e-6))]


@dataclass
class Kernels:
    """The compiled Riemann kernels of a run (all None with ``kernel = "numpy"``).

    Attributes
    ----------
    window : callable or None
        Solves on a whole window and returns max|s| (the solver's ``window_kernel``).
    interface : callable or None
        Solves at given interfaces (the solver's ``kernel``).
    params : Any
        The parameters both kernels take.
    """

    window: Any
    interface: Any
    params: Any


def select_kernels(rp: RiemannSolver, compiled: bool) -> Kernels:
    """The solver's compiled kernels when the run is compiled, else none."""
    window = rp.window_kernel() if compiled else None
    kernel = rp.kernel() if compiled else None
    interface, params = kernel if kernel is not None else (None, None)
    if window is not None:
        params = window[1]
    return Kernels(window[0] if window is not None else None, interface, params)


#: Smallest normal double; nonzero values below it in magnitude are subnormal.
SMALLEST_NORMAL = float(np.finfo(np.float64).tiny)


def flush_subnormals(values: np.ndarray, compiled: bool = False) -> bool:
    """Set the subnormal entries (0 < |v| < 2.2e-308) of ``values`` to zero, in place;
    return True when every entry is finite.

    The time loop applies it to the live state (q and aux) at every output
    time, before the frame is recorded: stored frames hold no subnormals, and a
    run resumed from a file continues from the state the uninterrupted run
    kept. It costs one pass over the cells per frame and nothing per step:
    with ``compiled``, one compiled pass over a contiguous array (:func:`_flush_flat`;
    about 20 µs against 60 µs for NumPy's check and flush of a 2 x 20,000 state), else NumPy.
    """
    if compiled and (values.flags.f_contiguous or values.flags.c_contiguous):
        return bool(_flush_flat(values.ravel(order="K")))  # a view: memory order
    finite = bool(np.isfinite(values).all())
    values[np.abs(values) < SMALLEST_NORMAL] = 0.0
    return finite


@njit(cache=True, error_model="numpy")
def _flush_flat(flat):
    """:func:`flush_subnormals` on a 1-D array: the same values, in one vectorised loop."""
    bad = False
    for i in range(flat.shape[0]):
        value = flat[i]
        flat[i] = 0.0 if abs(value) < SMALLEST_NORMAL else value
        bad |= (value - value) != 0.0  # NaN for NaN or inf
    return not bad
