"""``serpentail reproduce``: the paper's Section 5 figures, CSVs and report in one folder.

Exit codes: 0 when every exact-method step has a verified equilibrium; 3 otherwise
(everything is still written, and stderr names the failed steps).  The paper's own
procedure (Sec. 4.2) is compared, not required to succeed.
"""

from __future__ import annotations

import argparse
import sys

from ._common import EXIT_NO_EQUILIBRIUM, EXIT_OK, STUDY_NAMES

NAME = "reproduce"
HELP = "reproduce the paper's Section 5: figures (PNG, SVG), CSVs and report.md"
#: Default output folder (``results/`` is not tracked by git).
DEFAULT_OUT = "results/paper"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--out DIR``, ``--study NAME ...`` and ``--no-paper-method``."""
    parser.add_argument(
        "--out",
        metavar="DIR",
        default=DEFAULT_OUT,
        help=f"output folder (default: {DEFAULT_OUT}; docs/figures for the README's figure)",
    )
    parser.add_argument(
        "--study",
        nargs="+",
        action="extend",
        choices=STUDY_NAMES,
        metavar="NAME",
        help=f"studies to run (default: all): {', '.join(STUDY_NAMES)}",
    )
    parser.add_argument(
        "--no-paper-method",
        action="store_true",
        help="skip the paper's procedure (Sec. 4.2) and the method comparison",
    )


def run(args) -> int:
    """Run :func:`serpentail.reproduce.run.reproduce`; print the files written."""
    from ..reproduce.run import reproduce  # the solver and matplotlib: only when run

    res = reproduce(
        args.out,
        studies=args.study or STUDY_NAMES,
        method_comparison=not args.no_paper_method,
    )
    print(f"wrote {len(res.files)} files to {res.out_dir} in {res.seconds:.1f} s:")
    for path in res.files:
        print(f"  {path}")
    print(f"report: {res.report}")
    if res.all_exact_succeeded:
        return EXIT_OK
    failed = res.failed_steps()
    listed = ", ".join(f"{name} {value:g}" for name, value in failed[:5])
    more = f" and {len(failed) - 5} more" if len(failed) > 5 else ""
    print(
        f"serpentail reproduce: {len(failed)} exact-method step(s) without a verified "
        f"equilibrium ({listed}{more}); see {res.report}",
        file=sys.stderr,
    )
    return EXIT_NO_EQUILIBRIUM
