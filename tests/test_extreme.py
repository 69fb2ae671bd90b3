"""Extreme but valid inputs: very soft and very stiff springs (1 N/m to 1e7 N/m), zero
gravity, masses from 1 g to 1 kg, and 1 to 40 subsegments per segment.

Each case must end in a solution that passes the independent re-check of
``test_properties`` (and the mount load must equal the tail's weight, computed here by
hand from the design's masses), or in a documented error.  Every case listed here is
solvable, so a documented error is also reported as a failure: these are the ranges the
solver promises to handle.  The solve is bounded by the solver's iteration limits (no
wall-clock assertion here); the slowest case, 80 subsegments, takes about 30 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_properties import assert_verified_or_documented

import serpentail as sp

PAPER = sp.TailDesign.paper()
ANGLES = (0.0, math.radians(120.0), math.radians(240.0))


def all_segments(design: sp.TailDesign, **changes) -> sp.TailDesign:
    for j in range(design.n_segments):
        design = design.replace_segment(j, **changes)
    return design


def masses(design: sp.TailDesign, kg: float) -> sp.TailDesign:
    return design.replace(disk_mass_kg=kg, tip_disk_mass_kg=kg, joint_center_mass_kg=kg)


def weight_by_hand(design: sp.TailDesign) -> float:
    """Total mass times g [N]: a joint center and a disk per subsegment, the last disk
    being the tip disk, a segment's own disk mass where it sets one."""
    total = 0.0
    for j, seg in enumerate(design.segments):
        disk = design.disk_mass_kg if seg.disk_mass_kg is None else seg.disk_mass_kg
        last = j == design.n_segments - 1
        total += seg.subsegments * design.joint_center_mass_kg
        total += (seg.subsegments - last) * disk + last * design.tip_disk_mass_kg
    return total * design.gravity_m_s2


EXTREMES = {
    "soft-1-N-per-m": all_segments(PAPER, spring_stiffness_N_per_m=1.0),
    "stiff-1e7-N-per-m": all_segments(PAPER, spring_stiffness_N_per_m=1e7),
    "zero-gravity": PAPER.replace(gravity_m_s2=0.0),
    "soft-and-zero-gravity": all_segments(PAPER.replace(gravity_m_s2=0.0),
                                          spring_stiffness_N_per_m=1.0),
    "masses-1-g": masses(PAPER, 1e-3),
    "masses-1-kg": masses(PAPER, 1.0),
    "soft-and-1-kg": all_segments(masses(PAPER, 1.0), spring_stiffness_N_per_m=1.0),
    "stiff-and-1-g": all_segments(masses(PAPER, 1e-3), spring_stiffness_N_per_m=1e7),
    "one-subsegment-each": all_segments(PAPER, subsegments=1),
    "one-segment-of-40": PAPER.replace(segments=(sp.Segment(40, ANGLES, 7500.0),)),
    "40-and-1": PAPER.replace_segment(0, subsegments=40).replace_segment(1, subsegments=1),
}  # fmt: skip

COMMANDS = {
    "straight": lambda d: sp.straight_cable_lengths(d),
    "bend": lambda d: sp.cable_lengths(
        d, sp.uniform_bend(d, np.linspace(10, -5, d.n_segments), np.linspace(5, 3, d.n_segments))
    ),
    "slack": lambda d: sp.straight_cable_lengths(d) + 0.01,
}


def check(design: sp.TailDesign, lengths: np.ndarray) -> sp.StaticEquilibrium:
    eq = sp.solve_statics(design, lengths)
    status = assert_verified_or_documented(design, eq)
    assert status == "ok", eq.message
    # statics: the tail's load on its mount is its weight, along -x
    np.testing.assert_allclose(eq.base_force_N, [-weight_by_hand(design), 0.0, 0.0], atol=1e-9)
    return eq


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize("name", list(EXTREMES))
def test_extreme_design_solves_and_checks_out(name, command):
    design = EXTREMES[name]
    check(design, COMMANDS[command](design))


def test_stiff_springs_keep_the_tail_straight():
    """1e7 N/m: the rotational stiffness (about 2 k r_sp^2 = 700 N m/rad per joint) holds
    the tail's weight (moments below 1 N m) within a milliradian."""
    eq = check(EXTREMES["stiff-1e7-N-per-m"], sp.straight_cable_lengths(PAPER))
    assert np.max(np.abs(eq.q)) < 1e-3


def test_zero_gravity_slack_cables_leave_the_tail_straight():
    for name in ("zero-gravity", "soft-and-zero-gravity"):
        design = EXTREMES[name]
        eq = check(design, sp.straight_cable_lengths(design) + 0.01)
        assert np.max(np.abs(eq.q)) < 1e-8 and not np.any(eq.taut)


def test_soft_springs_let_the_tail_fold_onto_its_stops():
    """1 N/m springs resist about 7e-5 N m/rad per joint, nothing against the weight
    moment (about 1 N m): the tail folds until joints rest on their stops, which push back,
    whereas the paper's springs hold it off the stops."""
    soft = check(EXTREMES["soft-1-N-per-m"], sp.straight_cable_lengths(PAPER))
    paper = check(PAPER, sp.straight_cable_lengths(PAPER))
    assert np.any(soft.at_limit) and not np.any(paper.at_limit)
    assert np.all(soft.stop_reactions_Nm[soft.at_limit] > 0)


def test_eighty_subsegments():
    """Two segments of 40 subsegments (160 joints): the largest case of the issue."""
    design = all_segments(PAPER, subsegments=40)
    for command in ("straight", "bend", "slack"):
        check(design, COMMANDS[command](design))


def test_a_near_rigid_limit_and_a_near_90_deg_limit():
    for limit_deg in (0.5, 80.0):
        design = PAPER.replace(joint_limit_rad=math.radians(limit_deg))
        check(design, sp.straight_cable_lengths(design))
