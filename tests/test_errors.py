"""Errors: the exception hierarchy, validation in the API, buildable geometry, feasibility
of commands, the status of failed solves, and the examples of ``docs/errors.md``.

The examples on that page are checked against the real messages here.  After changing a
message, regenerate the ``console`` outputs of the page with::

    python tests/test_errors.py --write

(the ``>>>`` examples are doctests: a failure prints the actual output to copy).
"""

from __future__ import annotations

import contextlib
import dataclasses
import doctest
import io
import json
import math
import os
import re
import shlex
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from conftest import planar_saddle

import serpentail as st
from serpentail.cli.app import EXIT_CODES, main
from serpentail.design.tail import MAX_SUBSEGMENTS, MIN_CLEARANCE_M
from serpentail.errors import ERROR_KINDS
from serpentail.model.kinematics import forward_kinematics
from serpentail.model.springs import spring_lengths
from serpentail.statics.feasibility import FEASIBILITY_TOL_M, check_feasibility

ROOT = Path(__file__).parents[1]
DOC = ROOT / "docs" / "errors.md"
DEG = math.radians


# --------------------------------------------------------------------------- hierarchy
def test_hierarchy_and_builtin_bases():
    assert issubclass(st.DesignError, st.SerpentailError) and issubclass(st.DesignError, ValueError)
    assert issubclass(st.CommandError, st.SerpentailError)
    assert issubclass(st.CommandError, ValueError)
    assert issubclass(st.InfeasibleCommandError, st.CommandError)
    assert not issubclass(st.InfeasibleCommandError, st.SolverError)
    assert issubclass(st.SolverError, RuntimeError)
    for cls in (st.ConvergenceError, st.SingularSystemError, st.UnstableEquilibriumError):
        assert issubclass(cls, st.SolverError)
        assert not issubclass(cls, st.CommandError)
    assert not issubclass(st.DesignError, st.CommandError)


def test_kinds_are_unique_and_every_failure_status_has_one():
    kinds = [cls.kind for cls in ERROR_KINDS.values()]
    assert len(set(kinds)) == len(kinds)
    from serpentail.statics.equilibrium import STATUSES

    for status in STATUSES[1:]:
        assert status in ERROR_KINDS and status in EXIT_CODES
    for kind in kinds:
        assert kind in EXIT_CODES


def test_error_to_dict_carries_the_facts():
    exc = st.InfeasibleCommandError(
        "too short",
        cables=("1-1",),
        shortfall_mm=(2.5,),
        nearest_feasible_lengths_m=np.array([0.2425, 0.24]),
        hint="lengthen 1-1",
        iterations=7,
    )
    out = exc.to_dict()
    assert out["kind"] == "infeasible" and out["message"] == "too short"
    assert out["hint"] == "lengthen 1-1"
    assert out["details"]["shortfall_mm"] == {"1-1": 2.5}
    assert out["details"]["nearest_feasible_lengths_mm"] == [242.5, 240.0]
    assert out["details"]["iterations"] == 7
    json.dumps(out)
    assert str(st.DesignError("x = 1 m: must be > 2 m")) == "x = 1 m: must be > 2 m"


# --------------------------------------------------------------------------- API validation
PAPER = st.TailDesign.paper()
ANGLES = (0.0, DEG(120.0), DEG(240.0))

API_ERRORS = [
    # id, a call that must raise DesignError, substrings of the message
    ("mm-in-metres", lambda: PAPER.replace(disk_to_joint_m=40),
     ["disk_to_joint_m = 40 m", "0.0001 to 1 m", "did you give mm?", "40 mm = 0.04 m"]),
    ("numpy-scalar-shown-plainly", lambda: PAPER.replace(hole_radius_m=np.float64(40.0)),
     ["hole_radius_m = 40.0 m:", "realistic range"]),
    ("nan-length", lambda: PAPER.replace(hole_radius_m=float("nan")),
     ["hole_radius_m = nan m", "finite"]),
    ("inf-gravity", lambda: PAPER.replace(gravity_m_s2=float("inf")),
     ["gravity_m_s2 = inf m/s^2", "finite"]),
    ("string-length", lambda: PAPER.replace(spring_radius_m="6 mm"),
     ["spring_radius_m = '6 mm'", "must be a number in m", "str"]),
    ("negative-mass", lambda: PAPER.replace(disk_mass_kg=-0.01),
     ["disk_mass_kg = -0.01 kg", "must be >= 0 kg", "0 to 10 kg"]),
    ("grams-in-kg", lambda: PAPER.replace(joint_center_mass_kg=10.91),
     ["joint_center_mass_kg = 10.91 kg", "did you give g?", "10.91 g = 0.01091 kg"]),
    ("zero-rest-length", lambda: PAPER.replace(spring_rest_length_m=0.0),
     ["spring_rest_length_m = 0.0 m", "must be > 0 m"]),
    ("negative-gravity", lambda: PAPER.replace(gravity_m_s2=-9.81),
     ["gravity_m_s2 = -9.81 m/s^2", ">= 0", "0 to 100 m/s^2"]),
    ("limit-zero", lambda: PAPER.replace(joint_limit_rad=0.0),
     ["joint_limit_rad = 0.0 rad", "strictly between 0 and 1.5708 rad"]),
    ("limit-90", lambda: PAPER.replace(joint_limit_rad=math.pi / 2),
     ["joint_limit_rad = 1.5707963267948966 rad (90 deg)", "(0 and 90 deg)"]),
    ("limit-in-degrees", lambda: PAPER.replace(joint_limit_rad=35.0),
     ["joint_limit_rad = 35.0 rad", "did you give deg?", "35.0 deg = 0.610865 rad"]),
    ("name-not-string", lambda: PAPER.replace(name=5), ["name = 5", "must be a string"]),
    ("no-segments", lambda: PAPER.replace(segments=()), ["segments = []", "at least one"]),
    ("not-a-segment", lambda: PAPER.replace(segments=(3,)),
     ["segments[1] = 3", "serpentail.Segment"]),
    ("misspelt-field", lambda: PAPER.replace(hole_radius=0.034),
     ["TailDesign has no field 'hole_radius'", "did you mean hole_radius_m?", "SI units"]),
    ("file-unit-field", lambda: PAPER.replace(disk_g=58.3),
     ["no field 'disk_g'", "did you mean disk_mass_kg?"]),
    ("misspelt-segment-field", lambda: PAPER.replace_segment(0, stiffness_N_per_m=1.0),
     ["Segment has no field 'stiffness_N_per_m'", "spring_stiffness_N_per_m"]),
    ("segment-index", lambda: PAPER.replace_segment(2, subsegments=4),
     ["replace_segment: index = 2", "0...1"]),
    ("zero-subsegments", lambda: st.Segment(0, ANGLES, 7500.0),
     ["Segment.subsegments = 0", ">= 1"]),
    ("fractional-subsegments", lambda: st.Segment(2.5, ANGLES, 7500.0),
     ["Segment.subsegments = 2.5", "whole number"]),
    ("too-many-subsegments", lambda: st.Segment(500, ANGLES, 7500.0),
     ["Segment.subsegments = 500", "1 to 200"]),
    ("too-many-in-all", lambda: PAPER.replace_segment(0, subsegments=150).replace_segment(
        1, subsegments=100), ["250 subsegments in all", f"at most {MAX_SUBSEGMENTS}"]),
    ("zero-stiffness", lambda: st.Segment(3, ANGLES, 0.0),
     ["Segment.spring_stiffness_N_per_m = 0.0 N/m", "must be > 0 N/m", "<= 1e9 N/m"]),
    ("absurd-stiffness", lambda: st.Segment(3, ANGLES, 1e12),
     ["Segment.spring_stiffness_N_per_m = 1000000000000.0 N/m", "realistic range"]),
    ("inf-preload", lambda: st.Segment(3, ANGLES, 7500.0, float("inf")),
     ["Segment.spring_preload_N = inf N", "finite"]),
    ("negative-segment-mass", lambda: st.Segment(3, ANGLES, 7500.0, disk_mass_kg=-1.0),
     ["Segment.disk_mass_kg = -1.0 kg", ">= 0"]),
    ("no-cables", lambda: st.Segment(3, (), 7500.0),
     ["Segment.cable_angles_rad = []", "at least one cable"]),
    ("duplicate-angle", lambda: st.Segment(3, (0.0, 2 * math.pi, 1.0), 7500.0),
     ["cables 1 and 2 share the angle", "own hole"]),
    ("angles-in-degrees", lambda: st.Segment(3, (0.0, 120.0, 240.0), 7500.0),
     ["Segment.cable_angles_rad[2] = 120.0 rad", "did you give deg?", "2.0944 rad"]),
    ("too-many-cables", lambda: st.Segment(3, tuple(np.linspace(0, 6, 37)), 7500.0),
     ["37 cables", "at most 36"]),
    ("nan-angle", lambda: st.Segment(3, (0.0, float("nan")), 7500.0),
     ["cable_angles_rad[2] = nan rad", "finite"]),
    ("angles-not-a-sequence", lambda: st.Segment(3, 1.0, 7500.0),
     ["Segment.cable_angles_rad = 1.0", "sequence"]),
    ("spring-radius-above-hole", lambda: PAPER.replace(spring_radius_m=0.034),
     ["spring_radius_m = 0.034 m", "smaller than hole_radius_m = 0.034 m"]),
    ("anchors-coincide", lambda: PAPER.replace(spring_joint_offset_m=0.04 - 0.00477),
     ["spring_disk_offset_m + spring_joint_offset_m", "equals disk_to_joint_m", "coincide"]),
    ("anchors-cross", lambda: PAPER.replace(spring_joint_offset_m=0.04),
     ["exceeds disk_to_joint_m = 0.04 m", "anchors cross", "less than the link length"]),
    ("disks-meet", lambda: PAPER.replace(hole_radius_m=0.095),
     ["hole_radius_m = 0.095 m", "neighbouring disks would meet", "below 0.09001 m"]),
]  # fmt: skip


@pytest.mark.parametrize(("make", "needles"), [c[1:] for c in API_ERRORS],
                         ids=[c[0] for c in API_ERRORS])  # fmt: skip
def test_api_design_error_names_field_value_unit_and_rule(make, needles):
    with pytest.raises(st.DesignError) as info:
        make()
    message = str(info.value)
    assert len(message.splitlines()) == 1
    for needle in needles:
        assert needle in message, (needle, message)


def test_valid_extremes_are_accepted():
    """The ranges of the issue: 1 N/m to 1e7 N/m, no gravity, 1 g to 1 kg, 1 to 40
    subsegments, and zero masses, limits near 0 and 90 deg."""
    segs = tuple(st.Segment(n, ANGLES, k) for n, k in ((1, 1.0), (40, 1e7)))
    design = PAPER.replace(
        segments=segs, gravity_m_s2=0.0, disk_mass_kg=1.0, tip_disk_mass_kg=1e-3,
        joint_center_mass_kg=0.0,
    )  # fmt: skip
    assert design.n_subsegments == 41
    assert PAPER.replace(joint_limit_rad=DEG(0.01)).joint_limit_rad == DEG(0.01)
    assert PAPER.replace(joint_limit_rad=DEG(89.9)).n_joints == 12


# --------------------------------------------------------------------------- geometry
def _single_joint(**changes) -> st.TailDesign:
    seg = st.Segment(1, ANGLES, 7500.0)
    return PAPER.replace(segments=(seg,), **changes)


def brute_force_clearance(design: st.TailDesign, n_angles: int = 72001) -> float:
    """Smallest gap between the hole circle of one disk and the plane of its neighbour, with
    both joints at the limit (the four corners), from forward kinematics alone [m]."""
    lim = design.joint_limit_rad
    theta = np.linspace(0.0, 2 * np.pi, n_angles)
    ring = design.hole_radius_m * np.stack([np.cos(theta), np.sin(theta), 0 * theta], -1)
    gaps = []
    for sb in (1, -1):
        for sg in (1, -1):
            pose = forward_kinematics(design, np.array([sb * lim, sg * lim]))
            rot, center = pose.disk2base[0], pose.disk_center_m[0]
            gaps.append(np.min((center + ring @ rot.T)[:, 2]))  # disk 1's holes above disk 0
            normal = rot[:, 2]
            gaps.append(np.min(-(ring - center) @ normal))  # disk 0's holes below disk 1
    return float(min(gaps))


@pytest.mark.parametrize("a_mm, b_mm, limit_deg", [(40, 40, 35), (20, 50, 35), (50, 20, 60)])
def test_disk_clearance_rule_matches_forward_kinematics(a_mm, b_mm, limit_deg):
    base = _single_joint(
        disk_to_joint_m=a_mm * 1e-3,
        joint_to_disk_m=b_mm * 1e-3,
        spring_joint_offset_m=0.0,
        spring_disk_offset_m=0.0,
        spring_rest_length_m=0.01,
        hole_radius_m=0.01,
        joint_limit_rad=DEG(limit_deg),
    )
    # the clearance falls linearly with the hole radius: find where it reaches the minimum
    r1, r2 = 0.01, 0.02
    c1 = brute_force_clearance(base.replace(hole_radius_m=r1))
    c2 = brute_force_clearance(base.replace(hole_radius_m=r2))
    r_star = r1 + (MIN_CLEARANCE_M - c1) * (r2 - r1) / (c2 - c1)
    assert base.replace(hole_radius_m=r_star * (1 - 1e-6)).hole_radius_m > 0
    with pytest.raises(st.DesignError, match="neighbouring disks would meet"):
        base.replace(hole_radius_m=r_star * (1 + 1e-6))


@pytest.mark.parametrize("gap_mm", [0.05, 0.1, 0.3, 1.0, 3.0])
def test_spring_length_rule_matches_a_brute_force_sweep(gap_mm):
    """With no joint-center offset, the beta spring anchors are ``gap`` apart along the
    axis and nearly meet at a small bend: the design is valid exactly when no spring gets
    shorter than MIN_CLEARANCE_M anywhere in the joint range."""
    a = PAPER.disk_to_joint_m
    design_args = {
        "spring_joint_offset_m": 0.0,
        "spring_disk_offset_m": a - gap_mm * 1e-3,
        "spring_rest_length_m": 0.001,
    }
    lim = PAPER.joint_limit_rad
    beta = np.linspace(-lim, lim, 200001)
    q = np.zeros((beta.size, 2))
    q[:, 0] = beta
    q[:, 1] = beta  # the gamma springs see the same geometry when the links are equal
    shortest = _spring_min_by_hand(design_args, beta)
    try:
        design = _single_joint(**design_args)
    except st.DesignError as exc:
        assert "would shrink to" in str(exc)
        assert shortest < MIN_CLEARANCE_M * 1.001
    else:
        assert shortest > MIN_CLEARANCE_M * 0.999
        (lengths,) = spring_lengths(design, q)  # the library agrees with the hand formula
        assert float(np.min(lengths)) == pytest.approx(shortest, rel=1e-6)


def _spring_min_by_hand(args: dict, beta: np.ndarray) -> float:
    """Shortest beta spring over ``beta`` for anchors (+-r, 0, d_dsk - a) on the parent and
    (+-r, 0, -d_jnt) rotated about y on the child (Table 1), written out by hand."""
    r, a = PAPER.spring_radius_m, PAPER.disk_to_joint_m
    dd, dj = args["spring_disk_offset_m"], args["spring_joint_offset_m"]
    out = np.inf
    for s in (1.0, -1.0):
        vx = s * r * np.cos(beta) - dj * np.sin(beta)
        vz = -s * r * np.sin(beta) - dj * np.cos(beta)
        out = min(out, float(np.min(np.hypot(s * r - vx, dd - a - vz))))
    return out


# --------------------------------------------------------------------------- feasibility
@pytest.fixture(scope="module")
def single_joint() -> st.TailDesign:
    return _single_joint(gravity_m_s2=0.0)


def _grid_lengths(design: st.TailDesign, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
    lim = design.joint_limit_rad
    b, g = np.meshgrid(np.linspace(-lim, lim, n), np.linspace(-lim, lim, n), indexing="ij")
    q = np.stack([b.ravel(), g.ravel()], -1)
    return q, st.cable_lengths(design, q)


def test_a_cable_too_short_for_the_joint_limit(single_joint):
    """Cable 1-1 commanded below the shortest path it has anywhere in the joint range (a
    brute-force grid over the two joint angles); the other cables slack."""
    _, lengths = _grid_lengths(single_joint)
    shortest = float(lengths[:, 0].min())
    lcmd = st.straight_cable_lengths(single_joint) + 0.05
    lcmd[0] = shortest - 0.002
    info = check_feasibility(single_joint, lcmd, np.zeros(2))
    assert info is not None
    assert info.cables == ("1-1",)
    assert info.shortfall_m[0] == pytest.approx(0.002, abs=1e-6)
    assert info.nearest_feasible_lengths_m[0] == pytest.approx(shortest, abs=2e-6)
    assert info.nearest_feasible_lengths_m[0] >= shortest - 1e-9
    np.testing.assert_array_equal(info.nearest_feasible_lengths_m[1:], lcmd[1:])
    assert np.all(np.abs(info.q) <= single_joint.joint_limit_rad)
    # the same command through the solver: a documented result, quickly
    eq = st.solve_statics(single_joint, lcmd)
    assert eq.status == "infeasible" and not eq.success
    with pytest.raises(st.InfeasibleCommandError) as err:
        st.require_success(eq)
    assert err.value.cables == ("1-1",)
    assert err.value.shortfall_mm[0] == pytest.approx(2.0, abs=1e-3)
    # the nearest feasible command can be met, and solves
    assert check_feasibility(single_joint, info.nearest_feasible_lengths_m, np.zeros(2)) is None
    assert st.solve_statics(single_joint, info.nearest_feasible_lengths_m).success
    # just above the shortest path, the command is feasible
    lcmd[0] = shortest + 1e-6
    assert check_feasibility(single_joint, lcmd, np.zeros(2)) is None


def test_two_cables_that_contradict_each_other():
    """Cables at 0 and 180 deg of one joint, both shortened by 10 mm: the grid finds no
    configuration where both fit, and both are named."""
    seg = st.Segment(1, (0.0, math.pi), 7500.0)
    design = PAPER.replace(segments=(seg,), gravity_m_s2=0.0)
    lcmd = st.straight_cable_lengths(design) - 0.010
    _, lengths = _grid_lengths(design)
    worst_excess = np.max(lengths - lcmd, axis=1)
    assert worst_excess.min() > 1e-3  # infeasible by brute force
    least_squares = np.min(np.sum(np.maximum(lengths - lcmd, 0.0) ** 2, axis=1))
    info = check_feasibility(design, lcmd, np.zeros(2))
    assert info is not None and info.cables == ("1-1", "1-2")
    # the least-violation search is at least as good as the grid
    assert np.sum(info.shortfall_m**2) <= least_squares + 1e-12
    eq = st.solve_statics(design, lcmd)
    assert eq.status == "infeasible"
    assert "cables 1-1, 1-2 pull against each other" in eq.message


def test_commands_longer_than_any_path_are_simply_slack(paper):
    eq = st.solve_statics(paper, st.straight_cable_lengths(paper) + 1.0)
    assert eq.success and eq.status == "ok"
    assert not np.any(eq.taut) and np.all(eq.tensions_N == 0.0)


def test_feasible_commands_cost_no_search(paper):
    """A command met by its own uniform bend is recognised at the start."""
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [20, -10], [5, 5]))
    q0 = st.uniform_bend(paper, [20, -10], [5, 5])
    assert check_feasibility(paper, lengths, q0) is None
    assert FEASIBILITY_TOL_M == pytest.approx(1e-7)


# --------------------------------------------------------------------------- statuses
@pytest.fixture(scope="module")
def floppy() -> st.TailDesign:
    """No gravity and springs of 1e-6 N/m: the tail stays wherever it is put."""
    d = PAPER.replace(gravity_m_s2=0.0)
    for j in range(d.n_segments):
        d = d.replace_segment(j, spring_stiffness_N_per_m=1e-6)
    return d


def test_require_success_raises_the_error_of_each_status(paper, floppy):
    lengths = st.cable_lengths(paper, st.uniform_bend(paper, [25, -25], [0, 0]))
    cases = [
        (st.solve_statics(paper, [0.18, 0.24, 0.24, 0.42, 0.48, 0.48]), st.InfeasibleCommandError),
        (st.solve_statics(floppy, st.straight_cable_lengths(floppy)), st.SingularSystemError),
        (
            st.solve_statics(
                paper, lengths, initial=planar_saddle(paper, lengths), max_saddle_escapes=0
            ),
            st.UnstableEquilibriumError,
        ),
        (
            st.solve_statics(
                paper,
                st.straight_cable_lengths(paper),
                tolerances=st.Tolerances(equilibrium_Nm=1e-30),
            ),
            st.ConvergenceError,
        ),
    ]
    for eq, error in cases:
        assert not eq.success and eq.status == error.kind
        assert len(eq.message.splitlines()) == 1 and "try: " in eq.message
        assert eq.to_dict()["status"] == eq.status
        with pytest.raises(error) as info:
            st.require_success(eq)
        exc = info.value
        assert str(exc) == eq.message and exc.hint == eq.hint and exc.hint
        assert exc.iterations == eq.nit and exc.result is eq
        assert set(exc.residuals) == set(eq.residuals.to_dict())
    unstable = cases[2][0]
    assert unstable.stable is False and unstable.stability_margin < 0
    assert unstable.residuals.failures(st.Tolerances()) == []  # verified, only unstable
    with pytest.raises(st.UnstableEquilibriumError) as info:
        st.require_success(unstable)
    assert info.value.stability_margin == unstable.stability_margin
    # docs/errors.md shows this message
    shown = DOC.read_text(encoding="utf-8").split("serpentail.errors.UnstableEquilibriumError: ")
    pattern = re.escape(shown[1].splitlines()[0]).replace(re.escape("..."), ".*")
    assert re.fullmatch(pattern, unstable.message), unstable.message
    singular = cases[1][0]
    assert abs(singular.stability_margin) <= st.Tolerances().stability
    # the floppy tail's equilibrium is accepted when stability is not asked for
    accepted = st.solve_statics(floppy, st.straight_cable_lengths(floppy), require_stable=False)
    assert accepted.success and accepted.status == "ok"


def test_success_and_status_agree(paper):
    eq = st.solve_statics(paper, st.straight_cable_lengths(paper))
    assert eq.success and eq.status == "ok" and st.require_success(eq) is eq
    failed = dataclasses.replace(eq, success=False, message="made to fail")
    assert failed.status == "not_converged"
    with pytest.raises(st.ConvergenceError, match="made to fail"):
        st.require_success(failed)
    with pytest.raises(ValueError, match="successful result cannot have status"):
        dataclasses.replace(eq, status="singular")
    with pytest.raises(ValueError, match="must be one of"):
        dataclasses.replace(eq, success=False, status="garbage")


def test_malformed_solver_options_raise_command_error(paper):
    with pytest.raises(st.CommandError, match="max_saddle_escapes"):
        st.solve_statics(paper, st.straight_cable_lengths(paper), max_saddle_escapes=-1)
    with pytest.raises(st.CommandError, match="finite and > 0 m"):
        st.solve_statics(paper, [0.24, 0.24, 0.24, 0.48, 0.48, float("nan")])


# --------------------------------------------------------------------------- docs/errors.md
_FENCE = re.compile(r"^(?P<indent>[ ]*)```(?P<lang>\w*)\n(?P<body>.*?)^(?P=indent)```$",
                    re.M | re.S)  # fmt: skip


def _sed(expression: str, text: str) -> str:
    """``sed 's/pattern/replacement/'``: the first match on each line, pattern as a regex."""
    parts = re.split(r"(?<!\\)/", expression)
    assert len(parts) == 4 and parts[0] == "s" and parts[3] == "", expression
    pattern, replacement = parts[1], parts[2].replace("\\/", "/")
    lines = [re.sub(pattern, lambda _m: replacement, ln, count=1) for ln in text.split("\n")]
    return "\n".join(lines)


def run_console(commands: list[str], workdir: Path) -> list[str]:
    """Output of ``$`` lines (``sed ... > file`` and ``serpentail ...; echo "exit $?"``),
    run in ``workdir`` with main() in-process: stderr, then stdout, then ``exit N``."""
    out: list[str] = []
    for line in commands:
        words = shlex.split(line)
        if words[0] == "sed":
            assert words[2] == "designs/paper.toml" and words[3] == ">", line
            text = (workdir / words[2]).read_text()
            (workdir / words[4]).write_text(_sed(words[1], text))
            continue
        assert words[0] == "serpentail" and line.endswith('; echo "exit $?"'), line
        args = shlex.split(line[: -len('; echo "exit $?"')])[1:]
        stdout, stderr = io.StringIO(), io.StringIO()
        cwd = os.getcwd()
        os.chdir(workdir)
        try:
            with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                code = main(args)
        finally:
            os.chdir(cwd)
        out += stderr.getvalue().splitlines() + stdout.getvalue().splitlines()
        out.append(f"exit {code}")
    return out


def console_examples(text: str):
    """``(match, commands, output lines)`` of every ``console`` block of the page."""
    for m in _FENCE.finditer(text):
        if m.group("lang") != "console":
            continue
        indent = len(m.group("indent"))
        lines = [ln[indent:] for ln in m.group("body").splitlines()]
        commands = [ln[2:] for ln in lines if ln.startswith("$ ")]
        output = [ln for ln in lines if not ln.startswith("$ ")]
        yield m, commands, output


def _render(m: re.Match, commands: list[str], workdir: Path) -> str:
    """The block with the actual output after each serpentail command."""
    indent = m.group("indent")
    body = []
    for command in commands:
        body.append(f"$ {command}")
        body += run_console([command], workdir)
    lines = [f"{indent}```console"] + [f"{indent}{ln}" if ln else "" for ln in body]
    return "\n".join(lines + [f"{indent}```"])


@pytest.fixture
def console_dir(tmp_path) -> Path:
    (tmp_path / "designs").mkdir()
    shutil.copy(ROOT / "designs" / "paper.toml", tmp_path / "designs" / "paper.toml")
    return tmp_path


def test_console_examples_of_docs_errors_are_the_real_messages(console_dir):
    text = DOC.read_text(encoding="utf-8")
    examples = list(console_examples(text))
    assert sum(len(commands) for _, commands, _ in examples) >= 30
    for _, commands, expected in examples:
        assert run_console(commands, console_dir) == expected, commands


def test_python_examples_of_docs_errors_are_the_real_messages():
    failures, attempted = doctest.testfile(
        str(DOC),
        module_relative=False,
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
        raise_on_error=False,
        verbose=False,
    )
    assert attempted > 20 and failures == 0


def test_docs_errors_lists_every_exit_code_and_the_ten_mistakes():
    text = DOC.read_text(encoding="utf-8")
    for kind, code in EXIT_CODES.items():
        assert f"| {code} |" in text, kind
        assert f"`{kind}`" in text, kind
    for cls in ERROR_KINDS.values():
        assert f"`{cls.__name__}`" in text
    from test_cli import TYPICAL_MISTAKES

    section = text[text.index("## Ten typical mistakes") : text.index("## Every error")]
    blocks = list(console_examples(section))
    assert len(blocks) == len(TYPICAL_MISTAKES) == 10
    paper_text = (ROOT / "designs" / "paper.toml").read_text()
    for (_, commands, output), mistake in zip(blocks, TYPICAL_MISTAKES, strict=True):
        edit, extra, code = mistake[1], mistake[2], mistake[3]
        assert output[-1] == f"exit {code}"
        if edit is not None:  # the page's sed makes the same file as the CLI test's edit
            expression = shlex.split(commands[0])[1]
            assert _sed(expression, paper_text) == paper_text.replace(*edit)
        assert commands[-1].startswith(" ".join(["serpentail", "solve", *extra]))


def write_docs() -> None:
    """Regenerate the outputs of every ``console`` block of docs/errors.md."""
    text = DOC.read_text(encoding="utf-8")
    with tempfile.TemporaryDirectory() as tmp:
        workdir = Path(tmp)
        (workdir / "designs").mkdir()
        shutil.copy(ROOT / "designs" / "paper.toml", workdir / "designs" / "paper.toml")
        pieces, last = [], 0
        for m, commands, _ in console_examples(text):
            pieces += [text[last : m.start()], _render(m, commands, workdir)]
            last = m.end()
        pieces.append(text[last:])
    DOC.write_text("".join(pieces), encoding="utf-8")


def test_a_linear_algebra_failure_inside_the_solver_is_reported_as_singular(paper, monkeypatch):
    """The Newton iteration of every phase (serpentail.statics.phases calls it by the name
    solve_active_set) stops on a LinAlgError: the solve reports it, never raises it."""
    import serpentail.statics.phases as phases

    def broken(*args, **kwargs):
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(phases, "solve_active_set", broken)
    eq = st.solve_statics(paper, st.straight_cable_lengths(paper))
    assert not eq.success and eq.status == "singular"
    assert "LinAlgError (SVD did not converge)" in eq.message and "try: " in eq.message
    with pytest.raises(st.SingularSystemError):
        st.require_success(eq)


if __name__ == "__main__":  # pragma: no cover
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/test_errors.py --write")
    write_docs()
