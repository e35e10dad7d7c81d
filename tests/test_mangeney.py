"""Mangeney et al. (2000) granular dam break on an incline (MODEL.md §7) vs its exact solution."""

from __future__ import annotations

import math

import numpy as np
import pytest

import clawlike
from clawlike.exact import mangeney_front

T_FINAL = 2.0
LADDER = (0.8, 0.4, 0.2)  # Δx [m]


@pytest.fixture(scope="module")
def ladder():
    return [clawlike.run("mangeney", dx=dx, t_final=T_FINAL, frames=1).summary for dx in LADDER]


#: Regression values recorded at commit 7e1ac31 (after the riemann rewrite; at a048c8a the
#: finest lag was 4.554 m and the L1 errors differed in the 4th digit), re-recorded at commit
#: 540c4fd (branch sonic: hydrostatic-hll takes Godunov's flux at the sonic point of the fan
#: on this flat bed; before: L1 7.291e-3, 4.086e-3, 2.061e-3, lags 7.898, 6.554, 4.754 m, so
#: both fell at every Δx): relative L1 errors of h and front lags [m] (exact minus numerical
#: front) at Δx = 0.8, 0.4, 0.2 m, t = 2 s.
RECORDED_L1 = (0.006825007772919808, 0.003965025548945678, 0.0019876204958931606)
RECORDED_LAGS = (7.0987384291593685, 5.754408532252157, 4.354408532252151)


@pytest.mark.validation
@pytest.mark.regression
def test_l1_error_converges(ladder):
    """Validation: the relative L1 error of h against the exact cell averages converges at
    first order overall (the solution has kinks at both ends of the rarefaction, where a
    second-order scheme drops to first order: LeVeque 2002, ch. 8), so the observed order from
    the two finest grids lies in [0.8, 1.2] (1.00 at commit 540c4fd); the coarse pair, further
    from the asymptotic range, above 0.7 (0.78 at 540c4fd, 0.84 before it: the sonic flux
    lowered the coarsest error most, 6.4 % against 3.5 % at the finest). Regression: the
    errors, to 1e-9 relative (RECORDED_L1)."""
    errors = np.array([s["l1_error_rel"] for s in ladder])
    rates = np.log2(errors[:-1] / errors[1:])
    assert 0.8 < rates[-1] < 1.2 and np.all((rates > 0.7) & (rates < 1.2)), (errors, rates)
    np.testing.assert_allclose(errors, RECORDED_L1, rtol=1e-9)


@pytest.mark.validation
@pytest.mark.regression
def test_front_approaches_exact_front(ladder):
    """x_f = 2 c0 t + m t²/2 (Mangeney et al. 2000), to round-off. The numerical front
    (h > 1e-4 m) lags, as shallow-water schemes do at a dry front, by an amount that shrinks
    with Δx (validation: monotone) but never below the exact solution's own lag at that
    threshold: h = (x_f − x)²/(9 g cosθ t²) reaches 1e-4 m at x_f − 3 t √(g cosθ 1e-4) = 0.17 m
    behind x_f. The lags themselves (the scheme's dry-front error, far from asymptotic at
    these Δx: 13 %, 11 %, 7.7 % of x_f) are regression values (RECORDED_LAGS)."""
    exact = mangeney_front(T_FINAL, 20.0, 30.0, 10.0, 9.81)
    assert ladder[0]["exact_front_position_m"] == pytest.approx(exact, rel=1e-14)
    threshold_lag = 3.0 * T_FINAL * math.sqrt(9.81 * math.cos(math.radians(30.0)) * 1e-4)
    lags = np.array([exact - s["front_position_m"] for s in ladder])
    assert np.all(np.diff(lags) < 0) and np.all(lags > threshold_lag), lags
    np.testing.assert_allclose(lags, RECORDED_LAGS, rtol=1e-9)


def test_domain_too_short_is_an_input_error():
    with pytest.raises(clawlike.ClawlikeInputError, match="enlarge"):
        clawlike.run("mangeney", nx=50, t_final=10.0)
