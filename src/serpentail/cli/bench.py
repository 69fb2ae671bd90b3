"""``serpentail bench``: speed and agreement of the statics, side by side, in one run.

Measures serpentail's cold solves on every step of the paper's Section 5 studies, warm
solves along a fine parallel sweep, a naive SLSQP baseline with finite-difference
gradients, MuJoCo settling, and cold solves of a bent and the straight command on the
paper's tail refined to 2 x 3 ... 2 x 48 subsegments; prints one table of times with
ratios to serpentail cold, the scaling with its fitted exponents, the agreement between
the methods, and the machine; with ``--profile`` also a cProfile of cold solves and the
time of every compiled kernel (docs/cli.md, docs/performance.md, benchmarks/README.md;
the measurements are in :mod:`serpentail.bench.run`)::

    serpentail bench                    # the full run, under a minute
    serpentail bench --quick            # a smoke run, seconds
    serpentail bench --json bench.json  # also every number, machine-readable
    serpentail bench --busy 2 --no-mujoco --no-baseline   # the scaling under contention

Progress lines go to stderr.  Exit codes: 0 when serpentail verified every case (the
other methods' failures are counted and reported, never an error); 3 when serpentail
itself failed a case (the tables are still printed and written); 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from ..bench.run import MAX_BUSY, BenchConfig, format_report, run_benchmark
from ..errors import CommandError
from ..fileio import write_atomic
from ._common import EXIT_CODES, EXIT_OK

NAME = "bench"
HELP = (
    "benchmark: serpentail cold and warm solves vs a naive SLSQP baseline and MuJoCo, "
    "scaling with the number of joints, and their agreement"
)
STDOUT = "-"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--quick``, ``--repeats``, ``--json``, ``--profile``, ``--no-mujoco``, ``--no-baseline``,
    ``--busy``."""
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a smoke run: 3 cases, 1 repeat, scaling 2 x 3 and 2 x 6, sweep 0 -> 2 deg",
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
    parser.add_argument(
        "--profile",
        action="store_true",
        help=(
            "also cProfile 200 cold and 200 warm solves (top 20 functions), time every "
            "compiled kernel on its own, and split the solves into kernels and Python"
        ),
    )
    parser.add_argument("--no-mujoco", action="store_true", help="skip MuJoCo settling")
    parser.add_argument(
        "--no-baseline", action="store_true", help="skip the naive SLSQP-FD baseline"
    )
    parser.add_argument(
        "--busy",
        type=int,
        default=0,
        metavar="N",
        help=(
            "run N busy-loop helper processes during the scaling section only (the scaling "
            "under CPU contention; stopped afterwards, also on Ctrl-C); default 0"
        ),
    )


def config_from_args(args) -> BenchConfig:
    """The :class:`~serpentail.bench.run.BenchConfig` of the command-line options."""
    changes: dict = {
        "mujoco": not args.no_mujoco,
        "baseline": not args.no_baseline,
        "profile": args.profile,
        "raise_errors": bool(getattr(args, "debug", False)),
    }
    busy = getattr(args, "busy", 0)
    if not 0 <= busy <= MAX_BUSY:
        raise CommandError(f"--busy = {busy}: need an integer from 0 to {MAX_BUSY}")
    changes["busy"] = busy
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


def _log(line: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {line}", file=sys.stderr, flush=True)


def run(args) -> int:
    """Run the benchmark, print the tables (or the JSON) and write ``--json FILE``."""
    config = config_from_args(args)
    report = run_benchmark(config, log=_log)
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
    _log(f"bench: done in {report['wall_s']:.1f} s")
    return _exit_code(report)


def _exit_code(report: dict) -> int:
    """0, or 3 when serpentail failed a case, or 1 when it raised (a bug), with one line."""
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
