"""Process CPU time of cold solves over the general suite's cases, case by case.

    python benchmarks/dev_general_cpu.py [--cases 120] [--seed S] [--json FILE]

``serpentail bench --suite general`` reports wall-clock times, which a shared machine
inflates; this script times the same cold solves (:func:`serpentail.bench.general.
general_cases`: the seeded random designs and the paper's long tails) with
``time.process_time`` after one untimed solve that loads the compiled kernels, and prints
the median, 90th and 99th percentiles, the largest time, the count above 1 ms, the total
and the routes (the phase that found each answer), and the cases that are neither
solved (a certified stable equilibrium) nor infeasible.  ``--seed`` draws other random
designs than the suite's (the long tails stay).  ``--json`` writes every case (name,
joints, CPU ms, success, route, energy), so that two revisions can be compared answer by
answer.
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import numpy as np

from serpentail.bench.general import FULL_CASES, GENERAL_SEED, general_cases, route_of
from serpentail.statics.solver import solve_statics


def main() -> None:
    """Time the cold solves and print the summary (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=FULL_CASES, help="random designs")
    parser.add_argument("--json", default=None, help="write every case to this file")
    parser.add_argument("--seed", type=int, default=GENERAL_SEED, help="of the random designs")
    args = parser.parse_args()
    cases = general_cases(args.cases, seed=args.seed)
    solve_statics(cases[0].design, cases[0].lengths_m)  # load the compiled kernels
    rows = []
    for case in cases:
        t0 = time.process_time()
        eq = solve_statics(case.design, case.lengths_m)
        cpu_ms = (time.process_time() - t0) * 1e3
        rows.append(
            {
                "case": case.name,
                "joints": case.design.n_joints,
                "cpu_ms": cpu_ms,
                "success": bool(eq.success and eq.stable),
                "status": eq.status,
                "route": route_of(eq.message),
                "energy_J": float(eq.energy_J),
            }
        )
    t = np.array([r["cpu_ms"] for r in rows])
    print(
        f"{len(t)} cold solves, CPU ms: median {np.median(t):.2f}, p90 "
        f"{np.percentile(t, 90):.1f}, p99 {np.percentile(t, 99):.1f}, max {t.max():.1f}; "
        f"{int((t > 1).sum())} above 1 ms; total {t.sum() / 1e3:.1f} s"
    )
    print("routes:", dict(collections.Counter(r["route"] for r in rows)))
    unsolved = [r["case"] for r in rows if not r["success"] and r["status"] != "infeasible"]
    infeasible = sum(r["status"] == "infeasible" for r in rows)
    print(f"infeasible: {infeasible}; neither solved nor infeasible: {unsolved}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
