"""``clawlike sweep``: the command line of a sweep."""

from __future__ import annotations

import argparse
import json
import math
import shlex
import signal
import sys
from typing import Any

import numpy as np

from clawlike.api import load_config
from clawlike.errors import ClawlikeInputError, RunFailedError
from clawlike.io.plain import PlainDataset
from clawlike.io.signals import RunInterrupted, SignalGuard
from clawlike.parsing import PROBLEM_HELP, SET_HELP, parse_set, positive_int
from clawlike.studies.sweep.driver import decoded_counts, run_sweep
from clawlike.studies.sweep.members import (
    LOST_PREFIX,
    every_member_failed,
    members_path,
    now,
)
from clawlike.studies.sweep.plan import make_plan, parse_vary_options
from clawlike.studies.sweep.plots import (
    check_figure_sweep,
    member_values,
    plot_sweep,
    result_names,
)

__all__ = ["add_parser", "cmd_sweep", "run_options", "sweep_values"]


def _members(ds) -> tuple[list[str], Any]:
    """The sweep's dimensions and the index tuples of its members, in C order.

    ``ds`` is a :class:`~clawlike.io.plain.PlainDataset` or an ``xarray.Dataset``
    (a finished sweep read back by ``--resume``): only what both offer is used.
    """
    dims = list(ds["error"].dims)
    return dims, np.ndindex(*(ds.sizes[d] for d in dims))


def _scalar(values: np.ndarray, index: tuple[int, ...]) -> Any:
    value = values[index]
    return value.item() if hasattr(value, "item") else value


def _table(ds) -> str:
    dims, members = _members(ds)
    heads = result_names(ds)
    coordinates = [ds[d].values for d in dims]
    columns = [member_values(ds, h) for h in heads]
    errors = ds["error"].values
    rows = [[*dims, *heads, "error"]]
    for index in members:
        cells = [str(values[k]) for values, k in zip(coordinates, index, strict=True)]
        cells += [f"{values[index]:.6g}" for values in columns]
        cells.append(str(errors[index])[:60])
        rows.append(cells)
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    return "\n".join(
        "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows
    )


def _members_json(ds) -> str:
    dims, members = _members(ds)
    names = [n for n in ds.data_vars if ds[n].dims == tuple(dims)]
    coordinates = [ds[d].values for d in dims]
    counts = {n for n in names if _is_count(ds[n])}
    columns = {n: member_values(ds, n) if n in counts else ds[n].values for n in names}
    out = []
    for index in members:
        row = {d: _scalar(values, (k,)) for d, values, k in zip(dims, coordinates, index,
                                                                strict=True)}
        for n, values in columns.items():
            value = _scalar(values, index)
            missing = isinstance(value, float) and not math.isfinite(value)
            row[n] = None if missing else int(value) if n in counts else value
        out.append(row)
    return json.dumps(out)


def _is_count(variable) -> bool:
    """An integer count: stored as integers (a sweep just run), or decoded to floats from
    a file where a member failed (``--resume`` of a finished sweep)."""
    stored = getattr(variable, "encoding", {}).get("dtype")
    return variable.dtype.kind in "iu" or (stored is not None and np.dtype(stored).kind in "iu")


def sweep_values(args: argparse.Namespace) -> dict[str, Any]:
    """Fixed values: the --config file, then --set."""
    values: dict[str, Any] = {}
    if getattr(args, "config", None):
        values.update(load_config(args.config))
        named = values.pop("problem", None)
        if named is not None and named != args.problem:
            raise ClawlikeInputError(
                f"{args.config} is a scene of problem {named!r}, not {args.problem!r}"
            )
    values.update(parse_set(args.set))
    return values


def run_options(args: argparse.Namespace) -> dict[str, Any]:
    """Where and how the members run, from the options the many-run commands share
    (``--workers``, ``--scheduler``, ``-o``, ``--resume``, ``--overwrite``, ``--quiet``,
    ``--json``)."""
    return {"workers": args.workers, "scheduler": args.scheduler, "output": args.output,
            "resume": args.resume, "overwrite": args.overwrite,
            "progress": not (args.quiet or args.json)}


def cmd_sweep(args: argparse.Namespace) -> int:
    if not args.vary:
        raise ClawlikeInputError("sweep needs at least one --vary key=v1,v2,...")
    vary = parse_vary_options(args.vary)
    if args.figure:  # checked before the members run, not after them
        from clawlike.plotting import check_figure_path

        plan = make_plan(args.problem, vary, sweep_values(args))  # the values as converted
        check_figure_sweep(dict(zip(plan.names, plan.values, strict=True)))
        check_figure_path(args.figure, overwrite=args.overwrite)
    if args.quiet and not (args.output or args.json or args.figure):
        print("clawlike: --quiet without -o, --json or --figure: the sweep's results are "
              "shown nowhere and kept nowhere (only its exit status says how it went)",
              file=sys.stderr)
    history = f"{now()}: clawlike " + " ".join(shlex.quote(a) for a in args.argv)
    try:
        with SignalGuard():
            ds = run_sweep(args.problem, vary, sweep_values(args), **run_options(args),
                       keep_members=args.keep_members, history=history,
                       fields=_fields(args.fields))
    except RunInterrupted as exc:
        where = f" in {members_path(args.output)}" if args.output else ""
        print(
            f"clawlike: sweep interrupted by {signal.Signals(exc.signum).name}; finished "
            f"members are kept{where}: repeat the command with --resume",
            file=sys.stderr,
        )
        return exc.exit_status
    errors = [str(e) for e in ds["error"].values.ravel()]
    nothing_computed = every_member_failed(errors)
    if args.json:
        print(_members_json(ds))
    elif not args.quiet:
        where = f" -> {args.output}" if args.output and not nothing_computed else ""
        print(
            f"{args.problem}: {ds.attrs['members']} members ({ds.attrs['members_computed']} "
            f"run, {ds.attrs['members_reused']} resumed){where}"
        )
        print(_table(ds))
    failed = int(ds.attrs["members_failed"])
    if failed:
        first = next(e for e in errors if e)
        print(
            f"clawlike: {failed} of {ds.attrs['members']} members failed (first: {first})",
            file=sys.stderr,
        )
    if nothing_computed:  # a mistake in the command (status 2), else status 3
        message = "every member failed" + (f"; nothing is written to {args.output}"
                                            if args.output else "")
        if all(e.startswith(f"{ClawlikeInputError.__name__}:") for e in errors):
            raise ClawlikeInputError(message)
        raise RunFailedError(message)
    lost = sum(1 for e in errors if e.startswith(LOST_PREFIX))
    if lost and args.output:
        print(f"clawlike: {lost} members were lost with their worker; "
              f"{members_path(args.output)} is kept: repeat the command with --resume to "
              "run them again", file=sys.stderr)
    if args.figure:
        figure_ds = decoded_counts(ds.to_xarray()) if isinstance(ds, PlainDataset) else ds
        print(plot_sweep(figure_ds, args.figure, highlight=args.highlight), file=sys.stderr)
    return 0


def _fields(text: str | None) -> tuple[str, ...]:
    """``--fields h,u`` as a tuple (empty when not given)."""
    if text is None:
        return ()
    names = tuple(v.strip() for v in text.split(",") if v.strip())
    if not names:
        raise ClawlikeInputError("--fields expects a comma list of field names, or none")
    return names


def add_parser(subparsers, name: str) -> None:
    p = subparsers.add_parser(name, help="run a problem over the outer product of parameter values")
    p.add_argument("problem", metavar="PROBLEM", help=PROBLEM_HELP)
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="KEY=V1,V2,...|KEY=START:STOP:COUNT",
        help="values of one parameter or setting (repeatable: outer product)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help=SET_HELP,
    )
    p.add_argument("--config", metavar="SCENE.toml", help="TOML file of fixed values")
    p.add_argument("-o", "--output", metavar="SWEEP.nc", help="write the CF-netCDF file")
    p.add_argument(
        "--workers",
        type=positive_int,
        default=None,
        help="processes (default: CPU count; 1 = serial in this process)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS|local",
        help="run members on a dask.distributed scheduler (local: a LocalCluster "
        "of --workers processes)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="skip the members an interrupted sweep to -o already finished",
    )
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing output file or figure")
    p.add_argument(
        "--keep-members",
        action="store_true",
        help="keep SWEEP.nc.members/ (one JSON per member) after assembling",
    )
    p.add_argument("--json", action="store_true", help="print the members as a JSON list")
    p.add_argument("--fields", metavar="F1,F2,...|none",
                   help="final fields stored per member, e.g. h,u,b,surface (default: surface "
                        "and b for shallow water, else the state; none: no profiles)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    p.add_argument(
        "--figure", metavar="FIG.png", help="curves (one varied parameter) or a contour map (two)"
    )
    p.add_argument(
        "--highlight",
        type=float,
        default=None,
        help="with a map: draw the run-out contour of this value [m]",
    )
    p.set_defaults(func=cmd_sweep)
