"""Dam-break speed and accuracy: clawlike (Numba and plain NumPy) and, if installed, PyClaw.

Configuration (issue #2): x in [-5, 5], h_l = 3, h_r = 1, g = 1, t = 2, Roe solver,
second order, van Leer limiter, CFL 0.9, at 100, 400, 1600 and 6400 cells. Prints wall
time, ns per cell-step and relative L1 error of h; with clawpack installed, runs
PyClaw's classic solver (Fortran kernels) on the same configuration in the same process
and prints the time ratio. Numba compile / cache-load time is reported separately.

Each size runs twice: on the plain initial depths (3 and 1, bitwise uniform on each side)
and on depths carrying a 1e-12 relative ripple (the same in both codes), so that no
shortcut for bitwise-uniform stretches (such as the Roe window kernel's reuse of a
state's speeds) can inflate the comparison (issue #9).

    python benchmarks/dam_break.py [--quick] [--markdown results/dam_break.md]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

import clawlike
from clawlike.exact import dam_break
from clawlike.studies.timing import relative_l1, warm_up

# kernels from Numba, as the README's figures were measured: a library built by
# `clawlike ahead` adds its per-call type check (benchmarks/startup.py times it)
os.environ.setdefault("CLAWLIKE_AHEAD", "0")

CONFIG = {"solver": "roe", "order": 2, "limiter": "vanleer", "cfl": 0.9, "t_final": 2.0,
          "frames": 1}
SIZES = (100, 400, 1600, 6400)
RIPPLE = 1e-12  #: relative amplitude of the ripple on the initial depths


def ripple(nx: int) -> np.ndarray:
    """1 + a relative ripple of amplitude RIPPLE, the same for a given nx in both codes."""
    return 1.0 + RIPPLE * np.random.default_rng(20261216).uniform(-1.0, 1.0, nx)


def clawlike_run(nx: int, repeats: int, rippled: bool, **extra):
    """Best wall time of clawlike's run; returns (seconds, steps, result)."""
    best, result = np.inf, None
    for _ in range(repeats):
        sim = clawlike.simulation("dam-break", nx=nx, **CONFIG, **extra)
        if rippled:
            sim.q[0] *= ripple(nx)
        start = time.perf_counter()
        result = sim.run()
        best = min(best, time.perf_counter() - start)
    return best, result.summary["steps"], result


def pyclaw_run(nx: int, rippled: bool):
    """PyClaw classic solver with the Fortran Roe kernel; returns (seconds, h, steps, x)."""
    from clawpack import pyclaw, riemann

    solver = pyclaw.ClawSolver1D(riemann.shallow_roe_with_efix_1D)
    solver.limiters = pyclaw.limiters.tvd.vanleer
    solver.order = 2
    solver.cfl_desired, solver.cfl_max = 0.9, 1.0
    solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.extrap
    solver.dt_initial = 0.9 * 10.0 / nx / (np.sqrt(3.0))
    domain = pyclaw.Domain([pyclaw.Dimension(-5.0, 5.0, nx, name="x")])
    state = pyclaw.State(domain, 2, 0)
    state.problem_data["grav"] = 1.0
    state.problem_data["dry_tolerance"] = 1e-3
    state.problem_data["sea_level"] = 0.0
    x = state.grid.x.centers
    state.q[0] = np.where(x < 0, 3.0, 1.0) * (ripple(nx) if rippled else 1.0)
    state.q[1] = 0.0
    claw = pyclaw.Controller()
    claw.tfinal, claw.num_output_times = 2.0, 1
    claw.solution = pyclaw.Solution(state, domain)
    claw.solver = solver
    claw.output_format = None
    claw.keep_copy = True
    claw.verbosity = 0
    start = time.perf_counter()
    claw.run()
    seconds = time.perf_counter() - start
    return seconds, claw.frames[-1].q[0].copy(), solver.status["numsteps"], x


def pyclaw_available() -> bool:
    try:
        from clawpack import pyclaw, riemann  # noqa: F401
    except ImportError:
        return False
    return True


def measure(nx: int, repeats: int, rippled: bool, have_pyclaw: bool) -> dict:
    """One table row: clawlike (compiled and NumPy) and, if installed, PyClaw.

    The compiled clawlike run and the PyClaw run alternate, best of ``repeats``
    each, so that a change of the machine's load hits both alike.
    """
    seconds, py_s = np.inf, np.inf
    for _ in range(repeats):
        run_s, steps, result = clawlike_run(nx, 1, rippled)
        seconds = min(seconds, run_s)
        if have_pyclaw:
            py = pyclaw_run(nx, rippled)
            if py[0] < py_s:
                py_s, h, py_steps = py[0], py[1], py[2]
    plain_s, _, _ = clawlike_run(nx, max(1, repeats // 2), rippled, kernel="numpy")
    row = {"nx": nx, "initial": "rippled" if rippled else "plain", "steps": steps,
           "wall_time_s": seconds, "ns_per_cell_step": 1e9 * seconds / (steps * nx),
           "l1_error_rel": relative_l1(result), "numpy_wall_time_s": plain_s,
           "numpy_over_clawlike": plain_s / seconds}
    if have_pyclaw:
        edges = np.linspace(-5, 5, nx + 1)
        nodes, weights = np.polynomial.legendre.leggauss(8)
        xs = (0.5 * (edges[1:] + edges[:-1]))[:, None] + 0.5 * (10 / nx) * nodes
        exact = 0.5 * (dam_break(xs.ravel(), 2.0, 3.0, 1.0, 1.0)[0].reshape(nx, 8)
                       * weights).sum(axis=1)
        row.update({"pyclaw_wall_time_s": py_s, "pyclaw_steps": py_steps,
                    "pyclaw_l1_error_rel": float(np.abs(h - exact).sum() / exact.sum()),
                    "clawlike_over_pyclaw": seconds / py_s})
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repetition, no 6400")
    parser.add_argument("--markdown", type=Path, help="also write the table as Markdown")
    parser.add_argument("--json", type=Path, help="also write the rows as JSON")
    args = parser.parse_args()
    repeats = 1 if args.quick else 7
    sizes = SIZES[:-1] if args.quick else SIZES
    compile_s = warm_up("dam-break", **CONFIG)
    warm_up("dam-break", **CONFIG, kernel="numpy")
    have_pyclaw = pyclaw_available()
    rows = []
    for nx in sizes:
        for rippled in (False, True):
            rows.append(measure(nx, repeats, rippled, have_pyclaw))
    header = ("| cells | initial depths | steps | wall time [s] | ns/cell-step | rel. L1 error "
              "| NumPy path [s] | NumPy/Numba |" + (" PyClaw [s] | PyClaw L1 | clawlike/PyClaw |"
                                   if have_pyclaw else ""))
    lines = [header, "|" + "---|" * (header.count("|") - 1)]
    for r in rows:
        line = (f"| {r['nx']} | {r['initial']} | {r['steps']} | {r['wall_time_s']:.4f} | "
                f"{r['ns_per_cell_step']:.0f} | {r['l1_error_rel']:.2e} | "
                f"{r['numpy_wall_time_s']:.4f} | {r['numpy_over_clawlike']:.1f}x |")
        if have_pyclaw:
            line += (f" {r['pyclaw_wall_time_s']:.4f} | {r['pyclaw_l1_error_rel']:.2e} | "
                     f"{r['clawlike_over_pyclaw']:.3f} |")
        lines.append(line)
    table = "\n".join(lines)
    note = (f"Numba compile/cache-load time (excluded above): {compile_s:.2f} s. "
            f"PyClaw {'measured in the same process' if have_pyclaw else 'not installed'}. "
            f"'rippled': initial depths times 1 + {RIPPLE:g} U(-1, 1) in both codes.")
    print(table)
    print(note)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(table + "\n\n" + note + "\n")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
