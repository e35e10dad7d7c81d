"""Crash safety: kills at random moments, clean SIGINT/SIGTERM ends, exact resumes.

The reference for every comparison is an uninterrupted run of the same
configuration: a resumed run must end with the bitwise same frames.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import clawlike
from clawlike.cli import main
from clawlike.io import RunInterrupted, open_run, partial_path, run_to_file, runfile, writer

#: ~1.5 s of start-up (imports) and a few seconds of run, so that kills land before,
#: during and after the run. The plain-NumPy kernels keep the run long enough however
#: fast the compiled path becomes.
SLOW_RUN = ["run", "dam-break", "--nx", "5000", "--set", "frames=40", "--set", "kernel=numpy",
            "--quiet"]
#: The runs held at a chosen frame need no time to land in: a tenth of the cells, so that
#: their resumed rest takes a fraction of a second (the same NumPy kernels, no compile).
HELD_RUN = ["run", "dam-break", "--nx", "500", "--set", "frames=40", "--set", "kernel=numpy",
            "--quiet"]
#: Every stored field of the dam break.
FIELDS = ("time", "h", "hu", "b", "u", "surface", "mass")


def _command(target, *extra, run=SLOW_RUN):
    return [sys.executable, "-m", "clawlike.cli", *run, "-o", str(target), *extra]


#: The CLI with a writer that reports every completed frame on stdout (after both of its
#: syncs). With ``--hold-after K --hold-in step`` the first step after frame K waits on
#: stdin (a signal then lands mid-run, between steps); with ``--hold-in write`` the writer
#: waits inside frame K's write (a signal then lands while a frame is written). The tests
#: poll these reports for a state instead of sleeping and hoping a frame was written.
REPORTING_CLI = """
import sys
from clawlike.io import writer
from clawlike.cli import main
from clawlike.timeloop.simulation import Simulation

argv = sys.argv[1:]
hold_after, hold_in = int(argv[-2]), argv[-1]
del argv[-2:]
state = {"due": False}
original_write, original_step = writer.FrameFile.write, Simulation.step

def hold():
    print("holding", flush=True)
    sys.stdin.readline()

def write(self, index, *args, **kwargs):
    original_write(self, index, *args, **kwargs)
    print("frame", index, flush=True)
    if index == hold_after:
        if hold_in == "write":
            hold()
        state["due"] = hold_in == "step"

def step(self, dt):
    if state["due"]:
        state["due"] = False
        hold()
    return original_step(self, dt)

writer.FrameFile.write, Simulation.step = write, step
sys.exit(main(argv))
"""


def _start_held(target, *extra, hold_after=1, hold_in="step"):
    """Start the run in a child that reports its frames and stops at the named point."""
    argv = [sys.executable, "-c", REPORTING_CLI, *HELD_RUN, "-o", str(target), *extra,
            str(hold_after), hold_in]
    return subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_until_held(process):
    """Read the child's reports until it holds (polls a state, no clock involved)."""
    for line in process.stdout:
        if line.strip() == "holding":
            return
    raise AssertionError(f"the run ended without holding: {process.stderr.read()}")


# The references are written in this process by the same CLI entry point (main) that the
# children run: the frames are the same, without the start-up of another interpreter.
@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("reference") / "reference.nc"
    assert main([*SLOW_RUN, "-o", str(path)]) == 0
    return open_run(path)


@pytest.fixture(scope="module")
def held_reference(tmp_path_factory):
    path = tmp_path_factory.mktemp("held-reference") / "reference.nc"
    assert main([*HELD_RUN, "-o", str(path)]) == 0
    return open_run(path)


def _assert_same_frames(ds, reference):
    assert ds.sizes["time"] == reference.sizes["time"]
    for name in FIELDS:
        assert np.array_equal(ds[name].values, reference[name].values), name


def _assert_openable_or_absent(path):
    if path.exists():
        open_run(path)  # raises if the file under the target's name were damaged


# seeds 2 and 3 are slow (CI runs them with -m slow): ~15 s each on the loaded machine
@pytest.mark.parametrize("seed", [1, pytest.param(2, marks=pytest.mark.slow),
                                  pytest.param(3, marks=pytest.mark.slow)])
def test_sigkill_at_random_moments_then_resume(tmp_path, reference, seed):
    """Kills at seeded random moments (before, during or after the run, wherever they land):
    what is asserted holds for every moment, the file under the target's name is absent or
    readable and the resumed run ends with the reference's frames bit for bit."""
    rng = random.Random(seed)
    target = tmp_path / "run.nc"
    for _ in range(rng.randint(1, 3)):
        process = subprocess.Popen(_command(target, "--resume"), stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.3, 3.0))
        process.send_signal(signal.SIGKILL)
        process.wait(timeout=30)
        _assert_openable_or_absent(target)
    finished = subprocess.run(
        _command(target, "--resume"), capture_output=True, text=True, timeout=120
    )
    assert finished.returncode == 0, finished.stderr
    _assert_same_frames(open_run(target), reference)
    assert not partial_path(target).exists()


def test_sigkill_never_destroys_an_existing_target(tmp_path):
    """Killed mid-run (two of 41 frames written, the child held there): the old file under
    the target's name is untouched, byte for byte, and the frames so far are in the partial."""
    target = tmp_path / "old.nc"
    target.write_bytes(b"an older result")
    process = _start_held(target, "--overwrite")
    _wait_until_held(process)
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=30)
    assert target.read_bytes() == b"an older result"
    assert open_run(partial_path(target)).sizes["time"] == 2


@pytest.mark.parametrize(("signum", "hold_in"), [(signal.SIGTERM, "step"),
                                                  (signal.SIGINT, "step"),
                                                  (signal.SIGTERM, "write")])
def test_sigterm_and_sigint_end_cleanly(tmp_path, capsys, held_reference, signum, hold_in):
    """The signal lands with frames 0 and 1 on disk: between two steps, or while frame 1 is
    written (then it waits for the frame to be complete). Exactly those two frames are kept."""
    target = tmp_path / "run.nc"
    partial = partial_path(target)
    process = _start_held(target, hold_in=hold_in)
    _wait_until_held(process)
    process.send_signal(signum)
    err = process.communicate(timeout=60)[1]  # closes stdin: a deferred signal is raised
    assert process.returncode == 128 + signum
    assert "--resume" in err and err.count("\n") == 1, err
    assert not target.exists() and partial.exists()
    ds = open_run(partial)  # the frames so far, readable
    assert ds.sizes["time"] == 2
    # never silently restarted (the CLI's main in this process: the same refusal)
    assert main([*HELD_RUN, "-o", str(target)]) == 2
    assert "--resume" in capsys.readouterr().err
    finished = subprocess.run(
        _command(target, "--resume", run=HELD_RUN), capture_output=True, text=True,
        timeout=120)
    assert finished.returncode == 0, finished.stderr
    _assert_same_frames(open_run(target), held_reference)


# -- in-process interruptions at chosen frames (fast; the granular monitor can stop a run) ----
#: The run stops by itself (all static) at t ≈ 0.72 s, between the last two output times.
GRANULAR = {"dx": 0.01, "output_times": "0.1,0.2,0.3,0.4,0.5,0.6,0.8"}


def _interrupt_after(monkeypatch, frames: int):
    """Make the writer raise as SIGTERM would, after ``frames`` frames."""
    original = writer.FrameFile.write
    count = {"n": 0}

    def write(self, *args, **kwargs):
        original(self, *args, **kwargs)
        count["n"] += 1
        if count["n"] == frames and self.path.name.endswith(runfile.PARTIAL_SUFFIX):
            raise RunInterrupted(signal.SIGTERM)

    monkeypatch.setattr(writer.FrameFile, "write", write)


@pytest.mark.parametrize("frames", [1, 4, 7, 8])
def test_resume_granular_after_any_frame(tmp_path, monkeypatch, frames):
    reference = clawlike.run("sedimenting-collapse", **GRANULAR)
    # a property of the case, not a tolerance: the run ends before its last output time
    # 0.8 s (the collapse comes to rest), so the resumed run must reproduce that stop too
    assert reference.times.size == 8 and reference.t < 0.8
    target = tmp_path / "g.nc"
    with monkeypatch.context() as patch:
        _interrupt_after(patch, frames)
        with pytest.raises(RunInterrupted, match="resume"):
            run_to_file(clawlike.simulation("sedimenting-collapse", **GRANULAR), target)
    assert not target.exists()
    result = run_to_file(
        clawlike.simulation("sedimenting-collapse", **GRANULAR), target, resume=True
    )
    ds = open_run(target)
    assert np.array_equal(ds["time"].values, reference.times)
    assert np.array_equal(ds["h"].values, reference.frames_q[:, 0])
    assert np.array_equal(ds["b"].values, reference.frames_aux[:, 0])
    assert result.summary["runout_m"] == reference.summary["runout_m"]
    assert result.summary["steps"] == reference.summary["steps"]


def test_kill_before_the_rename_resumes(tmp_path, monkeypatch):
    """Every frame written, killed while publishing: the resume still ends identically."""
    values = {"nx": 50, "frames": 3}
    reference = clawlike.run("dam-break", **values)
    target = tmp_path / "d.nc"

    def killed(*args):
        raise RunInterrupted(signal.SIGTERM)

    with monkeypatch.context() as patch:
        patch.setattr(runfile, "_publish", killed)
        with pytest.raises(RunInterrupted):
            run_to_file(clawlike.simulation("dam-break", **values), target)
    assert partial_path(target).exists() and not target.exists()
    run_to_file(clawlike.simulation("dam-break", **values), target, resume=True)
    assert np.array_equal(open_run(target)["h"].values, reference.frames_q[:, 0])
    # resuming a finished run just reports it
    again = run_to_file(clawlike.simulation("dam-break", **values), target, resume=True)
    assert np.array_equal(again.q, reference.q)


def test_resume_with_another_configuration_is_refused(tmp_path, monkeypatch, capsys):
    target = tmp_path / "a.nc"
    with monkeypatch.context() as patch:
        _interrupt_after(patch, 2)
        assert main(["run", "advection", "--nx", "20", "-o", str(target), "--quiet"]) == 143
    capsys.readouterr()
    assert main(["run", "advection", "--nx", "30", "-o", str(target), "--resume"]) == 2
    err = capsys.readouterr().err
    assert "different configuration" in err and err.count("\n") == 1
    assert main(["run", "advection", "--nx", "20", "-o", str(target), "--resume", "--quiet"]) == 0


def test_unreadable_partial_starts_afresh(tmp_path):
    target = tmp_path / "u.nc"
    partial_path(target).write_bytes(b"CDF\x02 cut short by a kill")
    values = {"nx": 30, "frames": 2}
    run_to_file(clawlike.simulation("dam-break", **values), target, resume=True)
    assert np.array_equal(
        open_run(target)["h"].values[-1], clawlike.run("dam-break", **values).q[0]
    )
    assert os.path.exists(target) and not partial_path(target).exists()
