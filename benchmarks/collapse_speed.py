"""Speed of the sedimenting column collapse: compiled vs NumPy, short vs long channel, and the
cost of the source terms and of the dry part of a channel (issues #4 and #5).

All cases run in one process after a warm-up (Numba compiles or loads its cache first), each the
best of ``--repeats`` runs, so the ratios are comparable on a noisy machine:

- ``collapse``: the default scene (Δx = 1 mm, 2 m channel) on the compiled path and with
  ``kernel=numpy`` (target: compiled ≤ 1/5 of NumPy);
- ``collapse 20 m``: the same scene in a 20 m channel (target: ≤ 1.3x the 2 m one);
- ``dam-break``: a plain wet dam break (h 2 | 1 m) on the same 2000-cell grid, the same solver
  and order and no source terms: the collapse's extra cost per step is that of its terms;
- ``basin 10 %`` / ``basin 100 %``: water sloshing in a basin covering 10 % or all of the same
  channel (a dry, higher bed elsewhere): the cost of a step should follow the wet cells.

- ``collapse 2 m``, ``compiled, Python loop``: the same compiled kernels called one by one
  from the Python time loop (``sim.compiled_step = False``), against the compiled step
  driver (issue #11 item 3: one compiled call per output time). The driver's row also
  gives the time per step spent *outside* the compiled driver calls (wall time minus the
  time inside them, over the steps; target ≤ 3 µs) and the calls made.

"Active" cells are those of the solver's window (material plus a margin), averaged over the
steps of a separate, untimed run of the same configuration.

What the user waits for besides the run: ``compile_time_s`` of ``clawlike run
sedimenting-collapse`` in a new process with warm caches (the cache load) with and without
the driver, and with ``--fresh-compile`` also the first run's compile in empty caches.

    python benchmarks/collapse_speed.py [--repeats 7] [--markdown results/collapse_speed.md]
        [--fresh-compile]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import clawlike
from clawlike.boundaries import Wall
from clawlike.problem import Problem, parameter

HERE = Path(__file__).resolve().parent
DAM_BREAK = {
    "lower": 0.0,
    "upper": 2.0,
    "x_dam": 1.0,
    "h_left": 2.0,
    "h_right": 1.0,
    "g": 9.81,
    "nx": 2000,
    "solver": "hydrostatic-hll",
    "order": 1,
    "t_final": 0.08,
    "frames": 1,
}


@dataclass(frozen=True)
class Basin(Problem):
    """A hump of water sloshing in a basin [0, fraction·L] of a 2 m channel; dry, 1 m higher
    bed beyond it (the hydrostatic reconstruction makes its edge a wall). Walls at both ends."""

    title = "Water sloshing in a basin (benchmark)"
    defaults = {"solver": "hydrostatic-hll", "order": 1, "nx": 2000, "t_final": 0.08, "frames": 1}

    fraction: float = parameter(
        0.1,
        units="1",
        help="wet fraction of the channel",
        minimum=0.0,
        exclusive_minimum=True,
        maximum=1.0,
    )
    length: float = parameter(
        2.0, units="m", help="channel length", minimum=0.0, exclusive_minimum=True
    )

    def domain(self):
        return 0.0, self.length

    def solver_parameters(self):
        return {"g": 9.81, "dry_tolerance": 1e-6}

    def initial_state(self, grid):
        x = grid.centers
        width = self.fraction * self.length
        wet = x < width
        hump = 0.1 * np.exp(-(((x - 0.5 * width) / (0.1 * width)) ** 2))
        h = np.where(wet, 0.5 + hump, 0.0)
        bed = np.where(wet, 0.0, 1.0)
        return np.array([h, np.zeros_like(h)]), bed[None, :]

    def boundaries(self):
        return Wall(reflect=(1,)), Wall(reflect=(1,))


def mean_active_cells(problem, values) -> float:
    """Average width of the solver's active window over the steps of one (untimed) run.

    Counted on the Python time loop, which moves the window step by step; the compiled
    driver moves it the same way (bitwise the same run, tests/test_compiled_step.py).
    """
    sim = clawlike.simulation(problem, **values)
    sim.compiled_step = False
    widths = []
    update = sim._update_window

    def counting_update():
        widths.append(sim.window[1] - sim.window[0])  # the window the step just used
        update()

    sim._update_window = counting_update
    sim.run()
    return float(np.mean(widths[1:])) if len(widths) > 1 else float(sim.grid.num_cells)


def timed_run(problem, values) -> tuple[float, object]:
    """Wall time of ``run()``; ``values["loop"] = "python"`` keeps the Python time loop.

    With the driver, ``result.extra["inside_s"]`` is the time spent inside its calls.
    """
    values = dict(values)
    python_loop = values.pop("loop", "driver") == "python"
    sim = clawlike.simulation(problem, **values)
    sim.compiled_step = not python_loop
    inside = [0.0, 0]
    stepper = sim._stepper() if not python_loop else None
    if stepper is not None:
        advance = stepper.advance

        def timed(*args):
            start = time.perf_counter()
            try:
                return advance(*args)
            finally:
                inside[0] += time.perf_counter() - start
                inside[1] += 1

        stepper.advance = timed
    start = time.perf_counter()
    result = sim.run()
    seconds = time.perf_counter() - start
    result.extra["inside_s"], result.extra["calls"] = inside
    result.extra["driver"] = stepper is not None
    return seconds, result


def measure(cases, repeats):
    """Best-of-``repeats`` wall time of ``run()`` for each case, and the per-step costs.

    The repeats go round all the cases in turn, so that a burst of load from other
    processes on the machine slows every case alike rather than one.
    """
    best = {label: np.inf for label, *_ in cases}
    results = {}
    for _ in range(repeats):
        for label, problem, values in cases:
            seconds, result = timed_run(problem, values)
            if seconds < best[label]:
                best[label], results[label] = seconds, result
    rows = []
    for label, problem, values in cases:
        result = results[label]
        steps, cells = result.summary["steps"], result.grid.num_cells
        active = mean_active_cells(problem, {k: v for k, v in values.items() if k != "loop"})
        wall = best[label]
        outside = (wall - result.extra["inside_s"]) / steps if result.extra["driver"] else None
        rows.append(
            {
                "case": label[0],
                "kernel": label[1],
                "outside_us": None if outside is None else 1e6 * outside,
                "calls": result.extra["calls"],
                "cells": cells,
                "steps": steps,
                "active": active,
                "wall_s": wall,
                "us_per_step": 1e6 * wall / steps,
                "ns_active": 1e9 * wall / (steps * active),
                "ns_all": 1e9 * wall / (steps * cells),
            }
        )
    return rows


def warm_up() -> float:
    start = time.perf_counter()
    for kernel in ("compiled", "numpy"):
        clawlike.run("sedimenting-collapse", dx=0.01, kernel=kernel)
        clawlike.run("sedimenting-collapse", dx=0.01, kernel=kernel, order=2)
    clawlike.run("dam-break", **{**DAM_BREAK, "nx": 20})
    clawlike.run(Basin(), nx=20)
    return time.perf_counter() - start


def table(rows, ratios, load, warm) -> str:
    lines = [
        "| case | kernel | cells | steps | mean active cells | wall [s] | µs/step | "
        "ns/(active cell·step) | ns/(cell·step) | µs/step outside the driver (calls) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        outside = ("—" if r["outside_us"] is None
                   else f"{r['outside_us']:.2f} ({r['calls']})")
        lines.append(
            f"| {r['case']} | {r['kernel']} | {r['cells']} | {r['steps']} | "
            f"{r['active']:.0f} | {r['wall_s']:.4f} | {r['us_per_step']:.1f} | "
            f"{r['ns_active']:.1f} | {r['ns_all']:.2f} | {outside} |"
        )
    lines += ["", "| ratio | value | target |", "|---|---:|---:|"]
    lines += [f"| {name} | {value:.3f} | {target} |" for name, value, target in ratios]
    lines += [
        "",
        f"Load average at the start (`/proc/loadavg`): {load}. "
        f"Warm-up (compile or cache load): {warm:.1f} s. "
        "Each wall time is the best of the repeats, all in one process.",
    ]
    return "\n".join(lines)


def cli_compile_time(driver: bool, caches: dict | None = None) -> tuple[float, float]:
    """``(compile_time_s, wall_time_s)`` of ``clawlike run sedimenting-collapse`` in a new
    process, with or without the compiled step driver (``caches``: extra environment)."""
    env = {**os.environ, "CLAWLIKE_COMPILED_STEP": "1" if driver else "0",
           "CLAWLIKE_QUIET_COMPILE": "1", **(caches or {})}
    out = subprocess.run([sys.executable, "-m", "clawlike.cli", "run", "sedimenting-collapse",
                          "--json", "--quiet"], env=env, capture_output=True, text=True,
                         check=True).stdout
    summary = json.loads(out[out.index("{"):])
    summary = summary.get("summary", summary)
    return float(summary["compile_time_s"]), float(summary["wall_time_s"])


def startup_table(fresh: bool) -> str:
    """Cache load (warm caches) and, with ``fresh``, first compile, with and without the driver."""
    lines = ["| `clawlike run sedimenting-collapse` in a new process | without the driver | "
             "with the driver |", "|---|---:|---:|"]
    for driver in (False, True):  # warm the caches of both
        cli_compile_time(driver)
    load = [cli_compile_time(driver) for driver in (False, True)]
    lines.append(f"| compile_time_s, warm caches (cache load) | {load[0][0]:.3f} | "
                 f"{load[1][0]:.3f} |")
    lines.append(f"| wall_time_s (the run) | {load[0][1]:.4f} | {load[1][1]:.4f} |")
    if fresh:
        first = []
        for driver in (False, True):
            with tempfile.TemporaryDirectory() as tmp:
                first.append(cli_compile_time(driver, {"NUMBA_CACHE_DIR": tmp,
                                                       "CLAWLIKE_CACHE_DIR": tmp}))
        lines.append(f"| compile_time_s, empty caches (first run) | {first[0][0]:.1f} | "
                     f"{first[1][0]:.1f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--markdown", default=None,
                        help="write the tables here (e.g. benchmarks/results/collapse_speed.md, "
                             "which holds the measurements of earlier sessions: it is replaced)")
    parser.add_argument("--fresh-compile", action="store_true",
                        help="also time the first run's compile in empty caches (minutes)")
    args = parser.parse_args(argv)
    load = (
        Path("/proc/loadavg").read_text().split()[:3] if os.path.exists("/proc/loadavg") else ["?"]
    )
    load = " ".join(load)
    warm = warm_up()
    cases = [
        (("collapse 2 m", "compiled"), "sedimenting-collapse", {}),
        (("collapse 2 m", "compiled, Python loop"), "sedimenting-collapse", {"loop": "python"}),
        (("collapse 2 m", "numpy"), "sedimenting-collapse", {"kernel": "numpy"}),
        (("collapse 20 m", "compiled"), "sedimenting-collapse", {"length": 20.0}),
        (("dam-break 2 m (no sources)", "compiled"), "dam-break", DAM_BREAK),
        (("basin 10 % wet", "compiled"), Basin(fraction=0.1), {}),
        (("basin 100 % wet", "compiled"), Basin(fraction=1.0), {}),
    ]
    rows = measure(cases, args.repeats)
    by = {(r["case"], r["kernel"]): r for r in rows}
    compiled, numpy_ = by["collapse 2 m", "compiled"], by["collapse 2 m", "numpy"]
    python_loop = by["collapse 2 m", "compiled, Python loop"]
    long_ = by["collapse 20 m", "compiled"]
    dam = by["dam-break 2 m (no sources)", "compiled"]
    ten, full = by["basin 10 % wet", "compiled"], by["basin 100 % wet", "compiled"]
    ratios = [
        ("collapse: ns per active cell-step (driver)", compiled["ns_active"], "≤ 25"),
        ("collapse: µs per step outside the driver's calls", compiled["outside_us"], "≤ 3"),
        ("collapse: driver / Python loop wall time",
         compiled["wall_s"] / python_loop["wall_s"], "(info)"),
        ("collapse: compiled / numpy wall time", compiled["wall_s"] / numpy_["wall_s"], "≤ 0.2"),
        ("collapse: 20 m / 2 m wall time", long_["wall_s"] / compiled["wall_s"], "≤ 1.3"),
        (
            "time per step: collapse (all its terms) / dam break",
            compiled["us_per_step"] / dam["us_per_step"],
            "(info)",
        ),
        (
            "time per active cell-step: collapse / dam break",
            compiled["ns_active"] / dam["ns_active"],
            "(info)",
        ),
        (
            "time per step: basin 10 % / 100 % wet",
            ten["us_per_step"] / full["us_per_step"],
            "≈ 0.1 + overhead",
        ),
    ]
    text = table(rows, ratios, load, warm) + "\n\n" + startup_table(args.fresh_compile)
    print(text)
    if args.markdown:
        out = Path(args.markdown)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("# Collapse speed (benchmarks/collapse_speed.py)\n\n" + text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
