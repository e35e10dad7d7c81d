"""`clawlike bench` runs both kernel paths of the same scheme (timings are reported, not tested)."""

from __future__ import annotations

import json

from clawlike.cli import main


def test_bench_reports_both_paths_and_the_error(capsys):
    assert main(["bench", "advection", "--nx", "32,64", "--repeats", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    coarse, fine = report["rows"]
    assert (coarse["nx"], fine["nx"]) == (32, 64)
    assert coarse["steps"] > 0 and fine["numpy_wall_time_s"] > 0
    # the same scheme on a finer grid: the exact-solution error falls (second order, mc)
    assert fine["l1_error"] < coarse["l1_error"] / 2.5
