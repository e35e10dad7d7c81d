"""The sweep's CF-netCDF dataset: assembled from the member records, written, reread."""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from clawlike.api import configure
from clawlike.errors import ClawlikeInputError
from clawlike.grid import Grid
from clawlike.io.classic import write_classic
from clawlike.io.metadata import CONVENTIONS, attribute_value, field_metadata
from clawlike.io.plain import PlainDataset
from clawlike.provenance import __version__
from clawlike.registry import problems
from clawlike.settings import SETTING_HELP
from clawlike.studies.sweep.members import canonical, configuration_mismatch
from clawlike.studies.sweep.plan import SweepPlan

__all__ = ["MACHINE_DEPENDENT", "SUMMARY_METADATA", "assemble", "assemble_plain", "equal_members",
           "finished_sweep", "write_dataset"]


#: Variables that depend on the machine and executor, not on the member's values.
MACHINE_DEPENDENT = ("wall_time_s", "ns_per_cell_step", "compile_time_s", "output_time_s")


#: units and long_name of the summary scalars clawlike's problems report.
SUMMARY_METADATA: dict[str, tuple[str, str]] = {
    "t_final_s": ("s", "simulated time reached (the run's end)"),
    "wall_time_s": ("s", "wall-clock time of the run (machine and executor dependent)"),
    "compile_time_s": ("s", "time spent compiling kernels or loading them from the cache"),
    "output_time_s": ("s", "time spent handing frames to the output writer (not in wall_time_s)"),
    "steps": ("1", "accepted time steps"),
    "rejected_steps": ("1", "rejected and retaken time steps"),
    "cells": ("1", "number of grid cells"),
    "dx_m": ("m", "cell width"),
    "ns_per_cell_step": ("ns", "wall time per cell and step (machine dependent)"),
    "runout_m": ("m", "run-out x_inf: final front position (h + b > 1e-4 m)"),
    "front_stop_time_s": ("s", "front stopping time t_xf"),
    "static_time_s": ("s", "time t_inf when all material is static (NaN: not before t_final)"),
    "back_height_m": ("m", "final total thickness h + b at the back wall, h_inf"),
    "wedge_time_s": ("s", "static-wedge removal time t_w (NaN: no wedge)"),
    "rain_time_s": ("s", "end of the rain t_r"),
    "min_h_m": ("m", "smallest flowing-layer thickness seen"),
    "mass_drift_max_rel": ("1", "largest relative mass drift during the run"),
    "mass_error_rel": ("1", "relative mass-budget error at the end"),
    "rained_m2": ("m2", "rained volume per unit width"),
    "clipped_m2": ("m2", "volume per unit width added by the positivity clip"),
    "front_position_m": ("m", "numerical front position"),
    "exact_front_position_m": ("m", "exact front position"),
    "l1_error_rel": ("1", "relative L1 error of h against the exact solution"),
}


_SUFFIX_UNITS = (("_m2", "m2"), ("_m", "m"), ("_s", "s"), ("_rel", "1"))


_SETTING_UNITS = {"dx": "m", "t_final": "s", "dt_max": "s", "dt_initial": "s"}


def write_dataset(ds, output: Path) -> None:
    """Write the sweep's dataset to ``output``: a temporary file, fsynced, then renamed.

    Written by :func:`clawlike.io.classic.write_classic` (what xarray's
    ``to_netcdf`` writes, in one define phase); coordinates and ``x_bnds``
    carry no ``_FillValue``.
    """
    tmp = output.with_name(output.name + ".tmp")
    write_classic(ds, tmp, no_fill=(*ds.coords, "x_bnds"))
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, output)


def finished_sweep(plan: SweepPlan, output: Path):
    """The dataset of a completed sweep of ``plan`` in ``output``, else None."""
    import xarray as xr

    try:
        with xr.open_dataset(output, engine="netcdf4") as ds:
            ds = ds.load()
    except (OSError, ValueError):
        return None
    stored = ds.attrs.get("sweep_configuration")
    stored = json.loads(stored) if stored is not None else None
    config = canonical(plan.configuration())
    if stored != config:
        raise ClawlikeInputError(configuration_mismatch(
            output, stored, config,
            f"{output} holds a different sweep; drop --resume and add --overwrite to replace it"))
    ds.attrs.update(members_computed=np.int32(0), members_reused=np.int32(plan.size))
    return ds


def _summary_metadata(key: str) -> tuple[str, str]:
    if key in SUMMARY_METADATA:
        return SUMMARY_METADATA[key]
    units = next((u for suffix, u in _SUFFIX_UNITS if key.endswith(suffix)), "1")
    return units, f"run summary {key.replace('_', ' ')}"


def _coordinate_attrs(problem_cls: type, name: str) -> dict[str, str]:
    rows = {row["name"]: row for row in problem_cls.describe_parameters()}
    if name in rows:
        units, long_name = rows[name]["units"], rows[name]["help"] or name
    else:
        units, long_name = _SETTING_UNITS.get(name, "1"), SETTING_HELP.get(name, name)
    attrs = {"long_name": long_name}
    if units:
        attrs["units"] = units
    return attrs


def _coordinate_values(values: Sequence[Any]) -> np.ndarray:
    if all(isinstance(v, bool) for v in values):
        return np.array([str(v).lower() for v in values], dtype=object)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.int32)
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values):
        return np.array(values, dtype=np.float64)
    return np.array([str(v) for v in values], dtype=object)


def _grids(records: Mapping[int, dict]) -> dict[int, Any]:
    return {flat: Grid(*r["grid"]) for flat, r in records.items() if r.get("grid")}


def _profile_variables(plan: SweepPlan, problem_cls: type, records: Mapping[int, dict]):
    """Profiles on the shared grid, or NaN-padded on each member's grid; and the x coords."""
    grids = _grids(records)
    names = list(dict.fromkeys(n for r in records.values() for n in r.get("profiles", {})))
    if not grids or not names:
        return {}, {}
    length = max(g.num_cells for g in grids.values())
    first = next(iter(grids.values()))
    shared = all(
        (g.lower, g.upper, g.num_cells) == (first.lower, first.upper, first.num_cells)
        for g in grids.values()
    )
    dims = (*plan.names, "x")
    data, coords = {}, {}
    for name in names:
        array = np.full((*plan.shape, length), np.nan)
        rows = array.reshape(plan.size, length)  # a view: member ``flat`` is row ``flat``
        for flat, record in records.items():
            profile = record.get("profiles", {}).get(name)
            if profile is not None:
                rows[flat, : len(profile)] = profile
        units, long_name, standard_name = field_metadata(name, problem_cls)
        attrs = {"units": units, "long_name": f"final {long_name}"}
        if standard_name:
            attrs["standard_name"] = standard_name
        if not shared:
            attrs["coordinates"] = "x_member"
        data[name] = (dims, array, attrs)
    x_attrs = {"long_name": "cell centre position along the channel", "units": "m"}
    if shared:
        edges = first.edges
        coords["x"] = ("x", np.array(first.centers), {**x_attrs, "bounds": "x_bnds"})
        data["x_bnds"] = (("x", "nv"), np.stack([edges[:-1], edges[1:]], axis=1), {"units": "m"})
    else:
        centres = np.full((*plan.shape, length), np.nan)
        rows = centres.reshape(plan.size, length)
        for flat, grid in grids.items():
            rows[flat, : grid.num_cells] = grid.centers
        data["x_member"] = (
            dims,
            centres,
            {**x_attrs, "comment": "each member's own grid, padded with NaN to the longest"},
        )
    return data, coords


#: Stored in an integer count (steps, cells ...) for a member that failed.
MISSING_COUNT = -1


def _summary_variable(plan: SweepPlan, records: Mapping[int, dict], key: str):
    """One summary scalar over the members: float64 (NaN where missing), or int32 for counts.

    A key whose every value is an integer (steps, rejected_steps, cells) is
    stored as int32; a failed member holds -1 there, declared as ``_FillValue``
    (so a CF reader that applies it shows NaN).
    """
    found = [r.get("summary", {}).get(key) for r in records.values()]
    present = [v for v in found if v is not None]
    integer = bool(present) and all(isinstance(v, int) and not isinstance(v, bool)
                                    for v in present)
    array = np.full(plan.shape, MISSING_COUNT if integer else np.nan,
                    dtype=np.int32 if integer else np.float64)
    flat_view = array.reshape(-1)  # C order: member ``flat`` is element ``flat``
    for flat, record in records.items():
        value = record.get("summary", {}).get(key)
        if value is not None:
            flat_view[flat] = value
    units, long_name = _summary_metadata(key)
    attrs = {"units": units, "long_name": long_name}
    if integer and (array == MISSING_COUNT).any():
        attrs["_FillValue"] = np.int32(MISSING_COUNT)
    return (plan.names, array, attrs)


def assemble(plan: SweepPlan, records: Mapping[int, dict], history: str = ""):
    """The sweep's :class:`xarray.Dataset` from its member records (missing ones: NaN)."""
    return assemble_plain(plan, records, history).to_xarray()


def assemble_plain(plan: SweepPlan, records: Mapping[int, dict],
                   history: str = "") -> PlainDataset:
    """:func:`assemble`'s dataset without xarray: a :class:`~clawlike.io.plain.PlainDataset`
    (what the ``clawlike sweep`` command writes and prints, without importing xarray)."""
    cls = problems.get(plan.problem)
    coords = {
        name: (name, _coordinate_values(values), _coordinate_attrs(cls, name))
        for name, values in zip(plan.names, plan.values, strict=True)
    }
    data: dict[str, Any] = {}
    keys = list(dict.fromkeys(k for r in records.values() for k in r.get("summary", {})))
    for key in keys:
        if key in plan.names:
            continue
        data[key] = _summary_variable(plan, records, key)
    error = np.full(plan.shape, "not run", dtype=object)
    error_view = error.reshape(-1)
    for flat, record in records.items():
        error_view[flat] = record.get("error", "")
    data["error"] = (
        plan.names,
        error,
        {"long_name": "error message of a failed member (empty: the member succeeded)"},
    )
    profiles, x_coords = _profile_variables(plan, cls, records)
    data.update(profiles)
    coords.update(x_coords)
    # xarray's order: the data variables (x_bnds among them), then the coordinates
    names = [*coords, *(["x_bnds"] if "x_bnds" in data else [])]
    return PlainDataset({**data, **coords}, coords=names,
                        attrs=_attributes(plan, cls, records, history))


def _attributes(plan: SweepPlan, cls: type, records: Mapping[int, dict], history: str):
    failed = sum(1 for r in records.values() if r.get("error"))
    attrs: dict[str, Any] = {
        "Conventions": CONVENTIONS,
        "title": f"clawlike sweep of {plan.problem} over {', '.join(plan.names)}",
        "source": f"clawlike {__version__}",
        "history": history,
        "references": cls.references or "",
        "comment": (
            "one independent run per combination of the varied values (outer "
            "product); a member's numbers do not depend on the executor, except "
            "wall_time_s and ns_per_cell_step"
        ),
        "problem": plan.problem,
        "sweep_dimensions": " ".join(plan.names),
        "sweep_vary": "; ".join(
            f"{n}={','.join(map(str, v))}" for n, v in zip(plan.names, plan.values, strict=True)
        ),
        "sweep_fixed": " ".join(f"{k}={v}" for k, v in plan.fixed.items()),
        "sweep_configuration": json.dumps(canonical(plan.configuration())),
        "members": np.int32(plan.size),
        "members_failed": np.int32(failed),
    }
    attrs.update({f"fixed_{k}": attribute_value(v) for k, v in plan.fixed.items()})
    base = {k: v for k, v in plan.fixed.items()}
    with contextlib.suppress(Exception):  # the defaults may not form a valid run alone
        problem, settings = configure(plan.problem, {**base, **plan.member(0)})
        attrs.update(
            {
                f"param_{k}": attribute_value(v)
                for k, v in problem.parameters().items()
                if k not in plan.names
            }
        )
        attrs.update(
            {
                f"setting_{k}": attribute_value(v)
                for k, v in settings.as_dict().items()
                if v is not None and k not in plan.names
            }
        )
    return attrs


def equal_members(first, second, ignore: Sequence[str] = MACHINE_DEPENDENT) -> bool:
    """True when two sweeps hold the same numbers (NaN equal to NaN), machine fields aside."""
    names = set(first.variables) - set(ignore)
    if names != set(second.variables) - set(ignore):
        return False
    for name in names:
        a, b = first[name].values, second[name].values
        if a.dtype.kind == "f" or b.dtype.kind == "f":
            if not np.array_equal(a, b, equal_nan=True):
                return False
        elif not np.array_equal(a, b):
            return False
    return True
