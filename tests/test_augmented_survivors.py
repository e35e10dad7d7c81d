"""Tests for the mutants of riemann/shallow_water/augmented.py that outlived the suite.

docs/mutation.md lists them: three in the near-critical test of ``steady_jumps`` (``bar *
tilde <= crit`` and ``bar * s1 * s2 <= crit`` with a ``*`` turned into ``/``) and two in the HLL
middle depth ``h_hll`` of ``augmented_interface``. Each test builds an interface state where
the mutant's answer differs and checks the kernel against a reference written here from
George (2008) and GeoClaw's implementation of it, ``riemann_aug_JCP`` in clawpack/riemann
``src/geoclaw_riemann_utils.f`` (the 5.3.1 form, with ``criticaltol = 1e-6``):

- the steady jumps (δh, δφ) subtracted before the decomposition are the hydrostatic ones,
  δh = -Δb and δφ = -g h̄ Δb, when the flow is within ``criticaltol`` of critical
  (``s1s2bar * s1s2tilde <= criticaltol`` or ``s1s2bar * sE1 * sE2 <= criticaltol``, with
  s1s2bar = ū² - g h̄, s1s2tilde = max(0, u_l u_r) - g h̄), else George's steady-flow jumps
  δh = Δb g h̄ / s1s2bar, δφ = -g h̄ Δb s1s2tilde / s1s2bar;
- δh is then bounded by the HLL middle depth
  h_hll = max((hu_l - hu_r + s_3 h_r - s_1 h_l)/(s_3 - s_1), 0) so that the middle depths
  h_hll - s_3 δh/(s_3 - s_1) (left of the steady wave) and h_hll - s_1 δh/(s_3 - s_1) (right)
  stay >= 0 (George 2008, §4.3; GeoClaw's ``hstarHLL``).

What the kernel subtracted is read from its output, never pinned: the f-waves are
Z_1 = β_1 (s_1, s_1²), Z_3 = β_3 (s_3, s_3²) plus β_2 in one momentum row, with
β_1 + β_3 = Δh - δh, so δh = Δh - Z_1h/s_1 - Z_3h/s_3 and the left and right middle depths
are h_l + Z_1h/s_1 and h_r - Z_3h/s_3; the fluctuations sum to f(q_r) - f(q_l) - (0, δφ)
(the f-wave consistency condition), so δφ = Δφ - (A^-ΔQ + A^+ΔQ)_hu with φ = hu u + ½ g h².
"""

from __future__ import annotations

import math

import pytest

from clawlike.riemann.shallow_water.augmented import augmented_interface

G = 9.81
DRY_TOLERANCE = 1e-6
#: GeoClaw's criticaltol (riemann_aug_JCP), the threshold of "near critical flow".
CRITICAL = 1e-6


def _solve(h_l, hu_l, b_l, h_r, hu_r, b_r):
    """The kernel's output and what it subtracted: (out, δh, δφ, left and right middle depth)."""
    out = augmented_interface(h_l, hu_l, b_l, h_r, hu_r, b_r, G, DRY_TOLERANCE)
    z1_h, z3_h, s1, s3 = out[0], out[2], out[4], out[5]
    d_phi = (hu_r * hu_r / h_r + 0.5 * G * h_r * h_r) - (hu_l * hu_l / h_l + 0.5 * G * h_l * h_l)
    dd_h = (h_r - h_l) - z1_h / s1 - z3_h / s3
    dd_phi = d_phi - (out[7] + out[9])
    assert out[6] + out[8] == pytest.approx(hu_r - hu_l, abs=1e-13)  # mass row of the sum
    return out, dd_h, dd_phi, h_l + z1_h / s1, h_r - z3_h / s3


def _by_hand(h_l, u_l, h_r, u_r):
    """g h̄, s1s2bar, s1s2tilde and the Einfeldt speeds (Roe averages; Einfeldt 1988)."""
    g_h = G * 0.5 * (h_l + h_r)
    bar = 0.25 * (u_l + u_r) ** 2 - g_h
    tilde = max(0.0, u_l * u_r) - g_h
    root_l, root_r = math.sqrt(h_l), math.sqrt(h_r)
    u_hat = (root_l * u_l + root_r * u_r) / (root_l + root_r)
    c_hat = math.sqrt(g_h)
    s1 = min(u_l - math.sqrt(G * h_l), u_hat - c_hat)
    s3 = max(u_r + math.sqrt(G * h_r), u_hat + c_hat)
    return g_h, bar, tilde, s1, s3


def _tilde_state():
    """Both sides supercritical to the right, h_l = 1, h_r = 4, with u_l u_r = g h̄ + 1e-7.

    u_l u_r > c_l c_r = g √(h_l h_r) for supercritical sides, so u_l u_r = g h̄ needs
    h_l ≠ h_r: Froude numbers F_l F_r = h̄/√(h_l h_r) = 1.25, here F_l = √1.25.
    """
    h_l, h_r = 1.0, 4.0
    u_l = math.sqrt(1.25) * math.sqrt(G * h_l)
    u_r = (G * 0.5 * (h_l + h_r) + 1e-7) / u_l
    return h_l, u_l, h_r, u_r


def _slow_left_state():
    """h_l = h_r = 1, u_l = c + 5e-6 (s_1 = u_l - c_l = 5e-6), u_r = c + 3e-3."""
    c = math.sqrt(G)
    return 1.0, c + 5e-6, 1.0, c + 3e-3


def _uniform_state():
    """A uniform flow h = 10, u = c + 4.5e-4: Froude number 1 + 4.5e-5."""
    return 10.0, math.sqrt(G * 10.0) + 4.5e-4, 10.0, math.sqrt(G * 10.0) + 4.5e-4


@pytest.mark.validation
@pytest.mark.parametrize(("state", "criterion"), [
    (_tilde_state, "tilde"), (_slow_left_state, "speeds"),
])
def test_near_critical_flow_over_a_step_takes_the_hydrostatic_jumps(state, criterion):
    """Within criticaltol of critical flow the steady jumps are the hydrostatic ones,
    δh = -Δb and δφ = -g h̄ Δb (George 2008, §4; GeoClaw's riemann_aug_JCP, which takes the
    state as near-critical when s1s2bar·s1s2tilde <= 1e-6 or s1s2bar·s_1·s_3 <= 1e-6).
    Bed step Δb = 0.01 (resp. 1e-4) under flows built for one criterion each, checked here by
    hand with the Einfeldt speeds (Roe averages; George's s_1 = min(s_E1, s_2m),
    s_3 = max(s_E2, s_1m) are those here, the middle-state speeds lying inside; the kernel's
    speeds are checked to be them):

    - ``tilde``: s1s2tilde = 1e-7, s1s2bar = 3.07, so s1s2bar·s1s2tilde = 3.1e-7 <= 1e-6. Kills
      ``augmented.py:93:38 '*' -> '/'``: s1s2bar/s1s2tilde = 3e7, no other criterion holds
      (s1s2bar·s_1·s_3 = 15), so the mutant takes George's jumps, δh = Δb g h̄/s1s2bar = 0.08
      (instead of -0.01) and δφ clipped to -g h_l Δb = -0.098 (instead of -0.245).
    - ``speeds``: s_1 = 5e-6, s1s2bar = 9.4e-3, s_3 = 6.27: s1s2bar·s_1·s_3 = 3e-7 <= 1e-6,
      s1s2bar·s1s2tilde = 8.9e-5 is not. Kills ``augmented.py:93:61 '*' -> '/'``: its
      s1s2bar/s_1·s_3 = 1.2e4, so it takes δh = Δb g h̄/s1s2bar = 0.10 (instead of -1e-4).

    Tolerances: 1e-9 relative on s_1 (u - c = 5e-6 cancels 6 of 16 digits), 1e-12 on s_3,
    1e-13 absolute on δh and δφ (O(1) numbers, few roundings).
    """
    h_l, u_l, h_r, u_r = state()
    d_b = 0.01 if criterion == "tilde" else 1e-4
    g_h, bar, tilde, s1, s3 = _by_hand(h_l, u_l, h_r, u_r)
    assert u_l > math.sqrt(G * h_l) and u_r > math.sqrt(G * h_r)  # supercritical both sides
    if criterion == "tilde":
        assert 0.0 < bar * tilde <= CRITICAL < bar * s1 * s3
    else:
        assert 0.0 < bar * s1 * s3 <= CRITICAL < bar * tilde
    out, dd_h, dd_phi, _, _ = _solve(h_l, h_l * u_l, 0.0, h_r, h_r * u_r, d_b)
    assert out[4] == pytest.approx(s1, rel=1e-9) and out[5] == pytest.approx(s3, rel=1e-12)
    assert dd_h == pytest.approx(-d_b, abs=1e-13)
    assert dd_phi == pytest.approx(-g_h * d_b, abs=1e-13)


@pytest.mark.validation
@pytest.mark.parametrize("d_b", [1e-4, -1e-4])
def test_a_uniform_flow_just_above_critical_takes_georges_steady_jump(d_b):
    """A uniform supercritical flow h = 10 m, u = c + 4.5e-4 (Froude 1 + 4.5e-5) over a bed
    step Δb = ±1e-4 m: not within criticaltol of critical flow by any of GeoClaw's criteria
    (checked by hand below; for a uniform state the exact middle state is the state itself, so
    s_1m = u - c > 0 and s_2m = u + c > 0 are not transonic), so the depth jump is George's
    steady-flow jump δh = Δb g h̄/(ū² - g h̄) (George 2008, §4: the linearised steady
    equations, (u² - g h) h_x = g h b_x at constant discharge), 1.10 m per 1e-4 m of step,
    inside the HLL bounds [-h_l, h_hll (s_3 - s_1)/s_1] (h_hll = h for a uniform state), and
    δφ = -g h̄ Δb s1s2tilde/s1s2bar = -g h Δb (s1s2tilde = s1s2bar at u_l = u_r).
    Kills ``augmented.py:93:66 '*' -> '/'``: s1s2bar·s_1/s_3 = 2e-7 <= 1e-6, so the mutant
    takes the flow as near-critical and δh = -Δb (4 orders smaller). Tolerances: 1e-9 relative
    on δh (s1s2bar = u² - g h cancels 4 of 16 digits), 1e-13 absolute on δφ.
    """
    h_l, u_l, h_r, u_r = _uniform_state()
    g_h, bar, tilde, s1, s3 = _by_hand(h_l, u_l, h_r, u_r)
    assert abs(bar) > CRITICAL and bar * tilde > CRITICAL and bar * s1 * s3 > CRITICAL
    assert min(abs(s1), abs(s3)) >= CRITICAL and 0.0 < s1 < s3
    out, dd_h, dd_phi, _, _ = _solve(h_l, h_l * u_l, 0.0, h_r, h_r * u_r, d_b)
    assert out[4] == pytest.approx(s1, rel=1e-9) and out[5] == pytest.approx(s3, rel=1e-12)
    steady = d_b * g_h / bar
    assert -h_l < steady < h_l * (s3 - s1) / s1  # the HLL bounds do not bind
    assert dd_h == pytest.approx(steady, rel=1e-9)
    assert dd_phi == pytest.approx(-g_h * d_b * tilde / bar, abs=1e-13)


@pytest.mark.validation
@pytest.mark.parametrize(("state", "side"), [
    ((1.0, 0.5, 0.0, 0.1, -0.05, 2.0), "right"),  # step up to the right
    ((0.1, 0.05, 2.0, 1.0, -0.5, 0.0), "left"),   # its mirror image
])
def test_the_hll_bound_on_the_depth_jump_leaves_the_middle_depth_zero(state, side):
    """Converging flows (u_l = 0.5, u_r = -0.5, so ū = 0 and both of George's depth jumps,
    hydrostatic and steady, are δh = -Δb) against a 2 m bed step with 0.1 m of water on it:
    δh = -Δb would make the middle depth on the shallow side negative,
    h_hll - s δh/(s_3 - s_1) < 0, so George's bound (2008, §4.3) must stop δh where that depth
    is 0: δh = h_hll (s_3 - s_1)/s_1 (step on the right) or h_hll (s_3 - s_1)/s_3 (on the left),
    with h_hll = (hu_l - hu_r + s_3 h_r - s_1 h_l)/(s_3 - s_1) computed here from the
    solver's wave speeds. Checked: the kernel's δh is that bound, the shallow side's middle
    depth is 0 and the other >= 0. Tolerance 1e-13 absolute (O(1) numbers, few roundings).
    Kills ``augmented.py:136:23 '-' -> '+'`` (hu_l + hu_r: h_hll 0.641 instead of 0.660, resp.
    0.468, so a middle depth of 0.019, resp. 0.19) and ``136:53 '/' -> '*'`` (h_hll 17.9, the
    bound no longer binds, δh = -Δb and the middle depth is -0.36).
    """
    h_l, hu_l, b_l, h_r, hu_r, b_r = state
    out, dd_h, _, middle_l, middle_r = _solve(*state)
    s1, s3 = out[4], out[5]
    assert s1 < -CRITICAL and s3 > CRITICAL
    width = s3 - s1
    h_hll = max((hu_l - hu_r + s3 * h_r - s1 * h_l) / width, 0.0)
    unbounded = -(b_r - b_l)
    if side == "right":
        bound = h_hll * width / s1
        assert unbounded < bound  # the bound binds
        shallow, other = middle_r, middle_l
    else:
        bound = h_hll * width / s3
        assert unbounded > bound
        shallow, other = middle_l, middle_r
    assert dd_h == pytest.approx(bound, abs=1e-13)
    assert shallow == pytest.approx(0.0, abs=1e-13)
    assert other >= 0.0
