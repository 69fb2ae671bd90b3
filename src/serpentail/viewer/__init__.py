"""The live browser viewer: commands on sliders, the exact equilibrium in 3-D (docs/viewer.md).

:func:`serve` starts the web client by default (the standard library's HTTP server and
a three.js page, nothing to install); ``client="viser"`` starts the viser client, which
needs the optional ``viser`` package (``pip install 'serpentail[viewer]'``).
:mod:`serpentail.viewer.state` (what is drawn, as plain data) imports neither.
"""

from __future__ import annotations

from .app import ViewerHandle, ViewerNotInstalledError
from .launch import CLIENTS, serve
from .web_server import WebViewerHandle

__all__ = ["CLIENTS", "ViewerHandle", "ViewerNotInstalledError", "WebViewerHandle", "serve"]
