"""Solve speed of this checkout against an earlier revision, interleaved in one run.

    python benchmarks/dev_speed_compare.py 983bce6 [--runs 6]

Exports the revision with ``git archive``, then runs, ``--runs`` times and alternating
between the two trees, one fresh process per tree that times through the public API only
(so that any revision can be measured): cold ``solve_statics`` on the 34 steps of the
Section 5 studies (15 repeats each, after one untimed pass), the warm loop
``solve_statics(..., initial=eq)`` over the parallel sweep 0 -> 30 deg in 0.1 deg steps,
and ``sweep()`` over the same steps.  Prints the median over the processes of each
process's median, and the spread.  On a shared machine single runs move by tens of
percent; the interleaving makes both columns see the same load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from dev_startup_compare import ROOT, export

#: Runs in the fresh process; prints one JSON line of medians [ms].
PROBE = r"""
import json, statistics, time
import numpy as np
import serpentail as st
from serpentail.studies import STUDY_NAMES, paper_study
cases = []
for name in STUDY_NAMES:
    s = paper_study(name)
    cases += list(zip(s.designs, s.lengths_m))
for d, L in cases:
    st.solve_statics(d, L)
cold = []
for _ in range(15):
    for d, L in cases:
        t = time.perf_counter(); st.solve_statics(d, L); cold.append(time.perf_counter() - t)
d = st.TailDesign.paper()
bend = np.linspace(0.0, 30.0, 301)
lengths = [st.cable_lengths(d, st.uniform_bend(d, [b, b], [0, 0])) for b in bend]
eq = st.solve_statics(d, lengths[0])
warm = []
for L in lengths:
    t = time.perf_counter()
    eq = st.solve_statics(d, L, initial=eq)
    warm.append(time.perf_counter() - t)
st.sweep(d, lengths[:3])
t = time.perf_counter(); st.sweep(d, lengths); per_step = (time.perf_counter() - t) / len(lengths)
print(json.dumps({"cold_ms": 1e3 * statistics.median(cold),
                  "warm_loop_ms": 1e3 * statistics.median(warm),
                  "sweep_step_ms": 1e3 * per_step}))
"""


def probe(src: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, cwd=src
    )
    if proc.returncode != 0:
        raise SystemExit(f"probe failed in {src}: {proc.stderr[-800:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier revision, e.g. 983bce6")
    parser.add_argument("--runs", type=int, default=6)
    args = parser.parse_args()
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    ).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"old": export(args.revision, Path(tmp)), "new": ROOT / "src"}
        for src in trees.values():  # compile / load the kernel caches, untimed
            probe(src)
        results = {"old": [], "new": []}
        for _ in range(args.runs):
            for key, src in trees.items():
                results[key].append(probe(src))
    load = os.getloadavg()[0]
    print(f"solve speed, {args.runs} fresh processes per tree, interleaved, load {load:.2f}")
    print(f"| quantity | {args.revision} | {head} (this checkout) | ratio |")
    print("|---|---:|---:|---:|")
    for name in ("cold_ms", "warm_loop_ms", "sweep_step_ms"):
        old = [r[name] for r in results["old"]]
        new = [r[name] for r in results["new"]]
        mo, mn = statistics.median(old), statistics.median(new)
        spread = f"{min(old):.3f}-{max(old):.3f} / {min(new):.3f}-{max(new):.3f}"
        print(f"| {name} (range {spread}) | {mo:.4f} | {mn:.4f} | {mn / mo:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
