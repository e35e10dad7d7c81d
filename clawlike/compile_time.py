"""The time Numba spends compiling kernels or loading them from its cache.

A run's ``wall_time_s`` counts the run only; what the first call of each
kernel costs (a compile on a fresh install, a cache load afterwards) is
reported beside it as ``compile_time_s``. :func:`install` wraps Numba's
dispatcher entry for a call with new argument types (the only place where a
kernel is compiled or loaded from the cache), counting the outermost call of
a nest (a kernel compiling the kernels it calls counts once), and announces
the first real compile of a process on stderr, since it takes seconds.
:func:`counted` adds a block that loads compiled code outside Numba's
dispatcher (the compiled step driver's module, imported once per process).

Examples
--------
>>> watch = CompileClock()
>>> watch.elapsed() >= 0.0
True
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

__all__ = ["CompileClock", "compile_message", "compile_seconds", "counted", "install",
           "record_compile", "record_path", "recorded_compile_seconds", "COMPILE_ESTIMATE_S",
           "RECORDED_FROM_S"]

#: What compiling every kernel of a run takes on a 2-core machine [s] (the flagship on a
#: fresh cache: 28-36 s, session 12); the message says "about" this, and names the longest
#: compile of one run recorded on this machine (:func:`record_path`).
COMPILE_ESTIMATE_S = 30

#: Compiles shorter than this [s] are not recorded (a test's, or one edited kernel's).
RECORDED_FROM_S = 5.0

_LOCK = threading.Lock()
_STATE = {"seconds": 0.0, "installed": False, "announced": False, "compiling": False,
          "compiled_seconds": 0.0}
_DEPTH = threading.local()


def compile_seconds() -> float:
    """Seconds spent so far in this process compiling or loading compiled kernels
    (Numba's, and reading a library compiled ahead of time)."""
    from clawlike.ahead.library import load_seconds

    return _STATE["seconds"] + load_seconds()


class CompileClock:
    """Compile and cache-load time spent since this clock was made [s]."""

    def __init__(self) -> None:
        self.start = compile_seconds()
        self.compiled_start = _STATE["compiled_seconds"]

    def elapsed(self) -> float:
        return compile_seconds() - self.start

    def compiled(self) -> float:
        """The part of :meth:`elapsed` spent in Numba calls that compiled (not only loaded
        from the cache) [s]."""
        return _STATE["compiled_seconds"] - self.compiled_start


def record_path() -> Path:
    """The file that keeps the longest compile of this machine's processes [s] (JSON),
    beside the kernel cache (:func:`clawlike.jit.cache_root`), across source versions."""
    from clawlike.jit import cache_root

    return cache_root() / "longest_compile.json"


def recorded_compile_seconds() -> float | None:
    """The longest compile recorded here [s], None when there is none (or it is unreadable)."""
    try:
        seconds = float(json.loads(record_path().read_text())["seconds"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return seconds if math.isfinite(seconds) and seconds > 0 else None


def record_compile(seconds: float) -> None:
    """Keep ``seconds``, one run's compile time, if it is the longest yet here (and at
    least :data:`RECORDED_FROM_S`); a failure to write is ignored."""
    if not seconds >= RECORDED_FROM_S or seconds <= (recorded_compile_seconds() or 0.0):
        return
    path = record_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        partial.write_text(json.dumps({"seconds": round(seconds, 1)}))
        os.replace(partial, path)
    except OSError:
        return


def compile_message() -> str:
    """The line announcing a first compile: :data:`COMPILE_ESTIMATE_S` for a 2-core
    machine, and the longest compile of one run recorded on this one (a fact, not a
    bound: a run whose kernels were partly cached compiled less than a fresh one)."""
    recorded = recorded_compile_seconds()
    here = f"; the longest here so far: {recorded:.0f} s" if recorded is not None else ""
    return (f"clawlike: compiling kernels once, about {COMPILE_ESTIMATE_S} s on a 2-core "
            f"machine{here} (later runs load them from the cache)")


def _announce(quiet_env: str = "CLAWLIKE_QUIET_COMPILE") -> None:
    """One line on stderr at the first real compile of the process (not on cache loads)."""
    if _STATE["announced"] or os.environ.get(quiet_env):
        return
    _STATE["announced"] = True
    print(compile_message(), file=sys.stderr, flush=True)


def install() -> None:
    """Start counting (idempotent; imports Numba, unless this process reads kernels from
    a library compiled ahead of time: then counting starts when Numba is imported).

    A run whose kernels all come from the library never imports Numba; its
    ``compile_time_s`` is the time spent reading the library.
    """
    with _LOCK:
        if _STATE["installed"]:
            return
        _STATE["installed"] = True
    from clawlike.jit import import_numba, library_in_use, when_numba_imported

    if library_in_use():
        when_numba_imported(_count_import_and_calls)  # a call the library cannot take
        return
    when_numba_imported(_count_numba_calls)
    import_numba()  # now (runs the hook), so that Numba's BLAS probe stays lazy


def _count_import_and_calls(numba) -> None:
    """Where a library served a run until a call it could not take: Numba's import then
    happened inside the run and is counted as compile time too."""
    from clawlike.jit import numba_import_seconds

    _STATE["seconds"] += numba_import_seconds()
    _count_numba_calls(numba)


@contextlib.contextmanager
def counted() -> Iterator[None]:
    """Count the time spent in this block as compile time (a Numba dispatch for new
    argument types, or loading compiled code outside one, e.g. importing a generated
    driver module), and as :meth:`CompileClock.compiled` time when Numba compiled in
    it; a block nested inside one counts once.

    Examples
    --------
    >>> before = compile_seconds()
    >>> with counted():
    ...     pass
    >>> compile_seconds() >= before
    True
    """
    if getattr(_DEPTH, "value", 0):
        yield
        return
    _DEPTH.value = 1
    _STATE["compiling"] = False
    start = time.perf_counter()
    try:
        yield
    finally:
        _DEPTH.value = 0
        elapsed = time.perf_counter() - start
        _STATE["seconds"] += elapsed
        if _STATE["compiling"]:  # a real compile happened in the block, not a cache load
            _STATE["compiled_seconds"] += elapsed


def _count_numba_calls(numba) -> None:
    """Wrap Numba's dispatcher entry for new argument types, and announce a first compile."""
    from numba.core import event
    from numba.core.dispatcher import Dispatcher

    original = Dispatcher._compile_for_args

    def timed(self, *args, **kws):
        with counted():
            return original(self, *args, **kws)

    class _FirstCompile(event.Listener):
        def on_start(self, event_):
            _STATE["compiling"] = True
            _announce()

        def on_end(self, event_):
            pass

    Dispatcher._compile_for_args = timed
    event.register("numba:compile", _FirstCompile())
