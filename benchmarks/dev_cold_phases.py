"""Each cold phase alone over the general suite: how often it converges, and its time.

    python benchmarks/dev_cold_phases.py [--cases 120] [--max-joints N] [--phases NAME ...]

For every case of :func:`serpentail.bench.general.general_cases` (the seeded random
designs and the paper's long tails; with ``--max-joints``, only the random designs of at
most that many joints), each phase named (default: ``"interior point"``,
``"Newton from the start"``, ``"continuation"``) runs alone from the cold start (the
uniform-bend configuration), as :func:`serpentail.statics.phases.run_phase` runs it,
inside the solver's BLAS limit, after one untimed pass over every case that loads the
compiled kernels.  A converged candidate counts only if the self-check certifies it as a
stable equilibrium (:func:`serpentail.statics.active_set.build_equilibrium`).  Printed
per phase: the cases certified, the median wall time of those and of the failed
attempts, and the total.  This is what docs/model.md's account of why a cold solve tries
the interior-point method first rests on.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from serpentail.bench.general import FULL_CASES, general_cases
from serpentail.kernels import blas_threads_for
from serpentail.statics.active_set import build_equilibrium
from serpentail.statics.equilibrium import Tolerances
from serpentail.statics.phases import Kind, run_phase
from serpentail.statics.start import Start, uniform_bend_start

PHASES = ("interior point", "Newton from the start", "continuation")


def _run(name, case, tol):
    """Return ``(certified, wall ms)`` of one phase on one case."""
    lengths = np.ascontiguousarray(case.lengths_m, dtype=float)
    start = Start(uniform_bend_start(case.design, lengths), cold=True)
    with blas_threads_for(case.design.n_joints):
        t0 = time.perf_counter()
        outcome = run_phase(name, case.design, lengths, start, tol)
        ms = (time.perf_counter() - t0) * 1e3
    if outcome.kind is not Kind.CONVERGED:
        return False, ms
    eq, _ = build_equilibrium(case.design, lengths, outcome.candidate, tol, 0, name)
    return bool(eq.success and eq.stable), ms


def main() -> None:
    """Run every phase on every case and print the summary (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=FULL_CASES, help="random designs")
    parser.add_argument("--phases", nargs="+", default=list(PHASES), help="phase names")
    parser.add_argument("--max-joints", type=int, default=None, help="random designs only")
    args = parser.parse_args()
    cases = general_cases(args.cases)
    if args.max_joints is not None:
        cases = [
            c for c in cases if c.name.startswith("random") and c.design.n_joints <= args.max_joints
        ]
    tol = Tolerances()
    for name in args.phases:
        for case in cases:  # load the compiled kernels
            _run(name, case, tol)
    for name in args.phases:
        rows = [_run(name, case, tol) for case in cases]
        ok = [ms for good, ms in rows if good]
        bad = [ms for good, ms in rows if not good]
        med = lambda x: f"{np.median(x):.3g}" if x else "-"  # noqa: E731
        print(
            f"{name:22s} certified {len(ok):3d} of {len(rows)}; median ms: certified "
            f"{med(ok)}, failed {med(bad)}; total {sum(ok) + sum(bad):.0f} ms"
        )


if __name__ == "__main__":
    main()
