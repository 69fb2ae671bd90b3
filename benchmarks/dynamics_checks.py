"""The conservation checks of docs/dynamics.md: angular momentum and energy in MuJoCo.

Paper's tail, no joint damping, no friction.  Prints four tables (docs/dynamics.md,
"Checks"):

1. **Internal forces.**  A free-mounted tail without gravity at random states with every
   cable taut, the springs stretched and a joint pressed past its stop: the rate of
   change of the total angular momentum at MuJoCo's own accelerations (central
   difference along the ODE, ``h = 1e-6 s``), against the largest joint torque.  Zero to
   round-off: every force of the model is internal, so a drift is integration error.
   Also MuJoCo's potential energy (no gravity) against the springs' ``k (L - L0)^2 / 2``.
2. **Angular momentum against the step.**  Free mount (3 kg, no gravity).  *Release*:
   from the statics of gamma_1 = gamma_2 = 10 deg every cable is let out by 60 mm at
   t = 0, the springs swing the tail back and no cable or stop engages (smooth motion).
   *Swing*: one 1 s sine period to gamma = 5 deg, the cables' limits engage and release.
   The drift (``Trajectory.angular_momentum_drift``) and the observed order
   ``log2(drift(2 dt) / drift(dt))``.
3. **The same swing against the cable limits' time constant** (2, 10, 50 ms).
4. **Energy.**  Fixed mount, no gravity, step from the statics of beta = 10 or 20 deg
   with every cable let out by 60 mm.  beta = 10 deg: nothing engages; beta = 20 deg: the
   tail swings past 35 deg into its stops and pulls cables taut.  ``drift`` is
   ``max |E(t) - E(0)|`` over 2 s, ``rise`` ``max E(t) - E(0)``, ``free`` the sum of the
   energy changes over the samples with no active limit (no cable tension, no joint past
   its stop, one sample of margin each side), ``limits`` the sum over the others; all
   over the peak kinetic energy ``K``.

Run: ``python benchmarks/dynamics_checks.py`` (needs MuJoCo; a few minutes).
"""

import dataclasses

import numpy as np

import serpentail as st
from serpentail import mujoco as stmj

design = st.TailDesign.paper()
straight = st.straight_cable_lengths(design)


def options(integrator="Euler", dt=1e-3, tc=None):
    """Default options without joint damping, with the given integrator and step [s]."""
    opt = dataclasses.replace(
        stmj.dynamics_options(design),
        joint_damping_Nms_per_rad=0.0,
        integrator=integrator,
        timestep_s=dt,
    )
    return opt if tc is None else dataclasses.replace(opt, solref=(tc, 1.0))


def angular_momentum_rate(n_states=5, seed=1):
    """Return ``max |dL/dt|`` [N m] and the largest joint torque [N m] at random states."""
    import mujoco

    from serpentail.mujoco.free_mount import dynamics_mjcf, sensor_layout
    from serpentail.mujoco.model import tail_index

    xml = dynamics_mjcf(design, straight, options=options(), mount=stmj.FreeMount())
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.gravity[:] = 0.0
    model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    data = mujoco.MjData(model)
    idx, lay = tail_index(model, design), sensor_layout(design, True)
    rng = np.random.default_rng(seed)

    def momentum(qpos, qvel):
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(model, data)
        return data.sensordata[lay.angmom].copy()

    rows = []
    for _ in range(n_states):
        quat = rng.normal(size=4)
        data.qpos[:] = 0.0
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        q = rng.uniform(-0.5, 0.5, design.n_joints)
        q[0] = design.joint_limit_rad + 0.02  # pressed past its stop
        data.qpos[idx.qpos] = q
        data.qvel[:] = 0.5 * rng.normal(size=model.nv)
        mujoco.mj_forward(model, data)
        cables = idx.cable_tendons
        model.tendon_range[cables, 1] = data.ten_length[cables] - 1e-4 * rng.uniform(
            0.1, 1.0, design.n_cables
        )  # every cable stretched past its limit: taut
        mujoco.mj_forward(model, data)
        q0, v0, a0 = data.qpos.copy(), data.qvel.copy(), data.qacc.copy()
        torque = float(np.max(np.abs(data.qfrc_constraint + data.qfrc_passive)))
        h = 1e-6
        qp, qm = q0.copy(), q0.copy()
        mujoco.mj_integratePos(model, qp, v0, h)
        mujoco.mj_integratePos(model, qm, v0, -h)
        rate = (momentum(qp, v0 + h * a0) - momentum(qm, v0 - h * a0)) / (2 * h)
        mujoco.mj_forward(model, data)
        springs = np.flatnonzero(model.tendon_stiffness > 0)
        stretch = data.ten_length[springs] - model.tendon_lengthspring[springs, 0]
        elastic = 0.5 * np.sum(model.tendon_stiffness[springs] * stretch**2)
        rel = abs(data.energy[0] - elastic) / elastic
        rows.append((int(data.nefc), float(np.max(np.abs(rate))), torque, rel))
    return rows


def release_profile(beta_deg, gamma_deg, let_out_m=0.06):
    """Step from the statics of a uniform bend to every cable let out by ``let_out_m``."""
    start = st.cable_lengths(design, st.uniform_bend(design, beta_deg, gamma_deg))
    return stmj.named_profile(design, "step", start, start + let_out_m)


def energy_split(traj):
    """Energy changes with and without an active cable limit or stop [J] (table 4)."""
    energy = traj.energy_J.sum(axis=1)
    active = np.any(traj.tensions_N > 0, axis=1)
    active |= np.any(np.abs(traj.q_rad) >= traj.design.joint_limit_rad, axis=1)
    padded = active.copy()
    padded[1:] |= active[:-1]
    padded[:-1] |= active[1:]
    busy = padded[:-1] | padded[1:]
    change = np.diff(energy)
    return energy, change[~busy].sum(), change[busy].sum(), busy


def main():
    print("1. dL/dt at random states (free mount, no gravity)")
    print("active limits | max |dL/dt| N m | largest joint torque N m | "
          "|mj_energyPos - springs' k (L - L0)^2 / 2| / springs'")  # fmt: skip
    for nefc, rate, torque, rel in angular_momentum_rate():
        print(f"{nefc:13d} | {rate:15.1e} | {torque:24.3f} | {rel:.1e}")

    print("\n2. angular momentum drift against the step (default 10 ms cables)")
    print("motion  | integrator | step ms | drift | order")
    free = {"mount": stmj.FreeMount(), "gravity": False, "duration_s": 1.0}
    target = st.cable_lengths(design, st.uniform_bend(design, [0, 0], [5, 5]))
    swing = stmj.named_profile(design, "sine", straight, target, period_s=1.0)
    for name, prof in (("release", release_profile([0, 0], [10, 10])), ("swing", swing)):
        for integrator in ("Euler", "RK4"):
            last = None
            for dt in (1e-3, 5e-4, 2.5e-4, 1.25e-4):
                traj = stmj.simulate(design, prof, options=options(integrator, dt), **free)
                drift = traj.angular_momentum_drift()
                order = "" if last is None else f"{np.log2(last / drift):.2f}"
                print(f"{name:7s} | {integrator:10s} | {dt * 1e3:7g} | {drift:.2e} | {order}")
                last = drift

    print("\n3. swing: drift against the cable limits' time constant")
    print("cable ms | integrator | step ms | drift | max |q| deg")
    for tc in (0.002, 0.01, 0.05):
        for integrator, dt in (("Euler", 1e-3), ("RK4", 1e-3), ("RK4", 2.5e-4)):
            traj = stmj.simulate(design, swing, options=options(integrator, dt, tc), **free)
            q_max = np.degrees(np.abs(traj.q_rad).max())
            print(
                f"{tc * 1e3:8g} | {integrator:10s} | {dt * 1e3:7g} | "
                f"{traj.angular_momentum_drift():.1e} | {q_max:.1f}"
            )

    print("\n4. energy over 2 s, fixed mount, no gravity, cables let out 60 mm")
    print("beta deg | integrator | step ms | E(0) J | K J | max T N | max |q| deg | drift/K | "
          "rise/K | free/K | limits/K")  # fmt: skip
    for beta in (10, 20):
        prof = release_profile([beta, beta], [0, 0])
        for integrator, dt in (("Euler", 1e-3), ("implicitfast", 1e-3), ("RK4", 1e-3),
                               ("RK4", 5e-4)):  # fmt: skip
            traj = stmj.simulate(
                design, prof, duration_s=2.0, options=options(integrator, dt), gravity=False
            )
            energy, free_change, limit_change, _ = energy_split(traj)
            k = traj.energy_J[:, 1].max()
            drift, rise = np.abs(energy - energy[0]).max(), energy.max() - energy[0]
            print(
                f"{beta:8d} | {integrator:10s} | {dt * 1e3:7g} | {energy[0]:.4f} | {k:.4f} | "
                f"{traj.tensions_N.max():7.2f} | {np.degrees(np.abs(traj.q_rad).max()):11.2f} | "
                f"{drift / k:.1e} | {rise / k:.1e} | "
                f"{free_change / k:+.1e} | {limit_change / k:+.1e}"
            )


if __name__ == "__main__":
    main()
