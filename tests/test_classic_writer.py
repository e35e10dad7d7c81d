"""``clawlike.io.classic.write_classic`` against xarray's own classic-format writer.

The reference is ``Dataset.to_netcdf(format="NETCDF3_64BIT")``, the writer the
sweep used before: a file from either, opened with xarray, must give identical
datasets (values, dtypes, attributes, encodings that decode the same), and the
two files must hold the same dimensions, variables and attributes.
"""

from __future__ import annotations

import subprocess
import sys

import netCDF4
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from clawlike.io import classic
from clawlike.io.classic import write_classic
from clawlike.studies.sweep.dataset import write_dataset
from clawlike.studies.sweep.driver import run_sweep


def reference_write(ds: xr.Dataset, path, no_fill=()) -> None:
    encoding = {name: {"_FillValue": None} for name in no_fill}
    ds.to_netcdf(path, format="NETCDF3_64BIT", engine="netcdf4", encoding=encoding)


def file_structure(path) -> dict:
    """Dimensions, variables (dtype, dims, attributes) and global attributes, as text."""
    with netCDF4.Dataset(path) as nc:
        def attrs(obj):
            return {k: repr(obj.getncattr(k)) for k in obj.ncattrs()}

        return {
            "format": nc.data_model,
            "dims": {name: len(dim) for name, dim in nc.dimensions.items()},
            "vars": {name: (str(v.dtype), v.dimensions, attrs(v))
                     for name, v in nc.variables.items()},
            "attrs": attrs(nc),
        }


def assert_same_as_xarray(ds: xr.Dataset, tmp_path, no_fill=()) -> None:
    ours, theirs = tmp_path / "ours.nc", tmp_path / "theirs.nc"
    write_classic(ds, ours, no_fill=no_fill)
    reference_write(ds, theirs, no_fill=no_fill)
    assert file_structure(ours) == file_structure(theirs)
    with xr.open_dataset(ours) as a, xr.open_dataset(theirs) as b:
        xr.testing.assert_identical(a.load(), b.load())
        for name in a.variables:
            assert a[name].dtype == b[name].dtype, name


def mixed_dataset() -> xr.Dataset:
    """Every kind of variable the project's datasets hold, with awkward values."""
    counts = np.array([[3, -1], [7, 12]], dtype=np.int32)
    return xr.Dataset(
        {
            "runout_m": (("mu", "name"), [[0.5, np.nan], [np.inf, -0.0]], {"units": "m"}),
            "steps": (("mu", "name"), counts,
                      {"units": "1", "_FillValue": np.int32(-1)}),
            "big_count": (("mu",), np.array([1, 2**31 - 1], dtype=np.int64)),
            "error": (("mu", "name"), np.array([["", "ValueError: é → ∞"], ["", ""]],
                                               dtype=object), {"long_name": "error"}),
            "label": (("name",), np.array(["short", "a longer label"], dtype="U")),
            "surface": (("mu", "name", "x"), np.arange(12.0).reshape(2, 2, 3)),
            "x_bnds": (("x", "nv"), np.arange(6.0).reshape(3, 2), {"units": "m"}),
            "scalar": ((), 2.5, {"units": "s"}),
        },
        coords={
            "mu": ("mu", [0.3, 0.4], {"units": "1"}),
            "name": ("name", np.array(["coulomb", "pouliquen"], dtype=object)),
            "x": ("x", [0.1, 0.2, 0.3], {"units": "m", "bounds": "x_bnds"}),
            "x_member": (("mu", "x"), np.arange(6.0).reshape(2, 3)),
        },
        attrs={"title": "a test", "members": np.int32(4), "dx": 0.002, "note": "ünïcode"},
    ).set_coords("x_bnds")


def test_mixed_dataset_reads_back_as_xarrays_own_file(tmp_path):
    assert_same_as_xarray(mixed_dataset(), tmp_path, no_fill=("mu", "x", "x_bnds", "x_member"))


def test_one_define_phase_gives_the_bytes_of_netcdf4s_own_define_calls(tmp_path, monkeypatch):
    """Large profiles defined before other variables (the layout whose moves the single
    define phase spares): the file is byte for byte the one written through netCDF4's
    own ``Dataset``, which leaves and re-enters define mode at every definition; that
    file also passes xarray's structure check."""
    ds = mixed_dataset()
    ds["surface"] = (("mu", "name", "x", "y"), np.linspace(0.0, 1.0, 2 * 2 * 3 * 5000)
                     .reshape(2, 2, 3, 5000))
    ds["later"] = (("mu",), [1.0, 2.0], {"units": "m", "long_name": "defined after"})
    no_fill = ("mu", "x", "x_bnds", "x_member")
    write_classic(ds, tmp_path / "one_phase.nc", no_fill=no_fill)
    assert classic._one_define_phase(netCDF4.Dataset) is not netCDF4.Dataset
    monkeypatch.setattr(classic, "_one_define_phase", lambda dataset: dataset)
    assert_same_as_xarray(ds, tmp_path, no_fill=no_fill)  # writes ours.nc the plain way
    assert (tmp_path / "one_phase.nc").read_bytes() == (tmp_path / "ours.nc").read_bytes()


def written_in_a_fresh_interpreter(tmp_path, failing: bool) -> subprocess.CompletedProcess:
    """``write_classic`` of a small dataset as a script's last act, the garbage collector
    off (no collection comes before the interpreter shuts down); ``failing``: the first
    definition raises, uncaught."""
    script = (
        "import gc\n"
        "import numpy as np\n"
        "from clawlike.io import classic\n"
        "from clawlike.io.plain import PlainDataset\n"
        "gc.disable()\n"
        "def fail(*args):\n"
        "    raise OSError('disk full (simulated)')\n"
        f"if {failing}:\n"
        "    classic._define = fail\n"
        "classic.write_classic(PlainDataset({'v': (('n',), np.arange(3.0))}), "
        f"{str(tmp_path / 'a.nc')!r})\n"
    )
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)


def test_the_dataset_is_released_when_write_classic_returns(tmp_path):
    """The Dataset subclass is freed before write_classic returns: one left to the
    interpreter's shutdown prints "Exception ignored in ... __dealloc__" there."""
    done = written_in_a_fresh_interpreter(tmp_path, failing=False)
    assert done.returncode == 0 and done.stderr == "", done.stderr


def test_an_uncaught_error_while_writing_shows_only_its_own_traceback(tmp_path):
    done = written_in_a_fresh_interpreter(tmp_path, failing=True)
    assert done.returncode == 1
    assert done.stderr.rstrip().endswith("OSError: disk full (simulated)"), done.stderr
    assert "Exception ignored" not in done.stderr


@pytest.mark.parametrize("values, limit", [(10, 100), (20000, 100_000)],
                         ids=["flushed-at-close", "written-beyond-the-buffer"])
def test_a_failed_write_is_raised_and_the_sweep_file_not_renamed(tmp_path, values, limit):
    """A file-size limit below the file's size (a full disk, as far as the writes can
    tell). A small file's bytes reach the disk only when netCDF4 closes it, a large one's
    while its data are written: neither ``write_classic`` nor ``write_dataset`` may
    return as if the file were whole."""
    out = tmp_path / "sweep.nc"
    script = (
        "import resource, signal\n"
        "from pathlib import Path\n"
        "import numpy as np\n"
        "from clawlike.io.plain import PlainDataset\n"
        "from clawlike.studies.sweep.dataset import write_dataset\n"
        f"n = np.arange({values}.0)\n"
        "ds = PlainDataset({'v': (('n',), n), 'n': (('n',), n)}, coords=['n'])\n"
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write beyond the limit fails instead\n"
        f"resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, resource.RLIM_INFINITY))\n"
        "try:\n"
        f"    write_dataset(ds, Path({str(out)!r}))\n"
        "except (RuntimeError, OSError) as exc:\n"
        "    print('raised', type(exc).__name__)\n"
        "else:\n"
        "    print('returned')\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("raised"), done.stdout
    assert not out.exists()


def test_netcdf4_defers_its_enddef_to_the_subclass(tmp_path, monkeypatch):
    """The mechanism itself: netCDF4 calls ``_enddef`` through the instance (so the
    subclass's no-op is what runs after each definition), the file stays in define mode
    (data cannot be written) until ``end_definitions()``, and then it can."""
    one_phase = classic._one_define_phase(netCDF4.Dataset)
    calls = []
    monkeypatch.setattr(one_phase, "_enddef", lambda self: calls.append("enddef"))
    nc = one_phase(tmp_path / "a.nc", "w", format="NETCDF3_64BIT_OFFSET")
    nc.createDimension("n", 3)
    variable = nc.createVariable("v", "f8", ("n",))
    variable.setncatts({"units": "m"})
    assert calls  # netCDF4 asked to leave define mode, and the override answered
    try:
        variable[...] = [1.0, 2.0, 3.0]
    except RuntimeError as exc:
        refused = str(exc)
    else:
        refused = ""
    nc.end_definitions()
    variable[...] = [1.0, 2.0, 3.0]
    nc.close()
    classic._release(nc)
    assert "define mode" in refused, refused
    with netCDF4.Dataset(tmp_path / "a.nc") as nc:
        assert nc["v"][...].tolist() == [1.0, 2.0, 3.0]


def test_coordinates_attributes_as_xarray_writes_them(tmp_path):
    """Two non-index coordinates of a variable's dimensions (listed sorted), and a
    variable that names its own (those are not repeated in the global attribute)."""
    ds = xr.Dataset(
        {"depth": (("x",), [1.0, 2.0]),
         "speed": (("y",), [3.0, 4.0], {"coordinates": "y_own"})},
        coords={"x": ("x", [0.0, 1.0]), "y": ("y", [0.0, 1.0]),
                "zz": (("x",), [5.0, 6.0]), "aa": (("x",), [7.0, 8.0]),
                "y_own": (("y",), [9.0, 9.5]), "lonely": (("n",), [1.0, 2.0, 3.0])},
    )
    assert_same_as_xarray(ds, tmp_path, no_fill=("x", "y"))


def test_float_variables_get_nan_fill_unless_named(tmp_path):
    ds = mixed_dataset()
    write_classic(ds, tmp_path / "a.nc", no_fill=("x",))
    with netCDF4.Dataset(tmp_path / "a.nc") as nc:
        assert np.isnan(nc["runout_m"].getncattr("_FillValue"))
        assert "_FillValue" not in nc["x"].ncattrs()
        assert nc["steps"].getncattr("_FillValue") == -1
        assert nc["big_count"].dtype == np.int32


@settings(max_examples=25, deadline=None)
@given(st.lists(st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"),
                        max_size=12), min_size=1, max_size=6))
def test_any_strings_round_trip_as_xarray_writes_them(tmp_path_factory, texts):
    ds = xr.Dataset({"error": (("member",), np.array(texts, dtype=object))})
    assert_same_as_xarray(ds, tmp_path_factory.mktemp("strings"))


def test_integer_attributes_at_the_ends_of_the_int32_range_are_kept(tmp_path):
    # the classic format's int attributes are int32: its two ends are written as they are
    path = tmp_path / "ends.nc"
    attrs = {"largest": 2**31 - 1, "smallest": -2**31, "members": np.int32(200)}
    write_classic(xr.Dataset({"v": (("n",), np.array([1.0]), attrs)}), path)
    with xr.open_dataset(path) as ds:
        assert {k: int(ds["v"].attrs[k]) for k in attrs} == {k: int(v) for k, v in attrs.items()}


@pytest.mark.parametrize("values, attrs, error", [
    (np.array([True, False]), {}, TypeError),
    (np.array(["2020-01-01"], dtype="datetime64[ns]"), {}, TypeError),
    (np.array([2**40], dtype=np.int64), {}, ValueError),
    (np.array(["text", None], dtype=object), {}, TypeError),
    (np.array([1.0]), {"flag": True}, TypeError),
    (np.array([1.0]), {"count": 2**31}, ValueError),
    (np.array([1.0]), {"count": -2**31 - 1}, ValueError),
])
def test_what_a_classic_file_cannot_hold_is_refused_before_writing(tmp_path, values, attrs,
                                                                   error):
    path = tmp_path / "bad.nc"
    with pytest.raises(error, match="v:"):
        write_classic(xr.Dataset({"v": (("n",), values, attrs)}), path)
    assert not path.exists()


def test_sweep_files_are_xarrays_files(tmp_path):
    """Sweeps with a string coordinate, a failed member and per-member grids, as the sweep
    assembles them for its file (``sweep()`` returns the failed members' counts decoded)."""
    shared = run_sweep("dam-break", {"h_left": [2.0, 3.0], "solver": ["hlle", "no-such"]},
                       {"nx": 20, "t_final": 0.1}, workers=1).to_xarray()
    assert int(shared.attrs["members_failed"]) == 2
    padded = run_sweep("dam-break", {"nx": [10, 14]}, {"t_final": 0.1}, workers=1).to_xarray()
    assert "x_member" in padded
    for ds in (shared, padded):
        no_fill = (*ds.coords, "x_bnds")
        write_dataset(ds, tmp_path / "ours.nc")
        reference_write(ds, tmp_path / "theirs.nc", no_fill=[n for n in no_fill if n in ds])
        assert file_structure(tmp_path / "ours.nc") == file_structure(tmp_path / "theirs.nc")
        with xr.open_dataset(tmp_path / "ours.nc") as a, \
                xr.open_dataset(tmp_path / "theirs.nc") as b:
            xr.testing.assert_identical(a.load(), b.load())
