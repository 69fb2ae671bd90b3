"""How many held workspace points does a cold ``solve_inverse`` reach?

Every point of ``st.workspace`` is held by construction (a forward solve of a sampled
command, certified stable), so a correct inverse reports none of them unreachable. This
script samples a workspace with a seed other than the atlas's (seed 0), solves a cold
inverse at about ``--points`` of its points, and prints each one reported otherwise.

    python benchmarks/dev_held_reach.py --kind com --samples 1024 --seed 5
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import serpentail as st


def main() -> None:
    """Parse the arguments, solve, print the count."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", choices=("tip", "com"), default="com")
    parser.add_argument("--samples", type=int, default=1024)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--points", type=int, default=60)
    args = parser.parse_args()
    design = st.TailDesign.paper()
    ws = st.workspace(design, kind=args.kind, samples=args.samples, seed=args.seed, progress=False)
    key = "com_m" if args.kind == "com" else "tip_m"
    chosen = ws.points_m[:: max(1, len(ws.points_m) // args.points)]
    missed = 0
    start = time.perf_counter()
    for point in chosen:
        inv = st.solve_inverse(design, **{key: point})
        if inv.status != "ok":
            missed += 1
            print(
                f"  {np.round(point * 1e3, 2)} mm: {inv.status}, "
                f"nearest found {inv.error_m * 1e3:.3f} mm away"
            )
    seconds = time.perf_counter() - start
    print(
        f"{args.kind}, workspace seed {args.seed}: {len(chosen)} held points, "
        f"{missed} not reached ({seconds:.1f} s)"
    )


if __name__ == "__main__":
    main()
