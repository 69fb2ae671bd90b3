"""The paper's own procedure (Sec. 4.2) and the Section 5 claims built on the studies."""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.errors import CommandError
from serpentail.model.loads import joint_moments
from serpentail.reproduce.claims import _second_order_sum_deg, section5_claims
from serpentail.statics.paper_method import enforced_cables, pull_to_tensions, solve_statics_paper


@pytest.fixture(scope="module")
def paper():
    return st.TailDesign.paper()


def _directions(design, j):
    return np.array([[np.cos(a), np.sin(a)] for a in design.segments[j].cable_angles_rad])


def test_pull_decomposition_is_non_negative_and_exact(paper, rng):
    seg = paper.arrays.cable_segment
    for _ in range(200):
        w = rng.normal(size=(2, 2)) * rng.uniform(0.1, 20.0)
        t, _ = pull_to_tensions(paper, w)
        assert np.all(t >= 0.0)
        for j in range(2):
            tj = t[seg == j]
            assert np.count_nonzero(tj) <= 2  # Table 2: one or two cables per segment
            np.testing.assert_allclose(tj @ _directions(paper, j), w[j], atol=1e-12)


def test_pull_decomposition_derivative_matches_finite_differences(paper, rng):
    h = 1e-6
    for _ in range(20):
        w = rng.normal(size=(2, 2)) * 5.0
        _, d_t = pull_to_tensions(paper, w)
        for j in range(2):
            for a in range(2):
                dw = np.zeros_like(w)
                dw[j, a] = h
                fd = pull_to_tensions(paper, w + dw)[0] - pull_to_tensions(paper, w - dw)[0]
                np.testing.assert_allclose(fd / (2 * h), d_t[:, j, a], atol=1e-7)


def test_pull_along_a_cable_tensions_that_cable_only(paper):
    for k, a in enumerate(paper.segments[0].cable_angles_rad):
        w = np.array([[np.cos(a), np.sin(a)], [0.0, 0.0]]) * 3.0
        t, _ = pull_to_tensions(paper, w)
        expected = np.zeros(paper.n_cables)
        expected[k] = 3.0
        np.testing.assert_allclose(t, expected, atol=1e-12)


# Commands whose exact equilibrium has exactly two taut cables in each segment, and
# those two (found by the exact solver's complementarity, not by the paper method).
MATCHING = [
    ((20, 20), (10, 10)),
    ((20, -20), (10, 10)),
    ((15, 15), (-10, 10)),
    ((-20, -20), (15, -15)),
]


@pytest.mark.parametrize(("beta", "gamma"), MATCHING)
def test_paper_procedure_equals_exact_statics_when_it_enforces_the_taut_cables(paper, beta, gamma):
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, beta, gamma))
    exact = st.solve_statics(paper, lengths)
    assert exact.success
    loaded = exact.tensions_N > 1e-9
    seg = paper.arrays.cable_segment
    pairs = []
    for j in range(2):
        ks = np.flatnonzero(loaded[seg == j]) + 1
        assert len(ks) == 2, "test premise: two loaded cables per segment"
        pairs.append(tuple(int(k) for k in ks))
    res = solve_statics_paper(paper, lengths, cables=pairs)
    assert res.method == "paper"
    assert res.success, res.message
    np.testing.assert_allclose(res.q, exact.q, atol=1e-8)
    np.testing.assert_allclose(res.tensions_N, exact.tensions_N, atol=1e-7)


def test_literal_procedure_at_the_baseline(paper):
    """The literal Sec. 4.2 gives T_1-1 = 16.23 N with gamma up to 7 deg (docs/model.md)."""
    lengths = st.straight_cable_lengths(paper)
    pairs = enforced_cables(paper, lengths)
    assert pairs == [(1, 2), (2, 3)]
    res = solve_statics_paper(paper, lengths)
    assert res.tensions_N[0] == pytest.approx(16.23, abs=0.01)
    assert 6.0 < np.max(np.abs(res.gamma_deg)) < 8.0
    # its own equations hold: free joints balanced (force recursion), enforced lengths met
    free = res.stop_sign == 0
    moments = joint_moments(paper, res.q, res.tensions_N)
    assert np.max(np.abs(moments[free])) < 1e-8
    enforced = [0, 1, 4, 5]
    np.testing.assert_allclose(res.cable_lengths_m[enforced], lengths[enforced], atol=1e-10)
    # ... but it is not a physical equilibrium, and says so
    assert not res.success
    assert "not an equilibrium of the unilateral model" in res.message
    # DOF reduction: beta_1 was fixed on its lower stop
    assert res.stop_sign[0] == -1
    assert res.q[0] == pytest.approx(-paper.joint_limit_rad)


def test_paper_procedure_needs_cables_all_round(one_segment):
    two = one_segment.replace_segment(0, cable_angles_rad=(0.0, np.pi / 2))
    with pytest.raises(CommandError, match="at least three cables"):
        solve_statics_paper(two, st.straight_cable_lengths(two))


def test_sweep_with_the_paper_method(paper):
    res = st.run_study("stiffness-1", paper, method="paper")
    assert res.method == "paper"
    assert all(r.method == "paper" for r in res.results)
    assert len(res) == 5


@pytest.fixture(scope="module")
def studies():
    return {n: st.run_study(n) for n in st.STUDY_NAMES}


def test_second_order_cable_argument_predicts_the_segment_sum(paper, studies):
    """The beta sum of segment 1 at the baseline follows from the cable-length expansion."""
    base = studies["parallel"].results[0]
    predicted = _second_order_sum_deg(paper, base.q[:6])
    actual = base.beta_deg[:3].sum()
    assert actual < 0
    assert predicted == pytest.approx(actual, abs=0.5)  # third-order terms: ~0.1-0.2 deg


def test_claims_cover_section5_with_verdicts_and_reasons(studies):
    claims = section5_claims(studies)
    assert len(claims) >= 15
    for c in claims:
        assert c.verdict in ("holds", "differs")
        assert c.claim and c.paper and c.ours
        assert bool(c.reason) == (c.verdict == "differs")
    # "ours" carries this run's numbers, "paper" the printed ones
    t11 = studies["parallel"].tension("1-1")[0]
    baseline = claims[0]
    assert baseline.paper == "14.36 N" and baseline.ours == f"{t11:.4f} N"


def test_claims_need_only_the_studies_they_use(studies):
    only = {"parallel": studies["parallel"]}
    claims = section5_claims(only)
    assert claims and all("5.1" in c.where for c in claims)


def test_solve_statics_method_paper_is_the_paper_procedure(paper):
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [20, 20], [10, 10]))
    via_method = st.solve_statics(paper, lengths, method="paper")
    direct = solve_statics_paper(paper, lengths)
    assert via_method.method == "paper"
    np.testing.assert_array_equal(via_method.q, direct.q)
    with pytest.raises(CommandError, match="method"):
        st.solve_statics(paper, lengths, method="fsolve")


def test_a_paper_solution_that_is_not_physical_is_a_documented_failure(paper):
    res = st.solve_statics(paper, st.straight_cable_lengths(paper), method="paper")
    assert not res.success and res.status != "ok" and "method='exact'" in res.hint
    with pytest.raises(st.SolverError):
        st.require_success(res)


@pytest.mark.parametrize("beta", [5.0, 15.0, 20.0, 30.0])
def test_default_pairs_follow_the_documented_tie_rule(paper, beta):
    """A bend exactly toward a cable takes that cable and its counter-clockwise neighbour.

    Parallel bending points segment 1 at cable 1-1 (0 deg) -> 1-1 & 1-2, and leaves segment
    2 bending toward +x, between 2-2 (300 deg) and 2-3 (60 deg); antagonistic bending
    points segment 2 at 2-1 (180 deg) -> 2-1 & 2-2.  Round-off in the kinematic solve
    must not flip the choice to the clockwise pair.
    """
    parallel = st.cable_lengths(paper, st.uniform_bend(paper, [beta, beta], [0, 0]))
    antagonistic = st.cable_lengths(paper, st.uniform_bend(paper, [beta, -beta], [0, 0]))
    assert enforced_cables(paper, parallel) == [(1, 2), (2, 3)]
    assert enforced_cables(paper, antagonistic) == [(1, 2), (1, 2)]
