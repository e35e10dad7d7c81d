"""The compiled step driver against the Python path (the reference), bitwise.

:mod:`clawlike.timeloop.compiled_step` advances a run whose parts are all built-ins in
one compiled call per output time. It must give the same run to the bit as the Python
path of :class:`~clawlike.timeloop.Simulation` (``sim.compiled_step = False``), an
independent implementation of the same loop: every frame, the times, the summary, the
sources' memory, the budget and the monitor's memory. The flagship also checks its
validation numbers (README, "The sedimenting collapse": x_∞ = 0.803 m, t_xf = 0.630 s,
t_∞ = 0.712 s, 1583 steps, mass error ~1e-16; recorded at 27eca94 before the driver,
the steps re-pinned at 540c4fd).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import clawlike
from clawlike.driver_codes import pairwise_sum

TIMING_KEYS = ("wall_time_s", "ns_per_cell_step", "compile_time_s")


def both_paths(problem, **values):
    """The run by the Python path and by the compiled driver; the two simulations too."""
    runs = []
    for compiled in (False, True):
        sim = clawlike.simulation(problem, **values)
        sim.compiled_step = compiled
        runs.append((sim, sim.run()))
    (python_sim, python_run), (driver_sim, driver_run) = runs
    return python_sim, python_run, driver_sim, driver_run


def assert_same_run(python_sim, python_run, driver_sim, driver_run):
    assert np.array_equal(python_run.times, driver_run.times)
    assert np.array_equal(python_run.frames_q, driver_run.frames_q)
    assert np.array_equal(python_run.frames_aux, driver_run.frames_aux)
    for name, (values, _, _) in python_run.diagnostics.items():
        assert np.array_equal(values, driver_run.diagnostics[name][0], equal_nan=True), name
    for key, value in python_run.summary.items():
        if key in TIMING_KEYS:
            continue
        other = driver_run.summary[key]
        assert value == other or (isinstance(value, float) and math.isnan(value)
                                  and math.isnan(other)), key
    assert python_sim.memory == driver_sim.memory
    assert python_sim.budget == driver_sim.budget
    assert getattr(python_sim.monitor, "memory", None) == getattr(driver_sim.monitor,
                                                                  "memory", None)
    assert python_sim.window == driver_sim.window


@pytest.mark.validation
def test_flagship_is_bitwise_the_python_path_and_keeps_its_numbers():
    python_sim, python_run, driver_sim, driver_run = both_paths("sedimenting-collapse")
    assert python_sim._stepper() is None and driver_sim._stepper() is not None
    assert_same_run(python_sim, python_run, driver_sim, driver_run)
    summary = driver_run.summary
    # README "The sedimenting collapse" (numbers of the Python path at 27eca94; t_xf, t∞ and
    # the steps re-pinned at commit 540c4fd, branch sonic: hydrostatic-hll's sonic flux on a
    # flat bed; they were 0.6306 s, 0.71203 s and 1578); each abs is half a unit in the last
    # digit given
    assert summary["runout_m"] == pytest.approx(0.803, abs=5e-4)
    assert summary["front_stop_time_s"] == pytest.approx(0.6301, abs=5e-5)
    assert summary["static_time_s"] == pytest.approx(0.71196, abs=5e-6)
    assert summary["steps"] == 1583
    assert abs(summary["mass_error_rel"]) < 1e-14  # the budget closes to round-off


# Each case compiles a step driver of its own: 30 s a case from an empty cache on the loaded
# 2-core machine (CI's cache is always empty), so four of them are slow (CI runs them with
# -m slow); the flagship test above and the first and fourth cases stay in the default run.
SLOW = pytest.mark.slow


@pytest.mark.parametrize("problem, values", [
    ("dam-break", {"nx": 100}),  # roe, second order, no window (100 cells: 1/16 of the work)
    pytest.param("dam-break", {"h_right": 0.0, "solver": "hydrostatic-hll", "nx": 200},
                 marks=SLOW),                                 # dry: window
    pytest.param("mangeney", {"dx": 2.0, "t_final": 2.0}, marks=SLOW),  # Coulomb friction
    ("sedimenting-collapse", {"dx": 4e-3, "length": 0.5}),   # flow leaves the channel
    pytest.param("sedimenting-collapse", {"dx": 4e-3, "order": 2, "wedge": "straight"},
                 marks=SLOW),                                 # + the clip
    pytest.param("larrieu-collapse", {"dx": 4e-3}, marks=SLOW),  # rain and friction only
    # a term's own compiled integrators in the driver (session 6)
    pytest.param("larrieu-collapse", {"dx": 4e-3, "friction": "pouliquen", "t_final": 0.5},
                 marks=SLOW),                                 # Pouliquen TR-BDF2
    pytest.param("sedimenting-collapse", {"dx": 0.01, "integrator": "rk2"},
                 marks=SLOW),                                 # Coulomb rk2
])
def test_other_problems_are_bitwise_the_python_path(problem, values):
    python_sim, python_run, driver_sim, driver_run = both_paths(problem, **values)
    assert driver_sim._stepper() is not None
    assert_same_run(python_sim, python_run, driver_sim, driver_run)


@pytest.mark.parametrize("problem, values", [
    ("sedimenting-collapse", {"splitting": "strang"}),  # a rejected step must undo a half
                                                       # source step: Python
    ("sedimenting-collapse", {"solver": "fwave", "prelayer": 1e-8}),  # no window kernel
    ("larrieu-collapse", {"friction": "pouliquen", "integrator": "rk2"}),  # a generic
                                                                          # integrator
])
def test_a_run_with_a_python_part_keeps_the_python_path(problem, values):
    sim = clawlike.simulation(problem, dx=0.01, **values)
    sim.compiled_step = True
    assert sim._stepper() is None


@pytest.mark.parametrize("size", [0, 1, 7, 8, 9, 127, 128, 129, 1000, 4099, 20011])
def test_pairwise_sum_is_numpys_sum(size):
    """The driver's outflow and mass sums are ``float(row[a:b].sum())`` to the bit."""
    row = np.asfortranarray(np.random.default_rng(size).random((2, size + 3)) * 1e3)[0]
    assert pairwise_sum(row, 2, size) == float(row[2 : 2 + size].sum())
