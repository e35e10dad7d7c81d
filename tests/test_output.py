"""The CF-netCDF writer and reader: compliance, round trip, re-runs, bad files."""

from __future__ import annotations

import json
import math

import netCDF4
import numpy as np
import pytest
import xarray as xr

import clawlike
from clawlike.api import configure
from clawlike.cli import main
from clawlike.errors import ClawlikeInputError
from clawlike.io import configuration_from_file, describe_file, open_run

#: Small runs of different problems: name -> command-line arguments after the problem.
RUNS = {
    "dam-break": ["--nx", "100", "--set", "frames=4", "--set", "t_final=1.0"],
    "advection": ["--nx", "40", "--set", "output_times=0.1,0.25,0.5"],
    "sedimenting-collapse": ["--dx", "0.01", "--set", "frames=4"],
}


def _values(args: list[str]) -> dict[str, str]:
    """The namespace of values the command-line arguments of RUNS give."""
    values, it = {}, iter(args)
    for flag in it:
        value = next(it)
        if flag == "--set":
            key, _, value = value.partition("=")
            values[key] = value
        else:
            values[flag.lstrip("-")] = value
    return values


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """Each problem of RUNS written by `clawlike run ... -o`."""
    folder = tmp_path_factory.mktemp("outputs")
    paths = {}
    for problem, args in RUNS.items():
        path = folder / f"{problem}.nc"
        assert main(["run", problem, *args, "-o", str(path), "--quiet"]) == 0
        paths[problem] = path
    return paths


def _failures(results, limit):
    """Messages of the failed checks of priority >= limit (3 high, 2 medium)."""
    out = []
    for result in results:
        out += _failures(result.children, limit)
        if result.weight >= limit and result.value is not None:
            passed, total = (
                result.value if isinstance(result.value, tuple) else (int(result.value), 1)
            )
            if passed != total:
                out.append(f"[{result.weight}] {result.name}: {result.msgs}")
    return out


@pytest.mark.parametrize("problem", RUNS)
def test_cf_compliance(outputs, problem):
    from compliance_checker.runner import CheckSuite

    suite = CheckSuite()
    suite.load_all_available_checkers()
    dataset = suite.load_dataset(str(outputs[problem]))
    try:
        groups = suite.run_all(dataset, ["cf:1.11"], skip_checks=[])
    finally:
        dataset.close()
    results, errors = groups["cf:1.11"]
    assert not errors, errors
    failures = _failures(results, limit=2)
    print("\n".join(failures))
    assert not failures


@pytest.mark.parametrize("problem", RUNS)
def test_round_trip_is_bitwise(outputs, problem):
    ds = open_run(outputs[problem])
    result = clawlike.run(problem, **_values(RUNS[problem]))
    assert np.array_equal(ds["time"].values, result.times)
    for k, name in enumerate(result.components):
        assert np.array_equal(ds[name].values, result.frames_q[:, k]), name
    memory = result.to_dataset()
    for attrs in (ds.attrs, memory.attrs):  # differ by the command and the wall time
        for key in ("history", "summary", "summary_wall_time_s", "summary_ns_per_cell_step",
                    "summary_compile_time_s", "summary_output_time_s"):
            attrs.pop(key)
    xr.testing.assert_identical(ds, memory)


def test_shallow_water_variables(outputs):
    ds = open_run(outputs["dam-break"])
    for name in ("h", "hu", "u", "b", "surface", "mass"):
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    h, hu = ds["h"].values, ds["hu"].values
    assert np.array_equal(ds["surface"].values, h + ds["b"].values)
    assert np.allclose(ds["u"].values * h, hu, rtol=1e-14, atol=0)  # u = hu/h: one rounding
    assert ds["time"].attrs["units"].startswith("seconds since")
    assert ds["time"].dtype == np.float64 and ds["time"].values[-1] == 1.0


def test_xarray_alone_reads_units_and_coordinates(outputs):
    with xr.open_dataset(outputs["dam-break"]) as ds:
        assert set(ds.coords) >= {"time", "x"}
        assert ds["h"].dims == ("time", "x")
        assert ds["h"].attrs["units"] == "m" and ds["x"].attrs["units"] == "m"
        assert ds["time"].encoding["units"].startswith("seconds since 1970-01-01")
        assert ds["x"].attrs["bounds"] == "x_bnds"


def test_coordinates_have_no_fill_value(outputs):
    with netCDF4.Dataset(outputs["advection"]) as nc:
        for name in ("time", "x", "x_bnds"):
            assert "_FillValue" not in nc[name].ncattrs(), name
        assert nc.Conventions == "CF-1.11"
        assert nc.source == f"clawlike {clawlike.__version__}"
        assert nc.history[:4].isdigit() and "clawlike" in nc.history  # "<UTC time>: <command>"
        assert nc.param_u == 1.0 and nc.setting_cfl == 0.9


@pytest.mark.parametrize("problem", RUNS)
def test_configuration_reproduces_the_run_settings(outputs, problem):
    name, values = configuration_from_file(outputs[problem])
    stored_problem, stored_settings = configure(name, values)
    direct_problem, direct_settings = configure(problem, _values(RUNS[problem]))
    assert stored_problem == direct_problem
    assert stored_settings == direct_settings
    assert math.isinf(stored_settings.dt_max) or problem == "sedimenting-collapse"


def test_run_from_reproduces_the_final_frame(outputs, tmp_path):
    again = tmp_path / "again.nc"
    assert (
        main(["run", "--from", str(outputs["sedimenting-collapse"]), "-o", str(again), "--quiet"])
        == 0
    )
    first, second = open_run(outputs["sedimenting-collapse"]), open_run(again)
    for name in ("h", "hu", "b"):
        assert np.array_equal(first[name].values[-1], second[name].values[-1])
    assert first["time"].size == second["time"].size


def test_existing_target_is_kept_without_overwrite(outputs, tmp_path, capsys):
    target = tmp_path / "keep.nc"
    target.write_bytes(b"precious")
    args = ["run", "advection", "--nx", "10", "--set", "frames=1", "-o", str(target), "--quiet"]
    assert main(args) == 2
    assert "exists" in capsys.readouterr().err
    assert target.read_bytes() == b"precious"
    assert main([*args, "--overwrite"]) == 0
    assert open_run(target)["q"].shape == (2, 10)


def test_summary_is_stored(outputs):
    ds = open_run(outputs["sedimenting-collapse"])
    summary = ds.claw.summary
    # an exact property, no tolerance: the material spreads beyond the column's edge
    # x0 = 0.09 m (MODEL.md §5)
    assert summary["cells"] == ds.sizes["x"] and summary["runout_m"] > 0.09
    assert ds.attrs["summary_runout_m"] == summary["runout_m"]
    info = json.loads(describe_file(outputs["sedimenting-collapse"], as_json=True))
    assert info["problem"] == "sedimenting-collapse" and info["complete"]
    assert info["frames"] == ds.sizes["time"] and "front_position" in info["variables"]


def test_info_command(outputs, capsys):
    assert main(["info", str(outputs["dam-break"])]) == 0
    text = capsys.readouterr().out
    assert "dam-break" in text and "h_left=3" in text and "frames     5" in text
    assert main(["info", str(outputs["dam-break"]), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["time_range_s"] == [0.0, 1.0]


@pytest.mark.validation
def test_accessor(outputs):
    ds = open_run(outputs["sedimenting-collapse"])
    stored = ds.claw.front_position()
    computed = ds.drop_vars("front_position").claw.front_position()
    assert np.array_equal(stored.values, computed.values)  # same rule: h + b > 1e-4 m
    frame = ds.claw.profile(1e9)
    assert frame["time"] == ds["time"][-1]
    dam = open_run(outputs["dam-break"])
    # waves stay inside the channel up to t = 1 s: mass is conserved to round-off
    assert np.abs(dam.claw.mass_budget()["relative_change"].values).max() < 1e-13


def _bad_files(tmp_path):
    text = tmp_path / "text.nc"
    text.write_text("not netCDF\n")
    foreign = tmp_path / "foreign.nc"
    with netCDF4.Dataset(foreign, "w") as nc:
        nc.createDimension("x", 2)
        nc.createVariable("x", "f8", ("x",))[:] = [0.0, 1.0]
    truncated = tmp_path / "truncated.nc"
    return {
        "missing": tmp_path / "missing.nc",
        "text": text,
        "foreign": foreign,
        "truncated": truncated,
    }


@pytest.mark.parametrize("kind", ["missing", "text", "foreign", "truncated"])
def test_bad_files_are_input_errors(outputs, tmp_path, capsys, kind):
    path = _bad_files(tmp_path)[kind]
    if kind == "truncated":
        path.write_bytes(outputs["dam-break"].read_bytes()[:300])
    with pytest.raises(ClawlikeInputError):
        open_run(path)
    for command in (["info", str(path)], ["plot", str(path)], ["run", "--from", str(path)]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert err.startswith("clawlike: error:") and err.count("\n") == 1
