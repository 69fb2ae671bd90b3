"""The viewer's scene description, without a browser (serpentail.viewer.state, .scene).

The geometry is checked against the model's kinematics and against analytic facts (link
lengths, cable paths through their holes, the mount carrying the tail's weight), the
slack flags against the tensions and lengths, and a failed solve must give a message,
never an exception.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import serpentail as st
from serpentail.cli.app import main
from serpentail.viewer.scene import TENSION_COLORS, dashes, polyline_segments, tension_colors
from serpentail.viewer.state import Command, ViewerState, inverse_solver, nice_ceiling

DESIGN = st.TailDesign.paper()


def bend(beta, gamma=(0.0, 0.0)) -> Command:
    return Command(tuple(beta), tuple(gamma), (0.0,) * DESIGN.n_cables)


def offsets(values) -> Command:
    return Command((0.0, 0.0), (0.0, 0.0), tuple(values), mode="lengths")


@pytest.fixture(scope="module")
def state():
    return ViewerState(DESIGN)


def test_baseline_panel_shows_paper_tension(state):
    scene = state.update(Command.straight(DESIGN))
    assert scene.success
    # the README's baseline (the paper prints 14.36 N and 1.89 N)
    assert "| 1-1 | 14.37 | taut |" in scene.panel_markdown()
    assert "| 2-2 | 1.89 | taut |" in scene.panel_markdown()
    assert "`serpentail solve --bend-deg 0 0 0 0`" in scene.panel_markdown()


@pytest.mark.parametrize("command", [bend((10.0, -5.0)), bend((4.0, 8.0), (6.0, -3.0))])
def test_geometry_follows_the_kinematics(state, command):
    scene = state.update(command)
    assert scene.success
    eq = scene.equilibrium
    pose = st.forward_kinematics(DESIGN, eq.q)
    np.testing.assert_allclose(scene.disk_center_m[1:], pose.disk_center_m, atol=1e-15)
    np.testing.assert_allclose(scene.disk2base[1:], pose.disk2base, atol=1e-15)
    np.testing.assert_array_equal(scene.disk_center_m[0], np.zeros(3))
    # backbone: base plate -> joint -> disk -> joint ..., with the design's two lengths
    pieces = np.linalg.norm(np.diff(scene.link_polyline_m, axis=0), axis=1)
    expected = np.tile([DESIGN.disk_to_joint_m, DESIGN.joint_to_disk_m], DESIGN.n_subsegments)
    np.testing.assert_allclose(pieces, expected, rtol=1e-12)
    np.testing.assert_allclose(scene.link_polyline_m[-1], eq.tip_position_m, atol=1e-15)
    # every cable starts at its base-plate hole (on the hole circle, in the base plane) and
    # its polyline length is its path length
    for c, points in enumerate(scene.cable_polylines_m):
        assert points[0, 2] == 0.0
        assert math.isclose(np.hypot(*points[0, :2]), DESIGN.hole_radius_m, rel_tol=1e-12)
        length = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
        assert math.isclose(length, eq.cable_lengths_m[c], rel_tol=1e-12)
        assert len(points) == DESIGN.arrays.cable_end_disk[c] + 1


@pytest.mark.parametrize("command", [bend((0.0, 0.0)), bend((10.0, 0.0)), bend((-20.0, 15.0))])
def test_slack_flags_match_tensions_and_lengths(state, command):
    scene = state.update(command)
    assert scene.success
    eq = scene.equilibrium
    lengths = np.array(
        [np.linalg.norm(np.diff(p, axis=0), axis=1).sum() for p in scene.cable_polylines_m]
    )
    for c in range(DESIGN.n_cables):
        if scene.slack[c]:
            assert scene.tensions_N[c] == 0.0
            assert lengths[c] <= eq.commanded_lengths_m[c] + 1e-10
        else:
            assert scene.tensions_N[c] >= 0.0
            assert abs(lengths[c] - eq.commanded_lengths_m[c]) <= 1e-9
    table = scene.panel_markdown()
    for name, t, slack in zip(DESIGN.cable_names, scene.tensions_N, scene.slack, strict=True):
        assert f"| {name} | {t:.2f} | {'slack' if slack else 'taut'} |" in table


def test_stop_marks_are_the_joints_on_their_limits(state):
    scene = state.update(bend((10.0, 0.0)))  # an S-shape with joints on their stops
    assert scene.success and scene.stop_joints
    limit = DESIGN.joint_limit_rad
    q = scene.equilibrium.q
    on_stop = {2 * i + (axis == "gamma") for i, axis, _ in scene.stop_joints}
    for m in range(DESIGN.n_joints):
        if m in on_stop:
            assert math.isclose(abs(q[m]), limit, rel_tol=1e-9)
        else:
            assert abs(q[m]) < limit
    # a stop only pushes
    assert all(r >= 0.0 for _, _, r in scene.stop_joints)


def test_base_force_is_the_weight_and_the_arrows_are_scaled_to_the_robot(state):
    scene = state.update(bend((6.0, -3.0)))
    weight = DESIGN.total_mass_kg * DESIGN.gravity_m_s2
    # cables end in the base: the mount carries exactly the weight, along -x
    np.testing.assert_allclose(scene.base_force_N, [-weight, 0.0, 0.0], atol=1e-9)
    length = (DESIGN.disk_to_joint_m + DESIGN.joint_to_disk_m) * DESIGN.n_subsegments
    assert math.isclose(np.linalg.norm(scene.force_arrow_m), 0.4 * length, rel_tol=1e-9)
    m_ref = weight * length
    arrow = scene.moment_arrow_m / (0.4 * length)
    np.testing.assert_allclose(arrow, scene.base_moment_Nm / m_ref, rtol=1e-12, atol=1e-15)
    # the moment of the weight about the base origin: COM x gravity force
    np.testing.assert_allclose(
        scene.base_moment_Nm, np.cross(scene.com_m, [-weight, 0.0, 0.0]), atol=1e-9
    )


def test_ghost_is_the_uniform_bend(state):
    scene = state.update(bend((8.0, -4.0), (2.0, 0.0)))
    q = st.uniform_bend(DESIGN, [8.0, -4.0], [2.0, 0.0])
    pose = st.forward_kinematics(DESIGN, q)
    np.testing.assert_allclose(scene.ghost_polyline_m[2::2], pose.disk_center_m, atol=1e-15)
    # in cable mode the ghost is the kinematic model's uniform bend of those lengths
    lengths = st.cable_lengths(DESIGN, q)
    off = (lengths - st.straight_cable_lengths(DESIGN)) * 1e3
    scene2 = state.update(offsets(off))
    np.testing.assert_allclose(scene2.ghost_polyline_m, scene.ghost_polyline_m, atol=1e-9)


def test_planar_and_unstable_flags(state):
    assert state.update(bend((5.0, 5.0))).planar
    scene = state.update(bend((5.0, 5.0), (10.0, 0.0)))
    assert not scene.planar
    assert "non-planar" in scene.panel_markdown()


def test_infeasible_command_gives_message_and_nearest_command(state):
    good = state.update(bend((5.0, 0.0)))
    # shorten two cables of segment 1 by 60 mm each: they pull against each other
    bad = state.update(offsets([-60.0, -60.0, 0.0, 0.0, 0.0, 0.0]))
    assert not bad.success
    assert bad.status == "infeasible"
    assert bad.message and "\n" not in bad.message
    assert "NO EQUILIBRIUM" in bad.panel_markdown()
    # the drawn shape stays the last verified equilibrium, and stays the warm start
    np.testing.assert_array_equal(bad.disk_center_m, good.disk_center_m)
    assert state.last is good.equilibrium
    # the nearest feasible command can be met
    nearest = bad.nearest_offsets_mm
    assert nearest is not None
    lengths = st.straight_cable_lengths(DESIGN) + np.array(nearest) * 1e-3
    assert st.solve_statics(DESIGN, lengths).success


@pytest.mark.parametrize(
    "command",
    [
        bend((40.0, 0.0)),  # past the 35 deg joint limit
        offsets([float("nan"), 0.0, 0.0, 0.0, 0.0, 0.0]),
        offsets([-1e3, 0.0, 0.0, 0.0, 0.0, 0.0]),  # a negative length
    ],
)
def test_bad_commands_never_raise(state, command):
    scene = state.update(command)
    assert not scene.success
    assert scene.message and "\n" not in scene.message
    assert scene.tensions_N.shape == (DESIGN.n_cables,)


def test_cli_arguments_reproduce_the_command():
    command = offsets([1.25, -3.5, 0.0, 2.0, 0.1, -0.3])
    args = command.cli_arguments(DESIGN).split()
    assert args[0] == "--lengths-mm"
    mm = np.array([float(v) for v in args[1:]])
    np.testing.assert_allclose(mm * 1e-3, command.lengths_m(DESIGN), atol=1e-9)
    assert bend((2.5, 0.0), (0.0, -1.0)).cli_arguments(DESIGN) == "--bend-deg 2.5 0 0 -1"


def test_dashes_lie_on_the_polyline_with_the_duty_cycle():
    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1], [0.05, 0.0, 0.1]])
    segs = dashes(points, 0.004, 0.006)
    assert segs.shape[1:] == (2, 3)
    drawn = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1).sum()
    assert math.isclose(drawn, 0.15 * 0.4, rel_tol=0.05)
    # every dash lies on one of the two straight pieces
    on_first = np.all(np.abs(segs[..., :2]) < 1e-15, axis=(1, 2))
    on_second = np.all(np.abs(segs[..., 2] - 0.1) < 1e-15, axis=1)
    assert np.all(on_first | on_second)
    assert polyline_segments(points).shape == (2, 2, 3)


def test_tension_colors_and_scale():
    np.testing.assert_allclose(tension_colors(0.0, 10.0), TENSION_COLORS[0])
    np.testing.assert_allclose(tension_colors(10.0, 10.0), TENSION_COLORS[-1])
    np.testing.assert_allclose(tension_colors(25.0, 10.0), TENSION_COLORS[-1])  # clipped
    assert [nice_ceiling(v) for v in (0.9, 1.0, 1.2, 2.2, 3.0, 14.37, 60.0)] == [
        1.0,
        1.0,
        2.0,
        2.5,
        5.0,
        20.0,
        100.0,
    ]


def test_target_mode_hook_follows_the_library():
    assert (inverse_solver() is None) == (not hasattr(st, "solve_inverse"))


def test_view_without_viser_says_how_to_install(monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "viser", None)  # `import viser` raises ImportError
    assert main(["view", "--client", "viser", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "pip install 'serpentail[viewer]'" in err


def test_view_rejects_a_bad_port(capsys):
    assert main(["view", "--port", "70000"]) == 2
    assert "--port 70000" in capsys.readouterr().err
