"""Run the docstring examples of the installed riemann/, sources/ and problems/ packages.

(clawlike/ itself is collected by ``--doctest-modules``; the other three are
installed under ``clawlike.`` by a package-dir mapping, so they are imported by
their installed names here rather than collected by path.)
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import clawlike.problems
import clawlike.riemann
import clawlike.sources

MODULES = [f"{pkg.__name__}.{info.name}"
           for pkg in (clawlike.riemann, clawlike.sources, clawlike.problems)
           for info in pkgutil.iter_modules(pkg.__path__)]


@pytest.mark.parametrize("name", MODULES)
def test_module_doctests(name):
    module = importlib.import_module(name)
    failures, _ = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert failures == 0
