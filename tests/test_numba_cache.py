"""Numba's on-disk cache survives two processes writing it at once (sweep workers, two runs).

Two child processes import clawlike, report ready, and are released together by the parent
to compile the same cached kernels into one fresh NUMBA_CACHE_DIR; a third process then
runs the same problem and must load every cached kernel it uses from that directory (no
cache miss) and compute the same numbers, bit for bit.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

pytestmark = pytest.mark.validation

CHILD = r"""
import json, sys
import numba
import clawlike

if sys.argv[1] == "wait":
    print("ready", flush=True)
    sys.stdin.readline()  # released together with the other writer
result = clawlike.run("advection", nx=24, frames=1)
hits = misses = 0
for name, module in list(sys.modules.items()):
    if not name.startswith("clawlike"):
        continue
    for value in vars(module).values():
        if isinstance(value, numba.core.dispatcher.Dispatcher) and value.overloads:
            stats = value.stats
            if stats.cache_path:  # compiled with cache=True
                hits += sum(stats.cache_hits.values())
                misses += sum(stats.cache_misses.values())
print(json.dumps({"q": result.q.tolist(), "hits": hits, "misses": misses}), flush=True)
"""


def child(cache_dir, mode):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    return subprocess.Popen([sys.executable, "-c", CHILD, mode], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def report(process):
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    return json.loads(out.strip().splitlines()[-1])


# slow (CI runs it with -m slow): three processes compile the kernels of a run from an empty
# cache, 60 s on the loaded 2-core machine, a fifth of the default suite's time
@pytest.mark.slow
def test_two_writers_at_once_then_a_reader_loads_everything(tmp_path):
    cache = tmp_path / "numba-cache"
    writers = [child(cache, "wait") for _ in range(2)]
    for process in writers:
        assert process.stdout.readline().strip() == "ready", process.stderr.read()
    for process in writers:  # release both; each then compiles and writes the cache
        process.stdin.write("go\n")
        process.stdin.flush()
    written = [report(process) for process in writers]
    assert sum(w["misses"] for w in written) > 0  # the cache started empty: compiled here
    reader = report(child(cache, "run"))
    assert reader["misses"] == 0 and reader["hits"] > 0, reader
    assert reader["q"] == written[0]["q"] == written[1]["q"]


# -- the cache directory is keyed by every kernel source ------------------------------------
def _package(root, text: str) -> None:
    package = root / "kernelpkg"
    package.mkdir(exist_ok=True)
    (package / "__init__.py").write_text("")
    (package / "callee.py").write_text(text)


def test_editing_any_kernel_source_gives_a_new_cache_directory(tmp_path, monkeypatch):
    """A caller cached with its callee inlined must not be reused after the callee's file
    changes (Numba checks only the caller's file): the key hashes every source."""
    from clawlike.jit import source_key

    monkeypatch.syspath_prepend(str(tmp_path))
    _package(tmp_path, "def f(x):\n    return x + 1\n")
    before = source_key(("kernelpkg",))
    assert source_key(("kernelpkg",)) == before  # deterministic
    _package(tmp_path, "def f(x):\n    return x - 1\n")
    assert source_key(("kernelpkg",)) != before


def test_the_users_numba_cache_dir_wins(tmp_path, monkeypatch):
    """NUMBA_CACHE_DIR set by the user (or a config already set) is left alone; otherwise
    Numba's CACHE_DIR becomes CLAWLIKE_CACHE_DIR/numba/<key>, created."""
    from types import SimpleNamespace

    from clawlike.jit import source_key, use_source_keyed_cache

    monkeypatch.setenv("CLAWLIKE_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/somewhere/else")
    config = SimpleNamespace(CACHE_DIR="")
    use_source_keyed_cache(config)
    assert config.CACHE_DIR == ""
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    use_source_keyed_cache(config)
    assert config.CACHE_DIR == str(tmp_path / "numba" / source_key())
    assert (tmp_path / "numba" / source_key()).is_dir()
