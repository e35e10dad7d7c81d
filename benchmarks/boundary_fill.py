"""Cost of the ghost fill: built-in open boundaries against user boundaries (issue #10).

A 100-cell flat channel at rest with a free outflow at both ends, filled by
(a) the built-in :class:`FreeOutflow` (compiled fill), (b) a :class:`UserBoundary`
doing the same with a ``compiled`` Numba function (joins the compiled fill), and
(c) the same :class:`UserBoundary` with only its Python function. The states are
identical; the table gives ns per cell-step and the ratio to (a), best of 5, all
measured in one process (small grids, where the per-step cost shows).

    python benchmarks/boundary_fill.py [--markdown results/boundary_fill.md]
"""

from __future__ import annotations

import argparse
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from clawlike import Problem, simulation
from clawlike.boundaries import UserBoundary, boundary_indices
from clawlike.open_boundaries import FreeOutflow

# kernels from Numba, as the README's figures were measured: a library built by
# `clawlike ahead` adds its per-call type check (benchmarks/startup.py times it)
os.environ.setdefault("CLAWLIKE_AHEAD", "0")


@numba.njit
def copy_edge(qbc, auxbc, lower, num_ghost, t, params):
    m = qbc.shape[1]
    edge = num_ghost if lower else m - num_ghost - 1
    for k in range(num_ghost):
        ghost = num_ghost - 1 - k if lower else m - num_ghost + k
        for c in range(qbc.shape[0]):
            qbc[c, ghost] = qbc[c, edge]


def copy_edge_py(qbc, auxbc, side, num_ghost, t):
    ix = boundary_indices(side, num_ghost, qbc.shape[1])
    qbc[:, ix.ghost] = qbc[:, ix.edge : ix.edge + 1]


VARIANTS = {
    "built-in FreeOutflow (compiled)": lambda: FreeOutflow(),
    "UserBoundary, compiled": lambda: UserBoundary(copy_edge_py, compiled=copy_edge,
                                                   open_flow=True),
    "UserBoundary, Python only": lambda: UserBoundary(copy_edge_py, open_flow=True),
}


@dataclass(frozen=True)
class Basin(Problem):
    """Water at rest with a small hump, open at both ends."""

    defaults = {"solver": "hydrostatic-hll", "nx": 100, "t_final": 20.0, "frames": 1}
    components = ("h", "hu")
    variant: str = "built-in FreeOutflow (compiled)"

    def domain(self):
        return 0.0, 10.0

    def solver_parameters(self):
        return {"g": 9.81}

    def initial_state(self, grid):
        h = 1.0 + 0.01 * np.exp(-(grid.centers - 5.0) ** 2)
        return np.array([h, np.zeros_like(h)]), np.zeros((1, grid.num_cells))

    def boundaries(self):
        make = VARIANTS[self.variant]
        return make(), make()


def measure(variant: str, repeats: int = 5) -> tuple[float, np.ndarray]:
    best, q = np.inf, None
    for _ in range(repeats + 1):  # the first run compiles
        sim = simulation(Basin(variant=variant))
        start = time.perf_counter()
        result = sim.run()
        best = min(best, (time.perf_counter() - start) / (result.summary["steps"] * 100))
        q = result.q
    return 1e9 * best, q


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--markdown", type=Path)
    args = parser.parse_args()
    rows, reference = [], None
    for variant in VARIANTS:
        ns, q = measure(variant)
        reference = (ns, q) if reference is None else reference
        assert np.array_equal(q, reference[1]), "the variants must give the same state"
        rows.append(f"| {variant} | {ns:.0f} | {ns / reference[0]:.2f} |")
    table = "\n".join(["| ghost fill | ns per cell-step | ratio to built-in |",
                       "|---|---:|---:|", *rows])
    print(table)
    if args.markdown:
        args.markdown.write_text("# Ghost-fill cost (benchmarks/boundary_fill.py)\n\n"
                                 "100 cells, 2 cores shared with other jobs (loaded machine): "
                                 "ratios from one run.\n\n" + table + "\n")


if __name__ == "__main__":
    main()
