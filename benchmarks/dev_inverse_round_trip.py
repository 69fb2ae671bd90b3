"""Round trips of the inverse on the general suite's designs: forward, then inverse.

    python benchmarks/dev_inverse_round_trip.py [--cases 40] [--max-joints 64]

For every case of :func:`serpentail.bench.general.general_cases` (seeded random designs
of 1-4 segments and their commands, then the paper's long tails) up to ``--max-joints``
joints: a cold forward solve of the case's command, then a cold ``solve_inverse`` at the
tip and at the COM it reached. Those targets are held by construction, so every answer
should be ``ok``; each ``ok`` answer is also re-verified here (a solve of its commands
from its equilibrium returns it, stable, at the target). Prints the count of each
status, the total time, and every target not reached with its design's size, the
nearest point found and the time it took.
"""

from __future__ import annotations

import argparse
import collections
import time

import numpy as np

import serpentail as st
from serpentail.bench.general import general_cases


def main() -> None:
    """Run the round trips and print the summary (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40, help="random designs")
    parser.add_argument("--max-joints", type=int, default=64)
    args = parser.parse_args()
    counts: collections.Counter = collections.Counter()
    missed = []
    start = time.perf_counter()
    for case in general_cases(args.cases):
        d = case.design
        if d.n_joints > args.max_joints:
            continue
        eq = st.solve_statics(d, case.lengths_m)
        if not (eq.success and eq.stable):
            counts["forward solve failed"] += 1
            continue
        for kind, value in (("tip", eq.tip_position_m), ("com", eq.com_m)):
            t0 = time.perf_counter()
            inv = st.solve_inverse(d, **{f"{kind}_m": value})
            seconds = time.perf_counter() - t0
            counts[f"{kind} {inv.status}"] += 1
            if inv.status == "ok":
                again = st.solve_statics(d, inv.commanded_lengths_m, initial=inv.equilibrium)
                held = again.success and again.stable
                held = held and np.max(np.abs(again.q - inv.equilibrium.q)) <= 1e-8
                if not (held and inv.error_m <= inv.tolerance_m):
                    counts[f"{kind} ok but not verified"] += 1
            else:
                missed.append(
                    f"  {case.name}, {kind}: {d.n_segments} segments, {d.n_joints} joints, "
                    f"{d.n_cables} cables: {inv.status}, nearest found "
                    f"{inv.error_m * 1e3:.3g} mm away ({seconds:.2f} s)"
                )
    print(dict(sorted(counts.items())), f"({time.perf_counter() - start:.1f} s)")
    print("\n".join(missed))


if __name__ == "__main__":
    main()
