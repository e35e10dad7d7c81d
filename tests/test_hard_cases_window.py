"""The active window is exact, and no run ends with silent garbage (issue #9 items 6-7).

Window: every registered problem (and the dry variants that open a window) runs
windowed and on the whole domain; the frames, times and step counts must be
bitwise equal (the window only skips cells whose interfaces carry zero waves and
fluctuations, and the time step includes the frozen speeds outside it:
clawlike/timeloop/window.py).

Garbage: deliberately broken Riemann solvers make a depth negative or leak mass;
the run must stop with exit status 3, a message naming the time, the cell and the
values, and the frames written so far kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from test_hard_cases_tools import SHALLOW_WATER_SOLVERS

import clawlike
from clawlike.cli import main
from clawlike.errors import NonFiniteStateError
from clawlike.io import open_run
from clawlike.registry import problems, riemann_solvers
from clawlike.riemann.shallow_water import ShallowWaterHLLE, ShallowWaterHydrostaticHLL
from clawlike.timeloop import Simulation
from clawlike.timeloop.guards import UnphysicalStateError

#: Runs that open an active window (dry cells far from the material), besides the defaults.
WINDOWED_VARIANTS = [
    *[("dam-break", {"h_right": 0.0, "solver": s, "order": o})
      for s in SHALLOW_WATER_SOLVERS for o in (1, 2)],
    ("shallow-riemann", {"h_right": 0.0, "u_left": 0.0, "u_right": 0.0}),
    *[("bowl", {"solver": s, "order": o}) for s in ("augmented", "fwave", "hydrostatic-hll")
      for o in (1, 2)],
    ("mangeney", {"nx": 400}),
    # a prelayer at rest (h = 1e-8 m <= h_dry) outside the lock: the window's threshold
    ("larrieu-collapse", {"prelayer": 1e-8, "solver": "fwave", "dx": 4e-3}),
]
CASES = [(name, {}) for name in problems.names()] + WINDOWED_VARIANTS


def outcome(sim: Simulation) -> tuple:
    """Everything a run produced, or the message it stopped with."""
    try:
        result = sim.run()
    except NonFiniteStateError as exc:
        return ("stopped", str(exc), sim.steps)
    return ("finished", result.times, result.frames_q, result.frames_aux, sim.steps,
            sim.dt_next)


def _same(a: tuple, b: tuple) -> bool:
    return len(a) == len(b) and all(
        np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y
        for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize(("name", "values"), CASES,
                         ids=[f"{n}-{'-'.join(f'{k}={v}' for k, v in d.items())}"
                              for n, d in CASES])
def test_windowed_run_is_bitwise_the_full_domain_run(name, values):
    windowed = clawlike.simulation(name, **{"frames": 2, **values})
    full = Simulation(windowed.problem, windowed.settings, active_window=False)
    assert full.active is None
    assert _same(outcome(windowed), outcome(full))


@pytest.mark.parametrize("solver", ["hlle", "hydrostatic-hll"])
def test_the_window_of_a_dry_dam_break_leaves_cells_out(solver):
    """Not vacuous: the window is smaller than the grid (the reservoir's still water and the
    dry bed ahead are quiet: Ritter's fan spans [-1, 2] at t = 1), yet the run is the full
    domain's (test above)."""
    sim = clawlike.simulation("dam-break", h_right=0.0, h_left=1.0, t_final=1.0, solver=solver,
                              frames=1)
    sim.run()
    lo, hi = sim.window
    assert 0 < lo and hi < sim.grid.num_cells


# -- no silent garbage ----------------------------------------------------------------------------
@dataclass(frozen=True)
class ShiftingHLLE(ShallowWaterHLLE):
    """HLLE that moves part of the depth fluctuation from left- to right-going: still
    conservative (amdq + apdq unchanged), but it drains a dry cell ahead of a front.
    (Runs with ``kernel=numpy``, so that the time loop calls this ``solve``.)"""

    def solve(self, q_l, q_r, aux_l, aux_r):
        waves, speeds, amdq, apdq = super().solve(q_l, q_r, aux_l, aux_r)
        shift = 0.5 * (np.abs(amdq[0]) + np.abs(apdq[0]))
        amdq, apdq = amdq.copy(), apdq.copy()
        amdq[0] -= shift
        apdq[0] += shift
        return waves, speeds, amdq, apdq


@dataclass(frozen=True)
class LeakyHydrostaticHLL(ShallowWaterHydrostaticHLL):
    """hydrostatic-hll whose left-going depth fluctuation is 1 % too large: mass leaks.
    (Runs with ``kernel=numpy``, so that the time loop calls this ``solve``.)"""

    def solve(self, q_l, q_r, aux_l, aux_r):
        waves, speeds, amdq, apdq = super().solve(q_l, q_r, aux_l, aux_r)
        amdq = amdq.copy()
        amdq[0] *= 1.01
        return waves, speeds, amdq, apdq


def test_a_negative_depth_stops_the_run_naming_time_cell_and_values():
    sim = clawlike.simulation("dam-break", h_right=0.0, frames=2, kernel="numpy",
                              riemann_solver=ShiftingHLLE(g=1.0))
    with pytest.raises(UnphysicalStateError) as info:
        sim.run()
    message = str(info.value)
    assert "negative depth" in message and f"t={sim.t:.9g} s" in message
    cell = int(message.split("cell ")[1].split(" ")[0])
    # the guard's threshold, exact by its definition: below -dry_tolerance (1e-6 m for
    # dam-break), timeloop/guards.py
    assert sim.q[0, cell] < -1e-6 and f"h={sim.q[0, cell]:.6g}" in message


def test_a_mass_leak_stops_the_run_naming_time_cell_and_values():
    """The bowl has walls and no source: its mass may not move (to 1e-10 relative)."""
    sim = clawlike.simulation("bowl", frames=2, kernel="numpy",
                              riemann_solver=LeakyHydrostaticHLL(g=9.81))
    with pytest.raises(UnphysicalStateError) as info:
        sim.run()
    message = str(info.value)
    assert "mass drifted" in message and f"t={sim.t:.9g} s" in message
    assert "between cells" in message and "h=" in message and "hu=" in message
    assert sim.steps <= 2  # caught at once, not after the garbage grew


def test_the_command_exits_3_and_keeps_the_frames_written(tmp_path, monkeypatch, capsys):
    """`clawlike run ... -o` with a solver that drains a dry cell: exit 3, one line, and the
    frames before the failure readable in the partial file."""
    original = riemann_solvers.get
    monkeypatch.setattr(riemann_solvers, "get",
                        lambda key: ShiftingHLLE if key == "shifting" else original(key))
    target = tmp_path / "run.nc"
    status = main(["run", "dam-break", "--set", "h_right=0", "--solver", "shifting",
                   "--set", "kernel=numpy",
                   "--set", "output_times=0.001,0.002,2", "--quiet", "-o", str(target)])
    err = capsys.readouterr().err
    assert status == 3
    assert err.count("\n") == 1 and "negative depth" in err and "cell" in err
    partial = next(tmp_path.glob("run.nc*"))
    # exact: the frame at t = 0 was written first
    assert open_run(partial).sizes["time"] >= 1


def test_frozen_speeds_outside_the_window_are_their_maximum(rng):
    """The window's block maxima (``freeze_speeds``) against the plain definition, on random moves:
    after each move the returned speed is the largest recorded max|s| of the interfaces outside
    the new window (0 if none was recorded). Interfaces are recorded as they leave; the speeds
    of each window's solve are random."""
    from clawlike.timeloop.window import FROZEN_BLOCK, NUM_GHOST, freeze_speeds, frozen_speeds

    n = 7 * FROZEN_BLOCK + 13  # cells: partial blocks at both ends
    interfaces = n + 2 * NUM_GHOST - 1
    end = 2 * NUM_GHOST - 1
    frozen, recorded = frozen_speeds(interfaces), np.zeros(interfaces)
    lo, hi, outside = 0, n, 0.0
    for _ in range(600):
        # magnitudes spread over 4 decades, so that a wrongly recorded interface can show
        speeds = rng.uniform(-1.0, 1.0, (2, hi - lo + end)) * 10.0 ** rng.uniform(-2.0, 2.0)
        if rng.random() < 0.1:  # a jump anywhere
            new_lo = int(rng.integers(0, n))
            new_hi = int(rng.integers(new_lo, n + 1))
        else:  # or each edge moving by up to 6 cells, as a window does
            new_lo = int(np.clip(lo + rng.integers(-6, 7), 0, n))
            new_hi = int(np.clip(hi + rng.integers(-6, 7), new_lo, n))
        for g in [*range(lo, min(new_lo, hi + end)), *range(max(new_hi + end, lo), hi + end)]:
            recorded[g] = np.abs(speeds[:, g - lo]).max()
        expected = max(recorded[:new_lo].max(initial=0.0),
                       recorded[new_hi + end:].max(initial=0.0))
        outside = freeze_speeds(frozen, speeds, lo, hi, new_lo, new_hi, outside)
        assert outside == expected
        # and every recorded speed outside the new window is the one recorded last
        np.testing.assert_array_equal(frozen[0, :new_lo], recorded[:new_lo])
        np.testing.assert_array_equal(frozen[0, new_hi + end:], recorded[new_hi + end:])
        lo, hi = new_lo, new_hi
