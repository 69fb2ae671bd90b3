"""The general suite in reduced form: seeded random designs, each answer certified.

The workload of ``serpentail bench --suite general`` (serpentail.bench.general), cut to
a few dozen small cases so that CI runs it in seconds.  Every successful answer is
certified from outside the solver: the joint moments of the force recursion
(serpentail.joint_moments, not the energy gradient the solver used) balance with the
stop reactions, the taut cables meet their commands, the slack ones are shorter, no
tension or stop reaction is negative and no joint is past its stop.  A failed solve must
be an infeasible command or a case where an independent multi-start (solves from seeded
random configurations within the limits) finds no stable equilibrium either.  No times
are asserted: the benchmark measures them.
"""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.bench.general import (
    general_cases,
    multi_start_exists,
    paper_long_cases,
    route_of,
)

#: Cases of the reduced suite: the first seeded random ones with at most this many joints.
MAX_JOINTS, N_CASES = 28, 30
CASES = [c for c in general_cases(100)[:100] if c.design.n_joints <= MAX_JOINTS][:N_CASES]


def certify(design, lengths, eq) -> None:
    """Check ``eq`` against the force recursion and complementarity, from outside."""
    lengths = np.asarray(lengths, dtype=float)
    moments = st.joint_moments(design, eq.q, eq.tensions_N)
    reactions = eq.stop_sign * eq.stop_reactions_Nm
    np.testing.assert_allclose(moments - reactions, 0.0, atol=1e-7)
    lengths_at_q = st.cable_lengths(design, eq.q)
    taut = eq.tensions_N > 1e-9
    np.testing.assert_allclose(lengths_at_q[taut], lengths[taut], rtol=0, atol=1e-9)
    assert np.all(lengths_at_q <= lengths + 1e-9)
    assert np.all(eq.tensions_N >= -1e-8)
    assert np.all(eq.stop_reactions_Nm >= -1e-8)
    assert np.all(np.abs(eq.q) <= design.joint_limit_rad + 1e-9)
    off_stop = eq.stop_sign == 0
    assert np.all(eq.stop_reactions_Nm[off_stop] == 0.0)


def test_the_reduced_suite_has_its_few_dozen_cases():
    assert len(CASES) == N_CASES
    kinds = {"bend" if "bend" in c.name else "straight" for c in CASES}
    assert kinds == {"bend", "straight"}


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_general_case_is_certified_or_has_no_stable_equilibrium(case):
    eq = st.solve_statics(case.design, case.lengths_m)
    if eq.success:
        assert eq.stable
        certify(case.design, case.lengths_m, eq)
        assert route_of(eq.message) != "none"
    else:
        assert eq.status == "infeasible" or not multi_start_exists(case), eq.message


def test_the_generator_is_seeded():
    a, b = general_cases(3), general_cases(3)
    for x, y in zip(a, b, strict=True):
        assert x.name == y.name
        np.testing.assert_array_equal(x.lengths_m, y.lengths_m)


def test_the_paper_long_tails_are_the_papers_geometry():
    """2 x 10, 2 x 20, 2 x 40 subsegments of the paper's 80 mm, unbent and bent."""
    cases = paper_long_cases()
    paper = st.TailDesign.paper()
    assert [c.design.n_joints for c in cases] == [40, 40, 80, 80, 160, 160]
    for c in cases:
        assert c.design.disk_to_joint_m == paper.disk_to_joint_m
        assert c.design.joint_limit_rad == paper.joint_limit_rad
    unbent = cases[0]
    np.testing.assert_array_equal(unbent.lengths_m, st.straight_cable_lengths(unbent.design))


def test_paper_2x10_bent_is_certified():
    case = paper_long_cases()[1]
    eq = st.solve_statics(case.design, case.lengths_m)
    assert eq.success and eq.stable
    certify(case.design, case.lengths_m, eq)


def test_joint_bands_are_the_tables_rows():
    from serpentail.bench.general import JOINT_BINS, joint_band

    assert [joint_band(n) for n in (1, 12, 13, 24, 25, 40, 41, 64, 65, 160)] == [
        "1-12", "1-12", "13-24", "13-24", "25-40", "25-40", "41-64", "41-64", ">64", ">64",
    ]  # fmt: skip
    assert JOINT_BINS == (12, 24, 40, 64)


def test_the_summary_times_solves_only_and_counts_the_interior_point_route_as_fast():
    """Rows written by hand: an infeasible verdict is counted apart and kept out of the
    times; the interior-point, Newton and continuation routes are fast, SLSQP later."""
    from serpentail.bench.general import _stats

    def row(ms, status, route, success):
        return {"cold_ms": ms, "status": status, "route": route, "success": success,
                "stable_exists": None, "warm_per_s": None}  # fmt: skip

    rows = [
        row(1.0, "ok", "interior point", True),
        row(2.0, "ok", "Newton from the start", True),
        row(3.0, "ok", "continuation", True),
        row(4.0, "ok", "SLSQP", True),
        row(500.0, "infeasible", "none", False),
    ]
    s = _stats(rows)
    assert (s["cases"], s["success"], s["infeasible"]) == (5, 4, 1)
    assert (s["fast_or_continuation"], s["slsqp_or_later"]) == (3, 1)
    assert s["median_ms"] == 2.5 and s["max_ms"] == 4.0 and s["infeasible_max_ms"] == 500.0
