"""Kernels compiled ahead of time, so that a run need not import Numba.

:mod:`~clawlike.ahead.library` finds and calls a library (no Numba);
:mod:`~clawlike.ahead.build` builds one with Numba's ``pycc``;
:mod:`~clawlike.ahead.command` is ``clawlike ahead``.
"""
