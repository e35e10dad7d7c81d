"""The built-in shallow-water point solvers against independent references.

Every reference is written here, not taken from the package: textbook Roe and
HLL formulas (LeVeque 2002 §15.3, Harten-Lax-van Leer 1983), the hydraulic
jump relation (Bélanger), Bernoulli's law for steady flow with constant
discharge, Ritter's dry dam break (h = 4 h_l / 9 at the dam), the Godunov flux
at the sonic state of a transonic rarefaction (Toro 2001 §5.3), conservation of
mass, the lake at rest, and non-negative middle depths (George 2008 §4.3).
Shallow-water solvers are found in the registry (components h, hu), so a new
one is tested without editing this file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.optimize import brentq

import clawlike
from clawlike.boundaries import Extrapolation
from clawlike.limiters import LIMITERS, phi_of_projections
from clawlike.problem import Problem
from clawlike.registry import riemann_solvers
from clawlike.riemann.shallow_water.after_step import zero_dry_momentum
from clawlike.riemann.shallow_water.common import bounded_depth_jump

G = 9.81
SHALLOW = [name for name, cls in riemann_solvers.items() if tuple(cls.components) == ("h", "hu")]
WITH_BED = [name for name in SHALLOW if "b" in riemann_solvers.get(name).aux_components]
NO_AUX = np.zeros((0, 1))


def one_interface(name, left, right, b=(0.0, 0.0)):
    """Waves, speeds, amdq, apdq of one interface between states (h, hu)."""
    solver = riemann_solvers.get(name)(g=G)
    q_l = np.array(left, dtype=float).reshape(2, 1)
    q_r = np.array(right, dtype=float).reshape(2, 1)
    aux = np.zeros((solver.num_aux, 1))
    aux_r = aux.copy()
    if solver.num_aux:
        aux[0, 0], aux_r[0, 0] = b
    return solver.solve(q_l, q_r, aux, aux_r)


def flux(h, hu):
    return np.array([hu, hu * hu / h + 0.5 * G * h * h])


# -- textbook formulas on subsonic wet states ---------------------------------------------------
def textbook_roe_averages(left, right):
    """u_l, u_r, û = (√h_l u_l + √h_r u_r)/(√h_l + √h_r), ĉ = √(g h̄) (LeVeque eq. 15.32-33)."""
    (h_l, hu_l), (h_r, hu_r) = left, right
    u_l, u_r = hu_l / h_l, hu_r / h_r
    u_hat = (math.sqrt(h_l) * u_l + math.sqrt(h_r) * u_r) / (math.sqrt(h_l) + math.sqrt(h_r))
    return u_l, u_r, u_hat, math.sqrt(G * (h_l + h_r) / 2)


WET_PAIRS = [((2.0, 1.0), (1.0, 0.3)), ((0.5, -0.2), (0.8, 0.4)), ((1.2, 0.6), (1.1, 0.5))]


@pytest.mark.parametrize(("left", "right"), WET_PAIRS)
def test_roe_matches_the_textbook_roe_solver(left, right):
    """LeVeque (2002) eqs. 15.32-15.35 written out here; subsonic states, no entropy fix acts."""
    (h_l, hu_l), (h_r, hu_r) = left, right
    _, _, u_hat, c_hat = textbook_roe_averages(left, right)
    speeds = np.array([u_hat - c_hat, u_hat + c_hat])
    dh, dhu = h_r - h_l, hu_r - hu_l
    alpha = np.array([((u_hat + c_hat) * dh - dhu) / (2 * c_hat),
                      (dhu - (u_hat - c_hat) * dh) / (2 * c_hat)])
    waves = np.array([alpha, alpha * speeds])  # (component, wave)
    waves_got, speeds_got, amdq, apdq = one_interface("roe", left, right)
    np.testing.assert_allclose(speeds_got[:, 0], speeds, rtol=1e-14)
    np.testing.assert_allclose(waves_got[:, :, 0], waves, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(amdq[:, 0], waves @ np.minimum(speeds, 0), atol=1e-14)
    np.testing.assert_allclose(apdq[:, 0], waves @ np.maximum(speeds, 0), atol=1e-14)


@pytest.mark.parametrize(("left", "right"), WET_PAIRS)
def test_hlle_matches_the_hll_flux(left, right):
    """F = (s2 f_l - s1 f_r + s1 s2 Δq)/(s2 - s1) with Einfeldt speeds (Einfeldt 1988)."""
    (h_l, hu_l), (h_r, hu_r) = left, right
    u_l, u_r, u_hat, c_hat = textbook_roe_averages(left, right)
    s1 = min(u_l - math.sqrt(G * h_l), u_hat - c_hat)
    s2 = max(u_r + math.sqrt(G * h_r), u_hat + c_hat)
    f_l, f_r = flux(h_l, hu_l), flux(h_r, hu_r)
    dq = np.array([h_r - h_l, hu_r - hu_l])
    hll = (s2 * f_l - s1 * f_r + s1 * s2 * dq) / (s2 - s1)
    for name in ("hlle", "hydrostatic-hll"):  # a flat bed: hydrostatic-hll is HLLE
        _, speeds, amdq, apdq = one_interface(name, left, right)
        # exact: the hand-written HLL formula above; the solver evaluates it in another
        # order, so round-off of O(10) operations on O(10) values (atol 1e-13)
        np.testing.assert_allclose(speeds[:, 0], [s1, s2], rtol=1e-14)
        np.testing.assert_allclose(amdq[:, 0], hll - f_l, atol=1e-13)
        np.testing.assert_allclose(apdq[:, 0], f_r - hll, atol=1e-13)


# -- entropy: stationary jumps ------------------------------------------------------------------
def conjugate_depths(h1, fr1):
    """Supercritical h1 with Froude fr1 and its conjugate subcritical depth (Bélanger)."""
    return h1, 0.5 * h1 * (math.sqrt(1 + 8 * fr1 * fr1) - 1)


@pytest.mark.parametrize("name", SHALLOW)
def test_stationary_expansion_shock_opens(name):
    """Subcritical | supercritical with equal fluxes (a hydraulic jump run backwards) is an
    expansion shock: every solver must move mass out of the deep side (A^-ΔQ_h > 0)."""
    h_super, h_sub = conjugate_depths(0.3, 3.0)
    discharge = 3.0 * 0.3 * math.sqrt(G * 0.3)
    # exact: Bélanger's conjugate depths have equal momentum fluxes (round-off of the sqrt)
    np.testing.assert_allclose(flux(h_sub, discharge), flux(h_super, discharge), rtol=1e-12)
    _, _, amdq, apdq = one_interface(name, (h_sub, discharge), (h_super, discharge))
    # the property (A^-ΔQ_h > 0): 1e-3·q is a floor well above round-off, not a fitted size
    assert amdq[0, 0] > 1e-3 * discharge
    # conservation still holds: the fluctuations sum to f_r - f_l = 0
    np.testing.assert_allclose(amdq[:, 0] + apdq[:, 0], 0.0, atol=1e-12)


@pytest.mark.parametrize("name", ["roe", "fwave"])
def test_stationary_hydraulic_jump_is_kept(name):
    """Supercritical | subcritical with equal fluxes is an admissible stationary shock: the
    Roe-type solvers keep it exactly (zero fluctuations, to rounding)."""
    h_super, h_sub = conjugate_depths(0.3, 3.0)
    discharge = 3.0 * 0.3 * math.sqrt(G * 0.3)
    _, _, amdq, apdq = one_interface(name, (h_super, discharge), (h_sub, discharge))
    assert np.abs(amdq).max() <= 1e-12 and np.abs(apdq).max() <= 1e-12


# -- steady flow over a bed ---------------------------------------------------------------------
@pytest.mark.parametrize("bed_step", [0.02, 0.005])
def test_augmented_keeps_bernoulli_steady_flow(bed_step):
    """Constant discharge q with q²/(2 g h²) + h + b equal on both sides (Bernoulli, solved
    here by brentq) is a steady state: the augmented solver's steady-state wave is exact for
    it (George 2008 §4: δh = g h̄ Δb / (ū² − g h̄) equals the Bernoulli jump when q is
    constant, since ū = q h̄ / (h_l h_r)), so the f-waves vanish to rounding."""
    q, h_l = 4.42, 2.0
    energy = q * q / (2 * G * h_l * h_l) + h_l
    h_r = brentq(lambda h: q * q / (2 * G * h * h) + h + bed_step - energy, 1.0, 5.0,
                 xtol=1e-15)
    waves, _, amdq, apdq = one_interface("augmented", (h_l, q), (h_r, q), (0.0, bed_step))
    assert np.abs(waves).max() <= 1e-10 * q
    assert np.abs(amdq).max() <= 1e-10 * q and np.abs(apdq).max() <= 1e-10 * q


@pytest.mark.parametrize("name", WITH_BED)
def test_lake_at_rest_with_dry_island_run(name):
    """A whole second-order run of the lake at rest with a dry island stays at rest.

    A lake at rest is its own exact solution and the solvers in WITH_BED are well balanced,
    so the fluctuations cancel to round-off: 1e-12 bounds the round-off of a 100-cell run of
    0.5 s (depths and momenta of size 1, a few hundred steps), as in test_numerics.py."""
    result = clawlike.run("lake-at-rest", solver=name, dry_island=True, nx=100, order=2,
                          t_final=0.5, frames=1)
    assert np.max(np.abs(result.q[1])) <= 1e-12
    np.testing.assert_allclose(result.q, result.frames_q[0], rtol=0, atol=1e-12)


@dataclass(frozen=True)
class WaveOverBump(Problem):
    """A small hump of the surface (1 cm on 1 m) splitting into two waves over a smooth bump."""

    title = "small wave over a bump"
    components = ("h", "hu")
    required_aux = ("b",)
    defaults = {"solver": "augmented", "nx": 200, "t_final": 1.5, "limiter": "mc"}

    def domain(self):
        return 0.0, 25.0

    def solver_parameters(self):
        return {"g": G, "dry_tolerance": 1e-6}

    def initial_state(self, grid):
        x = grid.centers
        bed = 0.2 * np.exp(-(((x - 10.0) / 1.5) ** 2))
        surface = 1.0 + 0.01 * np.exp(-((x - 6.0) ** 2))
        return np.array([surface - bed, 0.0 * x]), bed[None]

    def boundaries(self):
        return Extrapolation(), Extrapolation()


@pytest.mark.parametrize("name", [n for n in WITH_BED
                                  if riemann_solvers.get(n).second_order_bed_term])
def test_unsteady_flow_over_a_bed_is_second_order(name):
    """Observed order of h (relative L1 against the 6400-cell run, averaged to each grid)
    >= 1.8 at second order: the wave corrections plus the bed source's Lax-Wendroff term.
    Without that term it is 1.76 on these grids and falling with Δx (1.58 from 800 to 1600
    cells against a 12800-cell run), with it 2.00 (measured at the commit adding it)."""
    reference = clawlike.run(WaveOverBump(), solver=name, order=2, nx=6400, frames=1).q[0]
    errors = []
    for nx in (400, 800):
        h = clawlike.run(WaveOverBump(), solver=name, order=2, nx=nx, frames=1).q[0]
        averaged = reference.reshape(nx, -1).mean(axis=1)
        errors.append(np.abs(h - averaged).sum() / np.abs(averaged).sum())
    assert math.log2(errors[0] / errors[1]) >= 1.8, errors


# -- dry states ---------------------------------------------------------------------------------
@pytest.mark.parametrize(("order", "tolerance"), [(1, 0.02), (2, 0.01)])
@pytest.mark.parametrize("name", SHALLOW)
def test_ritter_dam_break(name, order, tolerance):
    """Dry bed: h at the dam (mean of the two cells beside it) is Ritter's 4 h_l / 9 at
    800 cells within 1 % at second order, 2 % at first order (HLL-type solvers smear the
    sonic point over a few cells at first order: 1.2-1.5 % measured at commit 'dry states');
    h >= 0, mass conserved to round-off, dry cells carry no momentum."""
    result = clawlike.run("dam-break", solver=name, order=order, h_left=1.0, h_right=0.0,
                          g=1.0, nx=800, t_final=2.0, frames=1)
    h, hu = result.q
    dam = np.searchsorted(result.grid.centers, 0.0)
    assert abs(0.5 * (h[dam - 1] + h[dam]) - 4.0 / 9.0) <= tolerance * 4.0 / 9.0
    assert h.min() >= 0.0
    mass = h.sum() * result.grid.dx
    assert abs(mass - 5.0) <= 1e-12 * 5.0  # h_l = 1 on [-5, 0]; the front (x = 4) stays inside
    assert np.all(hu[h <= 1e-6] == 0.0)


@pytest.mark.parametrize("name", SHALLOW)
def test_thin_dam_break_onto_dry_bed_keeps_its_mass(name):
    """Issue #9's case (fwave once ended with 9x the mass and h = -0.135 m): a 5 mm column
    onto a dry bed at second order; the front stays inside [0, 10] until t = 6 s."""
    result = clawlike.run("dam-break", solver=name, order=2, h_left=0.005, h_right=0.0,
                          g=9.81, lower=0.0, upper=10.0, x_dam=5.0, t_final=6.0,
                          limiter="mc", nx=400, frames=1)
    h = result.q[0]
    assert h.min() >= 0.0
    assert abs(h.sum() * result.grid.dx - 0.025) <= 1e-12 * 0.025


def test_roe_survives_a_dry_front_at_second_order():
    """`clawlike run dam-break --set h_right=0 --nx 800` (roe, order 2) used to exit 3."""
    result = clawlike.run("dam-break", h_right=0.0, nx=800)
    assert result.q[0].min() >= 0.0


def test_zero_dry_momentum():
    """Momentum is zeroed exactly where h <= dry tolerance; depths are untouched."""
    q = np.array([[0.0, 1e-7, 1e-6, 2e-6, -1e-9], [0.3, -0.1, 0.2, 0.4, 0.5]])
    depth = q[0].copy()
    count = zero_dry_momentum(q, np.array([G, 1e-6]))
    np.testing.assert_array_equal(q[1], [0.0, 0.0, 0.0, 0.4, 0.0])
    np.testing.assert_array_equal(q[0], depth)
    assert count == 4


# -- the limiter ---------------------------------------------------------------------------------
def test_limiters_match_their_textbook_formulas():
    """φ(θ) of LeVeque (2002) eq. 6.39 written out here, θ = dot / |W|² (0 where W = 0)."""
    theta = np.linspace(-3.0, 5.0, 161)
    textbook = {
        "none": np.ones_like(theta),
        "minmod": np.maximum(0, np.minimum(1, theta)),
        "superbee": np.maximum.reduce([0 * theta, np.minimum(1, 2 * theta),
                                       np.minimum(2, theta)]),
        "vanleer": (theta + np.abs(theta)) / (1 + np.abs(theta)),
        "mc": np.maximum(0, np.minimum.reduce([(1 + theta) / 2, 2 + 0 * theta, 2 * theta])),
    }
    wnorm2 = np.full_like(theta, 0.7)
    for name, expected in textbook.items():
        got = phi_of_projections(theta * wnorm2, wnorm2, LIMITERS[name])
        np.testing.assert_allclose(got, expected, rtol=1e-14, atol=1e-15, err_msg=name)
        assert phi_of_projections(np.ones(1), np.zeros(1), LIMITERS[name])[0] == 0.0


# -- transonic rarefactions: the exact sonic state -----------------------------------------------
def sonic_point(h, u, family):
    """The state where u - c = 0 (family 1) or u + c = 0 (family 2) on the rarefaction curve
    through (h, u): u + 2c (resp. u - 2c) is a Riemann invariant, so c_s = (u + 2c)/3 and
    h_s = (u + 2c)²/(9 g) (resp. (2c - u)²/(9 g)), u_s = ±c_s (Toro 2001 §5.3)."""
    c = math.sqrt(G * h)
    c_s = (u + 2 * c) / 3 if family == 1 else (2 * c - u) / 3
    return c_s * c_s / G, c_s if family == 1 else -c_s


def on_the_1_rarefaction(h_l, u_l, h):
    """The state of depth h on the 1-rarefaction curve through (h_l, u_l): u + 2c constant."""
    return h, u_l + 2 * (math.sqrt(G * h_l) - math.sqrt(G * h))


def mirrored(state):
    h, u = state
    return h, -u


#: (left (h, u), right (h, u), family): a 1-rarefaction from subcritical to supercritical on
#: one curve; Ritter's dam break (right dry); and their mirror images (x -> -x, u -> -u), which
#: are transonic 2-rarefactions.
TRANSONIC_CASES = [
    ((1.0, 0.5), on_the_1_rarefaction(1.0, 0.5, 0.3), 1),
    ((1.0, 0.0), (0.0, 0.0), 1),
    (mirrored(on_the_1_rarefaction(1.0, 0.5, 0.3)), (1.0, -0.5), 2),
    ((0.0, 0.0), (1.0, 0.0), 2),
]
#: hydrostatic-hll takes them on a flat bed only (see ShallowWaterHydrostaticHLL Notes).
SONIC_SOLVERS = [name for name in ("hlle", "augmented", "hydrostatic-hll") if name in SHALLOW]


@pytest.mark.parametrize(("left", "right", "family"), TRANSONIC_CASES)
@pytest.mark.parametrize("name", SONIC_SOLVERS)
def test_transonic_rarefaction_takes_the_godunov_flux_at_the_sonic_point(name, left, right,
                                                                         family):
    """In a transonic rarefaction the exact solution at x/t = 0 is the sonic state, so the
    Godunov flux is f(q_s): A^-ΔQ = f(q_s) - f(q_l), A^+ΔQ = f(q_r) - f(q_s) (flat bed).
    Ritter: h_s = 4 h_l / 9 at the dam."""
    h_s, u_s = sonic_point(*(left if family == 1 else right), family)
    if right[0] == 0.0:
        assert h_s == pytest.approx(4.0 / 9.0)
    q_l = (left[0], left[0] * left[1])
    q_r = (right[0], right[0] * right[1])
    f_l = flux(*q_l) if q_l[0] > 0 else np.zeros(2)
    f_r = flux(*q_r) if q_r[0] > 0 else np.zeros(2)
    f_s = flux(h_s, h_s * u_s)
    _, _, amdq, apdq = one_interface(name, q_l, q_r)
    np.testing.assert_allclose(amdq[:, 0], f_s - f_l, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(apdq[:, 0], f_r - f_s, rtol=1e-12, atol=1e-13)


def test_a_bed_step_leaves_augmented_without_the_sonic_flux():
    """Over a bed step the homogeneous sonic state is not the interface state: augmented keeps
    its steady-state decomposition, whose fluctuations then sum to f(q_r) - f(q_l) - ψ and do
    not equal the flat-bed f(q_s) - f(q_l)."""
    left, right, _ = TRANSONIC_CASES[0]
    q_l, q_r = (left[0], left[0] * left[1]), (right[0], right[0] * right[1])
    h_s, u_s = sonic_point(*left, 1)
    _, _, amdq, _ = one_interface("augmented", q_l, q_r, (0.0, -0.01))
    # measured at 683396b: the mass fluctuation is 1.400 over the step against the flat-bed
    # f(q_s) - f(q_l) = 0.668 (Toro 2001 §5.3), 0.73 apart; 1e-3 separates the two with a wide
    # margin on either side (round-off is ~1e-16)
    assert abs(amdq[0, 0] - (h_s * u_s - q_l[1])) > 1e-3


def test_a_bed_step_leaves_hydrostatic_hll_without_the_sonic_flux():
    """Over a bed step hydrostatic-hll is the HLL flux of Audusse's reconstructed states
    q* = (h*, h* u), h_l* = h_l - Δb (Audusse et al. 2004, eq. 2.11), written out here,
    although those states form a transonic 1-rarefaction: the homogeneous sonic state is
    not the interface state there (with it, the hydraulic jump's Bernoulli branches were
    4.7x further from the exact ones, branch sonic). A^-ΔQ = F* + (0, ½ g (h_l² - h_l*²))
    - f(q_l), A^+ΔQ = f(q_r) - F* (h_r* = h_r on the higher side)."""
    (h_l, u_l), (h_r, u_r), _ = TRANSONIC_CASES[0]
    step = 0.01
    star_l, star_r = (h_l - step, (h_l - step) * u_l), (h_r, h_r * u_r)
    _, _, u_hat, c_hat = textbook_roe_averages(star_l, star_r)
    s1 = min(u_l - math.sqrt(G * star_l[0]), u_hat - c_hat)
    s2 = max(u_r + math.sqrt(G * h_r), u_hat + c_hat)
    assert u_l - math.sqrt(G * star_l[0]) < 0.0 < u_r - math.sqrt(G * h_r)  # transonic
    f_star_l, f_r = flux(*star_l), flux(*star_r)
    dq = np.subtract(star_r, star_l)
    hll = (s2 * f_star_l - s1 * f_r + s1 * s2 * dq) / (s2 - s1)
    pressure_l = np.array([0.0, 0.5 * G * (h_l * h_l - star_l[0] * star_l[0])])
    _, _, amdq, apdq = one_interface("hydrostatic-hll", (h_l, h_l * u_l), star_r, (0.0, step))
    # exact: the hand-written formula; round-off of O(10) operations on O(10) values
    np.testing.assert_allclose(amdq[:, 0], hll + pressure_l - flux(h_l, h_l * u_l), atol=1e-13)
    np.testing.assert_allclose(apdq[:, 0], f_r - hll, atol=1e-13)


# -- fwave at a receding shoreline ---------------------------------------------------------------
def test_fwave_does_not_empty_a_shoreline_cell():
    """The last wet cells of Thacker's bowl at 100 cells after 2 steps (where fwave's Roe
    f-waves once drained the right cell below zero): the Roe f-waves of LeVeque (2002) §15.5,
    written here, would leave a negative right middle depth h_r - A^+ΔQ_h / s_2; the solver
    instead returns HLLE f-waves with the depth jump δh = -Δb bounded by the HLL middle depth
    (George 2008 §4.3), also written here, and both middle depths are >= 0."""
    (h_l, hu_l, b_l), (h_r, hu_r, b_r) = (3.804e-2, -4.230e-3, 0.5659), (1.844e-3, -1.231e-3,
                                                                           0.6251)
    u_l, u_r = hu_l / h_l, hu_r / h_r
    delta = np.array([hu_r - hu_l, hu_r * u_r - hu_l * u_l
                      + G * 0.5 * (h_l + h_r) * ((h_r + b_r) - (h_l + b_l))])
    u_hat = (math.sqrt(h_l) * u_l + math.sqrt(h_r) * u_r) / (math.sqrt(h_l) + math.sqrt(h_r))
    c_hat = math.sqrt(G * 0.5 * (h_l + h_r))
    roe_s2 = u_hat + c_hat
    roe_beta_2 = (delta[1] - (u_hat - c_hat) * delta[0]) / (2 * c_hat)
    assert h_r - roe_beta_2 / roe_s2 < 0.0  # what the Roe f-waves would do
    s1 = min(u_l - math.sqrt(G * h_l), u_hat - c_hat)
    s2 = max(u_r + math.sqrt(G * h_r), u_hat + c_hat)
    h_hll = (hu_l - hu_r + s2 * h_r - s1 * h_l) / (s2 - s1)
    dd_h = min(max(-(b_r - b_l), h_hll * (s2 - s1) / s1), h_hll * (s2 - s1) / s2)
    w1 = (s2 * np.array([(h_r - h_l) - dd_h, hu_r - hu_l]) - delta) / (s2 - s1)
    _, speeds, amdq, apdq = one_interface("fwave", (h_l, hu_l), (h_r, hu_r), (b_l, b_r))
    np.testing.assert_allclose(speeds[:, 0], [s1, s2], rtol=1e-12)
    np.testing.assert_allclose(amdq[:, 0], s1 * w1, rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(apdq[:, 0], delta - s1 * w1, rtol=1e-10, atol=1e-15)
    assert h_l + amdq[0, 0] / s1 >= 0.0 and h_r - apdq[0, 0] / s2 >= -1e-15


def test_bounded_depth_jump_keeps_both_middle_depths_non_negative():
    """George (2008) §4.3: for s_1 < 0 < s_2 the decomposition of (Δh - δh, Δ(hu)) on (1, s_p)
    has middle depths h_hll - s_2 δh/(s_2 - s_1) and h_hll - s_1 δh/(s_2 - s_1); the bounded
    δh keeps both >= 0, and a δh that already does so is returned unchanged."""
    rng = np.random.default_rng(9)
    for _ in range(2000):
        s1, s2 = -rng.uniform(1e-3, 5.0), rng.uniform(1e-3, 5.0)
        h_hll, dd_h = rng.uniform(0.0, 2.0), rng.normal(0.0, 2.0)
        got = bounded_depth_jump(dd_h, h_hll, s1, s2, 1.0, 1.0)
        left, right = h_hll - s2 * got / (s2 - s1), h_hll - s1 * got / (s2 - s1)
        assert left >= -1e-12 and right >= -1e-12
        if h_hll - s2 * dd_h / (s2 - s1) >= 0.0 and h_hll - s1 * dd_h / (s2 - s1) >= 0.0:
            assert got == dd_h
