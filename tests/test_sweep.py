"""``clawlike sweep``: executors agree, failures are recorded, killed sweeps resume.

Members run the sedimenting collapse at dx = 4 mm (~0.1-0.4 s each) so that
the whole file stays within a few tens of seconds.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import netCDF4
import numpy as np
import pytest
import xarray as xr

import clawlike
from clawlike.cli import main
from clawlike.errors import ClawlikeInputError
from clawlike.studies.sweep import equal_members, members_path, parse_vary, run_member, sweep

PROBLEM = "sedimenting-collapse"
COARSE = {"dx": 0.004}


@pytest.fixture(scope="module")
def serial():
    return sweep(PROBLEM, {"a": [3, 5]}, COARSE, workers=1)


def test_members_equal_direct_runs(serial):
    # a member is exactly `clawlike run` with the same values
    direct = clawlike.run(PROBLEM, a=5, **COARSE)
    member = serial.sel(a=5.0)
    for key in ("runout_m", "static_time_s", "front_stop_time_s", "back_height_m", "steps"):
        assert member[key].item() == direct.summary[key], key
    h, b = direct.q[0], direct.aux[0]
    assert np.array_equal(member["surface"].values, h + b)
    assert np.array_equal(member["b"].values, b)
    assert np.array_equal(serial["x"].values, direct.grid.centers)


def test_process_pool_gives_the_same_numbers(serial):
    pooled = sweep(PROBLEM, {"a": "3,5"}, {"dx": "0.004"}, workers=2)
    assert equal_members(serial, pooled)


def test_a_pool_of_many_tasks_gives_every_member_once_and_the_same_numbers():
    # 14 members: the first in this process, the others in tasks of one or more members
    vary = {"h_left": [2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0], "h_right": [0.5, 1.0]}
    values = {"nx": 20, "t_final": 0.2, "max_steps": 100_000}
    serial = sweep("dam-break", vary, values, workers=1)
    pooled = sweep("dam-break", vary, values, workers=2)
    assert equal_members(serial, pooled)
    assert (pooled["error"].values == "").all() and pooled.attrs["members_computed"] == 14


def test_failed_members_are_recorded_and_the_rest_complete():
    ds = sweep(PROBLEM, {"a": [3, -1], "max_steps": [5, 100_000]}, COARSE, workers=2)
    error = ds["error"]
    assert error.sel(a=3.0, max_steps=5).item().startswith("StepLimitError: max_steps=5")
    assert error.sel(a=-1.0, max_steps=100_000).item().startswith("ClawlikeInputError: a must")
    assert error.sel(a=3.0, max_steps=100_000).item() == ""
    assert np.isfinite(ds["runout_m"].sel(a=3.0, max_steps=100_000))
    assert np.isnan(ds["runout_m"].sel(a=-1.0)).all()
    assert np.isnan(ds["surface"].sel(a=-1.0)).all()
    assert ds.attrs["members_failed"] == 3


def test_cf_file_coordinates_units_and_attributes(tmp_path):
    out = tmp_path / "sweep.nc"
    assert (
        main(
            [
                "sweep",
                PROBLEM,
                "--vary",
                "mu=0.3,0.5",
                "--vary",
                "Ls=0.2:0.3:2",
                "--set",
                "dx=0.004",
                "--workers",
                "1",
                "--quiet",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    with open(out, "rb") as fh:
        assert fh.read(4) == b"CDF\x02"  # NETCDF3_64BIT_OFFSET
    ds = xr.open_dataset(out)
    assert ds["runout_m"].dims == ("mu", "Ls")
    assert ds["surface"].dims == ("mu", "Ls", "x")
    assert ds["Ls"].values.tolist() == [0.2, 0.3]
    for name in [*ds.data_vars, "mu", "Ls", "x"]:
        assert ds[name].attrs.get("long_name"), name
        if name != "error":
            assert ds[name].attrs.get("units"), name
    assert ds.attrs["Conventions"] == "CF-1.11"
    assert "--vary mu=0.3,0.5" in ds.attrs["history"]
    assert ds.attrs["fixed_dx"] == 0.004
    assert ds.attrs["param_a"] == 7.0 and "param_mu" not in ds.attrs
    assert not members_path(out).exists()


def test_grid_changing_parameter_pads_profiles(tmp_path):
    ds = sweep(PROBLEM, {"length": [1.0, 2.0]}, {"dx": 0.01}, workers=1)
    assert ds["surface"].shape == (2, 200)
    assert ds["x_member"].attrs["units"] == "m"
    assert np.isnan(ds["surface"].sel(length=1.0).values[100:]).all()
    assert np.isfinite(ds["surface"].sel(length=2.0).values).all()


def _command(out, *extra):
    return [
        sys.executable,
        "-m",
        "clawlike.cli",
        "sweep",
        PROBLEM,
        "--vary",
        "a=3,4,5,7,10,14,20",
        "--set",
        "dx=0.004",
        "--set",
        "kernel=numpy",  # slow members (about 0.2 s each), so the kill lands mid-sweep
        "--workers",
        "1",
        "-o",
        str(out),
        "--quiet",
        "--keep-members",
        *extra,
    ]


def test_killed_sweep_resumes_without_recomputing(tmp_path):
    out = tmp_path / "killed.nc"
    members = members_path(out)
    process = subprocess.Popen(_command(out), stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(list(members.glob("member-*.json"))) < 2:
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    before = {p.name: json.loads(p.read_text()) for p in members.glob("member-*.json")}
    assert 2 <= len(before) < 7 and not out.exists()
    finished = subprocess.run(
        _command(out, "--resume"), capture_output=True, text=True, timeout=120
    )
    assert finished.returncode == 0, finished.stderr
    after = {p.name: json.loads(p.read_text()) for p in members.glob("member-*.json")}
    assert len(after) == 7
    for name, record in before.items():  # same pid and completion stamp: not run again
        assert after[name]["completed_utc"] == record["completed_utc"]
        assert after[name]["pid"] == record["pid"]
    ds = xr.open_dataset(out)
    assert ds.attrs["members_reused"] == len(before)
    assert ds.attrs["members_computed"] == 7 - len(before)
    assert (ds["error"].values == "").all()


def test_resume_refuses_a_different_sweep(tmp_path, capsys):
    out = tmp_path / "s.nc"
    args = ["sweep", PROBLEM, "--set", "dx=0.004", "--workers", "1", "--quiet", "-o", str(out)]
    assert main([*args, "--vary", "a=3", "--keep-members"]) == 0
    assert main([*args, "--vary", "a=3", "--resume"]) == 0  # done: nothing to run
    assert main([*args, "--vary", "a=4", "--resume"]) == 2
    err = capsys.readouterr().err
    assert "holds a different sweep" in err
    assert "(vary a: [3.0] there, [4.0] here)" in err  # what differs
    assert main([*args, "--vary", "a=3", "--set", "Ls=0.1", "--resume"]) == 2
    assert "(fixed Ls: not given there, 0.1 here)" in capsys.readouterr().err


def test_a_quiet_sweep_that_keeps_nothing_says_so(tmp_path, capsys):
    """--quiet without -o, --json or --figure keeps nothing of the results: said on stderr
    (the sweep still runs: its exit status tells whether every member failed)."""
    args = ["sweep", "dam-break", "--vary", "h_left=2,3", "--set", "nx=20", "--set",
            "t_final=0.05", "--workers", "1", "--quiet"]
    assert main(args) == 0
    assert "shown nowhere and kept nowhere" in capsys.readouterr().err
    assert main([*args, "-o", str(tmp_path / "s.nc")]) == 0
    assert "kept nowhere" not in capsys.readouterr().err


def test_a_single_varied_value_is_a_one_member_axis():
    """A number, or a NumPy scalar, given as a varied key's values is one value (as one
    text value is), not a TypeError."""
    values = {"nx": 20, "t_final": 0.05}
    for given in (2.0, np.float64(2.0)):
        ds = sweep("dam-break", {"h_left": given}, values, workers=1)
        assert ds["h_left"].values.tolist() == [2.0]
    both = sweep("dam-break", {"h_left": np.array([2.0, 3.0])}, values, workers=1)
    assert both["h_left"].values.tolist() == [2.0, 3.0]


def test_resume_refuses_members_of_another_numerics_version(tmp_path, capsys):
    out = tmp_path / "s.nc"
    args = ["sweep", "dam-break", "--vary", "h_left=2,3", "--set", "nx=20", "--workers", "1",
            "--quiet", "-o", str(out)]
    assert main([*args, "--keep-members"]) == 0
    config = members_path(out) / "sweep.json"
    stored = json.loads(config.read_text())
    assert stored["numerics"] == clawlike.NUMERICS_VERSION
    out.unlink()  # as if interrupted before the file was assembled
    earlier = {**stored, "numerics": stored["numerics"] - 1}
    unrecorded = {k: v for k, v in stored.items() if k != "numerics"}  # before session 9
    for config_then, said in ((earlier, f"numerics {stored['numerics'] - 1}"),
                              (unrecorded, "no numerics version recorded")):
        config.write_text(json.dumps(config_then))
        assert main([*args, "--resume"]) == 2
        err = capsys.readouterr().err
        assert "same arguments" in err and said in err
        assert f"this is clawlike {clawlike.__version__}, numerics {stored['numerics']}" in err
    # another argument as well: the configuration is different, not only the version
    config.write_text(json.dumps({**earlier, "fields": ["h"]}))
    assert main([*args, "--resume"]) == 2
    assert "different configuration" in capsys.readouterr().err
    config.write_text(json.dumps(stored))
    assert main([*args, "--resume"]) == 0  # the same version resumes
    # a finished file of another version is refused alike
    assert not members_path(out).exists()
    with netCDF4.Dataset(out, "a") as nc:
        nc.sweep_configuration = json.dumps(unrecorded)
    assert main([*args, "--resume"]) == 2
    assert "no numerics version recorded" in capsys.readouterr().err


def test_a_varied_name_that_is_also_a_stored_profile_is_refused_before_any_run(capsys):
    # lake-at-rest has a parameter "surface", the name of a profile a sweep stores by default
    args = ["sweep", "lake-at-rest", "--vary", "surface=1.0,1.2", "--set", "nx=20",
            "--set", "t_final=0.1", "--workers", "1", "--quiet"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "--vary surface" in err and "--fields b" in err
    assert main([*args, "--fields", "b"]) == 0  # the suggested way out works


def _dies_with_h_left_3(problem, values, fields=()):
    """run_member, except that the worker process dies with the member h_left = 3."""
    if values["h_left"] == 3.0:
        os._exit(3)
    return run_member(problem, values, fields)


def test_members_lost_with_their_worker_are_run_again_by_resume(tmp_path, monkeypatch):
    from clawlike.studies.sweep import executors

    out = tmp_path / "s.nc"
    values = {"nx": 20, "t_final": 0.1}
    vary = {"h_left": [2.0, 2.5, 3.0, 3.5, 4.0, 4.5]}
    monkeypatch.setattr(executors, "run_member", _dies_with_h_left_3)
    ds = sweep("dam-break", vary, values, workers=2, output=out)
    errors = [str(e) for e in ds["error"].values]
    assert errors[2].startswith("worker lost:")  # the member whose worker died
    assert members_path(out).is_dir()  # kept: the lost members are to be run again
    monkeypatch.undo()
    again = sweep("dam-break", vary, values, workers=1, output=out, resume=True)
    assert (again["error"].values == "").all()
    assert not members_path(out).exists()
    assert again.attrs["members_computed"] == sum(e.startswith("worker lost:") for e in errors)
    assert equal_members(again, sweep("dam-break", vary, values, workers=1))


def test_an_exception_escaping_a_member_is_that_members_alone():
    from clawlike.studies.sweep.executors import run_chunk

    def job(values):
        if values["k"] == 1:
            raise MemoryError("no room")
        return {"values": values, "error": ""}

    records = run_chunk(job, [{"k": 0}, {"k": 1}, {"k": 2}])
    assert [r["error"] for r in records] == ["", "worker lost: MemoryError: no room", ""]


def test_parse_vary():
    assert parse_vary("a=3,5") == ("a", ["3", "5"])
    assert parse_vary("Ls=0.05:0.4:4") == ("Ls", [0.05, 0.166666666667, 0.283333333333, 0.4])
    assert parse_vary("a=2:9:1") == ("a", [2.0])


@pytest.mark.parametrize(
    ("vary", "message"),
    [
        ("mu2=0.1,0.2", "did you mean 'mu'"),
        ("a", "--vary expects key=v1,v2"),
        ("a=1:2", "a range is start:stop:count"),
        ("a=1:2:x", "integer count"),
        ("a=1:2:0", "count must be at least 1"),
        ("a=", "empty list"),
        ("a=3,,5", "empty value"),
        ("a=3,x", "a must be a number"),
        ("a=3,3", "repeated values"),
    ],
)
def test_bad_vary_is_a_one_line_error(vary, message, capsys):
    assert main(["sweep", PROBLEM, "--vary", vary, "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err


def test_scheduler_without_dask_says_how_to_install(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask", None)
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    assert main(["sweep", PROBLEM, "--vary", "a=3", "--scheduler", "local"]) == 2
    assert 'pip install "clawlike[dask]"' in capsys.readouterr().err
    with pytest.raises(ClawlikeInputError, match="clawlike\\[dask\\]"):
        sweep(PROBLEM, {"a": [3]}, scheduler="tcp://127.0.0.1:1")


# last: dask leaves threads behind, after which process pools spawn instead of fork.
# slow (~25 s: a local cluster starts): run by .ci/run in its own pytest call (-m slow)
@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_numbers(serial):
    pytest.importorskip("dask.distributed")
    distributed = sweep(PROBLEM, {"a": [3, 5]}, COARSE, workers=2, scheduler="local")
    assert equal_members(serial, distributed)


def test_resumed_members_keep_every_bit_of_their_profiles(tmp_path):
    """Member files (profiles as base64 float64, or the lists of earlier versions) are
    read back bit for bit: a sweep assembled from them alone equals the one that ran."""
    out = tmp_path / "kept.nc"
    ran = sweep(PROBLEM, {"a": [3, 5]}, COARSE, workers=1, output=out, keep_members=True)
    directory = members_path(out)
    first = directory / "member-00000.json"
    stored = json.loads(first.read_text())
    assert set(stored["profiles"]) == {"surface", "b"}
    assert all(set(p) == {"float64_le_base64"} for p in stored["profiles"].values())
    surface = ran["surface"].sel(a=3.0).values
    stored["profiles"] = {"surface": surface.tolist(), "b": ran["b"].sel(a=3.0).values.tolist()}
    first.write_text(json.dumps(stored))  # the form earlier versions wrote
    out.unlink()
    resumed = sweep(PROBLEM, {"a": [3, 5]}, COARSE, workers=1, output=out, resume=True)
    assert resumed.attrs["members_computed"] == 0 and resumed.attrs["members_reused"] == 2
    assert equal_members(ran, resumed, ignore=())
    with xr.open_dataset(out) as reread:
        assert equal_members(ran, reread, ignore=())


def test_a_two_parameter_map_of_a_problem_without_a_run_out(tmp_path):
    # dam-break reports no runout_m: the map shows its first float summary value that varies
    from clawlike.studies.sweep.plots import map_variable

    figure = tmp_path / "map.png"
    assert main(["sweep", "dam-break", "--vary", "h_left=2,3", "--vary", "h_right=0.5,1",
                 "--set", "nx=20", "--workers", "1", "--quiet", "--figure", str(figure)]) == 0
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ds = sweep("dam-break", {"h_left": [2.0, 3.0], "h_right": [0.5, 1.0]}, {"nx": 20},
               workers=1)
    chosen = map_variable(ds)
    assert chosen not in ("t_final_s", "wall_time_s", "compile_time_s", "ns_per_cell_step")
    assert float(ds[chosen].min()) < float(ds[chosen].max())


def test_a_first_member_that_raises_any_error_is_recorded_and_the_others_run(monkeypatch):
    # the check of the stored fields builds member 0 before the sweep: whatever it raises
    # is that member's to report, as a run's error (not the sweep's)
    from clawlike.registry import problems as registry

    cls = registry.get("dam-break")
    original = cls.initial_state

    def initial_state(self, grid):
        if self.h_left == 2.0:
            raise ValueError("a problem's own bug")
        return original(self, grid)

    monkeypatch.setattr(cls, "initial_state", initial_state)
    ds = sweep("dam-break", {"h_left": [2.0, 3.0]}, {"nx": 20, "t_final": 0.1}, workers=1)
    errors = list(ds["error"].values)
    assert errors[0].startswith("ValueError: a problem's own bug") and errors[1] == ""


def test_a_failed_members_counts_are_nan_as_in_the_file(tmp_path):
    # a failed member has no step count: the returned dataset gives what xarray decodes
    # from the file (floats, NaN there), so that a mean over the members is not skewed by -1
    out = tmp_path / "sweep.nc"
    ds = sweep("dam-break", {"h_left": [-1.0, 3.0]}, {"nx": 20, "t_final": 0.1}, workers=1,
               output=out)
    assert np.isnan(ds["steps"].values[0]) and ds["steps"].values[1] > 0
    assert float(ds["steps"].mean()) == ds["steps"].values[1]
    names = [n for n in ds.data_vars
             if n not in ("wall_time_s", "compile_time_s", "ns_per_cell_step")]
    with xr.open_dataset(out) as stored:
        xr.testing.assert_identical(ds[names], stored[names].load())
    whole = sweep("dam-break", {"h_left": [2.0, 3.0]}, {"nx": 20, "t_final": 0.1}, workers=1)
    assert whole["steps"].dtype.kind == "i"


@pytest.mark.parametrize("fixed, status, first", [
    (["--set", "solver=roee"], 2, "ClawlikeInputError: unknown Riemann solver 'roee'"),
    (["--set", "max_steps=1"], 3, "StepLimitError: max_steps=1"),
])
def test_a_sweep_whose_every_member_failed_writes_nothing_and_fails(tmp_path, capsys, fixed,
                                                                     status, first):
    """Every member failed: no file, and the status of a mistake in the command (2) when
    every error is one, else of a failed run (3); some members failing is a result (0)."""
    out = tmp_path / "sweep.nc"
    argv = ["sweep", "dam-break", "--vary", "h_left=2,3", "--set", "nx=20", "--workers", "1",
            "-o", str(out), *fixed]
    assert main(argv) == status
    err = capsys.readouterr().err
    assert f"(first: {first}" in err and f"every member failed; nothing is written to {out}" in err
    assert not out.exists() and not members_path(out).exists()
    assert main(["sweep", "dam-break", "--vary", "h_left=1,3", "--set", "nx=20",
                 "--workers", "1", "-o", str(out), "--quiet"]) == 0
    assert out.exists()


def test_a_figure_the_sweep_cannot_have_is_refused_before_any_run(tmp_path, capsys):
    out, figure = tmp_path / "sweep.nc", tmp_path / "sweep.png"
    for vary in (["--vary", "solver=roe,hlle"],
                 ["--vary", "h_left=2,3", "--vary", "h_right=0.5,1", "--vary", "nx=20,30"]):
        assert main(["sweep", "dam-break", *vary, "--set", "t_final=0.1", "--workers", "1",
                     "-o", str(out), "--figure", str(figure)]) == 2
        assert "one or two numeric parameters" in capsys.readouterr().err
        assert not out.exists() and not members_path(out).exists()


def test_the_table_shows_the_results_that_vary_fresh_and_resumed(tmp_path, capsys):
    # dam-break reports no headline value: the table shows its summary values that vary over
    # the members (steps among them), not the machine's timings, and the same when resumed
    out = tmp_path / "sweep.nc"
    argv = ["sweep", "dam-break", "--vary", "h_left=1.5,3", "--set", "nx=40", "--workers", "1",
            "-o", str(out)]
    assert main(argv) == 0
    fresh = capsys.readouterr().out.splitlines()
    assert main([*argv, "--resume"]) == 0
    resumed = capsys.readouterr().out.splitlines()
    head = fresh[1].split()
    assert "steps" in head and "wall_time_s" not in head and "compile_time_s" not in head
    assert resumed[1:] == fresh[1:]


def test_open_run_of_a_sweep_file_names_the_function_that_opens_it(tmp_path):
    out = tmp_path / "sweep.nc"
    sweep("dam-break", {"h_left": [2.0, 3.0]}, {"nx": 20, "t_final": 0.1}, workers=1,
          output=out)
    with pytest.raises(ClawlikeInputError, match=r"open it with clawlike\.open_sweep"):
        clawlike.open_run(out)
    with clawlike.open_sweep(out) as ds:
        assert ds.sizes["h_left"] == 2 and list(ds["error"].values) == ["", ""]


def _fails_with_h_left_3(problem, values, fields=()):
    """run_member, except that the member h_left = 3 is given a dam lower than its tail."""
    changed = {**values, "h_right": 5.0} if values["h_left"] == 3.0 else values
    return run_member(problem, changed, fields)


def test_the_member_run_before_the_fork_is_the_cheapest_one_that_builds(monkeypatch):
    """The parent runs one member before it forks the workers, to load the kernels they
    inherit: the cheapest member that can be built, not one that fails at once (which
    loads nothing); the members that cannot be built go first, and report early."""
    from clawlike.studies.sweep import executors
    from clawlike.studies.sweep.plan import make_plan

    plan = make_plan("dam-break", {"nx": [-1, 80, 20, 40]}, {"t_final": 0.05}, ())
    tasks = [(flat, plan.member_values(flat)) for flat in range(plan.size)]
    ordered = executors._cost_order(plan, tasks)
    assert [flat for flat, _ in ordered] == [0, 1, 3, 2]  # nx = -1 first, then 80, 40, 20
    ran_here = []
    real = executors._process_pool

    def pool(workers, warm_up):
        ran_here.append(list(seen))  # what this process ran before the pool
        return real(workers, warm_up)

    seen = []
    monkeypatch.setattr(executors, "_process_pool", pool)
    for flat, record in executors.executor(plan, tasks, 2, None):
        seen.append((flat, record["error"]))
    assert ran_here == [[(2, "")]]  # nx = 20, built and run here
    assert dict(seen)[0].startswith("ClawlikeInputError")


def test_a_resume_whose_every_member_failed_leaves_no_earlier_file(tmp_path, monkeypatch):
    # members lost with a worker keep the file and its member directory; when --resume then
    # runs them and they fail too, every member failed: the earlier file (whose lost members
    # were placeholders) is removed, not left to pass for a finished sweep
    from clawlike.studies.sweep import executors

    out = tmp_path / "s.nc"
    # h_left = 4 runs in this process (the last of the cost order: equal cells, so the
    # first member) and stops at its step limit; 3 dies in a worker
    values, vary = {"nx": 20, "t_final": 0.1, "max_steps": 1}, {"h_left": [4.0, 3.0]}
    monkeypatch.setattr(executors, "run_member", _dies_with_h_left_3)
    first = sweep("dam-break", vary, values, workers=2, output=out)
    errors = [str(e) for e in first["error"].values]
    assert errors[1].startswith("worker lost:") and errors[0].startswith("StepLimitError:")
    assert out.exists() and members_path(out).is_dir()
    monkeypatch.setattr(executors, "run_member", _fails_with_h_left_3)
    again = sweep("dam-break", vary, values, workers=1, output=out, resume=True)
    assert str(again["error"].values[1]).startswith("ClawlikeInputError:")
    assert not out.exists() and not members_path(out).exists()


def test_json_of_a_failed_member_is_the_same_fresh_and_resumed(tmp_path, capsys):
    out = tmp_path / "s.nc"
    argv = ["sweep", "dam-break", "--vary", "h_left=1,3", "--set", "nx=20", "--set",
            "t_final=0.1", "--workers", "1", "-o", str(out), "--json"]
    assert main(argv) == 0
    fresh = json.loads(capsys.readouterr().out)
    assert main([*argv, "--resume"]) == 0
    resumed = json.loads(capsys.readouterr().out)
    assert fresh[0]["steps"] is None and isinstance(fresh[1]["steps"], int)
    timings = ("wall_time_s", "compile_time_s", "ns_per_cell_step")
    assert [{k: v for k, v in row.items() if k not in timings} for row in resumed] == \
        [{k: v for k, v in row.items() if k not in timings} for row in fresh]


def test_a_map_leaves_a_failed_members_count_blank(tmp_path):
    # an integer count holds -1 (its _FillValue) for a failed member: the map draws no value
    # there, in the dataset the command hands it and in the file read back alike
    from clawlike.studies.sweep.driver import run_sweep
    from clawlike.studies.sweep.plots import map_figure, member_values

    raw = run_sweep("dam-break", {"h_left": [1.0, 2.0, 3.0], "h_right": [0.5, 1.0]},
                    {"nx": 20, "t_final": 0.1}, workers=1).to_xarray()
    assert int(raw["steps"].values[0, 1]) == -1  # h_left = h_right = 1: refused
    values = member_values(raw, "steps", order=("h_right", "h_left"))
    assert np.isnan(values[1, 0]) and np.isfinite(values).sum() == 5
    fig = map_figure(raw, "h_left", "h_right", variable="steps")
    filled = next(c for c in fig.axes[0].collections if hasattr(c, "levels"))
    assert filled.levels.min() >= float(np.nanmin(values)) - 1.0 > -1.0
