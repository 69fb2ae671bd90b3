"""The quasi-static reference of the general suite's continuation cases, against cold answers.

    python benchmarks/dev_continuation_reference.py [--step 1/256] [--json OUT] FILE ...

The continuation (:mod:`serpentail.statics.continuation`) stands for the quasi-static
history of a tail released under gravity with its cables paid out, then commanded by
reeling them in (docs/model.md, "Which equilibrium a cold solve returns").  Its
step-size control only chooses where the path is sampled; with steps short enough the
samples follow the history itself.  This script follows the path of every case whose
answer in the first ``FILE`` came from the continuation in fixed steps of ``--step``
(no predictor, no doubling, a step halved up to four times before it is retried; the
same Newton steps and events), and prints for each
``FILE`` (written by ``python benchmarks/dev_general_cpu.py --json FILE``, on any
revision) how many of those answers have the reference's energy (1e-7 relative: the
Newton tolerance; two different equilibria of the suite differ by 1e-3 or more), and
the cases that do not.
"""

from __future__ import annotations

import argparse
import json
import time
from fractions import Fraction

import numpy as np

from serpentail.bench.general import FULL_CASES, general_cases
from serpentail.kernels import LAPACK_MIN_SIZE, blas_threads_for, kernel_params
from serpentail.kernels.energy import ENERGY, evaluate_kernel
from serpentail.statics import continuation as cont
from serpentail.statics.equilibrium import Tolerances

#: Relative energy difference within which an answer is the reference's equilibrium.
SAME_REL = 1e-7


def reference_energy(design, lcmd, step: float) -> float | None:
    """Return the energy [J] at the end of the path followed in fixed steps, or None."""
    # (getattr: the last two do not exist on revisions from before the predictor)
    names = (
        "FIRST_STEP",
        "LARGEST_STEP",
        "RETRY_STEP",
        "PREDICTED_MOVE",
        "NO_GROWTH_AFTER_REJECTION",
    )
    saved = {k: getattr(cont, k, None) for k in names}
    try:
        cont.FIRST_STEP = cont.LARGEST_STEP = step
        cont.RETRY_STEP = min(cont.FOLD_STEP, step / 16)  # four halvings before a retry
        cont.PREDICTED_MOVE, cont.NO_GROWTH_AFTER_REJECTION = 0.0, False
        path = cont.continuation(design, lcmd, Tolerances(), max_steps=int(40 / step))
    finally:
        for k, v in saved.items():
            setattr(cont, k, v)
    if path.candidate is None:
        return None
    return float(evaluate_kernel(path.q, kernel_params(design), ENERGY).energy_J)


def main() -> None:
    """Follow the reference paths and compare (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", help="dev_general_cpu.py --json outputs")
    parser.add_argument("--step", default="1/256", help="fixed path step (a fraction)")
    parser.add_argument("--cases", type=int, default=FULL_CASES, help="random designs")
    parser.add_argument("--json", default=None, help="write the reference energies here")
    args = parser.parse_args()
    step = float(Fraction(args.step))
    answers = [{r["case"]: r for r in json.load(open(f))} for f in args.files]
    cases = [c for c in general_cases(args.cases) if answers[0][c.name]["route"] == "continuation"]
    reference = {}
    t0 = time.process_time()
    with blas_threads_for(LAPACK_MIN_SIZE + 1):
        for case in cases:
            lcmd = np.ascontiguousarray(case.lengths_m, dtype=float)
            reference[case.name] = reference_energy(case.design, lcmd, step)
    print(
        f"{len(cases)} continuation cases of {args.files[0]}, followed in steps of "
        f"{args.step} ({time.process_time() - t0:.0f} s CPU)"
    )
    for name, rows in zip(args.files, answers, strict=True):
        off = []
        for case, ref in reference.items():
            e = rows[case]["energy_J"]
            if ref is None or abs(e - ref) > SAME_REL * max(1.0, abs(ref)):
                off.append((case, rows[case]["route"], e, ref))
        print(f"  {name}: {len(reference) - len(off)} of {len(reference)} at the reference")
        for case, route, e, ref in off:
            print(
                f"    {case}: {route} {e:.6f} J, reference {ref if ref is None else f'{ref:.6f}'} J"
            )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(reference, f, indent=1)


if __name__ == "__main__":
    main()
