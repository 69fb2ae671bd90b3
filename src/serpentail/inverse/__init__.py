"""Inverse statics and task planning: the commands for a target, and the workspace.

:func:`solve_inverse` (one target), :func:`solve_inverse_path` (a path, warm-started
step to step) and their results :class:`InverseResult` and :class:`InversePathResult`
(docs/inverse.md); :func:`workspace` samples the tip or COM positions that the tail can
hold in stable equilibrium within tension bounds (docs/workspace.md).
"""

from .path import InversePathResult, solve_inverse_path
from .result import InverseResult
from .solver import solve_inverse
from .workspace import WorkspaceResult, workspace

__all__ = [
    "InversePathResult",
    "InverseResult",
    "WorkspaceResult",
    "solve_inverse",
    "solve_inverse_path",
    "workspace",
]
