"""``clawlike ahead``: compile the kernels of some runs ahead of time.

    clawlike ahead dam-break            # build for the dam break at its defaults
    clawlike ahead dam-break shallow-riemann sod
    clawlike ahead dam-break --set h_right=0 --set solver=hydrostatic-hll
    clawlike ahead --status             # what the library holds, if anything
    clawlike ahead --remove

Later runs whose every kernel call the library can take start without
importing Numba (:mod:`clawlike.ahead.library`); any other run uses Numba.
"""

from __future__ import annotations

import json
import shutil
import sys

from clawlike.errors import ClawlikeInputError

__all__ = ["add_parser", "cmd_ahead"]


def add_parser(subparsers, name: str) -> None:
    p = subparsers.add_parser(
        name, help="compile the kernels of some runs ahead of time (starts them faster)",
        description=("Run each PROBLEM once at its defaults (and --set) through Numba and "
                     "compile every kernel it called, for the types it called them with, into "
                     "a library in the kernel cache. Later runs whose kernel calls the library "
                     "can all take start without importing Numba (about 0.4 s sooner); other "
                     "runs use Numba as before. A build replaces the library: name every "
                     "problem it should serve. Each call of a compiled-ahead kernel costs about "
                     "1 us more than Numba's, so a long run (over about 50,000 steps) loses "
                     "what the start saved (CLAWLIKE_AHEAD=0 turns the library off). Needs a "
                     "C compiler and setuptools."))
    p.add_argument("problems", nargs="*", metavar="PROBLEM", help="problems to build for")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a parameter or run setting for every PROBLEM's run (repeatable), "
                        "e.g. solver=hlle: the library then serves runs like that one")
    p.add_argument("--status", action="store_true", help="show what the library holds")
    p.add_argument("--remove", action="store_true", help="delete the library")
    p.set_defaults(func=cmd_ahead)


def cmd_ahead(args) -> int:
    from clawlike.ahead.library import library_directory
    from clawlike.jit import kernel_cache_directory

    cache = kernel_cache_directory()
    if cache is None:
        raise ClawlikeInputError("the kernel cache directory cannot be written "
                                 "(set CLAWLIKE_CACHE_DIR)")
    directory = library_directory(cache)
    if args.status or args.remove:
        if args.problems:
            raise ClawlikeInputError("--status and --remove take no PROBLEM")
        if args.status and args.remove:
            raise ClawlikeInputError("--status or --remove, not both")
        if args.remove:
            if directory.exists():
                shutil.rmtree(directory, ignore_errors=True)
                print(f"removed {directory}")
            else:
                print(f"no library at {directory}")
            return 0
        return _print_status(directory)
    from clawlike.ahead.build import build_library
    from clawlike.registry import problems as registry

    names = args.problems
    if not names:
        raise ClawlikeInputError("name the problems to build for, e.g. `clawlike ahead "
                                 "dam-break` (or --status, --remove)")
    for name in names:
        registry.get(name)  # an unknown name fails here, before any compile
    from clawlike.parsing import parse_set

    before = _manifest(directory).get("problems")
    report = build_library(names, values=parse_set(args.set),
                           log=lambda line: print(f"clawlike ahead: {line}", file=sys.stderr,
                                                  flush=True))
    print(f"compiled {report.signatures} signatures of {report.kernels} kernels ahead of time "
          f"in {report.seconds:.1f} s -> {report.directory}")
    if before and sorted(before) != sorted(names):
        print(f"  (replaces the library built for {', '.join(before)})")
    for name in report.driven:
        print(f"  {name}: its runs take the compiled step driver, which Numba compiles, so "
              f"they still import Numba")
    for line in report.skipped:
        print(f"  left to Numba: {line}")
    return 0


def _manifest(directory) -> dict:
    try:
        manifest = json.loads((directory / "manifest.json").read_text())
    except (OSError, ValueError):
        return {}
    return manifest if isinstance(manifest, dict) else {}


def _print_status(directory) -> int:
    from clawlike.ahead.library import LIBRARY_FORMAT, enabled, environment_key

    manifest = _manifest(directory)
    if not manifest:
        print(f"no library at {directory} for these sources (an edit of any clawlike module "
              f"starts a new one; build one with `clawlike ahead PROBLEM`)")
        return 0
    usable = (manifest.get("format") == LIBRARY_FORMAT
              and manifest.get("environment") == environment_key())
    kernels = manifest.get("kernels", {})
    state = ("" if usable else " (stale: built for another Python, NumPy, Numba or CPU; unused)")
    if usable and not enabled():
        state = " (unused here: CLAWLIKE_AHEAD or a NUMBA_ debugging switch turns it off)"
    problems = ", ".join(manifest.get("problems") or []) or "?"
    print(f"{directory}: {sum(map(len, kernels.values()))} signatures of {len(kernels)} kernels, "
          f"built for {problems}{state}")
    for name in sorted(kernels):
        print(f"  {name} ({len(kernels[name])})")
    return 0
