"""A problem built from values coerces and checks each one as the rules say, and
:func:`clawlike.configure` hands back the settings the values give.

:meth:`clawlike.problem.Problem.__post_init__` skips the conversion of a value that
:func:`~clawlike.parameters.coerce_value` would return unchanged, and the range check of
a parameter that has no range. These tests hold it to the rule applied to every field,
one at a time: the same parameters, of the same types, or the same error.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clawlike.api import configure
from clawlike.errors import ClawlikeInputError
from clawlike.parameters import check_range, coerce_value, field_type
from clawlike.registry import problems

PROBLEMS = ("sedimenting-collapse", "dam-break", "mangeney")


def _by_the_rule(cls: type, values: dict) -> dict:
    """Every field of ``cls``: its default or given value, coerced, then range-checked."""
    out = {}
    for f in dataclasses.fields(cls):
        value = values.get(f.name, f.default)
        value = coerce_value(f.name, value, field_type(cls, f))
        check_range(f, value)
        out[f.name] = value
    return out


def _outcome(build):
    try:
        return "ok", build()
    except ClawlikeInputError as exc:
        return "error", str(exc)


class Text(str):
    """A str subclass: not kept as given, coerced as any other text."""


class Number(float):
    """A float subclass: coerced to a plain float."""


ANY_VALUE = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([math.inf, -math.inf, math.nan, -0.0]),
    st.integers(min_value=-10**6, max_value=10**6),
    st.booleans(),
    st.sampled_from(["0.3", "1e-3", "-2", "inf", "nan", "yes", "off", "none", "abc", ""]),
    st.text(max_size=4),
    st.floats(allow_nan=True, allow_infinity=True).map(np.float64),
    st.integers(min_value=-10**6, max_value=10**6).map(np.int64),
    st.booleans().map(np.bool_),
    st.sampled_from([Text("0.5"), Text("hllc"), Number(0.25), Number(math.inf)]),
)


@pytest.mark.parametrize("name", PROBLEMS)
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_a_problem_built_from_values_equals_the_rule_applied_field_by_field(name, data):
    cls = problems.get(name)
    fields = [f.name for f in dataclasses.fields(cls)]
    chosen = data.draw(st.lists(st.sampled_from(fields), max_size=4, unique=True))
    values = {key: data.draw(ANY_VALUE) for key in chosen}
    expected = _outcome(lambda: _by_the_rule(cls, values))
    got = _outcome(lambda: cls(**values).parameters())
    if expected[0] == "ok" and got[0] == "error":
        # the rule passed every field: only the class's own cross-checks (validate) refuse
        assert got[1] == _outcome(lambda: cls(**expected[1]).parameters())[1]
        return
    assert got[0] == expected[0], (values, got, expected)
    if got[0] == "error":
        assert got[1] == expected[1]
        return
    assert got[1] == expected[1]
    for key, value in got[1].items():  # the same types too (1 and 1.0 are equal)
        same = expected[1][key]
        assert type(value) is type(same), key
        if isinstance(value, float) and math.isnan(value):
            assert math.isnan(same)


def test_settings_are_reused_only_for_plain_values_given_again():
    """The same plain values give the same RunSettings object; values whose repr may not
    say what they hold (arrays, generators, NumPy scalars) are built afresh each time."""
    _, first = configure("dam-break", {"nx": 40, "output_times": [0.1, 0.2]})
    _, again = configure("dam-break", {"nx": 40, "output_times": [0.1, 0.2]})
    assert again is first
    gauges = np.array([1.0, 2.5])
    _, before = configure("dam-break", {"nx": 40, "gauges": gauges})
    gauges[1] = 2.5000000001  # the same repr, another value
    _, after = configure("dam-break", {"nx": 40, "gauges": gauges})
    assert before.gauges == (1.0, 2.5) and after.gauges == (1.0, 2.5000000001)
    _, one = configure("dam-break", {"nx": 40, "output_times": (t for t in (0.1, 0.2))})
    _, other = configure("dam-break", {"nx": 40, "output_times": (t for t in (0.3, 0.4))})
    assert one.output_times == (0.1, 0.2) and other.output_times == (0.3, 0.4)
    long = np.linspace(0.1, 5.0, 2000)
    _, first_long = configure("dam-break", {"nx": 40, "output_times": long})
    _, second_long = configure("dam-break", {"nx": 40, "output_times": long[:-1]})
    assert first_long.t_final == 5.0 and second_long.t_final == long[-2]


def test_numpy_values_of_nx_dx_and_output_times_are_given_values():
    """A NumPy scalar dx or an array of output times is a given value (it replaces the
    problem's default nx or t_final), not an error of ambiguous truth."""
    _, settings = configure("dam-break", {"dx": np.float64(0.1)})
    assert settings.dx == 0.1 and settings.nx is None
    _, settings = configure("dam-break", {"output_times": np.array([0.25, 0.5])})
    assert settings.output_times == (0.25, 0.5) and settings.t_final == 0.5


def test_settings_given_again_are_the_same_and_others_are_built():
    """configure remembers the last RunSettings (a sweep's members share theirs); values
    equal in Python but not as settings (1 and True, 0.0 and -0.0) are built afresh:
    True is refused as an order, -0.0 stays -0.0. A value changed in place after one
    call (a list of output times) gives the settings of its new content."""
    base = {"nx": 40, "order": 1}
    _, first = configure("dam-break", base)
    _, again = configure("dam-break", dict(base))
    assert again == first
    with pytest.raises(ClawlikeInputError, match="order must be an integer, got True"):
        configure("dam-break", {"nx": 40, "order": True})
    _, negative = configure("dam-break", {"nx": 40, "dt_initial": -0.0})
    _, positive = configure("dam-break", {"nx": 40, "dt_initial": 0.0})
    assert math.copysign(1.0, negative.dt_initial) == -1.0
    assert math.copysign(1.0, positive.dt_initial) == 1.0
    times = [0.1, 0.2]
    _, before = configure("dam-break", {"nx": 40, "output_times": times})
    times.append(0.3)
    _, after = configure("dam-break", {"nx": 40, "output_times": times})
    assert before.output_times == (0.1, 0.2) and after.output_times == (0.1, 0.2, 0.3)
