"""The small kernels of clawlike/wavestep.py on hand-made arrays: wet_bounds, max_cfl and
withdraw_corrections (the Notes of each function say what it must compute).

withdraw_corrections:
One scalar wave per interface, speed s = 2, Δt/Δx = 1/4 and no limiter (φ = 1), so the
correction flux at interface j (between cells j and j+1) is F̃_j = c W_j with
c = ½ |s| (1 − Δt/Δx |s|) = 0.5 for waves and c = ½ sgn(s) (1 − Δt/Δx |s|) = 0.25 for
f-waves (LeVeque 2002, eq. 6.59 and 15.8). Withdrawing F̃_j adds (Δt/Δx) F̃_j to cell j and
subtracts it from cell j+1 — but never in a ghost cell (cells 0, 1, m-2, m-1 here).
The expected states are worked out step by step in each case.
"""

from __future__ import annotations

import numpy as np
import pytest

from clawlike.limiters import LIMITERS
from clawlike.wavestep import max_cfl, wet_bounds, withdraw_corrections

pytestmark = pytest.mark.validation

DTDX, SPEED, GHOST_VALUE = 0.25, 2.0, 9.0


def arrays(q_inner, wave_per_interface):
    """q with two ghost cells (value 9) each side; waves and speeds for the m-1 interfaces."""
    q = np.array([[GHOST_VALUE] * 2 + list(q_inner) + [GHOST_VALUE] * 2])
    waves = np.array(wave_per_interface, dtype=float).reshape(1, 1, -1)
    assert waves.shape[2] == q.shape[1] - 1
    speeds = np.full((1, waves.shape[2]), SPEED)
    return q, waves, speeds


def withdraw(q, waves, speeds, fwave):
    return withdraw_corrections(q, waves, speeds, DTDX, LIMITERS["none"], fwave, 0)


def test_withdrawal_cascades_to_a_neighbour_it_empties():
    """Cell 3 at −0.05: F̃_2 = 0 and F̃_3 = 0.5·0.8 = 0.4 are withdrawn, so cell 3 gains
    0.25·0.4 = 0.1 (→ 0.05) and cell 4 loses it (0.08 → −0.02); then cell 4's other
    interface, F̃_4 = 0.5·0.2 = 0.1: cell 4 gains 0.025 (→ 0.005), cell 5 loses it (→ 0.975).
    Three interfaces withdrawn; the sum over the cells is unchanged (conservative)."""
    q, waves, speeds = arrays([1.0, -0.05, 0.08, 1.0], [0, 0, 0, 0.8, 0.2, 0, 0])
    before = q.sum()
    assert withdraw(q, waves, speeds, fwave=False) == 3
    np.testing.assert_allclose(q[0, 2:6], [1.0, 0.05, 0.005, 0.975], rtol=0, atol=1e-15)
    assert q.sum() == pytest.approx(before, rel=1e-15)


def test_fwave_weight_is_the_sign_of_the_speed():
    """The same cell with f-waves: F̃_3 = 0.25·0.8 = 0.2, cell 3 gains 0.05 (→ 0), cell 4
    loses it (0.08 → 0.03, still ≥ 0): no cascade, two interfaces withdrawn."""
    q, waves, speeds = arrays([1.0, -0.05, 0.08, 1.0], [0, 0, 0, 0.8, 0.2, 0, 0])
    assert withdraw(q, waves, speeds, fwave=True) == 2
    # hand formula (docstring); atol 1e-15 is the round-off of one product and one sum
    np.testing.assert_allclose(q[0, 2:6], [1.0, 0.0, 0.03, 1.0], rtol=0, atol=1e-15)


@pytest.mark.parametrize(("speed", "expected"), [(-2.0, [1.0, -0.1, 0.13, 1.0]),
                                                 (0.0, [1.0, -0.05, 0.08, 1.0])])
def test_fwave_weight_for_negative_and_zero_speeds(speed, expected):
    """sgn(s) = −1: F̃_3 = −0.25·0.8 = −0.2, so cell 3 gets (Δt/Δx)F̃ = −0.05 (→ −0.1) and cell
    4 gains it (→ 0.13); sgn(0) = 0 (and 1 − Δt/Δx|s| = 1): F̃ = 0, nothing changes."""
    q, waves, _ = arrays([1.0, -0.05, 0.08, 1.0], [0, 0, 0, 0.8, 0.2, 0, 0])
    assert withdraw(q, waves, np.full((1, 7), speed), fwave=True) == 2
    # hand formula (docstring); atol 1e-15 is the round-off of one product and one sum
    np.testing.assert_allclose(q[0, 2:6], expected, rtol=0, atol=1e-15)


def test_ghost_cells_are_never_changed():
    """Negative cells next to both ghost layers: F̃_1 = 0.5·0.4 = 0.2 comes out of cell 2 only
    (−0.01 − 0.05 = −0.06, what is left negative is the first-order update's) and
    F̃_5 = 0.5·0.2 = 0.1 goes into cell 5 only (−0.01 + 0.025 = 0.015)."""
    q, waves, speeds = arrays([-0.01, 1.0, 1.0, -0.01], [0, 0.4, 0, 0, 0, 0.2, 0])
    assert withdraw(q, waves, speeds, fwave=False) == 4
    # hand formula (docstring); atol 1e-15 is the round-off of one product and one sum
    np.testing.assert_allclose(q[0, 2:6], [-0.06, 1.0, 1.0, 0.015], rtol=0, atol=1e-15)
    assert np.all(q[0, :2] == GHOST_VALUE) and np.all(q[0, -2:] == GHOST_VALUE)


def test_nothing_negative_nothing_withdrawn():
    q, waves, speeds = arrays([1.0, 0.0, 0.5, 1.0], [0.3] * 7)
    before = q.copy()
    assert withdraw(q, waves, speeds, fwave=False) == 0
    assert np.array_equal(q, before)


@pytest.mark.parametrize(("row", "lo", "hi", "expected"), [
    ([0, 0, 2, 0, 3, 0, 0], 0, 7, (2, 5)),  # first wet cell 2, last wet cell 4
    ([0, 0, 2, 0, 3, 0, 0], 3, 7, (4, 5)),  # the search starts at lo
    ([0, 0, 2, 0, 3, 0, 0], 0, 4, (2, 3)),  # and ends before hi
    ([0, 0, 0, 0], 0, 4, (0, 0)),  # nothing wet: (lo, lo)
    ([0, 0, 0, 0], 1, 3, (1, 1)),
    ([5, 1e-3, 5], 0, 3, (0, 3)),  # wet at both ends
    ([1e-3, 1e-3], 0, 2, (0, 0)),  # at the threshold is not above it
])
def test_wet_bounds(row, lo, hi, expected):
    """First index and one past the last index in [lo, hi) with row > threshold (1e-3)."""
    assert wet_bounds(np.array(row, dtype=float), lo, hi, 1e-3) == expected


def test_max_cfl_is_the_largest_speed_times_dt_over_dx():
    speeds = np.array([[0.5, -3.0, 1.0], [2.0, 0.0, -2.5]])
    # exact: 3.0·0.1, one rounding
    assert max_cfl(speeds, 0.1) == pytest.approx(0.3, rel=1e-15)
    assert max_cfl(np.zeros((2, 3)), 0.1) == 0.0
