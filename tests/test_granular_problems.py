"""The column-collapse problems (MODEL.md §5-8): budgets, positivity, stopping, switches.

Most runs use Δx = 4e-3 m (500 cells, ~400 steps, ~0.1 s); one runs the default Δx = 1e-3 m.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import clawlike
from clawlike.problems.collapse import LarrieuCollapse, SedimentingCollapse
from clawlike.problems.granular_constants import H_FRONT
from clawlike.sources.granular import (
    CoulombFriction,
    PositivityClip,
    PouliquenFriction,
    RainingColumn,
    Sedimentation,
    WedgeRemoval,
)

COARSE = 4e-3
#: Mass budgets close to round-off: ~1e3 steps of sums of O(1) terms, each with a relative
#: error of ~1e-16, stay far below 1e-12.
ROUND_OFF = 1e-12
#: Regression values recorded at commit a048c8a (Δx = 4 mm unless named): run-outs are cell
#: edges and are pinned to the cell (abs 1e-9 m); times and heights to 1e-9 relative.
#: Re-recorded at commit 540c4fd (branch sonic: hydrostatic-hll takes Godunov's flux at the
#: sonic state of transonic rarefactions on a flat bed, i.e. over the bare bed ahead of the
#: deposit): static times and back heights moved by < 0.1 % (default 0.7128595 -> 0.7131151 s,
#: 0.2257889 -> 0.2259650 m; wedge_none 0.1647940 -> 0.1647479 m; wedge_straight
#: 0.7463436 -> 0.7461735 s, 0.2202645 -> 0.2204443 m), the run-out with the wedge's momentum
#: off by one cell (0.776 -> 0.78) and its front at 0.25 s by two (0.264 -> 0.272); the
#: default run-out and all others are unchanged. At Δx = 1 mm the flagship's run-out stays
#: 0.803 m and t∞ moves 0.71203 -> 0.71196 s (0.01 %).
RECORDED = {
    "runout_default_dx": 0.803,
    "runout": {"default": 0.8, "rain_momentum_off": 0.78, "sedimentation_momentum_off": 0.876,
               "wedge_momentum_off": 0.78, "Ls_fall_fast": 0.756, "Ls_fall_slow": 0.82,
               "wedge_none": 0.796, "wedge_straight": 0.796,
               # fwave with a 1e-8 m prelayer: 0.8 (= default) at a048c8a; 0.796, one 4 mm
               # cell shorter, since e3ae0d2 (branch riemann: fwave's entropy fix, HLLE
               # f-waves at thin and dry fronts, dry cells' momentum zeroed)
               "fwave_prelayer": 0.796},
    "static_time": {"default": 0.7131150957198489, "wedge_none": 0.8300000000000001,
                    "wedge_straight": 0.7461734883065523},
    "back_height": {"default": 0.2259650362399503, "wedge_none": 0.16474786266728722,
                    "wedge_straight": 0.2204443424785106},
    "front_at_0.25s": {"wedge_momentum_on": 0.204, "wedge_momentum_off": 0.272},
}


def assert_recorded(kind, name, value):
    """``value`` equals the regression value RECORDED[kind][name] (see RECORDED)."""
    want = RECORDED[kind][name]
    if kind in ("runout", "front_at_0.25s"):
        assert value == pytest.approx(want, abs=1e-9), (kind, name)
    else:
        assert value == pytest.approx(want, rel=1e-9), (kind, name)


def run(dx=COARSE, **values):
    return clawlike.run("sedimenting-collapse", dx=dx, **values)


def _check_budget_positivity_and_stop(result):
    """h ≥ 0 in every frame and at every step, mass budget to round-off, stopped by itself."""
    s = result.summary
    assert result.frames_q[:, 0].min() >= 0.0 and s["min_h_m"] >= 0.0
    assert abs(s["mass_error_rel"]) < ROUND_OFF
    assert s["static_time_s"] == s["t_final_s"] < result.settings.t_final
    assert s["rain_time_s"] < s["static_time_s"]


@pytest.fixture(scope="module")
def default_coarse():
    return run()


@pytest.fixture(scope="module")
def variants():
    """Summaries of one-switch variants of the default scene at Δx = 4e-3 m."""
    cases = {
        "wedge_none": {"wedge": "none"},
        "wedge_straight": {"wedge": "straight"},
        "rain_momentum_off": {"rain_momentum": False},
        "wedge_momentum_off": {"wedge_momentum": False},
        "Ls_fall_fast": {"Ls_fall": 0.35},
        "Ls_fall_slow": {"Ls_fall": 0.1},
    }
    return {name: run(**values).summary for name, values in cases.items()}


@pytest.mark.validation
def test_default_scene_coarse_budget_positivity_and_stop(default_coarse):
    """Budgets to round-off, the rained volume (h0 − h_i) x0 and t_r = √(2 (h0 − h_i)/g)
    (MODEL.md §3.2) to round-off."""
    _check_budget_positivity_and_stop(default_coarse)
    s = default_coarse.summary
    # analytic mass drift: ∫(h+b) against h_i x0 + x0 g min(t,t_r)²/2 at every step
    assert s["mass_drift_max_rel"] < ROUND_OFF
    assert s["rained_m2"] == pytest.approx((7 * 0.09 - 0.009) * 0.09, rel=ROUND_OFF)
    assert 0.0 < s["wedge_time_s"] < s["rain_time_s"] == pytest.approx(math.sqrt(2 * 0.621 / 9.81))
    assert s["front_stop_time_s"] <= s["static_time_s"]
    assert "front_position" in default_coarse.diagnostics
    assert default_coarse.diagnostics["front_position"][1] == "m"
    assert default_coarse.diagnostics["front_position"][0][-1] == s["runout_m"]


@pytest.mark.validation
@pytest.mark.regression
def test_default_scene_at_default_dx():
    """Δx = 1e-3 m (MODEL.md §6): budget, positivity and stop (validation); the run-out is a
    regression value (RECORDED). For information, not asserted: Lube et al.'s laboratory law
    (x_∞ − x0)/x0 = 1.9 a^(2/3) ≈ 6.95 for a = 7 (MODEL.md §8); the model gives
    (0.803 − 0.09)/0.09 = 7.92, 14 % above it, at Doyle et al.'s best-match parameters."""
    result = clawlike.run("sedimenting-collapse")
    _check_budget_positivity_and_stop(result)
    s = result.summary
    assert s["cells"] == 2000
    assert s["runout_m"] == pytest.approx(RECORDED["runout_default_dx"], abs=1e-9)


@pytest.mark.validation
def test_wedge_time_in_monitor_matches_the_source_event():
    sim = clawlike.simulation("sedimenting-collapse", dx=COARSE)
    result = sim.run()
    (memory,) = [
        m for src, m in zip(sim.sources, sim.memory, strict=True) if isinstance(src, Sedimentation)
    ]
    assert memory["wedge_time"] == result.summary["wedge_time_s"]
    # MODEL.md §3.4: triggered when h at the wall first reaches h_c; b(0) = W_s(x_0) then.
    # An exact property, no tolerance: by then the front has passed the lock's edge x0 = 0.09 m
    assert memory["wedge_front"] > 0.09


def test_only_needed_sources_are_built():
    settings = clawlike.RunSettings(solver="hydrostatic-hll", order=1)

    def kinds(**values):
        return [type(s) for s in SedimentingCollapse(**values).sources(settings)]

    assert kinds() == [CoulombFriction, RainingColumn, Sedimentation]
    assert kinds(mu=0.0) == [RainingColumn, Sedimentation]
    assert kinds(Ls=0.0) == [CoulombFriction, RainingColumn, WedgeRemoval]
    assert kinds(Ls=0.0, wedge="none") == [CoulombFriction, RainingColumn]
    assert kinds(friction="pouliquen")[0] is PouliquenFriction
    assert SedimentingCollapse(wedge="none").sources(settings)[-1].wedge is None
    # the counted clip is the simulation's choice, from the solver's metadata (issue #12)
    assert PositivityClip not in kinds()
    sim = clawlike.simulation("sedimenting-collapse", solver="fwave", order=1, dx=COARSE)
    assert type(sim.sources[0]) is PositivityClip
    sim = clawlike.simulation("sedimenting-collapse", order=2, dx=COARSE)
    assert type(sim.sources[0]) is PositivityClip
    larrieu = [type(s) for s in LarrieuCollapse().sources(settings)]
    assert larrieu == [CoulombFriction, RainingColumn]
    assert LarrieuCollapse().sources(settings)[1].momentum is False


@pytest.mark.regression
def test_wedge_shapes_change_static_time_and_back_height(default_coarse, variants):
    """The wedge removes at once the thickest flowing material at the wall, so it leaves a
    higher back deposit (h_∞ ≥ h_c-ish) and less to sediment: t_∞ shortens. The curved wedge
    reaches the flow front and removes more than the straight one (to x0): shorter t_∞ still."""
    s = default_coarse.summary
    none, straight = variants["wedge_none"], variants["wedge_straight"]
    assert s["static_time_s"] < straight["static_time_s"] < none["static_time_s"]
    assert none["back_height_m"] < straight["back_height_m"]
    assert none["back_height_m"] < s["back_height_m"]
    assert math.isnan(none["wedge_time_s"])
    for name, summary in (("default", s), ("wedge_none", none), ("wedge_straight", straight)):
        assert_recorded("static_time", name, summary["static_time_s"])
        assert_recorded("back_height", name, summary["back_height_m"])


@pytest.mark.regression
def test_rain_momentum_off_shortens_runout(default_coarse, variants):
    """Rain without momentum adds mass at u = 0 to the collapsing column (hu unchanged, u
    drops): less momentum, shorter run-out."""
    assert variants["rain_momentum_off"]["runout_m"] < default_coarse.summary["runout_m"]
    assert_recorded("runout", "rain_momentum_off", variants["rain_momentum_off"]["runout_m"])
    assert_recorded("runout", "default", default_coarse.summary["runout_m"])


@pytest.mark.regression
def test_sedimentation_momentum_off_lengthens_runout(default_coarse):
    """Off, the sedimenting mass leaves its momentum in the layer: u = hu/h grows as h thins,
    so the layer travels further (and thin fast cells make the run take many more steps)."""
    off = run(sedimentation_momentum=False)
    _check_budget_positivity_and_stop(off)
    assert off.summary["runout_m"] > default_coarse.summary["runout_m"]
    assert_recorded("runout", "sedimentation_momentum_off", off.summary["runout_m"])


@pytest.mark.regression
def test_wedge_momentum_off_fast_early_then_shorter_runout(default_coarse, variants):
    """Off, the layer left after the wedge keeps the wedge's momentum, so it is faster right
    after t_w; but sedimentation removes L_s per unit *wetted length*, so the faster, thinner
    spreading layer loses its mass sooner and stops short: the final run-out is shorter."""
    early = [
        clawlike.run(
            "sedimenting-collapse", dx=COARSE, wedge_momentum=wm, output_times=[0.25]
        ).diagnostics["front_position"][0][-1]
        for wm in (True, False)
    ]
    assert early[1] > early[0]
    assert variants["wedge_momentum_off"]["runout_m"] < default_coarse.summary["runout_m"]
    assert_recorded("front_at_0.25s", "wedge_momentum_on", early[0])
    assert_recorded("front_at_0.25s", "wedge_momentum_off", early[1])
    assert_recorded("runout", "wedge_momentum_off", variants["wedge_momentum_off"]["runout_m"])


@pytest.mark.regression
@pytest.mark.validation
def test_two_stage_sedimentation(default_coarse, variants):
    """L_s1 = Ls_fall applies before t_r: a faster first stage deposits more during the fall
    and shortens the run-out, a slower one lengthens it."""
    src = SedimentingCollapse(Ls_fall=0.35).sources(clawlike.RunSettings(order=1))[-1]
    t_r = src.fall_time
    # exact: L_s Δt within one stage (one product: round-off)
    assert src.depth_lost(0.5 * t_r, 1e-3) == pytest.approx(0.35e-3, rel=1e-12)
    assert src.depth_lost(1.5 * t_r, 1e-3) == pytest.approx(0.2e-3, rel=1e-12)
    assert SedimentingCollapse().sources(clawlike.RunSettings(order=1))[-1].rate_fall == 0.2
    base = default_coarse.summary["runout_m"]
    assert variants["Ls_fall_fast"]["runout_m"] < base < variants["Ls_fall_slow"]["runout_m"]
    for name in ("Ls_fall_fast", "Ls_fall_slow"):
        assert_recorded("runout", name, variants[name]["runout_m"])


@pytest.mark.regression
@pytest.mark.validation
def test_fwave_with_prelayer_counts_clipping_and_agrees():
    """Doyle et al.'s set-up: f-wave Roe with a prelayer ε = 1e-8 m; the budget (with the
    clipped volume counted) closes to round-off (validation); the run-out is within one cell
    of the default solver's (0.8 m) and pinned (0.796 m, RECORDED: regression)."""
    result = run(solver="fwave", prelayer=1e-8)
    _check_budget_positivity_and_stop(result)
    assert abs(result.summary["runout_m"] - RECORDED["runout"]["default"]) <= 0.004 + 1e-9
    assert_recorded("runout", "fwave_prelayer", result.summary["runout_m"])


@pytest.mark.validation
def test_second_order_counts_its_clipping():
    result = run(order=2)
    _check_budget_positivity_and_stop(result)


@pytest.mark.validation
def test_pouliquen_collapse_with_trbdf2():
    result = run(friction="pouliquen")
    _check_budget_positivity_and_stop(result)
    assert np.all(np.isfinite(result.frames_q))


@pytest.mark.validation
def test_larrieu_collapse_stops_at_rest_without_deposit():
    """No sedimentation and no wedge: b stays 0 and the run stops once every cell with
    h > h_front is at rest after t_r (Coulomb friction stops cells exactly)."""
    result = clawlike.run("larrieu-collapse", dx=COARSE)
    assert np.all(result.aux == 0.0)
    _check_budget_positivity_and_stop(result)
    moving = result.q[0] > H_FRONT
    assert np.all(result.q[1][moving] == 0.0)


def test_resumed_run_continues_exactly():
    """Checkpoint at t = 0.3 s (through JSON), restore into a new simulation: same end state."""
    values = {"dx": COARSE, "output_times": [0.3, 5.0]}
    saved = {}

    def grab(sim):
        if sim.frame_index == 2:
            saved.update(sim.checkpoint())

    straight = clawlike.simulation("sedimenting-collapse", **values).run(on_frame=grab)
    for key in ("memory", "monitor", "budget"):
        saved[key] = json.loads(json.dumps(saved[key]))
    resumed_sim = clawlike.simulation("sedimenting-collapse", **values)
    resumed_sim.restore(saved)
    resumed = resumed_sim.run()
    assert np.array_equal(resumed.q, straight.q) and np.array_equal(resumed.aux, straight.aux)
    for key in ("runout_m", "front_stop_time_s", "static_time_s", "wedge_time_s", "mass_error_rel"):
        assert resumed.summary[key] == straight.summary[key]


#: Run-outs [m] at Δx = 4 mm recorded at commit a048c8a for the granular hard cases of
#: test_hard_cases.py, whose tests assert only their order (the exact sizes of the friction
#: terms behind them are tested on a uniform layer in test_granular_switches.py); mu0
#: re-recorded at commit 540c4fd, one cell longer (0.912 -> 0.916: hydrostatic-hll's sonic
#: flux on a flat bed, branch sonic).
HARD_CASE_RUNOUTS = {"mu0": ({"mu": 0.0, "length": 4.0}, 0.916),
                     "mu2": ({"mu": 2.0}, 0.348),
                     "steep_35": ({"theta": 35.0, "length": 6.0}, 0.896),
                     "a30": ({"a": 30.0, "length": 6.0}, 1.908)}


@pytest.mark.regression
@pytest.mark.parametrize("case", list(HARD_CASE_RUNOUTS))
def test_hard_case_runouts_are_pinned(case):
    """Pinned to the cell (abs 1e-9 m; run-outs are cell edges). For information: Lube et
    al.'s law (x∞ − x0)/x0 = 1.9 a^(2/3) puts the a = 30 / a = 7 run-out ratio at 2.43; the
    model gives 1.908/0.8 = 2.39."""
    values, runout = HARD_CASE_RUNOUTS[case]
    result = run(**values)
    _check_budget_positivity_and_stop(result)
    assert result.summary["runout_m"] == pytest.approx(runout, abs=1e-9)
