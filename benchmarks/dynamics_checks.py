"""Angular momentum drift of a free body in flight against MuJoCo's step and cable softness.

The swing of tests/test_dynamics.py (paper's tail on the default 3 kg free body, no
gravity, no damping, one 1 s sine period to gamma_1 = gamma_2 = 5 deg) with the cable
limits' time constant (2, 10, 50 ms) and the integrator (Euler 1 ms, RK4 1 ms, RK4
0.25 ms) varied; prints the drift (``Trajectory.angular_momentum_drift``) and the
largest joint angle reached.  The table of docs/dynamics.md, "Checks".

Run: ``python benchmarks/dynamics_checks.py`` (needs MuJoCo; about a minute).
"""

import dataclasses

import numpy as np

import serpentail as st
from serpentail import mujoco as stmj

design = st.TailDesign.paper()
straight = st.straight_cable_lengths(design)
target = st.cable_lengths(design, st.uniform_bend(design, [0, 0], [5, 5]))
swing = stmj.named_profile(design, "sine", straight, target, period_s=1.0)
print("cable ms | integrator | step ms | drift | max |q| deg")
for tc in (0.002, 0.01, 0.05):
    for integrator, dt in (("Euler", 1e-3), ("RK4", 1e-3), ("RK4", 2.5e-4)):
        opt = dataclasses.replace(
            stmj.dynamics_options(design),
            joint_damping_Nms_per_rad=0.0,
            integrator=integrator,
            timestep_s=dt,
            solref=(tc, 1.0),
        )
        traj = stmj.simulate(
            design, swing, duration_s=1.0, options=opt, mount=stmj.FreeMount(), gravity=False
        )
        q_max = np.degrees(np.abs(traj.q_rad).max())
        print(
            f"{tc * 1e3:8g} | {integrator:10s} | {dt * 1e3:7g} | "
            f"{traj.angular_momentum_drift():.1e} | {q_max:.1f}"
        )
