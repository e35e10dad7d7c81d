"""The time loop: adaptive CFL stepping, fractional-step sources, frames.

:class:`Simulation` owns the arrays of one run. Its step is a template method
with few hooks (the Riemann solver, the boundaries, the sources, the
problem's monitor)::

    step(Δt):
      1. (strang) sources over Δt/2
      2. fill ghost cells, solve the Riemann problems at every interface of the
         active window, and check the Courant number: above ``cfl_max`` the
         step is rejected and retaken with Δt·cfl/ν
      3. wave-propagation update (first order, plus the limited correction)
      4. sources over Δt (godunov) or Δt/2 (strang)
      5. monitor (diagnostics, stop condition), move the active window

The next Δt is ``cfl·Δx/max|s|`` from the last accepted step's speeds, capped
by ``dt_max`` and cut to land exactly on the next output time.

The loop writes nothing: it calls the ``on_frame`` callback it is given after
each frame (:func:`clawlike.io.run_to_file` passes one that writes the frame).
Set-up lives in :mod:`~clawlike.timeloop.kernels`, the (exact) active window in
:mod:`~clawlike.timeloop.window`, the negative-depth and mass guard in
:mod:`~clawlike.timeloop.guards`, the mass budget in
:mod:`~clawlike.timeloop.budget`, checkpoints in :mod:`~clawlike.timeloop.checkpoint`.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np

from clawlike.boundaries import Wall, fill_ghosts, ghost_fill_error
from clawlike.compile_time import CompileClock
from clawlike.compile_time import install as install_compile_clock
from clawlike.errors import NonFiniteStateError
from clawlike.limiters import limiter_id
from clawlike.mol import build_scheme
from clawlike.problem import Problem, checked_initial_state
from clawlike.riemann_base import RiemannSolver
from clawlike.settings import RunSettings
from clawlike.source_base import SourceContext, advance_source
from clawlike.timeloop.budget import add_outflow, mass_units, restore_budget
from clawlike.timeloop.checkpoint import checkpoint_state, forcing_sources, restore_state
from clawlike.timeloop.gauges import make_gauges
from clawlike.timeloop.guards import StateGuard
from clawlike.timeloop.kernels import (
    allocate,
    build_riemann_solver,
    capacity_row,
    check_solver_fits,
    compiled_boundaries,
    friction_from_settings,
    select_kernels,
    with_positivity_clip,
)
from clawlike.timeloop.loop import MIN_RELATIVE_DT, RunLoop
from clawlike.timeloop.solver_choice import default_solver
from clawlike.timeloop.steady import (
    SteadyTracker,
)
from clawlike.timeloop.window import ActiveWindow, freezable, material_measure
from clawlike.wavestep import (
    NUM_GHOST,
    max_cfl,
    update_capacity_compiled,
    update_compiled,
    update_numpy,
)

__all__ = ["Simulation", "MIN_RELATIVE_DT"]



class Simulation(RunLoop):
    """One run of a problem with given settings.

    Parameters
    ----------
    problem : Problem
    settings : RunSettings
    riemann_solver : RiemannSolver, optional
        Overrides the solver named in ``settings.solver``.
    active_window : bool
        Step only the active window when the run starts with dry cells
        (:func:`~clawlike.timeloop.window.material_measure`; exact, so False
        gives bitwise the same run on the whole domain, slower).
    """

    def __init__(self, problem: Problem, settings: RunSettings,
                 riemann_solver: RiemannSolver | None = None, active_window: bool = True):
        self.problem = problem
        self.settings = settings
        self._compile_clock = CompileClock()  # kernels compiled or loaded from here on
        if settings.kernel == "compiled":
            install_compile_clock()  # (reads a library compiled ahead of time, if any)
        self.grid = problem.grid(settings.nx, settings.dx)
        name = settings.solver or problem.defaults.get("solver", "")
        if riemann_solver is None and not name:
            name = default_solver(problem)  # the one registered solver that fits, or an error
        self.rp = riemann_solver if riemann_solver is not None else build_riemann_solver(
            problem, name)
        self.solver_name = getattr(self.rp, "name", name)
        check_solver_fits(self.rp, self.solver_name, problem)
        q0, aux0 = checked_initial_state(problem, self.grid, tuple(self.rp.components),
                                         getattr(self.rp, "positive_component", None))
        arrays = allocate(self.rp, self.solver_name, self.grid.num_cells, q0, aux0)
        self.qbc, self.auxbc = arrays.qbc, arrays.auxbc
        self._waves, self._speeds = arrays.waves, arrays.speeds
        self._amdq, self._apdq = arrays.amdq, arrays.apdq
        self.lower_bc, self.upper_bc = problem.boundaries()
        self._compiled_fill = compiled_boundaries(settings.kernel, self.lower_bc,
                                                  self.upper_bc, self.rp.num_eqn)
        self._fill_args = (None if self._compiled_fill is None
                           else (self.qbc, self.auxbc, *self._compiled_fill[1]))
        self.sources = with_positivity_clip(
            list(problem.sources(settings)), self.rp, problem, settings.order
        ) + friction_from_settings(settings, self.rp, self.solver_name)
        self.memory = [src.initial_memory() for src in self.sources]
        self.budget = {"added": 0.0}
        self._mass_units = mass_units(problem, self.rp.components[0])
        self.monitor = problem.make_monitor(self.grid)
        #: (component, threshold) of the material, from the solver and the initial state
        self.material = material_measure(self.rp, q0)
        self.active = self.material if active_window else None
        self.steady = SteadyTracker(settings.steady_tolerance, self.q.shape)
        self.gauges = make_gauges(settings, self.grid, self.rp, self.auxbc.shape[0])
        self._init_loop_state(settings)

    def _init_loop_state(self, settings: RunSettings) -> None:
        """Clock, counters, window and the cached per-step values."""
        self.t = 0.0
        self.steps = 0
        self.rejected = 0
        self.dt_next = settings.dt_initial or 0.0
        self.frame_index = 0
        self.window = (0, self.grid.num_cells)
        self._views_window = None
        self._dx = self.grid.dx
        self.forcing = forcing_sources(self.sources, self.memory)
        self._reset_window()
        self._guard = StateGuard.for_run(self.rp, self.sources, self.lower_bc, self.upper_bc,
                                         self.grid.num_cells, self.grid.dx)
        self._limiter = limiter_id(settings.limiter)
        self._cfl, self._cfl_max = settings.cfl, settings.cfl_max
        self._second_order = settings.order == 2
        self._fwave = bool(self.rp.fwave)
        self._track_outflow = bool(getattr(self.problem, "track_outflow", False)
                                   or self.lower_bc.open_flow or self.upper_bc.open_flow)
        self._open_lower = not isinstance(self.lower_bc, Wall)  # walls carry no flux
        self._open_upper = not isinstance(self.upper_bc, Wall)
        self._strang = settings.splitting == "strang" and bool(self.sources)
        positive = getattr(self.rp, "positive_component", None)
        self._positive = -1 if positive is None else int(positive)
        self._capacity = capacity_row(self.problem, self.auxbc, self._positive, self.solver_name)
        # Δx of the Courant number: Δx min κ with a capacity (the narrowest physical cell)
        self._cfl_dx = (self._dx if self._capacity is None
                        else self._dx * float(self._capacity[NUM_GHOST:-NUM_GHOST].min()))
        self._compiled = settings.kernel == "compiled"
        kernels = select_kernels(self.rp, self._compiled)
        self._window_kernel, self._kernel, self._params = (kernels.window, kernels.interface,
                                                           kernels.params)
        # the hook of another scheme (clawlike.mol): it takes over steps 2-3 and updates every cell
        self.scheme = build_scheme(self)
        if self.scheme is not None:
            self._riemann, self._hyperbolic_update = self.scheme.trial_step, self.scheme.accept_step
            self.active, self.window, self._window = None, (0, self.grid.num_cells), None
            self._last = self.scheme.guard_solve(self.qbc)
        self._solver_fix = self.rp.after_step()  # e.g. zero the momentum of dry cells

    def fill_ghost_cells(self) -> None:
        """Fill the ghost cells of q and aux for the current time."""
        if self._compiled_fill is not None:
            function, args = self._compiled_fill
            status = function(self.qbc, self.auxbc, *args, self.t)
            if status:
                raise ghost_fill_error(status, self.lower_bc, self.upper_bc, self.t)
        else:
            fill_ghosts(self.qbc, self.auxbc, self.lower_bc, self.upper_bc, NUM_GHOST, self.t)

    @property
    def q(self) -> np.ndarray:
        """Interior state (a view), shape (num_eqn, num_cells)."""
        return self.qbc[:, NUM_GHOST:-NUM_GHOST]

    @property
    def aux(self) -> np.ndarray:
        """Interior auxiliary fields (a view), shape (num_aux, num_cells)."""
        return self.auxbc[:, NUM_GHOST:-NUM_GHOST]

    # -- the active window -------------------------------------------------------------------
    def _reset_window(self) -> None:
        """Start the window on the whole domain (it shrinks after the first step)."""
        self.window = (0, self.grid.num_cells)
        self._window = None if self.active is None else ActiveWindow(
            self.grid.num_cells, self.active[0], self.active[1],
            not freezable(self.lower_bc, self.rp.num_eqn),
            not freezable(self.upper_bc, self.rp.num_eqn), bool(self.sources))

    def _update_window(self) -> None:
        """Move the active window for the next step (exact: see :mod:`clawlike.timeloop.window`)."""
        self.window = self._window.advance(self.qbc, self.forcing, self.grid, self.t,
                                           self._last[2])

    def _exact_window_speed(self, smax: float) -> float:
        """Grow the window while an edge interface is loud; add the frozen outside speeds."""
        while smax == smax:  # not NaN
            _, waves, _, amdq, apdq = self._last
            grown = self._window.inspect(waves, amdq, apdq)
            if grown is None:
                break
            self._window.move(grown, self._last[2])
            self.window = grown
            smax = self._solve_window()
        outside = self._window.outside_speed
        return outside if smax < outside else smax

    # -- one step ------------------------------------------------------------------------------
    def _riemann(self, dt: float) -> float:
        """Fill ghosts and solve at every interface of the window; return the Courant number."""
        if self._fill_args is not None:
            if self._compiled_fill[0](*self._fill_args, self.t):
                self.fill_ghost_cells()  # raises the refusal
        else:
            self.fill_ghost_cells()
        smax = self._solve_window()
        if self._window is not None:
            smax = self._exact_window_speed(smax)
        return smax * (dt / self._cfl_dx)

    def _solve_window(self) -> float:
        """Solve at every interface of the window; return max |s| (NaN if a speed is NaN)."""
        if self._views_window != self.window:
            self._window_views()
        if self._window_kernel is not None:  # the common case, kept short
            return self._window_kernel(*self._window_args)
        qw, q_l, q_r, aux_l, aux_r, _, waves, speeds, amdq, apdq = self._views
        if self._kernel is not None:
            self._kernel(q_l, q_r, aux_l, aux_r, self._params, waves, speeds, amdq, apdq)
        else:
            waves, speeds, amdq, apdq = self.rp.solve(q_l, q_r, aux_l, aux_r)
        self._last = (qw, waves, speeds, amdq, apdq)
        return max_cfl(speeds, 1.0)

    def _window_views(self) -> tuple:
        """Views of the arrays on the active window (rebuilt only when it moves)."""
        if self._views_window != self.window:
            lo, hi = self.window
            m = hi - lo + 2 * NUM_GHOST
            qw = self.qbc[:, lo : lo + m]
            aw = self.auxbc[: self.rp.num_aux, lo : lo + m]
            self._views = (qw, qw[:, :-1], qw[:, 1:], aw[:, :-1], aw[:, 1:], aw,
                           self._waves[:, :, : m - 1], self._speeds[:, : m - 1],
                           self._amdq[:, : m - 1], self._apdq[:, : m - 1])
            self._views_window = self.window
            views = self._views
            self._last = (views[0], *views[6:])
            self._window_args = (views[0], aw, self._params, *views[6:])
        return self._views

    def _hyperbolic_update(self, dt: float) -> None:
        qw, waves, speeds, amdq, apdq = self._last
        at_boundary = self._track_outflow and (
            (self.window[0] == 0 and self._open_lower)
            or (self.window[1] == self.grid.num_cells and self._open_upper))
        if at_boundary:  # what the update changes in the window crossed the domain ends
            inner = qw[0, NUM_GHOST:-NUM_GHOST]
            before = float(inner.sum())
        dtdx = dt / self._dx
        second = self._second_order
        positive = self._positive
        if self._capacity is not None:
            finite = self._capacity_update(dtdx)
        elif self._kernel is not None:
            finite = update_compiled(qw, waves, speeds, amdq, apdq, dtdx, second,
                                     self._limiter, self._fwave, positive)
        else:
            finite = update_numpy(qw, waves, speeds, amdq, apdq, dtdx, second,
                                  self.settings.limiter, self.rp.fwave, positive)
        if self._solver_fix is not None:  # the solver's fix (e.g. dry cells: hu = 0)
            self._solver_fix[0](qw, self._views[5], amdq, apdq, dtdx, second,
                                self._solver_fix[1])
        if finite and not at_boundary:
            return
        if not finite:
            raise self._nonfinite("after the wave-propagation update")
        if at_boundary:
            add_outflow(self.budget, before, float(inner.sum()), self._dx)

    def _capacity_update(self, dtdx: float) -> bool:
        """The update with Δt/(κ_i Δx) (a problem's ``capacity_aux``); True when finite."""
        qw, waves, speeds, amdq, apdq = self._last
        lo = self.window[0]
        kappa = self._capacity[lo : lo + qw.shape[1]]
        if self._kernel is not None:
            return update_capacity_compiled(qw, waves, speeds, amdq, apdq, dtdx, kappa,
                                            self._second_order, self._limiter, self._fwave)
        return update_numpy(qw, waves, speeds, amdq, apdq, dtdx, self._second_order,
                            self.settings.limiter, self.rp.fwave, capacity=kappa)

    def _sources(self, t: float, dt: float, reverse: bool = False, first: int = 0) -> None:
        """The sources over [t, t + dt] in order (from the ``first``), or in reverse."""
        if not self.sources:
            return
        lo, hi = self.window
        order = (range(len(self.sources) - 1, -1, -1) if reverse
                 else range(first, len(self.sources)))
        for k in order:
            src, memory = self.sources[k], self.memory[k]
            if src.is_idle(t, memory):
                continue
            ctx = SourceContext(self.q, self.aux, self.grid.centers, self._dx,
                                slice(lo, hi), memory, self.budget, self._compiled)
            advance_source(src, ctx, t, dt, self.settings.integrator)

    def _nonfinite(self, where: str) -> NonFiniteStateError:
        bad = np.flatnonzero(~np.all(np.isfinite(self.q), axis=0))
        cell = int(bad[0]) if bad.size else -1
        values = ", ".join(f"{c}={self.q[k, cell]:.6g}"
                           for k, c in enumerate(self.rp.components)) if bad.size else "?"
        x = self.grid.centers[cell] if bad.size else float("nan")
        return NonFiniteStateError(f"non-finite state {where} at t={self.t:.9g} s, cell {cell} "
                                   f"(x={x:.6g} m): {values}")

    def step(self, dt: float | None = None) -> float:
        """Take one accepted step of at most ``dt``; return the Δt actually taken.

        Without ``dt``, the step the CFL condition proposes: ``cfl·Δx/max|s|``
        from the last step's speeds (from the current state's for the first),
        capped by ``dt_max``. A step whose Courant number exceeds ``cfl_max``
        is retaken shorter. Only the state advances: the monitor, the gauges
        and the steady-state check belong to :meth:`advance` and :meth:`run`.
        """
        if dt is None:
            if self.dt_next <= 0:
                self.dt_next = self._initial_dt()
            dt = min(self.dt_next, self.settings.dt_max)
        cfl_max, cfl, strang = self._cfl_max, self._cfl, self._strang
        if not strang:  # the common case: sources (if any) once, after the update
            nu = self._riemann(dt)
            while not nu <= cfl_max:  # also catches NaN
                if not math.isfinite(nu):
                    raise self._nonfinite("in the Riemann solve")
                self.rejected += 1
                dt = dt * cfl / nu
                nu = self._riemann(dt)
            self._hyperbolic_update(dt)
            if self.sources:
                self._sources(self.t, dt)
            return self._finish_step(dt, nu)
        while True:  # strang: a rejected step must undo its first half source step
            saved = (self.qbc.copy(), self.auxbc.copy(), copy.deepcopy(self.memory),
                     dict(self.budget))
            self._sources(self.t, 0.5 * dt)
            nu = self._riemann(dt)
            if not math.isfinite(nu):
                raise self._nonfinite("in the Riemann solve")
            if nu <= cfl_max:
                break
            self.rejected += 1
            self.qbc[...], self.auxbc[...] = saved[0], saved[1]
            for memory, before in zip(self.memory, saved[2], strict=True):
                memory.clear()
                memory.update(before)
            restore_budget(self.budget, saved[3])
            dt = dt * cfl / nu
        self._hyperbolic_update(dt)
        self._sources(self.t + 0.5 * dt, 0.5 * dt, reverse=True)
        return self._finish_step(dt, nu)

    def _finish_step(self, dt: float, nu: float) -> float:
        """Advance the clock, propose the next Δt from this step's speeds, move the window."""
        self.t += dt
        self.steps += 1
        smax_dt = nu / dt if dt > 0 else 0.0  # = max|s|/dx
        self.dt_next = self._cfl / smax_dt if smax_dt > 0 else self.settings.dt_max
        if self._guard is not None:
            self._guard.check(self.qbc, self.auxbc, self.window, self.t, self._last,
                              self.grid.centers)
        if self._window is not None:
            self._update_window()
        return dt

    def _initial_dt(self) -> float:
        probe = self._riemann if self.scheme is None else self.scheme.courant
        nu = probe(1.0)  # Courant number for Δt = 1 s is max|s|/dx
        if not math.isfinite(nu):
            raise self._nonfinite("in the initial state")
        return self.settings.cfl / nu if nu > 0 else self.settings.dt_max

    # -- checkpoints -------------------------------------------------------------------------
    def checkpoint(self) -> dict[str, Any]:
        """The complete state needed to continue this run exactly."""
        return checkpoint_state(self)

    def restore(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`checkpoint` (for example one read from a file)."""
        restore_state(self, state)
        self._reset_window()  # exact, so restarting it on the whole domain changes nothing
