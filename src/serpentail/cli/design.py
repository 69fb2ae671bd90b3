"""``serpentail design``: print a design as TOML (the paper's tail by default).

A starting point for one's own design file; ``--design FILE`` reads a file and prints it
normalised.  Needs no compiled kernels, so it prints no first-run note.
"""

from __future__ import annotations

import argparse

from ._common import EXIT_OK, design_from_args

NAME = "design"
HELP = "print a design as TOML (default: the paper's tail)"
#: No description under ``serpentail design --help`` beyond the usage line.
DESCRIPTION = None
#: This command solves nothing: no first-run compile note.
NEEDS_KERNELS = False


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--design FILE`` and ``--debug``."""
    parser.add_argument("--design", metavar="FILE", help="design TOML to normalise and print")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")


def run(args: argparse.Namespace) -> int:
    """Print the design of ``--design`` (or the paper's) as TOML on stdout."""
    print(design_from_args(args).to_toml(), end="")
    return EXIT_OK
