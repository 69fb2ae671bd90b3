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
    canonical_configuration,
    command_mirrors,
    design_mirrors,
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
