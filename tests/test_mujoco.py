"""MuJoCo export and MuJoCo as an independent check of serpentail's statics.

Order: the MJCF text (no MuJoCo needed); the compiled model against serpentail's own
kinematics, masses, tendon lengths and forces; MuJoCo's force balance at serpentail's
solution; MuJoCo's settled equilibrium against ``solve_statics`` (the paper's Section 5
cases and random spatial commands); the soft-constraint compliance that explains what is
left of the difference; the command line.

Every test that needs MuJoCo skips cleanly when it is not installed.
"""

from __future__ import annotations

import doctest
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import serpentail as st
from serpentail.cli.app import main
from serpentail.model.cables import hole_positions
from serpentail.model.gravity import body_com_positions, body_masses, gravity_energy
from serpentail.model.kinematics import forward_kinematics
from serpentail.model.springs import spring_anchor_positions, spring_energy, spring_lengths
from serpentail.mujoco import mjcf

#: Agreement required between MuJoCo's settled state and serpentail's exact solution.
ANGLE_TOL_DEG = 1e-3
TENSION_TOL_N = 1e-3
#: Required force balance of MuJoCo's own model at serpentail's solution [N m].
BALANCE_TOL_NM = 1e-6
#: Frames, sites and lengths are the same floating-point formulas: they agree to this [m].
GEOMETRY_TOL = 1e-12

SECTION5 = [("parallel", b) for b in range(0, 31, 5)] + [
    ("antagonistic", b) for b in range(5, 31, 5)
]


@pytest.fixture(scope="module")
def mj():
    """The MuJoCo module, or skip."""
    return pytest.importorskip("mujoco")


def section5_lengths(design, kind, b):
    """The paper's Sec. 5 commands: uniform bend beta_1..3 = b, beta_4..6 = +-b [deg]."""
    sign = 1.0 if kind == "parallel" else -1.0
    return st.cable_lengths(design, st.uniform_bend(design, [b, sign * b], [0.0, 0.0]))


def mirror(design, eq):
    """Joint angles and tensions of the mirror image (y -> -y) of a solution.

    Reflecting the tail in its x-z plane keeps beta, flips gamma, and swaps every cable
    with the one at the opposite hole angle of the same segment.
    """
    arr = design.arrays
    angles = np.arctan2(arr.hole_local_m[:, 1], arr.hole_local_m[:, 0])
    q = eq.q.copy()
    q[1::2] *= -1.0
    tensions = np.empty_like(eq.tensions_N)
    for c in range(design.n_cables):
        same = np.flatnonzero(arr.cable_segment == arr.cable_segment[c])
        gap = np.abs(np.angle(np.exp(1j * (angles[same] + angles[c]))))
        partner = same[np.argmin(gap)]
        assert gap.min() < 1e-9, "the design is not mirror-symmetric"
        tensions[partner] = eq.tensions_N[c]
    return q, tensions


def differences(a, q, tensions):
    """(max angle difference [deg], max tension difference [N]) of result ``a``."""
    return (
        float(np.degrees(np.max(np.abs(a.q - q)))),
        float(np.max(np.abs(a.tensions_N - tensions))),
    )


# ---------------------------------------------------------------- the MJCF text
def test_mjcf_text_has_findable_names(paper):
    xml = mjcf.to_mjcf(paper)
    for name in ("beta_3", "gamma_3", "cable_2-1", "disk_6", "joint_1", "base"):
        assert f'name="{name}"' in xml
    assert '<compiler angle="radian"' in xml
    assert 'gravity="-9.81 0 0"' in xml


def test_to_mjcf_works_without_mujoco_and_settle_says_how_to_install():
    """``to_mjcf`` needs no MuJoCo; the rest raises a serpentail error with an install hint."""
    code = textwrap.dedent(
        """
        import sys
        sys.modules["mujoco"] = None  # makes `import mujoco` fail
        import serpentail as st
        from serpentail.mujoco import MujocoNotInstalledError, settle, to_mjcf
        d = st.TailDesign.paper()
        assert 'name="cable_2-1"' in to_mjcf(d)
        try:
            settle(d, st.straight_cable_lengths(d))
        except MujocoNotInstalledError as exc:
            assert isinstance(exc, st.SerpentailError) and isinstance(exc, ImportError)
            print(exc)
        else:
            raise SystemExit("settle ran without MuJoCo")
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "pip install 'serpentail[mujoco]'" in proc.stdout


def test_spring_rest_length_carries_the_preload(three_segment):
    arr = three_segment.arrays
    rest = mjcf.spring_rest_lengths_m(three_segment)
    # MuJoCo's -k (L - Ls) equals serpentail's k (L - L0) + F_pre for every L
    length = 0.031
    mujoco_tension = arr.sub_stiffness_N_per_m * (length - rest)
    serpentail_tension = (
        arr.sub_stiffness_N_per_m * (length - three_segment.spring_rest_length_m)
        + arr.sub_preload_N
    )
    np.testing.assert_allclose(mujoco_tension, serpentail_tension, rtol=0, atol=1e-12)


def test_bad_simulation_options_are_command_errors():
    with pytest.raises(st.CommandError, match="timestep_s"):
        mjcf.SimulationOptions(timestep_s=0.0)
    with pytest.raises(st.CommandError, match="joint_damping"):
        mjcf.SimulationOptions(joint_damping_Nms_per_rad=-1.0)
    with pytest.raises(st.CommandError, match="armature"):
        mjcf.to_mjcf(st.TailDesign.paper(), options=mjcf.SimulationOptions(armature_kg_m2=(1.0,)))


def test_bad_cable_lengths_are_rejected(paper):
    with pytest.raises(st.CommandError, match="6 values"):
        mjcf.to_mjcf(paper, [0.24, 0.24])


# ---------------------------------------------------------------- the compiled model
def test_every_name_exists(mj, any_design):
    from serpentail.mujoco import load_model

    model, _ = load_model(any_design)
    obj = mj.mjtObj
    n = any_design.n_subsegments
    for i in range(1, n + 1):
        for kind, name in [
            (obj.mjOBJ_JOINT, f"beta_{i}"),
            (obj.mjOBJ_JOINT, f"gamma_{i}"),
            (obj.mjOBJ_BODY, f"disk_{i}"),
            (obj.mjOBJ_BODY, f"joint_{i}"),
        ]:
            assert mj.mj_name2id(model, kind, name) >= 0, name
    for c, cable in enumerate(any_design.cable_names):
        assert mj.mj_name2id(model, obj.mjOBJ_TENDON, f"cable_{cable}") >= 0
        for disk in range(any_design.arrays.cable_end_disk[c] + 1):
            assert mj.mj_name2id(model, obj.mjOBJ_SITE, f"hole_{cable}_{disk}") >= 0
    assert model.nq == any_design.n_joints
    assert model.ntendon == any_design.n_cables + 4 * n


def test_frames_sites_and_axes_match_forward_kinematics(mj, any_design, rng, random_q):
    """MuJoCo's kinematics at a random q is serpentail's Eqs. 1-3 and Table 1, to 1e-12."""
    from serpentail.mujoco import load_model, tail_index

    model, data = load_model(any_design)
    idx = tail_index(model, any_design)
    for _ in range(3):
        q = random_q(any_design, rng)
        data.qpos[idx.qpos] = q
        mj.mj_kinematics(model, data)
        pose = forward_kinematics(any_design, q)
        n = any_design.n_subsegments
        np.testing.assert_allclose(
            data.xpos[idx.disk_bodies], pose.disk_center_m, atol=GEOMETRY_TOL
        )
        np.testing.assert_allclose(
            data.xmat[idx.disk_bodies].reshape(n, 3, 3), pose.disk2base, atol=GEOMETRY_TOL
        )
        np.testing.assert_allclose(
            data.xpos[idx.joint_bodies], pose.joint_center_m, atol=GEOMETRY_TOL
        )
        np.testing.assert_allclose(
            data.xmat[idx.joint_bodies].reshape(n, 3, 3), pose.joint2base, atol=GEOMETRY_TOL
        )
        # hinge axes and anchors: beta about the joint-center y axis, gamma about its x axis
        np.testing.assert_allclose(data.xaxis[idx.joint_ids], pose.joint_axes, atol=GEOMETRY_TOL)
        np.testing.assert_allclose(
            data.xanchor[idx.joint_ids], pose.joint_origins_m, atol=GEOMETRY_TOL
        )
        holes = hole_positions(any_design, pose)  # (C, N, 3)
        for c, cable in enumerate(any_design.cable_names):
            base = mj.mj_name2id(model, mj.mjtObj.mjOBJ_SITE, f"hole_{cable}_0")
            np.testing.assert_allclose(
                data.site_xpos[base], any_design.arrays.hole_local_m[c], atol=GEOMETRY_TOL
            )
            for disk in range(1, any_design.arrays.cable_end_disk[c] + 1):
                site = mj.mj_name2id(model, mj.mjtObj.mjOBJ_SITE, f"hole_{cable}_{disk}")
                np.testing.assert_allclose(
                    data.site_xpos[site], holes[c, disk - 1], atol=GEOMETRY_TOL
                )
        first, second = spring_anchor_positions(any_design, pose)  # (N, 2, 2, 3)
        for i in range(n):
            for h, kind in enumerate(("beta", "gamma")):
                for s in range(2):
                    name = f"spring_{kind}_{i + 1}_{s + 1}"
                    parent = mj.mj_name2id(model, mj.mjtObj.mjOBJ_SITE, f"{name}_parent")
                    child = mj.mj_name2id(model, mj.mjtObj.mjOBJ_SITE, f"{name}_child")
                    np.testing.assert_allclose(
                        data.site_xpos[parent], first[i, h, s], atol=GEOMETRY_TOL
                    )
                    np.testing.assert_allclose(
                        data.site_xpos[child], second[i, h, s], atol=GEOMETRY_TOL
                    )


def test_masses_centres_of_mass_and_gravity(mj, any_design, rng, random_q):
    from serpentail.mujoco import load_model, tail_index

    model, data = load_model(any_design)
    idx = tail_index(model, any_design)
    bodies = np.stack([idx.joint_bodies, idx.disk_bodies], axis=-1).reshape(-1)
    np.testing.assert_allclose(model.body_mass[bodies], body_masses(any_design), rtol=1e-15)
    np.testing.assert_allclose(
        model.opt.gravity, [-any_design.gravity_m_s2, 0.0, 0.0], rtol=0, atol=0
    )
    q = random_q(any_design, rng)
    data.qpos[idx.qpos] = q
    mj.mj_kinematics(model, data)
    pose = forward_kinematics(any_design, q)
    np.testing.assert_allclose(
        data.xipos[bodies], body_com_positions(any_design, pose), atol=GEOMETRY_TOL
    )
    assert np.all(model.body_inertia[bodies] > 0)


def test_tendon_lengths_and_jacobian_match(mj, any_design, rng, random_q):
    from serpentail.mujoco import load_model, tail_index, tendon_jacobian

    model, data = load_model(any_design)
    idx = tail_index(model, any_design)
    q = random_q(any_design, rng)
    data.qpos[idx.qpos] = q
    mj.mj_forward(model, data)
    np.testing.assert_allclose(
        data.ten_length[idx.cable_tendons], st.cable_lengths(any_design, q), atol=GEOMETRY_TOL
    )
    jac = tendon_jacobian(model, data)
    np.testing.assert_allclose(
        jac[idx.cable_tendons][:, idx.dof], st.cable_jacobian(any_design, q), atol=1e-11
    )
    (springs,) = spring_lengths(any_design, q)  # (2N, 2): beta_1, gamma_1, ...
    mujoco_springs = data.ten_length[idx.spring_tendons].reshape(-1, 2)
    np.testing.assert_allclose(mujoco_springs, springs, atol=GEOMETRY_TOL)


def test_generalized_spring_and_gravity_forces_match(mj, any_design, rng, random_q):
    """qfrc_passive is -dV_spring/dq (preload included); qfrc_bias at rest is dV_grav/dq."""
    from serpentail.mujoco import load_model, tail_index

    model, data = load_model(any_design)
    idx = tail_index(model, any_design)
    q = random_q(any_design, rng)
    data.qpos[idx.qpos] = q
    data.qvel[:] = 0.0
    mj.mj_forward(model, data)
    _, spring_grad = spring_energy(any_design, q, order=1)
    _, gravity_grad = gravity_energy(any_design, forward_kinematics(any_design, q), order=1)
    np.testing.assert_allclose(data.qfrc_passive[idx.dof], -spring_grad, atol=1e-9)
    np.testing.assert_allclose(data.qfrc_bias[idx.dof], gravity_grad, atol=1e-10)


def test_limits_and_commands(mj, paper):
    from serpentail.mujoco import load_model, set_cable_lengths, tail_index

    lengths = section5_lengths(paper, "parallel", 20)
    model, _ = load_model(paper, lengths)
    idx = tail_index(model, paper)
    lim = paper.joint_limit_rad
    np.testing.assert_array_equal(model.jnt_range[idx.joint_ids], [[-lim, lim]] * paper.n_joints)
    assert np.all(model.jnt_limited[idx.joint_ids])
    assert np.all(model.tendon_limited[idx.cable_tendons])
    np.testing.assert_array_equal(model.tendon_range[idx.cable_tendons, 1], lengths)
    np.testing.assert_array_equal(model.tendon_range[idx.cable_tendons, 0], 0.0)
    assert not np.any(model.tendon_limited[idx.spring_tendons.reshape(-1)])
    straight = st.straight_cable_lengths(paper)
    set_cable_lengths(model, paper, straight, idx)
    np.testing.assert_array_equal(model.tendon_range[idx.cable_tendons, 1], straight)
    with pytest.raises(st.CommandError):
        set_cable_lengths(model, paper, straight[:3], idx)


# ---------------------------------------------------------------- balance at serpentail's solution
def _balance_cases(paper, three_segment):
    cases = [(paper, section5_lengths(paper, kind, b)) for kind, b in SECTION5]
    rng = np.random.default_rng(11)
    for design in (paper, three_segment):
        for _ in range(3):
            beta = rng.uniform(-20, 20, design.n_segments)
            gamma = rng.uniform(-20, 20, design.n_segments)
            cases.append((design, st.cable_lengths(design, st.uniform_bend(design, beta, gamma))))
    return cases


def test_mujoco_balances_at_serpentail_solution(mj, paper, three_segment):
    """MuJoCo's springs, gravity, tendon Jacobians and stops, with serpentail's tensions and
    reactions, balance at serpentail's solution (no MuJoCo solver involved)."""
    from serpentail.mujoco import balance_residual, load_model

    worst = 0.0
    for design, lengths in _balance_cases(paper, three_segment):
        eq = st.solve_statics(design, lengths)
        assert eq.success, eq.message
        model, data = load_model(design, lengths)
        residual = balance_residual(
            model, data, design, eq.q, eq.tensions_N, eq.stop_sign, eq.stop_reactions_Nm
        )
        worst = max(worst, float(np.max(np.abs(residual))))
        # the balance is not trivially zero: without the cables it fails
        without = balance_residual(
            model, data, design, eq.q, 0 * eq.tensions_N, eq.stop_sign, eq.stop_reactions_Nm
        )
        if np.any(eq.tensions_N > 0.1):
            assert np.max(np.abs(without)) > 1e-3
    assert worst <= BALANCE_TOL_NM


# ---------------------------------------------------------------- settled equilibria
@pytest.mark.parametrize("kind,b", SECTION5, ids=[f"{k}-{b}" for k, b in SECTION5])
def test_settle_agrees_with_solve_statics_section5(mj, paper, kind, b):
    from serpentail.mujoco import settle

    lengths = section5_lengths(paper, kind, b)
    exact = st.solve_statics(paper, lengths)
    assert exact.success and exact.stable, exact.message
    result = settle(paper, lengths)
    assert result.success, result.message
    assert result.method == "mujoco" and result.stable
    # the commands are mirror-symmetric: the mirror image of a solution is one too
    candidates = [(exact.q, exact.tensions_N), mirror(paper, exact)]
    dq, dt = min((differences(result, q, t) for q, t in candidates), key=lambda d: d[0])
    assert dq <= ANGLE_TOL_DEG and dt <= TENSION_TOL_N, (dq, dt)


def _random_spatial(design, seed, n):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        beta = rng.uniform(-25, 25, design.n_segments)
        gamma = rng.uniform(-25, 25, design.n_segments)
        out.append(st.cable_lengths(design, st.uniform_bend(design, beta, gamma)))
    return out


@pytest.mark.parametrize(
    "design_name,seed,n", [("paper", 3, 6), ("three_segment", 4, 2), ("paper_five", 5, 2)]
)
def test_settle_agrees_with_solve_statics_random_spatial(mj, request, design_name, seed, n):
    from serpentail.mujoco import settle

    design = request.getfixturevalue(design_name)
    for lengths in _random_spatial(design, seed, n):
        exact = st.solve_statics(design, lengths)
        assert exact.success, exact.message
        result = settle(design, lengths)
        assert result.success, result.message
        dq, dt = differences(result, exact.q, exact.tensions_N)
        if dq > ANGLE_TOL_DEG:
            # several stable equilibria exist (docs/model.md); then MuJoCo's must be one that
            # serpentail verifies from MuJoCo's state
            other = st.solve_statics(design, lengths, initial=result.q)
            assert other.success and other.stable, other.message
            dq, dt = differences(result, other.q, other.tensions_N)
        assert dq <= ANGLE_TOL_DEG and dt <= TENSION_TOL_N, (dq, dt)


def test_settle_result_is_a_verified_static_equilibrium(mj, paper):
    from serpentail.mujoco import MUJOCO_TOLERANCES, settle

    lengths = section5_lengths(paper, "parallel", 15)
    result = settle(paper, lengths)
    assert isinstance(result, st.StaticEquilibrium)
    assert result.success and not result.residuals.failures(MUJOCO_TOLERANCES)
    assert result.nit > 0 and result.method == "mujoco"
    assert np.all(result.tensions_N[~result.taut] == 0) and np.all(result.tensions_N >= 0)
    assert np.all(result.stop_reactions_Nm[result.at_limit] >= 0)
    # the reported load on the mount is the tail's weight
    np.testing.assert_allclose(
        result.base_force_N, [-paper.total_mass_kg * paper.gravity_m_s2, 0, 0], atol=1e-9
    )
    # a warm start at the answer settles in fewer steps than the straight start
    again = settle(paper, lengths, initial=result)
    assert again.success and again.nit < result.nit
    assert np.degrees(np.max(np.abs(again.q - result.q))) < 1e-4


def test_base_wrench_from_mujoco_dynamics_is_the_static_load(mj, paper):
    from serpentail.mujoco import base_wrench, load_model, settle, settling_options

    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [10, -5], [8, 12]))
    result = settle(paper, lengths)
    options, _, _ = settling_options(paper)
    model, data = load_model(paper, lengths, options=options)
    data.qpos[:] = result.q
    mj.mj_forward(model, data)
    force, moment = base_wrench(model, data, paper)
    exact = st.solve_statics(paper, lengths)
    np.testing.assert_allclose(force, exact.base_force_N, atol=1e-6)
    np.testing.assert_allclose(moment, exact.base_moment_Nm, atol=1e-6)


def test_settle_rejects_bad_input(mj, paper):
    from serpentail.mujoco import SettleOptions, settle

    with pytest.raises(st.CommandError):
        settle(paper, [0.24] * 3)
    with pytest.raises(st.CommandError):
        settle(paper, st.straight_cable_lengths(paper), initial=np.zeros(3))
    with pytest.raises(st.CommandError):
        SettleOptions(constraint_impedance=1.0)


def test_settle_that_cannot_rest_reports_failure(mj, paper):
    from serpentail.mujoco import SettleOptions, settle

    lengths = section5_lengths(paper, "parallel", 10)
    result = settle(paper, lengths, options=SettleOptions(max_steps=20))
    assert not result.success
    assert "did not come to rest" in result.message


# ---------------------------------------------------------------- compliance, not modelling
COMPLIANCE_CASES = [
    ("straight", None),  # no stops
    ("spatial", ([10.0, -5.0], [8.0, 12.0])),  # no stops, out of plane
    ("parallel 20", ([20.0, 20.0], [0.0, 0.0])),  # joints on stops
]


@pytest.mark.parametrize("name,bend", COMPLIANCE_CASES, ids=[c[0] for c in COMPLIANCE_CASES])
def test_discrepancy_is_soft_constraint_compliance(mj, paper, name, bend):
    """What is left of the MuJoCo-serpentail difference is MuJoCo's soft constraints.

    MuJoCo's limit constraints give by ``(1 - d)`` (solimp impedance ``d``): the taut cables
    stretch and the stops are penetrated in proportion to ``1 - d``, and so does the
    discrepancy.  A modelling error would not shrink with ``1 - d``.  Where no joint sits
    on a stop, serpentail commanded with MuJoCo's stretched cable lengths reproduces
    MuJoCo's state to the rest tolerance: the stretch explains the whole difference.
    """
    from serpentail.mujoco import SettleOptions, settle

    if bend is None:
        lengths = st.straight_cable_lengths(paper)
    else:
        lengths = st.cable_lengths(paper, st.uniform_bend(paper, *bend))
    exact = st.solve_statics(paper, lengths)
    found = {}
    for impedance in (0.999, 0.9999):
        opts = SettleOptions(constraint_impedance=impedance, rest_tolerance_Nm=1e-10)
        result = settle(paper, lengths, options=opts)
        assert result.success, result.message
        stretch = np.max((result.cable_lengths_m - lengths)[result.taut])
        dq, dt = differences(result, exact.q, exact.tensions_N)
        found[impedance] = (dq, dt, stretch, result)
    (dq_soft, dt_soft, s_soft, _), (dq_hard, dt_hard, s_hard, hard) = found.values()
    assert dq_hard <= ANGLE_TOL_DEG and dt_hard <= TENSION_TOL_N
    # (1 - 0.999) / (1 - 0.9999) = 10: stretch and discrepancy shrink tenfold
    assert 0 < s_hard and s_soft / s_hard == pytest.approx(10.0, rel=0.05)
    assert dq_soft / dq_hard == pytest.approx(10.0, rel=0.1)
    assert dt_soft / dt_hard == pytest.approx(10.0, rel=0.1)
    if not np.any(exact.at_limit):
        stretched = np.where(hard.taut, hard.cable_lengths_m, lengths)
        replay = st.solve_statics(paper, stretched, initial=exact)
        assert replay.success, replay.message
        dq, dt = differences(hard, replay.q, replay.tensions_N)
        assert dq < 1e-6 and dt < 1e-6, (dq, dt)  # 1000x tighter than ANGLE_TOL_DEG


# ---------------------------------------------------------------- docstrings and the CLI
def test_docstring_examples_of_the_subpackage(mj):
    import serpentail.mujoco.mjcf
    import serpentail.mujoco.settling

    for module in (serpentail.mujoco.mjcf, serpentail.mujoco.settling):
        assert doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE).failed == 0


def test_cli_export_writes_a_loadable_model(mj, paper, tmp_path, capsys):
    out = tmp_path / "tail.xml"
    code = main(["export-mjcf", "--bend-deg", "10", "-10", "5", "0", "-o", str(out)])
    assert code == 0
    assert "wrote" in capsys.readouterr().out
    model = mj.MjModel.from_xml_path(str(out))
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [10, -10], [5, 0]))
    for c, cable in enumerate(paper.cable_names):
        t = mj.mj_name2id(model, mj.mjtObj.mjOBJ_TENDON, f"cable_{cable}")
        assert model.tendon_range[t, 1] == pytest.approx(lengths[c], abs=1e-15)


def test_cli_export_default_file_and_lengths(mj, paper, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    lengths_mm = [230.0, 245.0, 245.0, 480.0, 470.0, 470.0]
    args = ["export-mjcf", "--lengths-mm", *map(str, lengths_mm), "--damping", "0.01"]
    assert main(args) == 0
    model = mj.MjModel.from_xml_path(str(tmp_path / "tail.xml"))
    np.testing.assert_allclose(model.tendon_range[: paper.n_cables, 1] * 1e3, lengths_mm)
    assert np.all(model.dof_damping == 0.01)
    assert not list(tmp_path.glob(".*tmp"))  # the atomic write left nothing behind


def test_cli_export_bad_input(tmp_path, capsys):
    assert main(["export-mjcf", "--lengths-mm", "1", "2", "-o", str(tmp_path / "t.xml")]) == 2
    assert "6 lengths" in capsys.readouterr().err
    assert main(["export-mjcf", "-o", str(tmp_path / "missing" / "t.xml")]) == 2
    assert main(["export-mjcf", "--timestep-ms", "0", "-o", str(tmp_path / "t.xml")]) == 2
    assert not (tmp_path / "t.xml").exists()


def test_cli_export_as_a_user_runs_it(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "serpentail.cli", "export-mjcf", "-o", "tail.xml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count("\n") == 1 and "tail.xml" in proc.stdout
    assert 'name="gamma_6"' in (tmp_path / "tail.xml").read_text()
    assert math.isfinite(float(proc.stdout.split("1-1 ")[1].split(",")[0]))
