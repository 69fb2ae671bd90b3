"""Inverse statics: round trips, reachability, bounds, gravity compensation, symmetry, paths.

Every answer is checked from outside the inverse solver: the returned commands are solved
again by ``solve_statics`` (warm and cold), and the equilibrium is re-checked by the
independent force-recursion check of tests/test_properties.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_properties import assert_equilibrium_checks_out

import serpentail as st
from serpentail.cli.app import main
from serpentail.inverse.sensitivity import command_sensitivity
from serpentail.inverse.targets import kinematic_segment_ends

TOL_M = 1e-5  # the documented default tolerance_m


def random_design(rng: np.random.Generator) -> st.TailDesign:
    """A two-segment tail with random stiffness, masses and subsegment counts."""
    d = st.TailDesign.paper()
    d = d.replace(
        disk_mass_kg=d.disk_mass_kg * rng.uniform(0.5, 1.5),
        tip_disk_mass_kg=d.tip_disk_mass_kg * rng.uniform(0.5, 2.0),
        name="random",
    )
    for seg in range(d.n_segments):
        s = d.segments[seg]
        d = d.replace_segment(
            seg,
            subsegments=int(rng.integers(2, 5)),
            spring_stiffness_N_per_m=s.spring_stiffness_N_per_m * rng.uniform(0.6, 1.6),
        )
    return d


def forward_case(design, rng, spread_deg=12.0) -> st.StaticEquilibrium:
    """A stable equilibrium of random uniform-bend commands (the target's source)."""
    n = design.n_segments
    q = st.uniform_bend(
        design, rng.uniform(-spread_deg, spread_deg, n), rng.uniform(-spread_deg, spread_deg, n)
    )
    eq = st.solve_statics(design, st.cable_lengths(design, q))
    assert eq.success and eq.stable
    return eq


def assert_answer_holds(design, inv, target_points) -> None:
    """The commands hold the returned equilibrium, certified, stable, at the target."""
    assert inv.success, inv.message
    eq = inv.equilibrium
    assert_equilibrium_checks_out(design, eq)
    assert eq.stable and eq.stability_margin > 0
    again = st.solve_statics(design, inv.commanded_lengths_m, initial=eq)
    assert again.success and again.stable
    np.testing.assert_allclose(again.q, eq.q, atol=1e-8)
    np.testing.assert_allclose(again.commanded_lengths_m, inv.commanded_lengths_m, atol=0)
    reached = np.atleast_2d(inv.achieved_m)
    assert np.max(np.linalg.norm(reached - np.atleast_2d(target_points), axis=1)) <= TOL_M
    if inv.reached_cold:
        cold = st.solve_statics(design, inv.commanded_lengths_m)
        np.testing.assert_allclose(cold.q, eq.q, atol=1e-6)


# --------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("seed", range(4))
def test_round_trip_tip_and_com_on_random_designs(seed):
    rng = np.random.default_rng(seed)
    d = random_design(rng)
    eq = forward_case(d, rng)
    inv = st.solve_inverse(d, tip_m=eq.tip_position_m)
    assert_answer_holds(d, inv, eq.tip_position_m)
    np.testing.assert_allclose(inv.equilibrium.tip_position_m, eq.tip_position_m, atol=TOL_M)
    inv = st.solve_inverse(d, com_m=eq.com_m)
    assert_answer_holds(d, inv, eq.com_m)
    np.testing.assert_allclose(inv.equilibrium.com_m, eq.com_m, atol=TOL_M)


def test_held_workspace_points_are_reached():
    # Points of the workspace are held by construction (each a forward solve of a sampled
    # command, certified stable), so none may be reported unreachable; some of them lie
    # beyond a local minimum of the distance seen from the straight tail (strong bends,
    # joints on stops), which is what the atlas starts are for.
    d = st.TailDesign.paper()
    ws = st.workspace(d, samples=512, seed=3, progress=False)
    for p in ws.points_m[:: len(ws.points_m) // 8][:8]:
        inv = st.solve_inverse(d, tip_m=p)
        assert inv.status == "ok", (p, inv.message)
        assert_answer_holds(d, inv, p)


def test_least_tension_answer_needs_no_more_than_the_source_command():
    # the source command is one member of the family reaching its tip: the answer,
    # which minimises sum T^2, carries at most as much
    rng = np.random.default_rng(7)
    d = st.TailDesign.paper()
    for _ in range(3):
        eq = forward_case(d, rng)
        inv = st.solve_inverse(d, tip_m=eq.tip_position_m)
        assert inv.success
        assert inv.objective_N2 <= np.sum(eq.tensions_N**2) * (1 + 1e-6)


def test_base_moment_target_is_the_com_seen_from_the_base():
    rng = np.random.default_rng(3)
    d = st.TailDesign.paper()
    eq = forward_case(d, rng)
    weight = d.total_mass_kg * d.gravity_m_s2
    # the statics of the source: M = W (0, -com_z, com_y)
    np.testing.assert_allclose(
        eq.base_moment_Nm, weight * np.array([0.0, -eq.com_m[2], eq.com_m[1]]), atol=1e-9
    )
    inv = st.solve_inverse(d, base_moment_Nm=eq.base_moment_Nm)
    assert inv.success, inv.message
    np.testing.assert_allclose(
        inv.equilibrium.base_moment_Nm, eq.base_moment_Nm, atol=TOL_M * weight
    )
    np.testing.assert_allclose(inv.equilibrium.com_m[1:], eq.com_m[1:], atol=TOL_M)


def test_segment_ends_and_tip_axis_round_trip():
    rng = np.random.default_rng(11)
    d = st.TailDesign.paper()
    eq = forward_case(d, rng, spread_deg=8.0)
    ends = kinematic_segment_ends(d, eq.q)
    inv = st.solve_inverse(d, segment_ends_m=ends)
    assert_answer_holds(d, inv, ends)
    axis = eq.tip_rotation[:, 2]
    inv = st.solve_inverse(d, tip_m=eq.tip_position_m, tip_axis=2.0 * axis)
    assert_answer_holds(d, inv, eq.tip_position_m)
    assert inv.axis_error_rad <= 1e-4


def test_warm_start_from_a_previous_answer():
    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(5))
    first = st.solve_inverse(d, tip_m=eq.tip_position_m)
    second = st.solve_inverse(d, tip_m=eq.tip_position_m + [0.0, 0.0005, 0.0], initial=first)
    assert_answer_holds(d, second, eq.tip_position_m + [0.0, 0.0005, 0.0])


# --------------------------------------------------------------------------- sensitivity
def test_command_sensitivity_matches_finite_differences_of_solve_statics():
    d = st.TailDesign.paper()
    eq = st.solve_statics(d, st.cable_lengths(d, st.uniform_bend(d, [8, 4], [3, -2])))
    assert eq.success
    sens = command_sensitivity(d, eq)
    h = 1e-6
    for c in range(d.n_cables):
        dl = np.zeros(d.n_cables)
        dl[c] = h
        plus = st.solve_statics(d, eq.commanded_lengths_m + dl, initial=eq)
        minus = st.solve_statics(d, eq.commanded_lengths_m - dl, initial=eq)
        assert np.array_equal(plus.taut, eq.taut) and np.array_equal(minus.taut, eq.taut)
        fd = (plus.q - minus.q) / (2 * h)
        np.testing.assert_allclose(sens[:, c], fd, rtol=1e-4, atol=1e-4 * np.max(np.abs(fd)) + 1e-9)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"tip_m": [0, 0, 0.4], "tip_axis": [0, 0, 1]},
        {"com_m": [0, 0, 0.2]},
        {"base_moment_Nm": [0, 0.1, 0.1]},
        {"segment_ends_m": np.zeros((2, 3))},
    ],
    ids=["tip+axis", "com", "base_moment", "segment_ends"],
)
def test_target_values_and_jacobians(kwargs):
    from serpentail.inverse.targets import make_target, target_jacobian

    d = st.TailDesign.paper()
    q = np.random.default_rng(0).uniform(-0.3, 0.3, d.n_joints)
    target = make_target(d, **kwargs)
    h, jac = target_jacobian(d, target, q)
    pose = st.forward_kinematics(d, q)
    eq_like = {"tip": pose.tip_position_m, "ends": pose.disk_center_m[[2, 5]].reshape(-1)}
    if "tip_m" in kwargs:
        np.testing.assert_allclose(h, np.concatenate([eq_like["tip"], pose.tip_rotation[:, 2]]))
    if "segment_ends_m" in kwargs:
        np.testing.assert_allclose(h, eq_like["ends"])
    eps = 1e-6
    fd = np.stack(
        [
            (
                target_jacobian(d, target, q + eps * e)[0]
                - target_jacobian(d, target, q - eps * e)[0]
            )
            / (2 * eps)
            for e in np.eye(d.n_joints)
        ],
        axis=1,
    )
    np.testing.assert_allclose(jac, fd, atol=1e-8 * max(1.0, np.max(np.abs(fd))))


def test_com_and_base_moment_values_match_the_statics():
    from serpentail.inverse.targets import make_target, target_values

    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(8))
    np.testing.assert_allclose(
        target_values(d, make_target(d, com_m=[0, 0, 0]), eq.q), eq.com_m, atol=1e-12
    )
    h = target_values(d, make_target(d, base_moment_Nm=[0, 0, 0]), eq.q)
    np.testing.assert_allclose(h, eq.base_moment_Nm[1:], atol=1e-9)


# --------------------------------------------------------------------------- reachability
def test_far_target_is_unreachable_with_the_nearest_point_and_a_reason():
    d = st.TailDesign.paper()
    inv = st.solve_inverse(d, tip_m=[0.0, 0.0, 1.0])  # beyond the tail's length
    assert inv.status == "unreachable" and not inv.success
    total_length = d.n_subsegments * (d.disk_to_joint_m + d.joint_to_disk_m)
    assert inv.error_m >= 1.0 - total_length - 1e-9
    # the nearest point is a real, certified, stable equilibrium of the commands
    assert_equilibrium_checks_out(d, inv.equilibrium)
    assert inv.equilibrium.stable
    np.testing.assert_allclose(inv.achieved_m, inv.equilibrium.tip_position_m, atol=0)
    assert inv.error_m == pytest.approx(np.linalg.norm(inv.achieved_m - [0, 0, 1.0]))
    assert inv.binding and "unreachable" in inv.message


def test_just_inside_the_boundary_is_reached_and_just_outside_is_not():
    # walk the tip sideways in 1 mm steps from a reachable point until it leaves the
    # workspace: every step before the edge is reached, every step after it is not, and
    # the first one outside is less than a step away from what the tail can hold
    d = st.TailDesign.paper()
    q = st.uniform_bend(d, [10, 10], [0, 0])
    p0 = st.solve_statics(d, st.cable_lengths(d, q)).tip_position_m
    steps = p0 + np.outer(np.arange(60) * 1e-3, [0.0, 1.0, 0.0])
    path = st.solve_inverse_path(d, tip_m=steps)
    ok = path.success
    assert ok[0] and not ok[-1]
    k = int(np.argmin(ok))  # the first step outside
    assert np.all(ok[:k]) and not np.any(ok[k:])
    assert set(path.status[k:]) == {"unreachable"}
    inside, outside = path.results[k - 1], path.results[k]
    assert_answer_holds(d, inside, steps[k - 1])
    assert TOL_M < outside.error_m < 1e-3
    errors = path.error_m[k:]
    assert np.all(np.diff(errors) > 0)  # further out, further from the nearest point
    assert st.solve_inverse(d, tip_m=steps[k]).status == "unreachable"  # cold, too


# --------------------------------------------------------------------------- bounds
def test_tension_min_keeps_every_cable_taut_and_tension_max_is_respected():
    # reached or not, every answer respects the bounds; with tension_min_N > 0 no cable
    # of the result is slack; a target that the bounds make unreachable says so
    d = st.TailDesign.paper()
    rng = np.random.default_rng(2)
    reached_min = reached_cap = 0
    for _ in range(4):
        eq = forward_case(d, rng)
        inv = st.solve_inverse(d, tip_m=eq.tip_position_m, tension_min_N=1.0)
        assert inv.status in ("ok", "unreachable"), inv.message
        assert np.all(inv.equilibrium.taut)
        assert np.all(inv.equilibrium.tensions_N >= 1.0 - 1e-6)
        if inv.success:
            reached_min += 1
            assert_answer_holds(d, inv, eq.tip_position_m)
        else:
            assert any(b.startswith(("tension_min_N", "joint stops")) for b in inv.binding)
        free = st.solve_inverse(d, tip_m=eq.tip_position_m)
        cap = 0.98 * float(np.max(free.equilibrium.tensions_N))
        capped = st.solve_inverse(d, tip_m=eq.tip_position_m, tension_max_N=cap)
        assert capped.status in ("ok", "unreachable")
        assert np.all(capped.equilibrium.tensions_N <= cap + 1e-6)
        if capped.success:
            reached_cap += 1
            assert_answer_holds(d, capped, eq.tip_position_m)
        else:
            assert any("tension_max_N" in b for b in capped.binding)
    assert reached_min >= 1 and reached_cap >= 1


def test_slack_cables_get_their_path_plus_the_margin():
    from serpentail.inverse.solver import SLACK_MARGIN_M

    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(4))
    inv = st.solve_inverse(d, tip_m=eq.tip_position_m)
    e = inv.equilibrium
    assert not np.all(e.taut)  # the least-tension answer leaves antagonists slack
    np.testing.assert_allclose(
        inv.commanded_lengths_m[~e.taut], e.cable_lengths_m[~e.taut] + SLACK_MARGIN_M, atol=1e-9
    )


# --------------------------------------------------------------------------- gravity compensation
def test_gravity_compensation_of_the_parallel_recipe_at_15_deg():
    d = st.TailDesign.paper()
    q_kin = st.uniform_bend(d, [15, 15], [0, 0])
    kin = kinematic_segment_ends(d, q_kin)
    naive = st.solve_statics(d, st.cable_lengths(d, q_kin))
    naive_err = np.linalg.norm(kinematic_segment_ends(d, naive.q) - kin, axis=1)
    np.testing.assert_allclose(naive_err * 1e3, [79, 205], atol=1.0)  # the numbers
    inv = st.solve_inverse(d, bend_deg=([15, 15], [0, 0]))
    assert inv.equilibrium.success and inv.equilibrium.stable
    np.testing.assert_allclose(inv.target_m, kin, atol=1e-12)
    err = np.linalg.norm(kinematic_segment_ends(d, inv.equilibrium.q) - kin, axis=1)
    np.testing.assert_allclose(err, inv.point_errors_m, atol=1e-12)
    # a generic least-squares search over the six commands got about 15 mm and 5 mm
    assert err[0] <= 15.0e-3 + 0.1e-3 and err[1] <= 5.0e-3 + 0.1e-3
    assert np.sum(err**2) <= 15.0e-3**2 + 5.0e-3**2
    assert inv.status == "unreachable" and inv.binding


# --------------------------------------------------------------------------- symmetry
def test_mirrored_target_gives_mirrored_commands():
    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(9))
    p = eq.tip_position_m
    a = st.solve_inverse(d, tip_m=p)
    b = st.solve_inverse(d, tip_m=p * [1, -1, 1])
    assert a.success and b.success
    perm = [0, 2, 1, 3, 5, 4]  # 1-2 <-> 1-3, 2-2 <-> 2-3
    np.testing.assert_allclose(b.commanded_lengths_m, a.commanded_lengths_m[perm], atol=1e-9)
    np.testing.assert_allclose(b.equilibrium.gamma_rad, -a.equilibrium.gamma_rad, atol=1e-8)


def test_symmetric_target_gives_symmetric_commands():
    d = st.TailDesign.paper()
    inv = st.solve_inverse(d, tip_m=[-0.10, 0.0, 0.44])
    assert inv.success, inv.message
    lc = inv.commanded_lengths_m
    assert lc[1] == lc[2] and lc[4] == lc[5]
    assert np.all(inv.equilibrium.gamma_rad == 0.0)


# --------------------------------------------------------------------------- paths
def test_path_of_nearby_targets_gives_nearby_commands(tmp_path):
    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(6), spread_deg=6.0)
    steps = eq.tip_position_m + np.outer(np.arange(12) * 1e-3, [0.0, 1.0, 0.0])
    path = st.solve_inverse_path(d, tip_m=steps)
    assert len(path) == 12 and np.all(path.success), path.status
    assert len(path.jumps) == 0
    for r, p in zip(path.results, steps, strict=True):
        assert_answer_holds(d, r, p)
    dl = np.abs(np.diff(path.commanded_lengths_m, axis=0))
    assert np.max(dl) < 2e-3  # a 1 mm tip step moves no command by more than 2 mm
    rows = list(csv_rows(path.to_csv(tmp_path / "p.csv")))
    assert len(rows) == 12 and float(rows[3]["target_y_mm"]) == pytest.approx(steps[3, 1] * 1e3)
    data = json.loads(path.to_json())
    assert data["steps"] == 12 and len(data["results"]) == 12


def csv_rows(text):
    import csv
    import io

    return csv.DictReader(io.StringIO(text))


# --------------------------------------------------------------------------- input errors
@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"tip_m": [0.1, 0.2]}, ["tip_m", "shape (3,)", "[m]"]),
        ({"tip_m": ["a", 0, 0]}, ["tip_m", "numbers"]),
        ({"tip_m": [np.nan, 0, 0]}, ["tip_m", "finite"]),
        ({}, ["exactly one target"]),
        ({"tip_m": [0, 0, 0.4], "com_m": [0, 0, 0.2]}, ["exactly one target"]),
        ({"com_m": [0, 0, 0.2], "tip_axis": [0, 0, 1]}, ["tip_axis", "tip_m"]),
        ({"tip_m": [0, 0, 0.4], "tip_axis": [0, 0, 0]}, ["tip_axis", "direction"]),
        ({"base_moment_Nm": [0.1, 0, 0]}, ["base_moment_Nm[0]", "N m", "must be 0"]),
        ({"segment_ends_m": [[0, 0, 0.2]]}, ["segment_ends_m", "(2, 3)"]),
        ({"bend_deg": ([15], [0, 0])}, ["bend_deg betas", "(2,)", "deg"]),
        ({"tip_m": [0, 0, 0.4], "tension_min_N": -1}, ["tension_min_N", ">= 0"]),
        ({"tip_m": [0, 0, 0.4], "tension_max_N": 0.0}, ["tension_max_N", "larger"]),
    ],
)
def test_bad_targets_raise_one_line_command_errors(kwargs, words):
    with pytest.raises(st.CommandError) as info:
        st.solve_inverse(st.TailDesign.paper(), **kwargs)
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg


def test_cli_inverse_json_ok_and_unreachable(capsys):
    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(1))
    tip_mm = [f"{v * 1e3:.6f}" for v in eq.tip_position_m]
    assert main(["inverse", "--tip-mm", *tip_mm, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in eq.to_dict():
        assert key in out
    assert out["target"]["kind"] == "tip" and out["status"] == "ok"
    assert out["error_mm"] <= 0.01 and isinstance(out["reached_cold"], bool)
    assert main(["inverse", "--tip-mm", "0", "0", "1000", "--json"]) == 7
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "unreachable" and len(out["achieved_mm"]) == 3
    assert main(["inverse", "--bend-deg", "15", "15", "0", "0", "--json"]) == 7
    out = json.loads(capsys.readouterr().out)
    assert out["target"] == {"kind": "bend", "value": [15.0, 15.0, 0.0, 0.0]}
    assert np.array(out["achieved_mm"]).shape == (2, 3)


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--tip-mm", "1", "2"], ["--tip-mm", "3 values", "got 2"]),
        (["--bend-deg", "15", "15"], ["--bend-deg", "4 values", "got 2"]),
        (["--tip-mm", "1", "x", "3"], ["--tip-mm", "invalid float"]),
        (["--com-mm", "0", "0", "200", "--tip-axis", "0", "0", "1"], ["--tip-axis"]),
        (["--tip-mm", "0", "0", "400", "--min-tension-N", "-2"], ["tension_min_N", ">= 0"]),
    ],
)
def test_cli_inverse_bad_input_exits_2_with_one_line(argv, words, capsys):
    assert main(["inverse", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    for w in words:
        assert w in err


def test_cli_inverse_path_csv(tmp_path, capsys):
    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(6), spread_deg=6.0)
    lines = ["tip_x_mm,tip_y_mm,tip_z_mm"]
    for k in range(3):
        x, y, z = (eq.tip_position_m + [0, k * 1e-3, 0]) * 1e3
        lines.append(f"{x:.6f},{y:.6f},{z:.6f}")
    f = tmp_path / "path.csv"
    f.write_text("\n".join(lines) + "\n")
    assert main(["inverse", "--path-csv", str(f)]) == 0
    rows = list(csv_rows(capsys.readouterr().out))
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows)
    f.write_text("x,y\n1,2\n")
    assert main(["inverse", "--path-csv", str(f)]) == 2
    assert "tip_x_mm" in capsys.readouterr().err


def test_warm_path_steps_are_the_least_tension_answers():
    """A warm-started path step returns the answer of a cold solve of the same target."""
    from serpentail.inverse.solver import SLACK_MARGIN_M

    d = st.TailDesign.paper()
    eq = forward_case(d, np.random.default_rng(6), spread_deg=6.0)
    steps = eq.tip_position_m + np.outer(np.arange(9) * 1e-3, [0.0, 1.0, 0.0])
    path = st.solve_inverse_path(d, tip_m=steps)
    assert np.all(path.success), path.status
    for k in (2, 5, 8):
        warm, cold = path.results[k], st.solve_inverse(d, tip_m=steps[k])
        assert cold.success, cold.message
        assert_answer_holds(d, warm, steps[k])
        tw, tc = warm.equilibrium.tensions_N, cold.equilibrium.tensions_N
        np.testing.assert_allclose(tw, tc, atol=1e-4)
        assert np.sum(tw**2) == pytest.approx(np.sum(tc**2), rel=1e-6)
        np.testing.assert_allclose(warm.equilibrium.q, cold.equilibrium.q, atol=1e-5)
        slack = tw == 0.0
        gap = warm.commanded_lengths_m - warm.equilibrium.cable_lengths_m
        assert np.all(np.abs(gap[slack] - SLACK_MARGIN_M) < 0.1 * SLACK_MARGIN_M)
