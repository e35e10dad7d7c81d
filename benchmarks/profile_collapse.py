"""Where a step of the flagship goes: each compiled piece of the step driver, timed alone.

The flagship (``sedimenting-collapse`` at its defaults) is run once by the Python time loop
(bitwise the same run as the driver's, tests/test_compiled_step.py), saving the state before
every ``--every``-th step. Each piece of the generated driver (the same compiled functions
``advance`` calls) is then called ``--reps`` times on every saved state from a compiled loop,
so that no Python dispatch is timed. Times are CPU times of the thread (``time.thread_time``),
so that the other processes of a loaded machine count less. Pieces that change the state
restore it first from a copy; the copy alone is timed and subtracted. The driver's own time
per step is measured the same way, for comparison with the sum of the pieces.

    python benchmarks/profile_collapse.py [--every 4] [--reps 20]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numba
import numpy as np

import clawlike
from clawlike.timeloop.driver_template import F, I


def record(every: int):
    """The flagship's states before every ``every``-th step: (qbc, auxbc, lo, hi, t, dt)."""
    sim = clawlike.simulation("sedimenting-collapse")
    sim.compiled_step = False
    states = []
    update = sim._update_window
    count = [0]

    def recording_update():
        update()
        count[0] += 1
        if count[0] % every == 0:
            states.append((sim.qbc.copy(), sim.auxbc.copy(), sim.window[0], sim.window[1],
                           sim.t, min(sim.dt_next, sim.settings.dt_max)))

    sim._update_window = recording_update
    sim.run()
    return states, sim.steps


def driver_seconds(repeats: int) -> tuple[float, int]:
    """Best wall time of the flagship's ``run()`` with the driver, and its steps."""
    best = np.inf
    for _ in range(repeats):
        sim = clawlike.simulation("sedimenting-collapse")
        start = time.thread_time()
        sim.run()
        best = min(best, time.thread_time() - start)
    return best, sim.steps


def make_benches(drv):
    """Compiled loops calling each piece of the driver module ``drv``."""
    riemann, hyperbolic, solve_window = drv.riemann, drv.hyperbolic, drv.solve_window
    fill_pair, loud_range, move_window = drv.fill_pair, drv.loud_range, drv.move_window
    monitor = getattr(drv, "MONITOR", None)
    sources, guard = drv.sources, drv.guard
    update = drv.update_compiled
    lo_slot, hi_slot, t_slot = I["LO"], I["HI"], F["T"]
    n_src = drv.NUM_SOURCES
    singles = [getattr(drv, f"SOURCE_{k}") for k in range(n_src)]

    @numba.njit
    def b_fill(reps, qbc, auxbc, fill, t):
        for _ in range(reps):
            fill_pair(qbc, auxbc, fill[0], fill[1], fill[2], fill[3], fill[4], t)

    @numba.njit
    def b_solve(reps, qbc, auxs, params, waves, speeds, amdq, apdq, lo, hi):
        s = 0.0
        for _ in range(reps):
            s += solve_window(qbc, auxs, params, waves, speeds, amdq, apdq, lo, hi)
        return s

    @numba.njit
    def b_loud(reps, waves, amdq, apdq, count):
        s = 0
        for _ in range(reps):
            a, b = loud_range(waves, amdq, apdq, count)
            s += a + b
        return s

    @numba.njit
    def b_riemann(reps, qbc, auxbc, auxs, params, waves, speeds, amdq, apdq, frozen, fill,
                  f, iv, dt, lo, hi):
        s = 0.0
        for _ in range(reps):
            iv[lo_slot], iv[hi_slot] = lo, hi
            s += riemann(qbc, auxbc, auxs, params, waves, speeds, amdq, apdq, frozen, fill,
                         f, iv, dt)[1]
        return s

    @numba.njit
    def b_copy(reps, qbc, saved, auxbc, saved_aux):
        for _ in range(reps):
            qbc[...] = saved
            auxbc[...] = saved_aux

    @numba.njit
    def b_update(reps, qbc, saved, auxbc, saved_aux, waves, speeds, amdq, apdq, dtdx, lo,
                 hi, limiter, positive):
        m = hi - lo + 4
        for _ in range(reps):
            qbc[...] = saved
            auxbc[...] = saved_aux
            update(qbc[..., lo:lo + m], waves[..., :m - 1], speeds[..., :m - 1],
                   amdq[..., :m - 1], apdq[..., :m - 1], dtdx, True, limiter, False, positive)

    @numba.njit
    def b_hyperbolic(reps, qbc, saved, auxbc, saved_aux, auxs, fix_params, waves, speeds,
                     amdq, apdq, f, iv, budget, dt):
        for _ in range(reps):
            qbc[...] = saved
            auxbc[...] = saved_aux
            hyperbolic(qbc, auxs, fix_params, waves, speeds, amdq, apdq, f, iv, budget, dt)

    @numba.njit
    def b_guard(reps, qbc, waves, amdq, apdq, f, iv, gs, gs_saved):
        for _ in range(reps):
            gs[...] = gs_saved
            guard(qbc, waves, amdq, apdq, f, iv, gs)

    @numba.njit
    def b_move(reps, qbc, speeds, frozen, forced, f, iv, t, lo, hi):
        for _ in range(reps):
            iv[lo_slot], iv[hi_slot] = lo, hi
            move_window(qbc, speeds, frozen, forced, f, iv, t)

    @numba.njit
    def b_monitor(reps, q, aux, t, mp, ms, ms_saved):
        stop = False
        for _ in range(reps):
            ms[...] = ms_saved
            stop |= monitor(q, aux, t, mp, ms)
        return stop

    benches = dict(fill=b_fill, solve=b_solve, loud=b_loud, riemann=b_riemann, copy=b_copy,
                   update=b_update, hyperbolic=b_hyperbolic, guard=b_guard, move=b_move,
                   monitor=b_monitor, sources=sources, singles=singles)
    return benches, t_slot


def source_bench(kernel):
    @numba.njit
    def b_source(reps, qbc, saved, auxbc, saved_aux, q, aux, lo, hi, t, dt, dx, sp, ss,
                 budget):
        for _ in range(reps):
            qbc[...] = saved
            auxbc[...] = saved_aux
            kernel(q, aux, lo, hi, t, dt, dx, sp, ss, budget)
    return b_source


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=4)
    parser.add_argument("--reps", type=int, default=20)
    args = parser.parse_args(argv)
    clawlike.run("sedimenting-collapse", dx=0.01)  # warm the caches
    states, steps = record(args.every)
    sim = clawlike.simulation("sedimenting-collapse")
    stepper = sim._stepper()
    drv = sys.modules[stepper.advance.py_func.__module__]
    benches, t_slot = make_benches(drv)
    stepper._to_arrays(sim, 10.0, 0.0)
    (qbc, auxbc, auxs, q, aux, params, fix_params, waves, speeds, amdq, apdq) = stepper.arrays
    f, iv, budget, gs = stepper.f, stepper.iv, stepper.budget, stepper.gs
    frozen = sim._window.frozen
    fill = stepper.fill
    forms = stepper.forms
    src_states = [(form.params, src.driver_form(sim.grid, mem).state)
                  for src, mem, form in zip(sim.sources, sim.memory, forms, strict=True)]
    src_benches = [source_bench(k) for k in benches["singles"]]
    mp, ms = stepper.monitor_params, stepper.monitor_state
    reps = args.reps
    totals: dict[str, float] = {}
    widths = []

    def timed(name, fn, *a):
        start = time.thread_time()
        fn(reps, *a)
        totals[name] = totals.get(name, 0.0) + (time.thread_time() - start) / reps

    for number, (qbc_s, auxbc_s, lo, hi, t, dt) in enumerate([states[0], *states]):
        if number == 1:  # the first pass compiled the loops: start again
            totals.clear()
            widths.clear()
        qbc[...] = qbc_s
        auxbc[...] = auxbc_s
        f[t_slot] = t
        iv[I["LO"]], iv[I["HI"]] = lo, hi
        widths.append(hi - lo)
        timed("fill (ghost cells)", benches["fill"], qbc, auxbc, fill, t)
        timed("solve_window (Riemann, window)", benches["solve"], qbc, auxs, params, waves,
              speeds, amdq, apdq, lo, hi)
        timed("loud_range (window edges)", benches["loud"], waves, amdq, apdq,
              hi - lo + 3)
        timed("riemann (fill+solve+loud+CFL)", benches["riemann"], qbc, auxbc, auxs, params,
              waves, speeds, amdq, apdq, frozen, fill, f, iv, dt, lo, hi)
        timed("copy (restore, subtracted)", benches["copy"], qbc, qbc_s, auxbc, auxbc_s)
        timed("update_compiled (wave propagation)", benches["update"], qbc, qbc_s, auxbc,
              auxbc_s, waves, speeds, amdq, apdq, dt / f[F["DX"]], lo, hi,
              iv[I["LIMITER"]], iv[I["POSITIVE"]])
        timed("hyperbolic (update+fix+budget)", benches["hyperbolic"], qbc, qbc_s, auxbc,
              auxbc_s, auxs, fix_params, waves, speeds, amdq, apdq, f, iv, budget, dt)
        for k, (bench, (sp, ss)) in enumerate(zip(src_benches, src_states, strict=True)):
            timed(f"source {k}: {type(sim.sources[k]).__name__}", bench, qbc, qbc_s, auxbc,
                  auxbc_s, q, aux, lo, hi, t, dt, f[F["DX"]], sp, ss, budget)
        qbc[...] = qbc_s
        auxbc[...] = auxbc_s
        if iv[I["GUARD"]]:
            gsave = gs.copy()
            timed("guard", benches["guard"], qbc, waves, amdq, apdq, f, iv, gs, gsave)
        timed("move_window", benches["move"], qbc, speeds, frozen, stepper.forced, f, iv,
              t + dt, lo, hi)
        iv[I["LO"]], iv[I["HI"]] = lo, hi
        if drv.__dict__.get("MONITOR") is not None:
            timed("monitor", benches["monitor"], q, aux, t + dt, mp, ms, ms.copy())
    n = len(states)
    copy = totals.pop("copy (restore, subtracted)") / n
    wall, driver_steps = driver_seconds(5)
    active = float(np.mean(widths))
    print(f"flagship: {driver_steps} steps, driver {1e6 * wall / driver_steps:.2f} µs/step, "
          f"mean active cells {active:.0f} ({n} states sampled of {steps}); "
          f"load {' '.join(open('/proc/loadavg').read().split()[:3])}")
    print(f"restore copy {1e6 * copy:.2f} µs (subtracted where the piece restores)")
    restoring = ("update", "hyperbolic", "source")
    print("| piece | µs/step | ns/active cell-step |\n|---|---:|---:|")
    for name, total in totals.items():
        per = total / n - (copy if name.startswith(restoring) else 0.0)
        print(f"| {name} | {1e6 * per:.2f} | {1e9 * per / active:.1f} |")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("CLAWLIKE_QUIET_COMPILE", "1")
    raise SystemExit(main())
