"""Property tests (hypothesis): contracts that must hold for every random physical input.

The identities (amdq + apdq = f(q_r) − f(q_l), Σ f-waves = the flux jump, kernel = NumPy
solve, the mass budget of a source step) hold exactly in exact arithmetic; the tolerance
1e-12 × the size of the terms bounds the round-off of the few dozen operations involved.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import clawlike
from clawlike.registry import riemann_solvers
from clawlike.source_base import SourceContext, advance_source

pytestmark = pytest.mark.validation

SHALLOW = [name for name, cls in riemann_solvers.items() if cls.components == ("h", "hu")]

depth = st.one_of(st.just(0.0), st.floats(1e-8, 10.0))
velocity = st.floats(-5.0, 5.0)
states = st.lists(st.tuples(depth, velocity, depth, velocity, st.floats(0.0, 2.0),
                            st.floats(0.0, 2.0)), min_size=1, max_size=20)


DRY_TOLERANCE = 1e-6  # the solvers' default: below it a cell has no velocity


def arrays(rows, flat_bed):
    a = np.array(rows, dtype=float).T
    h_l, u_l, h_r, u_r, b_l, b_r = a
    if flat_bed:
        b_r = b_l
    # a dry cell carries no momentum (the solvers take u = 0 there)
    u_l = np.where(h_l > DRY_TOLERANCE, u_l, 0.0)
    u_r = np.where(h_r > DRY_TOLERANCE, u_r, 0.0)
    return (np.array([h_l, h_l * u_l]), np.array([h_r, h_r * u_r]),
            b_l[None].copy(), b_r[None].copy())


@settings(max_examples=60, deadline=None)
@given(rows=states, name=st.sampled_from(SHALLOW), flat=st.booleans())
@example(rows=[(0.0, 0.0, 1.192092896e-07, 0.0, 0.0, 0.0)], name="roe", flat=True)  # dry pair
@example(rows=[(0.0, 0.0, 1e-06, 0.0, 0.0, 0.0)], name="augmented", flat=True)  # h_r = h_dry
@example(rows=[(0.0, 0.0, 1e-06, 0.0, 0.0, 0.0)], name="fwave", flat=True)  # both <= h_dry
def test_shallow_water_solvers_keep_their_contract(rows, name, flat):
    solver = riemann_solvers.get(name)(g=9.81)
    q_l, q_r, aux_l, aux_r = arrays(rows, flat)
    n = q_l.shape[1]
    waves, speeds, amdq, apdq = solver.solve(q_l, q_r, aux_l, aux_r)
    assert waves.shape == (2, solver.num_waves, n)
    assert speeds.shape == (solver.num_waves, n)
    assert amdq.shape == apdq.shape == (2, n)
    for out in (waves, speeds, amdq, apdq):
        assert np.all(np.isfinite(out))
    if flat:
        flux_jump = solver.flux(q_r, aux_r) - solver.flux(q_l, aux_l)
        scale = 1.0 + np.abs(solver.flux(q_l, aux_l)) + np.abs(solver.flux(q_r, aux_r))
        if solver.fwave:
            # augmented takes a side with h <= h_dry as empty (GeoClaw's convention, its
            # Notes: "a dry side has h = hu = 0"), so its f-waves leave out that side's
            # pressure flux ½ g h² <= ½ g h_dry² ≈ 4.9e-12 (found by hypothesis at h_r = h_dry);
            # fwave likewise returns no waves when both sides are at or below h_dry
            # (fwave_interface; found by hypothesis in session 5's CI at h_l = 0, h_r = h_dry)
            empty = [np.where(q[0] <= solver.dry_tolerance, 0.5 * solver.g * q[0] ** 2, 0.0)
                     for q in (q_l, q_r)] if name in ("augmented", "fwave") else [np.zeros(n)] * 2
            dry_floor = np.array([np.zeros(n), empty[0] + empty[1]])
            assert np.all(np.abs(waves.sum(axis=1) - flux_jump) <= 1e-12 * scale + dry_floor)
        elif solver.conservative:
            # a Roe sound speed floored at ĉ² = g max(h̄, h_dry) (before 7e1ac31) makes
            # A^-ΔQ + A^+ΔQ misses the momentum flux jump by g (h_dry − h̄) Δh where
            # h̄ = (h_l + h_r)/2 < h_dry (at most g h_dry² ≈ 1e-11), and by nothing elsewhere
            h_bar = 0.5 * (q_l[0] + q_r[0])
            shortfall = solver.g * np.maximum(solver.dry_tolerance - h_bar, 0.0)
            floor = np.array([np.zeros_like(h_bar), shortfall * np.abs(q_r[0] - q_l[0])])
            assert np.all(np.abs(amdq + apdq - flux_jump) <= 1e-12 * scale + floor)
    kernel = solver.kernel()
    if kernel is not None:
        out = [np.zeros_like(waves), np.zeros_like(speeds), np.zeros_like(amdq),
               np.zeros_like(apdq)]
        kernel[0](q_l, q_r, aux_l, aux_r, kernel[1], *out)
        for a, b in zip(out, (waves, speeds, amdq, apdq), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), mu=st.floats(0.0, 1.0), ls=st.floats(0.0, 0.5),
       a=st.floats(0.5, 20.0), wedge=st.sampled_from(["curved", "straight", "none"]),
       t=st.floats(0.0, 1.0), dt=st.floats(1e-5, 1e-2), theta=st.floats(0.0, 40.0),
       integrator=st.sampled_from(["exact", "euler", "rk2"]))
def test_random_source_steps_keep_depth_and_mass_budget(seed, mu, ls, a, wedge, t, dt, theta,
                                                         integrator):
    """Every granular source step keeps h >= 0, and ∫(h + b) changes only by what the
    sources declare they add (rain) or clip (positivity), to round-off."""
    problem, run_settings = clawlike.configure(
        "sedimenting-collapse", {"mu": mu, "Ls": ls, "a": a, "wedge": wedge, "theta": theta,
                                 "dx": 0.01, "integrator": integrator})
    grid = problem.grid(run_settings.nx, run_settings.dx)
    rng = np.random.default_rng(seed)
    h = np.where(rng.random(grid.num_cells) < 0.3, 0.0, rng.uniform(0.0, 0.5, grid.num_cells))
    q = np.asfortranarray([h, h * rng.uniform(-3.0, 3.0, grid.num_cells)])
    aux = np.asfortranarray(rng.uniform(0.0, 0.2, (1, grid.num_cells)))
    budget = {"added": 0.0}
    for source in problem.sources(run_settings):
        before = (q[0].sum() + aux[0].sum()) * grid.dx
        added = budget.get("added", 0.0) + budget.get("clipped", 0.0)
        ctx = SourceContext(q, aux, grid.centers, grid.dx, slice(0, grid.num_cells),
                            source.initial_memory(), budget)
        advance_source(source, ctx, t, dt, run_settings.integrator)
        assert np.all(np.isfinite(q))
        assert q[0].min() >= 0.0, type(source).__name__
        after = (q[0].sum() + aux[0].sum()) * grid.dx
        declared = budget.get("added", 0.0) + budget.get("clipped", 0.0) - added
        assert abs(after - before - declared) <= 1e-12 * max(1.0, before), type(source).__name__


def test_roe_dry_pair_keeps_the_flux_jump():
    """Both sides dry (h_l = 0, h_r = 1.19e-7 < h_dry = 1e-6; found by hypothesis). The Roe
    sound-speed floor used to miss the momentum flux jump by g (h_dry − h̄) Δh; since
    commit e3ae0d2 (branch riemann) roe solves interfaces with a dry side by HLLE, whose
    fluctuations sum to the flux jump (conservation, to round-off of the 1e-12 terms)."""
    solver = riemann_solvers.get("roe")(g=9.81)
    h_r = 1.192092896e-07
    q_l, q_r = np.zeros((2, 1)), np.array([[h_r], [0.0]])
    no_aux = np.zeros((1, 1))
    _, _, amdq, apdq = solver.solve(q_l, q_r, no_aux, no_aux)
    jump = solver.flux(q_r, no_aux) - solver.flux(q_l, no_aux)
    assert abs((amdq + apdq - jump)[0, 0]) <= 1e-22
    assert abs((amdq + apdq - jump)[1, 0]) <= 1e-9 * abs(jump[1, 0])
