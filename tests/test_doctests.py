"""The ``Examples`` sections of the docstrings run and print what they claim."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import serpentail

#: Every module of the package, subpackages included (``__main__`` would run the CLI).
MODULES = [
    importlib.import_module(m.name)
    for m in pkgutil.walk_packages(serpentail.__path__, prefix="serpentail.")
    if not m.name.endswith("__main__")
]


@pytest.mark.parametrize("module", MODULES, ids=[m.__name__ for m in MODULES])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_some_examples_exist():
    finder = doctest.DocTestFinder()
    n = sum(len(t.examples) for m in MODULES for t in finder.find(m))
    assert n >= 5
