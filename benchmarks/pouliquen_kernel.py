"""The Pouliquen TR-BDF2 kernel alone, over the README's collapse (issue #11, item 4).

``larrieu-collapse --set friction=pouliquen --set integrator=trbdf2 --set t_final=1``
is advanced in one process; every 0.05 s of simulated time its state is taken and
the kernel (``sources/pouliquen_trbdf2.py``) is timed alone on it, ``--reps`` times
in a compiled loop that first restores the state (that copy is timed apart and
subtracted). Each state's time stands for the steps since the previous sample, so
the sum estimates the kernel's share of the run, and the ns per wet cell and step
its cost per cell.

    python benchmarks/pouliquen_kernel.py [--reps 50]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

import clawlike
from clawlike.sources.pouliquen_trbdf2 import pouliquen_trbdf2


@numba.njit
def _kernel_reps(reps, q, q0, lo, hi, constants, beta_over_ld, dry, dt):
    for _ in range(reps):
        q[:, lo:hi] = q0[:, lo:hi]
        pouliquen_trbdf2(q, lo, hi, constants, beta_over_ld, dry, dt)


@numba.njit
def _copy_reps(reps, q, q0, lo, hi):
    for _ in range(reps):
        q[:, lo:hi] = q0[:, lo:hi]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=50, help="kernel calls per sampled state")
    args = parser.parse_args()
    sim = clawlike.simulation("larrieu-collapse", friction="pouliquen", integrator="trbdf2",
                              t_final=1.0)
    src = next(s for s in sim.sources if type(s).__name__ == "PouliquenFriction")
    constants, beta_over_ld = src._kernel_constants
    dry = src.dry_tolerance
    total, steps_before, wet_cell_steps = 0.0, 0, 0
    for t in np.arange(0.025, 1.0, 0.05):
        sim.advance(min(t + 0.025, 1.0))
        q0, (lo, hi), dt = sim.q.copy(order="F"), sim.window, sim.dt_next
        steps, steps_before = sim.steps - steps_before, sim.steps
        q = q0.copy(order="F")
        _kernel_reps(1, q, q0, lo, hi, constants, beta_over_ld, dry, dt)  # compile or load
        _copy_reps(1, q, q0, lo, hi)
        start = time.thread_time()
        _kernel_reps(args.reps, q, q0, lo, hi, constants, beta_over_ld, dry, dt)
        with_kernel = time.thread_time() - start
        start = time.thread_time()
        _copy_reps(args.reps, q, q0, lo, hi)
        copies = time.thread_time() - start
        total += steps * (with_kernel - copies) / args.reps
        wet_cell_steps += steps * int((q0[0, lo:hi] > dry).sum())
    print(f"kernel time over the run, estimated: {total:.4f} s ({sim.steps} steps); "
          f"{1e9 * total / wet_cell_steps:.1f} ns per wet cell and step")


if __name__ == "__main__":
    main()
