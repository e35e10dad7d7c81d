"""What a command imports and what a run reports about compiling (issue #11).

Start-up is measured in benchmarks/startup.py; here only what decides it is
tested: which heavy modules a command imports, and that the time spent
compiling or loading kernels is reported apart from the run's own time.
"""

import io
import json
import os
import subprocess
import sys
import textwrap

import pytest

from clawlike.timeloop.loop import progress_bar

HEAVY = ("numba", "xarray", "netCDF4", "matplotlib", "scipy", "pandas", "dask")


def _python(code: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, check=True, env=env)


def _loaded_after(code: str) -> list[str]:
    report = f"\nimport sys, json; print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    out = _python(textwrap.dedent(code) + report).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_import_clawlike_loads_no_heavy_package():
    """numba, xarray, netCDF4, matplotlib, scipy are loaded by what needs them, not by
    ``import clawlike`` (the start-up issue measured 0.6-1.8 s for it)."""
    assert _loaded_after("import clawlike") == []


@pytest.mark.parametrize("argv", [
    ["--help"], ["list"], ["show", "dam-break"],
    ["list", "--solvers"],  # riemann/ kernels use clawlike.jit since branch riemann
])
def test_help_and_list_load_no_heavy_package(argv):
    """Listing and describing need the registry, not the kernels, IO or plotting."""
    code = f"""
        import contextlib, io
        from clawlike.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            try:
                main({argv!r})
            except SystemExit:
                pass
    """
    assert _loaded_after(code) == []


def test_accessor_exists_whichever_is_imported_first():
    """``ds.claw`` works with xarray imported after clawlike (import hook) or before."""
    for first, second in (("clawlike", "xarray"), ("xarray", "clawlike")):
        out = _python(f"""
            import {first}, {second}
            import clawlike, xarray
            ds = xarray.Dataset(attrs={{"summary": '{{"cells": 7}}'}})
            print(ds.claw.summary["cells"])
        """).stdout
        assert out.strip() == "7", (first, second)


def test_a_run_writing_its_file_loads_neither_xarray_nor_scipy_linalg(tmp_path):
    """``clawlike run dam-break -o out.nc`` writes with netCDF4 alone (xarray and pandas
    cost about 0.4 s to import), and Numba's import-time BLAS probe, deferred by
    ``clawlike.jit.import_numba``, does not import scipy.linalg (about 0.2 s)."""
    code = f"""
        import contextlib, io
        from clawlike.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            main(["run", "dam-break", "--nx", "40", "-o", {str(tmp_path / "out.nc")!r}, "--quiet"])
        assert "netCDF4" in sys.modules and "numba" in sys.modules
        print(sorted(m for m in ("xarray", "pandas", "scipy.linalg") if m in sys.modules))
    """
    out = _python("import sys\n" + textwrap.dedent(code)).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_deferred_blas_probe_gives_numbas_own_answer():
    """``numba.np.arraymath._HAVE_BLAS`` after ``import_numba`` is what Numba's own
    probe gives in a fresh process, and a kernel using ``np.dot`` still compiles and
    runs (it imports SciPy's BLAS then)."""
    own = _python("""
        from numba.np import arraymath
        print(arraymath._HAVE_BLAS)
    """).stdout.split()[-1]
    out = _python("""
        import sys
        import numpy as np
        from clawlike.jit import import_numba
        numba = import_numba()
        from numba.np import arraymath, linalg
        before = "scipy.linalg" in sys.modules
        dot = numba.njit(lambda a, b: np.dot(a, b))
        print(arraymath._HAVE_BLAS, before, dot(np.ones(3), np.arange(3.0)),
              arraymath.ensure_blas is linalg.ensure_blas)
    """).stdout.split()
    assert out[-4:] == [own, "False", "3.0", "True"]


def test_compile_time_is_reported_apart_from_the_run():
    """In a fresh process the first run's kernels are compiled or loaded from the cache
    (compile_time_s > 0); a second identical run needs no new kernel (exactly 0), and
    neither counts that time in wall_time_s."""
    out = _python("""
        import json, clawlike
        first = clawlike.run("dam-break", nx=40, t_final=0.1, frames=1).summary
        second = clawlike.run("dam-break", nx=40, t_final=0.1, frames=1).summary
        print(json.dumps([first["compile_time_s"], second["compile_time_s"]]))
    """).stdout
    first, second = json.loads(out.strip().splitlines()[-1])
    assert first > 0.0
    assert second == 0.0


class _Clock:
    """A perf_counter that moves only when told to."""

    def __init__(self) -> None:
        self.now = 100.0

    def perf_counter(self) -> float:
        return self.now


def test_a_counted_block_adds_its_duration_once(monkeypatch):
    """``counted`` adds the time its block took to the compile clock, and a block nested
    in one (a kernel's load inside a driver's import) is not counted a second time."""
    from clawlike import compile_time

    clock = _Clock()
    monkeypatch.setattr(compile_time, "time", clock)
    watch = compile_time.CompileClock()
    with compile_time.counted():
        clock.now += 2.0
        with compile_time.counted():
            clock.now += 0.5
    assert watch.elapsed() == 2.5
    clock.now += 7.0  # outside any block: not compile time
    with compile_time.counted():
        clock.now += 0.25
    assert watch.elapsed() == 2.75


def test_the_first_run_of_a_process_counts_the_drivers_load_as_compile_time():
    """What the first run of a process loads besides Numba's dispatches is compile time:
    the compiled step driver's module and its generated code are imported inside a
    counted block, and :mod:`numpy.ma` (imported by Numba's first ``typeof`` of an
    array) comes with Numba; a second run loads nothing (compile_time_s exactly 0)."""
    out = _python("""
        import json, sys
        from clawlike import compile_time, simulation
        from clawlike.jit import import_numba
        import_numba()
        ma = "numpy.ma" in sys.modules
        seen = {}
        real = compile_time.counted
        def spy():
            seen.setdefault("compiled_step", "clawlike.timeloop.compiled_step" in sys.modules)
            return real()
        compile_time.counted = spy
        import clawlike.timeloop.loop  # its _driver_module looks counted up at call time
        sim = simulation("sedimenting-collapse", dx=0.01, t_final=0.2)
        sim.run()
        module = sys.modules["clawlike.timeloop.compiled_step"]
        depth = []
        inner = module._import_driver
        module._import_driver = lambda *a: (depth.append(compile_time._DEPTH.value), inner(*a))[1]
        module._LOADED.clear()
        simulation("sedimenting-collapse", dx=0.01, t_final=0.2).run()
        module._import_driver = inner
        again = simulation("sedimenting-collapse", dx=0.01, t_final=0.2).run().summary
        took = sim._compiled_stepper is not None
        print(json.dumps([ma, seen, depth, again["compile_time_s"], took]))
    """).stdout
    ma, seen, depth, again, compiled = json.loads(out.strip().splitlines()[-1])
    assert ma
    assert compiled  # the run took the compiled step driver
    assert seen == {"compiled_step": False}  # the first counted block imported the module
    assert depth == [1]  # the driver's import ran inside a counted block
    assert again == 0.0


def test_the_compile_message_names_the_longest_compile_recorded_here(tmp_path, monkeypatch):
    """Before any record the message gives the 2-core estimate; a run's compile time is
    kept when it is the longest yet and at least RECORDED_FROM_S (a test's or one edited
    kernel's short compile would understate a full one); an unreadable record is none."""
    from clawlike import compile_time as ct

    monkeypatch.setenv("CLAWLIKE_CACHE_DIR", str(tmp_path / "cache"))
    assert ct.recorded_compile_seconds() is None
    assert f"about {ct.COMPILE_ESTIMATE_S} s on a 2-core machine" in ct.compile_message()
    ct.record_compile(ct.RECORDED_FROM_S - 0.1)
    assert ct.recorded_compile_seconds() is None
    ct.record_compile(33.26)
    assert ct.recorded_compile_seconds() == 33.3
    assert ct.compile_message() == (
        f"clawlike: compiling kernels once, about {ct.COMPILE_ESTIMATE_S} s on a 2-core machine;"
        " the longest here so far: 33 s (later runs load them from the cache)")
    ct.record_compile(20.0)  # shorter: the longest stays
    assert ct.recorded_compile_seconds() == 33.3
    ct.record_compile(41.0)
    assert ct.recorded_compile_seconds() == 41.0
    ct.record_path().write_text("{not json")
    assert ct.recorded_compile_seconds() is None
    assert "the longest here" not in ct.compile_message()


def test_the_writers_time_is_output_time_not_run_time(monkeypatch):
    """What on_frame (the file writer) takes is the summary's output_time_s, left out of
    wall_time_s and ns_per_cell_step: on a clock that moves only inside on_frame, the run
    takes no time and the output 2 s per frame."""
    from clawlike.api import simulation
    from clawlike.timeloop import loop

    simulation("dam-break", nx=40, t_final=0.05, frames=3).run()  # kernels loaded
    clock = _Clock()
    monkeypatch.setattr(loop, "_time", clock)

    def write(sim):
        clock.now += 2.0

    summary = simulation("dam-break", nx=40, t_final=0.05, frames=3).run(on_frame=write).summary
    assert summary["output_time_s"] == 2.0 * 4  # the initial frame and three more
    assert summary["wall_time_s"] == 0.0 and summary["ns_per_cell_step"] == 0.0
    assert simulation("dam-break", nx=40, t_final=0.05).run().summary["output_time_s"] == 0.0


def test_a_run_that_compiled_records_its_compile_time(monkeypatch):
    """run() hands its compile_time_s to record_compile when a kernel was compiled during
    it (not only loaded from the cache), and not otherwise."""
    from clawlike import compile_time as ct
    from clawlike.api import simulation

    recorded = []
    monkeypatch.setattr(ct, "record_compile", recorded.append)
    simulation("dam-break", nx=40, t_final=0.05).run()  # compiles them on a fresh machine
    recorded.clear()
    simulation("dam-break", nx=40, t_final=0.05).run()
    assert recorded == []  # every kernel already there
    sim = simulation("dam-break", nx=40, t_final=0.05)
    monkeypatch.setattr(sim._compile_clock, "compiled", lambda: 2.5)
    result = sim.run()
    assert recorded == [result.summary["compile_time_s"]]


def test_the_clock_tells_a_compile_from_a_cache_load():
    """CompileClock.compiled counts Numba calls that compiled: a new function's first call
    does, its second call (the same types) does not add anything."""
    import numba

    from clawlike.compile_time import CompileClock, install

    install()
    add_one = numba.njit(lambda x: x + 1)  # no cache: its first call compiles
    clock = CompileClock()
    add_one(1)
    compiled = clock.compiled()
    assert compiled > 0.0
    assert compiled <= clock.elapsed()
    add_one(2)
    assert clock.compiled() == compiled


def test_first_compile_of_a_process_is_announced_once(tmp_path):
    """A real compile (not a cache load) prints one line on stderr, once per process."""
    env = {k: v for k, v in os.environ.items() if k != "CLAWLIKE_QUIET_COMPILE"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    result = _python("""
        from clawlike.compile_time import install
        install()
        import numba
        numba.njit(lambda x: x + 1)(1)
        numba.njit(lambda x: x * 2)(1)
    """, env=env)
    lines = [line for line in result.stderr.splitlines() if "compiling kernels once" in line]
    assert len(lines) == 1, result.stderr


def test_progress_bar_of_a_self_stopping_run_promises_no_time_to_t_final():
    """A run that may stop before t_final (a monitor) shows t and the elapsed time only."""

    class Terminal(io.StringIO):  # bars are drawn on terminals only (#13)
        def isatty(self):
            return True

    bar = progress_bar(5.0, 0.0, True, stops_itself=True, stream=Terminal())
    try:
        assert "remaining" not in bar.bar_format and "stops by itself" in bar.bar_format
    finally:
        bar.close()
    bar = progress_bar(5.0, 0.0, True, stream=Terminal())
    try:
        assert "{remaining}" in bar.bar_format
    finally:
        bar.close()


def test_sweep_workers_inherit_warm_kernels():
    """A 2-worker sweep runs its first member in the parent, then forks: only that member
    loads kernels (compile_time_s > 0); each worker would otherwise load them in its own
    first member (two more members with compile_time_s > 0)."""
    out = _python("""
        import json
        from clawlike.studies.sweep import sweep
        ds = sweep("sedimenting-collapse", {"mu": [0.42, 0.44, 0.46, 0.48]},
                   values={"dx": 0.01}, workers=2)
        print(json.dumps(ds["compile_time_s"].values.ravel().tolist()))
    """).stdout
    compile_times = json.loads(out.strip().splitlines()[-1])
    assert len(compile_times) == 4
    assert sum(t > 0 for t in compile_times) == 1, compile_times
