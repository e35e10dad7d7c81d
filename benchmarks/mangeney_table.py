"""Mangeney granular dam break against its exact solution: L1 and front-position errors.

Configuration: the ``mangeney`` defaults (h0 = 20 m, θ = 30°, δ = 10°, x in [-60, 100] m,
t = 3 s, solver hydrostatic-hll, CFL 0.9) at Δx = 5, 1, 0.5 and 0.1 m, first order and
second order (limiter ``mc``, the RunSettings default). Per run: relative L1 error of h
(``l1_error_rel``), numerical front (``front_position_m``: right edge of the furthest
cell with h > 1e-4 m) minus the exact front x_f = 2 c0 t + m t²/2
(``exact_front_position_m``), in metres and relative to x_f, the observed orders of both
errors between successive grids, and min h of the final state (a positivity check: at order
2 the correction fluxes are withdrawn around cells they would empty, so it should be ≥ 0).

The exact profile reaches h = h_front at x_f − t·sqrt(9 g cosθ h_front), 0.26 m behind x_f;
that offset is printed once and is far below the numerical front errors.

    python benchmarks/mangeney_table.py [--dx 5,1,0.5,0.1] [--markdown results/mangeney.md]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from clawlike.benchmarking import time_run, warm_up

PROBLEM = "mangeney"
CONFIG = {"solver": "hydrostatic-hll", "limiter": "mc", "frames": 1}
DX = (5.0, 1.0, 0.5, 0.1)
ANALYSIS = """## Why the front error is large and converges slowly

Both errors decrease with Δx, except the first-order front error from Δx = 5 m to 1 m
(−13.5 m → −14.5 m; −15.5 m at Δx = 2 m). At Δx = 5 m the second-order front (70 m,
error −23.5 m) is one 5 m cell behind the first-order one; from Δx = 1 m on, second order has
the smaller front error (−12.5, −9.0, −3.8 m against −14.5, −11.5, −6.8 m). Investigation
(not a set-up problem: the domain holds the whole rarefaction, [−23.8, 93.5] m at t = 3 s,
and the same lag appears without friction):

- The numerical front lags the exact front at every resolution, and by a similar amount for
  every solver (at Δx = 0.25 m: −8.3 to −9.3 m at first order, −4.3 to −6.3 m at second
  order for roe, hlle, fwave, hydrostatic-hll), and in a frictionless Ritter dam break with
  the same h0 and g cosθ (first order: −15.2, −12.2, −9.5, −6.8, −5.3 m at Δx = 1, 0.5, 0.25,
  0.1, 0.05 m). It is the usual smearing of a dry front whose exact depth vanishes like
  (x_f − x)²: the mass-weighted velocity of the thin front cells lags the tip speed
  u + 2c = 2c0 + m t. Their u + 2c is also what sets Δt.
- At CFL 0.9 on the coarse grids the wet region advances exactly one cell per step (Δx = 5 m:
  16 steps, front at 80 m = 16 cells; Δx = 2 and 1 m: also at 80 m for h > 1e-6 m). The front
  there is fixed by the step count, not by Δx, so between Δx = 5 and 1 m the error does not
  change (threshold 1e-6 m) or changes by less than one coarse cell (threshold 1e-4 m).
  Lowering the CFL removes that limit (table above).
- The front is a cell edge, so it is known only to ±Δx (±5 m at Δx = 5 m).
- Asymptotically the front error falls like Δx^0.35 at first order and like Δx^0.4 at second
  order (extra runs: first order −6.84, −5.34, −4.22 m and second order −3.84, −2.79, −2.17 m
  at Δx = 0.1, 0.05, 0.025 m; p = 0.36, 0.34 and 0.46, 0.36). The threshold h_front = 1e-4 m
  accounts for only 0.26 m of it. The L1 error keeps p ≈ 0.77 and 0.99 (rel. 8.1e-4 and
  2.3e-4 at Δx = 0.025 m).
- Positivity: the final min h is 0 at every Δx at both orders (table). Second order with the
  mc limiter no longer produces negative depths next to the dry front, because the
  wave-propagation update withdraws the second-order correction fluxes around any cell they
  would empty; the same holds for roe, hlle and fwave at order 2 (min h = 0 at nx = 160, 640,
  2560 and at Δx = 0.25 m). `roe` at second order now runs to the end (see
  work_precision.md).

Costs: every run takes well under a second (Δx = 0.1 m, 1600 cells, about 1000 steps: about
0.05 s at either order), because the active window skips the dry cells."""
ORDERS = (1, 2)


def order_between(coarse: dict, fine: dict, key: str) -> float | None:
    """Observed order log(|E_c| / |E_f|) / log(Δx_c / Δx_f), or None if undefined."""
    ec, ef = abs(coarse[key]), abs(fine[key])
    if ec == 0 or ef == 0:
        return None
    return math.log(ec / ef) / math.log(coarse["dx_m"] / fine["dx_m"])


def run_ladder(dxs: tuple[float, ...], orders: tuple[int, ...], repeats: int) -> list[dict]:
    rows = []
    for order in orders:
        previous = None
        for dx in dxs:
            timing = time_run(PROBLEM, repeats, dx=dx, order=order, **CONFIG)
            s = timing.result.summary
            exact_front = s["exact_front_position_m"]
            row = {"order": order, "dx_m": dx, "cells": timing.cells, "steps": timing.steps,
                   "rejected_steps": s["rejected_steps"], "wall_time_s": timing.wall_time_s,
                   "l1_error_rel": s["l1_error_rel"], "front_position_m": s["front_position_m"],
                   "exact_front_position_m": exact_front,
                   "front_error_m": s["front_position_m"] - exact_front,
                   "front_error_rel": (s["front_position_m"] - exact_front) / exact_front,
                   "min_h_m": float(timing.result.q[0].min())}
            row["l1_order"] = order_between(previous, row, "l1_error_rel") if previous else None
            row["front_order"] = order_between(previous, row, "front_error_m") if previous else None
            rows.append(row)
            previous = row
    return rows


def markdown(rows: list[dict]) -> str:
    header = ("| order | Δx [m] | cells | steps | wall [s] | rel. L1(h) | p(L1) | front [m] "
              "| exact x_f [m] | front error [m] | rel. | p(front) | min h [m] |")
    lines = [header, "|" + "---|" * (header.count("|") - 1)]

    def p(value):
        return "" if value is None else f"{value:.2f}"

    for r in rows:
        lines.append(
            f"| {r['order']} | {r['dx_m']:g} | {r['cells']} | {r['steps']} | "
            f"{r['wall_time_s']:.3f} | {r['l1_error_rel']:.3e} | {p(r['l1_order'])} | "
            f"{r['front_position_m']:.2f} | {r['exact_front_position_m']:.2f} | "
            f"{r['front_error_m']:+.2f} | {r['front_error_rel']:+.3f} | {p(r['front_order'])} | "
            f"{r['min_h_m']:.1e} |")
    return "\n".join(lines)


def cfl_table(dxs: tuple[float, ...], cfls: tuple[float, ...] = (0.9, 0.5, 0.25)) -> str:
    """Front error [m] at order 1 against Δx and the Courant number (diagnostic).

    At CFL 0.9 on coarse grids the wet front advances exactly one cell per step
    (the domain of dependence of the scheme), so there it is set by the step count,
    not by Δx; smaller Courant numbers show the numerical diffusion instead.
    """
    import clawlike

    header = "| CFL | " + " | ".join(f"Δx = {dx:g} m" for dx in dxs) + " |"
    lines = [header, "|" + "---|" * (len(dxs) + 1)]
    for cfl in cfls:
        cells = []
        for dx in dxs:
            s = clawlike.run(PROBLEM, dx=dx, order=1, cfl=cfl, **CONFIG).summary
            cells.append(f"{s['front_position_m'] - s['exact_front_position_m']:+.2f}")
        lines.append(f"| {cfl:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def threshold_offset() -> float:
    """Distance [m] from x_f back to where the exact h equals h_front (defaults)."""
    from clawlike.registry import problems

    prob = problems.get(PROBLEM)()
    g_normal = prob.g * math.cos(math.radians(prob.theta))
    return prob.defaults["t_final"] * math.sqrt(9.0 * g_normal * prob.front_threshold)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", default=",".join(f"{d:g}" for d in DX),
                        help="comma list of cell widths [m], coarse to fine")
    parser.add_argument("--repeats", type=int, default=1, help="best-of-n timing")
    parser.add_argument("--markdown", type=Path, help="also write the table as Markdown")
    parser.add_argument("--json", type=Path, help="also write the rows as JSON")
    args = parser.parse_args()
    dxs = tuple(float(v) for v in args.dx.split(",") if v)
    compile_s = warm_up(PROBLEM, **CONFIG, order=1) + warm_up(PROBLEM, **CONFIG, order=2)
    rows = run_ladder(dxs, ORDERS, args.repeats)
    table = markdown(rows)
    note = (f"Defaults of `{PROBLEM}` (t = 3 s), solver {CONFIG['solver']}, order-2 limiter "
            f"{CONFIG['limiter']}; p = observed order between successive Δx. The exact h "
            f"falls to h_front = 1e-4 m {threshold_offset():.2f} m behind x_f. Numba "
            f"compile/cache-load time (excluded): {compile_s:.2f} s. Wall times are best of "
            f"{args.repeats} on a shared machine.")
    cfl = cfl_table((5.0, 2.0, 1.0, 0.5, 0.1))
    cfl_note = ("Front error [m], order 1, against the Courant number: at CFL 0.9 the coarse "
                "grids are limited by the one-cell-per-step domain of dependence, at lower CFL "
                "the coarse fronts run ahead by numerical diffusion; by Δx = 0.1 m all agree.")
    print(table)
    print()
    print(note)
    print()
    print(cfl)
    print()
    print(cfl_note)
    if args.markdown:
        args.markdown.parent.mkdir(parents=True, exist_ok=True)
        args.markdown.write_text(f"# Mangeney dam break: convergence\n\n{table}\n\n{note}\n\n"
                                 f"## Front error and the Courant number\n\n{cfl}\n\n"
                                 f"{cfl_note}\n\n{ANALYSIS}\n")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
