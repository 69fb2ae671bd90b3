"""``serpentail workspace``: the tip or COM positions the tail can hold, sampled.

::

    serpentail workspace --out results/workspace            # 10 000 samples, the tip
    serpentail workspace --kind com --samples 2000 --min-tension-N 0.5 --out ws_com

Writes ``points.csv`` (every held point in mm, its commands in mm, its tensions in N),
``workspace.png`` and ``workspace.svg`` (side, top and end projections coloured by the
largest tension) and ``summary.json`` (extent, convex-hull volume, static base-moment
envelope, counts of the samples rejected by reason) into ``--out``, and prints a short
summary (docs/workspace.md).  Exit codes: 0 when at least one sample is held; 3 when
none is (the files are still written); 2 for a bad flag.
"""

from __future__ import annotations

import argparse
import math

from ..errors import CommandError
from ._common import EXIT_NO_EQUILIBRIUM, EXIT_OK, add_design_argument, design_from_args

NAME = "workspace"
HELP = "sample the tip or COM positions the tail holds in stable equilibrium (CSV, figures)"
#: Commands tried by default: the benchmark's size (docs/performance.md).
DEFAULT_SAMPLES = 10_000
#: The figure's file name, without its suffix (one file per format).
FIGURE_STEM = "workspace"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--design``, ``--kind``, ``--samples``, the tension bounds, ``--seed``, ``--out``."""
    add_design_argument(parser)
    parser.add_argument(
        "--kind", choices=("tip", "com"), default="tip", help="tip or COM positions (default tip)"
    )
    parser.add_argument(
        "--samples",
        type=int,
        default=DEFAULT_SAMPLES,
        metavar="N",
        help=f"cable commands tried (default {DEFAULT_SAMPLES})",
    )
    parser.add_argument(
        "--min-tension-N",
        type=float,
        default=0.0,
        metavar="T",
        help="keep equilibria whose every cable carries at least T newtons (> 0: none slack)",
    )
    parser.add_argument(
        "--max-tension-N",
        type=float,
        default=None,
        metavar="T",
        help="keep equilibria whose every cable carries at most T newtons (default: no bound)",
    )
    parser.add_argument(
        "--seed", type=int, default=0, metavar="S", help="sampling seed (default 0)"
    )
    parser.add_argument("--out", metavar="DIR", required=True, help="output folder")


def check_arguments(args) -> None:
    """One line naming the flag, its value, its unit and what is allowed, for a bad flag."""
    if args.samples < 1:
        raise CommandError(
            f"--samples = {args.samples}: need an integer >= 1 (the cable commands tried)"
        )
    if args.seed < 0:
        raise CommandError(f"--seed = {args.seed}: need an integer >= 0")
    low, high = args.min_tension_N, args.max_tension_N
    if not math.isfinite(low) or low < 0:
        raise CommandError(f"--min-tension-N = {low:g} N: need a finite tension >= 0 N")
    if high is not None and (not math.isfinite(high) or high <= low):
        raise CommandError(
            f"--max-tension-N = {high:g} N: need a finite tension above --min-tension-N ({low:g} N)"
        )


def run(args) -> int:
    """Sample the workspace, write the CSV, the figures and the summary, print the summary."""
    check_arguments(args)
    design = design_from_args(args)
    from ..inverse.workspace import workspace  # the solver: only when run
    from ..plotting import figure_workspace, save_figure

    res = workspace(
        design,
        kind=args.kind,
        samples=args.samples,
        tension_min_N=args.min_tension_N,
        tension_max_N=args.max_tension_N,
        seed=args.seed,
    )
    files = res.write(args.out)
    files[1:1] = save_figure(figure_workspace(res), f"{args.out}/{FIGURE_STEM}")
    print(res.summary_text())
    for path in files:
        print(f"wrote {path}")
    if res.held == 0:
        import sys

        print(
            f"serpentail workspace: none of the {res.samples} sampled commands held a stable "
            f"equilibrium within the tension bounds (rejected: {res.rejected})",
            file=sys.stderr,
        )
        return EXIT_NO_EQUILIBRIUM
    return EXIT_OK
