"""An in-memory dataset written to a classic netCDF file in one define phase.

``Dataset.to_netcdf`` defines and writes one variable at a time. In the classic
format every definition after the first write reopens define mode, and the
library then moves every byte already written to make room in the header: a
200-member sweep (3.2 MB of profiles, 29 variables) took 0.11 s more to write
than a 1-member one. :func:`write_classic` defines every dimension, variable
and attribute first, then writes each variable's data once, with the library's
prefill switched off (every byte is written by the data).

netCDF4-python itself leaves define mode after each variable or attribute it
defines (``Dataset._enddef``) and re-enters it for the next, so the library still
moved the data of every variable defined before: with the 1.6 MB profiles among
them, 2-4 ms for each later variable, 0.03 s of that sweep's 0.04 s write.
:func:`_one_define_phase` gives a ``Dataset`` that stays in define mode until its
``end_definitions()``: the file is laid out once (the same bytes, checked in
``tests/test_classic_writer.py``).

It writes what ``to_netcdf(format="NETCDF3_64BIT")`` writes for the types the
project's datasets hold, so that ``xarray.open_dataset`` reads back an identical
dataset (``tests/test_classic_writer.py`` checks it against xarray's own writer):

- float variables get ``_FillValue = NaN``, except those named in ``no_fill``;
  a ``_FillValue`` attribute (an integer count's -1) becomes the variable's fill;
- int64 data is stored as int32 when it fits, as xarray does for classic files;
- strings (object or unicode arrays) are UTF-8 bytes in a character array whose
  last dimension is ``string{N}``, N the longest encoded length (at least 1),
  with ``_Encoding = "utf-8"``;
- a bounds variable drops the attributes it shares, with equal values, with its
  coordinate (units, long_name ...: CF has bounds inherit them);
- non-index coordinates go to a variable's ``coordinates`` attribute when their
  dimensions are among its own, and to the global ``coordinates`` attribute
  otherwise.
"""

from __future__ import annotations

import contextlib
import functools
import traceback
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from clawlike.io.metadata import FILE_FORMAT

__all__ = ["write_classic"]


#: The numeric types of the classic format (besides characters).
_CLASSIC_NUMBERS = tuple(np.dtype(t) for t in ("f8", "f4", "i4", "i2", "i1"))


def _characters(name: str, values: np.ndarray) -> np.ndarray:
    """Strings of shape S as a (*S, N) array of single bytes, NUL-padded, UTF-8."""
    if not all(isinstance(v, str) for v in values.ravel()):
        raise TypeError(f"{name}: an object array holds something other than strings")
    encoded = [v.encode("utf-8") for v in values.ravel()]
    width = max([1, *map(len, encoded)])
    fixed = np.array(encoded, dtype=f"S{width}").reshape(values.shape)
    return fixed[..., np.newaxis].view("S1")


def _stored(name: str, values: np.ndarray) -> np.ndarray:
    """The array as the classic format holds it (strings as characters, int64 as int32)."""
    kind = values.dtype.kind
    if kind in "OU":
        return _characters(name, values)
    if values.dtype == np.int64:
        if values.size and not (np.iinfo(np.int32).min <= values.min()
                                and values.max() <= np.iinfo(np.int32).max):
            raise ValueError(f"{name}: int64 values outside the int32 range of a classic file")
        return values.astype(np.int32)
    if values.dtype in _CLASSIC_NUMBERS:
        return values
    raise TypeError(f"{name}: a classic netCDF file cannot hold dtype {values.dtype}")


#: Attributes a CF bounds variable inherits from its coordinate (CF-1.11 §7.1).
_INHERITED_BY_BOUNDS = ("units", "standard_name", "axis", "positive", "calendar", "long_name",
                        "leap_month", "leap_year", "month_lengths")


def _variable_attributes(ds, name: str) -> dict:
    """``name``'s attributes, less those a bounds variable inherits from its coordinate."""
    attrs = dict(ds.variables[name].attrs)
    for parent in ds.variables.values():
        if parent.attrs.get("bounds") == name:
            for key in _INHERITED_BY_BOUNDS:
                if key in attrs and key in parent.attrs and attrs[key] == parent.attrs[key]:
                    del attrs[key]
    return attrs


def _coordinate_placement(ds) -> tuple[dict[str, str], str]:
    """Each data variable's ``coordinates`` attribute, and the global one (names sorted)."""
    extra = sorted(name for name in ds.coords if name not in ds.dims)
    placed: set[str] = set()
    per_variable = {}
    for name, var in ds.data_vars.items():
        if "coordinates" in var.attrs:  # the variable's own list
            placed.update(str(var.attrs["coordinates"]).split())
            continue
        mine = [c for c in extra if set(ds[c].dims) <= set(var.dims)]
        if mine:
            per_variable[name] = " ".join(mine)
            placed.update(mine)
    return per_variable, " ".join(c for c in extra if c not in placed)


def _checked_attributes(owner: str, attrs: dict) -> dict:
    """``attrs`` if a classic file can hold each value as it is; else TypeError/ValueError
    (netCDF4 would wrap an int beyond int32 silently)."""
    for key, value in attrs.items():
        if isinstance(value, bool | np.bool_):
            raise TypeError(f"{owner}: attribute {key} is a bool; store it as a string")
        if isinstance(value, int | np.integer) and not -2**31 <= int(value) < 2**31:
            raise ValueError(f"{owner}: attribute {key} = {value} does not fit an int32")
    return attrs


def write_classic(ds, path: str | Path, *, no_fill: Iterable[str] = ()) -> None:
    """Write ``ds`` (in memory) to ``path`` as a NETCDF3_64BIT_OFFSET file.

    Parameters
    ----------
    ds : xarray.Dataset or clawlike.io.plain.PlainDataset
        Loaded data: float, int or string variables, any dimensions (a
        ``PlainDataset`` gives the bytes its ``to_xarray()`` gives).
    path : str or Path
        The file to create (replaced if it exists).
    no_fill : iterable of str
        Float variables written without ``_FillValue`` (coordinates and their
        bounds, which CF forbids to hold missing values).

    Raises
    ------
    TypeError
        A variable of a dtype the classic format cannot hold (bool, datetime,
        objects other than strings), or a bool attribute.
    ValueError
        int64 data or an integer attribute beyond the int32 range.
    """
    import netCDF4

    no_fill = set(no_fill)
    coordinates, global_coordinates = _coordinate_placement(ds)
    data = {name: _stored(name, ds.variables[name].values)
            for name in (*ds.data_vars, *ds.coords)}
    for name in data:  # refused before the file is opened
        _checked_attributes(name, ds.variables[name].attrs)
    _checked_attributes("global", ds.attrs)
    attrs = dict(ds.attrs)
    if global_coordinates:
        attrs["coordinates"] = global_coordinates
    nc = _one_define_phase(netCDF4.Dataset)(path, "w", format=FILE_FORMAT)
    try:
        nc.set_fill_off()
        for dim, size in ds.sizes.items():
            nc.createDimension(dim, size)
        for name, values in data.items():
            _define(nc, name, ds.variables[name].dims, _variable_attributes(ds, name), values,
                    no_fill, coordinates.get(name))
        nc.setncatts(attrs)
        if hasattr(nc, "end_definitions"):
            nc.end_definitions()
        for name, values in data.items():
            nc[name][...] = values
        nc.close()  # the last flush: its failure (a full disk) is raised like any other
    except BaseException as exc:
        with contextlib.suppress(Exception):  # the error already raised is the one to report
            nc.close()
        # A subclass of Dataset still alive when the interpreter shuts down prints
        # "Exception ignored in Dataset.__dealloc__" there (netCDF4's __dealloc__ looks
        # an attribute up on a type being torn down). The inner frames of an uncaught
        # error's traceback (this module's helpers and netCDF4's) let go of it, at the
        # price of their local variables in a post-mortem debugger, and so does this one.
        _release(nc)
        traceback.clear_frames(exc.__traceback__)
        del nc
        raise
    _release(nc)


def _release(nc) -> None:
    """Break a closed Dataset's reference cycles (its variables and dimensions point
    back at it): it is freed when its last name goes, not by a later collection of
    the garbage collector, which may not come before the interpreter shuts down."""
    nc.variables.clear()
    nc.dimensions.clear()


@functools.cache
def _one_define_phase(dataset: type) -> type:
    """A ``Dataset`` class that stays in define mode until ``end_definitions()``.

    netCDF4-python calls ``_enddef()`` after defining each variable and attribute
    of a classic file, and ``_redef()`` before the next (an error while already in
    define mode, which it ignores). Each ``nc_enddef`` lays the file out anew and
    moves what precedes; deferring it to ``end_definitions()`` lays it out once.
    An error of a definition the library checks at ``nc_enddef`` is raised there.

    Parameters
    ----------
    dataset : type
        ``netCDF4.Dataset``.

    Returns
    -------
    type
        Its subclass with a no-op ``_enddef`` and ``end_definitions()``, or
        ``dataset`` itself where it has no ``_enddef`` to override (a netCDF4 that
        works otherwise: the file is the same, laid out at every definition).
    """
    end_definitions = getattr(dataset, "_enddef", None)
    if end_definitions is None:
        return dataset

    class OneDefinePhase(dataset):
        def _enddef(self) -> None:
            """Stay in define mode (called by netCDF4 after each definition)."""

        def end_definitions(self) -> None:
            """Leave define mode: the library lays the file out, once."""
            end_definitions(self)

    return OneDefinePhase


def _define(nc, name: str, dims: tuple[str, ...], attrs: dict, values: np.ndarray,
            no_fill: set[str], coordinates: str | None) -> None:
    """Create variable ``name`` (its string dimension too) with its attributes."""
    fill = attrs.pop("_FillValue", None)
    if values.dtype.kind == "S":
        width = values.shape[-1]
        dims = (*dims, f"string{width}")
        if dims[-1] not in nc.dimensions:
            nc.createDimension(dims[-1], width)
        attrs["_Encoding"] = "utf-8"
    elif values.dtype.kind == "f" and fill is None and name not in no_fill:
        fill = np.nan
    variable = nc.createVariable(name, values.dtype, dims,
                                 fill_value=False if fill is None else fill)
    if coordinates:
        attrs["coordinates"] = coordinates
    variable.setncatts(attrs)
