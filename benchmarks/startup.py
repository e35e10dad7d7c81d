"""What a user waits for before and around a run: start-up of the commands (issue #11).

Every command runs as a fresh process (what a user types), the cases interleaved
round by round so that a change in the machine's load hits all of them alike;
each figure is the median of ``--repeats`` rounds, and each ratio is taken
against a baseline measured in the same rounds:

- ``python -c pass`` (a bare interpreter) and ``python -c "import numpy"``;
- ``python -c "import clawlike"`` (target: ≤ 0.3 s over a bare start);
- ``clawlike --help`` (target: ≤ 1.5x ``import numpy``) and ``clawlike list`` (≤ 3x);
- ``clawlike run dam-break -o out.nc`` end to end (target: ≤ 1.5x a PyClaw script
  running the same dam break — 400 cells, Roe with entropy fix, van Leer, t = 2 s,
  10 output intervals — and writing its output files, when clawpack is installed;
  otherwise reported against ``import numpy``), twice: with the kernels from Numba's
  cache (``CLAWLIKE_AHEAD=0``), and with the library that ``clawlike ahead dam-break``
  compiles ahead of time, whose run does not import Numba. The library is built once
  before the rounds (its build time is printed) in a temporary ``CLAWLIKE_CACHE_DIR``,
  Numba's cache staying the user's, so the benchmark leaves the user's cache as it was.

The kernels' cache is warmed by one untimed run first, as after any first use.
The commands run without ``PYTHONDONTWRITEBYTECODE`` (which this project's
sessions set): a user's Python writes the modules' bytecode on first import, as
pip does for an installed clawpack, so the warm-up leaves both sides with their
``.pyc`` files.

Where the target is out of reach, the floor shows why: a script that only
imports Numba and netCDF4, loads one trivial kernel from Numba's cache and
writes a small netCDF file (the least any Numba program writing netCDF pays),
as Numba ships (its first cache load imports scipy.linalg for a BLAS probe) and
with the probe deferred as ``clawlike.jit.import_numba`` does, and with the heap
also frozen before the interpreter's shutdown as the ``clawlike`` console script
does (``clawlike.cli.console_main``: the shutdown's collections of the whole heap
cost about 0.3-0.6 s).

    python benchmarks/startup.py [--repeats 7] [--markdown results/startup.md]
"""

from __future__ import annotations

import argparse
import importlib.util
import itertools
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
BIN = Path(sys.executable).parent

PYCLAW_SCRIPT = """
from clawpack import pyclaw, riemann
solver = pyclaw.ClawSolver1D(riemann.shallow_roe_with_efix_1D)
solver.limiters = pyclaw.limiters.tvd.vanleer
solver.kernel_language = "Fortran"
solver.bc_lower[0] = solver.bc_upper[0] = pyclaw.BC.extrap
x = pyclaw.Dimension(-5.0, 5.0, 400, name="x")
domain = pyclaw.Domain([x])
state = pyclaw.State(domain, 2)
state.problem_data["grav"] = 1.0
xc = state.grid.x.centers
state.q[0, :] = 3.0 * (xc < 0.0) + 1.0 * (xc >= 0.0)
state.q[1, :] = 0.0
claw = pyclaw.Controller()
claw.tfinal, claw.num_output_times = 2.0, 10
claw.solution, claw.solver = pyclaw.Solution(state, domain), solver
claw.outdir, claw.verbosity = {outdir!r}, 0
claw.run()
"""

FLOOR_KERNEL = """
import numba


@numba.njit(cache=True)
def kernel(x):
    return 2.0 * x
"""

FLOOR_SCRIPT = """
import sys
sys.path.insert(0, {workdir!r})
{numba_import}
import netCDF4
import numpy as np
from floor_kernel import kernel
kernel(1.0)
with netCDF4.Dataset({out!r}, "w", format="NETCDF3_64BIT_OFFSET") as nc:
    nc.createDimension("x", 400)
    nc.createVariable("h", "f8", ("x",))[:] = np.ones(400)
{tail}
"""
FLOOR_AS_SHIPPED = "floor: numba + 1 cached kernel + netCDF4"
FLOOR_DEFERRED = "floor, BLAS probe deferred"
FLOOR_FROZEN = "floor, BLAS probe deferred, heap frozen at exit"


RUN = "clawlike run dam-break -o out.nc"
RUN_AHEAD = "clawlike run dam-break -o out.nc, after clawlike ahead dam-break"


def commands(workdir: Path) -> dict[str, list[str]]:
    """The timed commands, by label (each a list of words; ``NAME=value`` words first
    are environment settings)."""
    py, cli = str(BIN / "python"), str(BIN / "clawlike")
    out = str(workdir / "out.nc")
    cases = {
        "python -c pass": [py, "-c", "pass"],
        "import numpy": [py, "-c", "import numpy"],
        "import clawlike": [py, "-c", "import clawlike"],
        "clawlike --help": [cli, "--help"],
        "clawlike list": [cli, "list"],
        RUN: ["CLAWLIKE_AHEAD=0", cli, "run", "dam-break", "-o", out, "--overwrite", "--quiet"],
        RUN_AHEAD: [f"CLAWLIKE_CACHE_DIR={workdir / 'cache'}", f"NUMBA_CACHE_DIR={numba_cache()}",
                    cli, "run", "dam-break", "-o", out, "--overwrite", "--quiet"],
    }
    (workdir / "floor_kernel.py").write_text(FLOOR_KERNEL)
    deferred = "from clawlike.jit import import_numba\nimport_numba()"
    for label, numba_import, tail in ((FLOOR_AS_SHIPPED, "import numba", ""),
                                      (FLOOR_DEFERRED, deferred, ""),
                                      (FLOOR_FROZEN, deferred, "import gc\ngc.freeze()")):
        script = workdir / f"floor_{len(cases)}.py"
        script.write_text(FLOOR_SCRIPT.format(workdir=str(workdir), numba_import=numba_import,
                                              out=str(workdir / "floor.nc"), tail=tail))
        cases[label] = [py, str(script)]
    if importlib.util.find_spec("clawpack") is not None:
        script = workdir / "pyclaw_dam_break.py"
        script.write_text(PYCLAW_SCRIPT.format(outdir=str(workdir / "pyclaw_out")))
        cases["PyClaw dam break script"] = [py, str(script)]
    return cases


def user_environment() -> dict[str, str]:
    """This process's environment, with bytecode written as a user's Python does."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.pop("CLAWLIKE_AHEAD", None)
    return env


def split(cmd: list[str], env: dict[str, str]) -> tuple[list[str], dict[str, str]]:
    """The command's words and its environment (leading ``NAME=value`` words applied)."""
    settings = list(itertools.takewhile(
        lambda word: "=" in word and word.split("=")[0].isupper(), cmd))
    return cmd[len(settings):], {**env, **dict(word.split("=", 1) for word in settings)}


def numba_cache() -> str:
    """The user's Numba cache of these sources (what a run without the library loads)."""
    from clawlike.jit import kernel_cache_directory

    return os.environ.get("NUMBA_CACHE_DIR") or str(kernel_cache_directory())


def build_library(workdir: Path) -> float:
    """``clawlike ahead dam-break`` into ``workdir/cache`` (Numba's cache the user's) [s]."""
    env = {**user_environment(), "CLAWLIKE_CACHE_DIR": str(workdir / "cache"),
           "NUMBA_CACHE_DIR": numba_cache()}
    start = time.perf_counter()
    subprocess.run([str(BIN / "clawlike"), "ahead", "dam-break"], check=True,
                   capture_output=True, env=env)
    return time.perf_counter() - start


def children_cpu() -> float:
    """User + system time of the finished child processes so far [s]."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def measure(cases: dict[str, list[str]], repeats: int) -> tuple[dict, dict]:
    """Median wall and CPU times [s] of each command over ``repeats`` interleaved rounds."""
    times: dict[str, list[float]] = {label: [] for label in cases}
    cpu: dict[str, list[float]] = {label: [] for label in cases}
    runs = {label: split(cmd, user_environment()) for label, cmd in cases.items()}
    for words, env in runs.values():  # warm caches (kernels, bytecode, page cache) untimed
        subprocess.run(words, check=True, capture_output=True, env=env)
    for _ in range(repeats):
        for label, (words, env) in runs.items():
            start, start_cpu = time.perf_counter(), children_cpu()
            subprocess.run(words, check=True, capture_output=True, env=env)
            times[label].append(time.perf_counter() - start)
            cpu[label].append(children_cpu() - start_cpu)
    return ({label: statistics.median(v) for label, v in times.items()},
            {label: statistics.median(v) for label, v in cpu.items()})


def table(median: dict[str, float], cpu: dict[str, float]) -> str:
    bare, numpy = median["python -c pass"], median["import numpy"]
    run_ref = ("PyClaw dam break script" if "PyClaw dam break script" in median
               else "import numpy")
    run, ahead = median[RUN], median[RUN_AHEAD]
    rows = [
        ("import clawlike", f"{median['import clawlike'] - bare:+.3f} s over a bare start",
         "≤ +0.3 s"),
        ("clawlike --help", f"{median['clawlike --help'] / numpy:.2f} x import numpy", "≤ 1.5x"),
        ("clawlike list", f"{median['clawlike list'] / numpy:.2f} x import numpy", "≤ 3x"),
        (RUN_AHEAD, f"{ahead / median[run_ref]:.2f} x {run_ref}",
         "≤ 1.5x PyClaw" if run_ref != "import numpy" else "(no clawpack installed)"),
        (RUN + " (kernels from Numba's cache)", f"{run / median[run_ref]:.2f} x {run_ref}",
         "(without the library)"),
        (FLOOR_AS_SHIPPED, f"{median[FLOOR_AS_SHIPPED] / median[run_ref]:.2f} x {run_ref}",
         "(the floor)"),
        (FLOOR_DEFERRED, f"{median[FLOOR_DEFERRED] / median[run_ref]:.2f} x {run_ref}",
         "(the floor)"),
        (FLOOR_FROZEN, f"{median[FLOOR_FROZEN] / median[run_ref]:.2f} x {run_ref}",
         "(the floor of the console script)"),
        (RUN + " (kernels from Numba's cache)",
         f"{run - median[FLOOR_FROZEN]:+.3f} s over the console script's floor", "(info)"),
    ]
    load = Path("/proc/loadavg").read_text().split()[:3] if Path("/proc/loadavg").exists() else []
    lines = [f"Load average at the end (1, 5, 15 min): {' '.join(load) or 'unknown'}.", "",
             "| command | median wall time [s] | median CPU time [s] |", "|---|---|---|"]
    lines += [f"| `{label}` | {value:.3f} | {cpu[label]:.3f} |" for label, value in median.items()]
    ref_cpu = cpu.get("PyClaw dam break script", cpu["import numpy"])
    lines += ["", "The ratios below are of wall times; on a loaded machine those of the CPU "
              "times (user + system) are the steadier figures: `import clawlike` "
              f"{cpu['import clawlike'] - cpu['python -c pass']:+.3f} s over a bare start, "
              f"`clawlike --help` {cpu['clawlike --help'] / cpu['import numpy']:.2f}x and "
              f"`clawlike list` {cpu['clawlike list'] / cpu['import numpy']:.2f}x `import "
              f"numpy`, the run {cpu[RUN_AHEAD] / ref_cpu:.2f}x (library) and "
              f"{cpu[RUN] / ref_cpu:.2f}x (Numba's cache) the "
              f"PyClaw script (or `import numpy`) and the deferred floor "
              f"{cpu[FLOOR_DEFERRED] / ref_cpu:.2f}x."]
    lines += ["", "| what | ratio | target |", "|---|---|---|"]
    lines += [f"| `{a}` | {b} | {c} |" for a, b, c in rows]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--markdown", type=Path, help="also write the tables here")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        build = build_library(Path(tmp))
        median, cpu = measure(commands(Path(tmp)), args.repeats)
    text = table(median, cpu) + (f"\n\n`clawlike ahead dam-break` (once, before the rounds) "
                                 f"took {build:.1f} s.")
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")


if __name__ == "__main__":
    main()
