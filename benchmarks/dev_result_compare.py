"""The answers of this checkout against an earlier revision's, number by number.

    python benchmarks/dev_result_compare.py main

Exports the revision with ``git archive`` and runs, in one fresh process per tree,
``to_dict()`` of every result of: ``sweep()`` over the parallel sweep 0 -> 30 deg in
0.1 deg steps, the warm loop ``solve_statics(..., initial=eq)`` over the same steps, and
the warm chains of ``serpentail bench --suite general`` (its first 24 designs, each cold
answer and its 20 warm steps).  Prints how many numbers differ and, per field, the
largest difference relative to ``max(1, |value|)``; any other difference (a key, a
string, a count) is printed as such.  A speed-up that should not change the answers
should print no differences, or only round-off with a reason.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from dev_startup_compare import ROOT, export, head_revision

#: Runs in the fresh process; prints the results' dicts as one JSON line.
PROBE = r"""
import json
import numpy as np
import serpentail as st
from serpentail.bench import general as g
d = st.TailDesign.paper()
lengths = [st.cable_lengths(d, st.uniform_bend(d, [b, b], [0, 0]))
           for b in np.linspace(0.0, 30.0, 301)]
out = {"sweep": [r.to_dict() for r in st.sweep(d, lengths, progress=False).results]}
eq, loop = None, []
for L in lengths:
    eq = st.solve_statics(d, L, initial=eq)
    loop.append(eq.to_dict())
out["loop"] = loop
rng = np.random.default_rng(g.GENERAL_SEED)
chains = []
for i in range(g.QUICK_CASES):
    case = g.random_case(rng, i)
    prev = st.solve_statics(case.design, case.lengths_m)
    chain = [prev.to_dict()]
    if prev.success and prev.stable:
        step = np.sign(st.straight_cable_lengths(case.design) - case.lengths_m) * g.CHAIN_STEP_M
        for k in range(1, g.CHAIN_STEPS + 1):
            prev = st.solve_statics(case.design, case.lengths_m + k * step, initial=prev)
            chain.append(prev.to_dict())
    chains.append(chain)
out["general"] = chains
print(json.dumps(out))
"""


def probe(src: Path) -> dict:
    proc = subprocess.run(
        [sys.executable, "-c", PROBE],
        env={**os.environ, "PYTHONPATH": str(src)},
        capture_output=True,
        text=True,
        cwd=src,
    )
    if proc.returncode != 0:
        raise SystemExit(f"probe failed in {src}: {proc.stderr[-800:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def compare(old, new, path: tuple, worst: dict, counts: list, other: list) -> None:
    """Walk two JSON values side by side; record float differences and anything else."""
    if isinstance(old, dict) and isinstance(new, dict):
        if old.keys() != new.keys():
            other.append(f"{'/'.join(map(str, path))}: keys {sorted(old.keys() ^ new.keys())}")
        for key in old.keys() & new.keys():
            compare(old[key], new[key], (*path, key), worst, counts, other)
    elif isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            other.append(f"{'/'.join(map(str, path))}: {len(old)} vs {len(new)} entries")
        for a, b in zip(old, new, strict=False):
            compare(a, b, path, worst, counts, other)
    elif isinstance(old, float) and isinstance(new, float):
        counts[0] += 1
        if old != new:
            counts[1] += 1
            field = next((p for p in reversed(path) if isinstance(p, str)), "?")
            rel = abs(old - new) / max(1.0, abs(old), abs(new))
            worst[field] = max(worst.get(field, 0.0), rel)
    elif old != new:
        other.append(f"{'/'.join(map(str, path))}: {old!r} vs {new!r}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier revision, e.g. main")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        old = probe(export(args.revision, Path(tmp)))
        new = probe(ROOT / "src")
    worst: dict[str, float] = {}
    counts, other = [0, 0], []
    compare(old, new, (), worst, counts, other)
    n_results = len(new["sweep"]) + len(new["loop"]) + sum(len(c) for c in new["general"])
    print(f"{args.revision} vs {head_revision()} (this checkout): {n_results} results, "
          f"{counts[1]} of {counts[0]} numbers differ")  # fmt: skip
    for field, rel in sorted(worst.items(), key=lambda kv: -kv[1]):
        print(f"  {field}: largest difference {rel:.2g} relative to max(1, |value|)")
    for line in other[:20]:
        print(f"  {line}")
    if len(other) > 20:
        print(f"  ... and {len(other) - 20} more")
    return 0


if __name__ == "__main__":
    sys.exit(main())
