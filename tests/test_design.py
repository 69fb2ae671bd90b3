"""Tests of the design layer's structure: Table 1 written once, old import paths kept."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from serpentail.design import Segment, TailDesign, vocabulary
from serpentail.design.files import load_design
from serpentail.model.kinematics import forward_kinematics
from serpentail.model.springs import spring_anchor_positions

PAPER_TOML = Path(__file__).parents[1] / "designs" / "paper.toml"


def table1_local(r: float, dj: float, dd: float) -> np.ndarray:
    """Table 1 as model/springs.py wrote it out before the single source (mirror reading).

    Rows: [beta first (disk i-1), beta second (joint center i), gamma first (joint
    center i), gamma second (disk i)], each (spring n = 1, 2) x xyz.
    """
    return np.array(
        [
            [[r, 0.0, dd], [-r, 0.0, dd]],
            [[r, 0.0, -dj], [-r, 0.0, -dj]],
            [[0.0, r, dj], [0.0, -r, dj]],
            [[0.0, r, -dd], [0.0, -r, -dd]],
        ]
    )


def random_designs(count: int, seed: int) -> list[TailDesign]:
    rng = np.random.default_rng(seed)
    paper = TailDesign.paper()
    out = [paper]
    for _ in range(count):
        out.append(
            paper.replace(
                spring_radius_m=float(rng.uniform(1e-3, 6.5e-3)),
                spring_joint_offset_m=float(rng.uniform(0.0, 0.02)),
                spring_disk_offset_m=float(rng.uniform(0.0, 0.015)),
                disk_to_joint_m=float(rng.uniform(0.036, 0.05)),
                joint_to_disk_m=float(rng.uniform(0.036, 0.05)),
            )
        )
    return out


@pytest.mark.parametrize("design", random_designs(20, seed=11))
def test_the_anchor_array_is_table_1(design):
    r = design.spring_radius_m
    dj, dd = design.spring_joint_offset_m, design.spring_disk_offset_m
    a, b = design.disk_to_joint_m, design.joint_to_disk_m
    arr = design.arrays
    assert arr.spring_anchor_local_m.shape == (2, 2, 2, 3)
    expected = table1_local(r, dj, dd)
    np.testing.assert_allclose(
        arr.spring_anchor_local_m.reshape(4, 2, 3), expected, rtol=0, atol=1e-15
    )
    # the anchors relative to the joint center, as the closed-form spring lengths use them
    parent = np.array([[[r, 0, dd - a], [-r, 0, dd - a]], [[0, r, dj], [0, -r, dj]]])
    child = np.array([[[r, 0, -dj], [-r, 0, -dj]], [[0, r, b - dd], [0, -r, b - dd]]])
    np.testing.assert_allclose(arr.spring_parent_anchor_m, parent, rtol=0, atol=1e-15)
    np.testing.assert_allclose(arr.spring_child_anchor_m, child, rtol=0, atol=1e-15)


def test_paper_springs_are_29_46_mm_long_when_straight():
    # docs/model.md, "Readings of the paper": 40 - 5.77 - 4.77 mm for both pairs
    paper = TailDesign.paper()
    pose = forward_kinematics(paper, np.zeros(paper.n_joints))
    first, second = spring_anchor_positions(paper, pose)
    lengths = np.linalg.norm(second - first, axis=-1)
    assert lengths.shape == (6, 2, 2)
    np.testing.assert_allclose(lengths, 0.02946, rtol=1e-12)


@pytest.mark.parametrize("design", random_designs(10, seed=7))
def test_the_mujoco_export_anchors_match_the_design(design):
    from serpentail.mujoco.mjcf import spring_anchor_local_m

    parent, child = spring_anchor_local_m(design)
    local = design.arrays.spring_anchor_local_m
    np.testing.assert_allclose(parent, local[:, 0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(child, local[:, 1], rtol=0, atol=1e-15)


def test_the_paper_file_is_the_paper_design_exactly():
    assert load_design(PAPER_TOML) == TailDesign.paper()
    paper = TailDesign.paper()
    assert paper.segments[1].cable_angles_rad == tuple(
        math.radians(a) for a in (180.0, 300.0, 60.0)
    )
    assert [s.spring_stiffness_N_per_m for s in paper.segments] == [7500.0, 2500.0]


def test_names_of_the_old_modules_are_still_importable():
    from serpentail.design import files, tail

    for name in (
        "MAX_SUBSEGMENTS",
        "MIN_CLEARANCE_M",
        "ANCHOR_GAP_TOL_M",
        "DUPLICATE_ANGLE_TOL_RAD",
        "MAX_CABLES_PER_SEGMENT",
        "REALISTIC_RANGES",
        "check_number",
        "allowed_text",
        "duplicate_angle",
    ):
        assert getattr(tail, name) is getattr(vocabulary, name), name
    assert tail.Segment is Segment
    assert {"FieldLabels", "check_geometry", "TailArrays"} <= set(tail.__all__)
    assert set(files.__all__) == {"load_design", "loads_design", "dump_design"}


def test_defaults_of_the_dataclass_are_the_vocabulary_defaults():
    seg = Segment(1, (0.0,), 1000.0)
    paper = TailDesign.paper()
    fields = {
        k: getattr(paper, k)
        for k in (
            "disk_to_joint_m",
            "joint_to_disk_m",
            "hole_radius_m",
            "spring_radius_m",
            "spring_joint_offset_m",
            "spring_disk_offset_m",
            "spring_rest_length_m",
            "disk_mass_kg",
            "tip_disk_mass_kg",
            "joint_center_mass_kg",
        )
    }
    design = TailDesign(segments=(seg,), **fields)
    assert design.joint_limit_rad == math.radians(35.0)
    assert design.gravity_m_s2 == 9.81
