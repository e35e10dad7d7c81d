"""The compiled granular sources and collapse monitor compute what the NumPy paths compute.

Each source's compiled update (``ctx.compiled``) must equal its NumPy update bit for bit on
random states (dry, empty and, for the clip, negative cells included). Whole runs of the
default compiled path (the solver's window kernel, the compiled ghost fill, sources and
monitor) equal the plain-NumPy runs bit for bit: frames, times, step counts and every
summary value except the wall-clock ones.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import clawlike
from clawlike.registry import problems
from clawlike.settings import RunSettings
from clawlike.source_base import SourceContext
from clawlike.sources.granular import (
    CoulombFriction,
    PositivityClip,
    RainingColumn,
    Sedimentation,
    WedgeRemoval,
)

NUM_GHOST = 2
#: Round-off bound of the monitor's mass drift (a sum of O(10³) rounded terms of O(1))
ROUND_OFF = 1e-14
TIMING_KEYS = ("wall_time_s", "ns_per_cell_step", "compile_time_s")


def solver_layout(q, aux):
    """Views of Fortran-ordered ghosted arrays, the layout the solver hands to sources."""
    qbc = np.zeros((q.shape[0], q.shape[1] + 2 * NUM_GHOST), order="F")
    auxbc = np.zeros((aux.shape[0], aux.shape[1] + 2 * NUM_GHOST), order="F")
    qbc[:, NUM_GHOST:-NUM_GHOST], auxbc[:, NUM_GHOST:-NUM_GHOST] = q, aux
    return qbc[:, NUM_GHOST:-NUM_GHOST], auxbc[:, NUM_GHOST:-NUM_GHOST]


def random_state(rng, n=200, negative=False):
    """Depths over five decades with dry, exactly empty and thin cells; any velocity sign."""
    h = 10.0 ** rng.uniform(-8.0, -0.5, n)
    h[rng.random(n) < 0.15] = 0.0
    h[rng.random(n) < 0.1] = 5e-7  # below h_dry = 1e-6
    if negative:
        h[rng.random(n) < 0.2] *= -1e-3
    hu = h * rng.uniform(-3.0, 3.0, n)
    hu[rng.random(n) < 0.1] = 0.0  # at rest
    b = np.where(rng.random(n) < 0.5, rng.uniform(0.0, 0.1, n), 0.0)
    return solver_layout(np.array([h, hu]), b[None, :])


def both_paths(source, q, aux, t, dt, active=None, memory=None):
    """Apply one step on each path to copies; return the two (q, aux, memory, budget)."""
    x = (np.arange(q.shape[1]) + 0.5) * 1e-3
    out = []
    for compiled in (True, False):
        qc, auxc = solver_layout(q, aux)
        ctx = SourceContext(
            qc,
            auxc,
            x,
            1e-3,
            active or slice(0, q.shape[1]),
            copy.deepcopy(memory if memory is not None else source.initial_memory()),
            {"added": 0.25},
            compiled,
        )
        source.step_exact(ctx, t, dt)
        out.append((qc, auxc, ctx.memory, ctx.budget))
    return out


def assert_same(fast, reference):
    for a, b in zip(fast[:2], reference[:2], strict=True):
        np.testing.assert_array_equal(a, b)
    assert fast[2] == reference[2] and fast[3] == reference[3]


@pytest.mark.parametrize(
    "source",
    [
        CoulombFriction(mu=0.4),
        CoulombFriction(slope=25.0, mu=0.3),
        CoulombFriction(slope=-30.0, mu=0.2),
        CoulombFriction(slope=10.0, mu=0.0),
    ],
    ids=["flat", "slope_above_friction", "uphill_slope", "frictionless_slope"],
)
@pytest.mark.parametrize("dt", [1e-4, 0.05])
def test_coulomb_friction_paths_agree(source, dt, rng):
    q, aux = random_state(rng)
    assert_same(*both_paths(source, q, aux, 0.0, dt, active=slice(7, 181)))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_coulomb_friction_keeps_a_non_finite_momentum_for_the_guard(bad, rng):
    # a wet cell's NaN or infinite momentum must come out non-finite on both paths (the
    # guard then reports the step), never as a finite value made up by the friction
    q, aux = random_state(rng)
    wet = np.flatnonzero(q[0] > 1e-3)[:3]
    q[1, wet] = bad
    for source in (CoulombFriction(mu=0.4), CoulombFriction(slope=25.0, mu=0.3)):
        fast, reference = both_paths(source, q, aux, 0.0, 1e-3)
        assert_same(fast, reference)
        assert not np.isfinite(fast[0][1, wet]).any()


@pytest.mark.parametrize("momentum", [True, False])
@pytest.mark.parametrize("t", [0.0, 0.2, 0.3555])
def test_rain_paths_agree(momentum, t, rng):
    rain = RainingColumn(lock_width=0.0905, rain_depth=0.621, momentum=momentum)
    q, aux = random_state(rng)
    fast, reference = both_paths(rain, q, aux, t, 3e-3)
    assert_same(fast, reference)
    # exact property, no tolerance: the budget starts at 0.25 (both_paths) and a step
    # before the rain time t_r adds a positive volume
    assert fast[3]["added"] > 0.25 or t >= rain.rain_time


@pytest.mark.parametrize("momentum", [True, False])
@pytest.mark.parametrize("depth_rate", [0.2, 50.0])  # 50 m/s: whole cells go to the deposit
def test_sedimentation_paths_agree(momentum, depth_rate, rng):
    source = Sedimentation(
        rate=depth_rate, rate_fall=0.5 * depth_rate, fall_time=0.1, momentum=momentum
    )
    q, aux = random_state(rng)
    assert_same(*both_paths(source, q, aux, 0.099, 2e-3, active=slice(3, 190)))


@pytest.mark.parametrize("shape", ["curved", "straight"])
@pytest.mark.parametrize("momentum", [True, False])
def test_wedge_removal_paths_agree(shape, momentum, rng):
    wedge = WedgeRemoval(lock_width=0.05, shape=shape, momentum=momentum)
    q, aux = random_state(rng)
    q[0, 0] = wedge.critical_height + 0.01  # the event is due
    q[0, 120:] = np.minimum(q[0, 120:], 1e-5)  # a front inside the grid
    aux[0, 120:] = 0.0
    fast, reference = both_paths(wedge, q, aux, 0.05, 1e-3)
    assert_same(fast, reference)
    assert fast[2]["wedge_time"] == 0.05 + 1e-3
    # and owned by the sedimentation: the removal step sediments nothing, the next does
    sed = Sedimentation(rate=0.2, wedge=wedge, momentum=momentum)
    fast, reference = both_paths(sed, q, aux, 0.05, 1e-3)
    assert_same(fast, reference)
    fast, reference = both_paths(sed, fast[0], fast[1], 0.051, 1e-3, memory=fast[2])
    assert_same(fast, reference)


def test_positivity_clip_paths_agree(rng):
    q, aux = random_state(rng, negative=True)
    fast, reference = both_paths(PositivityClip(), q, aux, 0.0, 1e-3, active=slice(5, 170))
    assert_same(fast, reference)
    assert fast[3]["clipped"] > 0.0
    assert fast[0][0, 5:170].min() >= 0.0


def compare_runs(fast, reference):
    """Bitwise equal frames, times and summaries (NaN equal to NaN), timings excepted."""
    for a, b in ((fast.frames_q, reference.frames_q), (fast.frames_aux, reference.frames_aux),
                 (fast.times, reference.times)):
        np.testing.assert_array_equal(a, b)
    for key, value in reference.summary.items():
        if key in TIMING_KEYS:
            continue
        got = fast.summary[key]
        assert got == value or (value != value and got != got), key


SCENES = {
    "default": {},
    "second_order_with_clip": {"order": 2},
    "larrieu": {"problem": "larrieu-collapse"},
    "prelayer_fwave": {"solver": "fwave", "prelayer": 1e-8},
    "straight_wedge_two_stage": {"wedge": "straight", "Ls_fall": 0.35},
}


@pytest.mark.parametrize("scene", SCENES, ids=list(SCENES))
def test_whole_run_bitwise_equal(scene):
    """The default compiled path, window kernel included, against the plain-NumPy path."""
    values = {"dx": 4e-3, **SCENES[scene]}
    problem = values.pop("problem", "sedimenting-collapse")
    fast = clawlike.run(problem, **values)
    reference = clawlike.run(problem, kernel="numpy", **values)
    assert fast.summary["steps"] == reference.summary["steps"]
    compare_runs(fast, reference)


@pytest.mark.parametrize(
    "values",
    [{}, {"prelayer": 1e-8, "solver": "fwave"}, {"problem": "larrieu-collapse"}, {"length": 0.5}],
    ids=["default", "prelayer", "larrieu", "flow_leaves_the_channel"],
)
def test_compiled_monitor_equals_numpy_monitor_at_every_step(values):
    values = {"dx": 4e-3, **values}
    sim = clawlike.simulation(values.pop("problem", "sedimenting-collapse"), **values)
    sim.compiled_step = False  # the Python loop calls after_step at every step
    fast = sim.monitor
    reference = copy.deepcopy(fast)
    reference.far_field = None  # the whole-grid NumPy scan
    mass = fast.expected_mass(10.0)
    original = fast.after_step

    def both(t, q, aux):
        stop = original(t, q, aux)
        assert reference.after_step(t, q, aux) == stop
        got, want = dict(fast.memory), dict(reference.memory)
        del got["extent"], want["extent"]  # only the compiled scan keeps it
        assert abs(got.pop("mass_drift") - want.pop("mass_drift")) <= ROUND_OFF * mass
        assert got == want
        return stop

    fast.after_step = both
    sim.run()
    assert fast.memory["extent"] <= sim.grid.num_cells


def test_monitor_scans_only_the_material_extent():
    sim = clawlike.simulation("sedimenting-collapse", dx=4e-3, length=20.0)
    sim.run()
    extent = sim.monitor.memory["extent"]
    front = sim.monitor.memory["front_cell"]
    assert front < extent < 0.1 * sim.grid.num_cells
    assert (sim.q[:, extent:] == 0.0).all() and (sim.aux[:, extent:] == 0.0).all()


def test_switched_off_terms_are_not_built_and_idle_terms_are_skipped():
    problem = problems.get("sedimenting-collapse")(mu=0.0, Ls=0.0, wedge="none")
    settings = RunSettings(solver="hydrostatic-hll", order=1)
    assert [type(s).__name__ for s in problem.sources(settings)] == ["RainingColumn"]
    rain = problem.rain()
    assert not rain.is_idle(0.0, {}) and rain.is_idle(rain.rain_time, {})
    wedge = WedgeRemoval()
    assert not wedge.is_idle(0.0, wedge.initial_memory())
    assert wedge.is_idle(0.0, {"wedge_time": 0.1, "wedge_front": 0.3})
    # a sedimentation whose rate is 0 after the fall stage: idle then, unless the wedge is due
    sed = Sedimentation(rate=0.0, rate_fall=0.3, fall_time=0.2, wedge=wedge)
    assert not sed.is_idle(0.3, sed.initial_memory())
    assert not sed.is_idle(0.1, {"wedge_time": 0.05, "wedge_front": 0.3})
    assert sed.is_idle(0.3, {"wedge_time": 0.05, "wedge_front": 0.3})
