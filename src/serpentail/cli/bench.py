"""``serpentail bench``: speed and agreement of the statics, side by side, in one run.

Measures serpentail's cold solves on every step of the paper's Section 5 studies, warm
solves along a fine parallel sweep, a naive SLSQP baseline with finite-difference
gradients, MuJoCo settling, the start-up of ``import serpentail`` and of the command line
in fresh processes, and cold solves of a bent and the straight command on the paper's
tail refined to 2 x 3 ... 2 x 48 subsegments; prints one table of times with ratios to
serpentail cold, the start-up times next to their targets, the scaling with its fitted
exponents, the agreement between the methods, and the machine (docs/cli.md,
docs/performance.md, benchmarks/README.md; the measurements are in
:mod:`serpentail.bench`)::

    serpentail bench                    # the full run, under a minute
    serpentail bench --quick            # a smoke run, seconds
    serpentail bench --json bench.json  # also every number, machine-readable

``--profile`` and ``--busy N`` are developer options of ``python benchmarks/run.py`` in
a checkout of the repository; here they stop with one line (exit code 2).  Progress
lines go to stderr.  Exit codes: 0 when serpentail verified every case (the other
methods' failures are counted and reported, never an error); 3 when serpentail itself
failed a case (the tables are still printed and written); 2 for bad arguments.  The
bench modules are imported when the command runs, not when the command line starts.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

from ..errors import CommandError
from ..fileio import write_atomic
from ._common import EXIT_CODES, EXIT_OK

NAME = "bench"
HELP = (
    "benchmark: serpentail cold and warm solves vs a naive SLSQP baseline and MuJoCo, "
    "start-up times, scaling with the number of joints, and their agreement"
)
STDOUT = "-"
#: The line for the developer options (printed as ``serpentail: ...``, exit code 2).
DEVELOPER_OPTIONS = (
    "{option} is a developer option of `python benchmarks/run.py` in a checkout of "
    "serpentail's repository, not of the installed `serpentail bench`"
)


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``serpentail bench`` that ``benchmarks/run.py`` shares.

    ``--quick``, ``--repeats``, ``--json``, ``--no-mujoco``, ``--no-baseline``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser to add them to.
    """
    parser.add_argument(
        "--quick",
        action="store_true",
        help=(
            "a smoke run: 3 cases, 1 repeat, scaling 2 x 3 and 2 x 6, sweep 0 -> 2 deg, "
            "2 start-up runs"
        ),
    )
    parser.add_argument(
        "--repeats",
        type=int,
        metavar="R",
        help="timed repeats per cold case and scaling size (default: 5; 1 with --quick)",
    )
    parser.add_argument(
        "--json", metavar="FILE", help="write every number as JSON ('-': stdout, no tables)"
    )
    parser.add_argument("--no-mujoco", action="store_true", help="skip MuJoCo settling")
    parser.add_argument(
        "--no-baseline", action="store_true", help="skip the naive SLSQP-FD baseline"
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``serpentail bench``.

    Those of :func:`add_common_arguments`, and ``--profile`` / ``--busy`` hidden from
    ``--help``: they only say where these developer options are.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The subcommand's parser.
    """
    add_common_arguments(parser)
    parser.add_argument(
        "--suite",
        choices=("default", "general"),
        default="default",
        help="default: the tables above; general: cold and warm solves on seeded random "
        "designs and the paper's long tails (docs/performance.md, 'General designs')",
    )
    parser.epilog = (
        "--profile (kernel profiles) and --busy N (CPU contention) are developer options of "
        "`python benchmarks/run.py` in a checkout of the repository."
    )
    parser.add_argument("--profile", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--busy", nargs="?", const="", default=None, help=argparse.SUPPRESS)


def config_from_args(args, **changes):
    """Build the :class:`~serpentail.bench.run.BenchConfig` of the command-line options.

    Parameters
    ----------
    args : argparse.Namespace
        The options of :func:`add_common_arguments`.
    **changes
        Further fields of the configuration.

    Returns
    -------
    BenchConfig
    """
    from ..bench.run import BenchConfig

    changes.update(
        mujoco=not args.no_mujoco,
        baseline=not args.no_baseline,
        raise_errors=bool(getattr(args, "debug", False)),
    )
    if args.repeats is not None:
        if args.repeats < 1:
            raise CommandError(f"--repeats = {args.repeats}: need an integer >= 1")
        changes["repeats"] = args.repeats
        changes["mujoco_repeats"] = min(args.repeats, 1 if args.quick else 2)
    if args.quick:
        return BenchConfig.quick_config(**changes)
    return BenchConfig(**changes)


def _jsonable(value):
    """``value`` with non-finite floats as None (strict JSON)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def log(line: str) -> None:
    """Print a progress line on stderr, with the time of day.

    Parameters
    ----------
    line : str
        The line.
    """
    print(f"[{time.strftime('%H:%M:%S')}] {line}", file=sys.stderr, flush=True)


def write_report(report: dict, args, format_report: Callable[[dict], str]) -> int:
    """Print the tables (or the JSON), write ``--json FILE``; the exit code of the run.

    Parameters
    ----------
    report : dict
        The report of the run.
    args : argparse.Namespace
        The options (``--json``).
    format_report : callable
        Turns the report into the printed tables.

    Returns
    -------
    int
        0, or 3 when serpentail failed a case, or 1 when it raised (a bug).
    """
    if args.json is not None:
        text = json.dumps(_jsonable(report), indent=2, allow_nan=False) + "\n"
        if args.json == STDOUT:
            sys.stdout.write(text)
        else:
            target = Path(args.json)
            target.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(target, text)
    if args.json != STDOUT:
        print(format_report(report))
        if args.json is not None:
            print(f"wrote {args.json}")
    log(f"bench: done in {report['wall_s']:.1f} s")
    return _exit_code(report)


def run(args) -> int:
    """Run the benchmark, print the tables (or the JSON) and write ``--json FILE``.

    Parameters
    ----------
    args : argparse.Namespace
        The options of :func:`add_arguments`.

    Returns
    -------
    int
        The exit code.
    """
    for option, given in (("--profile", args.profile), ("--busy", args.busy is not None)):
        if given:
            raise CommandError(DEVELOPER_OPTIONS.format(option=option))
    if getattr(args, "suite", "default") == "general":
        from ..bench.general import format_general, run_general

        report = run_general(quick=args.quick, log=log)
        return write_report(report, args, format_general)
    from ..bench.report import format_report
    from ..bench.run import run_benchmark

    report = run_benchmark(config_from_args(args), log=log)
    return write_report(report, args, format_report)


def _exit_code(report: dict) -> int:
    """0, or 3 when serpentail failed a case, or 1 when it raised (a bug), with one line."""
    if report.get("suite") == "general":
        missed = report["summary"]["all"]["failed_where_stable_exists"]
        if not missed:
            return EXIT_OK
        print(f"serpentail bench: {missed} failed solves where a stable equilibrium exists",
              file=sys.stderr)  # fmt: skip
        return EXIT_CODES["solver"]
    ours = [m for key, m in report["methods"].items() if key.startswith("serpentail")]
    failed = [f"{m['method']}: {m['failures']}" for m in ours if m["failures"]]
    scaling = [e for r in report["scaling"]["sizes"] for e in r["commands"].values()]
    failed += [f"scaling {e['case']}" for e in scaling if not e["success"]]
    if not failed:
        return EXIT_OK
    raised = [f for m in ours for f in m["failed"] if f.get("status") == "error"]
    raised += [e for e in scaling if e["status"] == "error"]
    what = "raised an error" if raised else "failed"
    print(
        f"serpentail bench: serpentail {what} on some cases ({'; '.join(failed)})"
        + ("; rerun with --debug for the traceback" if raised else ""),
        file=sys.stderr,
    )
    return EXIT_CODES["internal" if raised else "solver"]
