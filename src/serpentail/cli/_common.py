"""What every subcommand shares: exit codes, argument helpers, error objects.

Exit codes are those of docs/cli.md ("Exit codes").  Everything here is light to import
(no numpy, numba, scipy or matplotlib at module level), so that building the parser and
``serpentail --help`` stay fast; the library is imported inside the functions that read
the arguments.
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from ..errors import CommandError, SerpentailError

if TYPE_CHECKING:
    import numpy as np

    from ..design.tail import TailDesign

__all__ = [
    "EXIT_CODES",
    "EXIT_INFEASIBLE",
    "EXIT_INPUT",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_NO_EQUILIBRIUM",
    "EXIT_OK",
    "EXIT_SINGULAR",
    "EXIT_UNREACHABLE",
    "EXIT_UNSTABLE",
    "FIRST_RUN_NOTE",
    "METHODS",
    "STUDY_NAMES",
    "add_command_arguments",
    "add_design_argument",
    "design_from_args",
    "error_object",
    "lengths_from_args",
    "one_line",
    "print_first_run_note",
]

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT, EXIT_NO_EQUILIBRIUM, EXIT_UNSTABLE = 0, 1, 2, 3, 4
EXIT_INFEASIBLE, EXIT_SINGULAR, EXIT_INTERRUPTED = 5, 6, 130
#: ``serpentail inverse``: the target cannot be held (the nearest point is still printed).
EXIT_UNREACHABLE = 7

#: Exit code of every error kind (``SerpentailError.kind``, plus ``usage`` and ``internal``).
EXIT_CODES: dict[str, int] = {
    "usage": EXIT_INPUT,
    "design": EXIT_INPUT,
    "command": EXIT_INPUT,
    "infeasible": EXIT_INFEASIBLE,
    "solver": EXIT_NO_EQUILIBRIUM,
    "not_converged": EXIT_NO_EQUILIBRIUM,
    "unstable": EXIT_UNSTABLE,
    "singular": EXIT_SINGULAR,
    "unreachable": EXIT_UNREACHABLE,
    "internal": EXIT_INTERNAL,
    "interrupted": EXIT_INTERRUPTED,
}

#: The paper's studies, in the paper's order: :data:`serpentail.studies.STUDY_NAMES`,
#: written out here so that the parser's choices do not import the solver (numba);
#: tests/test_cli.py checks that the two agree.
STUDY_NAMES: tuple[str, ...] = (
    "parallel",
    "antagonistic",
    "stiffness-1",
    "stiffness-2",
    "mass-distributed",
    "mass-tip",
)
#: The solver methods of a sweep: :data:`serpentail.sweep.METHODS`, written out for the
#: same reason (and checked the same way).
METHODS: tuple[str, ...] = ("exact", "paper")

#: Printed on stderr before the first command after installation (docs/performance.md).
FIRST_RUN_NOTE = (
    "serpentail: compiling the numerical kernels on first use (about a minute; they are "
    "cached on disk, later runs start in about a second)"
)


def print_first_run_note() -> None:
    """Print :data:`FIRST_RUN_NOTE` on stderr when the kernels are not yet cached on disk.

    Imports :mod:`serpentail.kernels` (and so numba): call it when a command is about to
    solve, never at import.
    """
    from ..kernels import compiled_on_disk

    if compiled_on_disk() is False:
        print(FIRST_RUN_NOTE, file=sys.stderr)


# ---------------------------------------------------------------------- arguments
def add_design_argument(parser: argparse.ArgumentParser) -> None:
    """``--design FILE`` (default: the paper's tail); read it with :func:`design_from_args`."""
    parser.add_argument("--design", metavar="FILE", help="design TOML (default: the paper's tail)")


def add_command_arguments(parser: argparse.ArgumentParser) -> None:
    """``--bend-deg`` / ``--lengths-mm``; read them with :func:`lengths_from_args`."""
    cmd = parser.add_mutually_exclusive_group()
    cmd.add_argument(
        "--bend-deg",
        nargs="+",
        type=float,
        metavar="DEG",
        help="uniform-bend command: beta_1..beta_n then gamma_1..gamma_n, per segment [deg]",
    )
    cmd.add_argument(
        "--lengths-mm",
        nargs="+",
        type=float,
        metavar="MM",
        help="commanded cable lengths in cable order 1-1, 1-2, ..., [mm]",
    )


def design_from_args(args: argparse.Namespace) -> TailDesign:
    """Read the design named by ``--design`` (the paper's tail when absent).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments; ``args.design`` is a TOML path or None (or missing).

    Returns
    -------
    TailDesign
    """
    from ..design.tail import TailDesign

    path = getattr(args, "design", None)
    return TailDesign.paper() if path is None else TailDesign.from_toml(path)


def lengths_from_args(design: TailDesign, args: argparse.Namespace) -> np.ndarray:
    """Commanded cable lengths from ``--bend-deg`` / ``--lengths-mm`` (default: straight).

    Parameters
    ----------
    design : TailDesign
    args : argparse.Namespace
        Parsed arguments with ``bend_deg`` (2N angles [deg]) and ``lengths_mm``
        (C lengths [mm]), each None when not given.

    Returns
    -------
    ndarray, shape (C,)
        Commanded cable lengths in cable order [m].

    Raises
    ------
    CommandError
        A wrong number of values, or a length that is not finite and positive.
    """
    import numpy as np

    from ..model.cables import cable_lengths, straight_cable_lengths
    from ..model.kinematic_model import uniform_bend

    if args.bend_deg is not None:
        n = design.n_segments
        if len(args.bend_deg) != 2 * n:
            raise CommandError(
                f"--bend-deg: need {2 * n} values for {n} segments (beta_1..beta_{n} then "
                f"gamma_1..gamma_{n}, deg), got {len(args.bend_deg)}"
            )
        q = uniform_bend(design, args.bend_deg[:n], args.bend_deg[n:])
        return cable_lengths(design, q)
    if args.lengths_mm is not None:
        if len(args.lengths_mm) != design.n_cables:
            raise CommandError(
                f"--lengths-mm: need {design.n_cables} lengths in mm (cables "
                f"{' '.join(design.cable_names)}), got {len(args.lengths_mm)}"
            )
        for name, value in zip(design.cable_names, args.lengths_mm, strict=True):
            if not np.isfinite(value) or value <= 0:
                raise CommandError(
                    f"--lengths-mm: cable {name} = {value:g} mm: must be finite and > 0 mm "
                    f"(a length longer than the cable's path is fine: the cable goes slack)"
                )
        return np.asarray(args.lengths_mm, dtype=float) * 1e-3
    return straight_cable_lengths(design)


# ---------------------------------------------------------------------- errors
def one_line(text: str) -> str:
    """``text`` with any line breaks collapsed, so that stderr gets exactly one line."""
    return " ".join(str(text).splitlines())


def error_object(kind: str, message: str, exc: SerpentailError | None = None) -> dict:
    """Build the JSON error object that ``--json`` prints on stdout for a failure.

    Parameters
    ----------
    kind : str
        A key of :data:`EXIT_CODES`.
    message : str
        The one-line message (also printed on stderr).
    exc : SerpentailError, optional
        The error, for its hint and details (and, when unstable, its verified result).

    Returns
    -------
    dict
        ``{"success": False, "error": {...}}``, plus ``"result"`` for an unstable
        equilibrium (docs/cli.md, "--json").
    """
    error = {"kind": kind, "exit_code": EXIT_CODES[kind], "message": message}
    out: dict = {"success": False, "error": error}
    if exc is not None:
        error["hint"] = exc.hint
        error["details"] = exc.details()
        result = getattr(exc, "result", None)
        if kind == "unstable" and result is not None:
            from ..statics.equilibrium import StaticEquilibrium

            if isinstance(result, StaticEquilibrium):
                out["result"] = result.to_dict()  # verified, but unstable
    return out
