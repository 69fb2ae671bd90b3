"""The workspace: every point a certified stable equilibrium, bounds, mirror, seed, CLI.

The checks read each held point back through the model layer's numpy references
(forward kinematics, cable paths, the tip-to-base force recursion), which share no code
with the compiled solver that produced it.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import serpentail as st
from serpentail.cli.app import main
from serpentail.inverse.sampling import LINE_STEPS, sample_plan
from serpentail.model.gravity import tail_com
from serpentail.model.loads import joint_moments

DESIGN = st.TailDesign.paper()
#: Residual allowed of an independent re-check: far above the solver's tolerances
#: (1e-8 N m, 1e-10 m), far below any physical moment or length of the tail.
MOMENT_TOL_NM = 1e-7
LENGTH_TOL_M = 1e-9
#: The paper's tail: cables 1-2 <-> 1-3 and 2-2 <-> 2-3 swap under y -> -y (docs/model.md).
MIRRORED_CABLES = {
    "1-1": "1-1",
    "1-2": "1-3",
    "1-3": "1-2",
    "2-1": "2-1",
    "2-2": "2-3",
    "2-3": "2-2",
}


@pytest.fixture(scope="module")
def ws():
    return st.workspace(DESIGN, samples=6 * LINE_STEPS, seed=0, progress=False)


@pytest.fixture(scope="module")
def bounded():
    return st.workspace(
        DESIGN, samples=8 * LINE_STEPS, tension_min_N=0.5, tension_max_N=30.0, progress=False
    )


def _check_equilibrium(design, q, lengths, tensions):
    """An equilibrium, read back through the model layer: moments, paths, signs, limits."""
    lim = design.joint_limit_rad
    assert np.all(np.abs(q) <= lim + 1e-10)
    moments = joint_moments(design, q, tensions)
    on_stop = np.abs(q) >= lim - 1e-9
    assert np.all(np.abs(moments[~on_stop]) <= MOMENT_TOL_NM), moments
    # at a stop the internal moment equals the stop's reaction, which pushes back into range
    assert np.all(moments[on_stop] * np.sign(q[on_stop]) >= -MOMENT_TOL_NM)
    paths = st.cable_lengths(design, q)
    assert np.all(paths <= lengths + LENGTH_TOL_M)  # no cable longer than its command
    assert np.all(tensions >= -1e-8)
    taut = tensions > 1e-8
    assert np.all(np.abs(paths[taut] - lengths[taut]) <= LENGTH_TOL_M)  # complementarity


# ---------------------------------------------------------------------- every point
def test_every_point_is_a_certified_stable_equilibrium_at_its_point(ws):
    assert ws.held > 0.9 * ws.samples  # the paper's tail holds nearly every command
    pose = st.forward_kinematics(DESIGN, ws.q)
    np.testing.assert_allclose(pose.tip_position_m, ws.points_m, rtol=0, atol=1e-12)
    for k in range(ws.held):
        _check_equilibrium(DESIGN, ws.q[k], ws.commanded_lengths_m[k], ws.tensions_N[k])
    for k in range(0, ws.held, 7):  # and the solver's own certificate, from that point
        eq = st.solve_statics(DESIGN, ws.commanded_lengths_m[k], ws.q[k])
        assert eq.success and eq.stable, eq.message
        np.testing.assert_allclose(eq.q, ws.q[k], atol=1e-7)
        np.testing.assert_allclose(eq.tensions_N, ws.tensions_N[k], atol=1e-6)


def test_com_points_are_the_com_of_each_equilibrium():
    com = st.workspace(DESIGN, kind="com", samples=LINE_STEPS + 5, progress=False)
    assert com.kind == "com" and com.held > 0
    pose = st.forward_kinematics(DESIGN, com.q)
    np.testing.assert_allclose(tail_com(DESIGN, pose), com.points_m, rtol=0, atol=1e-12)
    np.testing.assert_allclose(com.points_m, com.com_m)


def test_the_base_moment_is_the_weight_times_the_com_lever(ws):
    weight = np.array([-DESIGN.total_mass_kg * DESIGN.gravity_m_s2, 0.0, 0.0])  # along -x
    np.testing.assert_allclose(ws.base_moment_Nm, np.cross(ws.com_m, weight), atol=1e-9)
    env = ws.base_moment_envelope_Nm
    assert np.all(np.abs(env[0]) <= 1e-9)  # no moment about the vertical
    assert np.all(env[:, 0] <= env[:, 1])
    d = ws.to_dict()
    assert d["base_moment_envelope_Nm"]["y"] == pytest.approx(list(env[1]))


def test_extent_and_hull(ws):
    length = (DESIGN.disk_to_joint_m + DESIGN.joint_to_disk_m) * DESIGN.n_subsegments
    assert np.all(np.linalg.norm(ws.points_m, axis=1) <= length + 1e-12)  # within reach
    ext = ws.extent_m
    box = np.prod(ext[:, 1] - ext[:, 0])
    assert 0 < ws.hull_volume_m3 <= box  # the hull lies inside the bounding box
    assert ws.hull_volume_m3 <= 4 / 3 * np.pi * length**3
    d = ws.to_dict()
    assert d["hull_volume_mm3"] == pytest.approx(ws.hull_volume_m3 * 1e9)
    assert d["extent_mm"]["z"] == pytest.approx([ext[2, 0] * 1e3, ext[2, 1] * 1e3])
    assert d["held"] + sum(d["rejected"].values()) == d["samples"] == 6 * LINE_STEPS


# ---------------------------------------------------------------------- bounds
def test_tension_bounds_hold_and_no_cable_is_slack(bounded):
    assert bounded.held > 0
    assert bounded.rejected["below_min_tension"] > 0  # sagging commands leave cables slack
    assert np.all(bounded.tensions_N >= 0.5 - 1e-8)
    assert np.all(bounded.tensions_N <= 30.0 + 1e-8)
    np.testing.assert_allclose(bounded.max_tension_N, bounded.tensions_N.max(axis=1))
    paths = st.cable_lengths(DESIGN, bounded.q)
    np.testing.assert_allclose(paths, bounded.commanded_lengths_m, rtol=0, atol=LENGTH_TOL_M)
    for k in range(bounded.held):
        _check_equilibrium(
            DESIGN, bounded.q[k], bounded.commanded_lengths_m[k], bounded.tensions_N[k]
        )


def test_an_upper_bound_rejects_the_high_tensions(ws):
    cap = float(np.median(ws.max_tension_N))
    capped = st.workspace(DESIGN, samples=ws.samples, tension_max_N=cap, progress=False)
    assert np.all(capped.max_tension_N <= cap + 1e-8)
    assert capped.rejected["above_max_tension"] == int(np.sum(ws.max_tension_N > cap + 1e-8))


def test_an_impossible_bound_holds_nothing():
    none = st.workspace(DESIGN, samples=LINE_STEPS, tension_min_N=500.0, progress=False)
    assert none.held == 0 and none.rejected["below_min_tension"] == LINE_STEPS
    assert none.hull_volume_m3 is None and np.isnan(none.extent_m).all()
    assert none.to_csv().count("\n") == 1  # the header only


# ---------------------------------------------------------------------- mirror
def test_the_mirrored_point_of_each_sample_is_held(ws):
    """y -> -y: the mirrored commands hold the mirrored configuration, stable."""
    names = DESIGN.cable_names
    swap = [names.index(MIRRORED_CABLES[n]) for n in names]
    flip_gamma = np.tile([1.0, -1.0], DESIGN.n_subsegments)
    for k in range(0, ws.held, 3):
        lengths = ws.commanded_lengths_m[k][swap]
        eq = st.solve_statics(DESIGN, lengths, flip_gamma * ws.q[k])
        assert eq.success and eq.stable, eq.message
        x, y, z = ws.points_m[k]
        np.testing.assert_allclose(eq.tip_position_m, [x, -y, z], atol=1e-9)
        np.testing.assert_allclose(eq.tensions_N, ws.tensions_N[k][swap], atol=1e-6)
        _check_equilibrium(DESIGN, eq.q, lengths, eq.tensions_N)


def test_the_mirrored_design_values_are_those_of_the_symmetry_module():
    from serpentail.statics.symmetry import design_mirrors

    (mirror,) = design_mirrors(DESIGN)
    names = DESIGN.cable_names
    assert mirror.name == "gamma"
    assert [names[i] for i in mirror.cable_permutation] == [MIRRORED_CABLES[n] for n in names]


# ---------------------------------------------------------------------- seed
def test_the_same_seed_gives_the_same_commands_and_points(ws):
    again = st.workspace(DESIGN, samples=ws.samples, seed=0, progress=False)
    assert np.array_equal(again.sample, ws.sample)
    assert np.array_equal(again.commanded_lengths_m, ws.commanded_lengths_m)
    np.testing.assert_allclose(again.points_m, ws.points_m, rtol=0, atol=1e-12)
    other = sample_plan(DESIGN, ws.samples, seed=1)
    assert not np.allclose(other.lengths_m, sample_plan(DESIGN, ws.samples, 0).lengths_m)


def test_a_larger_workspace_extends_a_smaller_one():
    small, large = sample_plan(DESIGN, 4 * LINE_STEPS), sample_plan(DESIGN, 9 * LINE_STEPS)
    assert np.array_equal(small.lengths_m, large.lengths_m[: 4 * LINE_STEPS])
    assert list(small.family[::LINE_STEPS]) == ["bend", "joint", "bend", "joint"]


def test_the_sampled_commands_are_feasible_from_their_start():
    plan = sample_plan(DESIGN, 4 * LINE_STEPS + 3)  # a last line cut short
    assert len(plan.lengths_m) == 4 * LINE_STEPS + 3 and len(plan.lines()) == 5
    assert np.all(np.abs(plan.q_start) <= DESIGN.joint_limit_rad)
    slack = plan.lengths_m - st.cable_lengths(DESIGN, plan.q_start)
    bend, joint = slack[plan.family == "bend"], slack[plan.family == "joint"]
    assert np.all(bend >= 0.0) and np.all(bend <= plan.offset_max_m + 1e-15)  # let out
    assert np.all(joint <= 0.0) and np.all(joint >= -plan.pretension_max_m - 1e-15)  # pulled
    assert np.all(plan.pretension_max_m <= 0.005)  # a few mm at most [m]
    steps = np.diff(plan.q_start[:LINE_STEPS], axis=0)  # one coordinate varies along a line
    assert np.all(np.count_nonzero(steps, axis=1) <= DESIGN.n_subsegments)


# ---------------------------------------------------------------------- arguments
@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"kind": "knee"}, "kind = 'knee'"),
        ({"samples": 0}, "samples = 0"),
        ({"samples": 2.5}, "samples = 2.5"),
        ({"seed": -1}, "seed = -1"),
        ({"tension_min_N": -1.0}, "tension_min_N = -1 N"),
        ({"tension_min_N": 2.0, "tension_max_N": 1.0}, "tension_max_N = 1 N"),
    ],
)
def test_bad_arguments_raise_one_clear_error(kwargs, needle):
    with pytest.raises(st.CommandError, match=needle.replace("(", r"\(")):
        st.workspace(DESIGN, **kwargs)


# ---------------------------------------------------------------------- CLI
def test_cli_writes_the_files(tmp_path, capsys):
    out = tmp_path / "ws"
    assert main(["workspace", "--samples", "40", "--seed", "3", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "samples held" in text and "convex hull" in text and "base moment y" in text
    for name in ("points.csv", "workspace.png", "workspace.svg", "summary.json"):
        assert (out / name).stat().st_size > 0
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "points.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == summary["held"] and summary["samples"] == 40 and summary["seed"] == 3
    for key in ("tip_x_mm", "L_1-1_mm", "L_2-3_mm", "max_tension_N", "T_2-3_N", "beta_6_deg"):
        assert key in rows[0]
    ws = st.workspace(DESIGN, samples=40, seed=3, progress=False)
    assert float(rows[0]["tip_z_mm"]) == pytest.approx(ws.points_m[0, 2] * 1e3, abs=1e-9)
    assert float(rows[0]["L_1-1_mm"]) == pytest.approx(ws.commanded_lengths_m[0, 0] * 1e3)


def test_cli_exit_3_when_nothing_is_held(tmp_path, capsys):
    out = tmp_path / "none"
    code = main(["workspace", "--samples", "8", "--min-tension-N", "500", "--out", str(out)])
    assert code == 3
    assert (out / "points.csv").exists() and (out / "workspace.png").exists()
    assert "none of the 8 sampled commands" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--samples", "0"], "--samples = 0"),
        (["--samples", "many"], "invalid int value"),
        (["--seed", "-2"], "--seed = -2"),
        (["--min-tension-N", "-1"], "--min-tension-N = -1 N"),
        (["--min-tension-N", "nan"], "--min-tension-N = nan N"),
        (["--min-tension-N", "2", "--max-tension-N", "1"], "--max-tension-N = 1 N"),
        (["--kind", "knee"], "invalid choice"),
    ],
)
def test_cli_bad_flags_one_line_exit_2(args, needle, tmp_path, capsys):
    assert main(["workspace", *args, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and needle in err and "Traceback" not in err
    assert not (tmp_path / "x").exists()


def test_cli_needs_an_output_folder(capsys):
    assert main(["workspace", "--samples", "4"]) == 2
    assert "--out" in capsys.readouterr().err


def test_a_read_only_configuration_is_a_valid_start(ws):
    """The result's arrays are read-only; passing one as a start must still work."""
    assert not ws.q.flags.writeable
    eq = st.solve_statics(DESIGN, ws.commanded_lengths_m[0], ws.q[0])
    assert eq.success and eq.stable


def test_a_symmetric_command_gets_the_answer_of_the_mirror_rule():
    """Antagonistic 30 deg is mirror-symmetric with two mirror-image answers (gamma -> -gamma).

    Whichever one a line ends on, the workspace keeps the one whose first clearly non-zero
    gamma is positive (docs/model.md, "Mirror-symmetric answers").
    """
    import sys

    canonical = sys.modules["serpentail.inverse.workspace"]._canonical
    lengths = st.cable_lengths(DESIGN, st.uniform_bend(DESIGN, [30, -30], [0, 0]))
    flip_gamma = np.tile([1.0, -1.0], DESIGN.n_subsegments)
    first = st.solve_statics(DESIGN, lengths)
    image = st.solve_statics(DESIGN, lengths, flip_gamma * first.q)
    assert first.success and image.success
    assert np.max(np.abs(first.gamma_deg)) > 0.1  # not planar: two distinct answers
    np.testing.assert_allclose(image.q, flip_gamma * first.q, atol=1e-9)
    kept = [canonical(DESIGN, eq) for eq in (first, image)]
    for eq in kept:
        assert eq.success and eq.stable
        assert eq.gamma_rad[np.flatnonzero(np.abs(eq.gamma_rad) > 1e-6)[0]] > 0
    np.testing.assert_allclose(kept[0].q, kept[1].q, atol=1e-7)  # one answer, either way
