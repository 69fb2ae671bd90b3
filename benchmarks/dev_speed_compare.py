"""Solve speed of this checkout against an earlier revision, interleaved in one run.

    python benchmarks/dev_speed_compare.py 983bce6 [--runs 4] [--cpu]

Exports the revision with ``git archive``, then runs, ``--runs`` times and alternating
between the two trees, one fresh process per tree that times through the public API only
(so that any revision can be measured): cold ``solve_statics`` per step of the 34 steps of
the Section 5 studies, the warm loop ``solve_statics(..., initial=eq)`` per step over the
parallel sweep 0 -> 30 deg in 0.1 deg steps, ``sweep()`` per step over the same steps,
and the warm chains of ``serpentail bench --suite general`` (its first 24 designs: per
solve, the median over the chains of each chain's fastest of :data:`CHAIN_REPEATS`
passes).  Each process repeats the other measurements :data:`REPEATS` times and reports
the fastest (the cost of the code, with the machine's interruptions left out); the table
gives the median over the processes and their range.  On a shared machine single runs
move by tens of percent; the interleaving makes both columns see the same load, and
``--cpu`` times with the process's CPU time, which other processes inflate less.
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

from dev_startup_compare import ROOT, export, head_revision

#: Runs in the fresh process; prints one JSON line of medians [ms].
PROBE = r"""
import json, time
import numpy as np
import serpentail as st
from serpentail.studies import STUDY_NAMES, paper_study
cases = []
for name in STUDY_NAMES:
    s = paper_study(name)
    cases += list(zip(s.designs, s.lengths_m))
d = st.TailDesign.paper()
bend = np.linspace(0.0, 30.0, 301)
lengths = [st.cable_lengths(d, st.uniform_bend(d, [b, b], [0, 0])) for b in bend]


def cold():
    t = CLOCK()
    for dd, L in cases:
        st.solve_statics(dd, L)
    return (CLOCK() - t) / len(cases)


def warm():
    eq = st.solve_statics(d, lengths[0])
    t = CLOCK()
    for L in lengths:
        eq = st.solve_statics(d, L, initial=eq)
    return (CLOCK() - t) / len(lengths)


def sweep():
    t = CLOCK()
    st.sweep(d, lengths)
    return (CLOCK() - t) / len(lengths)


def chains():
    # the general suite's warm chains (serpentail bench --suite general, its first
    # QUICK_CASES designs): per chain, the fastest of CHAIN_REPEATS passes [s a solve]
    from serpentail.bench import general as g
    rng = np.random.default_rng(g.GENERAL_SEED)
    per_chain = []
    for i in range(g.QUICK_CASES):
        case = g.random_case(rng, i)
        eq0 = st.solve_statics(case.design, case.lengths_m)
        if not (eq0.success and eq0.stable):
            continue
        step = np.sign(st.straight_cable_lengths(case.design) - case.lengths_m) * g.CHAIN_STEP_M
        best = np.inf
        for _ in range(CHAIN_REPEATS):
            prev, t = eq0, CLOCK()
            for k in range(1, g.CHAIN_STEPS + 1):
                prev = st.solve_statics(case.design, case.lengths_m + k * step, initial=prev)
            best = min(best, (CLOCK() - t) / g.CHAIN_STEPS)
        per_chain.append(best)
    return float(np.median(per_chain))


for f in (cold, warm, sweep):
    f()
print(json.dumps({"cold_ms": 1e3 * min(cold() for _ in range(REPEATS)),
                  "warm_loop_ms": 1e3 * min(warm() for _ in range(REPEATS)),
                  "sweep_step_ms": 1e3 * min(sweep() for _ in range(REPEATS)),
                  "general_chain_ms": 1e3 * chains()}))
"""


#: Repeats of each measurement inside one process; the process reports the fastest.
REPEATS = 40
#: Passes over each general-suite chain inside one process (the fastest is kept).
CHAIN_REPEATS = 5


def probe(src: Path, clock: str = "perf_counter") -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    code = PROBE.replace("CHAIN_REPEATS", str(CHAIN_REPEATS)).replace("REPEATS", str(REPEATS))
    code = code.replace("CLOCK", f"time.{clock}")
    proc = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=src
    )
    if proc.returncode != 0:
        raise SystemExit(f"probe failed in {src}: {proc.stderr[-800:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier revision, e.g. 983bce6")
    parser.add_argument("--runs", type=int, default=4)
    parser.add_argument(
        "--cpu",
        action="store_true",
        help="time with the process's CPU time (time.process_time) instead of the wall clock",
    )
    args = parser.parse_args()
    clock = "process_time" if args.cpu else "perf_counter"
    head = head_revision()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"old": export(args.revision, Path(tmp)), "new": ROOT / "src"}
        for src in trees.values():  # compile / load the kernel caches, untimed
            probe(src)
        results = {"old": [], "new": []}
        for _ in range(args.runs):
            for key, src in trees.items():
                results[key].append(probe(src, clock))
    load = os.getloadavg()[0]
    print(
        f"solve speed ({'CPU time' if args.cpu else 'wall clock'}), fastest of {REPEATS} in "
        f"each of {args.runs} fresh processes per tree, interleaved, load {load:.2f}"
    )
    print(f"| quantity | {args.revision} | {head} (this checkout) | ratio |")
    print("|---|---:|---:|---:|")
    for name in ("cold_ms", "warm_loop_ms", "sweep_step_ms", "general_chain_ms"):
        old = [r[name] for r in results["old"]]
        new = [r[name] for r in results["new"]]
        mo, mn = statistics.median(old), statistics.median(new)
        spread = f"{min(old):.3f}-{max(old):.3f} / {min(new):.3f}-{max(new):.3f}"
        print(f"| {name} (range {spread}) | {mo:.4f} | {mn:.4f} | {mn / mo:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
