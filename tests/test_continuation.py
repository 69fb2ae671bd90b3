"""The continuation behind the solver's fallback: events, agreement with cold solves, folds.

The continuation (serpentail.statics.continuation) follows a path of problems from the
slack straight tail with gravity off to the command, each step a warm active-set Newton
solve.  Checked here against physics and against independent solves: its start is an
exact equilibrium; on a chain of commands that crosses every kind of event (a cable
goes slack, then taut; a joint reaches a stop, then leaves it) the warm chain, the cold
solves and the continuation agree wherever they are on the same stable branch; a
snap-through is detected, is a real end of the branch, and is reported on the result;
and the mirror-symmetric antagonistic command gets the same side under 1e-15 relative
perturbations.
"""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.statics.active_set import build_equilibrium
from serpentail.statics.continuation import (
    FOLD_STEP,
    MAX_STEP_RAD,
    SKIP_STEP,
    SKIPS,
    SLACK_M,
    continuation,
    path_problem,
)
from serpentail.statics.equilibrium import Tolerances
from serpentail.statics.symmetry import design_mirrors

TOL = Tolerances()


def _verified(design, lengths, result):
    """The result's own self-check (force recursion and complementarity) passed."""
    assert result.success, result.message
    assert result.residuals.equilibrium_Nm <= TOL.equilibrium_Nm
    assert result.residuals.slack_violation_m <= TOL.length_m
    assert result.residuals.negative_tension_N <= TOL.multiplier
    assert np.all(result.cable_lengths_m <= np.asarray(lengths) + TOL.length_m)


def _from_continuation(design, lengths):
    path = continuation(design, np.asarray(lengths, dtype=float), TOL)
    assert path.candidate is not None, path.reason
    eq, _ = build_equilibrium(design, lengths, path.candidate, TOL, path.steps, "continuation")
    return eq, path


def test_the_path_starts_at_an_exact_equilibrium_and_ends_at_the_command(paper):
    """s = 0: no gravity and every cable slack, so the straight tail (springs at their
    symmetric minimum) is exact; s = 1: the design's gravity and the command itself."""
    lengths = st.straight_cable_lengths(paper) - 1e-3
    g0, l0 = path_problem(paper, lengths, 0.0)
    assert g0 == 0.0
    np.testing.assert_allclose(l0, st.straight_cable_lengths(paper) + SLACK_M, rtol=0, atol=1e-15)
    zero_g = paper.replace(gravity_m_s2=0.0)
    eq0 = st.solve_statics(zero_g, l0, initial=np.zeros(paper.n_joints))
    assert eq0.success and np.max(np.abs(eq0.q)) < 1e-12 and not eq0.taut.any()
    g1, l1 = path_problem(paper, lengths, 1.0)
    assert g1 == paper.gravity_m_s2
    np.testing.assert_array_equal(l1, lengths)


@pytest.mark.parametrize("study", ["parallel", "antagonistic", "stiffness-1"])
def test_continuation_reaches_the_fast_paths_equilibrium_on_the_paper_tail(study):
    """Where the paper's tail has one stable equilibrium per command, the path from the
    slack straight tail ends on it: the same configuration and tensions as the fast path
    (up to the mirror image the rule picks)."""
    from serpentail.statics.symmetry import canonical_configuration
    from serpentail.studies import paper_study

    s = paper_study(study)
    for design, lengths in zip(s.designs, s.lengths_m, strict=True):
        lengths = np.asarray(lengths, dtype=float)
        fast = st.solve_statics(design, lengths)
        eq, _ = _from_continuation(design, lengths)
        _verified(design, lengths, eq)
        assert eq.stable and fast.stable
        q_c, _ = canonical_configuration(design, lengths, eq.q)
        np.testing.assert_allclose(np.degrees(q_c), np.degrees(fast.q), atol=1e-6)
        assert eq.energy_J == pytest.approx(fast.energy_J, rel=1e-10, abs=1e-12)


def _events(before, after) -> set[str]:
    events = set()
    if np.any(before.taut & ~after.taut):
        events.add("cable slack")
    if np.any(~before.taut & after.taut):
        events.add("cable taut")
    if np.any((before.stop_sign == 0) & (after.stop_sign != 0)):
        events.add("stop reached")
    if np.any((before.stop_sign != 0) & (after.stop_sign == 0)):
        events.add("stop left")
    return events


def test_a_chain_across_every_kind_of_event_agrees_with_cold_solves():
    """The paper's tail with soft springs (600 N/m): every cable paid out from its
    straight length by 0 -> 40 mm and reeled back in, in 1 mm steps.  The tail sags onto
    its stops and rises again, so cables go slack and taut and joints reach and leave
    their stops.  The warm chain, the cold solves and the continuation agree at every
    step where they are stable and on the same branch (within 1e-3 rad of each other, or
    of the mirror image: the command is symmetric), and they are on the same branch at
    most steps."""
    design = st.TailDesign.paper()
    for j in range(design.n_segments):
        design = design.replace_segment(j, spring_stiffness_N_per_m=600.0)
    straight = st.straight_cable_lengths(design)
    slack_mm = np.concatenate([np.arange(0.0, 41.0), np.arange(39.0, -1.0, -1.0)])
    (mirror,) = [m for m in design_mirrors(design) if m.name == "gamma"]
    flip = mirror.signs

    def flip_stops(eq):
        return (flip * eq.stop_sign).astype(eq.stop_sign.dtype)

    prev, events, same, compared = None, set(), 0, 0
    for s_mm in slack_mm:
        lengths = straight + s_mm * 1e-3
        warm = st.solve_statics(design, lengths, initial=prev)
        cold = st.solve_statics(design, lengths)
        cont, _ = _from_continuation(design, lengths)
        for eq in (warm, cold, cont):
            _verified(design, lengths, eq)
        if prev is not None:
            events |= _events(prev, warm)
        for other in (cold, cont):
            if warm.stable and other.stable:
                compared += 1
                # the command is mirror-symmetric (gamma -> -gamma): a cold solve returns
                # the side of the mirror rule, the warm chain stays on its own
                for q_w, t_w, stops_w in (
                    (warm.q, warm.tensions_N, warm.stop_sign),
                    (flip * warm.q, mirror.permute_cables(warm.tensions_N), flip_stops(warm)),
                ):
                    if np.max(np.abs(q_w - other.q)) < 1e-3:
                        same += 1
                        np.testing.assert_allclose(q_w, other.q, rtol=0, atol=1e-8)
                        np.testing.assert_allclose(t_w, other.tensions_N, atol=1e-6)
                        np.testing.assert_array_equal(stops_w, other.stop_sign)
                        break
        prev = warm
    assert events == {"cable slack", "cable taut", "stop reached", "stop left"}
    assert compared >= 0.95 * 2 * len(slack_mm)
    assert same >= 0.9 * compared


def _snap_case():
    """The first of the general suite's seeded random cases (at most 24 joints) whose
    continuation jumps a fold."""
    from serpentail.bench.general import general_cases

    for case in general_cases(80)[:80]:
        if case.design.n_joints > 24 or "bend" not in case.name:
            continue
        path = continuation(case.design, case.lengths_m, TOL)
        if path.snap_throughs:
            return case, path
    raise AssertionError("no snap-through among the first 80 seeded random cases")


def test_a_snap_through_is_detected_and_reported():
    """A fold of the branch: the last point before the jump is a stable equilibrium of
    its problem, the warm solve from it at the next point of the path (at most
    FOLD_STEP further, or a skip over a degenerate event) lands more than MAX_STEP_RAD
    away, on a stable equilibrium.  The branch therefore ends there (a continuous branch
    cannot move that far over so short a step), and the result says that it jumped."""
    case, path = _snap_case()
    design = case.design
    snap = path.snap_throughs[0]
    assert 0.0 < snap.s_before < snap.s <= 1.0
    assert snap.jump_rad > MAX_STEP_RAD
    assert snap.jump_rad == pytest.approx(float(np.max(np.abs(snap.q_after - snap.q_before))))
    g_b, l_b = path_problem(design, case.lengths_m, snap.s_before)
    g_a, l_a = path_problem(design, case.lengths_m, snap.s)
    before = st.solve_statics(design.replace(gravity_m_s2=g_b), l_b, initial=snap.q_before)
    assert before.success and before.stable
    assert np.max(np.abs(before.q - snap.q_before)) < 1e-6
    after = st.solve_statics(design.replace(gravity_m_s2=g_a), l_a, initial=before)
    assert after.success and after.stable
    assert np.max(np.abs(after.q - before.q)) > MAX_STEP_RAD
    assert snap.s - snap.s_before <= max(FOLD_STEP, SKIPS * SKIP_STEP)
    eq = st.solve_statics(design, case.lengths_m)
    if "continuation" in eq.message:
        n = len(path.snap_throughs)
        assert eq.message == f"converged (continuation, {n} snap-through{'s' if n > 1 else ''})"


@pytest.mark.parametrize("bend_deg", [25.0, 27.5, 30.0])
def test_antagonistic_mirror_side_survives_round_off(paper, bend_deg):
    """Antagonistic bends of the paper's tail: the planar equilibrium is a saddle and the
    two stable answers are mirror images with equal energy.  The solver picks the side
    by the rule of statics/symmetry.py (the first clearly non-zero gamma positive), and
    1e-15 relative perturbations of the command, one cable at a time, do not change it."""
    from serpentail.statics.symmetry import command_mirrors

    q = st.uniform_bend(paper, [bend_deg, -bend_deg], [0.0, 0.0])
    lengths = st.cable_lengths(paper, q)
    reference = st.solve_statics(paper, lengths)
    assert reference.success and reference.stable
    gamma = reference.gamma_deg
    first = gamma[np.flatnonzero(np.abs(gamma) > 1e-4)[0]]
    assert first > 0
    for c in range(paper.n_cables):
        for sign in (1.0, -1.0):
            nudged = lengths.copy()
            nudged[c] *= 1.0 + sign * 1e-15
            assert command_mirrors(paper, nudged)  # still a symmetric command
            eq = st.solve_statics(paper, nudged)
            assert eq.success and eq.stable
            np.testing.assert_allclose(eq.gamma_deg, gamma, atol=1e-6)


def test_an_infeasible_command_ends_the_continuation_at_its_failed_retry():
    """A command no configuration within the joint limits meets (the general suite's
    random 108: two antagonistic cables of segment 1 both too short): no path reaches
    it, so the continuation ends, at the first retry that fails (FAILED_RETRIES), with
    its reason; the solve then reports the command infeasible, naming cables of segment 1."""
    from serpentail.bench.general import general_cases

    case = general_cases(109)[108]
    assert case.name.startswith("random 108 ")
    path = continuation(case.design, case.lengths_m, TOL)
    assert path.candidate is None and path.s < 1.0
    assert path.reason == "continuation: no step, jump or skip leaves the end of the branch"
    eq = st.solve_statics(case.design, case.lengths_m)
    assert not eq.success and eq.status == "infeasible"
    assert eq.infeasibility.cables and all(c.startswith("1-") for c in eq.infeasibility.cables)
