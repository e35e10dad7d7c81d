"""The console script's quick exit (``console_main``: ``gc.freeze`` before the interpreter's
shutdown) keeps every output whole: the file written, the summary printed, the exit status."""

from __future__ import annotations

import gc
import json
import subprocess
import sys

import clawlike
from clawlike.cli import console_main


def test_a_run_through_the_console_script_writes_a_whole_file(tmp_path):
    path = tmp_path / "dam.nc"
    done = subprocess.run([sys.executable, "-m", "clawlike.cli", "run", "dam-break", "--nx", "40",
                           "-o", str(path), "--json"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    ds = clawlike.open_run(path)  # closed properly: readable, every frame there
    assert ds.sizes["x"] == 40 and float(ds["time"][-1]) == summary["t_final_s"]
    # the stored final state is the run's, as the same run in this process gives it
    same = clawlike.run("dam-break", nx=40)
    assert (ds["h"].values[-1] == same.q[0]).all() and (ds["hu"].values[-1] == same.q[1]).all()

def test_console_main_returns_mains_status_and_freezes_the_heap(monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["clawlike", "run", "no-such-problem"])
    try:
        assert console_main() == 2  # the usage error's status, as main's
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
    assert "no-such-problem" in capsys.readouterr().err
