"""The whole step compiled: one call advances a run to its next output time (issue #11).

When the solver, the boundaries, the sources and the monitor of a run are all
built-ins with compiled forms, :class:`CompiledStepper` advances it by the generated
driver of :mod:`~clawlike.timeloop.driver_template`: the CFL choice, rejected steps,
the exact active window, the wave-propagation update, the solver's after-step fix,
the sources, the guards, the landing on the output time and the monitor, in one
compiled call per output time. Anything else (a user's Python solver, source,
boundary or monitor; Strang splitting, a capacity, gauges, a steady tolerance, a
generic integrator, another scheme) keeps the Python path, which stays the reference. A
term's own compiled integrator (``own_integrators``, offered to the driver by its
``integrator_driver_form``) runs in the driver like an exact step.

Composition: the core may not import the built-ins (the layers of
docs/architecture.md), and a cached Numba function that takes or closes over another
jitted function is recompiled in every new process. So the driver of a combination of
kernels is *generated* as a small module in a cache directory (``CLAWLIKE_CACHE_DIR``,
default ``~/.cache/clawlike``) that imports them by name; Numba caches it beside it.
Its name hashes its text and the files of the kernels it calls, so editing a kernel
gives a new driver.

Rare events hand the step over: a source kernel may return "needs Python" (the wedge
removal, a positivity clip that has something to clip) before changing anything, a
guard that would stop the run lets the Python path stop it with its message, and a
refused boundary, a step limit or a non-finite speed let the Python path take (and
report) the step. ``sim.compiled_step`` (:class:`~clawlike.timeloop.loop.RunLoop`) and
``CLAWLIKE_COMPILED_STEP`` say when the driver is used.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from clawlike.driver_codes import BUDGET_KEYS
from clawlike.provenance import __version__
from clawlike.source_base import chosen_integrator
from clawlike.timeloop.driver_template import AUX_FLAT, AUX_SLICE, BODY, HEADER, F, I
from clawlike.timeloop.steady import takes_step_length

__all__ = ["CompiledStepper", "build_stepper", "kernel_name", "driver_directory"]


#: The drivers imported by this process, by their text.
_LOADED: dict[str, object] = {}


def kernel_name(kernel) -> tuple[str, str] | None:
    """``(module, name)`` under which a module-level compiled kernel can be imported, or None."""
    function = getattr(kernel, "py_func", None)
    if function is None:
        return None
    module, name = function.__module__, function.__name__
    try:
        found = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        return None
    return (module, name) if getattr(found, "py_func", None) is function else None


def driver_directory() -> Path:
    """Where generated drivers (and Numba's cache of them) live; created if needed."""
    from clawlike.jit import cache_root

    path = cache_root() / "drivers"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".writable"
        probe.touch()
    except OSError:
        path = Path(tempfile.gettempdir()) / f"clawlike-drivers-{os.getuid()}"
        path.mkdir(parents=True, exist_ok=True)
    return path


def _driver_text(solver, fix, sources, monitor, aux_rows: int) -> str:
    """The generated module for these kernels (each a ``(module, name)``; fix/monitor or
    None) and ``aux_rows`` aux rows read by the solver."""
    parts = [("SOLVE", solver)] + ([("FIX", fix)] if fix else [])
    parts += [(f"SOURCE_{k}", name) for k, name in enumerate(sources)]
    parts += [("MONITOR", monitor)] if monitor else []
    modules = sorted({module for _, (module, _) in parts})
    imports = "\n".join(f"{alias} = getattr(sys.modules[{module!r}], {name!r})"
                        for alias, (module, name) in parts)
    header = HEADER.format(modules=modules, imports="import sys\n" + imports)
    constants = [f"F_{key} = {value}" for key, value in F.items()]
    constants += [f"I_{key} = {value}" for key, value in I.items()]
    constants += ["BUDGET_OUTFLOW = 2", "BUDGET_HAS_OUTFLOW = 5",
                  f"NUM_SOURCES = {len(sources)}",
                  "REACHED, STOPPED, PYTHON_STEP, HANDOFF, NONFINITE_UPDATE = range(5)"]
    if not fix:
        constants.append('\n\n@numba.njit(cache=True)\ndef FIX(q, aux, amdq, apdq, dtdx, '
                         'second_order, params):\n    return 0')
    args = "".join(f", sp{k}, ss{k}" for k in range(len(sources)))
    if sources:
        lines = [f"    if SOURCE_{k}(q, aux, lo, hi, t, dt, dx, sp{k}, ss{k}, budget):\n"
                 f"        return {k}" for k in range(len(sources))]
        constants.append('\n\n@numba.njit(cache=True, error_model="numpy")\n'
                         f"def sources(q, aux, lo, hi, t, dt, dx, budget{args}):\n"
                         + "\n".join(lines) + f"\n    return {len(sources)}")
        run = f"sources(q, aux, lo, hi, t, dt, f[F_DX], budget{args})"
    else:
        run = "0"
    call = "MONITOR(q, aux, f[F_T], mp, ms)" if monitor else "False"
    aux = AUX_FLAT.format(rows=aux_rows) if aux_rows <= 1 else AUX_SLICE
    return header + BODY.format(constants="\n".join(constants), aux_window=aux,
                                source_args=args, run_sources=run, monitor_call=call)


def _load_driver(text: str, modules: list[str]):
    """Write (once) and import the generated driver module; its ``advance`` function.

    The name hashes the text and the stamps of every source file of the clawlike packages
    (Numba's cache does not see a change in a kernel the driver calls, so any change
    gives a new name).
    """
    if text in _LOADED:
        return _LOADED[text]
    from clawlike.compile_time import counted
    from clawlike.jit import import_numba

    import_numba()  # a compile-time cost (the clock's hook) if a library kept Numba out
    with counted():  # hashing the sources, writing and importing: once per process
        advance = _import_driver(text, modules)
    _LOADED[text] = advance
    return advance


def _import_driver(text: str, modules: list[str]):
    """The ``advance`` function of the driver module of ``text``, written if it is new."""
    stamp = hashlib.sha256(text.encode())
    stamp.update(__version__.encode())
    packages = sorted({"clawlike", *(".".join(m.split(".")[:2]) for m in modules)})
    for package in packages:  # clawlike, and the built-ins' packages (riemann/, sources/, ...)
        folder = Path(importlib.import_module(package).__file__).parent
        for path in sorted(folder.rglob("*.py")):
            stat = path.stat()
            stamp.update(f"{path}:{stat.st_mtime_ns}:{stat.st_size}".encode())
    name = f"clawlike_driver_{stamp.hexdigest()[:20]}"
    if name in sys.modules:
        return sys.modules[name].advance
    path = driver_directory() / f"{name}.py"
    if not path.exists():
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module.advance


def _source_form(src, memory, grid, integrator: str):
    """A source's driver form for the step it takes under the run's ``integrator``
    (:func:`~clawlike.source_base.chosen_integrator`), or None when that step runs in Python."""
    chosen = chosen_integrator(src, integrator)
    if chosen == "exact":
        make = getattr(src, "driver_form", None)
        return make(grid, memory) if make is not None else None
    if chosen in src.own_integrators:  # the term's own compiled integrator
        make = getattr(src, "integrator_driver_form", None)
        return make(grid, memory, chosen) if make is not None else None
    return None  # a generic integrator (clawlike.source_base) runs in Python


def _source_forms(sim) -> list | None:
    """The driver forms of the run's sources, or None when one must keep the Python path."""
    forms = []
    for src, memory in zip(sim.sources, sim.memory, strict=True):
        form = _source_form(src, memory, sim.grid, sim.settings.integrator)
        if form is None or kernel_name(form.kernel) is None:
            return None
        if hasattr(src, "forced_cells") and form.forced is None:
            return None
        forms.append(form)
    return forms


def _flat_aux_rows(sim) -> int:
    """The solver's aux rows when they are a contiguous block of at most one row (then the
    driver reads them flat, :data:`~clawlike.timeloop.driver_template.AUX_FLAT`), else 2."""
    rows = sim.rp.num_aux
    return rows if rows == 0 or (rows == 1 and sim.auxbc.shape[0] == 1) else 2


def build_stepper(sim) -> CompiledStepper | None:
    """The compiled driver of ``sim`` (a Simulation), or None when it keeps the Python path."""
    if (not sim._compiled or sim.scheme is not None or sim._capacity is not None or sim._strang
            or sim.gauges is not None or sim.steady.every_step or sim._window_kernel is None
            or sim._fill_args is None):
        return None
    if kernel_name(sim._compiled_fill[0]) != ("clawlike.ghost_fill", "fill_pair"):
        return None
    solver = kernel_name(sim._window_kernel)
    fix = None if sim._solver_fix is None else kernel_name(sim._solver_fix[0])
    if solver is None or (sim._solver_fix is not None and fix is None):
        return None
    monitor_form = None
    if sim.monitor is not None:
        make = getattr(sim.monitor, "driver_form", None)
        takes_dt = takes_step_length(sim.monitor)
        monitor_form = make() if make is not None and not takes_dt else None
        if monitor_form is None or kernel_name(monitor_form.kernel) is None:
            return None
    forms = _source_forms(sim)
    if forms is None:
        return None
    names = [kernel_name(form.kernel) for form in forms]
    monitor = kernel_name(monitor_form.kernel) if monitor_form is not None else None
    text = _driver_text(solver, fix, names, monitor, _flat_aux_rows(sim))
    modules = sorted({m for m, _ in [solver, *([fix] if fix else []), *names,
                                     *([monitor] if monitor else [])]})
    for module in modules:
        importlib.import_module(module)
    return CompiledStepper(sim, _load_driver(text, modules), forms, monitor_form)


class CompiledStepper:
    """The generated driver of one run and the arrays it shares with the Python objects.

    The Python objects (the Simulation's clock and counters, the active window, the
    guard, the budget, the sources' and the monitor's memory) stay the truth between
    calls: :meth:`call` copies them into the control arrays, runs the driver and
    copies them back, so the Python path can take over at any step.
    """

    def __init__(self, sim, advance, forms, monitor_form):
        self.advance = advance
        self.forms = forms
        self.monitor_form = monitor_form
        self.f = np.zeros(len(F))
        self.iv = np.zeros(len(I), dtype=np.int64)
        self.budget = np.zeros(2 * len(BUDGET_KEYS))
        self.gs = np.zeros(9)
        forced = [form.forced for form in forms if form.forced is not None]
        self.forced = np.array(forced, dtype=np.float64).reshape(len(forced), 3)
        self.no_window = np.zeros((2, 1))  # the shape of ActiveWindow.frozen
        fix = sim._solver_fix
        self.fix_params = fix[1] if fix is not None else np.zeros(1)
        self.monitor_params = (monitor_form.params if monitor_form is not None
                               else np.zeros(1))
        self.monitor_state = (monitor_form.state if monitor_form is not None
                              else np.zeros(1))
        rows = sim.rp.num_aux  # see driver_template.AUX_FLAT: one contiguous row, flat
        auxs = (sim.auxbc[:rows].reshape(-1, order="F") if _flat_aux_rows(sim) <= 1
                else sim.auxbc[:rows])
        self.arrays = (sim.qbc, sim.auxbc, auxs, sim.q, sim.aux,
                       sim._params, self.fix_params, sim._waves, sim._speeds, sim._amdq,
                       sim._apdq)
        self.fill = tuple(sim._fill_args[2:])
        self._constants(sim)

    def _constants(self, sim) -> None:
        f, iv, settings = self.f, self.iv, sim.settings
        f[F["DT_MAX"]], f[F["CFL"]], f[F["CFL_MAX"]] = settings.dt_max, sim._cfl, sim._cfl_max
        f[F["CFL_DX"]], f[F["DX"]] = sim._cfl_dx, sim._dx
        iv[I["MAX_STEPS"]], iv[I["N"]] = settings.max_steps, sim.grid.num_cells
        iv[I["SECOND"]], iv[I["LIMITER"]] = sim._second_order, sim._limiter
        iv[I["FWAVE"]], iv[I["POSITIVE"]] = sim._fwave, sim._positive
        iv[I["TRACK"]] = sim._track_outflow
        iv[I["OPEN_LO"]], iv[I["OPEN_HI"]] = sim._open_lower, sim._open_upper
        iv[I["FIX"]] = sim._solver_fix is not None
        window = sim._window
        iv[I["WINDOW"]] = window is not None
        if window is not None:
            f[F["THRESHOLD"]] = window.threshold
            iv[I["PIN_LO"]], iv[I["PIN_HI"]] = window.pin_lower, window.pin_upper
            iv[I["TRACK_MAT"]], iv[I["COMPONENT"]] = window.track_material, window.component
        guard = sim._guard
        iv[I["GUARD"]] = guard is not None
        if guard is not None:
            f[F["FLOOR"]] = guard.floor
            iv[I["DEPTH"]], iv[I["CHECK_MASS"]] = guard.depth, guard.check_mass

    def call(self, sim, target: float, dt_floor: float) -> int:
        """Run the driver towards ``target`` (a step below ``dt_floor`` is the Python path's
        to report); a return code of :mod:`~clawlike.timeloop.driver_template`."""
        self._to_arrays(sim, target, dt_floor)
        states = []
        for src, memory, form in zip(sim.sources, sim.memory, self.forms, strict=True):
            states += [form.params, _source_form(src, memory, sim.grid,
                                                 sim.settings.integrator).state]
        # the window's frozen speeds: a restored run has a new ActiveWindow
        frozen = sim._window.frozen if sim._window is not None else self.no_window
        code = self.advance(*self.arrays, frozen, sim.steady.before, self.fill, self.f,
                            self.iv, self.budget, self.gs, self.forced, self.monitor_params,
                            self.monitor_state, *states)
        self._from_arrays(sim)
        return int(code)

    def handed_over(self) -> tuple[int, float, float, float, bool]:
        """``(first source, dt, Courant number, remaining, measured)`` of a handed-over step."""
        f, iv = self.f, self.iv
        return (int(iv[I["PHASE"]]), float(f[F["DT"]]), float(f[F["NU"]]),
                float(f[F["REMAINING"]]), bool(iv[I["MEASURED"]]))

    def _to_arrays(self, sim, target: float, dt_floor: float) -> None:
        f, iv = self.f, self.iv
        f[F["T"]], f[F["DT_NEXT"]], f[F["TARGET"]] = sim.t, sim.dt_next, target
        f[F["DT_FLOOR"]] = dt_floor
        f[F["RESIDUAL"]] = sim.steady.residual
        iv[I["STEPS"]], iv[I["REJECTED"]] = sim.steps, sim.rejected
        iv[I["LO"]], iv[I["HI"]] = sim.window
        window = sim._window
        if window is not None:
            f[F["OUTSIDE"]] = window.outside_speed
            iv[I["LOUD_FIRST"]], iv[I["LOUD_LAST"]] = window.loud
        for k, key in enumerate(BUDGET_KEYS):
            self.budget[k] = sim.budget.get(key, 0.0)
            self.budget[len(BUDGET_KEYS) + k] = key in sim.budget
        guard = sim._guard
        if guard is not None:
            gs = self.gs
            gs[0], gs[1] = guard.reference is not None, guard.reference or 0.0
            gs[2] = guard.outside is not None
            if guard.outside is not None:
                (gs[3], gs[4]), gs[5] = guard.outside
            gs[6] = guard.edge_momentum is not None
            if guard.edge_momentum is not None:
                gs[7], gs[8] = guard.edge_momentum
        if self.monitor_form is not None:
            self.monitor_state[:] = sim.monitor.driver_state()

    def _from_arrays(self, sim) -> None:
        f, iv = self.f, self.iv
        sim.t, sim.dt_next = float(f[F["T"]]), float(f[F["DT_NEXT"]])
        sim.steps, sim.rejected = int(iv[I["STEPS"]]), int(iv[I["REJECTED"]])
        sim.steady.residual = float(f[F["RESIDUAL"]])
        sim.window = (int(iv[I["LO"]]), int(iv[I["HI"]]))
        window = sim._window
        if window is not None:
            window.bounds = sim.window
            window.outside_speed = float(f[F["OUTSIDE"]])
            window.loud = (int(iv[I["LOUD_FIRST"]]), int(iv[I["LOUD_LAST"]]))
        for k, key in enumerate(BUDGET_KEYS):
            if self.budget[len(BUDGET_KEYS) + k]:
                sim.budget[key] = float(self.budget[k])
        guard = sim._guard
        if guard is not None:
            gs = self.gs
            guard.reference = float(gs[1]) if gs[0] else None
            guard.outside = (((int(gs[3]), int(gs[4])), float(gs[5])) if gs[2] else None)
            guard.edge_momentum = (float(gs[7]), float(gs[8])) if gs[6] else None
        if self.monitor_form is not None:
            sim.monitor.driver_sync(self.monitor_state)
