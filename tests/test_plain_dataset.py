"""The sweep command's xarray-free path: :class:`~clawlike.io.plain.PlainDataset`.

The command assembles, writes and prints a sweep without importing xarray. What it
writes must be what the Python API's ``xarray.Dataset`` writes, byte for byte (a classic
netCDF file holds no time stamp), and what it prints must be what the same code prints
from that ``xarray.Dataset`` (the form ``--resume`` reads back from a finished file).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from clawlike.io.plain import PlainDataset, PlainVariable
from clawlike.studies.sweep.command import _members_json, _table
from clawlike.studies.sweep.dataset import assemble_plain, write_dataset
from clawlike.studies.sweep.executors import CHUNK_SECONDS, MAX_CHUNK, chunk_size
from clawlike.studies.sweep.members import run_member
from clawlike.studies.sweep.plan import make_plan


def sweep_parts(vary: dict, fixed: dict) -> PlainDataset:
    """A sweep's dataset assembled from members run here, one after the other."""
    plan = make_plan("dam-break", vary, fixed, ())
    records = {flat: run_member(plan.problem, plan.member_values(flat), plan.fields)
               for flat in range(plan.size)}
    return assemble_plain(plan, records, "test")


@pytest.fixture(scope="module")
def sweeps() -> dict[str, PlainDataset]:
    return {
        # a string coordinate, two failed members (an unknown solver), a shared grid
        "shared": sweep_parts({"h_left": [2.0, 3.0], "solver": ["hlle", "no-such"]},
                              {"nx": 20, "t_final": 0.1}),
        # members on their own grids: NaN-padded profiles and x_member
        "padded": sweep_parts({"nx": [10, 14]}, {"t_final": 0.1}),
    }


@pytest.mark.parametrize("name", ["shared", "padded"])
def test_the_file_is_the_xarray_datasets_byte_for_byte(sweeps, name, tmp_path):
    plain = sweeps[name]
    ds = plain.to_xarray()
    assert list(plain.variables) == list(ds.variables)
    assert list(plain.data_vars) == list(ds.data_vars)
    assert list(plain.coords) == list(ds.coords)
    assert dict(plain.sizes) == dict(ds.sizes) and list(plain.sizes) == list(ds.sizes)
    write_dataset(plain, tmp_path / "plain.nc")
    write_dataset(ds, tmp_path / "xarray.nc")
    assert (tmp_path / "plain.nc").read_bytes() == (tmp_path / "xarray.nc").read_bytes()


@pytest.mark.parametrize("name", ["shared", "padded"])
def test_the_printed_table_and_json_are_those_of_the_xarray_dataset(sweeps, name):
    plain = sweeps[name]
    ds = plain.to_xarray()
    assert _table(plain) == _table(ds)
    assert _members_json(plain) == _members_json(ds)
    if name == "shared":  # the failed members' messages, in C order of (h_left, solver)
        lines = _table(plain).splitlines()
        assert len(lines) == 5 and "no-such" in lines[2] and "no-such" in lines[4]


def test_a_sweep_command_writing_a_file_imports_no_xarray(tmp_path):
    out = tmp_path / "sweep.nc"
    code = ("import sys\nfrom clawlike.cli import main\n"
            f"status = main(['sweep', 'dam-break', '--vary', 'h_left=2,3', '--set', 'nx=20', "
            f"'--workers', '2', '-o', {str(out)!r}, '--quiet'])\n"
            "print(status, sorted(m for m in ('xarray', 'pandas', 'dask') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert done.stdout.split() == ["0", "[]"], done.stderr
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert ds.sizes["h_left"] == 2 and (ds["error"].values == "").all()


def test_a_variable_must_match_its_dimensions_and_sizes_must_agree():
    with pytest.raises(ValueError, match="do not match"):
        PlainVariable(("x", "y"), np.zeros(3))
    with pytest.raises(ValueError, match="dimension x has size 4"):
        PlainDataset({"a": (("x",), np.zeros(3)), "b": (("x",), np.zeros(4))})
    with pytest.raises(ValueError, match="not variables"):
        PlainDataset({"a": (("x",), np.zeros(3))}, coords=("x",))
    assert PlainVariable("x", np.zeros(3)).dims == ("x",)  # one name, as xarray takes it
    assert PlainVariable(("n",), [1.0, 2.0]).shape == (2,)  # a list, as an array
    with pytest.raises(ValueError, match="list it in coords"):  # xarray would index by it
        PlainDataset({"x": (("x",), np.arange(3.0)), "h": (("x",), np.ones(3))})


@given(st.integers(0, 2000), st.integers(1, 16),
       st.one_of(st.none(), st.floats(1e-6, 10.0)))
def test_pool_tasks_cover_every_member_once_and_end_with_single_members(count, workers,
                                                                        seconds):
    sizes, left = [], count
    while left > 0:
        sizes.append(chunk_size(left, workers, seconds))
        left -= sizes[-1]
    assert sum(sizes) == count and left == 0
    assert all(1 <= s <= MAX_CHUNK for s in sizes)
    # a task holds at most CHUNK_SECONDS of members (one member if that is more, or unknown)
    bound = 1 if seconds is None else max(1, int(CHUNK_SECONDS / seconds))
    assert all(s <= bound for s in sizes)
    assert sizes == sorted(sizes, reverse=True)  # large tasks first, single members last
    if count >= 3 * workers:  # the last 3 x workers members go one by one
        assert sizes[-3 * workers:] == [1] * (3 * workers)
