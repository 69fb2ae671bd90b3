"""Exact statics: the paper's results, symmetry, self-consistency, stability, stops.

Reference numbers come from the paper (Sec. 5.1, Fig. 4) or from hand computations and
physical identities (mirror symmetry, the envelope theorem ``dV*/dL_cmd = -T``), never
from earlier runs of the code under test.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import planar_saddle
from scipy.optimize import brentq, minimize

from serpentail import (
    CommandError,
    Segment,
    StaticEquilibrium,
    Tolerances,
    cable_jacobian,
    cable_lengths,
    joint_moments,
    potential_energy,
    solve_statics,
    straight_cable_lengths,
    uniform_bend,
)
from serpentail.model.springs import spring_energy
from serpentail.statics.evaluation import evaluate

#: Cable permutation of the paper tail under the mirror y -> -y (hole angle theta -> -theta):
#: 1-1 (0 deg) and 2-1 (180 deg) stay, 1-2 (120) <-> 1-3 (240), 2-2 (300) <-> 2-3 (60).
PAPER_MIRROR = [0, 2, 1, 3, 5, 4]


def bend_lengths(design, beta_deg, gamma_deg) -> np.ndarray:
    return cable_lengths(design, uniform_bend(design, beta_deg, gamma_deg))


def stationarity(design, eq: StaticEquilibrium) -> np.ndarray:
    """grad V + J^T T + stop_sign * mu (kkt.py), from the energy view."""
    ev = evaluate(design, eq.q, order=1)
    return ev.grad + ev.jac.T @ eq.tensions_N + eq.stop_sign * eq.stop_reactions_Nm


def assert_self_consistent(design, eq: StaticEquilibrium) -> None:
    """Everything a returned equilibrium promises, checked from outside the solver."""
    assert eq.success, eq.message
    assert eq.stable
    assert eq.stability_margin > 0
    assert eq.residuals.failures(Tolerances()) == []
    lcmd = eq.commanded_lengths_m
    lengths = cable_lengths(design, eq.q)  # recomputed, not the stored value
    np.testing.assert_allclose(eq.cable_lengths_m, lengths, atol=1e-15)
    assert np.all(eq.tensions_N >= 0)
    slack = ~eq.taut
    assert np.all(eq.tensions_N[slack] == 0.0)
    assert np.all(lengths[slack] <= lcmd[slack] + 1e-10)
    np.testing.assert_allclose(lengths[eq.taut], lcmd[eq.taut], rtol=0, atol=1e-10)
    lim = design.joint_limit_rad
    free = eq.stop_sign == 0
    assert np.all(np.abs(eq.q[free]) <= lim + 1e-10)
    np.testing.assert_array_equal(eq.q[~free], eq.stop_sign[~free] * lim)
    assert np.all(eq.stop_reactions_Nm >= 0)
    assert np.all(eq.stop_reactions_Nm[free] == 0.0)
    # stationarity from the energy view, and moment balance from the force view
    np.testing.assert_allclose(stationarity(design, eq), 0.0, atol=1e-8)
    moments = joint_moments(design, eq.q, eq.tensions_N)
    np.testing.assert_allclose(moments - eq.stop_sign * eq.stop_reactions_Nm, 0.0, atol=1e-8)
    assert eq.energy_J == pytest.approx(float(potential_energy(design, eq.q)), rel=1e-13)


def assert_local_minimum(design, eq: StaticEquilibrium, rng, n_starts=2) -> None:
    """An independent optimiser started near the solution finds nothing lower nearby."""
    lcmd = eq.commanded_lengths_m
    lim = design.joint_limit_rad
    for _ in range(n_starts):
        q0 = np.clip(eq.q + np.radians(rng.uniform(-0.5, 0.5, design.n_joints)), -lim, lim)
        res = minimize(
            lambda q: float(potential_energy(design, q)),
            q0,
            method="SLSQP",
            bounds=[(-lim, lim)] * design.n_joints,
            constraints=[{"type": "ineq", "fun": lambda q: lcmd - cable_lengths(design, q)}],
            options={"ftol": 1e-13, "maxiter": 400},
        )
        assert res.success, res.message
        assert np.all(cable_lengths(design, res.x) <= lcmd + 1e-9)
        assert res.fun >= eq.energy_J - 1e-10


@pytest.fixture(scope="module")
def baseline(paper) -> StaticEquilibrium:
    return solve_statics(paper, straight_cable_lengths(paper))


# --------------------------------------------------------------------------- (a) baseline
def test_baseline_tensions_match_paper(baseline):
    """Sec. 5.1: T_1-1 = 14.36 N, T_2-2 = T_2-3 = 1.89 N, the other cables slack."""
    t = baseline.tensions_N
    assert t[0] == pytest.approx(14.36, abs=0.05)
    assert t[4] == pytest.approx(1.89, abs=0.02)
    assert t[5] == pytest.approx(1.89, abs=0.02)
    assert t[1] == 0.0 and t[2] == 0.0 and t[3] == 0.0
    names = baseline.design.cable_names
    assert [n for n, k in zip(names, baseline.taut, strict=True) if k] == ["1-1", "2-2", "2-3"]


def test_baseline_shape(baseline):
    """The tail sags in the vertical plane: beta ~ [-28, 1, 21, -27, -1, 12] deg, gamma 0."""
    assert baseline.success and baseline.stable
    np.testing.assert_allclose(baseline.beta_deg, [-28, 1, 21, -27, -1, 12], atol=1.5)
    assert np.max(np.abs(baseline.gamma_deg)) < 1e-6
    assert not np.any(baseline.at_limit)
    assert baseline.tip_position_m[0] < 0  # it droops under gravity


def test_baseline_self_consistent(paper, baseline, rng):
    assert_self_consistent(paper, baseline)
    assert_local_minimum(paper, baseline, rng)


def test_baseline_tensions_by_envelope_theorem(paper, baseline):
    """T_c = -dV*/dL_cmd,c: paying out a taut cable by dL releases T dL of energy."""
    lcmd = baseline.commanded_lengths_m
    h = 1e-5
    for c in np.flatnonzero(baseline.taut):
        e = np.zeros(paper.n_cables)
        e[c] = h
        up = solve_statics(paper, lcmd + e, initial=baseline)
        down = solve_statics(paper, lcmd - e, initial=baseline)
        assert up.success and down.success
        slope = (up.energy_J - down.energy_J) / (2 * h)
        assert -slope == pytest.approx(baseline.tensions_N[c], rel=1e-6)


# --------------------------------------------------------------------------- (b) zero gravity
def test_zero_gravity_straight_command_gives_straight_tail(paper):
    d = paper.replace(gravity_m_s2=0.0)
    eq = solve_statics(d, straight_cable_lengths(d))
    assert eq.success and eq.stable
    assert np.max(np.abs(eq.q)) < 1e-8
    assert np.max(np.abs(eq.tensions_N)) < 1e-8
    np.testing.assert_allclose(eq.base_force_N, 0.0, atol=1e-12)


# --------------------------------------------------------------------------- (c) mirror
def mirrored_design(design):
    segs = tuple(
        Segment(
            s.subsegments,
            tuple(-a for a in s.cable_angles_rad),
            s.spring_stiffness_N_per_m,
            s.spring_preload_N,
            s.disk_mass_kg,
        )
        for s in design.segments
    )
    return design.replace(segments=segs)


def test_mirror_symmetry_by_cable_permutation(paper):
    lengths = bend_lengths(paper, [12, -8], [7, 4])
    eq = solve_statics(paper, lengths)
    mirror = solve_statics(paper, lengths[PAPER_MIRROR])
    assert eq.success and mirror.success
    assert np.max(np.abs(eq.gamma_deg)) > 1.0  # really spatial
    np.testing.assert_allclose(mirror.beta_deg, eq.beta_deg, atol=1e-6)
    np.testing.assert_allclose(mirror.gamma_deg, -eq.gamma_deg, atol=1e-6)
    np.testing.assert_allclose(mirror.tensions_N, eq.tensions_N[PAPER_MIRROR], atol=1e-6)
    np.testing.assert_array_equal(mirror.taut, eq.taut[PAPER_MIRROR])
    assert mirror.energy_J == pytest.approx(eq.energy_J, rel=1e-10)
    np.testing.assert_allclose(mirror.tip_position_m * [1, -1, 1], eq.tip_position_m, atol=1e-9)


@pytest.mark.parametrize("name", ["paper", "three_segment"])
def test_mirror_symmetry_by_mirrored_design(name, request):
    """Negating every hole angle, with the same commands: beta same, gamma negated."""
    d = request.getfixturevalue(name)
    beta = np.linspace(12, -8, d.n_segments)
    gamma = np.linspace(7, 4, d.n_segments)
    lengths = bend_lengths(d, beta, gamma)
    eq = solve_statics(d, lengths)
    dm = mirrored_design(d)
    # the mirrored design meets the same commands with the mirrored bend
    np.testing.assert_allclose(bend_lengths(dm, beta, -gamma), lengths, atol=1e-14)
    mirror = solve_statics(dm, lengths)
    assert eq.success and mirror.success
    np.testing.assert_allclose(mirror.beta_deg, eq.beta_deg, atol=1e-6)
    np.testing.assert_allclose(mirror.gamma_deg, -eq.gamma_deg, atol=1e-6)
    np.testing.assert_allclose(mirror.tensions_N, eq.tensions_N, atol=1e-6)


# --------------------------------------------------------------------------- (d) random
def random_spatial_commands(design, n, seed, max_deg=25.0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        b = rng.uniform(-max_deg, max_deg, design.n_segments)
        g = rng.uniform(-max_deg, max_deg, design.n_segments)
        yield b, g, bend_lengths(design, b, g)


def test_random_spatial_commands_self_consistent(paper, rng):
    n_stops = n_slack = 0
    for k, (_, _, lengths) in enumerate(random_spatial_commands(paper, 20, seed=11)):
        eq = solve_statics(paper, lengths)
        assert_self_consistent(paper, eq)
        n_stops += bool(np.any(eq.at_limit))
        n_slack += bool(np.any(~eq.taut))
        if k < 3:
            assert_local_minimum(paper, eq, rng, n_starts=1)
    # the sample really exercised stops and slack cables
    assert n_stops > 0 and n_slack > 0


# --------------------------------------------------------------------------- (e) designs
@pytest.mark.parametrize("name", ["one_segment", "three_segment", "paper_five"])
@pytest.mark.parametrize("bent", [False, True])
def test_other_designs_solve(name, bent, request):
    d = request.getfixturevalue(name)
    if bent:
        lengths = bend_lengths(
            d, np.linspace(10, -10, d.n_segments), np.linspace(5, -3, d.n_segments)
        )
    else:
        lengths = straight_cable_lengths(d)
    eq = solve_statics(d, lengths)
    assert_self_consistent(d, eq)


def test_single_cable_segment_solves(paper):
    """No uniform-bend start exists for a one-cable segment; the statics still solve."""
    d = paper.replace(segments=(Segment(2, (0.0,), 5000.0), Segment(2, (math.pi, 1.0), 3000.0)))
    for lengths in (straight_cable_lengths(d), straight_cable_lengths(d) - 0.002):
        assert_self_consistent(d, solve_statics(d, lengths))


def test_all_cables_slack(paper, baseline):
    """Commands far longer than any path: no cable can be taut, the tail hangs on its
    springs alone; without gravity it stays straight."""
    zero_g = paper.replace(gravity_m_s2=0.0)
    eq0 = solve_statics(zero_g, straight_cable_lengths(paper) + 0.05)
    assert eq0.success
    assert not np.any(eq0.taut)
    np.testing.assert_array_equal(eq0.tensions_N, 0.0)
    assert np.max(np.abs(eq0.q)) < 1e-8
    eq = solve_statics(paper, straight_cable_lengths(paper) + 0.05)
    assert_self_consistent(paper, eq)
    assert not np.any(eq.taut)
    assert np.max(np.abs(eq.gamma_deg)) < 1e-6
    # releasing the cables can only lower the minimum energy
    assert eq.energy_J < baseline.energy_J


def test_bad_initial_raises(paper, one_segment):
    other = solve_statics(one_segment, straight_cable_lengths(one_segment))
    with pytest.raises(CommandError):
        solve_statics(paper, straight_cable_lengths(paper), initial=other)
    with pytest.raises(CommandError):
        solve_statics(paper, straight_cable_lengths(paper), initial=np.zeros(5))
    with pytest.raises(CommandError):
        solve_statics(paper, ["a"] * 6)


def test_preload_and_mass_override_matter(three_segment):
    """The fixture's non-default fields change the statics (they are really used)."""
    d = three_segment
    lengths = straight_cable_lengths(d)
    eq = solve_statics(d, lengths)
    heavier = d.replace_segment(1, disk_mass_kg=0.09)
    eq_h = solve_statics(heavier, lengths)
    assert eq_h.success
    assert eq_h.com_m[0] < eq.com_m[0]  # heavier middle disks sag further
    assert heavier.total_mass_kg == pytest.approx(d.total_mass_kg + 3 * 0.045, rel=1e-12)


# --------------------------------------------------------------------------- (f) stability
@pytest.fixture(scope="module")
def antagonistic(paper):
    """The antagonistic 25 deg command, its planar equilibrium (a saddle) and the stable
    one."""
    lengths = bend_lengths(paper, [25, -25], [0, 0])
    planar = planar_saddle(paper, lengths)
    stable = solve_statics(paper, lengths)
    return lengths, planar, stable


def test_antagonistic_planar_equilibrium_is_a_saddle(paper, antagonistic):
    lengths, planar, _ = antagonistic
    assert planar.success
    assert not planar.stable
    assert planar.stability_margin < 0
    assert np.max(np.abs(planar.gamma_deg)) < 1e-6
    np.testing.assert_allclose(stationarity(paper, planar), 0.0, atol=1e-8)


def test_antagonistic_stable_equilibrium_breaks_symmetry(paper, antagonistic):
    lengths, planar, stable = antagonistic
    assert_self_consistent(paper, stable)
    g = np.max(np.abs(stable.gamma_deg))
    assert 0.1 < g < 5.0
    assert stable.energy_J < planar.energy_J
    assert float(potential_energy(paper, stable.q)) < float(potential_energy(paper, planar.q))


def test_antagonistic_mirror_image_is_also_an_equilibrium(paper, antagonistic):
    """The planar command is its own mirror image, so gamma -> -gamma (with the mirrored
    tensions) must balance as well, with the same energy."""
    lengths, _, stable = antagonistic
    np.testing.assert_allclose(lengths[PAPER_MIRROR], lengths, atol=1e-15)
    q_m = stable.q.copy()
    q_m[1::2] *= -1
    t_m = stable.tensions_N[PAPER_MIRROR]
    moments = joint_moments(paper, q_m, t_m) - stable.stop_sign * stable.stop_reactions_Nm
    np.testing.assert_allclose(moments, 0.0, atol=1e-8)
    np.testing.assert_allclose(
        cable_lengths(paper, q_m), stable.cable_lengths_m[PAPER_MIRROR], atol=1e-14
    )
    assert float(potential_energy(paper, q_m)) == pytest.approx(stable.energy_J, rel=1e-12)


def test_saddle_is_never_reported_as_success(paper, antagonistic):
    """Asking for a stable equilibrium but forbidding the escape: a failure that says why
    (started at the saddle, which the warm-start Newton accepts as a KKT point)."""
    lengths, planar, _ = antagonistic
    eq = solve_statics(paper, lengths, initial=planar, max_saddle_escapes=0)
    assert not eq.success and not eq.stable
    assert "unstable" in eq.message
    np.testing.assert_allclose(eq.q, planar.q, atol=1e-9)


# --------------------------------------------------------------------------- (g) warm start
def test_warm_start_matches_cold_solve(paper):
    previous = solve_statics(paper, bend_lengths(paper, [9.5, -6], [4, 3]))
    lengths = bend_lengths(paper, [10, -6], [4, 3])
    cold = solve_statics(paper, lengths)
    warm = solve_statics(paper, lengths, initial=previous)
    assert cold.success and warm.success
    np.testing.assert_allclose(np.degrees(warm.q), np.degrees(cold.q), rtol=0, atol=1e-7)
    np.testing.assert_allclose(warm.tensions_N, cold.tensions_N, atol=1e-6)
    # joint angles as a warm start work too
    warm_q = solve_statics(paper, lengths, initial=previous.q)
    np.testing.assert_allclose(np.degrees(warm_q.q), np.degrees(cold.q), rtol=0, atol=1e-7)


def test_warm_start_reports_its_phase(paper):
    """A warm start from a nearby result converges in the warm-start phase; the same
    command from joint angles alone (no active set to reuse) does not."""
    previous = solve_statics(paper, bend_lengths(paper, [9.5, -6], [4, 3]))
    lengths = bend_lengths(paper, [10, -6], [4, 3])
    assert solve_statics(paper, lengths, initial=previous).message == "converged (warm start)"
    from_angles = solve_statics(paper, lengths, initial=previous.q)
    assert from_angles.message == "converged (Newton from the start)"


# --------------------------------------------------------------------------- phases alone
def test_the_phases_are_tried_in_the_documented_order():
    """docs/model.md ("How the solver finds it") and the messages name these phases."""
    from serpentail.statics.phases import DESCENT_PHASES, NEWTON_PHASES, PHASES

    assert [p.name for p in PHASES] == [
        "warm start",
        "interior point",
        "Newton from the start",
        "continuation",
        "SLSQP",
        "feasibility restoration",
        "augmented Lagrangian",
    ]
    assert NEWTON_PHASES == (PHASES[0], PHASES[2]) and DESCENT_PHASES == PHASES[3:]
    assert not any(p.reported for p in PHASES[:3]) and all(p.reported for p in DESCENT_PHASES)


def test_a_given_start_is_tried_by_newton_before_the_interior_point_method():
    """The cold start walks the phases as listed; a start given as angles (or one off a
    saddle) has Newton from the start first (docs/model.md, "How the solver finds it")."""
    from serpentail.statics.phases import FAST_PHASES, in_order_for
    from serpentail.statics.start import Start

    q = np.zeros(12)
    cold = [p.name for p in in_order_for(FAST_PHASES, Start(q, cold=True))]
    given = [p.name for p in in_order_for(FAST_PHASES, Start(q))]
    assert cold == ["warm start", "interior point", "Newton from the start", "continuation"]
    assert given == ["warm start", "Newton from the start", "interior point", "continuation"]


@pytest.mark.parametrize("name", ["SLSQP", "feasibility restoration", "augmented Lagrangian"])
def test_each_descent_phase_alone_finds_the_baseline(paper, baseline, name):
    """Each descent phase with its Newton polish, from a start bent 20 deg the wrong way
    (cables longer than commanded, so the restoration has work to do), reaches the
    paper's baseline equilibrium that the fast path finds."""
    from serpentail.statics.active_set import build_equilibrium
    from serpentail.statics.phases import Kind, run_phase

    lengths = straight_cable_lengths(paper)
    start = np.asarray(uniform_bend(paper, [20, 20], [0, 0]), dtype=float)
    assert np.any(cable_lengths(paper, start) > lengths + 1e-3)  # the start is infeasible
    outcome = run_phase(name, paper, lengths, start)
    assert outcome.kind is Kind.CONVERGED and outcome.nit > 0
    cand = outcome.candidate
    assert cand.note == f"converged ({name})" and cand.nit == outcome.nit
    eq, _ = build_equilibrium(paper, lengths, cand, Tolerances(), cand.nit, cand.note)
    assert eq.success and eq.stable
    np.testing.assert_allclose(np.degrees(eq.q), np.degrees(baseline.q), rtol=0, atol=1e-7)
    np.testing.assert_allclose(eq.tensions_N, baseline.tensions_N, atol=1e-7)


def test_phases_that_do_not_apply(paper):
    """No previous result: no warm-start phase.  A start that meets the commands: no
    feasibility restoration (SLSQP already ran from it).  Commands that nothing meets:
    the restoration fails and says which cable stays too long."""
    from serpentail.statics.phases import Kind, run_phase

    lengths = straight_cable_lengths(paper)
    straight = np.zeros(paper.n_joints)
    assert run_phase("warm start", paper, lengths, straight).kind is Kind.NOT_APPLICABLE
    restoration = run_phase("feasibility restoration", paper, lengths, straight)
    assert restoration.kind is Kind.NOT_APPLICABLE and restoration.nit == 0
    infeasible = np.array([0.18, 0.24, 0.24, 0.42, 0.48, 0.48])
    failed = run_phase("feasibility restoration", paper, infeasible, straight)
    assert failed.kind is Kind.FAILED and failed.candidate is None
    assert failed.reason.startswith("the commands look infeasible within the joint limits")


def test_importing_the_solver_leaves_scipy_optimize_out():
    """scipy.optimize is imported only by the phases that use it (the descents)."""
    import subprocess
    import sys

    code = "import sys, serpentail.statics.solver; print('scipy.optimize' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------- (h) Fig. 4
def test_parallel_sweep_tension_trend(paper):
    """Fig. 4: T_1-1 rises with the parallel bend up to 15 deg, then falls at 20 deg."""
    t11 = []
    for b in (0, 5, 10, 15, 20):
        eq = solve_statics(paper, bend_lengths(paper, [b, b], [0, 0]))
        assert eq.success and eq.stable
        t11.append(eq.tensions_N[0])
    assert np.all(np.diff(t11[:4]) > 0)
    assert t11[4] < t11[3]


# --------------------------------------------------------------------------- (i) to_dict
def test_to_dict(paper, baseline):
    out = baseline.to_dict()
    for key in (
        "beta_deg",
        "gamma_deg",
        "tensions_N",
        "cable_lengths_mm",
        "commanded_lengths_mm",
        "taut",
        "at_limit",
        "stable",
        "success",
    ):
        assert key in out, key
    names = paper.cable_names
    assert list(out["tensions_N"]) == names == ["1-1", "1-2", "1-3", "2-1", "2-2", "2-3"]
    assert list(out["cable_lengths_mm"]) == names
    assert list(out["commanded_lengths_mm"]) == names
    assert out["commanded_lengths_mm"]["2-1"] == pytest.approx(480.0, abs=1e-9)
    assert out["tensions_N"]["1-1"] == pytest.approx(baseline.tensions_N[0])
    assert out["taut"] == ["1-1", "2-2", "2-3"]
    assert len(out["beta_deg"]) == len(out["gamma_deg"]) == 6
    assert out["stable"] is True and out["success"] is True
    json.loads(json.dumps(out))


# --------------------------------------------------------------------------- (j) stops
@pytest.fixture(scope="module")
def on_stops(paper):
    return solve_statics(paper, bend_lengths(paper, [30, 30], [0, 0]))


def test_joint_stops_reported(paper, on_stops):
    eq = on_stops
    assert_self_consistent(paper, eq)
    at = np.flatnonzero(eq.at_limit)
    assert len(at) >= 2
    lim = paper.joint_limit_rad
    np.testing.assert_array_equal(np.abs(eq.q[at]), lim)
    np.testing.assert_allclose(np.abs(np.degrees(eq.q[at])), 35.0, atol=1e-12)
    assert np.all(eq.stop_reactions_Nm[at] > 0)
    out = eq.to_dict()
    names = paper.joint_names
    assert set(out["at_limit"]) == {names[m] for m in at}
    assert all(v > 0 for v in out["at_limit"].values())
    json.dumps(out)


def test_stop_reactions_by_envelope_theorem(paper, on_stops):
    """dV*/d(limit) = -sum of the stop reactions (each stop moves with the limit)."""
    lcmd = on_stops.commanded_lengths_m
    h = 1e-6
    lim = paper.joint_limit_rad
    up = solve_statics(paper.replace(joint_limit_rad=lim + h), lcmd, initial=on_stops)
    down = solve_statics(paper.replace(joint_limit_rad=lim - h), lcmd, initial=on_stops)
    assert up.success and down.success
    np.testing.assert_array_equal(up.stop_sign, on_stops.stop_sign)
    np.testing.assert_array_equal(down.stop_sign, on_stops.stop_sign)
    slope = (up.energy_J - down.energy_J) / (2 * h)
    assert -slope == pytest.approx(on_stops.stop_reactions_Nm.sum(), rel=1e-6)


# --------------------------------------------------------------------------- (k) analytic
@pytest.fixture(scope="module")
def single_joint(paper):
    """One subsegment, cables at 0, 120 and 240 deg, no gravity."""
    deg = math.radians
    seg = Segment(1, (0.0, deg(120.0), deg(240.0)), 7500.0, 0.0)
    return paper.replace(segments=(seg,), gravity_m_s2=0.0, name="single joint")


def hand_piece_length_and_slope(design, beta):
    """|d| and d|d|/dbeta for d = a z + R_y(beta)(b z + rho) - rho, rho = (r_h, 0, 0)."""
    a, b, r = design.disk_to_joint_m, design.joint_to_disk_m, design.hole_radius_m
    c, s = math.cos(beta), math.sin(beta)
    dx, dz = r * (c - 1.0) + b * s, a + b * c - r * s
    ddx, ddz = -r * s + b * c, -b * s - r * c
    length = math.hypot(dx, dz)
    return length, (dx * ddx + dz * ddz) / length


def hand_beta_spring_moment(design, beta):
    """dE/dbeta of the two beta springs: u = (+-r, 0, d_dsk - a), v = R_y(beta)(+-r, 0, -d_jnt)
    about the joint center, u.R_y v = c (r^2 + (a - d_dsk) d_jnt) + s_n r h s, with
    h = a - d_dsk - d_jnt."""
    r, a = design.spring_radius_m, design.disk_to_joint_m
    dj, dd = design.spring_joint_offset_m, design.spring_disk_offset_m
    k = design.segments[0].spring_stiffness_N_per_m
    f0 = design.segments[0].spring_preload_N
    h = a - dd - dj
    c, s = math.cos(beta), math.sin(beta)
    total = 0.0
    for sgn in (1.0, -1.0):
        udotv = c * (r * r + (a - dd) * dj) + sgn * r * h * s
        l2 = r * r + (a - dd) ** 2 + r * r + dj * dj - 2 * udotv
        length = math.sqrt(l2)
        dl = -(-s * (r * r + (a - dd) * dj) + sgn * r * h * c) / length
        total += (k * (length - design.spring_rest_length_m) + f0) * dl
    return total


def test_single_joint_hand_formulas_agree_with_library(single_joint):
    """The hand formulas used below against cables.cable_jacobian and springs.spring_energy."""
    d = single_joint
    beta = math.radians(10.0)
    q = np.array([beta, 0.0])
    length, slope = hand_piece_length_and_slope(d, beta)
    assert cable_lengths(d, q)[0] == pytest.approx(length, rel=1e-14)
    jac = cable_jacobian(d, q)
    assert jac[0, 0] == pytest.approx(slope, rel=1e-12)
    assert jac[0, 1] == pytest.approx(0.0, abs=1e-15)  # cable 1 lies in the bending plane
    assert jac[1, 1] == pytest.approx(-jac[2, 1], rel=1e-12)  # cables 2, 3 mirror images
    _, grad = spring_energy(d, q, order=1)
    assert grad[0] == pytest.approx(hand_beta_spring_moment(d, beta), rel=1e-12)
    assert grad[1] == pytest.approx(0.0, abs=1e-15)  # gamma springs balance at gamma = 0


def test_single_joint_only_cable_1_taut_is_analytic(single_joint):
    """Cables 2 and 3 given 5 mm of slack: the only constraint is L_1(beta, gamma) = L_1,cmd.
    At gamma = 0 it fixes beta = 10 deg exactly, and the tension is the spring moment over
    the lever dL_1/dbeta:  T_1 = (dE_sp/dbeta) / (-dL_1/dbeta), unique."""
    d = single_joint
    beta = math.radians(10.0)
    lengths = bend_lengths(d, [10.0], [0.0])
    lengths[1:] += 0.005
    eq = solve_statics(d, lengths)
    assert_self_consistent(d, eq)
    np.testing.assert_allclose(np.degrees(eq.q), [10.0, 0.0], rtol=0, atol=1e-8)
    _, slope = hand_piece_length_and_slope(d, beta)
    assert slope < 0  # bending toward +x shortens the cable at 0 deg
    expected = hand_beta_spring_moment(d, beta) / -slope
    assert expected > 0
    assert eq.tensions_N[0] == pytest.approx(expected, rel=1e-9)
    np.testing.assert_array_equal(eq.tensions_N[1:], 0.0)
    np.testing.assert_array_equal(eq.taut, [True, False, False])

    # gamma = 0 is the minimum along the constraint curve L_1 = L_1,cmd (not a saddle)
    def energy_on_curve(gamma):
        b = brentq(
            lambda x: cable_lengths(d, np.array([x, gamma]))[0] - lengths[0],
            0.0,
            math.radians(30.0),
            xtol=1e-15,
        )
        return float(potential_energy(d, np.array([b, gamma])))

    e0 = energy_on_curve(0.0)
    assert e0 == pytest.approx(eq.energy_J, rel=1e-10)
    for g in (-3.0, -0.5, 0.5, 3.0):
        assert energy_on_curve(math.radians(g)) > e0


def test_single_joint_uniform_bend_command_fixes_the_vertex(single_joint):
    """With the exact uniform-bend lengths, cables at 0, 120, 240 deg bound a feasible set
    that is the single point (10 deg, 0): the tail must sit there.  gamma balance forces
    T_2 = T_3, beta balance T_1 |dL_1/db| = dE/db + 2 T_2 dL_2/db; the least-norm
    non-negative choice is T_2 = T_3 = 0, T_1 as with cable 1 alone."""
    d = single_joint
    beta = math.radians(10.0)
    eq = solve_statics(d, bend_lengths(d, [10.0], [0.0]))
    assert eq.success and eq.stable
    np.testing.assert_allclose(np.degrees(eq.q), [10.0, 0.0], rtol=0, atol=1e-8)
    jac = cable_jacobian(d, np.array([beta, 0.0]))
    moment = hand_beta_spring_moment(d, beta)
    t = eq.tensions_N
    assert t[1] == pytest.approx(t[2], abs=1e-9)
    assert t[0] * -jac[0, 0] == pytest.approx(moment + 2 * t[1] * jac[1, 0], rel=1e-9)
    _, slope = hand_piece_length_and_slope(d, beta)
    assert t[0] == pytest.approx(moment / -slope, rel=1e-9)
    np.testing.assert_allclose(t[1:], 0.0, atol=1e-12)


# --------------------------------------------------------------------------- hard cases
@pytest.mark.parametrize(
    "change, bend",
    [
        # heavy disks fold the tail onto its stops; the solver must not cycle or climb to a
        # saddle on the way (this case once failed: Newton left the joint range)
        ({"disk_mass_kg": 1.0, "tip_disk_mass_kg": 1.0, "joint_center_mass_kg": 1.0}, 15),
        # a nearly rigid tail: every joint on a stop, cables taut only to ~1e-8 m precision
        ({"joint_limit_rad": math.radians(0.035)}, 0),
        ({"joint_limit_rad": math.radians(1.0)}, 0),
    ],
)
def test_hard_cases_solve_and_check_out(paper, change, bend, rng):
    design = paper.replace(**change)
    eq = solve_statics(design, bend_lengths(design, [bend, bend], [0, 0]))
    assert_self_consistent(design, eq)
    assert_local_minimum(design, eq, rng)
