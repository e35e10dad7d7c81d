"""Kernels compiled ahead of time (``clawlike ahead``, issue #11).

A library built for the dam break lets its run start without importing Numba,
with the numbers of the Numba run (the same Python functions compiled for the
same types); anything the library cannot take goes to Numba. Each check runs in
a fresh interpreter, since what a process has imported is the point. The
library goes to a temporary ``CLAWLIKE_CACHE_DIR``; Numba's own cache stays the
suite's (``NUMBA_CACHE_DIR``), so the build only loads the kernels it sees.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from clawlike.ahead.library import argument_code, fast_key, fast_keys
from clawlike.exact import dam_break
from clawlike.jit import kernel_cache_directory

CLAWLIKE = [sys.executable, "-m", "clawlike.cli"]


@pytest.fixture(scope="module")
def library_env(tmp_path_factory):
    """Environment whose kernel cache holds a library built for the dam break."""
    env = dict(os.environ, CLAWLIKE_CACHE_DIR=str(tmp_path_factory.mktemp("cache")),
               NUMBA_CACHE_DIR=str(kernel_cache_directory()), CLAWLIKE_QUIET_COMPILE="1")
    env.pop("CLAWLIKE_AHEAD", None)
    built = subprocess.run([*CLAWLIKE, "ahead", "dam-break"], env=env, capture_output=True,
                           text=True, timeout=600)
    assert built.returncode == 0, built.stderr
    assert "signatures of" in built.stdout, built.stdout
    return env


def _key_directory(env):
    """The kernel cache directory (``<cache>/numba/<source key>``) under ``env``."""
    return subprocess.run([sys.executable, "-c", "from clawlike.jit import "
                           "kernel_cache_directory as k; print(k())"], env=env,
                          capture_output=True, text=True, check=True).stdout.strip()


def _library_directory(env):
    """The library's directory under ``env``, as ``clawlike ahead --status`` names it."""
    status = subprocess.run([*CLAWLIKE, "ahead", "--status"], env=env, capture_output=True,
                            text=True, check=True).stdout
    return status.split(":")[0]


def _run_dam_break(env, path, extra_env=None, after=""):
    """Run ``clawlike run dam-break -o path`` in a fresh interpreter; what it imported."""
    script = textwrap.dedent(f"""
        import sys
        from clawlike.cli import main
        status = main(["run", "dam-break", "-o", {str(path)!r}, "--quiet"])
        {after}
        print("numba imported" if "numba" in sys.modules else "no numba")
        sys.exit(status)
    """)
    done = subprocess.run([sys.executable, "-c", script], env={**env, **(extra_env or {})},
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_a_run_the_library_holds_does_not_import_numba(library_env, tmp_path):
    assert "no numba" in _run_dam_break(library_env, tmp_path / "ahead.nc")
    assert "numba imported" in _run_dam_break(library_env, tmp_path / "numba.nc",
                                              {"CLAWLIKE_AHEAD": "0"})


@pytest.mark.validation
def test_the_library_gives_numbas_numbers_and_stokers_solution(library_env, tmp_path):
    """Bitwise the Numba run (same functions, same types), and within the first-order
    error of Stoker's exact solution: tests/test_numerics.py pins the Roe dam break's
    relative L1 error of h at 1.80e-4 on 1600 cells, converging at first order, so at
    the default 400 cells it is about 7.2e-4; the bound is 1e-3."""
    _run_dam_break(library_env, tmp_path / "ahead.nc")
    _run_dam_break(library_env, tmp_path / "numba.nc", {"CLAWLIKE_AHEAD": "0"})
    with xr.open_dataset(tmp_path / "ahead.nc") as ahead, \
            xr.open_dataset(tmp_path / "numba.nc") as numba:
        for name in ("h", "hu", "steady_residual"):
            np.testing.assert_array_equal(ahead[name].values, numba[name].values)
    with xr.open_dataset(tmp_path / "ahead.nc", decode_times=False) as ahead:
        final = ahead.isel(time=-1)
        x, t = final["x"].values, float(final["time"])
        exact = dam_break(x, t, 3.0, 1.0, 1.0)[0]
        error = np.abs(final["h"].values - exact).sum() / np.abs(exact).sum()
    assert t == 2.0
    assert error <= 1e-3, error


def test_a_call_of_other_types_goes_to_numba(library_env, tmp_path):
    """max_rate is in the library for (F-ordered, C-ordered, float); called with two
    C-ordered arrays it is compiled by Numba, with max |now - before| / dt as answer."""
    after = textwrap.dedent("""
        import numpy as np
        from clawlike.timeloop import steady
        assert "numba" not in sys.modules
        now = np.array([[1.0, 4.0], [2.0, 0.5]]); before = np.zeros((2, 2))
        print("rate", steady.max_rate(now, before, 2.0))
    """).replace("\n", "\n        ")
    out = _run_dam_break(library_env, tmp_path / "a.nc", after=after)
    assert "rate 2.0" in out and "numba imported" in out


def _copied_library(library_env, tmp_path, manifest_edit=None, truncate=False):
    """The environment of another cache holding a copy of the library, damaged as asked."""
    directory = _library_directory(library_env)
    manifest = json.loads(open(os.path.join(directory, "manifest.json")).read())
    env = dict(library_env, CLAWLIKE_CACHE_DIR=str(tmp_path / "cache"))
    key_dir = _key_directory(env)
    target = os.path.join(key_dir, "ahead")
    os.makedirs(target)
    for name in os.listdir(directory):
        if name != "manifest.json":
            with open(os.path.join(directory, name), "rb") as source:
                data = source.read()
            with open(os.path.join(target, name), "wb") as copy:
                copy.write(data[:4096] if truncate else data)
    with open(os.path.join(target, "manifest.json"), "w") as handle:
        json.dump(manifest_edit(manifest) if manifest_edit else manifest, handle)
    return env


def test_a_library_for_another_numba_is_ignored(library_env, tmp_path):
    env = _copied_library(library_env, tmp_path, lambda manifest: dict(
        manifest, environment={**manifest["environment"], "numba": "0.0"}))
    assert "stale" in subprocess.run([*CLAWLIKE, "ahead", "--status"], env=env,
                                     capture_output=True, text=True, check=True).stdout
    assert "numba imported" in _run_dam_break(env, tmp_path / "a.nc")


def test_an_intact_copy_is_used_and_a_damaged_one_is_not(library_env, tmp_path):
    """The copy itself serves the run (so the checks below test the damage, not the copy);
    a truncated module (loading one can crash the process) or a manifest of another shape
    leaves the run to Numba, which completes it."""
    assert "no numba" in _run_dam_break(_copied_library(library_env, tmp_path / "intact"),
                                        tmp_path / "intact.nc")
    env = _copied_library(library_env, tmp_path / "truncated", truncate=True)
    assert "numba imported" in _run_dam_break(env, tmp_path / "truncated.nc")
    env = _copied_library(library_env, tmp_path / "shape", lambda manifest: dict(
        manifest, kernels={name: [{"module": "nowhere"}] for name in manifest["kernels"]}))
    assert "numba imported" in _run_dam_break(env, tmp_path / "shape.nc")


def test_a_build_with_settings_serves_runs_like_it(library_env, tmp_path):
    """`--set` builds for runs other than the defaults: a dry-bed dam break by
    hydrostatic-hll is then served; the status names what it was built for."""
    env = dict(library_env, CLAWLIKE_CACHE_DIR=str(tmp_path / "cache"))
    loud = {k: v for k, v in env.items() if k != "CLAWLIKE_QUIET_COMPILE"}  # as a user's
    built = subprocess.run([*CLAWLIKE, "ahead", "dam-break", "--set", "h_right=0", "--set",
                            "solver=hydrostatic-hll"], env=loud, capture_output=True,
                           text=True, timeout=600)
    assert built.returncode == 0, built.stderr
    assert "compiling kernels once" not in built.stderr  # a build says what it compiles
    status = subprocess.run([*CLAWLIKE, "ahead", "--status"], env=env, capture_output=True,
                            text=True, check=True).stdout
    assert "built for dam-break" in status
    script = textwrap.dedent("""
        import sys
        import clawlike
        clawlike.run("dam-break", h_right=0.0, solver="hydrostatic-hll")
        print("numba imported" if "numba" in sys.modules else "no numba")
    """)
    assert "no numba" in subprocess.run([sys.executable, "-c", script], env=env,
                                        capture_output=True, text=True, check=True).stdout


def test_the_command_needs_a_problem_and_removes_its_library(library_env, tmp_path):
    env = dict(library_env, CLAWLIKE_CACHE_DIR=str(tmp_path))
    done = subprocess.run([*CLAWLIKE, "ahead"], env=env, capture_output=True, text=True)
    assert done.returncode == 2 and "name the problems" in done.stderr
    done = subprocess.run([*CLAWLIKE, "ahead", "no-such-problem"], env=env,
                          capture_output=True, text=True)
    assert done.returncode == 2 and "unknown problem" in done.stderr
    def remove():
        return subprocess.run([*CLAWLIKE, "ahead", "--remove"], env=env, capture_output=True,
                              text=True, check=True).stdout

    assert "no library" in remove()
    key_dir = _key_directory(env)
    os.makedirs(os.path.join(key_dir, "ahead"))
    assert "removed" in remove() and not os.path.exists(os.path.join(key_dir, "ahead"))
    assert "no library" in subprocess.run([*CLAWLIKE, "ahead", "--status"], env=env,
                                          capture_output=True, text=True, check=True).stdout


# -- argument codes against Numba's own typing ----------------------------------------------
_dtypes = st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.bool_])


@st.composite
def _arrays(draw):
    shape = tuple(draw(st.lists(st.integers(1, 4), min_size=1, max_size=3)))
    array = np.zeros(shape, dtype=draw(_dtypes), order=draw(st.sampled_from("CF")))
    if draw(st.booleans()) and array.ndim > 0 and array.shape[-1] > 1:
        array = array[..., ::2]
    if draw(st.booleans()):
        array.flags.writeable = False
    return array


@settings(max_examples=60, deadline=None)
@given(st.one_of(_arrays(), st.floats(allow_nan=False), st.integers(-2**62, 2**62),
                 st.booleans(), st.builds(np.float64, st.floats(allow_nan=False)),
                 st.builds(np.int32, st.integers(-100, 100))))
def test_argument_codes_are_numbas_types(value):
    """What the library keys a call by is the code of the type ``numba.typeof`` gives
    (the reference: the types Numba compiles for)."""
    import numba

    from clawlike.ahead.build import type_code

    assert argument_code(value) == type_code(numba.typeof(value))


@settings(max_examples=80, deadline=None)
@given(st.lists(st.one_of(_arrays(), st.floats(allow_nan=False), st.integers(-2**70, 2**70),
                          st.booleans(), st.builds(np.float64, st.floats(allow_nan=False)),
                          st.builds(np.int32, st.integers(-100, 100))), min_size=2, max_size=6))
def test_fast_keys_pick_the_signature_the_codes_pick(values):
    """The cheap per-call key (exact types, flag bits) selects a signature exactly when the
    codes do: for each value and each code seen, the value's key is among the code's keys
    if and only if the value has that code (None codes: no key at all)."""
    codes = {argument_code(value) for value in values} - {None}
    for value in values:
        key = fast_key((value,))
        for code in codes:
            has = key is not None and key in set(fast_keys((code,)))
            assert has == (argument_code(value) == code), (value, code, key)


def test_an_unaligned_array_is_coded_as_numba_types_it():
    """numba.typeof types an unaligned array as an aligned one, so the library's code and
    cheap key do the same (a call then takes the entry Numba would have compiled for it),
    and a Numba type marked unaligned has a code but no key (no call selects it)."""
    import numba
    from numba.core import types

    from clawlike.ahead.build import type_code

    unaligned = np.frombuffer(bytearray(8 * 4 + 1), dtype=np.float64, count=4, offset=1)
    assert not unaligned.flags.aligned
    assert argument_code(unaligned) == type_code(numba.typeof(unaligned)) == "f8/1/C/w"
    assert fast_key((unaligned,)) in set(fast_keys(("f8/1/C/w",)))
    code = type_code(types.Array(types.float64, 1, "C", aligned=False))
    assert code == "f8/1/C/wu" and fast_keys((code,)) == []


def test_arguments_numba_refuses_get_no_code():
    """A masked array (Numba refuses it) and non-native byte order have no code, so such a
    call goes to Numba, which raises, rather than to compiled code ignoring the mask."""
    assert argument_code(np.ma.array([1.0, 2.0], mask=[True, False])) is None
    assert argument_code(np.zeros(3, dtype=">f8")) is None
    assert argument_code(2**64) is None and argument_code(1j) is None


def test_a_run_with_sources_keeps_the_compiled_step_driver(library_env):
    """The library holds the dam break's fill_pair, which a run with sources also uses: the
    run must still take the compiled step driver (found by the kernels' Python functions)."""
    script = textwrap.dedent("""
        import clawlike
        sim = clawlike.simulation("mangeney", nx=200, t_final=0.2)
        sim.run()
        print(type(sim._compiled_stepper).__name__)
    """)
    done = subprocess.run([sys.executable, "-c", script], env=library_env, capture_output=True,
                          text=True, check=True, timeout=600)
    assert done.stdout.strip() == "CompiledStepper", done.stdout


def _timing_accounts(env, call):
    """compile_time_s of ``clawlike.run(call)`` in a fresh interpreter, with Numba's import
    time there (0 if not imported) and the library's read time."""
    script = textwrap.dedent(f"""
        import json, sys
        import clawlike
        from clawlike import jit
        from clawlike.ahead import library
        summary = clawlike.run({call}).summary
        print(json.dumps([summary["compile_time_s"], jit.numba_import_seconds(),
                          "numba" in sys.modules, library.load_seconds()]))
    """)
    return json.loads(subprocess.run([sys.executable, "-c", script], env=env,
                                     capture_output=True, text=True, check=True).stdout)


def test_timings_count_the_library_and_numbas_import(library_env):
    """A served run's compile_time_s is the library's read (> 0, Numba never imported); a
    run that imports Numba inside the run, for a kernel the library lacks or for the compiled
    step driver, counts the import as compile time, so that wall_time_s (the run's elapsed
    time less the compile time, timeloop/loop.py) leaves it out. Accounting only: no
    duration is compared with another."""
    compile_s, import_s, imported, read_s = _timing_accounts(library_env, '"dam-break"')
    assert not imported and import_s == 0.0
    assert 0.0 < compile_s <= read_s + 1e-9
    for call in ('"dam-break", solver="hlle"', '"mangeney", nx=200, t_final=0.2'):
        compile_s, import_s, imported, _ = _timing_accounts(library_env, call)
        assert imported and import_s > 0.0
        assert compile_s >= import_s - 1e-9, (call, compile_s, import_s)


@pytest.mark.parametrize("problem, values", [
    ("acoustics", []),  # the Python step, kernels the library lacks: Numba when called
    ("sedimenting-collapse", ["--set", "t_final=0.05"]),  # sources: the compiled step driver
])
def test_runs_the_library_lacks_run_by_numba(library_env, tmp_path, problem, values):
    """With a library in the cache, a run it cannot serve gives the numbers it gives
    without one (bitwise; the library only chooses where the compiled code comes from)."""
    outputs = []
    for switch in ("1", "0"):
        path = tmp_path / f"{switch}.nc"
        subprocess.run([*CLAWLIKE, "run", problem, *values, "-o", str(path), "--quiet"],
                       env=dict(library_env, CLAWLIKE_AHEAD=switch), check=True,
                       capture_output=True, timeout=600)
        with xr.open_dataset(path, decode_times=False) as ds:
            outputs.append({name: ds[name].values for name in ds.data_vars
                            if ds[name].dtype.kind == "f" and "time" in ds[name].dims})
    assert outputs[0].keys() == outputs[1].keys() and outputs[0]
    for name in outputs[0]:
        np.testing.assert_array_equal(outputs[0][name], outputs[1][name], err_msg=name)


def test_kernels_of_a_problem_file_are_left_to_numba(tmp_path):
    """The library is keyed by clawlike's sources, so a problem file's kernel (which may be
    edited later without changing that key) is never exported."""
    from clawlike.ahead.build import exports_of
    from clawlike.jit import njit

    @njit(cache=False)
    def user_kernel(x):
        return x + 1.0

    user_kernel.py_func.__module__ = "clawlike_scene_0123"
    user_kernel(1.0)
    exports, skipped = exports_of([user_kernel])
    assert exports == [] and any("not a clawlike kernel" in line for line in skipped)


def test_the_library_is_keyed_by_this_cpu(library_env):
    """Built for the host CPU, the library names it: a hash of /proc/cpuinfo's model and
    flags (where that file lists them), so another CPU sharing the cache does not use it."""
    from pathlib import Path

    from clawlike.ahead.library import cpu_identity

    manifest = json.loads((Path(_library_directory(library_env)) / "manifest.json").read_text())
    info = Path("/proc/cpuinfo")
    listed = info.exists() and any(line.split(":")[0].strip() in ("model name", "flags")
                                   for line in info.read_text().splitlines())
    if listed:
        assert len(cpu_identity()) == 16 and int(cpu_identity(), 16) >= 0
    assert manifest["environment"]["cpu"] == cpu_identity()


def test_the_library_is_read_once_and_again_after_reset(library_env):
    """One read per process (a second lookup adds no load time), a fresh read after
    reset() (as after a build in the same process), and load time counted as elapsed."""
    script = textwrap.dedent("""
        import time
        start = time.perf_counter()
        from clawlike.ahead import library
        from clawlike.jit import kernel_cache_directory
        name = "clawlike.timeloop.steady:max_rate"
        first = library.lookup(name, kernel_cache_directory)
        once = library.load_seconds()
        again = library.lookup(name, kernel_cache_directory)
        same = library.load_seconds()
        library.reset()
        after_reset = library.lookup(name, kernel_cache_directory)
        print(first is not None, again is not None, once == same,
              after_reset is not None, 0.0 < library.load_seconds() < time.perf_counter() - start)
    """)
    out = subprocess.run([sys.executable, "-c", script], env=library_env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == ["True"] * 5, out
