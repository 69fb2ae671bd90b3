"""The ``Examples`` sections of the docstrings run and print what they claim."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import serpentail

MODULES = [
    importlib.import_module(f"serpentail.{m.name}")
    for m in pkgutil.iter_modules(serpentail.__path__)
]


@pytest.mark.parametrize("module", MODULES, ids=[m.__name__ for m in MODULES])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def test_some_examples_exist():
    finder = doctest.DocTestFinder()
    n = sum(len(t.examples) for m in MODULES for t in finder.find(m))
    assert n >= 5
