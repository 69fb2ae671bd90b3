"""``python benchmarks/run.py [options]``: ``serpentail bench`` with a developer's instruments.

Takes every option of ``serpentail bench`` (``--quick``, ``--repeats R``, ``--json FILE``,
``--no-mujoco``, ``--no-baseline``, ``--debug``) and prints the same sections, plus:

- ``--busy N``: N busy-loop helper processes during the scaling section only, the
  scaling under CPU contention (``dev_contention.py``);
- ``--profile``: a cProfile of cold solves, every compiled kernel timed on its own and
  the Python layer's share of a cold and a warm solve (``dev_profile.py``);
- always: the detailed machine, git commit and BLAS libraries (``dev_machine.py``).

These live here, in the repository, not in the installed package.  Runs from a checkout
without installing: when serpentail is not importable, the checkout's ``src/`` is put on
the path first.  See README.md here and docs/performance.md.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
import time
from pathlib import Path

try:
    import serpentail  # noqa: F401
except ImportError:  # a checkout that is not installed
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from dev_contention import BusyLoops, busy_line, check_busy
from dev_machine import machine_details, machine_lines
from dev_profile import format_profile, profile_report

from serpentail.bench import report as rep
from serpentail.bench.cases import section5_cases
from serpentail.bench.run import run_benchmark
from serpentail.cli import bench as cli_bench
from serpentail.cli._common import EXIT_CODES, EXIT_INPUT
from serpentail.errors import SerpentailError

PROG = "python benchmarks/run.py"
DESCRIPTION = (
    "serpentail bench with a developer's instruments: every option of serpentail bench, "
    "plus --profile (where the time goes) and --busy N (the scaling under CPU contention)"
)


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (and exit code 2)."""

    def error(self, message: str):
        print(f"{PROG}: {message}", file=sys.stderr)
        raise SystemExit(EXIT_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description=DESCRIPTION)
    cli_bench.add_common_arguments(parser)
    parser.add_argument(
        "--profile",
        action="store_true",
        help=(
            "also cProfile 200 cold and 200 warm solves (top 20 functions), time every "
            "compiled kernel on its own, and split the solves into kernels and Python"
        ),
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
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    return parser


def format_dev_report(report: dict) -> str:
    """The tables of ``serpentail bench`` with the developer's sections added."""
    cfg = report["config"]
    title = PROG + (" --quick" if cfg.get("quick") else "")
    title += f" --busy {cfg['busy']}" if cfg.get("busy") else ""
    title += " --profile" if cfg.get("profile") else ""
    busy = textwrap.fill(busy_line(report.get("busy") or {}), width=100)
    out = rep.format_header(report, title) + rep.format_methods(report)
    out += rep.format_startup(report) + rep.format_scaling(report, [busy])
    out += rep.format_agreement(report) + rep.format_failures(report)
    out += format_profile(report)
    out += rep.format_machine(report, machine_lines(report))
    return "\n".join(out)


def run(args) -> int:
    """Run the benchmark with the developer's instruments; print and write the report."""
    t0 = time.perf_counter()
    n_busy = check_busy(args.busy)
    config = cli_bench.config_from_args(args)
    busy = BusyLoops(n_busy)
    if n_busy:
        cli_bench.log(f"bench: {n_busy} busy-loop process(es) will run during the scaling")
    report = run_benchmark(config, log=cli_bench.log, scaling_context=busy)
    n_solves = 10 if config.quick else 200
    report["config"].update(busy=n_busy, profile=args.profile, profile_solves=n_solves)
    report["busy"] = busy.summary()
    report["scaling"]["busy"] = n_busy
    if n_busy:
        shares = ", ".join("-" if x is None else f"{x:.2f}" for x in report["busy"]["core_share"])
        cli_bench.log(f"  busy-loop processes stopped (cores used: {shares})")
    report["machine"].update(machine_details())
    report["profile"] = report["kernel_breakdown"] = None
    if args.profile:
        cases = section5_cases(config.quick)
        prof = profile_report(cases, n_solves, config.quick, cli_bench.log)
        report["profile"] = prof.pop("text")
        report["kernel_breakdown"] = prof
    report["wall_s"] = time.perf_counter() - t0
    return cli_bench.write_report(report, args, format_dev_report)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return run(args)
    except SerpentailError as exc:
        if args.debug:
            raise
        print(f"{PROG}: {exc}", file=sys.stderr)
        return EXIT_CODES.get(exc.kind, EXIT_INPUT)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return EXIT_CODES["interrupted"]


if __name__ == "__main__":
    sys.exit(main())
