"""Tests written for the mutants that survived benchmarks/mutation.py (issue #15).

Each test checks a kernel against an independent reference (a hand formula, an exact value)
at the point where the surviving mutant differs from the kernel; the mutant it kills is
named in its docstring.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_riemann_contract import ENTROPY_CASES, harten_hyman_by_hand, run_kernel

from clawlike.registry import riemann_solvers
from clawlike.riemann.compiled import max_speed
from clawlike.riemann.shallow_water.after_step import bed_source_time_term
from clawlike.riemann.shallow_water.augmented import middle_state_speeds
from clawlike.wavestep import update_compiled

WINDOWED = [name for name, cls in riemann_solvers.items() if cls().window_kernel() is not None]


@pytest.mark.validation
@pytest.mark.parametrize(("smax", "seen", "s1", "s2", "expected"), [
    (0.5, False, -2.0, 1.0, (2.0, False)),
    (3.0, False, -2.0, 1.0, (3.0, False)),
    (0.0, False, np.nan, 1.0, (None, True)),
    (0.0, False, 1.0, np.nan, (None, True)),
    (0.0, True, 1.0, 2.0, (2.0, True)),
])
def test_max_speed_flags_a_nan_speed_on_either_wave(smax, seen, s1, s2, expected):
    """max_speed against its definition (max of |s|, NaN flag = any NaN so far).

    Kills ``riemann/compiled.py max_speed '|' -> '&'`` (both) and ``'!=' -> '=='``: a NaN on
    one wave only must set the flag, and a flag already set must stay set. Exact values (a max
    of exact inputs and booleans), no tolerance.
    """
    value, flag = max_speed(smax, seen, s1, s2)
    assert bool(flag) is expected[1]
    if expected[0] is not None:
        assert value == expected[0]


@pytest.mark.validation
@pytest.mark.parametrize("name", WINDOWED)
def test_window_kernel_returns_nan_for_a_nan_state(name, rng):
    """A NaN state in the window gives max|s| = NaN (the time loop's non-finite stop reads it).

    Exact: the window kernels' contract (their docstrings: "max|s| is NaN if a speed is NaN").
    The NaN cell is away from the window's ends and followed by finite cells, so a kernel
    that forgot the flag would return the finite max of the other interfaces. The NaN is in
    the momentum: hydrostatic-hll's reconstruction max(0, h + b - b*) takes a NaN *depth* as
    dry and returns finite speeds (found writing this test, reported in issue #15's notes;
    the NaN stays in q, where the time loop's non-finite check sees it).
    """
    solver = riemann_solvers.get(name)()
    m = 41
    q = np.asfortranarray(rng.uniform(0.5, 2.0, (solver.num_eqn, m)))
    q[1, 17] = np.nan
    aux = np.asfortranarray(np.zeros((solver.num_aux, m)))
    n = m - 1
    out = [np.zeros((solver.num_eqn, solver.num_waves, n)), np.zeros((solver.num_waves, n)),
           np.zeros((solver.num_eqn, n)), np.zeros((solver.num_eqn, n))]
    window, params = solver.window_kernel()
    assert np.isnan(window(q, aux, params, *out))


@pytest.mark.validation
def test_roe_entropy_fix_at_g_9_81_where_g_h_cubed_exceeds_one():
    """The Harten-Hyman fluctuations by hand (test_riemann_contract.harten_hyman_by_hand) on
    the transonic cases of test_riemann_contract scaled to g = 9.81 and depths × 2 (h × 2,
    u × √(2g): the same Froude numbers, so the same waves are transonic), where
    g h_m³ ≈ 27 > 1 and no depth is 1.

    Kills, in ``roe.py roe_interface``: ``hu_m * hu_m -> hu_m / hu_m`` in the transonic
    pre-test hu_m² > g h_m³ (at g = 1 and h < 1 the mutated test 1 > g h_m³ still lets every
    transonic case through; at g h_m³ > 1 it skips the fix), and ``g * max(h_l, 0) -> g / ..``
    in c_l (equal at g·h = g/h, i.e. h = 1, the depth of the g = 1 cases). Tolerance: the
    same formulas in another order of operations, round-off (1e-14 relative, as there).
    """
    g, depth = 9.81, 2.0
    scale = math.sqrt(g * depth)
    cases = [((h_l * depth, u_l * scale), (h_r * depth, u_r * scale), fixed)
             for (h_l, u_l), (h_r, u_r), fixed in ENTROPY_CASES]
    solver = riemann_solvers.get("roe")(g=g, entropy_fix=True)
    q_l = np.array([[h, h * u] for (h, u), _, _ in cases]).T.copy()
    q_r = np.array([[h, h * u] for _, (h, u), _ in cases]).T.copy()
    no_aux = np.zeros((0, len(cases)))
    for path in (solver.solve, lambda *a: run_kernel(solver, *a)):
        _, _, amdq, apdq = path(q_l, q_r, no_aux, no_aux)
        for j, ((h_l, u_l), (h_r, u_r), transonic) in enumerate(cases):
            want_m, want_p, fixed = harten_hyman_by_hand(h_l, u_l, h_r, u_r, g)
            assert fixed == transonic
            np.testing.assert_allclose(amdq[:, j], want_m, rtol=1e-14, atol=1e-14)
            np.testing.assert_allclose(apdq[:, j], want_p, rtol=1e-14, atol=1e-14)


@pytest.mark.validation
@pytest.mark.parametrize("name", WINDOWED)
def test_window_kernel_speeds_on_uniform_runs_of_equal_depth_and_other_momentum(name):
    """Uniform runs (h, hu) = (1, 0.2), then (1, 0.5): at every interface inside a run the
    waves are zero and the speeds are the exact u ∓ √(g h) of that run's state.

    Kills ``roe.py _roe_window_kernel: hu_l == quiet_hu -> !=``: the window kernel reuses the
    speeds of the last uniform interface only if the state is the same; the mutant reuses
    those of (1, 0.2) in the run of (1, 0.5), which has the same depth. Tolerance: u ∓ √(g h)
    in a few rounded operations (Roe averages of equal states: √h·u·2/(2√h)), 1e-15 abs.
    """
    g = 9.81
    solver = riemann_solvers.get(name)(g=g)
    states = [(1.0, 0.2)] * 4 + [(1.0, 0.5)] * 4
    q = np.asfortranarray(np.array(states).T)
    aux = np.asfortranarray(np.zeros((solver.num_aux, q.shape[1])))
    n = q.shape[1] - 1
    out = [np.zeros((solver.num_eqn, solver.num_waves, n)), np.zeros((solver.num_waves, n)),
           np.zeros((solver.num_eqn, n)), np.zeros((solver.num_eqn, n))]
    window, params = solver.window_kernel()
    window(q, aux, params, *out)
    waves, speeds = out[0], out[1]
    for i in (0, 1, 2, 4, 5, 6):  # interfaces inside a run (3 joins the two runs)
        h, hu = states[i]
        c = math.sqrt(g * h)
        np.testing.assert_allclose(speeds[:, i], [hu / h - c, hu / h + c], rtol=0, atol=1e-15)
        np.testing.assert_array_equal(np.abs(waves[:, :, i]), 0.0)


@pytest.mark.validation
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize(("num_eqn", "second_order"), [(1, False), (1, True), (2, True)])
def test_update_compiled_reports_a_non_finite_cell(num_eqn, second_order, bad):
    """update_compiled returns False when an updated cell ends non-finite, True otherwise.

    Exact: its documented return value ("True when every updated value is finite"). A NaN or
    inf in one updated cell (6 of cells 2..9), zero waves and fluctuations: the update adds 0,
    so the cell stays non-finite. Kills ``wavestep.py update_compiled: 'bad |=' -> 'bad &='``
    (and the same in _update_two_by_two, the 2×2 path): with &= the flag never turns on.
    """
    m, num_waves = 12, num_eqn
    # Fortran order and every argument given: the time loop's signature, compiled once
    # (an omitted `positive` or C-ordered arrays would compile another specialisation)
    waves = np.zeros((num_eqn, num_waves, m - 1), order="F")
    speeds = np.ones((num_waves, m - 1), order="F")
    amdq, apdq = np.zeros((num_eqn, m - 1), order="F"), np.zeros((num_eqn, m - 1), order="F")
    q = np.ones((num_eqn, m), order="F")
    assert update_compiled(q, waves, speeds, amdq, apdq, 0.1, second_order, 4, False, -1)
    q[num_eqn - 1, 6] = bad
    assert not update_compiled(q, waves, speeds, amdq, apdq, 0.1, second_order, 4, False, -1)


# --- George's middle-state estimates (augmented.py middle_state_speeds) ---------------------

def _toro_wave_function(h, h_k, g):
    """Toro (2001, §5.3) f_K(h): the velocity jump across a rarefaction (h <= h_K) or shock."""
    if h <= h_k:
        return 2.0 * (math.sqrt(g * h) - math.sqrt(g * h_k))
    return (h - h_k) * math.sqrt(0.5 * g * (1.0 / h + 1.0 / h_k))


def _phi(h, h_l, u_l, h_r, u_r, g):
    """φ(h) = f_L(h) + f_R(h) + u_R - u_L, whose root is the exact middle depth h*."""
    return _toro_wave_function(h, h_l, g) + _toro_wave_function(h, h_r, g) + u_r - u_l


def _exact_middle_depth(h_l, u_l, h_r, u_r, g):
    from scipy.optimize import brentq

    return brentq(_phi, 1e-12, 100.0 * max(h_l, h_r), args=(h_l, u_l, h_r, u_r, g),
                  xtol=1e-15, rtol=1e-15)


def _estimated_middle_depth(h_l, u_l, h_r, u_r, g):
    """h_m of middle_state_speeds, recovered from s_2m - s_1m = 2 c_m = 2 √(g h_m)."""
    s_1m, s_2m = middle_state_speeds(h_l, u_l, h_r, u_r, g, 1e-10)
    return (0.5 * (s_2m - s_1m)) ** 2 / g


# (h_l, u_l, h_r, u_r) at g = 9.81 with φ(h_min) < 0 < φ(h_max): a rarefaction on the deep
# side and a shock on the shallow one. No h_max·h_min = 1 (where '/' -> '*' in f_max is exact).
SHOCK_AND_RAREFACTION = [(3.0, 0.0, 1.0, 0.0), (1.0, 0.0, 3.0, 0.0), (2.0, 0.5, 0.4, -0.3),
                         (0.3, 1.0, 1.7, 0.2)]
# φ(h_max) < 0: two shocks (colliding streams); at the first two φ(h_max) is close enough to 0
# that f_max with (h_max + h_min) for (h_max - h_min), or × h_max h_min = 1.5 for /, is positive.
TWO_SHOCKS = [(1.0, 1.0, 1.5, -1.0), (1.5, 0.8, 1.0, -1.2), (0.6, 0.9, 0.5, -0.9)]


@pytest.mark.validation
@pytest.mark.parametrize("state", SHOCK_AND_RAREFACTION)
def test_middle_depth_of_a_shock_and_a_rarefaction_is_george_secant_step(state):
    """George (2008, §3.2): one secant step on φ from h_min to h_max, an upper bound of h*.

    Two references, neither the kernel's code: (1) the secant root
    h_min - φ(h_min)(h_max - h_min)/(φ(h_max) - φ(h_min)) with φ written here from Toro's
    f_K; tolerance 1e-12 relative, round-off (each side is ~20 rounded operations on O(1)
    numbers, ~1e-15 each, and h_m comes back through (s_2m - s_1m)²/4g with |s| / c_m < 5);
    (2) the exact middle depth h* (root of φ by brentq to 1e-15): φ is increasing and
    concave (Toro 2001, §5.3), so its chord lies below it on [h_min, h_max] and its root is
    in [h*, h_max]. Kills ``augmented.py middle_state_speeds f_max: (h_max - h_min) ->
    (h_max + h_min)`` and ``(h_max + h_min) / (h_max h_min) -> * (h_max h_min)`` (mutation
    run 2): both change φ(h_max), the secant's slope, and put the estimate below h*
    (at (3, 0, 1, 0): 1.62 and 1.46 where h* = 1.85 and the secant gives 1.95).
    """
    g = 9.81
    h_l, u_l, h_r, u_r = state
    h_min, h_max = min(h_l, h_r), max(h_l, h_r)
    f_min, f_max = _phi(h_min, *state, g), _phi(h_max, *state, g)
    assert f_min < 0.0 < f_max  # the case is a shock and a rarefaction
    secant = h_min - f_min * (h_max - h_min) / (f_max - f_min)
    estimate = _estimated_middle_depth(*state, g)
    assert estimate == pytest.approx(secant, rel=1e-12)
    exact = _exact_middle_depth(*state, g)
    assert exact <= estimate <= h_max
    # the middle velocity is on the deep side's rarefaction curve, u + 2c (1-wave) or u - 2c
    # (2-wave) carried from that side (Toro 2001, §5.3): kills 71:12, h_l > h_r -> <= (run 7),
    # which takes the other side's invariant; same round-off tolerance
    s_1m, s_2m = middle_state_speeds(h_l, u_l, h_r, u_r, g, 1e-10)
    u_m, c_m = 0.5 * (s_1m + s_2m), 0.5 * (s_2m - s_1m)
    if h_l > h_r:
        on_curve = u_l + 2.0 * math.sqrt(g * h_l) - 2.0 * c_m
    else:
        on_curve = u_r - 2.0 * math.sqrt(g * h_r) + 2.0 * c_m
    assert u_m == pytest.approx(on_curve, rel=1e-12, abs=1e-12)


@pytest.mark.validation
@pytest.mark.parametrize("state", TWO_SHOCKS)
def test_middle_speeds_of_two_shocks_are_one_newton_step_above_both_depths(state):
    """George (2008, §3.2): for two shocks (φ(h_max) < 0) one Newton step on √h from h_max.

    The kernel returns s_1m = u_l - f_L(h_m) - √(g h_m) and s_2m = u_r + f_R(h_m) + √(g h_m)
    (Toro's shock relations at its estimate h_m); the depth each speed stands for is found
    here by inverting that relation (monotone in h). References, neither the kernel's code:
    (1) the exact middle depth h* (root of φ, Toro's f_K written here) exceeds h_max, both
    waves being shocks, and so must both depths, a Newton step up from √h_max where φ < 0 and
    φ is increasing; (2) the Newton step itself with the slope dφ/d√h taken here by a central
    difference of φ, step 1e-6 √h_max: truncation ~1e-12 and cancellation ~1e-16/1e-6 = 1e-10
    relative in the slope, which moves h_m by that fraction of the step h_m - h_max, and the
    inversions by brentq to 1e-15: 1e-8 relative on h_m. Kills ``augmented.py
    middle_state_speeds f_max: (h_max - h_min) -> (h_max + h_min)`` and
    ``(h_max + h_min) / (h_max h_min) -> * (h_max h_min)``: at the first two states the
    mutated f_max is positive (5.1 and 0.14 where φ(h_max) = -0.57), so the kernel takes the
    secant branch, whose depth is at most h_max = 1.5 (h* = 1.61).
    """
    from scipy.optimize import brentq

    g = 9.81
    h_l, u_l, h_r, u_r = state
    h_max = max(h_l, h_r)
    assert _phi(h_max, *state, g) < 0.0  # two shocks
    assert _exact_middle_depth(*state, g) > h_max
    s_1m, s_2m = middle_state_speeds(h_l, u_l, h_r, u_r, g, 1e-10)

    def left(h):
        return u_l - _toro_wave_function(h, h_l, g) - math.sqrt(g * h) - s_1m

    def right(h):
        return u_r + _toro_wave_function(h, h_r, g) + math.sqrt(g * h) - s_2m

    depths = [brentq(f, 1e-12, 100.0 * h_max, xtol=1e-15, rtol=1e-15) for f in (left, right)]

    def psi(xi):  # φ as a function of ξ = √h
        return _phi(xi * xi, *state, g)

    xi0 = math.sqrt(h_max)
    step = 1e-6 * xi0
    slope = (psi(xi0 + step) - psi(xi0 - step)) / (2.0 * step)
    newton = (xi0 - psi(xi0) / slope) ** 2
    assert newton > h_max
    assert depths == pytest.approx([newton, newton], rel=1e-8)


# φ(h_min) > 0: two rarefactions (streams moving apart), at equal and unequal depths and with
# both signs of u_l + u_r, so that s_1m and s_2m differ from u_l - c_l, u_r + c_r and from ±c_m.
TWO_RAREFACTIONS = [(1.0, -1.0, 1.5, 2.0), (2.0, -0.5, 2.0, 1.5), (0.7, 0.3, 1.2, 3.1)]


@pytest.mark.validation
@pytest.mark.parametrize("state", TWO_RAREFACTIONS)
def test_middle_speeds_of_two_rarefactions_are_the_exact_ones(state):
    """Toro (2001, §10.2 two-rarefaction solution): for φ(h_min) > 0 the middle state is
    c* = (c_l + c_r)/2 - (u_r - u_l)/4, u* = (u_l + u_r)/2 + c_l - c_r, exact, and George's
    estimate takes it (speeds s_1m = u* - c*, s_2m = u* + c*). Two references: those closed
    forms, and h* as the root of φ (Toro's f_K written here, brentq to 1e-15). Tolerance
    1e-12 relative: round-off of ~10 operations on O(1) numbers, and brentq's 1e-15 on h*
    moves c* by half that. Kills ``augmented.py middle_state_speeds``: ``f_min > 0`` ->
    ``<=`` (the state then takes the secant step: other speeds, or a division by
    h_max - h_min = 0 at equal depths), ``-du`` -> ``du`` in c_m, and the signs of ``2 c_l``
    and ``2 c_r`` in the returned speeds (mutation run 6: 53:14, 54:31, 55:20, 55:49).
    """
    g = 9.81
    h_l, u_l, h_r, u_r = state
    assert _phi(min(h_l, h_r), *state, g) > 0.0  # two rarefactions
    c_l, c_r = math.sqrt(g * h_l), math.sqrt(g * h_r)
    c_star = 0.5 * (c_l + c_r) - 0.25 * (u_r - u_l)
    u_star = 0.5 * (u_l + u_r) + c_l - c_r
    assert c_star > 0.0  # no vacuum in the middle
    assert c_star * c_star / g == pytest.approx(_exact_middle_depth(*state, g), rel=1e-12)
    s_1m, s_2m = middle_state_speeds(h_l, u_l, h_r, u_r, g, 1e-10)
    assert (s_1m, s_2m) == pytest.approx((u_star - c_star, u_star + c_star), rel=1e-12)


# --- the bed source's Lax-Wendroff term (after_step.py bed_source_time_term) ----------------

def _wave_over_a_bump(m, g=9.81):
    """A wet window of m cells (Δx = 0.1 m): bed b = 0.2 exp(-x²), a 2 cm hump moving right
    on a lake at surface 1 m; its fluctuations from the f-wave solver (the one that uses the
    term). Returns (q, aux, amdq, apdq, dtdx, params, dx)."""
    dx = 0.1
    x = (np.arange(m) - m / 2 + 0.5) * dx
    b = 0.2 * np.exp(-x * x)
    eta = 1.0 + 0.02 * np.exp(-4.0 * (x - 0.3) ** 2)
    h = eta - b
    hu = 0.02 * np.sqrt(g) * np.exp(-4.0 * (x - 0.3) ** 2)
    q = np.asfortranarray(np.array([h, hu]))
    aux = np.asfortranarray(b[None, :])
    solver = riemann_solvers.get("fwave")(g=g)
    _, _, amdq, apdq = solver.solve(q[:, :-1], q[:, 1:], aux[:, :-1], aux[:, 1:])
    params = solver.after_step()[1]
    dtdx = 0.5 / math.sqrt(g * float(h.max()))  # Courant number ~0.5
    return q, aux, np.asfortranarray(amdq), np.asfortranarray(apdq), dtdx, params, dx


@pytest.mark.validation
def test_bed_source_time_term_is_half_dt_squared_psi_q_of_the_steps_own_depth_change():
    """The term is ½ Δt² ψ_q q_t = ½ Δt² (0, -g b_x h_t) with h_t the depth change per unit
    time of the same step's first-order update (wavestep.update_compiled, the code that
    decides which fluctuations a cell receives) and b_x the centred difference of the bed.

    Reference: the Taylor term of the derivation in the function's Notes, evaluated here
    from the update's own Δh (not from the fluctuation indices the kernel uses): in cell i,
    Δ(hu)_i = ½ Δt² (-g (b_i+1 - b_i-1)/(2Δx)) (Δh_i/Δt). Depths unchanged (mass is
    untouched). Tolerance 1e-12 relative to the largest increment: the two sides are the same
    product taken in another order, a few roundings of ~1e-16. Kills ``after_step.py
    bed_source_time_term: apdq[0, i - 1] -> apdq[0, i + 1]`` (mutation run 3, line 89): the
    fluctuation from two interfaces away, which differs wherever the flow is not uniform; the
    wave over the bump (tests/test_hard_cases_bed.py) only sees it as an O(Δx²) change.
    """
    q, aux, amdq, apdq, dtdx, params, dx = _wave_over_a_bump(40)
    g = params[0]
    dt = dtdx * dx
    stepped = q.copy(order="F")
    num_waves = 2
    waves = np.zeros((2, num_waves, q.shape[1] - 1), order="F")
    speeds = np.zeros((num_waves, q.shape[1] - 1), order="F")
    assert update_compiled(stepped, waves, speeds, amdq, apdq, dtdx, False, 0, True, -1)
    h_t = (stepped[0] - q[0]) / dt
    b = aux[0]
    b_x = np.zeros_like(b)
    b_x[1:-1] = (b[2:] - b[:-2]) / (2.0 * dx)
    want = 0.5 * dt * dt * (-g * b_x * h_t)
    want[:2] = want[-2:] = 0.0  # only the updated cells 2 .. m-3 (NUM_GHOST = 2)
    out = q.copy(order="F")
    bed_source_time_term(out, aux, amdq, apdq, dtdx, params)
    np.testing.assert_array_equal(out[0], q[0])
    got = out[1] - q[1]
    assert np.abs(want).max() > 1e-8  # the term is not trivially zero here
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(want).max())


@pytest.mark.validation
def test_bed_source_time_term_changes_only_the_windows_updated_cells():
    """The window is a view of the full ghosted array (timeloop.Simulation: qbc[:, lo:lo+m]),
    and the term may change only its updated cells NUM_GHOST .. m-NUM_GHOST-1 (its
    docstring): the cells beyond are ghost cells or, in a windowed run, real cells of the
    domain. Exact (no arithmetic on the cells that must not change): the parent arrays around
    the window hold wet cells and non-zero fluctuations, and every cell outside the updated
    range keeps its bits. Kills ``after_step.py bed_source_time_term: q.shape[1] - NUM_GHOST
    -> q.shape[1] + NUM_GHOST`` (mutation run 3, line 87), which runs the loop 2 NUM_GHOST
    cells further: into the window's last ghost cells and past its end (out of bounds
    without a parent array).
    """
    pad, m = 4, 30
    q, aux, amdq, apdq, dtdx, params, _ = _wave_over_a_bump(m + 2 * pad)
    window = slice(pad, pad + m)
    before = q.copy()
    bed_source_time_term(q[:, window], aux[:, window], amdq[:, pad:pad + m - 1],
                         apdq[:, pad:pad + m - 1], dtdx, params)
    inside = np.arange(pad + 2, pad + m - 2)  # NUM_GHOST = 2
    outside = np.setdiff1d(np.arange(q.shape[1]), inside)
    np.testing.assert_array_equal(q[:, outside], before[:, outside])
    np.testing.assert_array_equal(q[0], before[0])
    assert np.all(q[1, inside] != before[1, inside])  # the term acts where it should


# --- the Euler Roe solver's Harten-Hyman entropy fix (euler_kernels.py _roe_interface) -------

def _euler_roe_by_hand(q_l, q_r, gamma):
    """Roe speeds and waves of the Euler equations, Toro (2009) §11.3.3, eqs. (11.60)-(11.70):
    Roe averages with weights √ρ, then α̃_2 from the energy jump, α̃_1 from the momentum jump,
    α̃_3 = Δρ - α̃_1 - α̃_2 (the kernel takes α̃_3 first and α̃_1 last)."""
    def primitive(q):
        rho, m, energy = q
        u = m / rho
        p = (gamma - 1.0) * (energy - 0.5 * rho * u * u)
        return rho, u, p, (energy + p) / rho

    rho_l, u_l, p_l, h_l = primitive(q_l)
    rho_r, u_r, p_r, h_r = primitive(q_r)
    w_l, w_r = math.sqrt(rho_l), math.sqrt(rho_r)
    u = (w_l * u_l + w_r * u_r) / (w_l + w_r)
    h = (w_l * h_l + w_r * h_r) / (w_l + w_r)
    a = math.sqrt((gamma - 1.0) * (h - 0.5 * u * u))
    d = np.asarray(q_r) - np.asarray(q_l)
    alpha_2 = (gamma - 1.0) / (a * a) * (d[0] * (h - u * u) + u * d[1] - d[2])
    alpha_1 = (d[0] * (u + a) - d[1] - a * alpha_2) / (2.0 * a)
    alpha_3 = d[0] - alpha_1 - alpha_2
    eigenvectors = [np.array([1.0, u - a, h - u * a]), np.array([1.0, u, 0.5 * u * u]),
                    np.array([1.0, u + a, h + u * a])]
    waves = [al * r for al, r in zip((alpha_1, alpha_2, alpha_3), eigenvectors, strict=True)]
    return (u - a, u, u + a), waves


def _sound_speed(q, gamma):
    rho, m, energy = q
    return math.sqrt(gamma * (gamma - 1.0) * (energy - 0.5 * m * m / rho) / rho)


def _conserved(rho, u, p, gamma):
    return (rho, rho * u, p / (gamma - 1.0) + 0.5 * rho * u * u)


@pytest.mark.validation
def test_euler_roe_entropy_fix_splits_a_transonic_3_rarefaction_by_harten_hyman():
    """A pure 3-rarefaction, transonic: q_l on the 3-integral curve through q_r (isentropic,
    u - 2c/(γ-1) constant; Toro 2009 §4.3) with c_l = 0.8 c_r, so u_l + c_l < 0 < u_r + c_r.

    Reference, written here: Roe's waves (Toro 2009 §11.3.3) and Harten & Hyman's (1983)
    split of the 3-wave (LeVeque 2002 §15.3.5): with λ_l = u + c of the Roe state
    q_r - W_3 and λ_r = u_r + c_r, if λ_l < 0 < λ_r then A^-ΔQ = Σ_{p<3} min(s_p, 0) W_p +
    β λ_l W_3 and A^+ΔQ = Σ_{p<3} max(s_p, 0) W_p + (1 - β) λ_r W_3, β = (λ_r - ŝ_3)/(λ_r -
    λ_l). Tolerance 1e-13 relative to |ΔQ|: the same formulas in another order of
    operations, O(1) numbers, round-off. Kills ``euler_kernels.py _roe_interface: u_r + c_r
    -> u_r - c_r`` (run 6, line 117): here u_r - c_r < 0, so the mutant takes the 3-wave as
    not transonic and gives A^+ΔQ its full ŝ_3 W_3 (ŝ_3 = 0.70 > 0) and A^-ΔQ none of it,
    where the split puts β λ_l W_3 (λ_l = -0.19) into A^-ΔQ.
    """
    gamma = 1.4
    rho_r, u_r, p_r = 1.0, 0.0, 1.0
    c_r = math.sqrt(gamma * p_r / rho_r)
    c_l = 0.8 * c_r
    u_l = u_r - 2.0 * (c_r - c_l) / (gamma - 1.0)
    rho_l = rho_r * (c_l / c_r) ** (2.0 / (gamma - 1.0))  # isentropic: c² ∝ ρ^(γ-1)
    p_l = p_r * (rho_l / rho_r) ** gamma
    q_l, q_r = _conserved(rho_l, u_l, p_l, gamma), _conserved(rho_r, u_r, p_r, gamma)
    speeds, waves = _euler_roe_by_hand(q_l, q_r, gamma)
    lam_l = (q_r[1] - waves[2][1]) / (q_r[0] - waves[2][0]) + _sound_speed(
        np.asarray(q_r) - waves[2], gamma)
    lam_r = u_r + c_r
    assert lam_l < 0.0 < lam_r  # transonic
    assert u_r - c_r < 0.0  # where the mutant's test lam_l < u_r - c_r fails
    beta = (lam_r - speeds[2]) / (lam_r - lam_l)
    s_1, s_2, s_3 = speeds
    w_1, w_2, w_3 = waves
    want_m = min(s_1, 0.0) * w_1 + min(s_2, 0.0) * w_2 + beta * lam_l * w_3
    want_p = max(s_1, 0.0) * w_1 + max(s_2, 0.0) * w_2 + (1.0 - beta) * lam_r * w_3
    np.testing.assert_allclose(want_m + want_p, s_1 * w_1 + s_2 * w_2 + s_3 * w_3,
                               rtol=1e-13, atol=1e-13)  # the split keeps A ΔQ
    solver = riemann_solvers.get("euler-roe")(gamma=gamma, entropy_fix=True)
    no_aux = np.zeros((0, 1))
    _, got_speeds, amdq, apdq = solver.solve(np.array(q_l)[:, None], np.array(q_r)[:, None],
                                             no_aux, no_aux)
    scale = 1e-13 * np.abs(np.asarray(q_r) - np.asarray(q_l)).max()
    np.testing.assert_allclose(got_speeds[:, 0], speeds, rtol=0, atol=scale)
    np.testing.assert_allclose(amdq[:, 0], want_m, rtol=0, atol=scale)
    np.testing.assert_allclose(apdq[:, 0], want_p, rtol=0, atol=scale)


# --- the wet/dry wall test (shallow_water/common.py wall_ahead) ------------------------------

def _wall_problem_middle_depth(h, hu, g):
    """HLL middle depth of the wall problem (h, hu) | (h, -hu) (George 2008, §5.2), written
    here from Toro (2001, §10.3): h* = (s_2 h_r - s_1 h_l - (hu_r - hu_l)) / (s_2 - s_1) with
    Einfeldt's s_1 = min(u_l - c_l, û - ĉ), s_2 = max(u_r + c_r, û + ĉ); the Roe averages of
    mirror states are û = 0, ĉ = √(g h)."""
    u, c = hu / h, math.sqrt(g * h)
    s_1 = min(u - c, -c)
    s_2 = max(-u + c, c)
    return (s_2 * h - s_1 * h - (-hu - hu)) / (s_2 - s_1)


# Wet states (h, hu) flowing away from the dry cell (there the Einfeldt speed depends on u),
# h > 1 and h < 1, so that u -> hu·h moves h* either way, |u| = 0.5, 0.6 != 1 (where
# sign·u -> sign/u is exact). h* and the mutants' h* / h*: (2, -1): 1.797; hu·h 1.026,
# sign/u 1.026, sign·u - c (|s| = c while |u| < 2c) 0.987; (0.5, -0.3): 0.3934; 0.948, 1.074,
# 0.927. Each is outside the ±1 % band around h* probed below.
WALL_STATES = [(2.0, -1.0), (0.5, -0.3)]


@pytest.mark.validation
@pytest.mark.parametrize("name", ["augmented", "fwave"])
@pytest.mark.parametrize("state", WALL_STATES)
@pytest.mark.parametrize("dry_side", ["right", "left"])
@pytest.mark.parametrize("step", [0.99, 1.01])
def test_dry_cell_is_a_wall_exactly_when_its_bed_is_above_the_wall_problems_middle_surface(
        name, state, dry_side, step):
    """A wet cell (bed b_w = 0.3) beside a dry one with bed b = b_w + step · h*, h* the HLL
    middle depth of the wall problem computed here (George 2008 §5.2;
    :func:`_wall_problem_middle_depth`): the test is h* + b_w < b.

    b > b_w + h* (step 1.01): a wall. Then no water enters the dry cell (its fluctuation is exactly
    0) and the mass flux through the interface is 0, so the wet cell's fluctuation carries
    its whole f(q)_h = hu (A^-ΔQ_h = 0 - hu beside a dry right cell, A^+ΔQ_h = hu - 0 beside
    a dry left one): exact up to one rounding, 1e-14 relative. b < b_w + h* (step 0.99):
    not a wall, water spills onto the step: the dry cell's depth change (-A^+ΔQ_h on the right,
    -A^-ΔQ_h on the left, per Δt/Δx) is > 0. The states flow away from the dry cell, where
    the Einfeldt speed of the wall problem is |u| + c. Kills, in ``common.py wall_ahead``
    (run 6): ``u = hu / h -> hu * h`` (line 117), ``sign * u -> sign / u`` and ``sign * u + c
    -> sign * u - c`` (line 118), which move the predicted h* by 1.3-7.4 % (values at
    WALL_STATES), across one of the two bed heights; and ``h* + b_w -> h* - b_w`` (line 119;
    b_w != 0 here), which makes both walls. ``h_wet <= tol: return False -> True`` (line
    115) cannot change a result: both callers (augmented_interface, fwave_interface)
    return before it when both sides are dry.
    """
    g = 9.81
    h, hu = state
    h_star = _wall_problem_middle_depth(h, hu, g)
    wet = np.array([[h], [hu]])
    dry = np.zeros((2, 1))
    flat = np.array([[0.3]])  # the wet cell's bed
    bed = flat + step * h_star
    solver = riemann_solvers.get(name)(g=g)
    if dry_side == "right":
        _, _, into_wet, into_dry = solver.solve(wet, dry, flat, bed)
        wall_flux = 0.0 - hu
    else:  # the mirror image: the wet state moves right, away from the dry left cell
        wet[1] = -hu
        _, _, into_dry, into_wet = solver.solve(dry, wet, bed, flat)
        wall_flux = -hu - 0.0
    if step > 1.0:
        np.testing.assert_array_equal(into_dry[:, 0], 0.0)
        assert into_wet[0, 0] == pytest.approx(wall_flux, rel=1e-14)
    else:
        assert -into_dry[0, 0] > 0.0


# --- wavestep.py: the generic update with two equations and three waves; the withdrawal loop --

def _phi_mc(theta):
    """Monotonized centred limiter φ(θ) = max(0, min((1 + θ)/2, 2, 2θ)) (van Leer 1977;
    LeVeque 2002, §6.9)."""
    return max(0.0, min(0.5 * (1.0 + theta), 2.0, 2.0 * theta))


@pytest.mark.validation
def test_second_order_update_of_two_equations_with_three_waves_is_leveques(rng):
    """Two equations, three waves per interface (allowed: ``num_waves`` is the solver's own,
    e.g. GeoClaw's augmented solver has three for shallow water), MC limiter, Δt/Δx = 0.5.

    Reference, written here: LeVeque (2002) eqs. (6.59)-(6.61), with waves limited as in §9.13:
    Q_i -= ν (A^+ΔQ_{i-1/2} + A^-ΔQ_{i+1/2}) + ν (F̃_{i+1/2} - F̃_{i-1/2}), F̃ = ½ Σ_p |s_p|
    (1 - ν |s_p|) φ(θ_p) W_p, θ_p = W_p,I · W_p / |W_p|² with I the upwind interface, and
    A^∓ΔQ = Σ_p s_p^∓ W_p. Tolerance 1e-13 absolute: O(1) values, some 50 rounded
    operations. Kills ``wavestep.py update_compiled: num_waves == 2 -> != 2`` (line 101,
    old run at the earlier wavestep): the mutant sends this system to the unrolled 2×2
    path, which reads waves 0 and 1 only and drops the third wave's correction flux.
    """
    m, num_eqn, num_waves, nu = 12, 2, 3, 0.5
    waves = np.asfortranarray(rng.uniform(-0.5, 0.5, (num_eqn, num_waves, m - 1)))
    speeds = np.asfortranarray(rng.choice([-1.0, 1.0], (num_waves, m - 1))
                               * rng.uniform(0.2, 1.5, (num_waves, m - 1)))
    amdq = np.asfortranarray(np.einsum("pj,kpj->kj", np.minimum(speeds, 0.0), waves))
    apdq = np.asfortranarray(np.einsum("pj,kpj->kj", np.maximum(speeds, 0.0), waves))
    q0 = rng.uniform(1.0, 2.0, (num_eqn, m))
    flux = np.zeros((num_eqn, m - 1))
    for j in range(1, m - 2):  # interfaces of the updated cells 2 .. m-3
        for p in range(num_waves):
            w, s = waves[:, p, j], speeds[p, j]
            upwind = waves[:, p, j - 1 if s > 0.0 else j + 1]
            phi = _phi_mc(float(upwind @ w) / float(w @ w))
            flux[:, j] += 0.5 * abs(s) * (1.0 - nu * abs(s)) * phi * w
    want = q0.copy()
    for i in range(2, m - 2):
        want[:, i] -= nu * (apdq[:, i - 1] + amdq[:, i]) + nu * (flux[:, i] - flux[:, i - 1])
    q = np.asfortranarray(q0.copy())
    assert update_compiled(q, waves, speeds, amdq, apdq, nu, True, 4, False, -1)
    np.testing.assert_allclose(q, want, rtol=0, atol=1e-13)


@pytest.mark.validation
def test_withdrawal_cascades_to_a_neighbour_on_the_left_already_passed():
    """withdraw_corrections repeats its pass "while withdrawing makes a neighbour negative"
    (its Notes), also for a neighbour on the left, which the pass has already left behind.

    One scalar wave per interface, s = 2, Δt/Δx = 1/4, φ = 1 (no limiter): F̃_j = ½ |s|
    (1 - Δt/Δx |s|) W_j = 0.5 W_j (LeVeque 2002, eq. 6.59); withdrawing F̃_j adds Δt/Δx F̃_j
    to cell j and subtracts it from cell j+1 (the conventions of test_wavestep_kernels.py).
    Cells 2..5 = (1, 0.01, -0.05, 1), W_2 = W_3 = -0.2, W_4 = 0.4 (F̃ = -0.1, -0.1, 0.2).
    Pass 1, cell 4 < 0: F̃_3 withdrawn, cell 3: 0.01 - 0.025 = -0.015, cell 4: -0.025; F̃_4
    withdrawn, cell 4: 0.025, cell 5: 0.95. Pass 2, cell 3 < 0: F̃_2 withdrawn, cell 2: 0.975,
    cell 3: 0.01. Three interfaces, every cell >= 0, the sum kept. Exact up to the rounding
    of a few sums of O(1) numbers: 1e-15 absolute. Kills ``wavestep.py withdraw_corrections:
    changed = True -> False`` (line 192): one pass only, cell 3 left at -0.015 and 2 withdrawn.
    """
    from test_wavestep_kernels import arrays, withdraw

    q, waves, speeds = arrays([1.0, 0.01, -0.05, 1.0], [0, 0, -0.2, -0.2, 0.4, 0, 0])
    before = q.sum()
    count = withdraw(q, waves, speeds, fwave=False)
    np.testing.assert_allclose(q[0, 2:6], [0.975, 0.01, 0.025, 0.95], rtol=0, atol=1e-15)
    assert count == 3
    assert q.sum() == pytest.approx(before, rel=1e-15)


# --- the bound of the steady depth jump (shallow_water/common.py bounded_depth_jump) ---------

@pytest.mark.validation
@pytest.mark.parametrize(("s1", "s2", "dd_h", "zero_speed"), [
    (2.0, 5.0, 10.0, 2.0),      # both waves right-going: δh <= h_hll (s2 - s1)/s1 binds
    (-5.0, -2.0, -10.0, -2.0),  # both left-going: δh >= h_hll (s2 - s1)/s2 binds
    (-2.0, 3.0, 10.0, 3.0),     # transonic, δh too large: the 2-side bound
    (-2.0, 3.0, -10.0, -2.0),   # transonic, δh too negative: the 1-side bound
])
def test_bounded_depth_jump_stops_where_a_middle_depth_reaches_zero(s1, s2, dd_h, zero_speed):
    """George (2008, §4.3): decomposing (Δh - δh, Δ(hu)) on (1, s_1), (1, s_2) gives the
    middle depths h_hll - s_k δh/(s_2 - s_1), k = 1, 2; δh is bounded so that those of the
    waves' sides stay >= 0. Here δh is far outside, so the result must be the δh at which
    the middle depth of speed ``zero_speed`` is 0, and a δh inside the bounds (0.1 h_hll)
    must come back unchanged (h_l = h_r = 1 do not bind). Reference: that depth written here,
    h_hll - s δh/(s_2 - s_1) = 0; tolerance 1e-14 absolute (O(1) numbers, 3 roundings).
    Kills ``common.py bounded_depth_jump: h_hll * width / s1 -> h_hll * width * s1`` (run 6,
    line 235, the case s_1 > 0): the mutant's bound (s_2 - s_1) s_1 h_hll = 6 is above the
    true 1.5, so δh = 6 leaves the middle depth at -3.
    """
    from clawlike.riemann.shallow_water.common import bounded_depth_jump

    h_hll = 1.0
    got = bounded_depth_jump(dd_h, h_hll, s1, s2, 1.0, 1.0)
    assert h_hll - zero_speed * got / (s2 - s1) == pytest.approx(0.0, abs=1e-14)
    assert bounded_depth_jump(0.1 * h_hll, h_hll, s1, s2, 1.0, 1.0) == 0.1 * h_hll


@pytest.mark.validation
@pytest.mark.parametrize("state", [(1.0, 0.3), (2.0, -1.0)])
@pytest.mark.parametrize("dry_side", ["right", "left"])
def test_augmented_speeds_of_a_dam_break_onto_a_dry_bed_are_ritters(state, dry_side):
    """Wet (h, hu) beside a dry cell, flat bed: the exact solution is one rarefaction from
    the head speed u - c to the dry front u + 2c (dry on the right; Ritter 1892, Stoker
    1957; mirror image u - 2c, u + c with the dry cell on the left). George's solver takes
    s_1 = min(Einfeldt, s_2m), s_2 = max(Einfeldt, s_1m) and with a dry side both middle
    speeds are the front speed: its speeds are exactly the head and the front. Tolerance
    1e-14 relative (u ∓ c in two roundings). Kills ``augmented.py middle_state_speeds: u_r +
    u_l - 2 c_r + 2 c_l -> ... - 2 c_l`` (run 6, line 49): with the right side dry (u_r = c_r
    = 0) the mutant's front speed u_l - 2 c_l is below the head and becomes s_1; with the
    left side dry the two agree (c_l = 0), hence both sides here.
    """
    g = 9.81
    h, hu = state
    u, c = hu / h, math.sqrt(g * h)
    zero = np.zeros((1, 1))
    dry = np.zeros((2, 1))
    solver = riemann_solvers.get("augmented")(g=g)
    if dry_side == "right":
        speeds = solver.solve(np.array([[h], [hu]]), dry, zero, zero)[1]
        want = [u - c, u + 2.0 * c]
    else:
        speeds = solver.solve(dry, np.array([[h], [hu]]), zero, zero)[1]
        want = [u - 2.0 * c, u + c]
    np.testing.assert_allclose(speeds[:, 0], want, rtol=1e-14)


# --- a dry side's momentum in the HLL point solver (shallow_water/hlle.py hll_interface) ------

@pytest.mark.validation
@pytest.mark.parametrize("dry_side", ["left", "right"])
def test_hll_waves_carry_a_dry_sides_momentum_as_zero(dry_side):
    """hlle.py's module docstring: a dry cell's momentum is replaced by 0 (its velocity is 0)
    and the change is added to the fluctuation on that side. So the two waves sum to the jump
    of (h, hu) with the dry side's momentum 0, and the fluctuations to f(q_r) - f(q_l) plus
    the removed momentum (mass row: hu_r - hu_l with the stored hu). References: those two
    identities, exact up to round-off of a few operations on O(1) numbers (1e-14 absolute).
    Kills ``hlle.py hll_interface``: ``h_l > tol`` -> ``h_l <= tol`` (48:48) and its mirror
    (49:48), which keep the dry cell's momentum in the waves (mutation run 3, listed
    as unreachable in session 4: a dry cell with momentum is reachable through this call).
    """
    from clawlike.riemann.shallow_water.common import cell_velocity, roots
    from clawlike.riemann.shallow_water.hlle import hll_interface

    g, tol = 9.81, 1e-10
    dry, wet = (0.0, 0.3), (1.0, 0.5)  # a dry cell holding momentum 0.3, a wet one
    (h_l, hu_l), (h_r, hu_r) = (dry, wet) if dry_side == "left" else (wet, (0.0, -0.3))
    u_l, u_r = cell_velocity(h_l, hu_l, tol), cell_velocity(h_r, hu_r, tol)
    (root_l, c_l), (root_r, c_r) = roots(h_l, g), roots(h_r, g)
    out = hll_interface(h_l, hu_l, u_l, h_l, root_l, c_l, h_r, hu_r, u_r, h_r, root_r, c_r,
                        g, tol)
    kept_l = hu_l if h_l > tol else 0.0
    kept_r = hu_r if h_r > tol else 0.0
    assert out[0] + out[2] == pytest.approx(h_r - h_l, abs=1e-14)
    assert out[1] + out[3] == pytest.approx(kept_r - kept_l, abs=1e-14)
    assert out[6] + out[8] == pytest.approx(hu_r - hu_l, abs=1e-14)


# --- mirror symmetry of the shallow-water solvers (augmented.py steady_jumps, ...) ----------

def _shallow_water_names():
    """The shallow-water solvers. fwave was not mirror-symmetric over a bed step (found by this
    test, session 5: 12 of these 400 states, fluctuations off by up to 1.2): it measured the
    middle depth of its transonic test over the left bed for both waves and sent the bed part
    Z_p - s_p W_p of a transonic f-wave wholly right; fixed by measuring the 2-wave's over the
    right bed (h_r - α_2, which also enters the test for the Einfeldt fallback) and the HLL split
    of the transonic wave."""
    return [name for name, cls in riemann_solvers.items()
            if cls().num_eqn == 2 and "shallow" in cls.__module__]


@pytest.mark.validation
@pytest.mark.parametrize("name", _shallow_water_names())
def test_fluctuations_of_the_mirrored_problem_are_the_mirrored_fluctuations(name, rng):
    """x -> -x, u -> -u maps the shallow-water equations with a bed onto themselves. The
    interface problem (q_l, b_l | q_r, b_r) mirrored is ((h_r, -hu_r), b_r | (h_l, -hu_l), b_l),
    and with A^-ΔQ = f̂ - f(q_l), A^+ΔQ = f(q_r) - f̂ and the mass flux odd, the momentum flux
    even under the mirror: A^-ΔQ' = (A^+ΔQ_h, -A^+ΔQ_hu), A^+ΔQ' = (A^-ΔQ_h, -A^-ΔQ_hu), and
    the speeds are those of the original negated. Random states, sub- and supercritical both
    ways (|u| up to 8 m/s at h >= 0.1 m), with bed steps. Tolerance 1e-12 of the state's
    scale: the two problems run the same operations in another order (round-off).
    Kills ``augmented.py:94:80 steady_jumps: '<' -> '>='`` (run 7: s2m < 0 <= s2 taken as
    sonic, a leftward supercritical flow, whose rightward mirror the kernel treats right).
    """
    solver = riemann_solvers.get(name)()
    n = 400
    h_l, h_r = rng.uniform(0.1, 3.0, n), rng.uniform(0.1, 3.0, n)
    u_l, u_r = rng.uniform(-8.0, 8.0, n), rng.uniform(-8.0, 8.0, n)
    b_l, b_r = rng.uniform(0.0, 0.3, n), rng.uniform(0.0, 0.3, n)
    q_l, q_r = np.array([h_l, h_l * u_l]), np.array([h_r, h_r * u_r])
    aux_l = np.zeros((solver.num_aux, n))
    aux_r = np.zeros((solver.num_aux, n))
    if solver.num_aux:
        aux_l[0], aux_r[0] = b_l, b_r
    flip = np.array([[1.0], [-1.0]])
    _, speeds, amdq, apdq = run_kernel(solver, q_l, q_r, aux_l, aux_r)
    _, speeds_m, amdq_m, apdq_m = run_kernel(solver, q_r * flip, q_l * flip, aux_r.copy(),
                                             aux_l.copy())
    scale = 1.0 + np.abs(np.concatenate([amdq, apdq])).max()
    np.testing.assert_allclose(amdq_m, apdq * flip, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(apdq_m, amdq * flip, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(np.sort(speeds_m, axis=0), np.sort(-speeds, axis=0), rtol=0,
                               atol=1e-12 * (1.0 + np.abs(speeds).max()))
