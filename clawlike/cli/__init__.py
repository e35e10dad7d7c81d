"""The clawlike command line (``clawlike COMMAND ...``).

One module per group of subcommands: :mod:`~clawlike.cli.inspect` (``list``,
``show``, ``info``), :mod:`~clawlike.cli.run` (``run``), :mod:`~clawlike.cli.plot`
(``plot``); the studies' subcommands (``convergence``, ``sweep``, ``scaling``,
``bench``) are defined beside their studies (:data:`EXTRA_COMMANDS`) and loaded
only to run them, so ``clawlike --help`` imports little.

User mistakes exit with status 2 and a one-line message (never a traceback);
a run that goes non-finite exits with status 3 after keeping the frames
written so far.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import os
import sys
from collections.abc import Sequence

from clawlike.cli.inspect import add_info_parser, add_list_parser, add_show_parser
from clawlike.cli.plot import add_plot_parser, parse_times
from clawlike.cli.run import add_run_parser, override, run_values
from clawlike.cli.summary import print_summary
from clawlike.errors import ClawlikeInputError, RunFailedError
from clawlike.provenance import __version__

__all__ = ["main", "console_main", "build_parser", "EXTRA_COMMANDS", "override", "run_values",
           "print_summary", "parse_times"]

EXIT_USAGE = 2
EXIT_RUN_FAILED = 3
#: Exit status when the reader of stdout went away (``clawlike show X | head``): 128 + SIGPIPE.
EXIT_BROKEN_PIPE = 141
#: One-line description of the program (``clawlike --help``), plain text.
DESCRIPTION = ("clawlike: 1D hyperbolic problems in wave-propagation form (Clawpack style) - "
               "run, inspect and plot them.")
#: The built-in subcommands' parser builders, in the order ``--help`` lists them.
BUILT_IN_COMMANDS = (add_list_parser, add_show_parser, add_run_parser, add_info_parser,
                     add_plot_parser)
#: Subcommands defined in their own modules, each with ``add_parser(subparsers, name)``,
#: and their one-line help.
EXTRA_COMMANDS: dict[str, tuple[str, str]] = {
    "convergence": ("clawlike.studies.convergence", "grid convergence and work-precision study"),
    "bench": ("clawlike.studies.bench", "speed of a problem: compiled vs plain-NumPy kernels"),
    "sweep": ("clawlike.studies.sweep", "run a problem over the outer product of parameter values"),
    "scaling": ("clawlike.studies.scaling_command",
                "aspect-ratio scaling study with power-law fits"),
    "ahead": ("clawlike.ahead.command",
              "compile the kernels of some runs ahead of time (they start sooner)"),
}


class _Parser(argparse.ArgumentParser):
    """argparse that raises instead of printing usage and exiting."""

    def error(self, message: str):  # noqa: D401
        raise ClawlikeInputError(message)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser; only ``command``'s study module is imported to build it."""
    parser = _Parser(prog="clawlike", description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"clawlike {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser,
                                metavar="COMMAND")
    for add in BUILT_IN_COMMANDS:
        add(sub)
    for name, (module, summary) in EXTRA_COMMANDS.items():
        if name == command:
            __import__(module, fromlist=["add_parser"]).add_parser(sub, name)
        else:  # listed in --help; its module (xarray, matplotlib, ...) loads only to run it
            sub.add_parser(name, help=summary, add_help=False)
    return parser


def _command_of(argv: Sequence[str]) -> str | None:
    """The subcommand named in ``argv`` (its first word that is not an option)."""
    return next((word for word in argv if not word.startswith("-")), None)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``clawlike`` console script."""
    try:
        argv = list(sys.argv[1:] if argv is None else argv)
        args = build_parser(_command_of(argv)).parse_args(argv)
        args.argv = argv
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, inside the handler below
        return status
    except BrokenPipeError:
        return _reader_gone()
    except ClawlikeInputError as exc:
        print(f"clawlike: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except RunFailedError as exc:
        print(f"clawlike: run failed: {exc}", file=sys.stderr)
        return EXIT_RUN_FAILED
    except KeyboardInterrupt:
        print("clawlike: interrupted", file=sys.stderr)
        return 130


def console_main() -> int:
    """The ``clawlike`` console script: :func:`main`, then a quick exit of the interpreter.

    Before the interpreter exits, every object alive is moved out of the garbage
    collector's reach (``gc.freeze``). The interpreter's shutdown then skips the
    collections that would traverse the whole heap of NumPy, Numba, xarray and dask
    objects only to free them as the process ends: about 0.5 s of every command on
    the machines of issue #11 (``clawlike run dam-break -o out.nc`` 1.3 -> 0.95 s).
    ``atexit`` handlers, finalizers and file closing run as before; only the cyclic
    garbage left at exit is not collected, which the end of the process frees anyway.
    :func:`main` itself (as tests and scripts call it) does not freeze anything.
    """
    status = main()
    gc.freeze()
    return status


def _reader_gone() -> int:
    """stdout's reader has gone (``| head``): stop quietly, as ``cat`` would."""
    with contextlib.suppress(OSError, ValueError):  # stdout may not be a real file
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the interpreter's last flush must not fail
        os.close(devnull)
    return EXIT_BROKEN_PIPE
