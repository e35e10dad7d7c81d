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
import sys
import threading
import time
from collections.abc import Iterator

__all__ = ["CompileClock", "compile_seconds", "counted", "install", "COMPILE_ESTIMATE_S"]

#: What compiling every kernel of a run takes on a 2-core machine [s] (measured for the
#: collapse problems on a fresh install; the message says "about" this).
COMPILE_ESTIMATE_S = 12

_LOCK = threading.Lock()
_STATE = {"seconds": 0.0, "installed": False, "announced": False}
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

    def elapsed(self) -> float:
        return compile_seconds() - self.start


def _announce(quiet_env: str = "CLAWLIKE_QUIET_COMPILE") -> None:
    """One line on stderr at the first real compile of the process (not on cache loads)."""
    import os

    if _STATE["announced"] or os.environ.get(quiet_env):
        return
    _STATE["announced"] = True
    print(f"clawlike: compiling kernels once, about {COMPILE_ESTIMATE_S} s "
          "(later runs load them from the cache)", file=sys.stderr, flush=True)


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
    """Count the time spent in this block as compile time (loading compiled code that is
    not a Numba dispatch, e.g. importing a generated driver module); a block or a
    dispatch nested inside one counts once.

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
    start = time.perf_counter()
    try:
        yield
    finally:
        _DEPTH.value = 0
        _STATE["seconds"] += time.perf_counter() - start


def _count_numba_calls(numba) -> None:
    """Wrap Numba's dispatcher entry for new argument types, and announce a first compile."""
    from numba.core import event
    from numba.core.dispatcher import Dispatcher

    original = Dispatcher._compile_for_args

    def timed(self, *args, **kws):
        depth = getattr(_DEPTH, "value", 0)
        if depth:
            return original(self, *args, **kws)
        _DEPTH.value = 1
        start = time.perf_counter()
        try:
            return original(self, *args, **kws)
        finally:
            _DEPTH.value = 0
            _STATE["seconds"] += time.perf_counter() - start

    class _FirstCompile(event.Listener):
        def on_start(self, event_):
            _announce()

        def on_end(self, event_):
            pass

    Dispatcher._compile_for_args = timed
    event.register("numba:compile", _FirstCompile())
