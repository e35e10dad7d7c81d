"""Work-precision across schemes: wall time against error, classic wave propagation vs WENO5.

For each problem (smooth: ``acoustics-packet``, ``shallow-simple-wave``; shocked:
``dam-break`` and, when registered, ``sod`` and ``shu-osher``) and each scheme, a ladder
of grids: best-of-n wall time (set-up and Numba compilation excluded) and the relative L1
error of the first component against the exact cell averages (or, for a problem without
an exact solution, against a fine WENO5 run averaged onto the grid). Writes a figure and
a Markdown table into benchmarks/results/, and says which scheme reaches a given error
fastest and where the lines cross.

    python benchmarks/schemes_work_precision.py [--quick] [--problems a,b]
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np

import clawlike
from clawlike.registry import problems
from clawlike.studies.timing import time_run, warm_up

# kernels from Numba, as the README's figures were measured: a library built by
# `clawlike ahead` adds its per-call type check (benchmarks/startup.py times it)
os.environ.setdefault("CLAWLIKE_AHEAD", "0")

RESULTS = Path(__file__).parent / "results"
#: Scheme label -> run settings (each integrator at its default Courant number).
SCHEMES = {
    "classic (order 2)": {"scheme": "classic"},
    "weno5 ssp-rk104": {"scheme": "weno5", "time_integrator": "ssp-rk104"},
    "weno5 ssp-rk3": {"scheme": "weno5", "time_integrator": "ssp-rk3"},
}
#: Grid ladders, per scheme family: classic needs finer grids to reach WENO5's errors.
SMOOTH = {"classic": (50, 100, 200, 400, 800, 1600, 3200, 6400),
          "weno5": (25, 50, 100, 200, 400, 800)}
SHOCKED = {"classic": (100, 200, 400, 800, 1600, 3200, 6400),
           "weno5": (100, 200, 400, 800, 1600, 3200)}
#: Problem -> (fixed values, grid ladder); only those registered are run.
PROBLEMS = {
    "acoustics-packet": ({"t_final": 1.0}, SMOOTH),
    "shallow-simple-wave": ({"t_final": 0.3}, SMOOTH),
    "dam-break": ({"t_final": 2.0}, SHOCKED),
    "sod": ({}, SHOCKED),
    "shu-osher": ({}, SHOCKED),
}
#: Cells of the fine WENO5 reference for problems without an exact solution.
REFERENCE_CELLS = 12800


def relative_error(result, reference: np.ndarray | None) -> float:
    """Relative L1 error of component 0: exact averages, else the reference averaged down."""
    exact = result.problem.cell_average_exact(result.grid, result.t)
    if exact is not None:
        target = exact[0]
    else:
        target = reference[0].reshape(result.grid.num_cells, -1).mean(axis=1)
    return float(np.abs(result.q[0] - target).sum() / np.abs(target).sum())


def measure(problem: str, values: dict, ladder, repeats: int) -> list[dict]:
    rows = []
    reference = None
    if _exact_missing(problem, values):
        reference = clawlike.run(problem, **values, nx=REFERENCE_CELLS, frames=1,
                                 scheme="weno5").q
    for label, scheme in SCHEMES.items():
        settings = {**values, **scheme, "frames": 1}
        warm_up(problem, **settings)
        for nx in ladder[scheme["scheme"]]:
            timing = time_run(problem, repeats, nx=nx, **settings)
            rows.append({"problem": problem, "scheme": label, "nx": nx, "steps": timing.steps,
                         "wall": timing.wall_time_s,
                         "error": relative_error(timing.result, reference)})
    return rows


def _exact_missing(problem: str, values: dict) -> bool:
    probe, settings = clawlike.configure(problem, values)
    return probe.cell_average_exact(probe.grid(16), settings.t_final) is None


def time_at(rows: list[dict], error: float) -> float | None:
    """Wall time at ``error`` on the log-log line of one scheme (None outside its range)."""
    errors = np.array([r["error"] for r in rows])
    if not errors.min() <= error <= errors.max():
        return None
    order = np.argsort(errors)
    walls = np.log([rows[k]["wall"] for k in order])
    return float(np.exp(np.interp(math.log(error), np.log(errors[order]), walls)))


def verdict(rows: list[dict]) -> list[str]:
    """Fastest scheme at a few errors, and where classic and the best WENO5 cross."""
    by_scheme = {s: [r for r in rows if r["scheme"] == s] for s in SCHEMES}
    errors = np.array([r["error"] for r in rows])
    targets = np.logspace(math.log10(errors.max()), math.log10(errors.min()), 7)[1:-1]
    lines = []
    for target in targets:
        times = {s: time_at(rs, target) for s, rs in by_scheme.items()}
        known = {s: t for s, t in times.items() if t is not None}
        if len(known) < 2:
            continue
        best = min(known, key=known.get)
        others = ", ".join(f"{s} {t:.3g} s" for s, t in known.items() if s != best)
        lines.append(f"error {target:.1e}: fastest {best} ({known[best]:.3g} s; {others})")
    lines.append(crossover(by_scheme))
    return lines


def crossover(by_scheme: dict[str, list[dict]]) -> str:
    classic = by_scheme["classic (order 2)"]
    grid = np.logspace(-9, 0, 400)
    sign = []
    for error in grid:
        ours = time_at(classic, error)
        weno = [t for s, rs in by_scheme.items() if s != "classic (order 2)"
                for t in [time_at(rs, error)] if t is not None]
        if ours is not None and weno:
            sign.append((error, ours < min(weno)))
    if not sign:
        return "crossover: the error ranges of classic and weno5 do not overlap"
    flips = [a[0] for a, b in zip(sign, sign[1:], strict=False) if a[1] != b[1]]
    if not flips:
        winner = "classic" if sign[0][1] else "weno5"
        return (f"no crossover in the common range {sign[0][0]:.1e} .. {sign[-1][0]:.1e}: "
                f"{winner} is faster throughout")
    return "crossover (classic faster above, weno5 below) near error " + ", ".join(
        f"{e:.1e}" for e in flips)


def figure(rows: list[dict], names: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 4.0), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        for scheme in SCHEMES:
            rs = [r for r in rows if r["problem"] == name and r["scheme"] == scheme]
            ax.loglog([r["wall"] for r in rs], [r["error"] for r in rs], "o-", label=scheme)
        ax.set_title(name)
        ax.set_xlabel("wall time [s]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("relative L1 error (first component)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(rows: list[dict]) -> str:
    lines = ["| problem | scheme | cells | steps | wall [s] | rel. L1 error |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['problem']} | {r['scheme']} | {r['nx']} | {r['steps']} | {r['wall']:.4f} "
              f"| {r['error']:.3e} |" for r in rows]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repetition, shorter ladders")
    parser.add_argument("--problems", help="comma list (default: all registered of PROBLEMS)")
    args = parser.parse_args()
    names = args.problems.split(",") if args.problems else [p for p in PROBLEMS
                                                             if p in problems]
    repeats = 1 if args.quick else 3
    rows, summary = [], []
    for name in names:
        values, ladder = PROBLEMS[name]
        if args.quick:
            ladder = {family: grids[:4] for family, grids in ladder.items()}
        measured = measure(name, values, ladder, repeats)
        rows += measured
        summary += [f"**{name}**", "", *(f"- {line}" for line in verdict(measured)), ""]
    RESULTS.mkdir(exist_ok=True)
    figure(rows, names, RESULTS / "schemes_work_precision.png")
    note = (f"Best of {repeats} wall times, measured in one process on a shared, loaded machine "
            "(2 cores): compare the schemes with each other, not the absolute times. Each "
            "integrator at its default Courant number (classic 0.9, ssp-rk3 0.9, "
            "ssp-rk104 2.45).")
    text = "\n".join([table(rows), "", note, "", *summary])
    (RESULTS / "schemes_work_precision.md").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
