"""Exceptions raised for user mistakes.

Every error a user can cause (a bad name, a bad value, a bad file) is a
:class:`ClawlikeInputError`, a subclass of :class:`ValueError`. The command line
turns it into a one-line message and exit status 2, never a traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["ClawlikeInputError", "NonFiniteStateError", "suggest"]


class ClawlikeInputError(ValueError):
    """A user-supplied name, value or file is invalid (CLI exit status 2)."""


class NonFiniteStateError(RuntimeError):
    """The numerical state became NaN or infinite during a run."""


def suggest(name: str, known: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest known name, or ``""``.

    Examples
    --------
    >>> suggest("superbe", ["minmod", "superbee"])
    " (did you mean 'superbee'?)"
    >>> suggest("zzz", ["minmod"])
    ''
    """
    close = difflib.get_close_matches(str(name), list(known), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""
