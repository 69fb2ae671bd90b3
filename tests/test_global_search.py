"""``search="global"``: every stable equilibrium the starts reach, the lowest one returned.

The case built to have two stable equilibria is the antagonistic 25 deg bend of the
paper's tail (beta_1..3 = 25 deg, beta_4..6 = -25 deg): its planar equilibrium is a
saddle, and the tail falls to one side or the other (a mirror pair, gamma -> -gamma).
The reference for "lowest" is independent of the solver: SLSQP on the model layer's
energy and cable lengths (numpy, finite-difference gradients) from seeded random starts.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import serpentail as st
from serpentail.cli.app import main
from serpentail.errors import CommandError
from serpentail.statics.global_search import (
    DISTINCT_Q_TOL_RAD,
    ENERGY_TIE_TOL_J,
    N_RANDOM,
    random_starts,
    solve_global,
)
from serpentail.statics.symmetry import SIDE_THRESHOLD_RAD, design_mirrors

#: Keys that every entry of ``"other_equilibria"`` must carry (issue 12).
ENTRY_KEYS = {"energy_J", "beta_deg", "gamma_deg", "tensions_N", "taut"}
ENTRY_KEYS |= {"stability_margin_Nm_per_rad"}


def antagonistic(design, b_deg):
    """Commanded lengths of the antagonistic bend (beta = b, -b per segment) [m]."""
    return st.cable_lengths(design, st.uniform_bend(design, [b_deg, -b_deg], [0, 0]))


@pytest.fixture(scope="module")
def pair():
    paper = st.TailDesign.paper()
    lengths = antagonistic(paper, 25.0)
    return paper, lengths, st.solve_statics(paper, lengths, search="global")


def _certified(eq):
    tol = st.Tolerances()
    r = eq.residuals
    return (
        eq.success
        and eq.stable
        and r.equilibrium_Nm <= tol.equilibrium_Nm
        and r.length_error_m <= tol.length_m
        and r.negative_tension_N <= tol.multiplier
        and r.negative_stop_reaction_Nm <= tol.multiplier
    )


def test_the_mirror_pair_is_found_both_certified_and_mirror_images(pair):
    paper, lengths, eq = pair
    assert eq.search == "global"
    assert len(eq.other_equilibria) == 1
    (other,) = eq.other_equilibria
    assert _certified(eq) and _certified(other)
    (mirror,) = design_mirrors(paper)
    # the other is the mirror image: angles mirrored, cables 1-2 <-> 1-3, 2-2 <-> 2-3
    np.testing.assert_allclose(other.q, mirror.apply(eq.q), atol=1e-8)
    np.testing.assert_allclose(other.tensions_N, mirror.permute_cables(eq.tensions_N), atol=1e-6)
    assert other.energy_J == pytest.approx(eq.energy_J, abs=ENERGY_TIE_TOL_J)
    # energies from the model layer (numpy), not from the solver's kernels
    for e in (eq, other):
        assert float(st.potential_energy(paper, e.q)) == pytest.approx(e.energy_J, abs=1e-12)
    # and they are two equilibria, not one: far apart, off the mirror plane
    assert np.max(np.abs(other.q - eq.q)) > 0.05


def test_of_a_mirror_pair_the_rule_picks_the_returned_one(pair):
    paper, _, eq = pair
    (mirror,) = design_mirrors(paper)
    odd = eq.q[mirror.signs < 0]
    assert odd[np.abs(odd) > SIDE_THRESHOLD_RAD][0] > 0  # first clearly non-zero gamma > 0


def _slsqp_reference(design, lengths, n_starts, seed):
    """Lowest energy of SLSQP runs on the model layer's functions, from random starts."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(seed)
    lim = design.joint_limit_rad
    best = np.inf
    for q0 in rng.uniform(-lim, lim, (n_starts, design.n_joints)):
        res = minimize(
            lambda q: float(st.potential_energy(design, q)),
            q0,
            method="SLSQP",
            bounds=[(-lim, lim)] * design.n_joints,
            constraints=[{"type": "ineq", "fun": lambda q: lengths - st.cable_lengths(design, q)}],
            options={"maxiter": 400, "ftol": 1e-12},
        )
        feasible = np.all(st.cable_lengths(design, res.x) <= lengths + 1e-9)
        if res.success and feasible:
            best = min(best, float(res.fun))
    return best


@pytest.mark.parametrize(
    "bend",
    [("antagonistic 25", [25.0, -25.0], [0.0, 0.0]), ("spatial", [20.0, -5.0], [10.0, 15.0])],
    ids=lambda b: b[0],
)
def test_no_independent_multistart_finds_a_lower_energy(paper, bend):
    _, beta, gamma = bend
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, beta, gamma))
    eq = st.solve_statics(paper, lengths, search="global")
    assert _certified(eq), eq.message
    reference = _slsqp_reference(paper, lengths, n_starts=12, seed=7)
    assert np.isfinite(reference)
    assert eq.energy_J <= reference + 1e-7
    # and never above the cold default's equilibrium
    cold = st.solve_statics(paper, lengths)
    assert eq.energy_J <= cold.energy_J + ENERGY_TIE_TOL_J


def test_three_minima_distinct_sorted_certified_and_below_the_cold_default(paper):
    """A spatial command of the paper's tail with three stable equilibria (no mirror)."""
    rng = np.random.default_rng(0)
    lim = paper.joint_limit_rad
    lengths = st.cable_lengths(paper, rng.uniform(-lim, lim, paper.n_joints))
    eq = solve_global(paper, lengths, local_solve=st.solve_statics, n_random=8)
    found = (eq, *eq.other_equilibria)
    assert len(found) >= 2
    energies = [e.energy_J for e in found]
    assert all(b >= a - ENERGY_TIE_TOL_J for a, b in zip(energies, energies[1:], strict=False))
    for i, a in enumerate(found):
        assert _certified(a)
        assert float(st.potential_energy(paper, a.q)) == pytest.approx(a.energy_J, abs=1e-12)
        for b in found[i + 1 :]:
            assert np.max(np.abs(a.q - b.q)) > DISTINCT_Q_TOL_RAD
    cold = st.solve_statics(paper, lengths)
    assert eq.energy_J <= cold.energy_J + ENERGY_TIE_TOL_J
    assert any(np.max(np.abs(cold.q - e.q)) <= 1e-6 for e in found)  # the cold one is listed


def test_a_single_equilibrium_has_no_others_and_json_says_so(paper, capsys):
    lengths = st.straight_cable_lengths(paper)
    eq = st.solve_statics(paper, lengths, search="global")
    assert eq.success and eq.other_equilibria == ()
    np.testing.assert_allclose(eq.q, st.solve_statics(paper, lengths).q, atol=1e-8)
    d = eq.to_dict()
    assert d["search"] == "global" and d["other_equilibria"] == []
    local = st.solve_statics(paper, st.straight_cable_lengths(paper)).to_dict()
    assert "other_equilibria" not in local and "search" not in local


def test_cli_search_global_json_lists_the_other_equilibria(capsys):
    assert main(["solve", "--bend-deg", "25", "-25", "0", "0", "--search", "global", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["search"] == "global" and len(out["other_equilibria"]) == 1
    (other,) = out["other_equilibria"]
    assert ENTRY_KEYS <= set(other)
    # the mirror image: gamma negated, 1-2 and 1-3 swapped
    np.testing.assert_allclose(other["gamma_deg"], [-g for g in out["gamma_deg"]], atol=1e-6)
    assert other["tensions_N"]["1-2"] == pytest.approx(out["tensions_N"]["1-3"], abs=1e-6)
    assert main(["solve", "--bend-deg", "25", "-25", "0", "0", "--search", "global"]) == 0
    text = capsys.readouterr().out
    assert "global search: 1 other stable equilibrium" in text


@pytest.mark.parametrize("seed", range(4))
def test_global_search_is_the_same_under_round_off_and_cable_permutation(pair, seed):
    paper, lengths, reference = pair
    (mirror,) = design_mirrors(paper)
    rng = np.random.default_rng(seed)
    noisy = lengths * (1 + rng.normal(0.0, 1e-15, lengths.shape))
    if seed % 2:
        noisy = noisy[mirror.cable_permutation]  # the same command, its cables swapped
    eq = st.solve_statics(paper, noisy, search="global")
    np.testing.assert_allclose(eq.q, reference.q, atol=1e-8)
    assert len(eq.other_equilibria) == len(reference.other_equilibria)


def test_random_starts_are_seeded_and_within_the_limits(paper):
    a = random_starts(paper, N_RANDOM, 0)
    np.testing.assert_array_equal(a, random_starts(paper, N_RANDOM, 0))
    assert not np.array_equal(a, random_starts(paper, N_RANDOM, 1))
    assert a.shape == (N_RANDOM, paper.n_joints)
    assert np.all(np.abs(a) <= paper.joint_limit_rad)
    # odd rows are uniform bends: every joint of a segment at the same angle
    beta = a[1::2, 0::2]
    np.testing.assert_array_equal(beta[:, 0], beta[:, 1])


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"n_random": -1}, "n_random"),
        ({"n_random": 2.5}, "n_random"),
        ({"seed": -3}, "seed"),
        ({"method": "paper"}, "method"),
    ],
)
def test_bad_arguments_name_themselves(paper, kwargs, needle):
    with pytest.raises(CommandError, match=needle):
        solve_global(
            paper, st.straight_cable_lengths(paper), local_solve=st.solve_statics, **kwargs
        )


def test_an_unknown_search_is_a_command_error(paper):
    with pytest.raises(CommandError, match="search = 'everywhere'"):
        st.solve_statics(paper, st.straight_cable_lengths(paper), search="everywhere")


def test_an_infeasible_command_is_reported_without_a_search(paper):
    eq = st.solve_statics(paper, [0.18, 0.24, 0.24, 0.42, 0.48, 0.48], search="global")
    assert eq.status == "infeasible" and eq.search == "global"
    assert eq.infeasibility is not None
