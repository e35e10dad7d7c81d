"""The sweep itself: plan, skip what is done, run the rest, assemble, write."""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from clawlike.api import simulation
from clawlike.errors import ClawlikeInputError
from clawlike.io.metadata import sim_layout
from clawlike.io.plain import PlainDataset
from clawlike.progress import progress_bar
from clawlike.studies.sweep.dataset import assemble_plain, finished_sweep, write_dataset
from clawlike.studies.sweep.executors import dask, executor
from clawlike.studies.sweep.members import (
    NO_FIELDS,
    PROFILES,
    every_member_failed,
    member_file,
    member_json,
    members_path,
    now,
    prepare_output,
    write_atomic,
)
from clawlike.studies.sweep.plan import SweepPlan, make_plan

__all__ = ["decoded_counts", "run_sweep", "sweep"]


def sweep(
    problem: str,
    vary: Mapping[str, Any],
    values: Mapping[str, Any] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    output: str | Path | None = None,
    resume: bool = False,
    overwrite: bool = False,
    keep_members: bool = False,
    progress: bool = False,
    history: str = "",
    fields: Sequence[str] = (),
):
    """Run ``problem`` for every combination of the ``vary`` values; return an xarray.Dataset.

    Parameters
    ----------
    problem : str
        Registered problem name.
    vary : dict
        Parameter or setting name -> list of values, or a ``"start:stop:count"``
        / ``"v1,v2"`` string. Dimensions follow this order; members are the
        outer product (C order).
    values : dict, optional
        Fixed parameters and settings of every member (as ``--set``).
    workers : int, optional
        Processes (default ``os.cpu_count()``); 1 runs in this process. With
        ``scheduler="local"``, the number of dask workers.
    scheduler : str, optional
        ``"local"`` (a dask LocalCluster) or the address of a running dask
        scheduler; None uses a local process pool.
    output : str or Path, optional
        Write the CF-netCDF file here (and keep finished members in
        ``output + ".members/"`` while the sweep runs).
    resume : bool
        Skip the members of an interrupted sweep to ``output`` already done.
    overwrite : bool
        Replace an existing ``output`` (or discard an interrupted sweep).
    keep_members : bool
        Keep the member directory after the file is assembled.
    progress : bool
        Progress bar over members on stderr.
    history : str
        Command line for the ``history`` attribute.
    fields : sequence of str, optional
        Final fields stored per member (``h``, ``u``, ``b``, ``surface`` ... for
        shallow water; ``("none",)`` for none); default ``surface`` and ``b``
        for shallow water, else every state component.

    Returns
    -------
    xarray.Dataset
        Dimensions: the varied keys (and ``x`` for the profiles). Attributes
        ``members_computed`` and ``members_reused`` count this call's work. As
        ``xarray.open_dataset`` gives the file: integer counts (``steps`` ...) are
        integers, or floats with NaN for the failed members where a member failed.
        ``output`` is not written when every member failed.

    Examples
    --------
    >>> ds = sweep("dam-break", {"h_left": [2.0, 3.0]}, {"nx": 40, "t_final": 0.5})
    >>> ds.sizes["h_left"], ds["surface"].dims
    (2, ('h_left', 'x'))
    """
    result = run_sweep(problem, vary, values, workers=workers, scheduler=scheduler,
                       output=output, resume=resume, overwrite=overwrite,
                       keep_members=keep_members, progress=progress, history=history,
                       fields=fields)
    return decoded_counts(result.to_xarray()) if isinstance(result, PlainDataset) else result


def decoded_counts(ds):
    """``ds`` with each integer variable that holds its ``_FillValue`` (a failed member's
    count) as floats, NaN there, the fill moved to its encoding: as xarray decodes the file."""
    for name in list(ds.data_vars):
        variable = ds[name]
        fill = variable.attrs.get("_FillValue")
        if variable.dtype.kind in "iu" and fill is not None:
            masked = variable.where(variable != fill)
            masked.attrs = {k: v for k, v in variable.attrs.items() if k != "_FillValue"}
            masked.encoding = {**variable.encoding, "_FillValue": fill, "dtype": variable.dtype}
            ds[name] = masked
    return ds


def run_sweep(
    problem: str,
    vary: Mapping[str, Any],
    values: Mapping[str, Any] | None = None,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    output: str | Path | None = None,
    resume: bool = False,
    overwrite: bool = False,
    keep_members: bool = False,
    progress: bool = False,
    history: str = "",
    fields: Sequence[str] = (),
) -> Any:
    """:func:`sweep` without xarray: the dataset as a :class:`~clawlike.io.plain.PlainDataset`
    (an ``xarray.Dataset`` only when ``resume`` finds the sweep already finished).

    The ``clawlike sweep`` command's path: it writes and prints the result without
    importing xarray (about 0.7 s of its start-up). Parameters as :func:`sweep`'s.
    """
    plan = make_plan(problem, vary, values, fields)
    check_fields(plan)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise ClawlikeInputError(f"--workers must be at least 1, got {workers}")
    if scheduler:
        dask()  # fail before any work when dask is missing
    output = Path(output) if output is not None else None
    if output is None and resume:
        raise ClawlikeInputError("--resume needs -o OUT.nc")
    if output is not None and resume and not members_path(output).exists():
        finished = finished_sweep(plan, output)
        if finished is not None:
            return finished
    done = prepare_output(plan, output, resume, overwrite) if output else {}
    records = dict(done)
    tasks = [(flat, plan.member_values(flat)) for flat in range(plan.size) if flat not in done]
    directory = members_path(output) if output else None
    bar = _bar(plan, len(done), progress)
    stream = executor(plan, tasks, workers, scheduler)
    try:
        with contextlib.closing(stream) if hasattr(stream, "close") else contextlib.nullcontext():
            for flat, record in stream:
                records[flat] = record
                if directory is not None and not record.get("lost"):
                    write_atomic(member_file(directory, flat), member_json(record))
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    computed = len(records) - len(done)
    ds = assemble_plain(plan, records, history or _python_history(problem, vary, values))
    ds.attrs.update(members_computed=np.int32(computed), members_reused=np.int32(len(done)))
    if output is not None:
        if every_member_failed(record["error"] for record in records.values()):
            # nothing computed: no file; one this sweep wrote before (members lost with
            # a worker, run again by this resume) holds no result either
            if resume and done:
                output.unlink(missing_ok=True)
            if not keep_members:
                shutil.rmtree(directory, ignore_errors=True)
            return ds
        write_dataset(ds, output)
        lost = any(record.get("lost") for record in records.values())
        if not keep_members and not lost:  # members lost with a worker: --resume reruns them
            shutil.rmtree(directory, ignore_errors=True)
    return ds


def _python_history(problem: str, vary: Mapping[str, Any], values: Any) -> str:
    return (
        f"{now()}: clawlike.sweep.sweep({problem!r}, vary={dict(vary)!r}, "
        f"values={dict(values or {})!r})"
    )


def _bar(plan: SweepPlan, initial: int, enabled: bool):
    return progress_bar(plan.size, enabled, initial=initial, unit="member",
                        desc=f"sweep {plan.problem}")


def check_fields(plan: SweepPlan) -> None:
    """Refuse, before any run, a ``fields`` name the problem does not write, or a varied
    name that is also the name of a stored profile (the two would share one variable)."""
    if plan.fields == NO_FIELDS:
        return
    try:
        sim = simulation(plan.problem, **plan.member_values(0))
    except Exception:  # noqa: BLE001 -- a bad member reports itself when it runs
        return
    known = [name for name, *_ in sim_layout(sim).fields]
    unknown = [name for name in plan.fields if name not in known]
    if unknown:
        raise ClawlikeInputError(f"--fields {','.join(unknown)}: {plan.problem} writes "
                                 f"{', '.join(known)} (or none)")
    stored = list(plan.fields) or [n for n in PROFILES if n in known] or list(sim.rp.components)
    shared = [name for name in plan.names if name in stored]
    if shared:
        others = ",".join(n for n in stored if n not in shared) or "none"
        raise ClawlikeInputError(
            f"--vary {shared[0]}: the sweep also stores the final profile {shared[0]!r}, "
            f"and the two cannot share one variable; store other fields (e.g. --fields "
            f"{others})")
