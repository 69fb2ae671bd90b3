"""The viewer's target mode without a browser (serpentail.viewer.target).

A held target is checked against the model's kinematics (the tip recomputed from the
equilibrium's joint angles), an unreachable one must give the "unreachable" text with
the nearest point and never raise, and every solve after the first is warm-started.
"""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.viewer.target import TargetState, point_of

DESIGN = st.TailDesign.paper()
#: docs/inverse.md's example target: held by a stable equilibrium.
REACHABLE_TIP_M = (-0.10, 0.0, 0.44)
#: Two metres from a tail 0.45 m long.
FAR_TIP_M = (2.0, 0.0, 0.0)


class Recorder:
    """``solve_inverse``, recording the ``initial`` of every call."""

    def __init__(self):
        self.initials = []

    def __call__(self, design, **kwargs):
        self.initials.append(kwargs.get("initial"))
        return st.solve_inverse(design, **kwargs)


@pytest.fixture(scope="module")
def recorder():
    return Recorder()


@pytest.fixture(scope="module")
def state(recorder):
    return TargetState(DESIGN, "tip", solve=recorder)


def test_reachable_tip_target_is_held(state, recorder):
    desc = state.update(REACHABLE_TIP_M)
    assert desc.success and desc.status == "ok", desc.message
    inv = desc.inverse
    # the tip from the equilibrium's joint angles, through the model's kinematics
    tip = st.forward_kinematics(DESIGN, desc.scene.equilibrium.q).disk_center_m[-1]
    assert np.linalg.norm(tip - np.asarray(REACHABLE_TIP_M)) <= inv.tolerance_m
    np.testing.assert_allclose(point_of(desc.scene, "tip"), tip, atol=1e-15)
    assert desc.scene.success and desc.nearest_m is None
    assert desc.headline().startswith("**target tip** -100.0, 0.0, 440.0 mm: held")
    # the drawn commands are the inverse's
    lengths = desc.scene.command.lengths_m(DESIGN)
    np.testing.assert_allclose(lengths, inv.commanded_lengths_m, atol=1e-12)
    # a second, nearby target starts from the first answer
    second = state.update((-0.095, 0.005, 0.441))
    assert recorder.initials[-1] is inv
    assert second.success, second.message
    tip2 = st.forward_kinematics(DESIGN, second.scene.equilibrium.q).disk_center_m[-1]
    assert np.linalg.norm(tip2 - np.array([-0.095, 0.005, 0.441])) <= inv.tolerance_m


def test_unreachable_target_shows_the_nearest_point(state):
    held = state.update(REACHABLE_TIP_M)
    assert held.success
    desc = state.update(FAR_TIP_M)  # never raises
    assert not desc.success and desc.status == "unreachable"
    assert desc.nearest_m is not None
    # the nearest point is the tip of the equilibrium drawn, and the distance is its own
    tip = st.forward_kinematics(DESIGN, desc.scene.equilibrium.q).disk_center_m[-1]
    np.testing.assert_allclose(desc.nearest_m, tip, atol=1e-9)
    distance = np.linalg.norm(tip - np.asarray(FAR_TIP_M))
    assert desc.error_m == pytest.approx(distance, rel=1e-9)
    text = desc.panel_markdown()
    x, y, z = (f"{round(v * 1e3, 1) + 0.0:.1f}" for v in tip)  # mm, never "-0.0"
    assert f"**unreachable**: {desc.message}; nearest point {x}, {y}, {z} mm," in text
    assert f"{distance * 1e3:.1f} mm away" in text


def test_a_raising_solve_is_reported_not_raised():
    def broken(design, **kwargs):
        raise st.errors.CommandError("tip_m = [nan]: must be finite")

    state = TargetState(DESIGN, "com", solve=broken)
    desc = state.update((0.0, 0.0, 0.2))
    assert desc.status == "error" and "must be finite" in desc.headline()
    assert "showing the last verified equilibrium" in desc.panel_markdown()
    # the straight tail is drawn (its COM along the tail, z > 0)
    assert desc.scene.com_m[2] > 0


def test_bad_kind_is_refused():
    with pytest.raises(ValueError, match="target kind"):
        TargetState(DESIGN, "elbow")
