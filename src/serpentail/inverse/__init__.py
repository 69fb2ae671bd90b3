"""Inverse statics and task planning: the commands for a target, and the workspace.

``workspace`` samples the tip or COM positions that the tail can hold in stable
equilibrium within tension bounds (docs/workspace.md).
"""

from .workspace import WorkspaceResult, workspace

__all__ = ["WorkspaceResult", "workspace"]
