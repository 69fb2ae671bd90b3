"""Dynamics in MuJoCo: swing the paper's tail sideways and plot the loads on the robot.

The cables are commanded with a time-varying displacement: the lengths of the
uniform-bend configuration with gamma_1 = gamma_2 = A sin(2 pi f t) (ramped in over the
first period), i.e. the tail swings toward -y and +y.  Each MuJoCo step gets its new
commands through the cable tendons' length limits (``model.tendon_range``).  The plot
shows the joint angles and the force and moment that the tail exerts on its mount (the
robot), about the base origin.

Run: ``python examples/mujoco_swing.py [--duration 2] [--amplitude-deg 15]
[--frequency-hz 0.75] [--out mujoco_swing.png]``  (needs ``pip install 'serpentail[mujoco]'``)
"""

import argparse

import matplotlib.pyplot as plt
import mujoco
import numpy as np

import serpentail as st
from serpentail import mujoco as stmj

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--duration", type=float, default=2.0, help="simulated time [s]")
parser.add_argument("--amplitude-deg", type=float, default=15.0, help="commanded gamma [deg]")
parser.add_argument("--frequency-hz", type=float, default=0.75, help="swing frequency [Hz]")
parser.add_argument("--out", default="mujoco_swing.png", help="PNG file to write")
args = parser.parse_args()

design = st.TailDesign.paper()
start_lengths = st.straight_cable_lengths(design)

# Dynamics settings (assumptions, not design data): a little joint friction, and cable
# limits softened (10 ms time constant, impedance 0.99 rising to 0.999 at 1 mm) so that
# cables snapping taut do not chatter; they then stretch like a stiff polymer cable
# (~0.2 mm at 14 N).  See docs/mujoco.md, "Known differences".
options = stmj.SimulationOptions(
    timestep_s=1e-3,
    joint_damping_Nms_per_rad=0.01,
    solref=(0.01, 1.0),
    solimp=(0.99, 0.999, 0.001, 0.5, 2.0),
)
model, data = stmj.load_model(design, start_lengths, options=options)
index = stmj.tail_index(model, design)

# Start at rest: serpentail's equilibrium of the straight command, then let MuJoCo's
# (slightly elastic) cables take the load for a second of simulated time.
rest = st.solve_statics(design, start_lengths)
data.qpos[index.qpos] = rest.q
mujoco.mj_step(model, data, nstep=int(round(1.0 / model.opt.timestep)))
data.time = 0.0
data.qvel[:] = 0.0
mujoco.mj_forward(model, data)

# Cable commands for every step, in one batched call [m], shape (steps, cables).
dt = model.opt.timestep
steps = max(1, int(round(args.duration / dt)))
t = dt * np.arange(1, steps + 1)
ramp = np.minimum(1.0, t * args.frequency_hz)  # ramped in over one period
gamma_deg = args.amplitude_deg * ramp * np.sin(2 * np.pi * args.frequency_hz * t)
bend = st.uniform_bend(
    design,
    np.zeros((steps, design.n_segments)),
    np.repeat(gamma_deg[:, None], design.n_segments, axis=1),
)
commands = st.cable_lengths(design, bend)

record_every = 5
times, commanded, angles, forces, moments, tensions = [], [], [], [], [], []
for k in range(steps):
    model.tendon_range[index.cable_tendons, 1] = commands[k]  # the new cable command
    mujoco.mj_step(model, data)
    if k % record_every == 0 or k == steps - 1:
        force, moment = stmj.base_wrench(model, data, design, index)
        times.append(data.time)
        commanded.append(gamma_deg[k])
        angles.append(np.degrees(data.qpos[index.qpos]))
        forces.append(force)
        moments.append(moment)
        tensions.append(stmj.constraint_forces(model, data, design, index).tensions_N)
times, angles = np.array(times), np.array(angles)
forces, moments, tensions = np.array(forces), np.array(moments), np.array(tensions)

fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True, layout="constrained")
for i in range(design.n_subsegments):
    axes[0].plot(times, angles[:, 2 * i], color=f"C{i}", lw=1, label=f"beta_{i + 1}")
    axes[0].plot(times, angles[:, 2 * i + 1], color=f"C{i}", lw=1, ls="--", label=f"gamma_{i + 1}")
axes[0].plot(times, commanded, "k:", lw=1, label="commanded gamma")
axes[0].set_ylabel("joint angle [deg]")
axes[0].legend(ncol=2, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
for c, name in enumerate("xyz"):
    axes[1].plot(times, forces[:, c], label=f"F_{name}")
    axes[2].plot(times, moments[:, c], label=f"M_{name}")
axes[1].set_ylabel("force on robot [N]")
axes[2].set_ylabel("moment on robot [N m]\n(about base origin)")
axes[2].set_xlabel("time [s]")
for ax in axes[1:]:
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
for ax in axes:
    ax.grid(alpha=0.3)
fig.suptitle(f"{design.name}: sideways swing in MuJoCo (x up, gravity along -x)")
fig.savefig(args.out, dpi=120)

print(f"simulated {times[-1]:.2f} s in {steps} MuJoCo steps of {dt * 1e3:g} ms")
tip = angles[:, -1]
print(f"tip gamma_{design.n_subsegments} range: {tip.min():.1f} .. {tip.max():.1f} deg")
print(
    f"lateral force on the robot F_y: {forces[:, 1].min():.2f} .. {forces[:, 1].max():.2f} N; "
    f"static weight F_x = {rest.base_force_N[0]:.2f} N"
)
print(f"yaw moment M_x range: {moments[:, 0].min():.3f} .. {moments[:, 0].max():.3f} N m")
print(f"largest cable tension: {tensions.max():.2f} N")
print(f"wrote {args.out}")
