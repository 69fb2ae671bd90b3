"""The uniform-curvature kinematic model (Secs. 3.3 and 4.1)."""

from __future__ import annotations

import numpy as np
import pytest

from serpentail import (
    CommandError,
    Segment,
    cable_lengths,
    forward_kinematics,
    solve_kinematic,
    straight_cable_lengths,
    uniform_bend,
    uniform_bend_rad,
)


def random_bend(design, rng, max_deg=30.0):
    return (
        rng.uniform(-max_deg, max_deg, design.n_segments),
        rng.uniform(-max_deg, max_deg, design.n_segments),
    )


@pytest.mark.parametrize("name", ["paper", "three_segment"])
def test_round_trip_angles_lengths_angles(name, request, rng):
    d = request.getfixturevalue(name)
    for _ in range(5):
        beta, gamma = random_bend(d, rng)
        lengths = cable_lengths(d, uniform_bend(d, beta, gamma))
        sol = solve_kinematic(d, lengths)
        assert sol.success, sol.message
        np.testing.assert_allclose(sol.segment_beta_deg, beta, rtol=0, atol=1e-9)
        np.testing.assert_allclose(sol.segment_gamma_deg, gamma, rtol=0, atol=1e-9)
        np.testing.assert_allclose(sol.q, uniform_bend(d, beta, gamma), rtol=0, atol=1e-11)
        assert np.all(sol.used)
        np.testing.assert_allclose(sol.residual_m, 0.0, atol=1e-10)
        np.testing.assert_allclose(sol.lengths_m, lengths, atol=1e-10)


def test_straight_lengths_give_the_straight_tail(any_design):
    sol = solve_kinematic(any_design, straight_cable_lengths(any_design))
    assert sol.success
    np.testing.assert_allclose(sol.q, 0.0, atol=1e-12)


def test_chosen_pair_of_cables_gives_the_same_answer(paper, rng):
    beta, gamma = random_bend(paper, rng)
    lengths = cable_lengths(paper, uniform_bend(paper, beta, gamma))
    full = solve_kinematic(paper, lengths)
    pair = solve_kinematic(paper, lengths, cables=[[1, 2], [2, 3]])
    assert pair.success, pair.message
    np.testing.assert_allclose(pair.segment_beta_deg, full.segment_beta_deg, atol=1e-9)
    np.testing.assert_allclose(pair.segment_gamma_deg, full.segment_gamma_deg, atol=1e-9)
    np.testing.assert_allclose(pair.segment_beta_deg, beta, atol=1e-9)
    np.testing.assert_array_equal(pair.used, [True, True, False, False, True, True])


def test_chosen_subsets_on_three_segments(three_segment, rng):
    d = three_segment  # segment 2 has four cables
    beta, gamma = random_bend(d, rng, max_deg=20.0)
    lengths = cable_lengths(d, uniform_bend(d, beta, gamma))
    for choice in ([[1, 3], [2, 4], [1, 2]], [[2, 3], [1, 2, 4], [3, 1]]):
        sol = solve_kinematic(d, lengths, cables=choice)
        assert sol.success, sol.message
        np.testing.assert_allclose(sol.segment_beta_deg, beta, atol=1e-9)
        np.testing.assert_allclose(sol.segment_gamma_deg, gamma, atol=1e-9)


def test_chosen_cables_only_those_are_imposed(paper):
    """Corrupt the unused cables' lengths: a chosen pair still recovers the bend."""
    beta, gamma = [12.0, -7.0], [5.0, 9.0]
    lengths = cable_lengths(paper, uniform_bend(paper, beta, gamma))
    lengths[[2, 3]] += 0.003  # cables 1-3 and 2-1
    sol = solve_kinematic(paper, lengths, cables=[[1, 2], [2, 3]])
    assert sol.success
    np.testing.assert_allclose(sol.segment_beta_deg, beta, atol=1e-9)
    np.testing.assert_allclose(sol.segment_gamma_deg, gamma, atol=1e-9)
    np.testing.assert_allclose(sol.residual_m[[2, 3]], -0.003, atol=1e-10)
    # with every cable imposed, these lengths are not those of a uniform bend
    assert not solve_kinematic(paper, lengths).success


def test_single_chosen_cable_raises(paper):
    with pytest.raises(CommandError):
        solve_kinematic(paper, straight_cable_lengths(paper), cables=[[1], [1, 2]])
    with pytest.raises(CommandError):
        solve_kinematic(paper, straight_cable_lengths(paper), cables=[[1, 3], [2]])


def test_single_cable_segment_raises(paper):
    """Two angles cannot follow from one length: a one-cable segment is rejected."""
    d = paper.replace(segments=(Segment(2, (0.0,), 5000.0), Segment(2, (3.0, 1.0), 3000.0)))
    with pytest.raises(CommandError):
        solve_kinematic(d, straight_cable_lengths(d))


def test_repeated_or_out_of_range_cable_raises(paper):
    lengths = straight_cable_lengths(paper)
    with pytest.raises(CommandError):
        solve_kinematic(paper, lengths, cables=[[1, 1], [1, 2]])
    with pytest.raises(CommandError):
        solve_kinematic(paper, lengths, cables=[[1, 4], [1, 2]])
    with pytest.raises(CommandError):
        solve_kinematic(paper, lengths, cables=[[1, 2]])


@pytest.mark.parametrize("n", [5, 7])
def test_wrong_number_of_lengths_raises(paper, n):
    with pytest.raises(CommandError):
        solve_kinematic(paper, np.full(n, 0.3))


@pytest.mark.parametrize("bad", [np.nan, np.inf, 0.0, -0.1])
def test_non_physical_length_raises(paper, bad):
    lengths = straight_cable_lengths(paper)
    lengths[2] = bad
    with pytest.raises(CommandError):
        solve_kinematic(paper, lengths)


def test_uniform_bend_shape_and_repetition(three_segment):
    d = three_segment  # 2, 3, 2 subsegments
    q = uniform_bend(d, [10.0, -20.0, 30.0], [1.0, 2.0, -3.0])
    assert q.shape == (14,)
    np.testing.assert_allclose(np.degrees(q[0::2]), [10, 10, -20, -20, -20, 30, 30], atol=1e-12)
    np.testing.assert_allclose(np.degrees(q[1::2]), [1, 1, 2, 2, 2, -3, -3], atol=1e-12)
    batch = uniform_bend(d, np.zeros((4, 2, 3)), np.ones((4, 2, 3)))
    assert batch.shape == (4, 2, 14)
    np.testing.assert_allclose(
        uniform_bend_rad(d, np.radians([10.0, -20.0, 30.0]), np.radians([1.0, 2.0, -3.0])), q
    )


def test_uniform_bend_rejects_wrong_count(paper):
    with pytest.raises(CommandError):
        uniform_bend(paper, [1.0, 2.0, 3.0], [0.0, 0.0, 0.0])
    with pytest.raises(CommandError):
        uniform_bend(paper, [np.nan, 0.0], [0.0, 0.0])


def test_uniform_bend_tip_direction_planar(paper):
    """A planar uniform bend of 6 joints by b turns the tip by 6 b about y."""
    b = 7.5
    pose = forward_kinematics(paper, uniform_bend(paper, [b, b], [0.0, 0.0]))
    t = np.radians(6 * b)
    np.testing.assert_allclose(pose.tip_rotation[:, 2], [np.sin(t), 0.0, np.cos(t)], atol=1e-14)
