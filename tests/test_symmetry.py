"""Mirror symmetry: found exactly, and two mirror answers resolved by the documented rule.

Round-off differs between CPUs and BLAS builds.  These tests stand in for "another
machine" by perturbing the inputs at round-off level (relative 1e-15 on the commands):
without the rule, which of the two mirror images the feasibility search ends on changes
with such perturbations.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import serpentail as st
from serpentail.statics.feasibility import check_feasibility, least_violation
from serpentail.statics.symmetry import (
    SIDE_THRESHOLD_RAD,
    SYMMETRIC_COMMAND_TOL_M,
    canonical_configuration,
    command_mirrors,
    design_mirrors,
    oriented_direction,
    start_picks_no_side,
)

#: The infeasible, mirror-symmetric command of docs/errors.md [m].
SYMMETRIC_INFEASIBLE_M = np.array([180.0, 240.0, 240.0, 420.0, 480.0, 480.0]) * 1e-3


def _first_odd_sign(q, signs):
    odd = q[signs < 0]
    return np.sign(odd[np.abs(odd) > SIDE_THRESHOLD_RAD][0])


def test_the_paper_tail_has_exactly_the_gamma_mirror(paper):
    (mirror,) = design_mirrors(paper)
    assert mirror.name == "gamma"
    # 1-2 <-> 1-3 and 2-2 <-> 2-3 (holes at +-120 deg from 1-1 and 2-1)
    assert mirror.cable_permutation.tolist() == [0, 2, 1, 3, 5, 4]
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.5, 0.5, (5, paper.n_joints))
    lengths, mirrored = st.cable_lengths(paper, q), st.cable_lengths(paper, mirror.apply(q))
    np.testing.assert_allclose(mirrored[:, mirror.cable_permutation], lengths, atol=1e-15)
    np.testing.assert_allclose(
        st.potential_energy(paper, mirror.apply(q)), st.potential_energy(paper, q), atol=1e-14
    )


def test_a_hole_moved_by_a_milliradian_breaks_the_mirror(paper):
    seg = paper.segments[0]
    angles = list(seg.cable_angles_rad)
    angles[1] += 1e-3
    skewed = dataclasses.replace(
        paper,
        segments=(dataclasses.replace(seg, cable_angles_rad=tuple(angles)), *paper.segments[1:]),
    )
    assert design_mirrors(skewed) == ()


def test_only_symmetric_commands_use_the_mirror(paper):
    straight = st.straight_cable_lengths(paper)
    assert len(command_mirrors(paper, straight)) == 1
    assert len(command_mirrors(paper, straight * (1 + 1e-15))) == 1
    lopsided = straight.copy()
    lopsided[1] -= 1e-4
    assert command_mirrors(paper, lopsided) == ()


def test_mirror_images_map_to_one_canonical_configuration(paper):
    (mirror,) = design_mirrors(paper)
    rng = np.random.default_rng(4)
    q = rng.uniform(-0.3, 0.3, paper.n_joints)
    straight = st.straight_cable_lengths(paper)
    a, _ = canonical_configuration(paper, straight, q)
    b, _ = canonical_configuration(paper, straight, mirror.apply(q))
    np.testing.assert_array_equal(a, b)
    assert _first_odd_sign(a, mirror.signs) > 0


def test_a_nearly_symmetric_configuration_becomes_exactly_symmetric(paper):
    rng = np.random.default_rng(5)
    q = st.join_angles(rng.uniform(-0.3, 0.3, paper.n_subsegments), 0.0)
    noisy = q + rng.normal(0.0, 1e-12, paper.n_joints)
    sym, flipped = canonical_configuration(paper, st.straight_cable_lengths(paper), noisy)
    assert flipped == ()
    assert np.all(sym[1::2] == 0.0)
    np.testing.assert_allclose(sym[0::2], q[0::2], atol=1e-11)


def test_the_mirror_image_of_an_answer_is_an_equally_good_answer(paper):
    """Why a rule is needed: both images meet a symmetric command equally well."""
    (mirror,) = design_mirrors(paper)
    q, worst, _ = least_violation(paper, SYMMETRIC_INFEASIBLE_M, np.zeros(paper.n_joints))
    excess = st.cable_lengths(paper, q) - SYMMETRIC_INFEASIBLE_M
    excess_image = st.cable_lengths(paper, mirror.apply(q)) - SYMMETRIC_INFEASIBLE_M
    np.testing.assert_allclose(excess_image[mirror.cable_permutation], excess, atol=1e-15)
    assert np.max(excess_image) == pytest.approx(worst, abs=1e-15)
    assert np.max(np.abs(mirror.apply(q) - q)) > 0.1  # and they are far apart


@pytest.fixture(scope="module")
def reference_report():
    paper = st.TailDesign.paper()
    return check_feasibility(paper, SYMMETRIC_INFEASIBLE_M, np.zeros(paper.n_joints))


@pytest.mark.parametrize("seed", range(12))
def test_infeasibility_report_is_the_same_under_round_off(paper, reference_report, seed):
    rng = np.random.default_rng(seed)
    lcmd = SYMMETRIC_INFEASIBLE_M * (1 + rng.normal(0.0, 1e-15, 6))
    if seed % 2:  # the same command with its cables swapped by the mirror
        lcmd = lcmd[design_mirrors(paper)[0].cable_permutation]
    info = check_feasibility(paper, lcmd, rng.normal(0.0, 1e-12, paper.n_joints))
    assert info is not None
    assert info.cables == reference_report.cables == ("1-1", "1-2", "1-3", "2-1")
    (mirror,) = design_mirrors(paper)
    assert _first_odd_sign(info.q, mirror.signs) > 0  # the rule
    # (the least-violation configuration itself need not be unique: joints on their
    # stops leave a flat valley; the shortfalls and the nearest command are the answer)
    np.testing.assert_allclose(info.shortfall_m, reference_report.shortfall_m, atol=1e-9)
    np.testing.assert_allclose(
        info.nearest_feasible_lengths_m, reference_report.nearest_feasible_lengths_m, atol=1e-12
    )
    # mirror images swap the shortfalls of 1-2 and 1-3; the rule's side is not symmetric
    assert abs(info.shortfall_m[1] - info.shortfall_m[2]) > 1e-4


# ------------------------------------------------- choices made where the input picks no side
def test_a_direction_gets_the_same_sign_whatever_its_sign_and_round_off(paper):
    rng = np.random.default_rng(6)
    q = rng.uniform(-0.3, 0.3, paper.n_joints)
    lengths = st.cable_lengths(paper, q) + 1e-4  # not symmetric: the generic rule
    d = rng.normal(size=paper.n_joints)
    a = oriented_direction(paper, lengths, q, d)
    b = oriented_direction(paper, lengths, q, -d * (1 + rng.normal(0.0, 1e-15, d.shape)))
    np.testing.assert_allclose(a, b, atol=1e-14)
    assert np.max(np.abs(a)) == pytest.approx(1.0) and a[0] > 0


def test_a_step_off_a_symmetric_saddle_goes_to_the_side_the_rule_keeps(paper):
    (mirror,) = design_mirrors(paper)
    rng = np.random.default_rng(7)
    q = st.join_angles(rng.uniform(-0.3, 0.3, paper.n_subsegments), 0.0)  # on the plane
    lengths = st.cable_lengths(paper, q)
    odd = np.where(mirror.signs < 0, rng.normal(size=paper.n_joints), 0.0)
    odd[1] = 0.0  # gamma_1 zero: the side is read off gamma_2
    for sign in (1.0, -1.0):
        d = oriented_direction(paper, lengths, q, sign * odd)
        stepped = q + 0.01 * d
        _, flipped = canonical_configuration(paper, lengths, stepped)
        assert flipped == ()
        assert _first_odd_sign(stepped, mirror.signs) > 0


def test_only_a_symmetric_start_of_a_symmetric_command_leaves_the_side_to_the_rule(paper):
    straight = st.straight_cable_lengths(paper)
    assert start_picks_no_side(paper, straight, None)
    assert start_picks_no_side(paper, straight, np.zeros(paper.n_joints))
    one_side = np.zeros(paper.n_joints)
    one_side[1] = 0.01
    assert not start_picks_no_side(paper, straight, one_side)
    lopsided = straight.copy()
    lopsided[1] -= 1e-4
    assert not start_picks_no_side(paper, lopsided, None)


def _antagonistic(design, b_deg):
    return st.cable_lengths(design, st.uniform_bend(design, [b_deg, -b_deg], [0.0, 0.0]))


@pytest.fixture(scope="module")
def pitchfork_sweeps():
    """Antagonistic sweeps across the symmetric pitchfork (planar below ~24 deg).

    With continuation (the branch chosen at the fork is followed) and without (every
    step a cold solve, each choosing its side by the rule).
    """
    paper = st.TailDesign.paper()
    bends = np.arange(20.0, 29.0, 1.0)
    cmds = [_antagonistic(paper, b) for b in bends]
    return paper, bends, {c: st.sweep(paper, cmds, values=bends, continuation=c) for c in (1, 0)}


@pytest.mark.parametrize("seed", range(6))
def test_a_sweep_takes_the_rules_side_at_a_pitchfork(pitchfork_sweeps, seed):
    paper, bends, references = pitchfork_sweeps
    continuation = seed < 4
    reference = references[continuation]
    (mirror,) = design_mirrors(paper)
    gamma = np.abs(reference.gamma_deg).max(axis=1)
    fork = int(np.argmax(gamma > 1e-3))
    assert 0 < fork and np.all(gamma[:fork] < 1e-6)  # planar, then off the plane
    sides = [_first_odd_sign(r.q, mirror.signs) for r in reference.results[fork:]]
    # the rule at the fork; after it, cold solves take the rule's side at every step
    assert sides[0] > 0 and (continuation or all(v > 0 for v in sides))
    rng = np.random.default_rng(seed)
    cmds = []
    for b in bends:
        lc = _antagonistic(paper, b) * (1 + rng.normal(0.0, 1e-15, paper.n_cables))
        cmds.append(lc[mirror.cable_permutation] if seed % 2 else lc)
    again = st.sweep(paper, cmds, values=bends, continuation=continuation)
    np.testing.assert_allclose(again.q, reference.q, atol=1e-8)


@pytest.mark.parametrize("seed", range(3))
def test_mujoco_settles_on_the_rules_side(paper, seed):
    pytest.importorskip("mujoco")
    from serpentail.mujoco import settle

    (mirror,) = design_mirrors(paper)
    rng = np.random.default_rng(seed)
    lengths = _antagonistic(paper, 30.0) * (1 + rng.normal(0.0, 1e-15, paper.n_cables))
    if seed % 2:
        lengths = lengths[mirror.cable_permutation]
    result = settle(paper, lengths)
    assert result.success and result.stable, result.message
    assert _first_odd_sign(result.q, mirror.signs) > 0
    exact = st.solve_statics(paper, _antagonistic(paper, 30.0), search="global")
    np.testing.assert_allclose(result.q, exact.q, atol=1e-4)  # MuJoCo's soft constraints


def test_solve_text_prints_round_off_as_zero(paper):
    from serpentail.cli.solve import format_table
    from serpentail.statics.equilibrium import PRINT_ZERO_TOL, printed

    assert printed(-1.421e-14) == 0.0 and printed(-2 * PRINT_ZERO_TOL) == -2 * PRINT_ZERO_TOL
    eq = st.solve_statics(paper, st.straight_cable_lengths(paper))
    assert 0 < abs(eq.base_force_N[1]) < PRINT_ZERO_TOL or eq.base_force_N[1] == 0.0
    line = next(t for t in format_table(eq).splitlines() if t.startswith("base force"))
    assert line.split("[")[2].split(",")[1].strip() == "0"  # y: round-off, printed as 0
    assert "e-1" not in format_table(eq)  # no round-off-sized number anywhere in the text


def _full_command_mirrors(design, lengths):
    """command_mirrors without its shortcut: every mirror of the design, then the test."""
    lcmd = np.asarray(lengths, dtype=float)
    return tuple(
        m.name
        for m in design_mirrors(design)
        if np.max(np.abs(lcmd[m.cable_permutation] - lcmd)) <= SYMMETRIC_COMMAND_TOL_M
    )


def test_the_shortcut_of_command_mirrors_finds_every_mirror_the_full_search_finds(paper):
    """command_mirrors skips the search for a command with no two equal cable lengths
    (unless every hole lies on one plane through the axis): the same mirrors as the full
    search on the general suite's random cases, on Section 5 (37 of these 160 commands
    are symmetric), and on a tail whose two cables per segment lie on one plane, where
    every command is its own mirror image without any equal pair."""
    from serpentail.bench.cases import section5_cases
    from serpentail.bench.general import general_cases

    cases = [(c.design, c.lengths_m) for c in general_cases(120) + section5_cases()]
    planar = paper
    for j in range(paper.n_segments):
        planar = planar.replace_segment(j, cable_angles_rad=(0.0, np.pi))
    cases.append((planar, st.cable_lengths(planar, st.uniform_bend(planar, [10, -5], [0, 0]))))
    found = 0
    for design, lengths in cases:
        full = _full_command_mirrors(design, lengths)
        assert tuple(m.name for m in command_mirrors(design, lengths)) == full
        found += bool(full)
    assert found >= 38
    assert _full_command_mirrors(*cases[-1]) != ()
