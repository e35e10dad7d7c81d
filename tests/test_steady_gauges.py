"""Steady states, the public stepping API, monitors with the step length, and gauges."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

import clawlike
from clawlike.cli import main
from clawlike.io import open_run
from clawlike.open_boundaries import FreeOutflow, ImposedDepth, ImposedDischarge
from clawlike.problems.bump import Bump
from clawlike.problems.hydraulics import HydraulicJump, jump_position
from clawlike.problems.shallow_water import DamBreak


@pytest.mark.validation
# -- steady states ------------------------------------------------------------------------
def test_steady_tolerance_stops_the_jump_flow_at_its_bernoulli_solution():
    """From water at rest the flow over the bump settles; the run stops once
    max|ΔQ|/Δt < 1e-6, and there h follows the Bernoulli branches of the exact steady
    state (SWASHES §3.1.3) away from the jump, with the first-order scheme's O(Δx) error."""
    result = clawlike.run("hydraulic-jump", nx=250, t_final=2000.0, frames=4, order=1,
                          steady_tolerance=1e-6)
    summary = result.summary
    assert summary["steady_reached"] and summary["steady_residual"] < 1e-6
    assert summary["steady_time_s"] == result.t < 2000.0
    exact = HydraulicJump().exact_solution(result.grid.centers, 0.0)
    far = np.abs(result.grid.centers - jump_position(0.18, 0.33, 9.81)) > 1.0
    assert np.abs(result.q[0] - exact[0])[far].max() < 0.01
    residuals = result.diagnostics["steady_residual"][0]
    assert np.isnan(residuals[0]) and residuals[-1] == summary["steady_residual"]


def test_a_run_that_never_settles_ends_at_t_final_says_so_and_keeps_its_history(capsys):
    status = main(["run", "hydraulic-jump", "--nx", "50", "--set", "t_final=5",
                   "--set", "steady_tolerance=1e-12"])
    captured = capsys.readouterr()
    assert status == 0
    assert "not steady" in captured.err and len(captured.err.strip().splitlines()) == 1
    result = clawlike.run("hydraulic-jump", nx=50, t_final=5.0, steady_tolerance=1e-12)
    assert not result.summary["steady_reached"] and np.isnan(result.summary["steady_time_s"])
    assert result.t >= 5.0  # exact: the run goes on to t_final = 5 s (no steady stop)
    history = result.extra["steady_history"]
    assert history["t"].size == result.summary["steps"] and np.all(history["residual"] > 0)


def test_landing_on_output_times_does_not_disturb_a_converged_state():
    """A converged second-order state (residual < 1e-10) run on for 13 frames: steps cut
    short to land on the output times move it (the equilibrium depends on Δt through
    1 − Δt|s|/Δx), full steps with steady_tolerance do not."""
    converged = clawlike.run("hydraulic-jump", nx=100, t_final=3000.0, frames=1,
                             steady_tolerance=1e-10)
    assert converged.summary["steady_reached"]
    drift = {}
    for tolerance in (0.0, 1e-14):
        sim = clawlike.simulation("hydraulic-jump", nx=100, t_final=7.3, frames=13,
                                  steady_tolerance=tolerance)
        sim.q[...] = converged.q
        drift[tolerance] = np.abs(sim.run().q - converged.q).max()
    # measured at d330f6b: 1.6e-9 with full steps (a residual < 1e-10 m/s over 7.3 s moves q
    # by ~1e-9) and 2.5e-3 with cut steps (the second-order equilibrium's O(1 - Δt|s|/Δx)
    # dependence on Δt); the thresholds separate them by ~60x above and ~25x below
    assert drift[1e-14] < 1e-7 < 1e-4 < drift[0.0]


# -- monitors and the stepping API ----------------------------------------------------------
class StepLog(clawlike.Monitor):
    def __init__(self):
        self.memory, self.steps = {}, []

    def after_step(self, t, q, aux, dt):
        self.steps.append((t, dt))
        return False


@dataclass(frozen=True)
class LoggedDamBreak(DamBreak):
    def make_monitor(self, grid):
        return StepLog()


def test_monitors_receive_the_step_length():
    sim = clawlike.simulation(LoggedDamBreak(), nx=100, t_final=1.0, frames=3)
    sim.run()
    times, lengths = np.array(sim.monitor.steps).T
    # the steps tile [0, t_final]: round-off of <= 1000 additions of ½ ulp(1) each, 1e-13
    assert lengths.sum() == pytest.approx(1.0, rel=1e-12)
    # t_n+1 = fl(t_n + Δt_n): |fl(t_n+1 - t_n) - Δt_n| <= ulp(1) = 2.2e-16 for t <= 1
    np.testing.assert_allclose(np.diff(times), lengths[1:], rtol=0, atol=2.3e-16)


def test_step_chooses_the_initial_step_from_the_wave_speeds():
    """dt = cfl Δx / max|s| with the speeds of the initial Riemann problems (the NumPy
    solve of the solver, independent of the compiled kernels), including the boundaries."""
    sim = clawlike.simulation("dam-break", nx=100, t_final=1.0)
    q = np.concatenate([sim.q[:, :1], sim.q, sim.q[:, -1:]], axis=1)  # extrapolation
    _, speeds, _, _ = sim.rp.solve(q[:, :-1], q[:, 1:], np.zeros((1, 101)), np.zeros((1, 101)))
    expected = sim.settings.cfl * sim.grid.dx / np.abs(speeds).max()
    assert sim.step() == pytest.approx(expected, rel=1e-12)
    assert sim.steps == 1 and sim.t == pytest.approx(expected, rel=1e-12)


def test_advance_lands_exactly_and_matches_run():
    sim = clawlike.simulation("dam-break", nx=100, t_final=1.0, frames=2)
    assert sim.advance(0.5) is False and sim.t == 0.5
    sim.advance(1.0)
    reference = clawlike.run("dam-break", nx=100, t_final=1.0, frames=2)
    np.testing.assert_array_equal(sim.q, reference.q)  # same steps, same numbers
    with pytest.raises(clawlike.ClawlikeInputError):
        sim.advance(0.2)


# -- gauges -----------------------------------------------------------------------------------
GAUGE_RUN = {"nx": 100, "t_final": 1.0, "frames": 4, "gauges": [-3.0, 0.123, 4.9],
             "gauge_interval": 0.25}


@pytest.mark.validation
def test_gauges_equal_the_interpolated_field_at_the_frames():
    """Sampled at the frame times (every 0.25 s), each gauge is the linear interpolation
    of that frame between the cell centres (np.interp), to round-off; η = h + b."""
    result = clawlike.run("dam-break", **GAUGE_RUN)
    ds = result.to_dataset()
    x = result.grid.centers
    for position in GAUGE_RUN["gauges"]:
        gauge = ds.claw.gauge(position)
        np.testing.assert_allclose(gauge["gauge_time"].values, result.times, atol=1e-12)
        for c, name in enumerate(result.components):
            expected = [np.interp(position, x, frame[c]) for frame in result.frames_q]
            np.testing.assert_allclose(gauge[name].values, expected, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(gauge["surface"].values, gauge["h"].values, atol=0)  # b = 0


def test_every_step_gauges_and_the_file_round_trip(tmp_path):
    path = tmp_path / "gauges.nc"
    args = ["run", "dam-break", "--nx", "100", "--set", "t_final=0.5", "--set",
            "gauges=[0.5, 1.5]", "-o", str(path), "--quiet"]
    assert main(args) == 0
    ds = open_run(path)
    memory = clawlike.run("dam-break", nx=100, t_final=0.5, gauges=[0.5, 1.5]).to_dataset()
    assert ds.attrs["featureType"] == "timeSeries"
    assert ds["gauge_time"].size == memory.attrs["summary_steps"] + 1  # t = 0 and every step
    for name in ("gauge_h", "gauge_hu", "gauge_surface"):
        np.testing.assert_array_equal(ds[name].values, memory[name].values)
    assert list(ds["station_name"].values) == ["x=0.5m", "x=1.5m"]


def test_gauge_file_passes_the_cf_checker(tmp_path):
    from compliance_checker.runner import CheckSuite

    path = tmp_path / "gauges.nc"
    assert main(["run", "dam-break", "--nx", "50", "--set", "t_final=0.5", "--set",
                 "gauges=[0.5, 1.5]", "--set", "gauge_interval=0.1", "-o", str(path),
                 "--quiet"]) == 0
    suite = CheckSuite()
    suite.load_all_available_checkers()
    dataset = suite.load_dataset(str(path))
    try:
        results, errors = suite.run_all(dataset, ["cf:1.11"], skip_checks=[])["cf:1.11"]
    finally:
        dataset.close()
    assert not errors
    failed = [r.name for r in _flatten(results) if r.weight >= 2 and r.value is not None
              and _passed(r.value) is False]
    assert not failed, failed


def _flatten(results):
    for result in results:
        yield result
        yield from _flatten(result.children)


def _passed(value):
    passed, total = value if isinstance(value, tuple) else (int(value), 1)
    return passed == total


def test_gauge_outside_the_domain_exits_2_with_one_line(capsys):
    assert main(["run", "dam-break", "--set", "gauges=[7.5]", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "outside the domain" in err


@dataclass(frozen=True)
class OpenBump(Bump):
    """The SWASHES bump with this module's characteristic boundaries (discharge inflow,
    depth outflow when subcritical, free outflow when supercritical)."""

    def boundaries(self):
        q, h_out = self.case()
        outflow = (ImposedDepth(depth=h_out, g=self.g) if self.flow == "subcritical"
                   else FreeOutflow())
        return ImposedDischarge(discharge=q, g=self.g), outflow


@pytest.mark.validation
@pytest.mark.parametrize("problem", [Bump, OpenBump])
# the transcritical flows run two grids to their steady state (7-9 s each on the loaded
# machine): slow, CI runs them with -m slow
@pytest.mark.parametrize("flow", ["subcritical",
                                  pytest.param("transcritical", marks=pytest.mark.slow)])
def test_steady_tolerance_stops_the_bump_flows_at_their_bernoulli_solution(problem, flow):
    """SWASHES §3.1.1-3.1.2 (problems/bump.py, its Bernoulli solution): the run stops at
    max|ΔQ|/Δt < 1e-6 long before t_final, with q uniform and h on the Bernoulli branch —
    to 1e-3 m for the subcritical flow; the transcritical one converges at first order at
    the critical crest (its error halves from 200 to 400 cells)."""
    errors = []
    for nx in (200, 400) if flow == "transcritical" else (200,):
        result = clawlike.run(problem(flow=flow), nx=nx, t_final=500.0, frames=2,
                              steady_tolerance=1e-6)
        assert result.summary["steady_reached"] and result.t < 500.0
        exact = result.problem.steady_state(result.grid.centers)
        np.testing.assert_allclose(result.q[1], exact[1], rtol=1e-6)
        errors.append(np.abs(result.q[0] - exact[0]).max())
    if flow == "subcritical":
        assert errors[0] < 1e-3
    else:
        assert errors[0] < 0.01 and 0.4 < errors[1] / errors[0] < 0.6
