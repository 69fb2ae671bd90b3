"""The ``serpentail`` command line: the parser and the dispatch to the subcommands.

Exit codes (docs/cli.md, docs/errors.md): 0 success; 1 an internal error (a bug: please
report it with ``--debug`` output); 2 bad input (arguments, design file or command);
3 no verified equilibrium (the solver did not converge); 4 only an unstable equilibrium
was found; 5 the commanded lengths cannot be met within the joint limits; 6 a singular
system; 130 interrupted.  Every failure prints one line on stderr and, with ``--json``,
one JSON error object on stdout; no traceback is shown unless ``--debug`` is given.

Each subcommand is one module of this package (:data:`SUBCOMMANDS`) that defines
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int`` (an exit code),
and optionally ``DESCRIPTION`` (default: ``HELP``) and ``NEEDS_KERNELS`` (default: True;
whether the first-run compile note applies).  ``run`` raises
:class:`~serpentail.errors.SerpentailError` subclasses for bad input or failed solves,
which :func:`main` turns into one-line messages and exit codes.  The subcommand modules
import :mod:`serpentail.cli._common` and the library, never this module; their heavy
imports happen inside ``run``, so that building the parser stays fast.
"""

from __future__ import annotations

import argparse
import json
import sys
import types
import warnings
from collections.abc import Sequence

from .._version import __version__
from ..errors import SerpentailError, SolverError
from . import (
    bench,
    design,
    export_mjcf,
    inverse,
    reproduce,
    simulate,
    solve,
    sweep,
    view,
    workspace,
)
from ._common import (
    EXIT_CODES,
    EXIT_INPUT,
    EXIT_OK,
    FIRST_RUN_NOTE,
    error_object,
    one_line,
    print_first_run_note,
)

__all__ = ["EXIT_CODES", "FIRST_RUN_NOTE", "SUBCOMMANDS", "build_parser", "main"]

#: The subcommand modules, in the order of ``serpentail --help``.
SUBCOMMANDS: tuple[types.ModuleType, ...] = (
    solve,
    design,
    reproduce,
    sweep,
    inverse,
    workspace,
    export_mjcf,
    simulate,
    bench,
    view,
)


class _InputError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (and exit code 2)."""

    def error(self, message: str):  # noqa: D102
        raise _InputError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """Build the ``serpentail`` parser with every subcommand of :data:`SUBCOMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
        Its ``parse_args`` raises instead of exiting on bad arguments; ``args.command``
        is the subcommand's ``NAME`` (None when none was given).
    """
    parser = _Parser(
        prog="serpentail",
        description="Kinematics and exact statics of cable-driven serpentine robotic tails.",
    )
    parser.add_argument("--version", action="version", version=f"serpentail {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    for mod in SUBCOMMANDS:
        p = sub.add_parser(
            mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP)
        )
        mod.add_arguments(p)
        if not any(a.dest == "debug" for a in p._actions):
            p.add_argument("--debug", action="store_true", help="show tracebacks")
    return parser


def _run(args: argparse.Namespace) -> int:
    """Run the chosen subcommand (after the first-run note, when it applies)."""
    mod = next(m for m in SUBCOMMANDS if m.NAME == args.command)
    if getattr(mod, "NEEDS_KERNELS", True):
        print_first_run_note()
    return mod.run(args)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``serpentail`` console script.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code (docs/cli.md, "Exit codes").
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    want_json = "--json" in argv
    parser = build_parser()

    def fail(kind: str, message: str, exc: SerpentailError | None = None) -> int:
        print(one_line(message), file=sys.stderr)
        if want_json:
            print(json.dumps(error_object(kind, one_line(message), exc), indent=2))
        return EXIT_CODES[kind]

    try:
        with warnings.catch_warnings():
            if not debug:  # numerical warnings are noise here: every result is verified
                warnings.simplefilter("ignore")
            args = parser.parse_args(argv)
            if args.command is None:
                parser.print_help()
                return EXIT_INPUT
            return _run(args)
    except BrokenPipeError:  # e.g. `serpentail solve --json | head`: not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except _InputError as exc:
        return fail("usage", str(exc))
    except SerpentailError as exc:
        if debug:
            raise
        kind = (
            exc.kind
            if exc.kind in EXIT_CODES
            else ("solver" if isinstance(exc, SolverError) else "command")
        )
        return fail(kind, f"serpentail: {exc}", exc)
    except KeyboardInterrupt:
        if debug:
            raise
        return fail("interrupted", "serpentail: interrupted")
    except Exception as exc:  # a bug: never show a traceback unless asked to
        if debug:
            raise
        return fail("internal", f"serpentail: internal error: {exc!r} (rerun with --debug)")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
