"""Build the library of kernels compiled ahead of time (``clawlike ahead``).

The kernels a run calls, and the types it calls them with, are found by
running it: each named problem runs once at its defaults through Numba, and
every clawlike kernel Numba then holds is exported, once per signature, by
Numba's ``pycc`` into an extension module (one per error model, since pycc
compiles a module with one set of flags). The library is written beside
Numba's cache (:func:`clawlike.jit.kernel_cache_directory`), so that an edit of
any kernel source makes it stale, as it does Numba's cache.

Building needs what ``pycc`` needs: a C compiler, the Python headers and
setuptools (the machine's ``cc``; about 5 s per module and 1 s per signature).

Notes
-----
``pycc`` compiles the same Python function (``LazyKernel.py_func``) with the
same type signature Numba's just-in-time compile used, the callees resolved
from the same module globals, and the kernel's ``error_model``; the code is
generated for this machine's CPU (as Numba's is), and the manifest's ``cpu`` key
(a hash of ``/proc/cpuinfo``'s model and flags) makes the library unused on
another (a generic CPU where that cannot be read). Only the kernels of the
clawlike packages are exported: the library is keyed by their sources. Kernels with
options the export cannot reproduce (anything besides ``cache``,
``error_model``, ``inline`` and ``boundscheck``), and signatures with types
other than arrays, booleans, integers and floats, are left to Numba.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import shutil
import sys
import tempfile
import time
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from clawlike.ahead.library import (
    LIBRARY_FORMAT,
    environment_key,
    kernel_name,
    library_directory,
    reset,
)
from clawlike.errors import ClawlikeInputError
from clawlike.jit import (
    KERNEL_PACKAGES,
    LazyKernel,
    all_kernels,
    compile_all,
    import_numba,
    kernel_cache_directory,
)

__all__ = ["BuildReport", "Export", "build_library", "exports_of", "type_code"]

#: Kernel options the export reproduces (``inline`` acts on callers, ``cache`` on disk).
REPRODUCIBLE_OPTIONS = frozenset({"cache", "error_model", "inline", "boundscheck"})


@dataclass(frozen=True)
class Export:
    """One kernel signature to export.

    Attributes
    ----------
    kernel : LazyKernel
    codes : tuple of str
        The argument codes (:func:`clawlike.ahead.library.argument_code`).
    signature : numba signature
        Return type and argument types.
    error_model : str
        ``"python"`` or ``"numpy"``.
    """

    kernel: LazyKernel
    codes: tuple[str, ...]
    signature: Any
    error_model: str


@dataclass(frozen=True)
class BuildReport:
    """What :func:`build_library` built.

    Attributes
    ----------
    directory : Path
        The library (``manifest.json`` and the extension modules).
    kernels, signatures : int
        Kernels and signatures exported.
    skipped : tuple of str
        Kernels (``module:qualname``) left to Numba, each with the reason.
    seconds : float
        Wall time of the build, the runs included.
    driven : tuple of str
        The problems whose runs took the compiled step driver (Numba compiles it, so
        the library does not spare them Numba).
    """

    directory: Path
    kernels: int
    signatures: int
    skipped: tuple[str, ...] = field(default=())
    seconds: float = 0.0
    driven: tuple[str, ...] = field(default=())


def type_code(numba_type) -> str | None:
    """The argument code of a Numba type (what :func:`argument_code` gives its values).

    Examples
    --------
    >>> from numba import types
    >>> type_code(types.Array(types.float64, 2, "F"))
    'f8/2/F/w'
    >>> type_code(types.boolean), type_code(types.int64), type_code(types.float64)
    ('b1', 'i8', 'f8')
    >>> type_code(types.UniTuple(types.float64, 2)) is None
    True
    """
    from numba.core import types
    from numba.np.numpy_support import as_dtype

    if isinstance(numba_type, types.Array):
        if not isinstance(numba_type.dtype, types.Boolean | types.Integer | types.Float):
            return None
        code = (f"{as_dtype(numba_type.dtype).str[1:]}/{numba_type.ndim}/{numba_type.layout}/"
                f"{'w' if numba_type.mutable else 'r'}")
        return code if numba_type.aligned else code + "u"
    if isinstance(numba_type, types.Boolean):
        return "b1"
    if isinstance(numba_type, types.Integer | types.Float):
        return as_dtype(numba_type).str[1:]
    return None


def exports_of(kernels: Iterable[LazyKernel]) -> tuple[list[Export], list[str]]:
    """The signatures Numba holds for ``kernels``, and the kernels left out (with why)."""
    exports, skipped = [], []
    for kernel in kernels:
        if kernel.dispatcher is None or not kernel.dispatcher.signatures:
            continue
        name = kernel_name(kernel.py_func)
        if not kernel.py_func.__module__.startswith(tuple(f"{package}." for package in
                                                          KERNEL_PACKAGES)):
            # the library is keyed by the clawlike sources only: a kernel of a problem file
            # or a plugin, edited later, would keep its old code
            skipped.append(f"{name}: not a clawlike kernel")
            continue
        extra = set(kernel.options) - REPRODUCIBLE_OPTIONS
        if extra or kernel.options.get("boundscheck"):
            skipped.append(f"{name}: options {sorted(extra) or ['boundscheck']}")
            continue
        for args in kernel.dispatcher.signatures:
            codes = tuple(type_code(arg) for arg in args)
            if None in codes:
                skipped.append(f"{name}{tuple(str(arg) for arg in args)}: argument types")
                continue
            result = kernel.dispatcher.overloads[args].signature.return_type
            exports.append(Export(kernel, codes, result(*args),
                                  kernel.options.get("error_model", "python")))
    return exports, skipped


def build_library(problems: Sequence[str], *, runs: Callable[[str], bool] | None = None,
                  values: dict[str, Any] | None = None,
                  log: Callable[[str], None] = lambda line: None) -> BuildReport:
    """Run ``problems`` through Numba and export the kernels they called.

    Parameters
    ----------
    problems : sequence of str
        Registered problem names; each runs once at its defaults (no file).
    runs : callable, optional
        ``runs(name)`` runs a problem and returns whether it took the compiled step driver
        (default: the problem at its defaults, updated with ``values``).
    values : dict, optional
        Parameters and settings for every problem's run (``clawlike ahead --set``).
    log : callable
        Receives one line per step of the build.

    Returns
    -------
    BuildReport

    Raises
    ------
    ClawlikeInputError
        If Numba's ``pycc`` or its toolchain (setuptools) is missing, or the
        kernel cache cannot be written.
    """
    start = time.perf_counter()
    cache = kernel_cache_directory()
    if cache is None:
        raise ClawlikeInputError("the kernel cache directory cannot be written "
                                 "(set CLAWLIKE_CACHE_DIR)")
    _require_pycc()
    import_numba()
    compile_all()
    run = runs or (lambda name: _run(name, values or {}))
    driven = []
    with _numba_only():
        for name in problems:
            log(f"running {name} through Numba to see its kernels")
            if run(name):
                driven.append(name)
            compile_all()  # kernels of modules the run imported
    exports, skipped = exports_of(all_kernels())
    target = library_directory(cache)
    digest = hashlib.sha1(f"{cache.name}{time.time_ns()}".encode()).hexdigest()[:10]
    scratch = Path(tempfile.mkdtemp(dir=cache, prefix="ahead-build-"))
    try:
        with _environment({QUIET: "1"}):
            manifest = _compile_modules(exports, scratch, f"clawlike_ahead_{digest}", log)
        manifest["problems"] = list(problems)
        (scratch / "manifest.json").write_text(json.dumps(manifest, indent=1))
        _replace_directory(scratch, target)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)  # left only if the build failed
    reset()
    return BuildReport(target, len({export.kernel for export in exports}), len(exports),
                       tuple(skipped), time.perf_counter() - start, tuple(driven))


def _numba_only():
    """Every kernel through Numba (none from an earlier library) while the runs are seen."""
    from clawlike.ahead.library import SWITCH

    return _environment({SWITCH: "0", QUIET: "1"})


#: No "compiling kernels once" line: a build says what it compiles.
QUIET = "CLAWLIKE_QUIET_COMPILE"


@contextlib.contextmanager
def _environment(settings: dict[str, str]):
    """``os.environ`` with ``settings`` for the block, as it was after."""
    import os

    before = {name: os.environ.get(name) for name in settings}
    os.environ.update(settings)
    try:
        yield
    finally:
        for name, value in before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _run(name: str, values: dict[str, Any]) -> bool:
    """Run a problem (no file); whether it took the compiled step driver."""
    from clawlike.api import simulation

    sim = simulation(name, **values)
    sim.run()
    return getattr(sim, "_compiled_stepper", None) is not None


def _require_pycc() -> None:
    """Numba's pycc, setuptools and a working C compiler, or a ClawlikeInputError."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import numba.pycc  # noqa: F401
            import setuptools  # noqa: F401
            from numba.pycc.platform import external_compiler_works
    except ImportError as error:
        raise ClawlikeInputError(f"building kernels ahead of time needs Numba's pycc and "
                                 f"setuptools: {error}") from None
    if not external_compiler_works():
        raise ClawlikeInputError("building kernels ahead of time needs a working C compiler "
                                 "(cc, or the one CC names)")


def _compile_modules(exports: list[Export], scratch: Path, prefix: str,
                     log: Callable[[str], None]) -> dict:
    """One extension module per error model in ``scratch``; the manifest describing them."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from numba.pycc import CC
    manifest: dict[str, Any] = {"format": LIBRARY_FORMAT, "environment": environment_key(),
                                "modules": {}, "kernels": {}}
    for model in sorted({export.error_model for export in exports}):
        module_name = f"{prefix}_{model}"
        chosen = [export for export in exports if export.error_model == model]
        log(f"compiling {len(chosen)} signatures ({model} error model)")
        compiler = CC(module_name)
        compiler.output_dir = str(scratch)
        for number, export in enumerate(chosen):
            symbol = f"k{number}"
            compiler.export(symbol, export.signature)(export.kernel.py_func)
            manifest["kernels"].setdefault(kernel_name(export.kernel.py_func), []).append(
                {"module": module_name, "symbol": symbol, "codes": list(export.codes)})
        if environment_key()["cpu"]:
            compiler.target_cpu = "host"  # the manifest's cpu key confines it to this CPU
        with _pycc_error_model(model), contextlib.redirect_stdout(sys.stderr):
            compiler.compile()
        path = next(scratch.glob(f"{module_name}.*"))
        manifest["modules"][module_name] = {
            "file": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    return manifest


@contextlib.contextmanager
def _pycc_error_model(model: str):
    """Make ``pycc`` compile with ``error_model=model`` (it builds its flags from
    ``numba.pycc.compiler.Flags()``, whose default is ``"python"``)."""
    from numba.core.compiler import Flags
    from numba.pycc import compiler

    def flags() -> Flags:
        made = Flags()
        made.error_model = model
        return made

    compiler.Flags = flags
    try:
        yield
    finally:
        compiler.Flags = Flags


def _replace_directory(built: Path, target: Path) -> None:
    """Rename the directory ``built`` to ``target`` (the old library moved aside first, then
    removed): a reader sees the old library, none, or the new one, never a mix."""
    import os

    old = target.with_name(f"{target.name}-old-{os.getpid()}")
    for attempt in range(3):  # another build's library put there in between: this one wins
        with contextlib.suppress(FileNotFoundError):
            os.rename(target, old.with_name(f"{old.name}-{attempt}"))
        try:
            os.rename(built, target)
            break
        except OSError:
            continue
    for stale in target.parent.glob(f"{target.name}-old-*"):
        shutil.rmtree(stale, ignore_errors=True)
