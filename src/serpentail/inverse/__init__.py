"""Inverse statics: the cable commands that hold the tail at a tip, COM or shape target.

:func:`solve_inverse` (one target), :func:`solve_inverse_path` (a path, warm-started
step to step) and their results :class:`InverseResult` and :class:`InversePathResult`
(docs/inverse.md).
"""

from .path import InversePathResult, solve_inverse_path
from .result import InverseResult
from .solver import solve_inverse

__all__ = ["InversePathResult", "InverseResult", "solve_inverse", "solve_inverse_path"]
