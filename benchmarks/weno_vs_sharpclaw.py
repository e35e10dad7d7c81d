"""WENO5 speed against PyClaw's SharpClaw on the same smooth problem, side by side in one run.

Problem: the ``acoustics-packet`` (ρ = K = 1, packet half-width 0.25 m, wavelength 1 m,
periodic [−1, 1], t = 1 s). Both codes: WENO5 of the conserved variables (SharpClaw's
``char_decomp = 0``), SSP(10,4) (``ssp-rk104`` / ``'SSP104'``), the same Courant numbers
(desired / max). SharpClaw runs its Fortran kernels (``riemann.acoustics_1D``). For each
grid: wall time (best of n, set-up excluded), L1 error of the pressure against the exact
cell averages, and the time ratio. "Time at equal error" is read off the two
work-precision lines (log-log interpolation of wall time against error) at each error
clawlike reaches.

    python benchmarks/weno_vs_sharpclaw.py [--quick] [--cfl 2.45,2.5] [--markdown PATH]
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np

import clawlike
from clawlike.studies.timing import run_pyclaw, time_run, warm_up

# kernels from Numba, as the README's figures were measured: a library built by
# `clawlike ahead` adds its per-call type check (benchmarks/startup.py times it)
os.environ.setdefault("CLAWLIKE_AHEAD", "0")

PROBLEM = "acoustics-packet"
VALUES = {"t_final": 1.0, "frames": 1, "width": 0.25, "wavelength": 1.0, "rho": 1.0,
          "bulk": 1.0, "scheme": "weno5", "time_integrator": "ssp-rk104"}
SIZES = (100, 200, 400, 800, 1600, 3200)


def l1_pressure(problem, nx: int, q: np.ndarray, t: float) -> float:
    grid = problem.grid(nx)
    exact = problem.cell_average_exact(grid, t)
    return float(np.abs(q[0] - exact[0]).sum() * grid.dx)


def sharpclaw_run(problem, nx: int, cfl: tuple[float, float]):
    """PyClaw SharpClaw (Fortran) on the packet; returns (seconds, q, steps)."""
    from clawpack import pyclaw, riemann

    solver = pyclaw.SharpClawSolver1D(riemann.acoustics_1D)
    solver.weno_order, solver.lim_type, solver.char_decomp = 5, 2, 0
    solver.time_integrator = "SSP104"
    solver.cfl_desired, solver.cfl_max = cfl
    solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.periodic
    solver.dt_initial = cfl[0] * 2.0 / nx  # sound speed 1
    domain = pyclaw.Domain([pyclaw.Dimension(-1.0, 1.0, nx, name="x")])
    state = pyclaw.State(domain, 2, 0)
    rho, bulk = problem.rho, problem.bulk
    state.problem_data.update(rho=rho, bulk=bulk, zz=math.sqrt(rho * bulk),
                              cc=math.sqrt(bulk / rho))
    state.q[...] = problem.cell_average_exact(problem.grid(nx), 0.0)
    return run_pyclaw(solver, state, domain, VALUES["t_final"])


def time_at_error(errors, times, target: float) -> float:
    """Wall time at ``target`` error on the log-log line through the measured points."""
    le, lt = np.log(np.asarray(errors)), np.log(np.asarray(times))
    order = np.argsort(le)
    return float(np.exp(np.interp(math.log(target), le[order], lt[order])))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repetition, up to 800 cells")
    parser.add_argument("--cfl", default="2.45,2.5", help="desired,max Courant number")
    parser.add_argument("--markdown", type=Path, help="also write the table as Markdown")
    args = parser.parse_args()
    cfl = tuple(float(v) for v in args.cfl.split(","))
    repeats = 1 if args.quick else 3
    sizes = SIZES[:4] if args.quick else SIZES
    values = {**VALUES, "cfl": cfl[0], "cfl_max": cfl[1]}
    compile_s = warm_up(PROBLEM, **values)
    problem = clawlike.configure(PROBLEM, values)[0]
    sharpclaw_run(problem, 16, cfl)  # PyClaw's own start-up, excluded like Numba's
    rows = []
    for nx in sizes:
        ours = time_run(PROBLEM, repeats, nx=nx, **values)
        seconds, q, steps = min((sharpclaw_run(problem, nx, cfl) for _ in range(repeats)),
                                key=lambda r: r[0])
        rows.append({"nx": nx, "steps": ours.steps, "wall": ours.wall_time_s,
                     "l1": l1_pressure(problem, nx, ours.result.q, ours.result.t),
                     "sc_steps": steps, "sc_wall": seconds,
                     "sc_l1": l1_pressure(problem, nx, q, VALUES["t_final"])})
    lines = ["| cells | steps | clawlike [s] | clawlike L1 | SharpClaw steps | SharpClaw [s] "
             "| SharpClaw L1 | time ratio (same grid) | ratio at equal error |",
             "|---|---|---|---|---|---|---|---|---|"]
    sc_errors, sc_times = [r["sc_l1"] for r in rows], [r["sc_wall"] for r in rows]
    for r in rows:
        inside = min(sc_errors) <= r["l1"] <= max(sc_errors)
        equal = (f"{r['wall'] / time_at_error(sc_errors, sc_times, r['l1']):.3f}"
                 if inside else "outside")
        lines.append(f"| {r['nx']} | {r['steps']} | {r['wall']:.4f} | {r['l1']:.3e} | "
                     f"{r['sc_steps']} | {r['sc_wall']:.4f} | {r['sc_l1']:.3e} | "
                     f"{r['wall'] / r['sc_wall']:.3f} | {equal} |")
    table = "\n".join(lines)
    note = (f"CFL {cfl[0]:g} (max {cfl[1]:g}), ssp-rk104 / SSP104, best of {repeats}; "
            f"Numba compile/cache load {compile_s:.2f} s excluded; both codes in one process "
            "on a shared, loaded machine (2 cores, other jobs running): the ratios are the "
            "measurement, the absolute times are not.")
    print(table)
    print(note)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(table + "\n\n" + note + "\n")


if __name__ == "__main__":
    main()
