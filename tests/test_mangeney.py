"""Mangeney et al. (2000) granular dam break on an incline (MODEL.md §7) vs its exact solution."""

from __future__ import annotations

import numpy as np
import pytest

import clawlike
from clawlike.exact import mangeney_front

T_FINAL = 2.0
LADDER = (0.8, 0.4, 0.2)  # Δx [m]


@pytest.fixture(scope="module")
def ladder():
    return [clawlike.run("mangeney", dx=dx, t_final=T_FINAL, frames=1).summary for dx in LADDER]


def test_l1_error_converges(ladder):
    """The relative L1 error of h against the exact cell averages falls by ≈ 2 per halving of Δx
    (first order overall: the solution has kinks at both ends of the rarefaction)."""
    errors = np.array([s["l1_error_rel"] for s in ladder])
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(rates > 0.8), (errors, rates)
    assert errors[-1] < 3e-3


def test_front_approaches_exact_front(ladder):
    """x_f = 2 c0 t + m t²/2 (Mangeney et al. 2000). The numerical front (h > 1e-4 m) lags,
    as shallow-water schemes do at a dry front, by an amount that shrinks with Δx."""
    exact = mangeney_front(T_FINAL, 20.0, 30.0, 10.0, 9.81)
    assert ladder[0]["exact_front_position_m"] == pytest.approx(exact, rel=1e-14)
    lags = np.array([exact - s["front_position_m"] for s in ladder])
    assert np.all(np.diff(lags) < 0) and np.all(lags > -0.8)
    assert lags[-1] / exact < 0.1


def test_domain_too_short_is_an_input_error():
    with pytest.raises(clawlike.ClawlikeInputError, match="enlarge"):
        clawlike.run("mangeney", nx=50, t_final=10.0)
