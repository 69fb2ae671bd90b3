"""The live browser viewer: commands on sliders, the exact equilibrium in 3-D (docs/viewer.md).

:func:`serve` needs the optional ``viser`` package (``pip install 'serpentail[viewer]'``);
:mod:`serpentail.viewer.state` (what is drawn, as plain data) does not.
"""

from __future__ import annotations

from .app import ViewerHandle, ViewerNotInstalledError, serve

__all__ = ["ViewerHandle", "ViewerNotInstalledError", "serve"]
