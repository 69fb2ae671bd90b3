"""The ``serpentail`` command line.

Exit codes (docs/cli.md, docs/errors.md): 0 success; 1 an internal error (a bug: please
report it with ``--debug`` output); 2 bad input (arguments, design file or command);
3 no verified equilibrium (the solver did not converge); 4 only an unstable equilibrium
was found; 5 the commanded lengths cannot be met within the joint limits; 6 a singular
system; 130 interrupted.  Every failure prints one line on stderr and, with ``--json``,
one JSON error object on stdout; no traceback is shown unless ``--debug`` is given.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
import warnings
from collections.abc import Sequence

import numpy as np

from .._version import __version__
from ..design.tail import TailDesign
from ..errors import CommandError, InfeasibleCommandError, SerpentailError, SolverError
from ..kernels import compiled_on_disk
from ..model.cables import cable_lengths, straight_cable_lengths
from ..model.kinematic_model import uniform_bend
from ..statics.equilibrium import StaticEquilibrium
from ..statics.solver import require_success, solve_statics
from ._common import (
    EXIT_CODES,
    EXIT_INPUT,
    EXIT_OK,
)

#: Printed on stderr before the first command after installation (docs/performance.md).
FIRST_RUN_NOTE = (
    "serpentail: compiling the numerical kernels on first use (about a minute; they are "
    "cached on disk, later runs start in about a second)"
)

#: Further subcommands, one module each (relative to this package).  Each module defines
#: ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int`` (an exit code);
#: it raises :class:`SerpentailError` subclasses for bad input or failed solves, which
#: :func:`main` turns into one-line messages and exit codes.
SUBCOMMAND_MODULES: tuple[str, ...] = ("reproduce", "sweep", "export_mjcf", "bench")


class _InputError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (and exit code 2)."""

    def error(self, message: str):  # noqa: D102
        raise _InputError(f"{self.prog}: {message}")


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


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="serpentail",
        description="Kinematics and exact statics of cable-driven serpentine robotic tails.",
    )
    parser.add_argument("--version", action="version", version=f"serpentail {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    solve = sub.add_parser(
        "solve",
        help="static equilibrium for commanded cable lengths",
        description=(
            "Solve the exact statics (unilateral cables, joint stops, stability) of a tail. "
            "Without a command the cables are commanded to their straight-tail lengths."
        ),
    )
    add_design_argument(solve)
    add_command_arguments(solve)
    solve.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    solve.add_argument("--debug", action="store_true", help="show tracebacks")
    show = sub.add_parser("design", help="print a design as TOML (default: the paper's tail)")
    show.add_argument("--design", metavar="FILE", help="design TOML to normalise and print")
    show.add_argument("--debug", action="store_true", help="show tracebacks")
    for mod in _subcommands():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        if not any(a.dest == "debug" for a in p._actions):
            p.add_argument("--debug", action="store_true", help="show tracebacks")
    return parser


def _subcommands():
    return [importlib.import_module(f".{name}", __package__) for name in SUBCOMMAND_MODULES]


def design_from_args(args) -> TailDesign:
    """The design named by ``--design`` (the paper's tail when absent)."""
    path = getattr(args, "design", None)
    return TailDesign.paper() if path is None else TailDesign.from_toml(path)


def lengths_from_args(design: TailDesign, args) -> np.ndarray:
    """Commanded cable lengths [m] from ``--bend-deg`` / ``--lengths-mm`` (default: straight)."""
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


def format_table(eq: StaticEquilibrium) -> str:
    """Human-readable report of an equilibrium."""
    d = eq.design
    margin = "inf" if not np.isfinite(eq.stability_margin) else f"{eq.stability_margin:.4g}"
    state = "stable" if eq.stable else "UNSTABLE"
    lines = [
        f"{d.name or 'tail'}: {'equilibrium' if eq.success else 'NO VERIFIED EQUILIBRIUM'}"
        f" ({state}, stability margin {margin} N m/rad^2)",
        "",
        f"{'joint':>5}  {'beta [deg]':>11}  {'gamma [deg]':>11}  stop reaction [N m]",
    ]
    for i, (b, g) in enumerate(zip(eq.beta_deg, eq.gamma_deg, strict=True)):
        stops = []
        for h, name in ((0, "beta"), (1, "gamma")):
            m = 2 * i + h
            if eq.stop_sign[m]:
                stops.append(f"{name} {eq.stop_reactions_Nm[m]:.4g}")
        b, g = round(float(b), 4) + 0.0, round(float(g), 4) + 0.0  # no "-0.0000"
        lines.append(f"{i + 1:>5}  {b:>11.4f}  {g:>11.4f}  {', '.join(stops)}".rstrip())
    lines += [
        "",
        f"{'cable':>5}  {'commanded [mm]':>14}  {'path [mm]':>10}  {'tension [N]':>11}  state",
    ]
    for n, lc, path, t, taut in zip(
        d.cable_names,
        eq.commanded_lengths_m,
        eq.cable_lengths_m,
        eq.tensions_N,
        eq.taut,
        strict=True,
    ):
        lines.append(
            f"{n:>5}  {lc * 1e3:>14.4f}  {path * 1e3:>10.4f}  {t:>11.4f}  "
            f"{'taut' if taut else 'slack'}"
        )
    vec = lambda v, s=1.0: "[" + ", ".join(f"{x * s:.4g}" for x in v) + "]"  # noqa: E731
    r = eq.residuals
    lines += [
        "",
        f"base force [N] (tail on mount): {vec(eq.base_force_N)}",
        f"base moment [N m] about base origin: {vec(eq.base_moment_Nm)}",
        f"tail COM [mm]: {vec(eq.com_m, 1e3)}   tip [mm]: {vec(eq.tip_position_m, 1e3)}",
        f"residuals: equilibrium {r.equilibrium_Nm:.2g} N m, taut length "
        f"{r.length_error_m:.2g} m, slack violation {r.slack_violation_m:.2g} m",
        f"status: {eq.message}",
    ]
    return "\n".join(lines)


def _run(args) -> int:
    for mod in _subcommands():
        if args.command == mod.NAME:
            return mod.run(args)
    if args.command == "design":
        print(design_from_args(args).to_toml(), end="")
        return EXIT_OK
    design = design_from_args(args)
    lengths = lengths_from_args(design, args)
    eq = solve_statics(design, lengths)
    try:
        require_success(eq)
    except InfeasibleCommandError as exc:
        _add_bend_hint(exc, design, args)
        raise
    if args.json:
        print(json.dumps(eq.to_dict(), indent=2))
    else:
        print(format_table(eq))
    return EXIT_OK


def _add_bend_hint(exc: InfeasibleCommandError, design: TailDesign, args) -> None:
    """Point at a ``--bend-deg`` angle beyond the joint limit, the likely cause."""
    if args.bend_deg is None:
        return
    limit = float(np.degrees(design.joint_limit_rad))
    beyond = [v for v in args.bend_deg if abs(v) > limit]
    if beyond:
        hint = (
            f"--bend-deg {beyond[0]:g} exceeds the joint limit of {limit:.4g} deg "
            f"(joint_limit_deg): every joint of that segment would have to bend that far"
        )
        exc.args = (f"{exc.message}; {hint}",)
        exc.hint = f"{hint}; {exc.hint}"


def error_object(kind: str, message: str, exc: SerpentailError | None = None) -> dict:
    """The JSON error object that ``--json`` prints on stdout for a failure."""
    error = {"kind": kind, "exit_code": EXIT_CODES[kind], "message": message}
    out: dict = {"success": False, "error": error}
    if exc is not None:
        error["hint"] = exc.hint
        error["details"] = exc.details()
        result = getattr(exc, "result", None)
        if kind == "unstable" and isinstance(result, StaticEquilibrium):
            out["result"] = result.to_dict()  # verified, but unstable
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``serpentail`` console script; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv
    want_json = "--json" in argv
    parser = _build_parser()

    def fail(kind: str, message: str, exc: SerpentailError | None = None) -> int:
        print(_one_line(message), file=sys.stderr)
        if want_json:
            print(json.dumps(error_object(kind, _one_line(message), exc), indent=2))
        return EXIT_CODES[kind]

    try:
        with warnings.catch_warnings():
            if not debug:  # numerical warnings are noise here: every result is verified
                warnings.simplefilter("ignore")
            args = parser.parse_args(argv)
            if args.command is None:
                parser.print_help()
                return EXIT_INPUT
            if args.command != "design" and compiled_on_disk() is False:
                print(FIRST_RUN_NOTE, file=sys.stderr)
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


def _one_line(text: str) -> str:
    """Any line breaks collapsed, so that stderr gets exactly one line."""
    return " ".join(str(text).splitlines())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
