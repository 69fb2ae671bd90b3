"""The speed of :func:`serpentail.mujoco.simulate`: real-time factors of a swing.

The paper's tail (2 x 3 subsegments) and the refined 2 x 12 tail
(:func:`~serpentail.bench.cases.scaling_design`) swing sideways (one sine period of the
uniform-bend command gamma_1 = gamma_2 = 10 deg, 1 s) for 2 s of simulated time, with
1 ms output samples and the default (automatic) time step: 1 ms for the paper's tail,
0.25 ms for 2 x 12 (``serpentail.mujoco.simulate.automatic_timestep``; at 1 ms MuJoCo's
explicit step diverges on the refined tail's light, stiff distal joints).
The real-time factor is the simulated time over the time spent
stepping (wall clock and CPU time of the process); the target is at least 50x for the
paper's tail.  Skipped, with a message, when MuJoCo is not installed.
"""

from __future__ import annotations

__all__ = ["DYNAMICS_SUBSEGMENTS", "DYNAMICS_TARGET_RTF", "run_dynamics"]

#: Subsegments per segment of the tails timed.
DYNAMICS_SUBSEGMENTS = (3, 12)
#: Real-time factor the paper's tail must reach (issue 14).
DYNAMICS_TARGET_RTF = 50.0
#: Simulated time of one timed run [s].
_DURATION_S = 2.0


def _one(subsegments: int, repeats: int) -> dict:
    import serpentail as st
    from serpentail import mujoco as stmj

    from .cases import scaling_design

    design = st.TailDesign.paper() if subsegments == 3 else scaling_design(subsegments)
    straight = st.straight_cable_lengths(design)
    target = st.cable_lengths(design, st.uniform_bend(design, [0, 0], [10, 10]))
    swing = stmj.named_profile(design, "sine", straight, target, period_s=1.0)
    options = stmj.dynamics_options(design)
    best_wall = best_cpu = float("inf")
    traj = None
    for _ in range(repeats):
        traj = stmj.simulate(
            design, swing, duration_s=_DURATION_S, sample_s=1e-3, options=options, progress=False
        )
        best_wall = min(best_wall, traj.wall_time_s)
        best_cpu = min(best_cpu, traj.cpu_time_s)
    return {
        "subsegments": subsegments,
        "steps": traj.n_steps,
        "timestep_ms": options.timestep_s * 1e3,
        "samples": int(traj.t_s.size),
        "wall_s": best_wall,
        "cpu_s": best_cpu,
        "realtime_factor_wall": _DURATION_S / best_wall,
        "realtime_factor_cpu": _DURATION_S / best_cpu,
    }


def run_dynamics(repeats: int, log) -> dict:
    """Time the swings of :data:`DYNAMICS_SUBSEGMENTS`; the best of ``repeats`` runs each."""
    from .methods import mujoco_missing

    missing = mujoco_missing()
    if missing:
        return {"skipped": missing}
    rows = []
    for n in DYNAMICS_SUBSEGMENTS:
        log(f"bench: dynamics, 2 x {n} subsegments, {_DURATION_S:g} s simulated ...")
        rows.append(_one(n, repeats))
    return {"rows": rows, "duration_s": _DURATION_S, "target_rtf": DYNAMICS_TARGET_RTF}
