"""The force view (tip-to-base recursion, Eqs. 10-28) against the energy view.

Virtual work: the internal moment about joint m of everything beyond it equals
``-dV/dq_m - sum_c T_c dL_c/dq_m`` for *any* configuration and tensions.  The wrench on
the mount is the tail's weight and its moment, because springs and cable pieces are
internal action-reaction pairs.
"""

from __future__ import annotations

import numpy as np
import pytest

from serpentail import (
    base_wrench,
    cable_jacobian,
    cable_lengths,
    forward_kinematics,
    joint_moments,
    solve_statics,
    straight_cable_lengths,
    uniform_bend,
)
from serpentail.statics.evaluation import evaluate

N_CONFIGS = 6


def hand_mass_and_com(design, q):
    """Total mass and COM from the design fields and the pose, without serpentail.model.gravity.

    Joint-center masses sit at the joint centers; disk masses (segment override, tip
    disk last) sit ``offset`` from the disk center toward the base, along -R_dsk z.
    """
    pose = forward_kinematics(design, q)
    masses, points = [], []
    n = design.n_subsegments
    i = 0
    for seg in design.segments:
        for _ in range(seg.subsegments):
            tip = i == n - 1
            m_disk = (
                design.tip_disk_mass_kg
                if tip
                else (design.disk_mass_kg if seg.disk_mass_kg is None else seg.disk_mass_kg)
            )
            off = design.tip_com_offset_m if tip else design.disk_com_offset_m
            masses += [design.joint_center_mass_kg, m_disk]
            points += [
                pose.joint_center_m[i],
                pose.disk_center_m[i] - off * pose.disk2base[i][:, 2],
            ]
            i += 1
    masses = np.array(masses)
    total = masses.sum()
    return total, (masses[:, None] * np.array(points)).sum(0) / total


def test_virtual_work_identity(any_design, rng, random_q):
    d = any_design
    for q in random_q(d, rng, max_deg=35.0, size=N_CONFIGS):
        t = rng.uniform(0.0, 20.0, d.n_cables)
        ev = evaluate(d, q, order=1)
        expected = -ev.grad - cable_jacobian(d, q).T @ t
        np.testing.assert_allclose(joint_moments(d, q, t), expected, rtol=0, atol=1e-9)


def test_virtual_work_each_source_alone(any_design, rng, random_q):
    """Gravity and springs alone (T = 0), and one cable alone in zero gravity and with
    springs subtracted, so a wrong sign in one source cannot hide behind another."""
    d = any_design
    q = random_q(d, rng)
    ev = evaluate(d, q, order=1)
    np.testing.assert_allclose(joint_moments(d, q, np.zeros(d.n_cables)), -ev.grad, atol=1e-9)
    jac = cable_jacobian(d, q)
    base = joint_moments(d, q, np.zeros(d.n_cables))
    for c in range(d.n_cables):
        t = np.zeros(d.n_cables)
        t[c] = 10.0
        np.testing.assert_allclose(joint_moments(d, q, t) - base, -10.0 * jac[c], atol=1e-9)


def test_base_wrench_is_weight_and_its_moment(any_design, rng, random_q):
    d = any_design
    g = d.gravity_m_s2
    for q in random_q(d, rng, size=4):
        t = rng.uniform(0.0, 20.0, d.n_cables)
        total, com = hand_mass_and_com(d, q)
        weight = np.array([-total * g, 0.0, 0.0])
        force, moment, _, _ = base_wrench(d, q, t)
        np.testing.assert_allclose(force, weight, rtol=0, atol=1e-10)
        np.testing.assert_allclose(moment, np.cross(com, weight), rtol=0, atol=1e-10)


def test_hand_mass_matches_design_total(any_design):
    total, _ = hand_mass_and_com(any_design, np.zeros(any_design.n_joints))
    assert any_design.total_mass_kg == pytest.approx(total, rel=1e-14)


def test_paper_mass_by_hand(paper):
    """Table 3: 6 joint centers of 10.91 g, 5 disks of 58.3 g and a tip disk of 44.35 g."""
    assert paper.total_mass_kg == pytest.approx(6 * 0.01091 + 5 * 0.0583 + 0.04435, rel=1e-14)


def _equilibria(paper):
    yield solve_statics(paper, straight_cable_lengths(paper))
    # parallel bend at 30 deg: several joints on their stops
    yield solve_statics(paper, cable_lengths(paper, uniform_bend(paper, [30, 30], [0, 0])))
    yield solve_statics(paper, cable_lengths(paper, uniform_bend(paper, [12, -8], [7, 4])))


def test_equilibrium_moments_balance_stop_reactions(paper):
    n_with_stops = 0
    for eq in _equilibria(paper):
        assert eq.success
        moments = joint_moments(paper, eq.q, eq.tensions_N)
        signed_stop = -eq.stop_sign * eq.stop_reactions_Nm
        np.testing.assert_allclose(moments + signed_stop, 0.0, atol=1e-8)
        # and the mount carries the weight, also at equilibrium
        total, com = hand_mass_and_com(paper, eq.q)
        weight = np.array([-total * paper.gravity_m_s2, 0.0, 0.0])
        np.testing.assert_allclose(eq.base_force_N, weight, atol=1e-10)
        np.testing.assert_allclose(eq.base_moment_Nm, np.cross(com, weight), atol=1e-10)
        np.testing.assert_allclose(eq.com_m, com, atol=1e-14)
        n_with_stops += bool(np.any(eq.stop_sign))
    assert n_with_stops >= 1  # the stop term was really exercised


def test_joint1_force_straight_tail_hand(paper, rng):
    """Straight tail, no gravity: the cables pull each base eyelet toward disk 1 (+z) with
    T_c, and the two beta springs of subsegment 1 (29.46 mm, rest 25.4 mm) pull the mount
    with k (h - L0) + F_pre each; the first joint is pushed back by the same amount.
    Moments: eyelet rho_c x T_c z = T_c r_h (sin phi_c, -cos phi_c, 0); the springs cancel."""
    d = paper.replace(gravity_m_s2=0.0).replace_segment(0, spring_preload_N=0.7)
    t = rng.uniform(0.0, 20.0, d.n_cables)
    h = d.disk_to_joint_m - d.spring_disk_offset_m - d.spring_joint_offset_m
    k = d.segments[0].spring_stiffness_N_per_m
    spring_pull = 2 * (k * (h - d.spring_rest_length_m) + 0.7)
    phi = np.concatenate([s.cable_angles_rad for s in d.segments])
    r = d.hole_radius_m
    cable_moment = np.array([np.sum(t * r * np.sin(phi)), -np.sum(t * r * np.cos(phi)), 0.0])
    force, moment, f_j1, m_j1 = base_wrench(d, np.zeros(d.n_joints), t)
    np.testing.assert_allclose(force, 0.0, atol=1e-12)
    np.testing.assert_allclose(moment, 0.0, atol=1e-12)
    np.testing.assert_allclose(f_j1, [0.0, 0.0, -(t.sum() + spring_pull)], atol=1e-10)
    np.testing.assert_allclose(m_j1, -cable_moment, atol=1e-12)
