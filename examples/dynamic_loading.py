"""Dynamic loading: the paper's tail swung sideways at 0.5, 1 and 2 Hz, in MuJoCo.

Each swing is one sine period of the cable commands between the straight lengths and
the uniform bend gamma_1 = gamma_2 = 15 deg (``serpentail.mujoco.simulate``).  The
figure shows the peak moment that the tail puts on the robot (about the base origin)
against the swing frequency, next to the largest static moment of the same commands:
the static model misses the inertial part, which grows with the frequency.

Run: ``python examples/dynamic_loading.py [--out dynamic_loading.png]``
(needs ``pip install 'serpentail[mujoco]'``)
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import serpentail as st
from serpentail import mujoco as stmj

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--amplitude-deg", type=float, default=15.0, help="commanded gamma [deg]")
parser.add_argument("--out", default="dynamic_loading.png", help="PNG file to write")
args = parser.parse_args()

design = st.TailDesign.paper()
straight = st.straight_cable_lengths(design)
target = st.cable_lengths(design, st.uniform_bend(design, [0, 0], [args.amplitude_deg] * 2))
frequencies_hz = [0.5, 1.0, 2.0]
dynamic_peak, static_peak = [], []
for f in frequencies_hz:
    swing = stmj.named_profile(design, "sine", straight, target, period_s=1.0 / f, cycles=1)
    traj = stmj.simulate(design, swing, duration_s=1.0 / f)
    dynamic_peak.append(np.max(np.linalg.norm(traj.base_moment_Nm, axis=1)))
    static_peak.append(
        max(np.linalg.norm(traj.start.base_moment_Nm), np.linalg.norm(traj.end.base_moment_Nm))
    )
    print(
        f"{f:.1f} Hz: peak |M| = {dynamic_peak[-1]:.3f} N m (static {static_peak[-1]:.3f} N m, "
        f"x{dynamic_peak[-1] / static_peak[-1]:.2f}); {traj.realtime_factor:.0f}x real time"
    )

fig, ax = plt.subplots(figsize=(5.5, 3.6), layout="constrained")
ax.plot(frequencies_hz, dynamic_peak, "o-", color="#1f3b73", label="MuJoCo, peak |M| in the swing")
ax.plot(frequencies_hz, static_peak, "s--", color="0.4", label="exact statics, largest |M|")
ax.set_xlabel("swing frequency [Hz]")
ax.set_ylabel("moment on the robot [N m]\n(about the base origin)")
ax.set_title(f"{design.name}: sideways swing, gamma = {args.amplitude_deg:g} deg", fontsize=9)
ax.grid(alpha=0.3)
ax.legend(fontsize=8)
fig.savefig(args.out, dpi=120)
print(f"wrote {args.out}")
