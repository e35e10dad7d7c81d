"""A dataset of NumPy arrays, without xarray: what a command needs to write and print one.

Importing xarray (with the pandas and dask it brings) costs about 0.4 s, and its first
``Dataset`` another 0.3 s of lazy imports: most of a ``clawlike sweep`` command's
start-up on the machines of issue #11. The command assembles its result as a
:class:`PlainDataset` instead, writes it with :func:`clawlike.io.classic.write_classic`
and prints its table from it; :meth:`PlainDataset.to_xarray` gives the
``xarray.Dataset`` the Python API returns.

A :class:`PlainDataset` offers the part of xarray's interface those consumers use
(``variables``, ``data_vars``, ``coords``, ``dims``, ``sizes``, ``attrs``, ``ds[name]``
and ``name in ds``), in xarray's orders: variables as given, data variables then
coordinates each in that order, dimensions by first appearance. The same file is
therefore written from it as from its ``to_xarray()`` (``tests/test_plain_dataset.py``
compares the bytes).

Examples
--------
>>> import numpy as np
>>> ds = PlainDataset({"h": (("x",), np.ones(3), {"units": "m"}),
...                    "x": (("x",), np.arange(3.0), {})}, coords=("x",))
>>> list(ds.data_vars), list(ds.coords), dict(ds.sizes), ds["h"].dims
(['h'], ['x'], {'x': 3}, ('x',))
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["PlainDataset", "PlainVariable"]


@dataclass(frozen=True)
class PlainVariable:
    """One variable: its dimension names, its values and its attributes.

    Parameters
    ----------
    dims : tuple of str, or str
        Dimension names, one per axis of ``values`` (a str: the one dimension).
    values : ndarray
        The data (any shape matching ``dims``).
    attrs : dict
        netCDF attributes (units, long_name, _FillValue ...).
    """

    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict = field(default_factory=dict)

    def __post_init__(self):
        dims = (self.dims,) if isinstance(self.dims, str) else tuple(self.dims)  # as xarray
        object.__setattr__(self, "dims", dims)
        object.__setattr__(self, "values", np.asarray(self.values))
        if np.ndim(self.values) != len(self.dims):
            raise ValueError(f"dims {self.dims} do not match values of shape "
                             f"{np.shape(self.values)}")

    @property
    def dtype(self) -> np.dtype:
        return self.values.dtype

    @property
    def shape(self) -> tuple[int, ...]:
        return self.values.shape


class _Names(Mapping):
    """A read-only, ordered view of some of a dataset's variables, by name."""

    def __init__(self, variables: dict[str, PlainVariable], names: list[str]):
        self._variables, self._names = variables, names

    def __getitem__(self, name: str) -> PlainVariable:
        if name not in self._names:
            raise KeyError(name)
        return self._variables[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


class PlainDataset:
    """Named :class:`PlainVariable` objects, some of them coordinates, and global attributes.

    Parameters
    ----------
    variables : mapping
        Name -> ``(dims, values, attrs)`` or :class:`PlainVariable`, in order.
    coords : iterable of str
        The names among ``variables`` that are coordinates.
    attrs : dict, optional
        Global attributes (updated in place by callers, as ``xarray.Dataset.attrs``).

    Raises
    ------
    ValueError
        A coordinate name that is not a variable, a variable named after its own
        dimension but not a coordinate, or one dimension with two sizes.

    Notes
    -----
    ``variables`` keeps the order given; ``to_xarray()`` puts the dimension
    coordinates after the other variables, so give them last (as the sweep does)
    for both to list the variables alike.
    """

    def __init__(self, variables: Mapping[str, Any], coords: Iterable[str] = (),
                 attrs: Mapping[str, Any] | None = None):
        self.variables = {name: v if isinstance(v, PlainVariable) else PlainVariable(*v)
                          for name, v in variables.items()}
        coords = set(coords)
        unknown = coords - set(self.variables)
        if unknown:
            raise ValueError(f"coordinates {sorted(unknown)} are not variables")
        own = [n for n, v in self.variables.items() if v.dims == (n,) and n not in coords]
        if own:  # xarray makes it an index coordinate: both kinds must agree on what it is
            raise ValueError(f"{own[0]} is named after its dimension: list it in coords")
        self._coords = coords
        self.attrs = dict(attrs or {})
        self.sizes = self._sizes()

    def _sizes(self) -> dict[str, int]:
        sizes: dict[str, int] = {}
        for name, variable in self.variables.items():
            for dim, size in zip(variable.dims, variable.shape, strict=True):
                if sizes.setdefault(dim, size) != size:
                    raise ValueError(f"{name}: dimension {dim} has size {size}, "
                                     f"elsewhere {sizes[dim]}")
        return sizes

    @property
    def dims(self) -> dict[str, int]:
        """Dimension name -> size, by first appearance (as ``sizes``)."""
        return self.sizes

    @property
    def data_vars(self) -> Mapping[str, PlainVariable]:
        return _Names(self.variables, [n for n in self.variables if n not in self._coords])

    @property
    def coords(self) -> Mapping[str, PlainVariable]:
        return _Names(self.variables, [n for n in self.variables if n in self._coords])

    def __getitem__(self, name: str) -> PlainVariable:
        return self.variables[name]

    def __contains__(self, name: object) -> bool:
        return name in self.variables

    def __repr__(self) -> str:
        return (f"<PlainDataset sizes={self.sizes} data_vars={list(self.data_vars)} "
                f"coords={list(self.coords)}>")

    def to_xarray(self):
        """The same variables, coordinates and attributes as an ``xarray.Dataset``."""
        import xarray as xr

        def triple(v: PlainVariable):
            return (v.dims, v.values, dict(v.attrs))

        dimension_coords = {n: triple(v) for n, v in self.coords.items() if v.dims == (n,)}
        data = {n: triple(v) for n, v in self.variables.items() if n not in dimension_coords}
        ds = xr.Dataset(data, coords=dimension_coords, attrs=dict(self.attrs))
        others = [n for n in self.coords if n not in dimension_coords]
        return ds.set_coords(others) if others else ds
