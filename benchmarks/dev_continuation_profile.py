"""Where the CPU time of cold solves that need the continuation goes, case by case.

    python benchmarks/dev_continuation_profile.py [--cases 120] [--json FILE]

For every case of the general suite (:func:`serpentail.bench.general.general_cases`) whose
cold solve is answered by the continuation, this script times (``time.process_time``,
after one untimed solve that loads the compiled kernels, with BLAS held to one thread
as in the solver):

* the whole cold solve (:func:`serpentail.solve_statics`);
* the phase ``"Newton from the start"`` alone, which fails for these cases before the
  continuation runs (its active-set loop runs to a Newton failure or to its cap);
* the continuation alone (:func:`serpentail.statics.continuation.continuation`);

and replays the continuation's plain steps in Python with the compiled step kernel
(:func:`serpentail.kernels.continuation.continuation_step_kernel`, the same arithmetic,
predictor and step-size control as the compiled loop, so the same path until the first
retry),
recording every step: its length, whether it was accepted, its Newton iterations, the
active-set events it crossed (cables taut / slack, joints on / off a stop) and its CPU
time.  It prints one line per case and a summary by joint band: the share of the solve
spent in the failed Newton attempts and in the continuation, steps accepted and
rejected, Newton iterations per accepted step, and CPU microseconds per Newton
iteration (the per-step cost against the joint count).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from serpentail.bench.general import FULL_CASES, general_cases, joint_band, route_of
from serpentail.kernels import LAPACK_MIN_SIZE, blas_threads_for, kernel_params
from serpentail.kernels.continuation import continuation_step_kernel
from serpentail.model.cables import straight_cable_lengths
from serpentail.statics import continuation as cont
from serpentail.statics.active_set import default_max_changes
from serpentail.statics.equilibrium import Tolerances
from serpentail.statics.phases import run_phase
from serpentail.statics.solver import solve_statics
from serpentail.statics.start import start_from


def _cpu(fn, *args):
    t0 = time.process_time()
    out = fn(*args)
    return out, (time.process_time() - t0) * 1e3


def replay_steps(design, lcmd, tol):
    """Replay the continuation's plain steps (until the first retry) and record each one."""
    params = kernel_params(design)
    slack = np.maximum(straight_cable_lengths(design), lcmd) + cont.SLACK_M
    n_j, n_c = design.n_joints, design.n_cables
    q, active = np.zeros(n_j), np.zeros(n_c, dtype=np.bool_)
    stops = np.zeros(n_j, dtype=np.int64)
    max_changes = default_max_changes(n_c, n_j)
    s, ds, steps = 0.0, cont.FIRST_STEP, []
    # (getattr: the script also replays trees from before the predictor, for comparison)
    q_prev, s_prev, predict = q.copy(), -1.0, getattr(cont, "PREDICTED_MOVE", 0.0)
    no_growth = getattr(cont, "NO_GROWTH_AFTER_REJECTION", False)
    halved = False
    while s < 1.0 and len(steps) < cont.MAX_STEPS and ds >= cont.MIN_STEP:
        s_next = min(1.0, s + ds)
        g, lengths = cont._problem_at(design.gravity_m_s2, slack, lcmd, s_next)
        q_start = q.copy()
        if predict > 0 and s_prev >= 0 and (s_prev >= 0.5 or s_next <= 0.5):
            q_start += (s_next - s) / (s - s_prev) * (q - q_prev)
        t0 = time.process_time()
        res = continuation_step_kernel(
            q_start,
            active.copy(),
            stops.copy(),
            lengths,
            params._replace(gravity_m_s2=g),
            tol.equilibrium_Nm,
            tol.length_m,
            tol.multiplier,
            tol.limit_rad,
            max_changes,
            cont.STEP_NEWTON_ITERATIONS,
            cont.STEP_TOTAL_ITERATIONS,
        )
        cpu_us = (time.process_time() - t0) * 1e6
        jump = float(np.max(np.abs(res.q - q))) if n_j else 0.0
        row = {"s": s_next, "ds": ds, "ok": bool(res.ok), "nit": int(res.nit), "cpu_us": cpu_us}
        if not res.ok and ds <= cont.RETRY_STEP:
            row["accepted"] = False
            row["retry"] = True
            steps.append(row)
            break
        accepted = bool(res.ok) and (jump <= cont.MAX_STEP_RAD or ds <= cont.FOLD_STEP)
        row["accepted"] = accepted
        if accepted:
            row["events"] = int(np.sum(res.active != active) + np.sum(res.stop_sign != stops))
            row["snap"] = jump > cont.MAX_STEP_RAD
            taken = s_next - s
            q_prev, s_prev = (q, s) if jump <= cont.MAX_STEP_RAD else (q, -1.0)
            q, active, stops = res.q.copy(), res.active.copy(), res.stop_sign.copy()
            s = s_next
            if res.nit <= cont.EASY_ITERATIONS and not (halved and no_growth):
                ds = min(2.0 * ds, cont.LARGEST_STEP)
            halved = False
            if predict > 0 and 0 < jump <= cont.MAX_STEP_RAD:
                ds = min(ds, max(predict * cont.MAX_STEP_RAD * taken / jump, cont.RETRY_STEP))
        else:
            ds *= 0.5
            halved = True
        steps.append(row)
    return steps


def profile_case(case, tol):
    """Return the profile of one case (None if its cold solve is not the continuation's)."""
    design, lcmd = case.design, np.ascontiguousarray(case.lengths_m, dtype=float)
    eq, total_ms = _cpu(solve_statics, design, lcmd)
    if route_of(eq.message) != "continuation":
        return None
    start = start_from(design, lcmd, None)
    _, newton_ms = _cpu(run_phase, "Newton from the start", design, lcmd, start, tol)
    path, cont_ms = _cpu(cont.continuation, design, lcmd, tol)
    steps = replay_steps(design, lcmd, tol)
    acc = [r for r in steps if r["accepted"]]
    return {
        "case": case.name,
        "joints": design.n_joints,
        "total_ms": total_ms,
        "newton_ms": newton_ms,
        "continuation_ms": cont_ms,
        "steps": path.steps,
        "snap_throughs": len(path.snap_throughs),
        "replayed_steps": len(steps),
        "accepted": len(acc),
        "rejected": len(steps) - len(acc),
        "retried": any(r.get("retry") for r in steps),
        "nit_accepted": sum(r["nit"] for r in acc),
        "nit_rejected": sum(r["nit"] for r in steps if not r["accepted"]),
        "events": sum(r.get("events", 0) for r in acc),
        "replay_cpu_ms": sum(r["cpu_us"] for r in steps) / 1e3,
        "us_per_iteration": sum(r["cpu_us"] for r in steps) / max(1, sum(r["nit"] for r in steps)),
        "step_rows": steps,
    }


def main() -> None:
    """Profile the continuation cases and print the summary (see the module)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=FULL_CASES, help="random designs")
    parser.add_argument("--json", default=None, help="write every profile to this file")
    args = parser.parse_args()
    tol = Tolerances()
    cases = general_cases(args.cases)
    solve_statics(cases[0].design, cases[0].lengths_m)  # load the compiled kernels
    # one BLAS thread, as in solve_statics: threads only add CPU time at these sizes
    with blas_threads_for(LAPACK_MIN_SIZE + 1):
        rows = [p for p in (profile_case(c, tol) for c in cases) if p is not None]
    print(
        f"{'case':42s} {'total':>8s} {'newton':>8s} {'cont':>8s} {'steps':>5s} {'rej':>4s} "
        f"{'it/acc':>6s} {'it rej':>6s} {'events':>6s} {'snap':>4s} {'us/it':>7s}"
    )
    for r in rows:
        print(
            f"{r['case']:42s} {r['total_ms']:8.1f} {r['newton_ms']:8.1f} "
            f"{r['continuation_ms']:8.1f} {r['steps']:5d} {r['rejected']:4d} "
            f"{r['nit_accepted'] / max(1, r['accepted']):6.1f} {r['nit_rejected']:6d} "
            f"{r['events']:6d} {r['snap_throughs']:4d} {r['us_per_iteration']:7.1f}"
        )
    print("\nby joint band (sums of CPU ms; per-iteration cost the median over cases):")
    bands = sorted(
        {joint_band(r["joints"]) for r in rows}, key=lambda b: int(b.strip(">").split("-")[0])
    )
    for band in bands + ["all"]:
        sel = [r for r in rows if band == "all" or joint_band(r["joints"]) == band]
        tot = sum(r["total_ms"] for r in sel)
        newton = sum(r["newton_ms"] for r in sel)
        conti = sum(r["continuation_ms"] for r in sel)
        acc = sum(r["accepted"] for r in sel)
        print(
            f"  {band:>6s}: {len(sel):3d} cases, total {tot:8.1f} ms, failed Newton "
            f"{newton:8.1f} ({100 * newton / tot:4.1f} %), continuation {conti:8.1f} "
            f"({100 * conti / tot:4.1f} %); steps accepted {acc}, rejected "
            f"{sum(r['rejected'] for r in sel)}, Newton it per accepted step "
            f"{sum(r['nit_accepted'] for r in sel) / max(1, acc):.1f}, in rejected steps "
            f"{sum(r['nit_rejected'] for r in sel)}; events {sum(r['events'] for r in sel)}; "
            f"{np.median([r['us_per_iteration'] for r in sel]):.1f} us per Newton iteration"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
