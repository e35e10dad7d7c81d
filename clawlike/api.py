"""The Python entry points: build a configured run from names and values, and run it.

One namespace holds problem parameters and run settings alike, as on the
command line (``--set a=7 --set cfl=0.8``).

Examples
--------
>>> from clawlike import run
>>> result = run("dam-break", nx=200, order=1, t_final=0.5, frames=1)
>>> result.q.shape
(2, 200)
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from clawlike.errors import ClawlikeInputError, suggest
from clawlike.problem import Problem
from clawlike.registry import problems
from clawlike.settings import RunSettings
from clawlike.timeloop import RunResult, Simulation

__all__ = ["configure", "simulation", "run", "load_config", "split_values"]


def split_values(problem_cls: type[Problem], values: Mapping[str, Any],
                 ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Split one namespace into (problem parameters, run settings); unknown keys are errors."""
    params, settings = {}, {}
    parameter_names = problem_cls.parameter_names()
    setting_names = RunSettings.names()
    for key, value in values.items():
        if key in parameter_names:
            params[key] = value
        elif key in setting_names:
            settings[key] = value
        else:
            known = parameter_names + setting_names
            raise ClawlikeInputError(
                f"unknown parameter or setting {key!r} for problem {problem_cls.name!r}"
                f"{suggest(key, known)}; see `clawlike show {problem_cls.name}`")
    return params, settings


def load_config(path: str | Path) -> dict[str, Any]:
    """Read a scene TOML file: top-level keys, or tables ``[parameters]`` and ``[settings]``.

    A top-level ``problem = "name"`` key names the problem (kept in the returned
    mapping under ``"problem"``). A key given twice (at top level and in a
    table, or in both tables) is an error. A relative ``*_file`` path (a bed or
    hydrograph file) is taken from the scene file's folder when the file is there.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ClawlikeInputError(f"cannot read config {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ClawlikeInputError(f"config {path} is not UTF-8 text (not a TOML file?)") from None
    import tomllib  # here, not at import: `clawlike --help` needs no TOML parser

    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ClawlikeInputError(f"malformed TOML in {path}: {exc}") from None
    flat: dict[str, Any] = {}

    def put(key: str, value: Any) -> None:
        if key in flat:
            raise ClawlikeInputError(f"{key!r} is given twice in {path}")
        flat[key] = value

    for key, value in data.items():
        if isinstance(value, dict) and key in ("parameters", "settings"):
            for inner, item in value.items():
                put(inner, item)
        elif isinstance(value, dict):
            raise ClawlikeInputError(f"unknown table [{key}] in {path}; use [parameters] "
                                     "and [settings]")
        else:
            put(key, value)
    return _files_beside(flat, path.parent)


def _files_beside(values: dict[str, Any], folder: Path) -> dict[str, Any]:
    """Relative ``*_file`` values name files beside the scene file (as a reader expects),
    whatever the working directory: they are given as paths from it."""
    for key, value in values.items():
        if key.endswith("_file") and isinstance(value, str) and value:
            candidate = Path(value)
            if not candidate.is_absolute() and (folder / candidate).exists():
                values[key] = str(folder / candidate)
    return values


def configure(problem: str | type[Problem] | Problem, values: Mapping[str, Any] | None = None,
              ) -> tuple[Problem, RunSettings]:
    """Resolve a problem and a namespace of values into a Problem and RunSettings.

    The problem's ``defaults`` are applied first, then ``values``.
    """
    values = dict(values or {})
    if isinstance(problem, Problem):
        params, settings = split_values(type(problem), values)
        instance = type(problem)(**{**problem.parameters(), **params})
    else:
        cls = problems.get(problem)
        params, settings = split_values(cls, values)
        instance = cls.from_mapping(params)
    defaults = {k: v for k, v in instance.defaults.items() if k in RunSettings.names()}
    for given, other in (("nx", "dx"), ("dx", "nx"), ("output_times", "t_final")):
        if _given(settings.get(given)):
            # a user's nx replaces a default dx, and vice versa; a user's output_times
            # replace a default t_final (t_final is then the last output time)
            defaults.pop(other, None)
    return instance, _run_settings({**defaults, **settings})


#: The last :class:`RunSettings` built by :func:`configure` and the values it was built
#: from: a sweep's members share their settings, and building them is about 80 µs of a
#: member's 0.5 ms build. RunSettings is frozen and holds immutable values only.
_LAST_SETTINGS: list = [None]


def _run_settings(values: dict[str, Any]) -> RunSettings:
    """``RunSettings(**values)``, the last one again when ``values`` are the same: plain
    values (:func:`_plain`) of the same names, types and ``repr`` (so ``1``, ``1.0`` and
    ``True``, or ``0.0`` and ``-0.0``, are different values). Anything else (an array, a
    generator, a NumPy scalar) is built afresh: its ``repr`` may not say what it holds."""
    if not all(_plain(value) for value in values.values()):
        return RunSettings(**values)
    key = tuple((name, type(value), repr(value)) for name, value in values.items())
    last = _LAST_SETTINGS[0]
    if last is not None and last[0] == key:
        return last[1]
    settings = RunSettings(**values)
    _LAST_SETTINGS[0] = (key, settings)
    return settings


def _plain(value: Any) -> bool:
    """Whether ``value`` is None, an exact int, float, str or bool, or a tuple or list of
    such values: whose ``repr`` gives the value exactly."""
    if value is None or type(value) in (int, float, str, bool):
        return True
    return type(value) in (tuple, list) and all(_plain(item) for item in value)


def _given(value: Any) -> bool:
    """Whether a setting was given: not None, and not an empty text, sequence or array."""
    if value is None:
        return False
    if isinstance(value, str | tuple | list):
        return len(value) > 0
    size = getattr(value, "size", None)  # an array (output times given as one)
    return size is None or size > 0


def simulation(problem: str | type[Problem] | Problem, **values: Any) -> Simulation:
    """A ready-to-run :class:`~clawlike.timeloop.Simulation`."""
    riemann = values.pop("riemann_solver", None)
    instance, settings = configure(problem, values)
    return Simulation(instance, settings, riemann_solver=riemann)


def run(problem: str | type[Problem] | Problem, *, progress: bool = False,
        **values: Any) -> RunResult:
    """Run a problem and return its :class:`~clawlike.timeloop.RunResult` (no file written).

    Parameters
    ----------
    problem : str, Problem subclass or instance
    progress : bool
        Show a progress bar on stderr.
    **values
        Problem parameters and run settings (``nx=400``, ``order=1``, ``a=7``...);
        ``riemann_solver=`` passes a solver instance directly.
    """
    return simulation(problem, **values).run(progress=progress)
