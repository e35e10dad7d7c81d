"""The acoustics Riemann solver away from ρ = K = 1, where a misplaced ρ or K would cancel.

q = (p, u), q_t + A q_x = 0 with A = [[0, K], [1/ρ, 0]]: speeds ∓c with c = √(K/ρ) and
impedance Z = ρc (LeVeque 2002 §2.8 and §3.9); the fluctuations sum to A Δq (linear flux).
Round-off tolerances (1e-14 relative): a few operations per interface.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from clawlike.registry import riemann_solvers

pytestmark = pytest.mark.validation

RHO, BULK = 4.0, 9.0  # c = 1.5, Z = 6


@pytest.mark.parametrize("path", ["solve", "kernel"])
def test_speeds_and_fluctuations_for_rho_4_and_bulk_9(path, rng):
    """Exact eigenstructure of A = [[0, K], [1/ρ, 0]] (LeVeque 2002 §2.7): s = ∓√(K/ρ), the
    waves are eigenvectors and A⁻ΔQ + A⁺ΔQ = A ΔQ. Tolerances: round-off of a few operations
    on O(1) numbers (normal deviates): 1e-14 relative on a single sqrt and division, 1e-13 on
    sums of products, atol 1e-14 for components that cancel to near zero."""
    solver = riemann_solvers.get("acoustics")(rho=RHO, bulk=BULK)
    q_l, q_r = rng.normal(size=(2, 6)), rng.normal(size=(2, 6))
    aux = np.zeros((solver.num_aux, 6))
    if path == "solve":
        waves, speeds, amdq, apdq = solver.solve(q_l, q_r, aux, aux)
    else:
        kernel, params = solver.kernel()
        waves, speeds = np.zeros((2, 2, 6)), np.zeros((2, 6))
        amdq, apdq = np.zeros((2, 6)), np.zeros((2, 6))
        kernel(q_l, q_r, aux, aux, params, waves, speeds, amdq, apdq)
    c = math.sqrt(BULK / RHO)
    np.testing.assert_allclose(speeds, [[-c] * 6, [c] * 6], rtol=1e-14)
    jump = q_r - q_l
    a_dq = np.array([BULK * jump[1], jump[0] / RHO])
    np.testing.assert_allclose(amdq + apdq, a_dq, rtol=1e-13, atol=1e-14)
    # each wave is an eigenvector: W_1 ∝ (−Z, 1), W_2 ∝ (Z, 1)
    z = RHO * c
    np.testing.assert_allclose(waves[0, 0], -z * waves[1, 0], rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(waves[0, 1], z * waves[1, 1], rtol=1e-13, atol=1e-14)
