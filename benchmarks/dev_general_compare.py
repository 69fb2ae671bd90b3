"""Compare two revisions' cold solves of the general suite, from dev_general_cpu.py's files.

    python benchmarks/dev_general_compare.py BEFORE.json[,BEFORE2.json] AFTER.json[,...]

Each argument is one revision: one or more ``python benchmarks/dev_general_cpu.py --json
FILE`` outputs of it, comma-separated (interleaved runs; each case's CPU time is the
least over them, the run least disturbed by the machine's other load).  Prints, for
both, the median, 90th and 99th percentiles and the total of the CPU times over all
cases, by the route of the first revision's answers (so that the same cases are
compared), by joint band and for each of the paper's long tails, and then every case
whose route or energy (1e-9 relative) differs between the two.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from serpentail.bench.general import JOINT_BINS, joint_band

#: Relative energy difference below which two answers count as the same.
SAME_REL = 1e-9


def _load(spec: str) -> dict:
    runs = [{r["case"]: r for r in json.load(open(f))} for f in spec.split(",")]
    out = {}
    for case, row in runs[0].items():
        out[case] = dict(row, cpu_ms=min(run[case]["cpu_ms"] for run in runs))
    return out


def _stats(t) -> str:
    t = np.asarray(t)
    return (
        f"{np.median(t):8.2f} {np.percentile(t, 90):8.1f} {np.percentile(t, 99):8.1f} "
        f"{t.sum() / 1e3:7.2f}"
    )


def main() -> None:
    """Print the comparison (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before")
    parser.add_argument("after")
    args = parser.parse_args()
    a, b = _load(args.before), _load(args.after)
    groups = {"all": list(a)}
    for case, row in a.items():
        groups.setdefault(f"route {row['route']}", []).append(case)
    bands = [joint_band(hi) for hi in JOINT_BINS] + [joint_band(JOINT_BINS[-1] + 1)]
    for band in bands:
        cases = [c for c, row in a.items() if joint_band(row["joints"]) == band]
        if cases:
            groups[f"joints {band}"] = cases
    for case in a:
        if case.startswith("paper"):
            groups[case] = [case]
    head = "median ms    p90 ms   p99 ms  total s"
    print(f"{'cases':34s} {'n':>4s} | before: {head} | after: {head}")
    for name, cases in groups.items():
        ta = [a[c]["cpu_ms"] for c in cases]
        tb = [b[c]["cpu_ms"] for c in cases]
        print(f"{name:34s} {len(cases):4d} |         {_stats(ta)} |        {_stats(tb)}")
    print("answers that differ (route, or energy beyond 1e-9 relative):")
    n = 0
    for case in a:
        ra, rb = a[case], b[case]
        rel = abs(ra["energy_J"] - rb["energy_J"]) / max(1.0, abs(ra["energy_J"]))
        if ra["route"] != rb["route"] or rel > SAME_REL or ra["success"] != rb["success"]:
            n += 1
            print(
                f"  {case}: {ra['route']} {ra['energy_J']:.9f} J -> {rb['route']} "
                f"{rb['energy_J']:.9f} J"
            )
    print(f"  {n} of {len(a)}")


if __name__ == "__main__":
    main()
