"""Tail-assisted reorientation in flight: a free 3 kg torso turned by one tail swing.

The paper's tail sits on a free rigid body (``serpentail.mujoco.FreeMount``: 3 kg, a
300 x 150 x 100 mm box) without gravity.  One sine period of the sideways command
(gamma_1 = gamma_2 = A) swings the tail out and back; the body turns the other way and
keeps part of the turn.  The figure shows the body's yaw (about the vertical, base x)
against time and its final yaw against the swing amplitude A; the angular momentum
check of each run is printed.

Run: ``python examples/reorientation.py [--out reorientation.png]``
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
parser.add_argument("--period-s", type=float, default=1.0, help="swing period [s]")
parser.add_argument("--out", default="reorientation.png", help="PNG file to write")
args = parser.parse_args()

design = st.TailDesign.paper()
straight = st.straight_cable_lengths(design)
amplitudes_deg = [5.0, 10.0, 15.0, 20.0]
body = stmj.FreeMount(mass_kg=3.0)
final_yaw, runs = [], []
for amp in amplitudes_deg:
    target = st.cable_lengths(design, st.uniform_bend(design, [0, 0], [amp, amp]))
    swing = stmj.named_profile(design, "sine", straight, target, period_s=args.period_s)
    traj = stmj.simulate(design, swing, duration_s=1.5 * args.period_s, mount=body, gravity=False)
    yaw = np.degrees(traj.body_rpy_rad[:, 2])
    final_yaw.append(yaw[-1])
    runs.append((amp, traj.t_s, yaw))
    print(
        f"A = {amp:4.1f} deg: body yaw at the end {yaw[-1]:+.2f} deg, largest "
        f"{yaw[np.argmax(np.abs(yaw))]:+.2f} deg; angular momentum drift "
        f"{traj.angular_momentum_drift():.1e} of the body's peak"
    )

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
for amp, t, yaw in runs:
    ax1.plot(t, yaw, lw=1.2, label=f"A = {amp:g} deg")
ax1.set_xlabel("time [s]")
ax1.set_ylabel("body yaw [deg]")
ax1.legend(fontsize=8)
ax2.plot(amplitudes_deg, final_yaw, "o-", color="#1f3b73")
ax2.set_xlabel("tail swing amplitude A [deg]")
ax2.set_ylabel("body yaw after the swing [deg]")
for ax in (ax1, ax2):
    ax.grid(alpha=0.3)
fig.suptitle(f"{design.name} on a free {body.mass_kg:g} kg body, no gravity", fontsize=9)
fig.savefig(args.out, dpi=120)
print(f"wrote {args.out}")
