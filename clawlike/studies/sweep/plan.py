"""What a sweep runs: the varied keys and their values, the fixed values, the members."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from clawlike.api import split_values
from clawlike.errors import ClawlikeInputError
from clawlike.parameters import type_hints
from clawlike.parsing import parse_values
from clawlike.problem import coerce_value, value_type
from clawlike.provenance import NUMERICS_VERSION, __version__
from clawlike.registry import problems
from clawlike.settings import RunSettings

__all__ = ["SweepPlan", "make_plan", "parse_vary", "parse_vary_options"]


def parse_vary(spec: str) -> tuple[str, list[Any]]:
    """Parse ``key=v1,v2,...`` or ``key=start:stop:count`` (``count`` evenly spaced values).

    Range values are rounded to 12 significant digits, so ``0.1:0.9:5`` gives
    0.3 rather than 0.30000000000000004. Values stay strings in a list (the
    problem's types convert them later).

    Examples
    --------
    >>> parse_vary("a=3,5,7")
    ('a', ['3', '5', '7'])
    >>> parse_vary("mu=0.1:0.9:5")
    ('mu', [0.1, 0.3, 0.5, 0.7, 0.9])
    """
    key, sep, text = spec.partition("=")
    key, text = key.strip(), text.strip()
    if not sep or not key:
        raise ClawlikeInputError(
            f"--vary expects key=v1,v2,... or key=start:stop:count, got {spec!r}"
        )
    return key, parse_values(key, text)


def _value_types(problem_cls: type) -> dict[str, type]:
    """Python type of every parameter and run setting (for converting command-line text)."""
    kinds = RunSettings.types()
    hints = type_hints(problem_cls)
    kinds.update({f.name: value_type(hints.get(f.name, object)) for f in fields(problem_cls)})
    return kinds


def _coerce(kinds: Mapping[str, type], key: str, value: Any) -> Any:
    value = coerce_value(key, value, kinds.get(key, object))
    return value.item() if hasattr(value, "item") else value


@dataclass(frozen=True)
class SweepPlan:
    """The members of a sweep: names and values of the varied keys, and the fixed values."""

    problem: str
    names: tuple[str, ...]
    values: tuple[tuple[Any, ...], ...]
    fixed: dict[str, Any]
    #: Final fields stored per member (empty: ``surface`` and ``b`` for shallow water,
    #: else every state component; see :data:`clawlike.studies.sweep.members.PROFILES`).
    fields: tuple[str, ...] = ()

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    def member(self, flat: int) -> dict[str, Any]:
        """Varied values of member ``flat`` (C order over the varied keys)."""
        index = np.unravel_index(flat, self.shape)
        return {n: v[i] for n, v, i in zip(self.names, self.values, index, strict=True)}

    def member_values(self, flat: int) -> dict[str, Any]:
        """Every value member ``flat`` runs with: the fixed ones and its varied ones."""
        return {**self.fixed, **self.member(flat)}

    def configuration(self) -> dict[str, Any]:
        """JSON-able description, compared on ``--resume``.

        It holds ``NUMERICS_VERSION``: members computed by another numerics version
        are not mixed with this one's in one file.
        """
        return {
            "problem": self.problem,
            "vary": dict(zip(self.names, map(list, self.values), strict=True)),
            "fixed": self.fixed,
            "clawlike": __version__,
            "numerics": NUMERICS_VERSION,
            **({"fields": list(self.fields)} if self.fields else {}),
        }


def make_plan(
    problem: str,
    vary: Mapping[str, Any],
    values: Mapping[str, Any] | None = None,
    fields: Sequence[str] = (),
) -> SweepPlan:
    """Check and convert the varied and fixed values of a sweep of ``problem``.

    ``fields`` names the final fields each member stores (``("none",)``: none;
    empty: the default profiles).
    """

    cls = problems.get(problem)
    if not vary:
        raise ClawlikeInputError("a sweep needs at least one --vary key=values")
    values = dict(values or {})
    kinds = _value_types(cls)
    split_values(cls, values)  # unknown fixed keys are errors, with a suggestion
    names, lists = [], []
    for key, given in vary.items():
        try:
            split_values(cls, {key: None})
        except ClawlikeInputError as exc:
            raise ClawlikeInputError(f"--vary: {exc}") from None
        if key in values:
            raise ClawlikeInputError(f"{key!r} is both varied (--vary) and fixed (--set)")
        items = _items(key, given)
        if not items:
            raise ClawlikeInputError(f"--vary {key}: empty list of values")
        converted = [_coerce(kinds, key, v) for v in items]
        if len(set(map(repr, converted))) != len(converted):
            raise ClawlikeInputError(f"--vary {key}: repeated values in {converted}")
        names.append(key)
        lists.append(tuple(converted))
    fixed = {k: _coerce(kinds, k, v) for k, v in values.items()}
    return SweepPlan(cls.name, tuple(names), tuple(lists), fixed, tuple(fields))


def _items(key: str, given: Any) -> list[Any]:
    """The values of one varied key: a ``"start:stop:count"`` or ``"v1,v2"`` text, any
    iterable of values (a list, a NumPy array), or one value alone (a number, a bool)."""
    if isinstance(given, str):
        return parse_values(key, given.strip())
    if getattr(given, "ndim", None) == 0 or not hasattr(given, "__iter__"):
        return [given.item() if hasattr(given, "item") else given]  # np.float64(2.0), 2.0
    return list(given)


def parse_vary_options(items: Sequence[str]) -> dict[str, list[Any]]:
    """``--vary`` options (in order) as a dict; a key given twice is an error."""
    vary: dict[str, list[Any]] = {}
    for item in items:
        key, values = parse_vary(item)
        if key in vary:
            raise ClawlikeInputError(f"--vary {key} given twice")
        vary[key] = values
    return vary
