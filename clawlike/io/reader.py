"""Reading clawlike files: checked opening, complete frames, datasets, descriptions."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from clawlike.errors import ClawlikeInputError
from clawlike.io.configuration import parse_configuration
from clawlike.io.metadata import json_ready
from clawlike.io.writer import state_crc
from clawlike.provenance import versions
from clawlike.settings import RunSettings

__all__ = ["complete_frames", "configuration_from_file", "describe_file", "describe_sweep",
           "is_sweep", "open_checked", "open_run", "open_sweep", "provenance_from_file",
           "read_checkpoints"]


@contextlib.contextmanager
def open_checked(path: str | Path) -> Iterator[Any]:
    """Open a clawlike netCDF file read-only; bad files raise ClawlikeInputError."""
    import netCDF4

    path = Path(path)
    if not path.exists():
        raise ClawlikeInputError(f"no such file: {path}")
    if path.is_dir():
        raise ClawlikeInputError(f"{path} is a directory, not a netCDF file")
    try:
        with open(path, "rb") as fh:
            magic = fh.read(8)
    except OSError as exc:
        raise ClawlikeInputError(f"cannot read {path}: {exc.strerror}") from None
    if not (magic[:3] == b"CDF" or magic.startswith(b"\x89HDF")):
        raise ClawlikeInputError(f"{path} is not a netCDF file")
    try:
        nc = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ClawlikeInputError(f"cannot read {path}: {exc} (damaged or truncated?)") from None
    try:
        if "configuration" not in nc.ncattrs() or not str(getattr(nc, "source", "")).startswith(
            "clawlike"
        ):
            if "sweep_configuration" in nc.ncattrs():
                raise ClawlikeInputError(
                    f"{path} is a clawlike sweep, not a run: open it with clawlike.open_sweep "
                    "(or xarray.open_dataset)"
                )
            raise ClawlikeInputError(f"{path} is a netCDF file but was not written by clawlike")
        nc.set_auto_mask(False)
        yield nc
    finally:
        nc.close()


def is_sweep(path: str | Path) -> bool:
    """True when ``path`` is a netCDF file written by ``clawlike sweep``."""
    import netCDF4

    try:
        with netCDF4.Dataset(path, "r") as nc:
            return "sweep_configuration" in nc.ncattrs()
    except (OSError, RuntimeError):
        return False


def open_sweep(path: str | Path):
    """Open a ``clawlike sweep`` file as an :class:`xarray.Dataset`, loaded into memory."""
    import xarray as xr

    if not is_sweep(path):
        with open_checked(path):  # names what the file is instead
            pass
        raise ClawlikeInputError(f"{path} is a clawlike run, not a sweep")
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def describe_sweep(path: str | Path, as_json: bool = False) -> str:
    """What ``clawlike info`` says of a sweep file: problem, varied and fixed values, members."""
    ds = open_sweep(path)
    attrs = ds.attrs
    dims = attrs.get("sweep_dimensions", "").split()
    info = {
        "file": str(path),
        "kind": "sweep",
        "title": attrs.get("title", ""),
        "problem": attrs.get("problem", ""),
        "varied": {d: ds[d].values.tolist() for d in dims if d in ds.coords},
        "fixed": attrs.get("sweep_fixed", ""),
        "members": int(attrs.get("members", 0)),
        "members_failed": int(attrs.get("members_failed", 0)),
        "variables": {name: {"units": var.attrs.get("units", ""),
                             "long_name": var.attrs.get("long_name", ""),
                             "dims": list(var.dims)} for name, var in ds.data_vars.items()},
        "history": attrs.get("history", ""),
    }
    if as_json:
        return json.dumps(json_ready(info), default=str, allow_nan=False)
    lines = [f"{info['file']}: {info['title']}",
             f"  problem    {info['problem']}",
             f"  members    {info['members']} ({info['members_failed']} failed)"]
    for name, values in info["varied"].items():
        shown = ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values)
        lines.append(f"  varied     {name} = {shown}")
    lines += [f"  fixed      {info['fixed'] or '-'}", "  variables"]
    lines += [f"    {name:<20} ({', '.join(m['dims'])}) [{m['units']}] {m['long_name']}"
              for name, m in info["variables"].items()]
    return "\n".join(lines)


def read_checkpoints(nc) -> list[dict | None]:
    """Parsed checkpoint of each record, None where the frame is incomplete."""
    try:
        raw = nc["checkpoint"][:]
    except (RuntimeError, OSError, IndexError):
        return []
    out: list[dict | None] = []
    for index in range(raw.shape[0]):
        text = raw[index].tobytes().rstrip(b"\x00").decode("utf-8", "replace")
        try:
            state = json.loads(text)
        except ValueError:
            state = None
        ok = isinstance(state, dict) and state.get("frame_index") == index + 1
        out.append(state if ok else None)
    return out


def complete_frames(nc) -> list[dict]:
    """Checkpoints (with q and aux) of the leading run of complete frames."""
    state_names = nc.getncattr("state_variables").split()
    aux_names = nc.getncattr("aux_variables").split()
    times = nc["time"][:]
    frames = []
    for index, state in enumerate(read_checkpoints(nc)):
        if state is None:
            break
        try:
            q = np.array([nc[name][index, :] for name in state_names], dtype=np.float64)
            aux = np.array([nc[name][index, :] for name in aux_names], dtype=np.float64)
        except (RuntimeError, OSError, IndexError):  # a record cut short by a kill
            break
        aux = aux.reshape(len(aux_names), q.shape[1])
        if state_crc(q, aux) != state["crc32"] or float(times[index]) != state["t"]:
            break
        frames.append({**state, "q": q, "aux": aux})
    return frames


def open_run(path: str | Path):
    """Open a clawlike file as a CF-decoded :class:`xarray.Dataset`, loaded into memory.

    ``time`` holds elapsed simulated seconds as floats (its ``units`` attribute
    keeps the CF epoch); every variable keeps ``units`` and ``long_name``.
    """
    import xarray as xr

    with open_checked(path):
        pass
    try:
        with xr.open_dataset(
            path, decode_times=False, decode_coords="all", drop_variables=["checkpoint"]
        ) as ds:
            ds = ds.load()
    except (OSError, ValueError) as exc:
        raise ClawlikeInputError(f"cannot read {path}: {exc}") from None
    for name in ds.variables:
        ds[name].encoding.pop("_FillValue", None)
    return ds



def provenance_from_file(path: str | Path) -> dict[str, str]:
    """The versions a clawlike file records (``clawlike``, ``numerics``, ``numpy``,
    ``numba``); a file older than this record gives only ``clawlike`` (from ``source``)."""
    with open_checked(path) as nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
    stored = {name: str(attrs[f"{name}_version"]) for name in versions()
              if f"{name}_version" in attrs}
    stored.setdefault("clawlike", str(attrs.get("source", "")).removeprefix("clawlike "))
    return stored


def configuration_from_file(path: str | Path) -> tuple[str, dict[str, Any]]:
    """``(problem_name, values)`` stored in a clawlike file, for :func:`clawlike.api.configure`."""
    with open_checked(path) as nc:
        data = parse_configuration(nc.getncattr("configuration"), str(path))
    settings = dict(data.get("settings", {}))
    if settings.get("output_times"):
        # the output times decide the end (files written before t_final had to agree
        # with them store the default t_final beside them)
        settings.pop("t_final", None)
    unset = {name: None for name in RunSettings.names() if name not in settings}
    return data["problem"], {**data.get("parameters", {}), **unset, **settings}


def describe_file(path: str | Path, as_json: bool = False) -> str:
    """A description of a clawlike file: problem, parameters, solver, frames, variables, summary.

    A sweep file is described by :func:`describe_sweep`.
    """
    if Path(path).is_file() and is_sweep(path):
        return describe_sweep(path, as_json)
    with open_checked(path) as nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
        times = nc["time"][:]
        config = parse_configuration(attrs["configuration"], str(path))
        variables = {
            name: {
                "units": getattr(var, "units", ""),
                "long_name": getattr(var, "long_name", ""),
                "dims": list(var.dimensions),
            }
            for name, var in nc.variables.items()
            if name not in ("time", "x", "x_bnds", "checkpoint")
        }
        complete = len(read_checkpoints(nc)) and all(s is not None for s in read_checkpoints(nc))
        num_cells = len(nc.dimensions["x"])
    summary = json.loads(attrs["summary"]) if "summary" in attrs else None
    info = {
        "file": str(path),
        "problem": config["problem"],
        "title": attrs.get("title", ""),
        "solver": attrs.get("solver", ""),
        "boundaries": [attrs.get("boundary_lower", ""), attrs.get("boundary_upper", "")],
        "parameters": config.get("parameters", {}),
        "settings": config.get("settings", {}),
        "frames": int(times.size),
        "cells": num_cells,
        "time_range_s": [float(times[0]), float(times[-1])] if times.size else [],
        "variables": variables,
        "complete": bool(complete and summary is not None),
        "history": attrs.get("history", ""),
        "summary": summary,
    }
    if as_json:
        return json.dumps(json_ready(info), default=str, allow_nan=False)
    return _describe_text(info)


def _describe_text(info: dict[str, Any]) -> str:
    def fmt(value: Any) -> str:
        return f"{value:.6g}" if isinstance(value, float) else str(value)

    span = info["time_range_s"]
    lines = [
        f"{info['file']}: {info['title']}",
        f"  problem    {info['problem']}",
        f"  solver     {info['solver']}",
        f"  boundaries lower {info['boundaries'][0] or '?'}, upper {info['boundaries'][1] or '?'}",
        f"  frames     {info['frames']}"
        + (f"  t = {span[0]:.6g} .. {span[1]:.6g} s" if span else ""),
        f"  cells      {info['cells']}",
        "  status     " + ("complete" if info["complete"] else "incomplete (partial run)"),
        "  parameters " + ", ".join(f"{k}={fmt(v)}" for k, v in info["parameters"].items()),
        "  settings   " + ", ".join(f"{k}={fmt(v)}" for k, v in info["settings"].items()),
        "  variables",
    ]
    for name, meta in info["variables"].items():
        lines.append(
            f"    {name:<16} ({', '.join(meta['dims'])}) [{meta['units']}] {meta['long_name']}"
        )
    if info["summary"]:
        lines.append("  summary")
        width = max(len(k) for k in info["summary"])
        lines += [f"    {k:<{width}}  {fmt(v)}" for k, v in info["summary"].items()]
    return "\n".join(lines)
