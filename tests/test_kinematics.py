"""Forward kinematics, cable path lengths and spring lengths against hand computations."""

from __future__ import annotations

import numpy as np
import pytest

from serpentail import (
    cable_lengths,
    forward_kinematics,
    join_angles,
    split_angles,
    straight_cable_lengths,
)
from serpentail.model.cables import cable_lengths_from_holes
from serpentail.model.rotations import rot_x, rot_y
from serpentail.model.springs import spring_anchor_positions, spring_lengths

Z = np.array([0.0, 0.0, 1.0])


def hand_ry(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def hand_rx(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


# --------------------------------------------------------------------------- straight tail
def test_straight_tail_tip(any_design):
    d = any_design
    pose = forward_kinematics(d, np.zeros(d.n_joints))
    n, a, b = d.n_subsegments, d.disk_to_joint_m, d.joint_to_disk_m
    np.testing.assert_allclose(pose.tip_position_m, [0.0, 0.0, n * (a + b)], atol=1e-15)
    np.testing.assert_allclose(pose.tip_rotation, np.eye(3), atol=1e-15)
    i = np.arange(n)
    np.testing.assert_allclose(pose.joint_center_m[:, 2], i * (a + b) + a, atol=1e-15)
    np.testing.assert_allclose(pose.disk_center_m[:, 2], (i + 1) * (a + b), atol=1e-15)
    np.testing.assert_allclose(pose.joint_center_m[:, :2], 0.0, atol=1e-15)
    np.testing.assert_allclose(pose.disk_center_m[:, :2], 0.0, atol=1e-15)


def test_paper_tip_is_480_mm(paper):
    pose = forward_kinematics(paper, np.zeros(12))
    assert pose.tip_position_m[2] == pytest.approx(0.480, abs=1e-15)


# --------------------------------------------------------------------------- single joints
@pytest.mark.parametrize("k", [0, 2, 4])
@pytest.mark.parametrize("theta_deg", [20.0, -33.0])
def test_single_beta_bend_rotates_downstream_about_joint_center(paper, k, theta_deg):
    """Only beta_k bends: everything beyond joint center k turns about its y axis."""
    a, b = paper.disk_to_joint_m, paper.joint_to_disk_m
    n = paper.n_subsegments
    th = np.radians(theta_deg)
    q = np.zeros(2 * n)
    q[2 * k] = th
    pose = forward_kinematics(paper, q)
    center = np.array([0.0, 0.0, k * (a + b) + a])  # joint center k does not move
    s, c = np.sin(th), np.cos(th)
    for i in range(n):
        if i < k:
            exp_jnt = [0.0, 0.0, i * (a + b) + a]
            exp_dsk = [0.0, 0.0, (i + 1) * (a + b)]
            exp_rot = np.eye(3)
        else:
            ell_jnt = (i - k) * (a + b)  # distance from joint center k, along the bent axis
            ell_dsk = b + (i - k) * (a + b)
            exp_jnt = center + ell_jnt * np.array([s, 0.0, c])
            exp_dsk = center + ell_dsk * np.array([s, 0.0, c])
            exp_rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        np.testing.assert_allclose(pose.joint_center_m[i], exp_jnt, atol=1e-15)
        np.testing.assert_allclose(pose.disk_center_m[i], exp_dsk, atol=1e-15)
        np.testing.assert_allclose(pose.disk2base[i], exp_rot, atol=1e-15)
        np.testing.assert_allclose(pose.joint2base[i], exp_rot, atol=1e-15)
    # positive beta bends the tail toward +x (docs/model.md, "Frames")
    assert np.sign(pose.tip_position_m[0]) == np.sign(th)
    assert pose.tip_position_m[1] == pytest.approx(0.0, abs=1e-15)


def test_single_gamma_bend(paper):
    """gamma_k turns about the joint center's x axis: +gamma sends +z toward -y."""
    a, b = paper.disk_to_joint_m, paper.joint_to_disk_m
    k, g = 1, np.radians(25.0)
    q = np.zeros(12)
    q[2 * k + 1] = g
    pose = forward_kinematics(paper, q)
    center = np.array([0.0, 0.0, k * (a + b) + a])
    np.testing.assert_allclose(pose.joint_center_m[k], center, atol=1e-15)
    np.testing.assert_allclose(pose.joint2base[k], np.eye(3), atol=1e-15)
    ell = b + (5 - k) * (a + b)
    np.testing.assert_allclose(
        pose.tip_position_m, center + ell * np.array([0.0, -np.sin(g), np.cos(g)]), atol=1e-15
    )
    np.testing.assert_allclose(pose.tip_rotation, hand_rx(g), atol=1e-15)


def test_beta_then_gamma_about_the_new_x_axis(paper):
    """Universal joint: R = R_y(beta) R_x(gamma), so R z = (c_g s_b, -s_g, c_g c_b)."""
    a, b = paper.disk_to_joint_m, paper.joint_to_disk_m
    be, ga = np.radians(30.0), np.radians(-20.0)
    q = np.zeros(12)
    q[0], q[1] = be, ga
    pose = forward_kinematics(paper, q)
    axis = np.array([np.cos(ga) * np.sin(be), -np.sin(ga), np.cos(ga) * np.cos(be)])
    ell = b + 5 * (a + b)
    np.testing.assert_allclose(pose.tip_position_m, [0, 0, a] + ell * axis, atol=1e-15)
    np.testing.assert_allclose(pose.tip_rotation, hand_ry(be) @ hand_rx(ga), atol=1e-15)
    # the gamma axis is the joint center's x axis, turned by beta
    np.testing.assert_allclose(pose.joint_axes[1], [np.cos(be), 0.0, -np.sin(be)], atol=1e-15)
    np.testing.assert_allclose(pose.joint_axes[0], [0.0, 1.0, 0.0], atol=1e-15)


# --------------------------------------------------------------------------- rotations
def test_elementary_rotations_match_hand_matrices(rng):
    for t in rng.uniform(-np.pi, np.pi, 7):
        np.testing.assert_allclose(rot_y(t), hand_ry(t), atol=1e-15)
        np.testing.assert_allclose(rot_x(t), hand_rx(t), atol=1e-15)
    # positive beta bends the axis toward +x
    np.testing.assert_allclose(rot_y(np.pi / 2) @ Z, [1.0, 0.0, 0.0], atol=1e-15)


def test_rotations_are_proper_orthonormal(any_design, rng, random_q):
    t = rng.uniform(-np.pi, np.pi, (4, 3))
    pose = forward_kinematics(any_design, random_q(any_design, rng, size=4))
    for r in (rot_y(t), rot_x(t), pose.disk2base, pose.joint2base):
        eye = np.broadcast_to(np.eye(3), r.shape)
        np.testing.assert_allclose(np.swapaxes(r, -1, -2) @ r, eye, atol=1e-13)
        np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-13)


# --------------------------------------------------------------------------- batching
def test_forward_kinematics_batch_equals_per_sample(any_design, rng, random_q):
    d = any_design
    qs = random_q(d, rng, size=(5, 3))
    assert qs.shape == (5, 3, d.n_joints)
    batch = forward_kinematics(d, qs)
    lengths = cable_lengths(d, qs)
    assert batch.disk_center_m.shape == (5, 3, d.n_subsegments, 3)
    assert batch.disk2base.shape == (5, 3, d.n_subsegments, 3, 3)
    assert lengths.shape == (5, 3, d.n_cables)
    for idx in np.ndindex(5, 3):
        one = forward_kinematics(d, qs[idx])
        np.testing.assert_allclose(batch.disk_center_m[idx], one.disk_center_m, atol=1e-15)
        np.testing.assert_allclose(batch.joint_center_m[idx], one.joint_center_m, atol=1e-15)
        np.testing.assert_allclose(batch.disk2base[idx], one.disk2base, atol=1e-15)
        np.testing.assert_allclose(batch.joint2base[idx], one.joint2base, atol=1e-15)
        np.testing.assert_allclose(lengths[idx], cable_lengths(d, qs[idx]), atol=1e-15)


def test_join_split_round_trip(rng):
    beta = rng.normal(size=(4, 2, 6))
    gamma = rng.normal(size=(4, 2, 6))
    q = join_angles(beta, gamma)
    assert q.shape == (4, 2, 12)
    np.testing.assert_array_equal(q[..., 0::2], beta)
    np.testing.assert_array_equal(q[..., 1::2], gamma)
    b2, g2 = split_angles(q)
    np.testing.assert_array_equal(b2, beta)
    np.testing.assert_array_equal(g2, gamma)
    np.testing.assert_array_equal(join_angles(*split_angles(q)), q)


# --------------------------------------------------------------------------- cables
def test_cable_lengths_closed_form_equals_world_holes(any_design, rng, random_q):
    d = any_design
    qs = random_q(d, rng, size=20)
    np.testing.assert_allclose(
        cable_lengths(d, qs), cable_lengths_from_holes(d, qs), rtol=0, atol=1e-14
    )


def test_paper_straight_cable_lengths(paper):
    """Each subsegment piece is a + b = 80 mm: 3 pieces for segment 1, 6 for segment 2."""
    mm = straight_cable_lengths(paper) * 1e3
    np.testing.assert_allclose(mm, [240.0, 240.0, 240.0, 480.0, 480.0, 480.0], atol=1e-12)


def test_straight_cable_lengths_count_subsegments(any_design):
    d = any_design
    ends = np.cumsum([s.subsegments for s in d.segments])
    expected = np.concatenate(
        [np.full(len(s.cable_angles_rad), e) for s, e in zip(d.segments, ends, strict=True)]
    ) * (d.disk_to_joint_m + d.joint_to_disk_m)
    np.testing.assert_allclose(straight_cable_lengths(d), expected, atol=1e-15)


@pytest.mark.parametrize("theta_deg", [15.0, -28.0])
def test_cable_lengths_single_beta_hand_formula(paper, theta_deg):
    """beta_1 = theta only: piece 1 is |a z + R_y(theta)(b z + rho) - rho|, the rest a + b."""
    a, b, r = paper.disk_to_joint_m, paper.joint_to_disk_m, paper.hole_radius_m
    th = np.radians(theta_deg)
    q = np.zeros(12)
    q[0] = th
    c, s = np.cos(th), np.sin(th)
    phis = np.radians([0.0, 120.0, 240.0, 180.0, 300.0, 60.0])
    pieces_after = np.array([2, 2, 2, 5, 5, 5]) * (a + b)
    rc = r * np.cos(phis)
    piece1 = np.hypot(rc * (c - 1.0) + b * s, a + b * c - rc * s)
    np.testing.assert_allclose(cable_lengths(paper, q), piece1 + pieces_after, atol=1e-15)
    # bending toward +x shortens the cable on the +x side, lengthens the one on -x
    straight = straight_cable_lengths(paper)
    delta = cable_lengths(paper, q) - straight
    assert np.sign(delta[0]) == -np.sign(th)
    assert np.sign(delta[3]) == np.sign(th)


# --------------------------------------------------------------------------- springs
def test_paper_straight_spring_lengths(paper):
    """(a - d_sp,dsk) - d_sp,jnt = 40 - 4.77 - 5.77 = 29.46 mm for every spring."""
    (length,) = spring_lengths(paper, np.zeros(12))
    assert length.shape == (12, 2)
    np.testing.assert_allclose(length * 1e3, 29.46, atol=1e-12)
    first, second = spring_anchor_positions(paper, forward_kinematics(paper, np.zeros(12)))
    np.testing.assert_allclose(np.linalg.norm(second - first, axis=-1) * 1e3, 29.46, atol=1e-12)


def test_spring_lengths_match_anchor_distances(any_design, rng, random_q):
    d = any_design
    qs = random_q(d, rng, size=8)
    (length,) = spring_lengths(d, qs)
    first, second = spring_anchor_positions(d, forward_kinematics(d, qs))
    dist = np.linalg.norm(second - first, axis=-1)  # (8, N, 2 joints, 2 springs)
    np.testing.assert_allclose(length, dist.reshape(8, d.n_joints, 2), rtol=0, atol=1e-15)


@pytest.mark.parametrize("theta_deg", [20.0, -31.0])
def test_beta_spring_length_hand_formula(paper, theta_deg):
    """beta spring n: anchors u = (+-r, 0, d_dsk - a) and R_y(theta)(+-r, 0, -d_jnt) about
    the joint center, so L^2 = |u|^2 + |v|^2 - 2 u.R_y v; the +x spring shortens."""
    r, a = paper.spring_radius_m, paper.disk_to_joint_m
    dj, dd = paper.spring_joint_offset_m, paper.spring_disk_offset_m
    th = np.radians(theta_deg)
    q = np.zeros(12)
    q[4] = th  # beta_3
    (length,) = spring_lengths(paper, q)
    expected = []
    for sgn in (1.0, -1.0):
        u = np.array([sgn * r, 0.0, dd - a])
        v = hand_ry(th) @ np.array([sgn * r, 0.0, -dj])
        expected.append(np.linalg.norm(v - u))
    np.testing.assert_allclose(length[4], expected, atol=1e-15)
    np.testing.assert_allclose(np.delete(length, 4, axis=0), 0.02946, atol=1e-15)
    assert (length[4, 0] < 0.02946) == (th > 0)
