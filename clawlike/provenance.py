"""What produced a result: package, numerics and library versions.

``NUMERICS_VERSION`` is an integer bumped by every change that changes results
(a different number anywhere in a run: a new default, a changed formula, a
different order of floating-point operations). A change that keeps every
number bitwise (a move, a rename, a faster path with identical results) does
not bump it. Files record it with the package, NumPy and Numba versions;
``clawlike run --from FILE`` warns when any of them differs from the running
ones, since a bitwise re-run is then not to be expected.

History: 1 = the layout of issue #12 (numbers identical to commit a048c8a);
2 = with the merges on main up to 143658f (solvers, window, hard cases: results differ
from a048c8a; the layout itself changes none);
3 = session 3 (2026-12-18): Godunov's sonic fluctuations in hlle and augmented, fwave's
bounded Einfeldt f-waves at emptying sides, hydrostatic-hll's MUSCL path at order 2 over a
varying bed, weno5's shallow-water method of lines, Pouliquen TR-BDF2's Newton start and stop
(round-off). The flagship at its defaults and the classic roe, fwave-on-wet and
hydrostatic-hll-on-flat-bed runs are bitwise those of version 2;
4 = hydrostatic-hll takes Godunov's sonic fluctuations at transonic rarefactions on a flat bed
(branch sonic): its flat-bed runs are hlle's; the flagship's run-out is unchanged, t∞ moves 0.01 %;
5 = session 6: fwave's transonic f-waves are mirror-symmetric (the 2-wave's middle depth over the
right bed, h_r - α_2, the HLL split of a transonic f-wave), and its Einfeldt fallback is also taken
where that middle depth is at or below the dry tolerance (before, only h_l + α_1 was tested). fwave
runs change at such interfaces (over a bed step by O(1); in a review's sample of 20,000 random
bed-step states 368 changed their speeds, 17 of them with no transonic wave: h_r - α_2 < 0 there),
on a flat bed by round-off. Every other solver, the flagship included, is bitwise that of version 4
(the faster kernels of session 6 change no number);
6 = session 8: Pouliquen TR-BDF2's second stage starts where its first stage last evaluated ψ
(ψ and ∂ψ/∂m known there), not from the extrapolation mⁿ + (m* − mⁿ)/γ: the same roots to
the Newton tolerance, 1.49e-14 relative at most on the README's collapse (round-off), with
2.23 -> 1.25 evaluations of ψ per cell in that stage. Every other run is bitwise that of 5;
7 = session 8: the Pouliquen kernel's e^(−a) is its own, vectorised (Cody-Waite reduction,
Taylor's series to r^13, within 1 ulp of libm's exp) and 0 from a = 708 (before: libm's exp,
0 from 746): Pouliquen runs change by round-off. Every other run is bitwise that of 6.
"""

from __future__ import annotations

__all__ = ["NUMERICS_VERSION", "__version__", "differences", "versions"]

#: The package version (also in pyproject.toml).
__version__ = "0.1.0"

#: Bump whenever results change (see the module docstring); documented in docs/model.md.
NUMERICS_VERSION = 7


def _installed(package: str) -> str:
    from importlib.metadata import PackageNotFoundError, version  # not at import (--help)

    try:
        return version(package)  # without importing the package (Numba is slow to import)
    except PackageNotFoundError:
        return "not installed"


def versions() -> dict[str, str]:
    """``{"clawlike", "numerics", "numpy", "numba"}`` of this process, as strings.

    >>> sorted(versions())
    ['clawlike', 'numba', 'numerics', 'numpy']
    """
    return {"clawlike": __version__, "numerics": str(NUMERICS_VERSION),
            "numpy": _installed("numpy"), "numba": _installed("numba")}


def differences(stored: dict[str, str]) -> list[str]:
    """``"name stored -> running"`` for each version that differs (missing: "unknown").

    >>> differences({**versions(), "numerics": "0"})[0].startswith("numerics 0 -> ")
    True
    """
    running = versions()
    return [f"{name} {stored.get(name) or 'unknown'} -> {now}" for name, now in running.items()
            if str(stored.get(name) or "unknown") != now]
