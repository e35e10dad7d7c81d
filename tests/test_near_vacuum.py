"""The depth at the centre of a double rarefaction near vacuum (Toro 2001, ch. 5).

u = ∓1.9 with h = 1, g = 1 (c = 1): the exact middle state has u* = 0 and
h* = ((2c − 1.9)/2)²/g = 0.0025 m (the two rarefactions' Riemann invariants meet at u = 0).
The positivity-preserving HLL solvers are run at 400 and 1600 cells.
"""

from __future__ import annotations

import numpy as np
import pytest

import clawlike

H_STAR = ((2.0 - 1.9) / 2.0) ** 2
#: Regression values: the smallest depth within 2 cm of the centre at 1600 cells.
#: hlle: re-recorded at commit 25ccc05 (branch wetdry: Godunov's flux at the sonic state of
#: transonic rarefactions; 0.16 h*, 0.73 h* at 400 cells).
#: hydrostatic-hll: recorded at commit a048c8a (0.59 h*; 2.4 h* at 400 cells), re-recorded at
#: commit 540c4fd (branch sonic: the same fluctuations on a flat bed, so hlle's value up to
#: the rounding of the window kernel's reused roots, 1.6e-14 relative).
CENTRE_MIN_1600 = {"hydrostatic-hll": 0.0004080477875536247,
                   "hlle": 0.0004080477875536311}


def centre_min(solver, nx):
    result = clawlike.run("shallow-riemann", solver=solver, nx=nx, frames=1)
    return result.q[0, np.abs(result.grid.centers) < 0.02].min()


@pytest.mark.validation
@pytest.mark.regression
@pytest.mark.parametrize("solver", ["hlle", "hydrostatic-hll"])
def test_centre_depth_stays_positive(solver):
    """Validation: the centre's depth stays > 0 (positivity-preserving solvers).
    Regression: its value at 1600 cells (1e-9 relative).

    The centre's depth does not converge to h* on these grids: it undershoots h* more at
    each refinement (hydrostatic-hll before commit 540c4fd: 2.37, 1.17, 0.59, 0.29 h* at 400,
    800, 1600, 3200 cells; hlle, and hydrostatic-hll since, with the sonic fluctuations:
    0.73, 0.32, 0.16, 0.06 h*; order 2, measured on branch wetdry), so the earlier check
    that its error falls from 400 to 1600 cells held only because it crossed h* in between.
    The relative L1 error of h does fall with Δx
    (test_hard_cases.py::test_double_rarefaction_near_vacuum)."""
    coarse, fine = centre_min(solver, 400), centre_min(solver, 1600)
    assert coarse > 0.0 and fine > 0.0
    assert fine == pytest.approx(CENTRE_MIN_1600[solver], rel=1e-9)
