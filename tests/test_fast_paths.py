"""The compiled fast paths compute exactly what the reference paths compute."""

from __future__ import annotations

import numpy as np
import pytest

from clawlike.boundaries import Extrapolation, Periodic, Wall, fill_compiled
from clawlike.registry import riemann_solvers
from clawlike.riemann.shallow_water.common import sonic_state

WINDOWED = [name for name, cls in riemann_solvers.items() if cls().window_kernel() is not None]


def random_window(rng, num_eqn, num_aux, m, dry=False):
    q = np.asfortranarray(rng.uniform(0.1, 3.0, (num_eqn, m)))
    if num_eqn == 2:
        # hu drawn apart from h (|u| < 2 m/s at h > 1 m, more on thin layers): with hu = h u,
        # (hu/h) h == hu in every cell, so a kernel taking h* u for hu would go unseen
        # (mutation run 7: hydrostatic_hll.py:136:30, h[i + 1] -> h[i - 1] in the window kernel)
        q[1] = rng.uniform(-2.0, 2.0, m)
        if dry:
            q[:, rng.random(m) < 0.3] = 0.0
    aux = np.asfortranarray(rng.uniform(0.0, 0.5, (num_aux, m)))
    return q, aux


def piecewise_flat(rng, aux):
    """Runs of 1-20 cells of equal bed (aux row 0) with steps between them."""
    m = aux.shape[1]
    edges = np.cumsum(rng.integers(1, 21, m))
    run = np.searchsorted(edges[edges < m], np.arange(m), side="right")
    aux[0] = rng.uniform(0.0, 0.5, run.max() + 1)[run]


@pytest.mark.parametrize("name", WINDOWED)
@pytest.mark.parametrize("dry", [False, True])
@pytest.mark.parametrize("bed", ["varying", "piecewise-flat"])
@pytest.mark.parametrize("order", ["C", "F"])
@pytest.mark.parametrize("m", [2, 257])  # 2 cells: a (2, 1) output, which Numba types C-order
def test_window_kernel_equals_interface_kernel(name, dry, bed, order, m, rng):
    """Random states; on a piecewise-flat bed the kernels' flat-bed branches (hydrostatic-hll's
    sonic pass) run too, beside its bed steps. The window kernel's outputs in both layouts:
    Fortran order is a Simulation's (hydrostatic-hll writes it through flat views), C order
    is copied back."""
    solver = riemann_solvers.get(name)()
    q, aux = random_window(rng, solver.num_eqn, solver.num_aux, m, dry)
    if bed == "piecewise-flat" and solver.num_aux > 0:
        piecewise_flat(rng, aux)
    n = q.shape[1] - 1
    out_a = [np.zeros((solver.num_eqn, solver.num_waves, n)), np.zeros((solver.num_waves, n)),
             np.zeros((solver.num_eqn, n)), np.zeros((solver.num_eqn, n))]
    out_b = [np.zeros_like(a, order=order) for a in out_a]
    kernel, params = solver.kernel()
    kernel(q[:, :-1], q[:, 1:], aux[:, :-1], aux[:, 1:], params, *out_a)
    window, params = solver.window_kernel()
    smax = window(q, aux, params, *out_b)
    for a, b in zip(out_a, out_b, strict=True):
        np.testing.assert_array_equal(a, b)
    assert smax == np.abs(out_a[1]).max()
    if bed == "piecewise-flat" and name == "hydrostatic-hll" and m > 2:
        assert sonic_interfaces(q, aux, solver.g) > 0  # the sonic pass was exercised


def sonic_interfaces(q, aux, g):
    """Interfaces of equal bed where :func:`sonic_state` finds a transonic rarefaction."""
    h, hu = q
    u = np.where(h > 0.0, hu / np.where(h > 0.0, h, 1.0), 0.0)
    c = np.sqrt(g * np.maximum(h, 0.0))
    return sum(
        aux[0, i] == aux[0, i + 1]
        and sonic_state.py_func(u[i], c[i], u[i + 1], c[i + 1], h[i] <= 0, h[i + 1] <= 0, g)[0]
        for i in range(h.size - 1)
    )


@pytest.mark.parametrize("boundary", [Extrapolation(), Wall(reflect=(1,)), Periodic()])
def test_compiled_ghost_fill_equals_python_fill(boundary, rng):
    q, aux = rng.random((2, 12)), rng.random((1, 12))
    q2, aux2 = q.copy(), aux.copy()
    boundary.fill(q, aux, "lower", 2, 0.0)
    boundary.fill(q, aux, "upper", 2, 0.0)
    kind, signs = boundary.compiled_form(2)
    fill_compiled(q2, aux2, kind, signs, kind, signs, 2)
    np.testing.assert_array_equal(q, q2)
    np.testing.assert_array_equal(aux, aux2)


def test_mixed_wall_and_outflow_fill(rng):
    q, aux = rng.random((2, 10)), rng.random((1, 10))
    q2, aux2 = q.copy(), aux.copy()
    Wall().fill(q, aux, "lower", 2, 0.0)
    Extrapolation().fill(q, aux, "upper", 2, 0.0)
    fill_compiled(q2, aux2, *Wall().compiled_form(2), *Extrapolation().compiled_form(2), 2)
    np.testing.assert_array_equal(q, q2)
    np.testing.assert_array_equal(aux, aux2)


@pytest.mark.parametrize("name", WINDOWED)
def test_window_kernel_on_uniform_runs_equals_interface_kernel(name, rng):
    """Long uniform stretches (where a window kernel may reuse the speeds of the same state),
    the same state recurring after a disturbance, dry runs and a moving uniform state."""
    solver = riemann_solvers.get(name)()
    blocks = [(3.0, 0.0, 40), (1.0, 0.5, 3), (3.0, 0.0, 20), (0.0, 0.0, 10), (2.0, -1.2, 30),
              # a state recurring after a jump in h alone and one in hu alone: speeds kept
              # from a non-uniform pair must never be reused for it
              (1.0, 0.0, 5), (2.0, 0.0, 1), (2.0, 0.5, 1), (1.0, 0.0, 5), (2.0, 0.0, 5)]
    h = np.concatenate([np.full(n, depth) for depth, _, n in blocks])
    hu = np.concatenate([np.full(n, depth * u) for depth, u, n in blocks])
    h[55] += 1e-3  # a small disturbance inside a uniform block
    q = np.asfortranarray([h, hu])
    aux = np.zeros((solver.num_aux, q.shape[1]), order="F")
    n = q.shape[1] - 1
    out_a = [np.zeros((2, solver.num_waves, n)), np.zeros((solver.num_waves, n)),
             np.zeros((2, n)), np.zeros((2, n))]
    out_b = [np.full_like(a, np.nan) for a in out_a]
    kernel, params = solver.kernel()
    kernel(q[:, :-1], q[:, 1:], aux[:, :-1], aux[:, 1:], params, *out_a)
    window, params = solver.window_kernel()
    smax = window(q, aux, params, *out_b)
    for a, b in zip(out_a, out_b, strict=True):
        np.testing.assert_array_equal(a, b)  # -0.0 == 0.0: values identical
    assert smax == np.abs(out_a[1]).max()


@pytest.mark.parametrize("n", [0, 1, 2, 3, 8, 9])
def test_largest_speed_is_the_largest_absolute_speed(n, rng):
    """The window kernels' largest-speed pass against NumPy's max of |s|, any length;
    NaN anywhere (either row, odd or even position) gives NaN."""
    from clawlike.riemann.compiled import largest_speed

    s1, s2 = rng.normal(0.0, 3.0, n), rng.normal(0.0, 3.0, n)
    expected = max(np.abs(s1).max(initial=0.0), np.abs(s2).max(initial=0.0))
    assert largest_speed(s1, s2) == expected
    for row, k in ((s1, 0), (s2, n - 1)):
        if n:
            saved = row[k]
            row[k] = np.nan
            assert np.isnan(largest_speed(s1, s2))
            row[k] = saved


@pytest.mark.parametrize("order", ["F", "C"])
@pytest.mark.parametrize("bad", [None, np.nan, np.inf])
def test_compiled_flush_of_subnormals_is_numpys(order, bad, rng):
    """The output times' compiled flush against NumPy's (the Python path's): the same values,
    signs of zeros included, and the same verdict on finiteness."""
    from clawlike.timeloop.kernels import flush_subnormals

    values = np.array(rng.normal(size=(2, 301)), order=order)
    values[0, ::7], values[1, ::11], values[0, 5] = 1e-310, -1e-320, -0.0
    if bad is not None:
        values[1, 100] = bad
    expected = values.copy(order=order)
    expected_finite = flush_subnormals(expected, compiled=False)
    assert flush_subnormals(values, compiled=True) is expected_finite
    assert expected_finite is (bad is None)
    assert np.array_equal(values, expected, equal_nan=True)
    assert np.array_equal(np.signbit(values), np.signbit(expected))


@pytest.mark.parametrize("limiter", ["none", "minmod", "superbee", "vanleer", "mc"])
@pytest.mark.parametrize("fwave", [False, True])
def test_compiled_two_by_two_update_is_numpys(limiter, fwave, rng):
    """update_compiled's unrolled 2x2 path (flat views, vectorised loops) against update_numpy,
    the vectorised NumPy reference, on random windows whose second-order update empties thin
    cells, so the positivity fallback (``positive=0``: withdraw the corrections) runs in both."""
    from clawlike.limiters import limiter_id
    from clawlike.wavestep import update_compiled, update_numpy

    m = 61
    q = np.asfortranarray(np.vstack([rng.uniform(0.0, 0.05, m), rng.uniform(-0.1, 0.1, m)]))
    waves = np.asfortranarray(rng.normal(0.0, 0.05, (2, 2, m - 1)))
    speeds = np.asfortranarray(rng.normal(0.0, 2.0, (2, m - 1)))
    amdq = np.asfortranarray(rng.normal(0.0, 0.02, (2, m - 1)))
    apdq = np.asfortranarray(rng.normal(0.0, 0.02, (2, m - 1)))
    dtdx = 0.2
    without = q.copy(order="F")
    update_numpy(without, waves, speeds, amdq, apdq, dtdx, True, limiter, fwave)
    assert (without[0, 2:-2] < 0.0).any()  # so the fallback has something to withdraw
    reference = q.copy(order="F")
    update_numpy(reference, waves, speeds, amdq, apdq, dtdx, True, limiter, fwave, positive=0)
    update_compiled(q, waves, speeds, amdq, apdq, dtdx, True, limiter_id(limiter), fwave, 0)
    np.testing.assert_array_equal(q, reference)
    assert not np.array_equal(q, without)
