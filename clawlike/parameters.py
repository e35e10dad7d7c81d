"""Typed problem parameters: :func:`parameter` fields, their types, ranges and coercion.

A problem's parameters are dataclass fields declared with :func:`parameter`
(default, units, one-line help, allowed range or choices). Values from the
command line arrive as strings: :func:`coerce_value` converts them to the
field's type (:func:`field_type`, from the real annotation) and
:func:`check_range` refuses what is out of range, naming the parameter.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import types
import typing
from dataclasses import field
from typing import Any

from clawlike.errors import ClawlikeInputError, suggest

__all__ = ["parameter", "positive", "value_type", "coerce_value", "field_type", "check_range",
           "type_hints"]


def parameter(default: Any, *, units: str = "1", help: str = "", minimum: float | None = None,
              maximum: float | None = None, exclusive_minimum: bool = False,
              choices: tuple | None = None) -> Any:
    """Declare a problem parameter (a dataclass field with metadata).

    Parameters
    ----------
    default
        Default value; its type is the field's annotation.
    units : str
        UDUNITS string, ``"1"`` for dimensionless, ``""`` for none (strings, flags).
    help : str
        One-line description shown by ``clawlike show``.
    minimum, maximum : float, optional
        Allowed range (inclusive; ``exclusive_minimum`` makes ``minimum`` strict).
    choices : tuple, optional
        Allowed values for a string parameter.
    """
    return field(default=default, metadata={
        "units": units, "help": help, "minimum": minimum, "maximum": maximum,
        "exclusive_minimum": exclusive_minimum, "choices": choices})


def positive(default: float, *, units: str = "1", help: str = "",
             maximum: float | None = None) -> Any:
    """A :func:`parameter` that must be > 0 (a length, a rate, gravity).

    >>> import dataclasses
    >>> @dataclasses.dataclass
    ... class Column:
    ...     x0: float = positive(0.09, units="m", help="lock width")
    >>> dataclasses.fields(Column)[0].metadata["exclusive_minimum"]
    True
    """
    return parameter(default, units=units, help=help, minimum=0.0, exclusive_minimum=True,
                     maximum=maximum)


def value_type(hint: Any) -> type:
    """The concrete type behind an annotation: ``int | None`` -> int, ``tuple[float, ...]``
    -> tuple, a class -> itself; anything else (``int | str`` too) -> object.

    Cached per annotation (every parameter of every problem built asks it, 60 times per
    ``clawlike.simulation`` of the flagship; a sweep builds one per member).

    >>> value_type(int | None), value_type(tuple[float, ...]), value_type(str)
    (<class 'int'>, <class 'tuple'>, <class 'str'>)
    >>> value_type(int | str), value_type(typing.Union[int, str])
    (<class 'object'>, <class 'object'>)
    """
    try:
        return _cached_value_type(hint)
    except TypeError:  # an annotation that cannot be hashed
        return _value_type(hint)


def _value_type(hint: Any) -> type:
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        # ``typing.Union[int, str]`` and ``int | str`` are equal keys of the cache: one answer
        return value_type(args[0]) if len(args) == 1 else object
    if origin is not None and isinstance(origin, type):
        return origin
    return hint if isinstance(hint, type) else object


_cached_value_type = functools.cache(_value_type)


def _as_float(name: str, value: Any, what: str) -> float:
    """``float(value)``, refusing booleans and text that is not a number (naming ``what``)."""
    if isinstance(value, bool):
        raise ClawlikeInputError(f"{name} must be {what}, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ClawlikeInputError(f"{name} must be {what}, got {value!r}") from None


def _as_bool(name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in ("1", "true", "yes", "on"):
        return True
    if text in ("0", "false", "no", "off"):
        return False
    raise ClawlikeInputError(f"{name} must be true or false, got {value!r}")


def coerce_value(name: str, value: Any, kind: type) -> Any:
    """Convert ``value`` (possibly a string from the command line) to ``kind``.

    Raises ClawlikeInputError naming the parameter when it cannot.

    >>> coerce_value("a", "7", float), coerce_value("flag", "off", bool)
    (7.0, False)
    """
    if kind is bool:
        return _as_bool(name, value)
    if kind is int:
        number = _as_float(name, value, "an integer")
        if not math.isfinite(number) or number != int(number):
            raise ClawlikeInputError(f"{name} must be an integer, got {value!r}")
        return int(number)
    if kind is float:
        number = _as_float(name, value, "a number")
        if not math.isfinite(number):
            raise ClawlikeInputError(f"{name} must be finite, got {value!r}")
        return number
    if kind is str:
        if not isinstance(value, str):
            raise ClawlikeInputError(f"{name} must be a string, got {value!r}")
        return value
    return value


@functools.cache
def type_hints(cls: type) -> dict[str, Any]:
    """``typing.get_type_hints(cls)``, once per class (do not modify the dict).

    Under ``from __future__ import annotations`` every call evaluates each annotation's text
    again: 7 calls per ``clawlike.simulation`` cost 9 ms of its 10 ms, once per member of a
    sweep.
    """
    return typing.get_type_hints(cls)


def field_type(cls: type, f: dataclasses.Field) -> type:
    """The concrete type of dataclass field ``f`` of ``cls`` (its annotation, resolved)."""
    return value_type(type_hints(cls).get(f.name, object))


def check_range(f: dataclasses.Field, value: Any) -> None:
    """Refuse a value outside the field's ``minimum``/``maximum`` or not among its ``choices``.

    Raises
    ------
    ClawlikeInputError
        Naming the parameter, the allowed range and the value (and the closest choice).
    """
    meta = f.metadata
    lo, hi, choices = meta.get("minimum"), meta.get("maximum"), meta.get("choices")
    if choices is not None and value not in choices:
        raise ClawlikeInputError(
            f"{f.name} must be one of {', '.join(map(str, choices))}, got {value!r}"
            f"{suggest(value, map(str, choices))}")
    if lo is not None:
        bad = value <= lo if meta.get("exclusive_minimum") else value < lo
        if bad:
            op = ">" if meta.get("exclusive_minimum") else ">="
            raise ClawlikeInputError(f"{f.name} must be {op} {lo}, got {value}")
    if hi is not None and value > hi:
        raise ClawlikeInputError(f"{f.name} must be <= {hi}, got {value}")
