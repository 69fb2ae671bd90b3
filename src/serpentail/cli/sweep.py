"""``serpentail sweep``: a sequence of solves by continuation, as a table, CSV or JSON.

Either a preset study of the paper (``serpentail sweep parallel``) or a uniform-bend
command sweep, linear from one per-segment command to another::

    serpentail sweep --bend-from-deg 0 0 0 0 --bend-to-deg 30 30 0 0 --steps 7

Each command is beta_1..beta_n then gamma_1..gamma_n of the segments [deg], as in
``serpentail solve --bend-deg``.  ``--csv FILE`` / ``--json FILE`` write the results
(``-`` for stdout, which replaces the table).  Exit codes: 0 when every step has a
verified, stable equilibrium; otherwise that of the first failed step's status, as for
``serpentail solve`` (docs/cli.md); the results are still printed and written.
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from ..errors import CommandError
from ._common import (
    EXIT_CODES,
    EXIT_OK,
    METHODS,
    STUDY_NAMES,
    add_design_argument,
    design_from_args,
)

if TYPE_CHECKING:
    import numpy as np

    from ..studies import Study
    from ..sweep import SweepResult

NAME = "sweep"
HELP = "a sweep of solves by continuation: a paper study or a uniform-bend command sweep"
STDOUT = "-"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the study or the bend sweep, ``--design``, ``--method``, ``--csv``, ``--json``."""
    parser.add_argument(
        "study",
        nargs="?",
        metavar="STUDY",
        help=f"a paper study: {', '.join(STUDY_NAMES)} (or use --bend-from-deg ...)",
    )
    add_design_argument(parser)
    parser.add_argument(
        "--bend-from-deg",
        nargs="+",
        type=float,
        metavar="DEG",
        help="first uniform-bend command: beta_1..beta_n gamma_1..gamma_n per segment [deg]",
    )
    parser.add_argument(
        "--bend-to-deg",
        nargs="+",
        type=float,
        metavar="DEG",
        help="last uniform-bend command, same layout [deg]",
    )
    parser.add_argument(
        "--steps", type=int, metavar="N", help="number of commands, both ends included (>= 2)"
    )
    parser.add_argument(
        "--method", choices=METHODS, default="exact", help="solver (default: exact)"
    )
    parser.add_argument("--csv", metavar="FILE", help="write the steps as CSV ('-': stdout)")
    parser.add_argument("--json", metavar="FILE", help="write the steps as JSON ('-': stdout)")


def _bend_command(values, name: str, n_segments: int) -> tuple[np.ndarray, np.ndarray]:
    """(beta, gamma) [deg], each shape (n_segments,), of one ``--bend-*-deg`` command."""
    import numpy as np

    if values is None:
        raise CommandError(f"{name}: required for a bend sweep")
    if len(values) != 2 * n_segments:
        raise CommandError(
            f"{name}: need {2 * n_segments} values for {n_segments} segments (beta_1.."
            f"beta_{n_segments} then gamma_1..gamma_{n_segments}, deg), got {len(values)}"
        )
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise CommandError(f"{name} = {values}: every angle must be finite (deg)")
    return arr[:n_segments], arr[n_segments:]


def study_from_args(args) -> Study:
    """Build the study named by ``STUDY``, or the bend sweep of ``--bend-from/to-deg``."""
    import numpy as np

    from ..studies import bend_study, paper_study

    design = design_from_args(args)
    bend = args.bend_from_deg is not None or args.bend_to_deg is not None
    if args.study is not None:
        if bend or args.steps is not None:
            raise CommandError(
                "sweep: give either a STUDY or --bend-from-deg/--bend-to-deg/--steps, not both"
            )
        return paper_study(args.study, design)
    if not bend:
        raise CommandError(
            f"sweep: need a STUDY ({', '.join(STUDY_NAMES)}) or --bend-from-deg ... "
            f"--bend-to-deg ... --steps N"
        )
    n = design.n_segments
    b0, g0 = _bend_command(args.bend_from_deg, "--bend-from-deg", n)
    b1, g1 = _bend_command(args.bend_to_deg, "--bend-to-deg", n)
    if args.steps is None or args.steps < 2:
        raise CommandError(f"--steps = {args.steps}: need an integer >= 2 for a bend sweep")
    s = np.linspace(0.0, 1.0, args.steps)[:, None]
    return bend_study(
        design,
        b0 + s * (b1 - b0),
        g0 + s * (g1 - g0),
        values=np.arange(args.steps, dtype=float),
        name="bend",
        title="uniform-bend command sweep",
        parameter_name="step",
        parameter_unit="",
    )


#: Rows kept at the end of an elided table (the last steps of a long sweep).
ELIDED_TAIL_ROWS = 3
#: Fewest step rows an elided table shows, however small the terminal.
MIN_TABLE_ROWS = 10


def format_sweep_table(
    res: SweepResult, max_rows: int | None = None, full_table: str | None = None
) -> str:
    """One line per step: the parameter, every cable tension, and the checks.

    Parameters
    ----------
    res : SweepResult
    max_rows : int, optional
        At most this many step rows: the first ones, a line saying how many steps are
        not shown and where they are, and the last :data:`ELIDED_TAIL_ROWS`.  None (the
        default) prints every step.
    full_table : str, optional
        Where every step is, named in the elision line (a file written by ``--csv`` or
        ``--json``); without it the line suggests ``--csv FILE``.
    """
    names = res.results[0].design.cable_names
    pname = res.parameter_name + (f" [{res.parameter_unit}]" if res.parameter_unit else "")
    width = max(len(pname), 10)
    head = f"{pname:>{width}}  " + "  ".join(f"{'T_' + n + ' [N]':>10}" for n in names)
    lines = [head + f"  {'stable':>6}  {'planar':>6}  {'verified':>8}"]
    tensions = res.tensions_N

    def row(k: int) -> str:
        cells = "  ".join(f"{t:>10.4f}" for t in tensions[k])
        return (
            f"{res.values[k]:>{width}g}  {cells}  {_yes(res.stable[k]):>6}  "
            f"{_yes(res.planar[k]):>6}  {_yes(res.success[k]):>8}"
        )

    n = len(res)
    if max_rows is None or n <= max_rows:
        return "\n".join(lines + [row(k) for k in range(n)])
    shown = max(max_rows, MIN_TABLE_ROWS)
    head_rows = shown - ELIDED_TAIL_ROWS - 1
    hidden = n - head_rows - ELIDED_TAIL_ROWS
    where = f"every step is in {full_table}" if full_table else "--csv FILE writes every step"
    lines += [row(k) for k in range(head_rows)]
    lines.append(f"{'...':>{width}}  ({hidden} steps not shown; {where})")
    lines += [row(k) for k in range(n - ELIDED_TAIL_ROWS, n)]
    return "\n".join(lines)


def _screenful(args) -> tuple[int | None, str | None]:
    """On a terminal: the step rows that fit on one screen, and the file with every step."""
    if not sys.stdout.isatty():
        return None, None
    import shutil

    # the title, the header, the elision line and the prompt take four lines
    rows = shutil.get_terminal_size().lines - 4
    return rows, args.csv or args.json


def _yes(flag) -> str:
    return "yes" if flag else "NO"


def _exit_code(res: SweepResult) -> int:
    """0 when every step is verified; else the exit code of the first failed step's status."""
    import numpy as np

    if res.success.all():
        return EXIT_OK
    first = res.results[int(np.flatnonzero(~res.success)[0])]
    return EXIT_CODES[first.status]


def run(args) -> int:
    """Build the sweep, solve it, print and write the results."""
    import numpy as np

    if args.csv == STDOUT and args.json == STDOUT:
        raise CommandError("--csv - and --json -: only one of them can go to stdout")
    study = study_from_args(args)
    res = study.run(args.method)
    to_stdout = STDOUT in (args.csv, args.json)
    if args.csv is not None:
        text = res.to_csv(None if args.csv == STDOUT else args.csv)
        if args.csv == STDOUT:
            sys.stdout.write(text)
    if args.json is not None:
        text = res.to_json(None if args.json == STDOUT else args.json)
        if args.json == STDOUT:
            sys.stdout.write(text)
    if not to_stdout:
        print(f"{study.title} ({len(res)} steps, method {res.method}, {res.seconds:.2f} s)")
        print(format_sweep_table(res, *_screenful(args)))
        for path in (args.csv, args.json):
            if path is not None:
                print(f"wrote {path}")
    code = _exit_code(res)
    if code != EXIT_OK:
        bad = np.flatnonzero(~res.success)
        why = res.results[bad[0]].message.rsplit(": ", 1)[-1]
        print(
            f"serpentail sweep: {len(bad)} of {len(res)} steps without a verified equilibrium "
            f"(first: {res.parameter_name} = {res.values[bad[0]]:g}: {why})",
            file=sys.stderr,
        )
    return code
