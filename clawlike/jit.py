"""Compiled kernels without importing Numba at ``import clawlike``: :func:`njit`.

``@njit(cache=True)`` marks a function as a Numba kernel, like ``numba.njit``,
but Numba is imported, and every marked kernel handed to ``numba.njit`` with
its options, only when a kernel is first called. At that moment the Numba
dispatchers replace the placeholders in the globals of every loaded clawlike
module, so that a kernel calling another sees a dispatcher when Numba compiles
it, and Python callers call the dispatcher directly from then on.

The compiled code is the one ``numba.njit`` would give at import: the same
Python function, the same options (hence the same numbers and the same
on-disk cache).

Where ``clawlike ahead`` has compiled a kernel ahead of time for the types of
a call (:mod:`clawlike.ahead.library`), the placeholder calls that compiled
code instead, and Numba is not imported at all; a call the library cannot
take hands every kernel to Numba as above.

Numba is imported through :func:`import_numba`, which defers the probe by
which Numba's ``numba.np.arraymath`` checks, when it is first imported (at the
first compile or cache load of a process), that SciPy's BLAS is there: that
probe imports all of ``scipy.linalg`` (about 0.2 s, a third of a cached run's
start-up), which no clawlike kernel uses.

Examples
--------
>>> @njit(cache=False)
... def twice(x):
...     return 2 * x
>>> twice(21)
42
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["LazyKernel", "all_kernels", "callable_kernel", "compile_all", "import_numba",
           "library_in_use", "numba_import_seconds",
           "kernel_cache_directory", "njit", "source_key", "use_source_keyed_cache",
           "when_numba_imported"]

_PENDING: list[LazyKernel] = []
#: Every kernel marked in this process, in the order marked.
_ALL: list[LazyKernel] = []
#: Called once with the module when :func:`import_numba` first runs.
_NUMBA_HOOKS: list[Callable[[Any], None]] = []
_NUMBA_STATE = {"imported": False, "import_seconds": 0.0}
_LOCK = threading.RLock()
#: Modules whose globals are searched for placeholders (clawlike and its plugins' names).
MODULE_PREFIXES = ("clawlike",)


class LazyKernel:
    """Placeholder of a Numba kernel until the first call of any kernel.

    Parameters
    ----------
    function : callable
        The Python function (what ``numba.njit`` would decorate).
    options : dict
        Keyword arguments of ``numba.njit``.
    """

    def __init__(self, function: Callable, options: dict[str, Any]):
        self.py_func = function
        self.options = options
        self.dispatcher: Any = None
        self._ahead: Any = None
        self._ahead_resolved = False
        self.__name__ = function.__name__
        self.__qualname__ = function.__qualname__
        self.__module__ = function.__module__
        self.__doc__ = function.__doc__
        self.__wrapped__ = function

    def __call__(self, *args: Any) -> Any:
        if self.dispatcher is None:
            ahead = self.ahead()
            if ahead is not None:
                return ahead(*args)
            compile_all()
        return self.dispatcher(*args)

    def ahead(self):
        """The kernel compiled ahead of time (:class:`~clawlike.ahead.library.AheadKernel`),
        or None where no library holds it."""
        if not self._ahead_resolved:
            from clawlike.ahead.library import AheadKernel, kernel_name, lookup

            name = kernel_name(self.py_func)
            entries = lookup(name, kernel_cache_directory)
            self._ahead = None if entries is None else AheadKernel(name, entries, self._by_numba,
                                                                   self.py_func)
            self._ahead_resolved = True
        return self._ahead

    def _by_numba(self, *args: Any) -> Any:
        """The call by Numba (a call the library cannot take)."""
        compile_all()
        return self.dispatcher(*args)

    def __getattr__(self, name: str) -> Any:  # signatures, inspect_types, ...
        if name.startswith("__") or name in ("py_func", "options", "dispatcher", "_ahead",
                                                       "_ahead_resolved"):
            raise AttributeError(name)
        if self.dispatcher is None:
            compile_all()
        return getattr(self.dispatcher, name)

    def __repr__(self) -> str:
        state = "dispatcher" if self.dispatcher is not None else "not yet handed to Numba"
        return f"<clawlike kernel {self.__module__}.{self.__qualname__} ({state})>"


def njit(function: Callable | None = None, **options: Any):
    """Mark a Numba kernel (``numba.njit`` options); Numba is imported on first use."""

    def mark(func: Callable) -> LazyKernel:
        kernel = LazyKernel(func, options)
        with _LOCK:
            _PENDING.append(kernel)
            _ALL.append(kernel)
        return kernel

    return mark(function) if function is not None else mark


def compile_all() -> None:
    """Hand every pending kernel to ``numba.njit`` and put the dispatchers in place.

    Numba compiles each kernel lazily on its first call, as usual; what happens
    here is only the creation of the dispatchers (cheap) and the replacement of
    the placeholders in the globals of the loaded clawlike modules.
    """
    with _LOCK:
        if not _PENDING:
            return
        numba = import_numba()
        kernels = list(_PENDING)
        for kernel in kernels:
            kernel.dispatcher = numba.njit(**kernel.options)(kernel.py_func)
        _PENDING.clear()
        replace_placeholders()


def callable_kernel(kernel):
    """What Python should call for ``kernel``: its compiled-ahead entry points where a
    library holds it and Numba is not in use yet, else its Numba dispatcher (made now),
    or, where a library is in use but lacks it, the placeholder (Numba only if called).

    Any other callable is returned as it is.
    """
    if isinstance(kernel, LazyKernel):
        if kernel.dispatcher is None:
            ahead = kernel.ahead()
            if ahead is not None:
                return ahead
            if library_in_use():
                return kernel  # not in the library: Numba only if it is called
            compile_all()
        return kernel.dispatcher
    return kernel


def library_in_use() -> bool:
    """Whether this process reads kernels from a library compiled ahead of time."""
    from clawlike.ahead.library import in_use

    return in_use(kernel_cache_directory)


def all_kernels() -> list[LazyKernel]:
    """Every kernel marked with :func:`njit` in this process so far."""
    with _LOCK:
        return list(_ALL)


def numba_import_seconds() -> float:
    """How long this process's first :func:`import_numba` took [s] (0 before it)."""
    return _NUMBA_STATE["import_seconds"]


def when_numba_imported(hook: Callable[[Any], None]) -> None:
    """Call ``hook(numba)`` when :func:`import_numba` first runs (now, if it has)."""
    with _LOCK:
        if not _NUMBA_STATE["imported"]:
            _NUMBA_HOOKS.append(hook)
            return
    hook(import_numba())


def replace_placeholders() -> None:
    """Replace :class:`LazyKernel` objects that have a dispatcher in clawlike module globals."""
    for name, module in list(sys.modules.items()):
        if module is None or not name.startswith(MODULE_PREFIXES):
            continue
        namespace = getattr(module, "__dict__", {})
        for key, value in list(namespace.items()):
            if isinstance(value, LazyKernel) and value.dispatcher is not None:
                namespace[key] = value.dispatcher


def import_numba():
    """``import numba``, with the BLAS probe of ``numba.np.arraymath`` made lazy.

    Returns
    -------
    module
        :mod:`numba`.

    Notes
    -----
    When ``numba.np.arraymath`` is imported (by Numba's CPU target, at the first
    compile or cache load of a process) it calls ``numba.np.linalg.ensure_blas``
    once, to set ``_HAVE_BLAS``, and that imports ``scipy.linalg.cython_blas``,
    hence the whole of ``scipy.linalg``. For that one call only, the probe here
    answers the same question without the import: whether
    ``scipy.linalg.cython_blas`` can be found, and Numba's own check that its
    integer width matches SciPy's (a mismatch raises, as before). Every other
    call (compiling ``np.dot`` or ``np.linalg``) goes to Numba's function, which
    imports SciPy's BLAS when a kernel really needs it, so what Numba compiles
    is unchanged. With a Numba whose ``numba.np.linalg`` lacks these names,
    nothing is changed.

    :mod:`numpy.ma` is imported here too: Numba's ``typeof`` of an array checks
    for a masked array, which imports :mod:`numpy.ma` (about 13 ms) at the first
    kernel call of a process, inside a run's ``wall_time_s`` otherwise.
    """
    import time

    start = time.perf_counter()
    import numba
    import numpy.ma  # noqa: F401 -- Numba's typeof of an array imports it at a first call

    if "numba.np.arraymath" not in sys.modules:
        _defer_blas_probe()
    use_source_keyed_cache(numba.config)
    with _LOCK:
        hooks = list(_NUMBA_HOOKS) if not _NUMBA_STATE["imported"] else []
        if not _NUMBA_STATE["imported"]:
            _NUMBA_STATE["import_seconds"] = time.perf_counter() - start
        _NUMBA_STATE["imported"] = True
        _NUMBA_HOOKS.clear()
    for hook in hooks:
        hook(numba)
    return numba


#: The packages whose kernels call one another (their sources key the cache directory).
KERNEL_PACKAGES = ("clawlike", "clawlike.riemann", "clawlike.sources", "clawlike.problems")


def source_key(packages: tuple[str, ...] = KERNEL_PACKAGES) -> str:
    """A hash of the text of every ``.py`` file of ``packages`` (not imported) [hex, 16].

    Numba's disk cache checks only the source file of the cached function, but a
    kernel compiled with its callees from other modules keeps their old code when
    one of them is edited (``hydrostatic_hll``'s kernel keeps ``hlle``'s). Keying the
    cache directory by all kernel sources makes any edit a fresh cache.
    """
    digest = hashlib.sha1()
    for directory in _package_directories(packages):
        for path in sorted(directory.rglob("*.py")):
            digest.update(str(path.relative_to(directory)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _package_directories(packages: tuple[str, ...]) -> list[Path]:
    directories = []
    for name in packages:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            continue
        for location in (spec.submodule_search_locations or []) if spec else []:
            if Path(location) not in directories:
                directories.append(Path(location))
    return directories


def cache_root() -> Path:
    """``CLAWLIKE_CACHE_DIR``, default ``$XDG_CACHE_HOME/clawlike`` (``~/.cache/clawlike``)."""
    return Path(os.environ.get("CLAWLIKE_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "clawlike"))


def kernel_cache_directory() -> Path | None:
    """:func:`cache_root` ``/numba/<source_key()>``, created; None where it cannot be
    written (Numba then caches beside the sources)."""
    path = cache_root() / "numba" / source_key()
    try:
        path.mkdir(parents=True, exist_ok=True)
        (path / ".writable").touch()  # its time says when this key was last used
    except OSError:
        return None
    _prune(path.parent, keep=path)
    return path


#: A cache directory of other sources unused this long is removed [s].
STALE_AFTER = 7 * 24 * 3600.0


def _prune(root: Path, keep: Path) -> None:
    """Remove the key directories under ``root`` not used for :data:`STALE_AFTER`."""
    import shutil
    import time

    for directory in root.iterdir():
        stamp = directory / ".writable"
        try:
            stale = time.time() - stamp.stat().st_mtime > STALE_AFTER
        except OSError:
            continue
        if directory != keep and stale:
            shutil.rmtree(directory, ignore_errors=True)


def use_source_keyed_cache(config) -> None:
    """Point Numba's cache (``config.CACHE_DIR``) at :func:`kernel_cache_directory`,
    unless the user chose one (``NUMBA_CACHE_DIR``) or it is already set."""
    if os.environ.get("NUMBA_CACHE_DIR") or getattr(config, "CACHE_DIR", ""):
        return
    directory = kernel_cache_directory()
    if directory is not None:
        config.CACHE_DIR = str(directory)


def _defer_blas_probe() -> None:
    from numba.np import linalg

    real = getattr(linalg, "ensure_blas", None)
    check_width = getattr(linalg, "_check_lapack_int_width", None)
    if real is None or check_width is None or getattr(real, "deferred_probe", False):
        return

    def probe():
        caller = sys._getframe(1).f_globals.get("__name__")
        if caller != "numba.np.arraymath":
            return real()
        linalg.ensure_blas = real  # once: arraymath's import-time check
        arraymath = sys.modules.get("numba.np.arraymath")
        if arraymath is not None and getattr(arraymath, "ensure_blas", None) is probe:
            arraymath.ensure_blas = real
        if not _cython_blas_found():
            raise ImportError("scipy 0.16+ is required for linear algebra")
        check_width()

    probe.deferred_probe = True
    linalg.ensure_blas = probe


def _cython_blas_found() -> bool:
    """Whether ``scipy.linalg.cython_blas`` exists, found without importing ``scipy.linalg``."""
    scipy_spec = importlib.util.find_spec("scipy")
    if scipy_spec is None or not scipy_spec.submodule_search_locations:
        return False
    folders = [os.path.join(folder, "linalg") for folder in scipy_spec.submodule_search_locations]
    return importlib.machinery.PathFinder.find_spec("cython_blas", folders) is not None
