"""``serve``: start the live viewer with the web client (default) or the viser client.

The web client (:mod:`serpentail.viewer.web_server`) needs nothing beyond serpentail:
the standard library's HTTP server and a page with three.js, vendored.  The viser
client (:mod:`serpentail.viewer.app`) needs the optional ``viser`` package.
"""

from __future__ import annotations

from pathlib import Path

from ..design.tail import TailDesign

__all__ = ["CLIENTS", "serve"]

#: The viewer's clients; the first is the default.
CLIENTS = ("web", "viser")


def serve(
    design: TailDesign | None = None,
    host: str = "127.0.0.1",
    port: int = 8080,
    *,
    client: str = "web",
    designs_dir: str | Path | None = "designs",
    json_path: str | Path = "serpentail_state.json",
    verbose: bool = False,
):
    """Start the live viewer of a tail and return at once (the server runs in threads).

    Parameters
    ----------
    design : TailDesign, optional
        The tail shown first (default: the paper's tail), at its straight command.
    host : str
        Interface to listen on (default: local only).
    port : int
        Port; 0 picks a free one, and a busy port is replaced by the next free one.
    client : {"web", "viser"}
        ``"web"``: the lightweight page served by the standard library (no extra
        package); ``"viser"``: the viser client (``pip install 'serpentail[viewer]'``).
    designs_dir : path, optional
        Folder whose ``*.toml`` files the design menu offers (default: ``designs`` of
        the working directory, when it exists).
    json_path : path
        File that the "write JSON" button writes (``serpentail solve --json``'s object).
    verbose : bool
        viser client only: let viser print its own banner and log.

    Returns
    -------
    WebViewerHandle or ViewerHandle
        ``handle.url`` is the page; ``handle.stop()`` stops the server; ``handle.app``
        is the viewer's state.

    Raises
    ------
    ValueError
        ``client`` is not one of :data:`CLIENTS`.
    ViewerNotInstalledError
        ``client="viser"`` and viser is not installed.
    """
    if client == "web":
        from .web_server import serve_web

        return serve_web(design, host, port, designs_dir=designs_dir, json_path=json_path)
    if client == "viser":
        from .app import serve as serve_viser

        return serve_viser(
            design, host, port, designs_dir=designs_dir, json_path=json_path, verbose=verbose
        )
    raise ValueError(f"client = {client!r}: must be one of {', '.join(CLIENTS)}")
