"""Sweep speed-up: the 7-point aspect-ratio sweep on 1 worker and on 2, in one process.

Configuration (issue #6): ``sedimenting-collapse --vary a=3,4,5,7,10,14,20`` at the
scene's default dx = 1 mm. The compiled kernels are loaded once (a tiny run) before
either timing, so both measure the sweep itself; the 2-worker pool forks from this
warm process, its workers are reused across members, and members are started longest
first. Prints the two wall times, their ratio, the machine load (``/proc/loadavg``)
before and after, and checks that both sweeps hold the same numbers.

    python benchmarks/sweep_speedup.py [--repeat 1] [--markdown benchmarks/results/sweep_speedup.md]
    python benchmarks/sweep_speedup.py --user [--repeat 7]

With ``--user``, the issue-#11 measure instead: the 200-member μ–L_s sweep at Δx = 2 mm run
as a user runs it, ``clawlike sweep sedimenting-collapse --vary mu=0.3:0.5:20 --vary
Ls=0.1:0.3:10 --set dx=0.002 --workers 2 -o FILE``, against (sum of the members' own run
times)/2 plus one start-up of the command (the same command with a single member, less
that member's run time), the fastest of ``--repeat`` runs of each command. Target: ≤ 1.3x
that, plus the start-up. Beside it: the same ratio of the medians of the runs (the
start-up's spread counts as overhead in the fastest-of-N one), and the floor of any
2-process pool of these members, a fork pool whose two workers each build and run half of
them with ``clawlike.simulation(...).run()`` in one task. The commands run without
``PYTHONDONTWRITEBYTECODE`` (this project's sessions set it): the first writes the
modules' bytecode, as a user's Python does.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import clawlike
from clawlike.studies.sweep import equal_members, sweep

PROBLEM = "sedimenting-collapse"
VARY = {"a": [3, 4, 5, 7, 10, 14, 20]}
#: The issue-#11 sweep of ``--user``.
MAP_VARY = {"mu": "0.3:0.5:20", "Ls": "0.1:0.3:10"}
MAP_FIXED = {"dx": 0.002}


def load() -> str:
    try:
        return Path("/proc/loadavg").read_text().strip()
    except OSError:
        return "n/a"


def timed(workers: int):
    start = time.perf_counter()
    ds = sweep(PROBLEM, VARY, workers=workers)
    return time.perf_counter() - start, ds


def cli_sweep(vary: list[str], workdir: Path, name: str) -> tuple[float, float]:
    """Wall time of ``clawlike sweep`` as a fresh process, and its members' summed run time."""
    import xarray as xr

    out = workdir / name
    cmd = [str(Path(sys.executable).parent / "clawlike"), "sweep", PROBLEM, *vary,
           *[arg for key, value in MAP_FIXED.items() for arg in ("--set", f"{key}={value}")],
           "--workers", "2", "-o", str(out), "--quiet", "--overwrite"]
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # bytecode written, as a user's Python does
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, env=env)
    wall = time.perf_counter() - start
    with xr.open_dataset(out) as ds:
        return wall, float(ds["wall_time_s"].sum())


def _bare_members(flats: range) -> list[float]:
    """Run time of each member, built and run by the public API and nothing else."""
    from clawlike.api import simulation
    from clawlike.studies.sweep.plan import make_plan

    plan = make_plan(PROBLEM, MAP_VARY, MAP_FIXED, ())
    return [float(simulation(PROBLEM, **plan.member_values(flat)).run().summary["wall_time_s"])
            for flat in flats]


def pool_floor(repeat: int) -> tuple[float, float]:
    """The least any 2-process pool of these members costs: wall time and summed runs.

    This process (kernels loaded) forks two workers, each given one task of half the
    members, which it builds (``clawlike.simulation``) and runs: no member files, no
    records, no chunks, no parent work but waiting. What remains above the members'
    runs is what building a member in Python, forking and returning cost. The fastest
    of ``repeat``.
    """
    import multiprocessing

    from clawlike.studies.sweep.plan import make_plan

    size = make_plan(PROBLEM, MAP_VARY, MAP_FIXED, ()).size
    _bare_members(range(1))
    timings = []
    for _ in range(repeat):
        start = time.perf_counter()
        with multiprocessing.get_context("fork").Pool(2) as pool:
            runs = pool.map(_bare_members, [range(0, size, 2), range(1, size, 2)])
        timings.append((time.perf_counter() - start, sum(map(sum, runs))))
    return min(timings)


def user_sweep(markdown: str | None, repeat: int) -> None:
    """The 200-member μ-L_s sweep from the command line against its ideal on 2 workers.

    Each command runs ``repeat`` times, the two alternating; the fastest of each is
    taken (the start-up is a difference of two wall times, so one slow start-up moves
    the ratio by 0.2).
    """
    clawlike.run(PROBLEM, dx=0.05)  # the kernels' cache is warm, as after any first use
    load_before = load()
    ones, maps = [], []
    with tempfile.TemporaryDirectory() as tmp:
        cli_sweep(["--vary", "mu=0.4"], Path(tmp), "one.nc")  # untimed: writes the bytecode
        for _ in range(repeat):
            ones.append(cli_sweep(["--vary", "mu=0.4"], Path(tmp), "one.nc"))
            maps.append(cli_sweep([arg for name, values in MAP_VARY.items()
                                   for arg in ("--vary", f"{name}={values}")],
                                  Path(tmp), "map.nc"))
    floor_wall, floor_members = pool_floor(repeat)
    startup = min(wall - member for wall, member in ones)
    wall, members = min(maps)
    ideal = members / 2 + startup
    ratio = (wall - startup) / (members / 2)
    every = ", ".join(f"{(w - startup) / (m / 2):.2f}" for w, m in maps)
    median_startup = statistics.median(wall - member for wall, member in ones)
    median_ratio = ((statistics.median(w for w, _ in maps) - median_startup)
                    / (statistics.median(m for _, m in maps) / 2))
    lines = [
        "# 200-member μ-L_s sweep from the command line (`benchmarks/sweep_speedup.py --user`)",
        "",
        f"The start-up and the sweep are each the fastest of {repeat} runs of their own command.",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| wall time of the sweep command [s] | {wall:.3f} |",
        f"| sum of the members' run times [s] | {members:.3f} |",
        f"| start-up of the command (1-member sweep less its member) [s] | {startup:.3f} |",
        f"| ideal: members / 2 + start-up [s] | {ideal:.3f} |",
        f"| (wall − start-up) / (members / 2) | {ratio:.2f} (target ≤ 1.3) |",
        f"| (median wall − median start-up) / (median members / 2), {repeat} runs each | "
        f"{median_ratio:.2f} |",
        f"| floor: a bare 2-process pool, pool wall / (members / 2) | "
        f"{floor_wall / (floor_members / 2):.2f} "
        f"({floor_wall:.3f} s / {floor_members / 2:.3f} s) |",
        "",
        f"The ratio of every sweep run against the fastest start-up: {every}.",
        "The start-up varies from run to run as much as the pool's overhead is: the fastest",
        "sweep holds one start-up, not the fastest of several, so the fastest-of-N ratio",
        "counts part of the start-up's spread as overhead; the ratio of the medians does",
        "not. The floor is a pool forked from a process with the",
        "kernels loaded, whose two workers each build and run half the members with",
        "`clawlike.simulation(...).run()` in one task (no member files, no records).",
        f"Load average before: {load_before}; after: {load()}.",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if markdown:
        Path(markdown).write_text(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=None,
                        help="best of this many timings (default 1; 7 with --user)")
    parser.add_argument("--markdown", help="write the result table here")
    parser.add_argument("--user", action="store_true",
                        help="the 200-member command-line sweep of issue #11 instead")
    args = parser.parse_args()
    if args.user:
        user_sweep(args.markdown, max(args.repeat or 7, 1))
        return
    args.repeat = max(args.repeat or 1, 1)

    clawlike.run(PROBLEM, dx=0.05)  # load the compiled kernels before any timing
    load_before = load()
    serial = [timed(1) for _ in range(args.repeat)]
    pooled = [timed(2) for _ in range(args.repeat)]
    load_after = load()
    t1 = min(t for t, _ in serial)
    t2 = min(t for t, _ in pooled)
    same = equal_members(serial[0][1], pooled[0][1])
    member_time = float(serial[0][1]["wall_time_s"].sum())
    lines = [
        "# Sweep speed-up (`benchmarks/sweep_speedup.py`)",
        "",
        f"`clawlike sweep {PROBLEM} --vary a=3,4,5,7,10,14,20` at the default dx = 1 mm, "
        f"{os.cpu_count()} CPUs, best of {args.repeat}.",
        "",
        "| workers | wall time [s] | speed-up |",
        "|---|---|---|",
        f"| 1 | {t1:.3f} | 1.00 |",
        f"| 2 | {t2:.3f} | {t1 / t2:.2f} |",
        "",
        f"Sum of the members' own run times (1 worker): {member_time:.3f} s.",
        f"Same numbers on 1 and 2 workers (wall_time_s aside): {same}.",
        f"Load average (1, 5, 15 min) before: {load_before}; after: {load_after}. The machine",
        "is shared: other jobs on its cores lower the 2-worker speed-up.",
    ]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text)


if __name__ == "__main__":
    main()
