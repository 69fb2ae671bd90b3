"""Dynamics in MuJoCo (serpentail.mujoco.simulate), checked against physics.

The tail starts at rest in the exact static equilibrium; a slow ramp ends at the exact
statics; the reported base force obeys Newton's second law for the tail's COM (from
finite differences of the CSV); a free body in flight keeps the angular momentum and
turns opposite to the tail (every force is internal; the drift converges at the
integrator's order); with every cable slack the energy is conserved, and it is lost
only while a cable limit or stop acts; a fast swing loads the robot more than the
statics say.  Skipped without MuJoCo.
"""

from __future__ import annotations

import dataclasses
import io
import json

import numpy as np
import pytest

import serpentail as st

pytest.importorskip("mujoco")
from serpentail import mujoco as stmj  # noqa: E402
from serpentail.cli.app import main  # noqa: E402

DESIGN = st.TailDesign.paper()
STRAIGHT = st.straight_cable_lengths(DESIGN)


def _lengths(beta_deg, gamma_deg):
    return st.cable_lengths(DESIGN, st.uniform_bend(DESIGN, beta_deg, gamma_deg))


def _undamped(**changes):
    opt = stmj.dynamics_options(DESIGN)
    return dataclasses.replace(opt, joint_damping_Nms_per_rad=0.0, **changes)


def test_the_start_is_the_exact_static_equilibrium_at_rest():
    held = stmj.named_profile(DESIGN, "step", STRAIGHT, STRAIGHT)
    traj = stmj.simulate(DESIGN, held, duration_s=0.5)
    assert np.max(np.abs(np.degrees(traj.q_rad - traj.start.q))) < 1e-8
    assert np.max(np.abs(traj.tensions_N - traj.start.tensions_N)) < 1e-8
    assert np.allclose(traj.base_force_N, traj.start.base_force_N, atol=1e-9)
    assert np.allclose(traj.base_moment_Nm, traj.start.base_moment_Nm, atol=1e-9)
    assert np.allclose(traj.com_m, traj.start.com_m, atol=1e-12)
    assert np.allclose(traj.tip_m, traj.start.tip_position_m, atol=1e-12)
    assert traj.settled and traj.final.success


def test_a_slow_ramp_ends_at_the_exact_statics():
    # Section 5, parallel bending: the kinematic command beta_1..6 = 30 deg
    q = np.zeros(DESIGN.n_joints)
    q[0::2] = np.radians(30.0)
    target = st.cable_lengths(DESIGN, q)
    ramp = stmj.named_profile(DESIGN, "ramp", STRAIGHT, target, ramp_s=5.0)
    traj = stmj.simulate(DESIGN, ramp, duration_s=6.0)
    exact = st.solve_statics(DESIGN, target)
    assert exact.success
    assert np.max(np.abs(np.degrees(traj.q_rad[-1] - exact.q))) < 0.01
    assert np.max(np.abs(traj.tensions_N[-1] - exact.tensions_N)) < 0.01
    assert traj.settled


def _csv_columns(traj):
    text = traj.to_csv()
    return np.genfromtxt(io.StringIO(text), delimiter=",", names=True)


@pytest.mark.parametrize("sample_s", [1e-3, 2e-3])
def test_base_force_is_newtons_second_law_for_the_tails_com(sample_s):
    # with 2 steps per sample the rows carry the loads averaged as a second difference
    # of the sampled COM sees them (simulate._sample_average)
    target = _lengths([0, 0], [10, 10])
    sine = stmj.named_profile(DESIGN, "sine", STRAIGHT, target, period_s=1.0)
    traj = stmj.simulate(DESIGN, sine, duration_s=1.0, sample_s=sample_s)
    data = _csv_columns(traj)
    com = np.stack([data[f"com_{a}_mm"] for a in "xyz"], axis=1) * 1e-3
    force = np.stack([data[f"base_force_{a}_N"] for a in "xyz"], axis=1)
    dt = data["t_s"][1] - data["t_s"][0]
    acc = (com[2:] - 2 * com[1:-1] + com[:-2]) / dt**2
    mass = float(DESIGN.arrays.disk_mass_kg.sum() + DESIGN.arrays.joint_center_mass_kg.sum())
    gravity = np.array([-DESIGN.gravity_m_s2, 0.0, 0.0])
    newton = mass * (gravity - acc)
    peak = np.max(np.abs(force))
    assert np.max(np.abs(force - traj.start.base_force_N)) > 1.0  # it is dynamic
    assert np.max(np.abs(newton - force[1:-1])) < 0.02 * peak


def _release(beta_deg, gamma_deg, let_out_m=0.06):
    # from the statics of a uniform bend, every cable let out by 60 mm at t = 0
    start = _lengths(beta_deg, gamma_deg)
    return stmj.named_profile(DESIGN, "step", start, start + let_out_m)


def _limit_active(traj):
    # a cable limit acts while its tension is > 0, a stop while a joint is past it
    active = np.any(traj.tensions_N > 0, axis=1)
    return active | np.any(np.abs(traj.q_rad) >= DESIGN.joint_limit_rad, axis=1)


def test_every_force_on_a_free_tail_is_internal():
    # d/dt of the total angular momentum at MuJoCo's own accelerations (a central
    # difference along the ODE) is zero at states with every cable taut, the springs
    # stretched and a joint past its stop: no external torque, so any drift of L in a
    # simulation is integration error
    import mujoco

    from serpentail.mujoco.free_mount import dynamics_mjcf, sensor_layout
    from serpentail.mujoco.model import tail_index

    xml = dynamics_mjcf(DESIGN, STRAIGHT, options=_undamped(), mount=stmj.FreeMount())
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.gravity[:] = 0.0
    model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    data = mujoco.MjData(model)
    idx, lay = tail_index(model, DESIGN), sensor_layout(DESIGN, True)
    rng = np.random.default_rng(7)

    def momentum(qpos, qvel):
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(model, data)
        return data.sensordata[lay.angmom].copy()

    for _ in range(3):
        quat = rng.normal(size=4)
        data.qpos[:] = 0.0
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        q = rng.uniform(-0.5, 0.5, DESIGN.n_joints)
        q[0] = DESIGN.joint_limit_rad + 0.02
        data.qpos[idx.qpos] = q
        data.qvel[:] = 0.5 * rng.normal(size=model.nv)
        mujoco.mj_forward(model, data)
        cables = idx.cable_tendons
        model.tendon_range[cables, 1] = data.ten_length[cables] - 1e-4
        mujoco.mj_forward(model, data)
        assert int(data.nefc) == DESIGN.n_cables + 1  # every cable and one stop act
        q0, v0, a0 = data.qpos.copy(), data.qvel.copy(), data.qacc.copy()
        torque = np.max(np.abs(data.qfrc_constraint + data.qfrc_passive))
        assert torque > 0.05
        h = 1e-6
        qp, qm = q0.copy(), q0.copy()
        mujoco.mj_integratePos(model, qp, v0, h)
        mujoco.mj_integratePos(model, qm, v0, -h)
        rate = (momentum(qp, v0 + h * a0) - momentum(qm, v0 - h * a0)) / (2 * h)
        assert np.max(np.abs(rate)) < 1e-8 * torque  # measured below 1e-10
        # mj_energyPos (no gravity here) is the springs' k (L - L0)^2 / 2: the energy
        # checks below count the springs
        mujoco.mj_forward(model, data)
        springs = np.flatnonzero(model.tendon_stiffness > 0)
        stretch = data.ten_length[springs] - model.tendon_lengthspring[springs, 0]
        elastic = 0.5 * np.sum(model.tendon_stiffness[springs] * stretch**2)
        assert len(springs) == 2 * DESIGN.n_joints and elastic > 0.1
        assert abs(data.energy[0] - elastic) < 1e-9 * elastic


def test_free_body_in_flight_keeps_angular_momentum_and_turns_against_the_tail():
    # the springs swing the released tail back through straight; no cable or stop
    # engages, so the motion is smooth and MuJoCo's RK4 converges at its order 4
    free = {"mount": stmj.FreeMount(), "gravity": False, "duration_s": 1.0}
    release = _release([0, 0], [10, 10])
    traj = stmj.simulate(
        DESIGN, release, options=_undamped(integrator="RK4", timestep_s=5e-4), **free
    )
    assert not np.any(_limit_active(traj))
    assert np.all(traj.angular_momentum[0] == 0.0)
    drift = traj.angular_momentum_drift()
    assert drift < 1e-6  # measured 1.5e-8 (python benchmarks/dynamics_checks.py)
    # the tail turns about the vertical (x) one way, the body the other way
    tail_yaw = np.arctan2(-traj.tip_m[:, 1], traj.tip_m[:, 2])
    k = int(np.argmax(np.abs(tail_yaw - tail_yaw[0])))
    body_yaw = traj.body_rpy_rad[k, 2]
    assert abs(tail_yaw[k] - tail_yaw[0]) > np.radians(5.0) and abs(body_yaw) > np.radians(1.0)
    assert np.sign(body_yaw) == -np.sign(tail_yaw[k] - tail_yaw[0])
    # halving the step divides the drift by 2^4 (RK4) and by 2 (MuJoCo's Euler)
    coarse = stmj.simulate(
        DESIGN, release, options=_undamped(integrator="RK4", timestep_s=1e-3), **free
    ).angular_momentum_drift()
    assert 8.0 < coarse / drift < 32.0  # measured 17.9
    euler = [
        stmj.simulate(DESIGN, release, options=_undamped(timestep_s=dt), **free)
        for dt in (1e-3, 5e-4)
    ]
    ratio = euler[0].angular_momentum_drift() / euler[1].angular_momentum_drift()
    assert 1.6 < ratio < 2.5  # measured 1.96


def test_angular_momentum_with_cable_limits_shrinks_with_the_step():
    # a swing in which the cable limits engage and release: still conserved to 1e-6
    # with RK4 at 0.25 ms and 50 ms cable limits; the kinks of the soft limits cut
    # RK4's order to about 2 (docs/dynamics.md)
    target = _lengths([0, 0], [5, 5])
    sine = stmj.named_profile(DESIGN, "sine", STRAIGHT, target, period_s=1.0)
    free = {"mount": stmj.FreeMount(), "gravity": False, "duration_s": 1.0}
    drifts = []
    for dt in (1e-3, 2.5e-4):
        opt = _undamped(integrator="RK4", timestep_s=dt, solref=(0.05, 1.0))
        traj = stmj.simulate(DESIGN, sine, options=opt, **free)
        assert np.any(traj.tensions_N > 0)
        drifts.append(traj.angular_momentum_drift())
    assert drifts[1] < 2e-6  # measured 6.5e-7
    assert drifts[0] / drifts[1] > 8.0  # measured 45 for a 4x smaller step


def test_energy_is_conserved_while_every_cable_is_slack():
    # no damping, no friction, no gravity: from the statics of beta = 10 deg every cable
    # is let out by 60 mm; the springs swing the tail, no cable or stop engages.  With
    # MuJoCo's RK4 at 1 ms the energy (kinetic and springs, mj_energyPos/Vel) stays
    # within 1 % of the peak kinetic energy, i.e. within 0.05 % of its start value
    opt = _undamped(integrator="RK4", timestep_s=1e-3)
    traj = stmj.simulate(DESIGN, _release([10, 10], [0, 0]), duration_s=2.0, options=opt,
                         gravity=False)  # fmt: skip
    assert not np.any(_limit_active(traj))
    energy = traj.energy_J.sum(axis=1)
    kinetic = traj.energy_J[:, 1].max()
    assert kinetic > 0.02
    assert np.max(np.abs(energy - energy[0])) < 0.01 * kinetic  # measured 8.6e-5
    assert np.max(np.abs(energy - energy[0])) < 0.01 * abs(energy[0])


def test_energy_is_lost_only_while_a_cable_limit_or_stop_acts():
    # from beta = 20 deg the released tail swings past 35 deg into its stops and pulls
    # cables taut.  The soft (critically damped) limits remove energy while they act;
    # over the samples where none acts (one sample of margin) the energy is unchanged
    opt = _undamped(integrator="RK4", timestep_s=1e-3)
    traj = stmj.simulate(DESIGN, _release([20, 20], [0, 0]), duration_s=2.0, options=opt,
                         gravity=False)  # fmt: skip
    energy = traj.energy_J.sum(axis=1)
    kinetic = traj.energy_J[:, 1].max()
    active = _limit_active(traj)
    padded = active.copy()
    padded[1:] |= active[:-1]
    padded[:-1] |= active[1:]
    busy = padded[:-1] | padded[1:]
    change = np.diff(energy)
    assert 0.05 < busy.mean() < 0.9 and np.max(traj.tensions_N) > 1.0
    lost = energy[0] - energy[-1]
    assert lost > 0.02 * kinetic  # measured 0.11 K: the limits dissipate
    assert abs(change[~busy].sum()) < 0.01 * kinetic  # measured 6.9e-5 K
    assert abs(change[busy].sum() - (energy[-1] - energy[0])) < 0.01 * kinetic
    # never more than at the start: RK4's error over 2 s (8.6e-5 K without limits)
    # is the tolerance's scale, with a factor 10 of margin
    assert np.max(energy) - energy[0] < 1e-3 * kinetic  # measured 1.1e-6 K


def test_energy_is_not_created_with_gravity_at_the_defaults():
    # MuJoCo's default Euler at 1 ms, gravity on, cable 1-1 released by 1 mm at t = 0: a
    # cable always carries the tail's weight, so the energy is never free of a limit;
    # it never exceeds its start by 1 % of the peak kinetic energy
    release = STRAIGHT.copy()
    release[0] += 1e-3
    step = stmj.named_profile(DESIGN, "step", STRAIGHT, release)
    traj = stmj.simulate(DESIGN, step, duration_s=2.0, options=_undamped())
    energy = traj.energy_J.sum(axis=1)
    kinetic = traj.energy_J[:, 1].max()
    assert kinetic > 1e-3
    assert np.max(energy) - energy[0] < 0.01 * kinetic


def test_a_fast_swing_loads_the_robot_more_than_the_statics():
    target = _lengths([0, 0], [15, 15])
    sine = stmj.named_profile(DESIGN, "sine", STRAIGHT, target, period_s=0.5)
    traj = stmj.simulate(DESIGN, sine, duration_s=0.5)
    static_peak = max(
        np.linalg.norm(traj.start.base_moment_Nm), np.linalg.norm(traj.end.base_moment_Nm)
    )
    assert np.max(np.linalg.norm(traj.base_moment_Nm, axis=1)) > 1.2 * static_peak  # 1.6 measured


def test_csv_header_and_json_keys(tmp_path, capsys):
    out = tmp_path / "sim.csv"
    code = main(
        ["simulate", "--bend-deg", "0", "0", "5", "5", "--ramp-s", "0.05", "--duration-s",
         "0.1", "--sample-ms", "2", "--csv", str(out), "--json", "--mount", "free",
         "--no-gravity"]
    )  # fmt: skip
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    header = out.read_text().splitlines()[0].split(",")
    names = DESIGN.joint_names
    expected = ["t_s"] + [f"{n}_deg" for n in names] + [f"T_{c}_N" for c in DESIGN.cable_names]
    expected += [f"base_force_{a}_N" for a in "xyz"] + [f"base_moment_{a}_Nm" for a in "xyz"]
    expected += [f"com_{a}_mm" for a in "xyz"] + [f"tip_{a}_mm" for a in "xyz"]
    expected += ["roll_deg", "pitch_deg", "yaw_deg"] + [f"omega_{a}_deg_s" for a in "xyz"]
    assert header == expected
    assert len(out.read_text().splitlines()) == 1 + 51
    for key in ("beta_deg", "gamma_deg", "tensions_N", "taut", "at_limit", "base_force_N"):
        assert key in summary
    for key in ("peak_base_force_N", "peak_base_moment_Nm", "settled", "realtime_factor"):
        assert key in summary
    assert set(summary["body_rotation_deg"]) == {"roll", "pitch", "yaw"}
    assert set(summary["peak_base_force_N"]["x"]) == {"value", "t_s"}
    assert summary["assumptions"]["gravity_m_s2"] == 0.0


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--profile", "square"], "--profile square"),
        (["--duration-s", "-1"], "--duration-s"),
        (["--ramp-s", "0"], "--ramp-s"),
        (["--csv", "x.csv", "--columns", "t_s", "speed_mm_s"], "speed_mm_s"),
        (["--sample-ms", "1.5"], "multiple"),
        (["--body-mass-kg", "2"], "--mount free"),
    ],
)
def test_bad_input_is_one_line_and_exit_code_2(args, words, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(["simulate", "--bend-deg", "0", "0", "5", "5", "--duration-s", "0.01", *args])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and words in err


def test_python_callables_and_tables_are_commands():
    target = _lengths([0, 0], [5, 5])

    def command(t):
        return STRAIGHT + min(t / 0.1, 1.0) * (target - STRAIGHT)

    a = stmj.simulate(DESIGN, command, duration_s=0.2)
    b = stmj.simulate(DESIGN, ([0.0, 0.1], np.stack([STRAIGHT, target])), duration_s=0.2)
    c = stmj.simulate(
        DESIGN, stmj.named_profile(DESIGN, "ramp", STRAIGHT, target, ramp_s=0.1), duration_s=0.2
    )
    assert np.allclose(a.q_rad, c.q_rad, atol=1e-9) and np.allclose(b.q_rad, c.q_rad, atol=1e-9)
    with pytest.raises(st.errors.CommandError, match="strictly increasing"):
        stmj.simulate(DESIGN, ([0.1, 0.1], np.stack([STRAIGHT, target])))
    with pytest.raises(st.errors.CommandError, match="duration"):
        stmj.simulate(DESIGN, command, duration_s=-0.5)


def test_the_design_files_dynamics_table_is_used_and_stated():
    from serpentail.design.dynamics import DynamicsParameters

    par = DynamicsParameters(timestep_s=5e-4, joint_damping_Nms_per_rad=0.02)
    design = DESIGN.replace(dynamics=par)
    traj = stmj.simulate(design, STRAIGHT, duration_s=0.01)
    assert traj.assumptions["source"] == "design [dynamics] table"
    assert traj.assumptions["timestep_ms"] == 0.5 and traj.n_steps == 20
    assert traj.assumptions["joint_damping_Nms_per_rad"] == 0.02
    assert stmj.simulate(DESIGN, STRAIGHT, duration_s=0.01).assumptions["source"] == "defaults"
