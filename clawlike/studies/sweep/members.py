"""One member of a sweep (one run), and the sidecar directory of finished members."""

from __future__ import annotations

import base64
import datetime
import json
import math
import os
import shutil
import socket
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from clawlike.api import simulation
from clawlike.errors import ClawlikeInputError
from clawlike.io.metadata import aux_variable_names, frame_fields
from clawlike.studies.sweep.plan import SweepPlan

__all__ = ["LOST_PREFIX", "NO_FIELDS", "PROFILES", "canonical", "configuration_mismatch",
           "every_member_failed", "lost_record", "member_file", "member_json", "members_path",
           "now", "prepare_output", "run_member", "write_atomic"]


MEMBERS_SUFFIX = ".members"


CONFIG_NAME = "sweep.json"


#: Profiles stored for shallow-water problems (else every state component).
PROFILES = ("surface", "b")


def now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="microseconds")


#: ``--fields none``: store no profiles at all.
NO_FIELDS = ("none",)


def _profiles(result, fields: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    aux_names = aux_variable_names(
        result.components, result.aux_components, result.frames_aux.shape[1]
    )
    frame = frame_fields(result.components, aux_names, result.q, result.aux)
    if tuple(fields) == NO_FIELDS:
        return {}
    if fields:
        unknown = [n for n in fields if n not in frame]
        if unknown:
            raise ClawlikeInputError(f"--fields {','.join(unknown)}: this problem's fields are "
                                     f"{', '.join(frame)} (or none)")
        names = list(fields)
    else:
        names = [n for n in PROFILES if n in frame] or list(result.components)
    return {n: np.array(frame[n], dtype=np.float64) for n in names}


def run_member(problem: str, values: Mapping[str, Any],
               fields: tuple[str, ...] = ()) -> dict[str, Any]:
    """Run one member and return its record; exceptions become ``error``.

    The record holds ``values``, ``error`` ("" on success), ``summary`` (the
    numeric scalars, NaN as None), ``grid`` (lower, upper, num_cells),
    ``profiles`` (the final ``fields`` by name, float64 arrays of shape
    (num_cells,); default :data:`PROFILES`, ``("none",)`` for none), and where
    and when it ran (``host``, ``pid``, ``completed_utc``). :func:`member_json`
    gives its member file.
    """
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
        record["profiles"] = _profiles(result, tuple(fields))
    record.update(host=socket.gethostname(), pid=os.getpid(), completed_utc=now())
    return record


#: How the ``error`` of a member lost with its worker begins.
LOST_PREFIX = "worker lost: "


def lost_record(values: Mapping[str, Any], exc: BaseException) -> dict[str, Any]:
    """Record of a member whose worker failed (not stored: ``--resume`` retries it)."""
    text = " ".join(str(exc).split()) or "(no message)"
    return {
        "values": dict(values),
        "error": f"{LOST_PREFIX}{type(exc).__name__}: {text}",
        "summary": {},
        "grid": None,
        "profiles": {},
        "lost": True,
    }


def every_member_failed(errors: Iterable[str]) -> bool:
    """Whether every member's ``error`` is set and none is a lost worker's: the sweep
    computed nothing (a lost member is run again by ``--resume``, so it is not final)."""
    errors = [str(error) for error in errors]
    return bool(errors) and all(error and not error.startswith(LOST_PREFIX)
                                for error in errors)


def members_path(output: str | Path) -> Path:
    """The directory that holds the finished members of a sweep to ``output``."""
    output = Path(output)
    return output.with_name(output.name + MEMBERS_SUFFIX)


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a rename: a reader sees the old file or the new one.

    Not fsynced: a member file is a resume aid, and one lost or truncated by a power cut
    fails to parse and is run again by ``--resume``; an fsync per member cost about 1 ms
    here (more on network file systems), for every member of a sweep.
    """
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


#: The key of a profile stored in a member file: its float64 bytes (little-endian), base64.
PROFILE_KEY = "float64_le_base64"


def member_json(record: dict[str, Any]) -> str:
    """The text of a member file: the record, each profile as its bytes in base64.

    The bytes keep every bit of the profile, and this form is quick to write:
    the decimal floats of a 1000-cell member's two profiles took 0.7 ms of the
    parent's processor per member, which the two workers of a 2-core machine
    then lacked (0.09 s of a 200-member sweep's 1.1 s pool phase).
    """
    profiles = {
        name: {PROFILE_KEY: base64.b64encode(
            np.ascontiguousarray(values, dtype="<f8").tobytes()).decode("ascii")}
        for name, values in record.get("profiles", {}).items()
    }
    return json.dumps({**record, "profiles": profiles})


def _read_member(text: str) -> dict[str, Any]:
    """A record from its member file (profiles as :func:`member_json` writes them, or
    as lists of numbers, the form of earlier versions)."""
    record = json.loads(text)
    profiles = record.get("profiles", {})
    for name, stored in profiles.items():
        if isinstance(stored, dict):
            profiles[name] = np.frombuffer(base64.b64decode(stored[PROFILE_KEY]), dtype="<f8")
        else:
            profiles[name] = np.asarray(stored, dtype=np.float64)
    return record


def member_file(directory: Path, flat: int) -> Path:
    return directory / f"member-{flat:05d}.json"


def canonical(data: Any) -> Any:
    return json.loads(json.dumps(data))


def _load_members(directory: Path, plan: SweepPlan) -> dict[int, dict[str, Any]]:
    """Finished members stored in ``directory`` that belong to ``plan``."""
    done = {}
    for flat in range(plan.size):
        path = member_file(directory, flat)
        try:
            record = _read_member(path.read_text())
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if record.get("values") == canonical(plan.member_values(flat)):
            done[flat] = record
    return done


def configuration_mismatch(where: Path | str, stored: Any, config: dict[str, Any],
                           otherwise: str) -> str:
    """Why ``--resume`` refuses the sweep stored in ``where`` (an interrupted one, or a file):
    the versions that made it when only they differ from ``config``, else ``otherwise``."""
    versions = ("clawlike", "numerics")

    def rest(configuration: dict) -> dict:
        return {k: v for k, v in configuration.items() if k not in versions}

    def recorded(configuration: dict) -> str:
        return ", ".join(f"{k} {configuration[k]}" if k in configuration
                         else f"no {k} version recorded" for k in versions)

    if isinstance(stored, dict) and rest(stored) == rest(config):
        return (f"{where} holds a sweep of the same arguments made by {recorded(stored)}; "
                f"this is {recorded(config)}, whose members could differ from those: drop "
                "--resume and add --overwrite to run it again")
    differences = _differences(stored, config) if isinstance(stored, dict) else []
    return otherwise + (f" ({'; '.join(differences)})" if differences else "")


def _differences(stored: dict[str, Any], config: dict[str, Any], limit: int = 3) -> list[str]:
    """What differs between a stored sweep configuration and this one, as
    ``"fixed h_right: 1.0 there, 2.0 here"`` (the first ``limit``)."""
    found = []
    for key in dict.fromkeys([*stored, *config]):
        there, here = stored.get(key), config.get(key)
        if isinstance(there, dict) and isinstance(here, dict):
            found += [f"{key} {name}: {_shown(there, name)} there, {_shown(here, name)} here"
                      for name in dict.fromkeys([*there, *here])
                      if there.get(name) != here.get(name)]
        elif there != here:
            found.append(f"{key}: {there!r} there, {here!r} here")
    return found[:limit]


def _shown(values: dict[str, Any], name: str) -> str:
    return repr(values[name]) if name in values else "not given"


def prepare_output(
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
    config = canonical(plan.configuration())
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
            raise ClawlikeInputError(configuration_mismatch(
                directory, stored, config,
                f"{directory} holds a sweep of a different configuration; repeat the "
                "original arguments, or drop --resume and add --overwrite"))
        done = _load_members(directory, plan)
    directory.mkdir(exist_ok=True)
    write_atomic(directory / CONFIG_NAME, json.dumps(config, indent=1))
    return done
