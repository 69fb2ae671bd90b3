"""Start-up times of this checkout against an earlier revision, interleaved in one run.

    python benchmarks/dev_startup_compare.py 983bce6 [--runs 5]

Exports the revision with ``git archive`` into a temporary folder, runs its
``serpentail solve --json`` once untimed (which compiles and caches its kernels, about a
minute), then times, for each of the three start-up commands of ``serpentail bench``, one
fresh process of the revision and one of this checkout in turn, ``--runs`` times, and
prints the medians side by side.  Both trees run with this interpreter and its packages,
as ``python -m serpentail.cli`` with ``PYTHONPATH`` set to the tree's ``src``, so the
only difference is the package's own code.  Interleaving makes both columns see the same
machine load.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

from dev_machine import _git

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = (
    ('python -c "import serpentail"', ["-c", "import serpentail"], 0.4),
    ("serpentail --help", ["-m", "serpentail.cli", "--help"], 0.3),
    ("serpentail solve --json", ["-m", "serpentail.cli", "solve", "--json"], 0.5),
)


def head_revision() -> str:
    """Return this checkout's short commit hash (``"HEAD"`` when git cannot say)."""
    return (_git("rev-parse", "--short", "HEAD") or "HEAD").strip()


def export(revision: str, folder: Path) -> Path:
    archive = folder / "tree.tar"
    with archive.open("wb") as out:
        subprocess.run(["git", "archive", revision], cwd=ROOT, stdout=out, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(folder / "tree", filter="data")
    return folder / "tree" / "src"


def run_once(src: Path, args: list[str]) -> float:
    env = dict(os.environ, PYTHONPATH=str(src))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, *args], env=env, capture_output=True, cwd=src)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args)} in {src} failed: {proc.stderr.decode()[-500:]}")
    return elapsed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier revision, e.g. 983bce6")
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    head = head_revision()
    with tempfile.TemporaryDirectory() as tmp:
        old = export(args.revision, Path(tmp))
        new = ROOT / "src"
        print(f"compiling the kernels of {args.revision} (untimed) ...", file=sys.stderr)
        for src in (old, new):
            run_once(src, ["-m", "serpentail.cli", "solve", "--json"])
        rows = []
        for label, argv, target in COMMANDS:
            times = {"old": [], "new": []}
            for _ in range(args.runs):
                times["old"].append(run_once(old, argv))
                times["new"].append(run_once(new, argv))
            rows.append((label, target, statistics.median(times["old"]), times["new"]))
    load = os.getloadavg()[0]
    print(f"start-up, median of {args.runs} fresh processes, interleaved, load {load:.2f}")
    print(f"| command | target | {args.revision} | {head} (this checkout) |")
    print("|---|---:|---:|---:|")
    for label, target, old_s, new_times in rows:
        print(f"| `{label}` | {target} s | {old_s:.3f} s | {statistics.median(new_times):.3f} s |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
