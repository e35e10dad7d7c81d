"""The run loop of a :class:`~clawlike.timeloop.simulation.Simulation`: frames and stops.

:class:`RunLoop` holds what happens between steps: advancing to each output
time (landing on it exactly), recording a frame and handing it to the
``on_frame`` callback, the monitor, steady-state and gauge observers after
each step, and the summary of the finished run. The step itself (Riemann
solve, update, sources, window) is :class:`~clawlike.timeloop.simulation.Simulation`'s.
"""

from __future__ import annotations

import importlib
import os
import sys
import time as _time
from collections.abc import Callable

import numpy as np

from clawlike.errors import ClawlikeInputError, StepLimitError
from clawlike.progress import progress_bar as terminal_bar
from clawlike.timeloop.budget import mass_diagnostic
from clawlike.timeloop.kernels import flush_subnormals
from clawlike.timeloop.result import RunResult
from clawlike.timeloop.steady import RESIDUAL_LONG_NAME, next_output, takes_step_length

__all__ = ["RunLoop", "MIN_RELATIVE_DT", "progress_bar"]

#: A step shorter than this fraction of the run's duration means the run has failed.
MIN_RELATIVE_DT = 1e-12


class RunLoop:
    """Mixin of :class:`~clawlike.timeloop.simulation.Simulation`: the loop over steps."""

    # -- the loop ------------------------------------------------------------------------------
    def advance(self, t: float) -> bool:
        """Step until time ``t`` exactly, without recording frames.

        The first Δt comes from the initial wave speeds; the monitor, the gauges
        and the steady-state check see every step, as in :meth:`run`.

        Returns
        -------
        bool
            True when the monitor or a reached ``steady_tolerance`` stopped the
            run before t (then ``self.t < t``).

        Examples
        --------
        >>> from clawlike import simulation
        >>> sim = simulation("dam-break", nx=100)
        >>> sim.advance(0.5), sim.t
        (False, 0.5)
        """
        if t < self.t:
            raise ClawlikeInputError(f"cannot advance to t = {t} s: the run is at {self.t} s")
        self._start_observers()
        return self._advance_to(float(t), float(t), None)

    def _start_observers(self) -> None:
        """First Δt, the monitor's signature, the gauges' first sample."""
        if self.dt_next <= 0:
            self.dt_next = self._initial_dt()
        self._monitor_takes_dt = takes_step_length(self.monitor)
        if self.gauges is not None and not self.gauges.times:
            self.gauges.record(self.t, self.q, self.aux)

    def frame_diagnostics(self) -> dict[str, tuple[float, str, str]]:
        diag = mass_diagnostic(self.q, self.grid, self.rp.components, self._mass_units)
        diag["steady_residual"] = (self.steady.residual, "1", RESIDUAL_LONG_NAME)
        diag.update(self.problem.frame_diagnostics(self.grid, self.q, self.aux))
        diag.update(self.problem.budget_diagnostics(self.grid, self.q, self.aux, self.budget))
        return diag

    def run(self, on_frame: Callable[[RunLoop], None] | None = None,
            progress: bool = False) -> RunResult:
        """Advance to the last output time (or until the problem's monitor stops it).

        Parameters
        ----------
        on_frame : callable, optional
            Called as ``on_frame(self)`` after each frame is recorded (the
            writer uses it to flush each frame to disk). The time it takes is
            the summary's ``output_time_s``, not part of ``wall_time_s``.
        progress : bool
            Show a progress bar on stderr for runs longer than about a second.
        """
        schedule = self.settings.output_schedule()
        store: tuple[list, list, list, list] = ([], [], [], [])  # times, q, aux, diagnostics
        wall0, compile0 = _time.perf_counter(), self._compile_clock.elapsed()
        self._output_seconds = 0.0  # in on_frame (the writer), left out of wall_time_s
        self._start_observers()
        bar = progress_bar(schedule[-1], self.t, progress, self.monitor is not None)
        stopped = False
        if self.frame_index == 0:
            self._record(store, on_frame)
        try:
            target = self._next_output(schedule)
            while target is not None and not stopped:
                stopped = self._advance_to(target, schedule[-1], bar)
                self._record(store, on_frame)
                target = self._next_output(schedule)
        finally:
            if bar is not None:
                bar.close()
        wall = (_time.perf_counter() - wall0 - (self._compile_clock.elapsed() - compile0)
                - self._output_seconds)
        if self._compile_clock.compiled():  # what the next first compile here may take
            from clawlike.compile_time import record_compile

            record_compile(self._compile_clock.elapsed())
        return self._result(*store, wall)

    def _next_output(self, schedule: list[float]) -> float | None:
        """The next output time, None when the run is done (see :func:`next_output`)."""
        return next_output(schedule, self.frame_index, self.t, self.steady.every_step)

    def _record(self, store: tuple[list, list, list, list],
                on_frame: Callable[[RunLoop], None] | None) -> None:
        """Keep the current state as a frame and hand it to ``on_frame``."""
        # in the live state, so that a resumed run continues alike
        if not flush_subnormals(self.q, self._compiled):
            raise self._nonfinite("at an output time")
        flush_subnormals(self.aux, self._compiled)
        times, frames_q, frames_aux, diags = store
        times.append(self.t)
        frames_q.append(self.q.copy())
        frames_aux.append(self.aux.copy())
        diags.append(self.frame_diagnostics())
        self.frame_index += 1
        if on_frame is not None:  # its time is output_time_s (less any compile in it)
            start, compiled = _time.perf_counter(), self._compile_clock.elapsed()
            on_frame(self)
            spent = _time.perf_counter() - start - (self._compile_clock.elapsed() - compiled)
            self._output_seconds += spent

    #: Advance by the compiled step driver (:mod:`clawlike.timeloop.compiled_step`) when
    #: every part of the run has a compiled form: True wherever it can, False never (the
    #: Python path, the reference), None (default) for runs with sources or a monitor,
    #: whose Python between kernels costs most (a driver is compiled once per combination
    #: of kernels, seconds, then loaded from the cache). ``CLAWLIKE_COMPILED_STEP`` = 1 or
    #: 0 sets the default.
    compiled_step: bool | None = None

    def _advance_to(self, target: float, t_end: float, bar) -> bool:
        """Step until ``t = target`` exactly (or the monitor or a steady state stops the run:
        return True). With ``steady_tolerance``: until ``t >= target``, full steps."""
        stepper = self._stepper()
        stopped = False
        while self.t < target and not stopped:
            if stepper is None:
                stopped = self._python_step(target, t_end)
            else:
                stopped = self._compiled_steps(stepper, target, t_end)
            if bar is not None:
                bar.update(self.t - bar.n)
        return stopped

    def _stepper(self):
        """The run's compiled driver (built on first use), or None for the Python path."""
        wanted = self.compiled_step
        if wanted is None:
            setting = os.environ.get("CLAWLIKE_COMPILED_STEP", "")
            wanted = (setting == "1" or (setting != "0" and (
                bool(self.sources) or self.monitor is not None)))
        if not wanted:
            return None
        if getattr(self, "_compiled_stepper", False) is False:
            self._compiled_stepper = None
            if self._compiled:  # the driver's module is imported only for compiled runs
                self._compiled_stepper = _driver_module().build_stepper(self)
        return self._compiled_stepper

    def _compiled_steps(self, stepper, target: float, t_end: float) -> bool:
        """One call of the compiled driver towards ``target``, then what it handed over."""
        from clawlike.timeloop import driver_template as codes

        code = stepper.call(self, target, MIN_RELATIVE_DT * t_end)
        if code == codes.REACHED:
            return False
        if code == codes.STOPPED:
            return True
        if code == codes.NONFINITE_UPDATE:
            raise self._nonfinite("after the wave-propagation update")
        if code == codes.PYTHON_STEP:
            return self._python_step(target, t_end)
        first, dt, nu, remaining, measured = stepper.handed_over()
        self._window_views()  # the views of the window the driver left
        self._sources(self.t, dt, first=first)
        self._finish_step(dt, nu)
        if dt == remaining:
            self.t = target
        return self._after_step(dt, measured)

    def _python_step(self, target: float, t_end: float) -> bool:
        """One step towards ``target`` by the Python path; True when the run stops."""
        max_steps, dt_max = self.settings.max_steps, self.settings.dt_max
        dt_floor = MIN_RELATIVE_DT * t_end
        every = self.steady.every_step
        if self.steps >= max_steps:
            raise StepLimitError(
                f"max_steps={self.settings.max_steps} reached at t={self.t:.6g} s")
        remaining = target - self.t
        dt = min(self.dt_next, dt_max, remaining)
        if dt < dt_floor and dt < remaining:
            raise StepLimitError(
                f"time step collapsed to {dt:.3g} s at t={self.t:.9g} s "
                f"(step {self.steps}): wave speeds have blown up, so the state "
                "is probably unphysical; try order=1 or a positivity-"
                "preserving solver")
        if every:
            dt = min(self.dt_next, dt_max)  # never cut short (see _next_output)
        elif remaining - dt < 1e-12 * max(1.0, target):
            dt = remaining
        measured = every or dt == remaining  # the residual: every step, or each frame's
        if measured:
            self.steady.remember(self.q)
        taken = self.step(dt)
        if taken == remaining and not every:
            self.t = target  # land exactly on the output time
        return self._after_step(taken, measured)

    def _after_step(self, dt: float, measured: bool) -> bool:
        """Residual, gauges and monitor after an accepted step; True to stop the run."""
        stop = measured and self.steady.measure(self.q, dt, self.t)
        if self.gauges is not None:
            self.gauges.record(self.t, self.q, self.aux)
        if self.monitor is not None:
            if self._monitor_takes_dt:
                stop = self.monitor.after_step(self.t, self.q, self.aux, dt) or stop
            else:
                stop = self.monitor.after_step(self.t, self.q, self.aux) or stop
        return bool(stop)

    def _result(self, times, frames_q, frames_aux, diags, wall) -> RunResult:
        names = list(diags[0]) if diags else []
        diagnostics = {name: (np.array([d[name][0] for d in diags]), diags[0][name][1],
                              diags[0][name][2]) for name in names}
        summary = {"problem": self.problem.name, "solver": self.solver_name,
                   "t_final_s": float(self.t), "wall_time_s": wall, "steps": self.steps,
                   "rejected_steps": self.rejected, "cells": self.grid.num_cells,
                   "dx_m": self.grid.dx, "compile_time_s": self._compile_clock.elapsed(),
                   "output_time_s": self._output_seconds}
        summary["ns_per_cell_step"] = (1e9 * wall / (self.steps * self.grid.num_cells)
                                       if self.steps else float("nan"))
        if self.monitor is not None:
            summary.update(self.monitor.summary())
        summary.update(self.steady.summary())
        result = RunResult(self.problem, self.settings, self.grid, np.array(times),
                           np.array(frames_q), np.array(frames_aux), diagnostics, summary,
                           tuple(self.rp.components),
                           tuple(getattr(self.rp, "aux_components", ())) or
                           tuple(f"aux{k}" for k in range(self.auxbc.shape[0])),
                           self.solver_name, {"budget": dict(self.budget),
                                              "steady_history": self.steady.history(),
                                              "gauges": self.gauges})
        summary.update(self.problem.summary(result))
        return result


def _driver_module():
    """:mod:`clawlike.timeloop.compiled_step`, its first import (once a process: loading
    code, not running it) counted as compile time."""
    module = sys.modules.get("clawlike.timeloop.compiled_step")
    if module is None:
        from clawlike.compile_time import counted

        with counted():
            module = importlib.import_module("clawlike.timeloop.compiled_step")
    return module


def progress_bar(total: float, start: float, enabled: bool, stops_itself: bool = False,
                 stream=None):
    """A tqdm bar in simulated seconds on ``stream`` (stderr), only when it is a terminal;
    no ETA for a run that may stop before ``total``."""
    timing = ("t={n:.4g} s, stops by itself (t_final {total:.4g} s) [{elapsed}]"
              if stops_itself else "{l_bar}{bar}| t={n:.4g}/{total:.4g} s [{elapsed}<{remaining}]")
    return terminal_bar(total, enabled, stream, initial=start, unit="s(sim)", bar_format=timing)
