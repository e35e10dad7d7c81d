"""Parameter sweeps (``clawlike sweep``): the outer product of varied values, one run each.

A sweep runs one *member* per combination of the ``--vary`` lists and gathers
them into one CF-netCDF file whose coordinates are the varied parameters and
whose variables are the numeric scalars of every member's run summary plus its
final profiles (``surface`` = h + b and ``b`` for shallow-water problems).

Executors
---------
- ``workers=1``: members run one after the other in this process;
- ``workers=N`` (default ``os.cpu_count()``): a local process pool of N
  workers, each reused for many members (forked from this process on Linux, so
  the compiled kernels already loaded here need no reloading);
- ``scheduler="local"``: a dask ``LocalCluster`` of ``workers`` single-threaded
  processes; ``scheduler="tcp://host:port"``: a running dask.distributed
  scheduler (its workers need clawlike installed).

A member's numbers do not depend on the executor: each member is the same
function of its values, ``clawlike.api.run(problem, **values)``, and gives the
numbers ``clawlike run PROBLEM --set ...`` gives with the same values (only
``wall_time_s`` and ``ns_per_cell_step`` depend on the machine).

Robustness
----------
A member that raises (``ClawlikeInputError``, ``NonFiniteStateError``, any
exception) is recorded with NaN values and its message in the string variable
``error``; the others complete. With an output file, each finished member is
written at once to ``OUT.nc.members/member-NNNNN.json`` (written to a
temporary name, then renamed, so a kill never leaves a half-written member)
and ``--resume`` skips the members found there. The final file is assembled
when every member is done, written to ``OUT.nc.tmp`` and renamed to
``OUT.nc``; the sidecar directory is then removed (kept with
``keep_members``). A member lost with its worker (a crash of the process, not
an exception of the run) is reported in ``error`` but not stored, so
``--resume`` runs it again.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import json
import math
import multiprocessing
import os
import shlex
import shutil
import signal
import socket
import sys
import threading
import typing
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from clawlike import __version__
from clawlike.errors import ClawlikeInputError
from clawlike.output import (
    CONVENTIONS,
    FILE_FORMAT,
    RunInterrupted,
    _attribute_value,
    _field_metadata,
    _SignalGuard,
)

__all__ = [
    "sweep",
    "parse_vary",
    "run_member",
    "plot_map",
    "plot_sweep",
    "add_parser",
    "members_path",
]

MEMBERS_SUFFIX = ".members"
CONFIG_NAME = "sweep.json"
#: Variables that depend on the machine and executor, not on the member's values.
MACHINE_DEPENDENT = ("wall_time_s", "ns_per_cell_step")
#: Profiles stored for shallow-water problems (else every state component).
PROFILES = ("surface", "b")
DASK_HINT = 'the dask scheduler needs dask.distributed: pip install "clawlike[dask]"'

#: units and long_name of the summary scalars clawlike's problems report.
SUMMARY_METADATA: dict[str, tuple[str, str]] = {
    "t_final_s": ("s", "simulated time reached (the run's end)"),
    "wall_time_s": ("s", "wall-clock time of the run (machine and executor dependent)"),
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


# -- what to vary ----------------------------------------------------------------------------
def parse_vary(spec: str) -> tuple[str, list[Any]]:
    """Parse ``key=v1,v2,...`` or ``key=start:stop:count`` (``count`` evenly spaced values).

    Range values are rounded to 12 significant digits, so ``0.1:0.9:5`` gives
    0.3 rather than 0.30000000000000004. Values stay strings in a list (the
    problem's types convert them later).

    Examples
    --------
    >>> parse_vary("a=3,5,7")
    ('a', ['3', '5', '7'])
    >>> parse_vary("mu=0.1:0.9:5")
    ('mu', [0.1, 0.3, 0.5, 0.7, 0.9])
    """
    key, sep, text = spec.partition("=")
    key, text = key.strip(), text.strip()
    if not sep or not key:
        raise ClawlikeInputError(
            f"--vary expects key=v1,v2,... or key=start:stop:count, got {spec!r}"
        )
    return key, _parse_values(key, text)


def _parse_values(key: str, text: str) -> list[Any]:
    if ":" in text:
        parts = [p.strip() for p in text.split(":")]
        if len(parts) != 3:
            raise ClawlikeInputError(f"--vary {key}: a range is start:stop:count, got {text!r}")
        try:
            start, stop = float(parts[0]), float(parts[1])
            count = int(parts[2])
        except ValueError:
            raise ClawlikeInputError(
                f"--vary {key}: a range is start:stop:count (numbers, integer count), got {text!r}"
            ) from None
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ClawlikeInputError(f"--vary {key}: range ends must be finite, got {text!r}")
        if count < 1:
            raise ClawlikeInputError(f"--vary {key}: count must be at least 1, got {count}")
        return [float(f"{v:.12g}") for v in np.linspace(start, stop, count)]
    items = [v.strip() for v in text.split(",")]
    if not any(items):
        raise ClawlikeInputError(f"--vary {key}: empty list of values")
    if not all(items):
        raise ClawlikeInputError(f"--vary {key}: empty value in {text!r}")
    return items


def _value_types(problem_cls: type) -> dict[str, type]:
    """Python type of every parameter and run setting (for converting command-line text)."""
    from clawlike.settings import RunSettings

    kinds: dict[str, type] = {}
    for f in fields(RunSettings):
        kinds[f.name] = {"int": int, "float": float, "str": str}.get(
            str(f.type).split(" |")[0], object
        )
    hints = typing.get_type_hints(problem_cls)
    for f in fields(problem_cls):
        kind = hints.get(f.name, object)
        kinds[f.name] = kind if isinstance(kind, type) else object
    return kinds


def _coerce(kinds: Mapping[str, type], key: str, value: Any) -> Any:
    from clawlike.problem import coerce_value

    value = coerce_value(key, value, kinds.get(key, object))
    return value.item() if hasattr(value, "item") else value


@dataclass(frozen=True)
class SweepPlan:
    """The members of a sweep: names and values of the varied keys, and the fixed values."""

    problem: str
    names: tuple[str, ...]
    values: tuple[tuple[Any, ...], ...]
    fixed: dict[str, Any]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def member(self, flat: int) -> dict[str, Any]:
        """Varied values of member ``flat`` (C order over the varied keys)."""
        index = np.unravel_index(flat, self.shape)
        return {n: v[i] for n, v, i in zip(self.names, self.values, index, strict=True)}

    def member_values(self, flat: int) -> dict[str, Any]:
        """Every value member ``flat`` runs with: the fixed ones and its varied ones."""
        return {**self.fixed, **self.member(flat)}

    def configuration(self) -> dict[str, Any]:
        """JSON-able description, compared on ``--resume``."""
        return {
            "problem": self.problem,
            "vary": dict(zip(self.names, map(list, self.values), strict=True)),
            "fixed": self.fixed,
            "clawlike": __version__,
        }


def make_plan(
    problem: str,
    vary: Mapping[str, Any],
    values: Mapping[str, Any] | None = None,
) -> SweepPlan:
    """Check and convert the varied and fixed values of a sweep of ``problem``."""
    from clawlike.api import split_values
    from clawlike.registry import problems

    cls = problems.get(problem)
    if not vary:
        raise ClawlikeInputError("a sweep needs at least one --vary key=values")
    values = dict(values or {})
    kinds = _value_types(cls)
    split_values(cls, values)  # unknown fixed keys are errors, with a suggestion
    names, lists = [], []
    for key, given in vary.items():
        try:
            split_values(cls, {key: None})
        except ClawlikeInputError as exc:
            raise ClawlikeInputError(f"--vary: {exc}") from None
        if key in values:
            raise ClawlikeInputError(f"{key!r} is both varied (--vary) and fixed (--set)")
        items = _parse_values(key, given.strip()) if isinstance(given, str) else list(given)
        if not items:
            raise ClawlikeInputError(f"--vary {key}: empty list of values")
        converted = [_coerce(kinds, key, v) for v in items]
        if len(set(map(repr, converted))) != len(converted):
            raise ClawlikeInputError(f"--vary {key}: repeated values in {converted}")
        names.append(key)
        lists.append(tuple(converted))
    fixed = {k: _coerce(kinds, k, v) for k, v in values.items()}
    return SweepPlan(cls.name, tuple(names), tuple(lists), fixed)


# -- one member ------------------------------------------------------------------------------
def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="microseconds")


def _profiles(result) -> dict[str, list[float]]:
    from clawlike.output import _aux_variable_names, _frame_fields

    aux_names = _aux_variable_names(
        result.components, result.aux_components, result.frames_aux.shape[1]
    )
    frame = _frame_fields(result.components, aux_names, result.q, result.aux)
    names = [n for n in PROFILES if n in frame] or list(result.components)
    return {n: np.asarray(frame[n], dtype=float).tolist() for n in names}


def run_member(problem: str, values: Mapping[str, Any]) -> dict[str, Any]:
    """Run one member and return its record (JSON-able); exceptions become ``error``.

    The record holds ``values``, ``error`` ("" on success), ``summary`` (the
    numeric scalars, NaN as None), ``grid`` (lower, upper, num_cells),
    ``profiles`` (final fields by name), and where and when it ran
    (``host``, ``pid``, ``completed_utc``).
    """
    from clawlike.api import simulation

    record: dict[str, Any] = {
        "values": dict(values),
        "error": "",
        "summary": {},
        "grid": None,
        "profiles": {},
    }
    try:
        sim = simulation(problem, **values)
        result = sim.run()
    except Exception as exc:  # noqa: BLE001 -- every failure is recorded, the sweep goes on
        text = " ".join(str(exc).split()) or "(no message)"
        record["error"] = f"{type(exc).__name__}: {text}"
    else:
        for key, value in result.summary.items():
            if hasattr(value, "item"):
                value = value.item()
            if isinstance(value, int | float) and not isinstance(value, bool):
                record["summary"][key] = value if math.isfinite(value) else None
        grid = result.grid
        record["grid"] = [grid.lower, grid.upper, grid.num_cells]
        record["profiles"] = _profiles(result)
    record.update(host=socket.gethostname(), pid=os.getpid(), completed_utc=_now())
    return record


def _lost_record(values: Mapping[str, Any], exc: BaseException) -> dict[str, Any]:
    """Record of a member whose worker failed (not stored: ``--resume`` retries it)."""
    text = " ".join(str(exc).split()) or "(no message)"
    return {
        "values": dict(values),
        "error": f"worker lost: {type(exc).__name__}: {text}",
        "summary": {},
        "grid": None,
        "profiles": {},
        "lost": True,
    }


# -- the sidecar of finished members -----------------------------------------------------------
def members_path(output: str | Path) -> Path:
    """The directory that holds the finished members of a sweep to ``output``."""
    output = Path(output)
    return output.with_name(output.name + MEMBERS_SUFFIX)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _member_file(directory: Path, flat: int) -> Path:
    return directory / f"member-{flat:05d}.json"


def _canonical(data: Any) -> Any:
    return json.loads(json.dumps(data))


def _load_members(directory: Path, plan: SweepPlan) -> dict[int, dict[str, Any]]:
    """Finished members stored in ``directory`` that belong to ``plan``."""
    done = {}
    for flat in range(plan.size):
        path = _member_file(directory, flat)
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if record.get("values") == _canonical(plan.member_values(flat)):
            done[flat] = record
    return done


def _prepare_output(
    plan: SweepPlan,
    output: Path,
    resume: bool,
    overwrite: bool,
) -> dict[int, dict[str, Any]]:
    """Check the target and the sidecar; return the members already done."""
    directory = members_path(output)
    if not output.parent.is_dir():
        raise ClawlikeInputError(f"output directory {output.parent} does not exist")
    if output.is_dir():
        raise ClawlikeInputError(f"output {output} is a directory")
    if output.exists() and not overwrite and not (resume and directory.exists()):
        raise ClawlikeInputError(f"{output} exists; add --overwrite to replace it")
    config = _canonical(plan.configuration())
    if directory.exists() and not resume:
        if not overwrite:
            raise ClawlikeInputError(
                f"{directory} holds an interrupted sweep: add --resume to continue it, "
                "or --overwrite to start again"
            )
        shutil.rmtree(directory)
    done = {}
    if directory.exists():
        try:
            stored = json.loads((directory / CONFIG_NAME).read_text())
        except (OSError, ValueError):
            stored = None
        if stored is not None and stored != config:
            raise ClawlikeInputError(
                f"{directory} holds a sweep of a different configuration; repeat the "
                "original arguments, or drop --resume and add --overwrite"
            )
        done = _load_members(directory, plan)
    directory.mkdir(exist_ok=True)
    _write_atomic(directory / CONFIG_NAME, json.dumps(config, indent=1))
    return done


# -- executors -------------------------------------------------------------------------------
def _init_worker() -> None:
    """Pool workers leave Ctrl-C to the parent, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _pool_context():
    """fork where it is safe (POSIX, no other thread yet) so workers inherit loaded kernels."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and sys.platform != "darwin" and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("spawn")


def _run_serial(problem: str, tasks: list[tuple[int, dict]]) -> Iterator[tuple[int, dict]]:
    for flat, values in tasks:
        yield flat, run_member(problem, values)


@contextlib.contextmanager
def _process_pool(workers: int):
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=_pool_context(), initializer=_init_worker
    )
    try:
        yield pool
    except BaseException:
        _stop_pool(pool)
        raise
    else:
        pool.shutdown(wait=True)


def _stop_pool(pool: ProcessPoolExecutor) -> None:
    """Cancel what is queued and end the running workers (interrupt or error)."""
    processes = list(getattr(pool, "_processes", {}).values())  # no public handle before 3.14
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()


def _run_pool(
    problem: str,
    tasks: list[tuple[int, dict]],
    workers: int,
) -> Iterator[tuple[int, dict]]:
    with _process_pool(workers) as pool:
        futures = {
            pool.submit(run_member, problem, values): (flat, values) for flat, values in tasks
        }
        for future in as_completed(futures):
            flat, values = futures[future]
            try:
                yield flat, future.result()
            except Exception as exc:  # noqa: BLE001 -- BrokenProcessPool and the like
                yield flat, _lost_record(values, exc)


def _dask():
    try:
        from dask import distributed
    except ImportError:
        raise ClawlikeInputError(DASK_HINT) from None
    return distributed


@contextlib.contextmanager
def _dask_client(scheduler: str, workers: int):
    distributed = _dask()
    import logging

    cluster = None
    try:
        if scheduler == "local":
            cluster = distributed.LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            )
            client = distributed.Client(cluster)
        else:
            client = distributed.Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ClawlikeInputError(f"cannot reach the dask scheduler {scheduler!r}: {exc}") from None
    try:
        yield distributed, client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _run_dask(
    problem: str,
    tasks: list[tuple[int, dict]],
    workers: int,
    scheduler: str,
) -> Iterator[tuple[int, dict]]:
    with _dask_client(scheduler, workers) as (distributed, client):
        token = os.urandom(4).hex()
        futures = {}
        for rank, (flat, values) in enumerate(tasks):
            future = client.submit(
                run_member,
                problem,
                values,
                pure=False,
                key=f"clawlike-member-{token}-{flat}",
                priority=len(tasks) - rank,
            )
            futures[future] = (flat, values)
        try:
            for future in distributed.as_completed(list(futures)):
                flat, values = futures[future]
                try:
                    yield flat, future.result()
                except Exception as exc:  # noqa: BLE001 -- KilledWorker and the like
                    yield flat, _lost_record(values, exc)
        except BaseException:
            client.cancel(list(futures))
            raise


def _cost_order(plan: SweepPlan, tasks: list[tuple[int, dict]]) -> list[tuple[int, dict]]:
    """Likely longest members first (fewer idle workers at the end).

    The cost is not known before a run; the order is by cells (more cells,
    longer run), then last member first: sweeps usually list values ascending,
    and larger values (taller columns, longer channels) usually run longer.
    """
    from clawlike.api import configure

    def cells(values: dict) -> int:
        try:
            problem, settings = configure(plan.problem, values)
            return problem.grid(settings.nx, settings.dx).num_cells
        except Exception:  # noqa: BLE001 -- the member will report it
            return 0

    return sorted(tasks, key=lambda task: (-cells(task[1]), -task[0]))


def _executor(
    plan: SweepPlan, tasks: list[tuple[int, dict]], workers: int, scheduler: str | None
) -> Iterator[tuple[int, dict]]:
    if scheduler:
        return _run_dask(plan.problem, _cost_order(plan, tasks), workers, scheduler)
    if workers == 1 or len(tasks) <= 1:
        return _run_serial(plan.problem, tasks)
    return _run_pool(plan.problem, _cost_order(plan, tasks), min(workers, len(tasks)))


# -- the sweep ---------------------------------------------------------------------------------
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

    Returns
    -------
    xarray.Dataset
        Dimensions: the varied keys (and ``x`` for the profiles). Attributes
        ``members_computed`` and ``members_reused`` count this call's work.

    Examples
    --------
    >>> ds = sweep("dam-break", {"h_left": [2.0, 3.0]}, {"nx": 40, "t_final": 0.5})
    >>> ds.sizes["h_left"], ds["surface"].dims
    (2, ('h_left', 'x'))
    """
    plan = make_plan(problem, vary, values)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise ClawlikeInputError(f"--workers must be at least 1, got {workers}")
    if scheduler:
        _dask()  # fail before any work when dask is missing
    output = Path(output) if output is not None else None
    if output is None and resume:
        raise ClawlikeInputError("--resume needs -o OUT.nc")
    if output is not None and resume and not members_path(output).exists():
        finished = _finished_sweep(plan, output)
        if finished is not None:
            return finished
    done = _prepare_output(plan, output, resume, overwrite) if output else {}
    records = dict(done)
    tasks = [(flat, plan.member_values(flat)) for flat in range(plan.size) if flat not in done]
    directory = members_path(output) if output else None
    bar = _bar(plan, len(done), progress)
    stream = _executor(plan, tasks, workers, scheduler)
    try:
        with contextlib.closing(stream) if hasattr(stream, "close") else contextlib.nullcontext():
            for flat, record in stream:
                records[flat] = record
                if directory is not None and not record.get("lost"):
                    _write_atomic(_member_file(directory, flat), json.dumps(record))
                if bar is not None:
                    bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    computed = len(records) - len(done)
    ds = assemble(plan, records, history or _python_history(problem, vary, values))
    ds.attrs.update(members_computed=np.int32(computed), members_reused=np.int32(len(done)))
    if output is not None:
        _write_dataset(ds, output)
        if not keep_members:
            shutil.rmtree(directory, ignore_errors=True)
    return ds


def _finished_sweep(plan: SweepPlan, output: Path):
    """The dataset of a completed sweep of ``plan`` in ``output``, else None."""
    import xarray as xr

    try:
        with xr.open_dataset(output, engine="netcdf4") as ds:
            ds = ds.load()
    except (OSError, ValueError):
        return None
    stored = ds.attrs.get("sweep_configuration")
    if stored is None or json.loads(stored) != _canonical(plan.configuration()):
        raise ClawlikeInputError(
            f"{output} holds a different sweep; drop --resume and add --overwrite to replace it"
        )
    ds.attrs.update(members_computed=np.int32(0), members_reused=np.int32(plan.size))
    return ds


def _python_history(problem: str, vary: Mapping[str, Any], values: Any) -> str:
    return (
        f"{_now()}: clawlike.sweep.sweep({problem!r}, vary={dict(vary)!r}, "
        f"values={dict(values or {})!r})"
    )


def _bar(plan: SweepPlan, initial: int, enabled: bool):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(
        total=plan.size,
        initial=initial,
        unit="member",
        desc=f"sweep {plan.problem}",
        file=sys.stderr,
        leave=False,
    )


def _write_dataset(ds, output: Path) -> None:
    tmp = output.with_name(output.name + ".tmp")
    encoding = {name: {"_FillValue": None} for name in (*ds.coords, "x_bnds") if name in ds}
    # xarray names netCDF4's NETCDF3_64BIT_OFFSET (the project's FILE_FORMAT) NETCDF3_64BIT
    ds.to_netcdf(
        tmp, format=FILE_FORMAT.removesuffix("_OFFSET"), engine="netcdf4", encoding=encoding
    )
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, output)


# -- assembling the dataset --------------------------------------------------------------------
def _summary_metadata(key: str) -> tuple[str, str]:
    if key in SUMMARY_METADATA:
        return SUMMARY_METADATA[key]
    units = next((u for suffix, u in _SUFFIX_UNITS if key.endswith(suffix)), "1")
    return units, f"run summary {key.replace('_', ' ')}"


def _coordinate_attrs(problem_cls: type, name: str) -> dict[str, str]:
    from clawlike.settings import SETTING_HELP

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
    from clawlike.grid import Grid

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
        for flat, record in records.items():
            profile = record.get("profiles", {}).get(name)
            if profile is not None:
                array[np.unravel_index(flat, plan.shape)][: len(profile)] = profile
        units, long_name, standard_name = _field_metadata(name, problem_cls)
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
        for flat, grid in grids.items():
            centres[np.unravel_index(flat, plan.shape)][: grid.num_cells] = grid.centers
        data["x_member"] = (
            dims,
            centres,
            {**x_attrs, "comment": "each member's own grid, padded with NaN to the longest"},
        )
    return data, coords


def assemble(plan: SweepPlan, records: Mapping[int, dict], history: str = ""):
    """The sweep's :class:`xarray.Dataset` from its member records (missing ones: NaN)."""
    import xarray as xr

    from clawlike.registry import problems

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
        array = np.full(plan.shape, np.nan)
        for flat, record in records.items():
            value = record.get("summary", {}).get(key)
            array[np.unravel_index(flat, plan.shape)] = np.nan if value is None else value
        units, long_name = _summary_metadata(key)
        data[key] = (plan.names, array, {"units": units, "long_name": long_name})
    error = np.full(plan.shape, "not run", dtype=object)
    for flat, record in records.items():
        error[np.unravel_index(flat, plan.shape)] = record.get("error", "")
    data["error"] = (
        plan.names,
        error,
        {"long_name": "error message of a failed member (empty: the member succeeded)"},
    )
    profiles, x_coords = _profile_variables(plan, cls, records)
    data.update(profiles)
    coords.update(x_coords)
    ds = xr.Dataset(data, coords=coords, attrs=_attributes(plan, cls, records, history))
    if "x_bnds" in ds:
        ds = ds.set_coords("x_bnds")
    return ds


def _attributes(plan: SweepPlan, cls: type, records: Mapping[int, dict], history: str):
    from clawlike.api import configure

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
        "sweep_configuration": json.dumps(_canonical(plan.configuration())),
        "members": np.int32(plan.size),
        "members_failed": np.int32(failed),
    }
    attrs.update({f"fixed_{k}": _attribute_value(v) for k, v in plan.fixed.items()})
    base = {k: v for k, v in plan.fixed.items()}
    with contextlib.suppress(Exception):  # the defaults may not form a valid run alone
        problem, settings = configure(plan.problem, {**base, **plan.member(0)})
        attrs.update(
            {
                f"param_{k}": _attribute_value(v)
                for k, v in problem.parameters().items()
                if k not in plan.names
            }
        )
        attrs.update(
            {
                f"setting_{k}": _attribute_value(v)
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


# -- figures -----------------------------------------------------------------------------------
HEADLINE = ("runout_m", "front_stop_time_s", "static_time_s", "back_height_m")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _label(ds, name: str) -> str:
    units = ds[name].attrs.get("units", "")
    return f"{name} [{units}]" if units and units != "1" else name


def plot_map(
    ds,
    x: str = "mu",
    y: str = "Ls",
    path: str | Path | None = None,
    variable: str = "runout_m",
    highlight: float | None = None,
):
    """Map of a two-parameter sweep: contours of ``variable`` and of t_inf - t_xf.

    Left: filled contours of ``variable`` (the run-out by default) over
    (``x``, ``y``), labelled contour lines, and with ``highlight`` a thick
    line through the pairs that give that value. Right (when the summary has
    them): t_inf − t_xf = static_time_s − front_stop_time_s. Members are
    dots; an ``x`` marks one that was not static by t_final (its values are
    those at t_final), a triangle one whose front reached the channel end
    (its run-out is then the channel length), a red square one that failed.

    Returns the written path, or the matplotlib Figure when ``path`` is None.
    """
    plt = _pyplot()
    grid = ds[variable].transpose(y, x)
    xs, ys = ds[x].values.astype(float), ds[y].values.astype(float)
    panels = [(grid.values, _label(ds, variable), highlight)]
    if "static_time_s" in ds and "front_stop_time_s" in ds:
        lag = (ds["static_time_s"] - ds["front_stop_time_s"]).transpose(y, x)
        panels.append((lag.values, "t_inf - t_xf [s]", None))
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 4.6), squeeze=False)
    mx, my = np.meshgrid(xs, ys)
    moving = (
        ~np.isfinite(ds["static_time_s"].transpose(y, x).values)
        if "static_time_s" in ds
        else np.zeros(mx.shape, bool)
    )
    failed = (ds["error"].transpose(y, x).values != "") if "error" in ds else moving * False
    outflow = _reached_outflow(ds, x, y, variable)
    for ax, (values, label, mark) in zip(axes[0], panels, strict=True):
        masked = np.ma.masked_invalid(values)
        if masked.count() >= 4 and len(xs) > 1 and len(ys) > 1:
            filled = ax.contourf(mx, my, masked, levels=12, cmap="viridis")
            fig.colorbar(filled, ax=ax, label=label)
            lines = ax.contour(
                mx, my, masked, levels=filled.levels[::2], colors="k", linewidths=0.6
            )
            ax.clabel(lines, fontsize=7, fmt="%.3g")
            if mark is not None and np.nanmin(values) < mark < np.nanmax(values):
                special = ax.contour(mx, my, masked, levels=[mark], colors="r", linewidths=2.2)
                ax.clabel(special, fontsize=8, fmt=f"{variable} = %.3g")
        ok = ~moving & ~failed
        ax.plot(mx[ok], my[ok], "k.", ms=4, label="static by t_final")
        if moving.any():
            ax.plot(
                mx[moving & ~failed],
                my[moving & ~failed],
                "kx",
                ms=6,
                label="still moving at t_final",
            )
        if outflow.any():
            ax.plot(
                mx[outflow], my[outflow], "w^", mec="k", ms=6, label="front reached the channel end"
            )
        if failed.any():
            ax.plot(mx[failed], my[failed], "rs", ms=6, label="failed")
        ax.set_xlabel(_label(ds, x))
        ax.set_ylabel(_label(ds, y))
        ax.set_title(label, fontsize=10)
        ax.legend(fontsize=7, loc="upper right")
    fixed = ds.attrs.get("sweep_fixed", "")
    fig.suptitle(
        f"{ds.attrs.get('problem', '')}: {fixed or 'no fixed values'}, other "
        "parameters at their defaults",
        fontsize=9,
    )
    fig.tight_layout()
    return _save(plt, fig, path)


def _reached_outflow(ds, x: str, y: str, variable: str) -> np.ndarray:
    """Members whose front reached the channel end (run-out cut short by the outflow)."""
    shape = ds["error"].transpose(y, x).shape
    if variable != "runout_m" or "dx_m" not in ds:
        return np.zeros(shape, bool)
    length = ds["length"] if "length" in ds.coords else ds.attrs.get("param_length")
    if length is None:
        return np.zeros(shape, bool)
    reached = ds["runout_m"] >= length - 0.5 * ds["dx_m"]
    return np.asarray(reached.transpose(y, x).values, bool)


def _save(plt, fig, path):
    if path is None:
        return fig
    path = Path(path)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def plot_sweep(ds, path: str | Path, highlight: float | None = None) -> Path:
    """Figure of a sweep: curves against one varied parameter, or :func:`plot_map` for two."""
    dims = [d for d in ds["error"].dims]
    numeric = [d for d in dims if ds[d].dtype.kind in "if"]
    if len(dims) == 2 and len(numeric) == 2:
        return plot_map(ds, dims[0], dims[1], path, highlight=highlight)
    if len(dims) != 1 or not numeric:
        raise ClawlikeInputError("--figure draws sweeps over one or two numeric parameters")
    plt = _pyplot()
    names = [n for n in HEADLINE if n in ds] or [
        n for n in ds.data_vars if ds[n].dims == tuple(dims)
    ][:4]
    names = [n for n in names if ds[n].dtype.kind == "f"]
    if not names:
        raise ClawlikeInputError("the sweep has no numeric results to draw")
    fig, axes = plt.subplots(1, len(names), figsize=(3.6 * len(names), 3.4), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        ax.plot(ds[dims[0]].values, ds[name].values, "o-")
        ax.set_xlabel(_label(ds, dims[0]))
        ax.set_ylabel(_label(ds, name))
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return _save(plt, fig, path)


# -- command line ------------------------------------------------------------------------------
def _table(ds) -> str:
    dims = list(ds["error"].dims)
    heads = [n for n in HEADLINE if n in ds] or [
        n for n in ds.data_vars if ds[n].dims == tuple(dims) and ds[n].dtype.kind == "f"
    ][:4]
    flat = ds[[*heads, "error"]].to_dataframe().reset_index() if dims else None
    rows = [[*dims, *heads, "error"]]
    for _, row in flat.iterrows():
        cells = [str(row[d]) for d in dims]
        cells += [f"{row[h]:.6g}" for h in heads]
        cells.append(str(row["error"])[:60])
        rows.append(cells)
    widths = [max(len(r[k]) for r in rows) for k in range(len(rows[0]))]
    return "\n".join(
        "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows
    )


def _members_json(ds) -> str:
    dims = list(ds["error"].dims)
    names = [n for n in ds.data_vars if ds[n].dims == tuple(dims)]
    out = []
    for flat in range(int(np.prod([ds.sizes[d] for d in dims]))):
        index = dict(zip(dims, np.unravel_index(flat, [ds.sizes[d] for d in dims]), strict=True))
        member = ds[names].isel(index)
        row = {d: member[d].item() for d in dims}
        for n in names:
            value = member[n].item()
            row[n] = None if isinstance(value, float) and not math.isfinite(value) else value
        out.append(row)
    return json.dumps(out)


def parse_vary_options(items: Sequence[str]) -> dict[str, list[Any]]:
    """``--vary`` options (in order) as a dict; a key given twice is an error."""
    vary: dict[str, list[Any]] = {}
    for item in items:
        key, values = parse_vary(item)
        if key in vary:
            raise ClawlikeInputError(f"--vary {key} given twice")
        vary[key] = values
    return vary


def sweep_values(args: argparse.Namespace) -> dict[str, Any]:
    """Fixed values: the --config file, then --set."""
    from clawlike.api import load_config
    from clawlike.cli import _parse_set

    values: dict[str, Any] = {}
    if getattr(args, "config", None):
        values.update(load_config(args.config))
        named = values.pop("problem", None)
        if named is not None and named != args.problem:
            raise ClawlikeInputError(
                f"{args.config} is a scene of problem {named!r}, not {args.problem!r}"
            )
    values.update(_parse_set(args.set))
    return values


def cmd_sweep(args: argparse.Namespace) -> int:
    if not args.vary:
        raise ClawlikeInputError("sweep needs at least one --vary key=v1,v2,...")
    vary = parse_vary_options(args.vary)
    if args.figure:  # checked before the members run, not after them
        from clawlike.plotting import check_figure_path

        check_figure_path(args.figure)
    history = f"{_now()}: clawlike " + " ".join(shlex.quote(a) for a in args.argv)
    try:
        with _SignalGuard():
            ds = sweep(
                args.problem,
                vary,
                sweep_values(args),
                workers=args.workers,
                scheduler=args.scheduler,
                output=args.output,
                resume=args.resume,
                overwrite=args.overwrite,
                keep_members=args.keep_members,
                progress=not (args.quiet or args.json),
                history=history,
            )
    except RunInterrupted as exc:
        where = f" in {members_path(args.output)}" if args.output else ""
        print(
            f"clawlike: sweep interrupted by {signal.Signals(exc.signum).name}; finished "
            f"members are kept{where}: repeat the command with --resume",
            file=sys.stderr,
        )
        return exc.exit_status
    if args.json:
        print(_members_json(ds))
    elif not args.quiet:
        where = f" -> {args.output}" if args.output else ""
        print(
            f"{args.problem}: {ds.attrs['members']} members ({ds.attrs['members_computed']} "
            f"run, {ds.attrs['members_reused']} resumed){where}"
        )
        print(_table(ds))
    failed = int(ds.attrs["members_failed"])
    if failed:
        first = next(e for e in ds["error"].values.ravel() if e)
        print(
            f"clawlike: {failed} of {ds.attrs['members']} members failed (first: {first})",
            file=sys.stderr,
        )
    if args.figure:
        print(plot_sweep(ds, args.figure, highlight=args.highlight), file=sys.stderr)
    return 0


def _positive_int(text: str) -> int:
    # argparse turns a ValueError (ClawlikeInputError is one) from a type function into
    # "invalid _positive_int value"; ArgumentTypeError keeps this message
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expects an integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_parser(subparsers, name: str) -> None:
    p = subparsers.add_parser(name, help="run a problem over the outer product of parameter values")
    p.add_argument("problem")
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
        help="fixed parameter or run setting (repeatable)",
    )
    p.add_argument("--config", metavar="SCENE.toml", help="TOML file of fixed values")
    p.add_argument("-o", "--output", metavar="SWEEP.nc", help="write the CF-netCDF file")
    p.add_argument(
        "--workers",
        type=_positive_int,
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
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument(
        "--keep-members",
        action="store_true",
        help="keep SWEEP.nc.members/ (one JSON per member) after assembling",
    )
    p.add_argument("--json", action="store_true", help="print the members as a JSON list")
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
