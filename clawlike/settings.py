"""Run settings: the numerical choices of one run, validated at construction."""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any

from clawlike.errors import ClawlikeInputError, suggest
from clawlike.limiters import limiter_id
from clawlike.parameters import type_hints
from clawlike.problem import coerce_value, value_type
from clawlike.source_base import SPLITTINGS, check_integrator
from clawlike.ssp import TIME_INTEGRATORS, check_scheme_settings

__all__ = ["DEFAULT_T_FINAL", "RunSettings", "SETTING_HELP"]

#: End time [s] of a run that gives neither t_final nor output_times.
DEFAULT_T_FINAL = 1.0

SETTING_HELP = {
    "solver": "Riemann solver name (see `clawlike list --solvers`); empty = problem default",
    "order": "1 (Godunov) or 2 (with limited second-order correction)",
    "limiter": "wave limiter: none (Lax-Wendroff), minmod, superbee, vanleer, mc",
    "cfl": "desired Courant number for the adaptive time step (default 0.9; with weno5 the "
           "integrator's: ssp-rk3 0.9, ssp-rk104 2.45)",
    "cfl_max": "a step whose Courant number exceeds this is rejected and retaken (default 1; "
               "with weno5: ssp-rk3 1, ssp-rk104 2.5)",
    "dt_max": "largest time step [s]",
    "dt_initial": "first time step [s]; 0 = from the initial wave speeds",
    "splitting": "source splitting: godunov or strang",
    "integrator": "source integrator: exact, euler, rk2 or trbdf2",
    "t_final": "end time [s] (default 1; granular problems may stop earlier, when all is "
               "static); with output_times, the last of them",
    "frames": "number of evenly spaced output intervals (frames + 1 output times)",
    "output_times": "explicit output times [s] instead of frames; the last is t_final",
    "nx": "number of cells (default: the problem's)",
    "dx": "cell width [m] (instead of nx)",
    "kernel": "compiled (Numba) or numpy (NumPy update and sources; solvers' solve())",
    "max_steps": "stop with an error after this many steps",
    "manning": "Manning bed friction n [s m-1/3] added to a shallow-water problem; 0 = none",
    "steady_tolerance": "stop once max |dQ|/dt of a step falls below this; 0 = never",
    "gauges": "gauge positions [m]: time series of every component at these points",
    "gauge_interval": "sampling interval of the gauges [s]; 0 = every step",
    "scheme": "classic (wave propagation, order/limiter apply), weno5 (WENO5 method of lines) "
              "or muscl (limited linear reconstruction, method of lines)",
    "time_integrator": "with scheme=weno5: ssp-rk3 or ssp-rk104 (default); with muscl: ssp-rk3 "
                       "(default) or ssp-rk104; empty for classic",
}

#: Courant numbers of the classic wave propagation: desired, and largest accepted.
CLASSIC_CFL = (0.9, 1.0)
#: Settings whose default (None) is resolved at construction from the scheme.
_RESOLVED = ("cfl", "cfl_max", "scheme", "time_integrator")


@dataclass(frozen=True)
class RunSettings:
    """Numerical settings of a run (all settable with ``--set key=value``).

    Examples
    --------
    >>> RunSettings(cfl=0.8).cfl
    0.8
    >>> RunSettings(cfl=1.2)
    Traceback (most recent call last):
    ...
    clawlike.errors.ClawlikeInputError: cfl must be in (0, cfl_max=1.0), got 1.2
    """

    solver: str = ""
    order: int = 2
    limiter: str = "mc"
    cfl: float | None = None
    cfl_max: float | None = None
    dt_max: float = math.inf
    dt_initial: float = 0.0
    splitting: str = "godunov"
    integrator: str = "exact"
    t_final: float | None = None
    frames: int = 10
    output_times: tuple[float, ...] = ()
    nx: int | None = None
    dx: float | None = None
    kernel: str = "compiled"
    max_steps: int = 10_000_000
    manning: float = 0.0
    steady_tolerance: float = 0.0
    gauges: tuple[float, ...] = ()
    gauge_interval: float = 0.0
    scheme: str = "classic"
    time_integrator: str = ""

    def __post_init__(self) -> None:
        for name, kind in _types(type(self)):
            value = getattr(self, name)
            if value is None and name in ("nx", "dx", "t_final", *_RESOLVED):
                continue
            if name in ("output_times", "gauges"):
                value = _parse_times(value, name)
            elif name == "dt_max" and isinstance(value, str) and value.strip() == "inf":
                value = math.inf
            elif name == "dt_max":
                value = float(coerce_value(name, value, float)) if value != math.inf else value
            else:
                value = coerce_value(name, value, kind)
            object.__setattr__(self, name, value)
        self._resolve_t_final()
        self._resolve_scheme()
        self._check()

    @classmethod
    def types(cls) -> dict[str, type]:
        """The Python type of each setting, from the annotations (``int | None`` -> int)."""
        return dict(_types(cls))

    def _resolve_t_final(self) -> None:
        """t_final defaults to the last output time (or 1 s); both given must agree."""
        times = self.output_times
        if self.t_final is None:
            object.__setattr__(self, "t_final", max(times) if times else DEFAULT_T_FINAL)
        elif times and max(times) != self.t_final:
            raise ClawlikeInputError(
                f"t_final={self.t_final:g} s but the last output time is {max(times):g} s; "
                "give output_times alone (t_final is then its last time) or make them agree")

    def _resolve_scheme(self) -> None:
        """Fill the scheme-dependent defaults (None) and check scheme and integrator."""
        scheme = "classic" if self.scheme is None else self.scheme
        integrator = check_scheme_settings(scheme, self.time_integrator or "")
        object.__setattr__(self, "scheme", scheme)
        object.__setattr__(self, "time_integrator", integrator)
        cfl, cfl_max = CLASSIC_CFL
        if integrator:
            cfl, cfl_max = TIME_INTEGRATORS[integrator].cfl, TIME_INTEGRATORS[integrator].cfl_max
        if self.cfl_max is None:
            object.__setattr__(self, "cfl_max", cfl_max)
        if self.cfl is None:
            object.__setattr__(self, "cfl", cfl)

    def _check(self) -> None:
        if self.order not in (1, 2):
            raise ClawlikeInputError(f"order must be 1 or 2, got {self.order}")
        limiter_id(self.limiter)
        bound = (TIME_INTEGRATORS[self.time_integrator].cfl_max if self.time_integrator
                 else CLASSIC_CFL[1])
        if not 0.0 < self.cfl_max <= bound:
            raise ClawlikeInputError(f"cfl_max must be in (0, {bound:g}], got {self.cfl_max}"
                                     + (f" (the limit of {self.time_integrator})"
                                        if self.time_integrator else ""))
        if not 0.0 < self.cfl < self.cfl_max:
            raise ClawlikeInputError(
                f"cfl must be in (0, cfl_max={self.cfl_max}), got {self.cfl}")
        if not self.dt_max > 0:
            raise ClawlikeInputError(f"dt_max must be positive, got {self.dt_max}")
        if self.dt_initial < 0:
            raise ClawlikeInputError(f"dt_initial must be >= 0, got {self.dt_initial}")
        if self.splitting not in SPLITTINGS:
            raise ClawlikeInputError(f"unknown splitting {self.splitting!r}"
                                     f"{suggest(self.splitting, SPLITTINGS)}; known: "
                                     f"{', '.join(SPLITTINGS)}")
        check_integrator(self.integrator)
        if not self.t_final > 0:
            raise ClawlikeInputError(f"t_final must be positive, got {self.t_final}")
        if self.frames < 1:
            raise ClawlikeInputError(f"frames must be at least 1, got {self.frames}")
        if self.nx is not None and self.nx < 1:
            raise ClawlikeInputError(f"nx must be at least 1, got {self.nx}")
        if self.dx is not None and not self.dx > 0:
            raise ClawlikeInputError(f"dx must be positive, got {self.dx}")
        if self.nx is not None and self.dx is not None:
            raise ClawlikeInputError("give nx or dx, not both")
        if self.kernel not in ("compiled", "numpy"):
            raise ClawlikeInputError(f"kernel must be compiled or numpy, got {self.kernel!r}")
        for name in ("manning", "steady_tolerance", "gauge_interval"):
            if not getattr(self, name) >= 0:
                raise ClawlikeInputError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.max_steps < 1:
            raise ClawlikeInputError(f"max_steps must be at least 1, got {self.max_steps}")
        times = self.output_times
        if times and (any(b <= a for a, b in zip(times, times[1:], strict=False)) or times[0] < 0):
            raise ClawlikeInputError(
                f"output_times must be increasing and >= 0, got {', '.join(map(str, times))}")

    @classmethod
    def names(cls) -> list[str]:
        return list(_field_names(cls))

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def output_schedule(self) -> list[float]:
        """Output times, always starting at 0 and ending at the last one requested."""
        if self.output_times:
            times = [t for t in self.output_times if t > 0]
            return [0.0, *times]
        return [self.t_final * k / self.frames for k in range(self.frames + 1)]


def _parse_times(value: Any, name: str = "output_times") -> tuple[float, ...]:
    if isinstance(value, str):
        value = [v for v in value.replace(" ", "").strip("[]").split(",") if v]
    try:
        times = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        raise ClawlikeInputError(f"{name} must be a list of numbers, got {value!r}") from None
    if any(not math.isfinite(t) for t in times):
        raise ClawlikeInputError(f"{name} must be finite, got {value!r}")
    return times


@functools.cache
def _field_names(cls: type) -> tuple[str, ...]:
    """The field names of a dataclass (read once per class: a sweep builds settings per member)."""
    return tuple(f.name for f in dataclasses.fields(cls))


@functools.cache
def _types(cls: type) -> tuple[tuple[str, type], ...]:
    """(name, concrete type) of each annotated setting, read once per class."""
    return tuple((name, value_type(hint)) for name, hint in type_hints(cls).items())
