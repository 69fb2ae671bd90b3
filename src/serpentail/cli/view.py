"""``serpentail view``: the live browser viewer (docs/viewer.md).

Prints the page's URL and serves until Ctrl-C (then exits 0).  The default web client
needs nothing beyond serpentail; ``--client viser`` needs the optional ``viser``
package: without it, one line says how to install it, exit code 2.
"""

from __future__ import annotations

import argparse
import sys

from ._common import EXIT_OK, add_design_argument, design_from_args

NAME = "view"
HELP = "live 3-D viewer in the browser: move sliders, watch the equilibrium"
DESCRIPTION = (
    "Serve a page that shows the tail's exact equilibrium in 3-D, with its cable tensions, "
    "slack cables, stops, base wrench and stability, updated as the sliders move. "
    "--client viser needs: pip install 'serpentail[viewer]'."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--design``, ``--host``, ``--port``, ``--designs-dir`` and ``--client``."""
    add_design_argument(parser)
    parser.add_argument(
        "--host", default="127.0.0.1", help="interface to listen on (default: 127.0.0.1)"
    )
    parser.add_argument(
        "--port",
        type=int,
        default=8080,
        metavar="P",
        help="port (default: 8080; the next free one if busy; 0: any free port)",
    )
    parser.add_argument(
        "--designs-dir",
        default="designs",
        metavar="DIR",
        help="folder whose *.toml files the design menu offers (default: designs)",
    )
    parser.add_argument(
        "--client",
        choices=("web", "viser"),
        default="web",
        help="web: a light three.js page served by the standard library (default); "
        "viser: the viser client (needs pip install 'serpentail[viewer]')",
    )


def run(args: argparse.Namespace) -> int:
    """Start the viewer, print its URL, serve until Ctrl-C.

    Raises
    ------
    SerpentailError
        Bad arguments or design file, or viser missing
        (:class:`~serpentail.viewer.app.ViewerNotInstalledError`, exit 2, with
        ``--client viser``).
    """
    from ..errors import CommandError
    from ..viewer.app import require_viser
    from ..viewer.launch import serve

    if not 0 <= args.port <= 65535:
        raise CommandError(f"--port {args.port}: must be a port number in 0..65535")
    if args.client == "viser":
        require_viser()  # before the design is read and the kernels load
    design = design_from_args(args)
    try:
        handle = serve(
            design,
            host=args.host,
            port=args.port,
            client=args.client,
            designs_dir=args.designs_dir,
        )
    except OSError as exc:
        raise CommandError(f"--host {args.host} --port {args.port}: cannot serve ({exc})") from None
    print(f"serpentail view: {handle.url}  (Ctrl-C to stop)", flush=True)
    try:
        handle.wait()
    except KeyboardInterrupt:
        print("serpentail view: stopped", file=sys.stderr)
    finally:
        handle.stop()
    return EXIT_OK
