"""The interior-point method of the cold solve (serpentail.kernels.interior).

Checked against the solver's own independent self-check (force recursion and
complementarity, serpentail.kernels.check), not against the method's own numbers: every
point it hands to the Newton polish must polish to a certified equilibrium; its barrier
multipliers are the tensions; it leaves a saddle of the barrier problem along negative
curvature; and a start on the joint stops (where a gap closed to round-off once became
exactly zero) is safe.
"""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.bench.general import general_cases
from serpentail.kernels import kernel_params
from serpentail.kernels.interior import (
    INTERIOR_CONVERGED,
    MU_END_J,
    _escape,
    interior_point_kernel,
)
from serpentail.statics.active_set import build_equilibrium
from serpentail.statics.equilibrium import Tolerances
from serpentail.statics.phases import INTERIOR_MAX_ITER, Kind, run_phase
from serpentail.statics.start import Start, uniform_bend_start

TOL = Tolerances()
#: Cases of the general suite (seeded random designs) tried here.
N_CASES = 24


def _certified(design, lengths, outcome):
    """The phase's candidate, through the self-check: a certified stable equilibrium."""
    eq, _ = build_equilibrium(design, lengths, outcome.candidate, TOL, 0, "interior point")
    assert eq.success, eq.message
    assert eq.residuals.equilibrium_Nm <= TOL.equilibrium_Nm
    assert eq.residuals.slack_violation_m <= TOL.length_m
    assert eq.residuals.negative_tension_N <= TOL.multiplier
    assert np.all(eq.cable_lengths_m <= np.asarray(lengths) + TOL.length_m)
    assert np.all(np.abs(eq.q) <= design.joint_limit_rad + TOL.limit_rad)
    return eq


def test_on_random_designs_every_converged_end_point_polishes_to_a_certified_equilibrium():
    """The seeded random designs of the general suite: where the phase converges, the
    result is certified and stable; it converges on most of them, and where it does not,
    the command is infeasible or the next phases find the answer."""
    converged = 0
    cases = [c for c in general_cases(N_CASES) if c.name.startswith("random")]
    for case in cases:
        lengths = np.ascontiguousarray(case.lengths_m)
        start = Start(uniform_bend_start(case.design, lengths), cold=True)
        outcome = run_phase("interior point", case.design, lengths, start)
        if outcome.kind is Kind.CONVERGED:
            converged += 1
            eq = _certified(case.design, lengths, outcome)
            assert eq.stable, (case.name, eq.message)
        else:
            eq = st.solve_statics(case.design, lengths)
            assert eq.status == "infeasible" or (eq.success and eq.stable), (case.name, eq.message)
    # measured: 23 of the 24 (the other is infeasible); a margin for other CPUs' round-off
    assert converged >= len(cases) - 3


def test_the_barrier_multipliers_are_the_tensions_of_the_polished_equilibrium(paper):
    """The paper's baseline: the cables read off as taut are the taut cables of the
    result, and the barrier multipliers at the last barrier parameter are its tensions to
    about that parameter over the slack (1e-10 J over 1e-8 m: well below 0.01 N)."""
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [15, 15], [0, 0]))
    r = interior_point_kernel(
        uniform_bend_start(paper, lengths),
        lengths,
        kernel_params(paper),
        INTERIOR_MAX_ITER,
        np.zeros((0, paper.n_joints)),
    )
    assert r.status == INTERIOR_CONVERGED and r.mu_J == MU_END_J
    assert np.all(r.tensions_N > 0)
    eq = st.solve_statics(paper, lengths)
    assert eq.message == "converged (interior point)"
    np.testing.assert_array_equal(r.active, eq.taut)
    np.testing.assert_allclose(r.tensions_N, eq.tensions_N, atol=1e-2)
    np.testing.assert_allclose(r.q, eq.q, atol=1e-4)


def test_a_start_on_the_joint_stops_is_safe(paper):
    """Every joint exactly on a stop: the start is pushed inside the range, and joints
    that end on a stop keep a positive gap (kept apart from the angle, whose round-off
    at 35 deg is 1e-16 rad), so the method neither divides by zero nor fails."""
    lim = paper.joint_limit_rad
    q0 = np.tile([-lim, lim], paper.n_subsegments)
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [-30, 30], [10, 10]))
    outcome = run_phase("interior point", paper, lengths, Start(q0, cold=True))
    assert outcome.kind is Kind.CONVERGED, outcome.reason
    eq = _certified(paper, lengths, outcome)
    assert eq.stable and np.any(eq.stop_sign != 0)


def test_an_indefinite_condensed_matrix_is_a_saddle_to_step_off():
    """_escape moves along the eigenvector of the least eigenvalue, by ESCAPE_STEP_RAD,
    signed by its largest component; a positive definite matrix leaves q alone; before
    the last barrier problem (``blind_only``) it moves only if the step's right-hand side
    has no component along that eigenvector."""
    from serpentail.kernels.interior import ESCAPE_STEP_RAD

    lim = 0.6
    rhs = np.array([1.0, 0.0, 1.0])
    q = np.zeros(3)
    assert not _escape(np.diag([1.0, 2.0, 3.0]), q, lim, rhs, False)
    assert np.all(q == 0.0)
    k = np.array([[2.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 3.0]])
    assert not _escape(k, q, lim, np.array([1.0, 0.5, 1.0]), True)  # the steps see it
    assert np.all(q == 0.0)
    assert _escape(k, q, lim, rhs, True)  # blind to it
    np.testing.assert_allclose(q, [0.0, ESCAPE_STEP_RAD, 0.0], atol=1e-15)
    q[:] = 0.0
    assert _escape(k, q, lim, np.array([1.0, 0.5, 1.0]), False)
    np.testing.assert_allclose(q, [0.0, ESCAPE_STEP_RAD, 0.0], atol=1e-15)


@pytest.mark.parametrize("bend_deg", [25.0, 30.0])
def test_the_antagonistic_saddle_is_left_for_a_stable_side(paper, bend_deg):
    """Antagonistic 25 and 30 deg: the uniform-bend start is planar and the planar
    equilibrium is a saddle; from the exactly planar start the barrier method leaves it
    (the condensed matrix there is indefinite) for a stable, non-planar equilibrium, and
    the cold solve returns it on the side the mirror rule picks."""
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [bend_deg, -bend_deg], [0, 0]))
    q0 = uniform_bend_start(paper, lengths)
    assert np.max(np.abs(q0[1::2])) < 1e-12
    q0[1::2] = 0.0  # exactly planar: only a step along negative curvature leaves the plane
    start = Start(q0, cold=True)
    outcome = run_phase("interior point", paper, lengths, start)
    assert outcome.kind is Kind.CONVERGED, outcome.reason
    eq = _certified(paper, lengths, outcome)
    assert eq.stable and np.max(np.abs(eq.gamma_deg)) > 0.1
    cold = st.solve_statics(paper, lengths)
    assert cold.stable and np.isclose(cold.energy_J, eq.energy_J, rtol=1e-9, atol=1e-12)
    first = cold.gamma_rad[np.flatnonzero(np.abs(cold.gamma_rad) > 1e-6)[0]]
    assert first > 0
