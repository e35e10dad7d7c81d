"""Kernels compiled ahead of time: found, loaded and called without importing Numba.

``clawlike ahead`` (:mod:`clawlike.ahead.build`) compiles the kernels that given
runs call, for the argument types they were called with, into extension
modules in the kernel cache (``<kernel cache>/ahead/``). When such a library
is there, matches the installed sources, Python, NumPy and Numba, and every
kernel a run calls is in it for the types of the call, the run never imports
Numba: that saves a process about 0.3 s of ``import numba`` and 0.1-0.2 s of
loading cached kernels. Anything else (a kernel or a type the library lacks,
a stale library, ``CLAWLIKE_AHEAD=0``) goes to Numba as before, so a library
can only make a run start sooner, never change what it computes: the
extension holds the code Numba compiles from the same Python function with
the same options, for a generic CPU of the machine's architecture.

This module imports nothing of clawlike (the kernel machinery in
:mod:`clawlike.jit` calls it), and nothing beyond NumPy and the standard library.

Examples
--------
>>> import numpy as np
>>> argument_code(np.zeros((3, 4), order="F"))
'f8/2/F/w'
>>> argument_code(2.5), argument_code(True), argument_code(3)
('f8', 'b1', 'i8')
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import json
import os
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["AheadKernel", "LIBRARY_FORMAT", "argument_code", "call_codes", "cpu_identity",
           "enabled", "environment_key", "fast_key", "fast_keys", "in_use", "kernel_name",
           "load_seconds", "lookup", "library_directory", "reset"]

#: Bumped when the manifest's layout changes (an older library is then ignored).
LIBRARY_FORMAT = 1
#: Setting this variable to 0 makes every run use Numba even where a library exists.
SWITCH = "CLAWLIKE_AHEAD"

_LOCK = threading.Lock()
_STATE: dict[str, Any] = {"loaded": False, "kernels": {}, "seconds": 0.0}


def library_directory(kernel_cache: Path) -> Path:
    """Where the library of the kernel cache ``kernel_cache`` lives."""
    return kernel_cache / "ahead"


def kernel_name(function: Callable) -> str:
    """``module:qualname`` of a kernel's Python function (the manifest's key)."""
    return f"{function.__module__}:{function.__qualname__}"


def argument_code(value: Any) -> str | None:
    """The code of one argument's Numba type, as ``numba.typeof`` would type it.

    Parameters
    ----------
    value : object
        An argument of a kernel call.

    Returns
    -------
    str or None
        ``f8``, ``i8``, ``b1`` for a Python or NumPy float, int or bool; for an
        array ``dtype/ndim/layout/w`` (``r`` if read-only), the layout ``C`` when
        C-contiguous, else ``F`` when Fortran-contiguous, else ``A`` (alignment is not
        marked: ``numba.typeof`` does not mark it either); None for anything else (the
        call goes to Numba).
    """
    if isinstance(value, np.ndarray):
        if type(value) is not np.ndarray and isinstance(value, np.ma.MaskedArray):
            return None  # Numba refuses masked arrays; a compiled entry would ignore the mask
        flags = value.flags
        layout = "C" if flags.c_contiguous else "F" if flags.f_contiguous else "A"
        if value.dtype.byteorder not in "=|":
            return None  # Numba does not take non-native byte order
        # no mark of alignment: numba.typeof types an unaligned array as an aligned one
        return f"{value.dtype.str[1:]}/{value.ndim}/{layout}/{'w' if flags.writeable else 'r'}"
    if isinstance(value, bool | np.bool_):
        return "b1"
    if isinstance(value, int):
        return "i8" if -(2**63) <= value < 2**63 else None
    if isinstance(value, float | np.floating | np.integer):
        return value.dtype.str[1:] if isinstance(value, np.generic) else "f8"
    return None


def call_codes(args: tuple) -> tuple[str | None, ...]:
    """The codes of a call's arguments (:func:`argument_code` of each)."""
    return tuple(argument_code(value) for value in args)


#: ``ndarray.flags.num`` bits that decide a Numba array type: C- and F-contiguous and
#: writeable (numpy's NPY_ARRAY_* values).
_C, _F, _WRITEABLE = 0x1, 0x2, 0x400
_FLAG_MASK = _C | _F | _WRITEABLE
_INT64 = (-(2**63), 2**63 - 1)
#: Scalar types whose call key is the type itself (ints are checked for range apart).
_SCALAR_TYPES = frozenset({float, bool, np.bool_, np.float64, np.float32, np.int64, np.int32,
                           np.int16, np.int8, np.uint64, np.uint32, np.uint16, np.uint8})
#: Most call keys one signature may expand to (beyond it, calls take the string codes).
_MOST_KEYS = 1 << 14


def fast_key(args: tuple) -> tuple | None:
    """A call's key by its arguments' exact types, cheaper than :func:`call_codes`:
    ``(dtype, ndim, flags)`` for a plain ndarray, the type for a scalar; None where an
    argument is anything else (then :func:`call_codes` decides)."""
    key = []
    append = key.append
    for value in args:
        kind = type(value)
        if kind is np.ndarray:
            append((value.dtype, value.ndim, value.flags.num & _FLAG_MASK))
        elif kind is int:
            if not _INT64[0] <= value <= _INT64[1]:
                return None
            append(int)
        elif kind in _SCALAR_TYPES:
            append(kind)
        else:
            return None
    return tuple(key)


def fast_keys(codes: tuple[str, ...]) -> list[tuple]:
    """Every :func:`fast_key` of calls whose :func:`call_codes` are ``codes``
    ([] if there would be more than ``_MOST_KEYS``)."""
    import itertools

    choices = [_key_choices(code) for code in codes]
    count = 1
    for options in choices:
        count *= len(options)
    if count > _MOST_KEYS:
        return []
    return list(itertools.product(*choices))


def _key_choices(code: str) -> list:
    """The :func:`fast_key` parts of one argument code."""
    if "/" not in code:
        scalar = np.dtype(code).type
        python = {"f8": float, "i8": int, "b1": bool}.get(code)
        return [kind for kind in (python, scalar) if kind is not None and
                (kind is int or kind in _SCALAR_TYPES)]
    dtype, ndim, layout, access = code.split("/")
    if access.endswith("u"):
        return []  # an unaligned Numba type: no array's typeof gives one
    flags = _WRITEABLE if access == "w" else 0
    layouts = {"C": [_C, _C | _F], "F": [_F], "A": [0]}[layout]
    return [(np.dtype(dtype), int(ndim), flags | bits) for bits in layouts]


class AheadKernel:
    """A kernel's compiled-ahead entry points, chosen by the types of each call.

    Parameters
    ----------
    name : str
        ``module:qualname`` of the kernel.
    entries : dict
        Entry point (a function of an extension module) by the tuple of
        argument codes it was compiled for.
    fallback : callable
        Called with the arguments when no entry fits (the Numba path).
    py_func : callable
        The kernel's Python function (by which the compiled step driver imports it).
    """

    __slots__ = ("name", "entries", "by_key", "fallback", "py_func")

    def __init__(self, name: str, entries: dict[tuple[str, ...], Callable],
                 fallback: Callable[..., Any], py_func: Callable | None = None):
        self.name = name
        self.entries = entries
        self.by_key = {key: entry for codes, entry in entries.items()
                       for key in fast_keys(codes)}
        self.fallback = fallback
        self.py_func = py_func

    def __call__(self, *args: Any) -> Any:
        entry = self.by_key.get(fast_key(args))
        if entry is None:
            entry = self.entries.get(call_codes(args))
            if entry is None:
                return self.fallback(*args)
        return entry(*args)

    def __repr__(self) -> str:
        return f"<clawlike kernel {self.name} (compiled ahead, {len(self.entries)} signatures)>"


def environment_key() -> dict[str, str]:
    """What a library must have been built for: Python, NumPy, Numba and the platform."""
    return {"python": sys.version, "numpy": np.__version__, "numba": _numba_version(),
            "platform": sys.platform, "machine": os.uname().machine if hasattr(os, "uname")
            else "", "cpu": cpu_identity()}


def cpu_identity() -> str:
    """A hash of this CPU's model and instruction-set flags (``/proc/cpuinfo``), or "" where
    they cannot be read (the library is then built for a generic CPU)."""
    import hashlib

    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""
    wanted = [line.split(":", 1)[1].strip() for line in text.splitlines()
              if line.split(":")[0].strip() in ("model name", "flags", "Features", "CPU part")]
    if not wanted:
        return ""
    return hashlib.sha1("\n".join(sorted(set(wanted))).encode()).hexdigest()[:16]


def _numba_version() -> str:
    """The installed Numba's version, read from its metadata (Numba is not imported)."""
    from importlib import metadata

    try:
        return metadata.version("numba")
    except metadata.PackageNotFoundError:
        return ""


def lookup(name: str, kernel_cache: Callable[[], Path | None],
           ) -> dict[tuple[str, ...], Callable] | None:
    """The library's entry points of kernel ``name``, or None (no library, or not in it).

    Parameters
    ----------
    name : str
        ``module:qualname`` of the kernel.
    kernel_cache : callable
        Returns the kernel cache directory (None: none); called once per process,
        at the first lookup, when the library is read. Its load time is counted by
        :func:`load_seconds`.
    """
    if not enabled():
        return None
    with _LOCK:
        if not _STATE["loaded"]:
            start = time.perf_counter()
            directory = kernel_cache()
            _STATE["kernels"] = {} if directory is None else _load(library_directory(directory))
            _STATE["loaded"] = True
            _STATE["seconds"] += time.perf_counter() - start
    return _STATE["kernels"].get(name)


#: Numba settings under which compiled code must behave otherwise (the library is then unused).
NUMBA_DEBUG_SWITCHES = ("NUMBA_DISABLE_JIT", "NUMBA_BOUNDSCHECK", "NUMBA_DEBUGINFO",
                        "NUMBA_OPT", "NUMBA_FULL_TRACEBACKS")


def enabled() -> bool:
    """False under ``CLAWLIKE_AHEAD=0`` (or off, false, no) or a Numba debugging switch."""
    if os.environ.get(SWITCH, "1").strip().lower() in ("0", "off", "false", "no"):
        return False
    return not any(os.environ.get(name) for name in NUMBA_DEBUG_SWITCHES)


def in_use(kernel_cache: Callable[[], Path | None]) -> bool:
    """Whether a library is read by this process (see :func:`lookup`) and holds kernels."""
    lookup("", kernel_cache)
    return bool(_STATE["kernels"]) and enabled()


def load_seconds() -> float:
    """Seconds this process spent reading the library (counted as compile time)."""
    return _STATE["seconds"]


def reset() -> None:
    """Forget the library read by this process (a later lookup reads it again)."""
    with _LOCK:
        _STATE.update(loaded=False, kernels={})


def _load(directory: Path) -> dict[str, dict[tuple[str, ...], Callable]]:
    """Entry points by kernel name, from ``directory/manifest.json``; {} if unusable
    (missing, damaged, or built for another environment: the kernels then go to Numba)."""
    try:
        manifest = json.loads((directory / "manifest.json").read_text())
        if manifest.get("format") != LIBRARY_FORMAT or \
                manifest.get("environment") != environment_key():
            return {}
        modules = {}
        for module_name, described in manifest["modules"].items():
            path = directory / described["file"]
            if _digest(path) != described["sha256"]:
                return {}  # a truncated or replaced module (loading one can crash)
            module = _import_extension(module_name, path)
            if module is None:
                return {}
            modules[module_name] = module
        return {name: {tuple(entry["codes"]): getattr(modules[entry["module"]], entry["symbol"])
                       for entry in entries}
                for name, entries in manifest["kernels"].items()}
    except (OSError, ValueError, TypeError, KeyError, AttributeError):
        return {}


def _digest(path: Path) -> str:
    """sha256 of a file [hex]."""
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def _import_extension(module_name: str, path: Path):
    """Import the extension module at ``path``; None if it cannot be loaded."""
    if module_name in sys.modules:
        return sys.modules[module_name]
    loader = importlib.machinery.ExtensionFileLoader(module_name, str(path))
    spec = importlib.util.spec_from_file_location(module_name, path, loader=loader)
    if spec is None:
        return None
    try:
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
    except (ImportError, OSError):
        return None
    sys.modules[module_name] = module
    return module
