"""The compiled force view (serpentail.kernels.loads) against the numpy reference
(serpentail.model.loads, gravity, kinematics) and against the energy view (virtual work)."""

from __future__ import annotations

import math

import numpy as np

from serpentail.kernels import kernel_params
from serpentail.kernels.loads import loads_kernel
from serpentail.model.gravity import tail_com
from serpentail.model.kinematics import forward_kinematics
from serpentail.model.loads import axis_moments, body_loads, mount_wrench
from serpentail.statics.evaluation import evaluate

N_SAMPLES = 8
OUTPUTS = (
    "moments_Nm",
    "base_force_N",
    "base_moment_Nm",
    "joint1_force_N",
    "joint1_moment_Nm",
    "com_m",
    "tip_position_m",
    "tip_rotation",
)


def _samples(design, rng, random_q):
    """Random ``(q, T)`` within the joint limits, non-negative tensions (some exactly 0)."""
    max_deg = math.degrees(design.joint_limit_rad)
    out = []
    for s in range(N_SAMPLES):
        q = random_q(design, rng, max_deg=max_deg)
        t = rng.uniform(0.0, 60.0, design.n_cables)
        if s % 2 == 1:
            t[rng.random(design.n_cables) < 0.5] = 0.0
        out.append((np.ascontiguousarray(q), t))
    out.append((np.zeros(design.n_joints), np.zeros(design.n_cables)))  # straight, slack
    return out


def _reference(design, q, t):
    loads = body_loads(design, q, t)
    pose = forward_kinematics(design, q)
    return (
        axis_moments(loads),
        *mount_wrench(loads),
        tail_com(design, pose),
        pose.tip_position_m,
        pose.tip_rotation,
    )


def _assert_close(name, got, want, tol):
    got, want = np.asarray(got), np.asarray(want)
    assert got.shape == want.shape, name
    scale = max(1.0, float(np.max(np.abs(want))))
    err = float(np.max(np.abs(got - want)))
    assert err <= tol * scale, f"{name}: max error {err:.3e} (scale {scale:.3e})"


def _check_design(design, rng, random_q):
    params = kernel_params(design)
    for q, t in _samples(design, rng, random_q):
        view = loads_kernel(q, t, params)
        got = [view.moments_Nm, *(getattr(view.loads, name) for name in OUTPUTS[1:])]
        for name, g, w in zip(OUTPUTS, got, _reference(design, q, t), strict=True):
            _assert_close(name, g, w, 1e-12)


def test_paper_matches_reference(paper, rng, random_q):
    _check_design(paper, rng, random_q)


def test_any_design_matches_reference(any_design, rng, random_q):
    _check_design(any_design, rng, random_q)


def test_massless_tail(paper, rng, random_q):
    design = paper.replace(disk_mass_kg=0.0, tip_disk_mass_kg=0.0, joint_center_mass_kg=0.0)
    _check_design(design, rng, random_q)
    q, t = _samples(design, rng, random_q)[0]
    com = loads_kernel(q, t, kernel_params(design)).loads.com_m
    assert np.array_equal(com, np.zeros(3))


def test_zero_gravity(three_segment, rng, random_q):
    _check_design(three_segment.replace(gravity_m_s2=0.0), rng, random_q)


def test_virtual_work(any_design, rng, random_q):
    """Force view == energy view: moments = -(dV/dq + J^T T)."""
    params = kernel_params(any_design)
    for q, t in _samples(any_design, rng, random_q):
        ev = evaluate(any_design, q, order=1)
        want = -(ev.grad + ev.jac.T @ t)
        _assert_close("virtual work", loads_kernel(q, t, params).moments_Nm, want, 1e-10)


def test_mount_carries_the_weight(any_design, rng, random_q):
    """Springs and cables are internal to tail plus mount, so whatever the tensions the
    mount carries exactly the weight: force ``-W x`` and moment ``com x (-W x)``."""
    params = kernel_params(any_design)
    weight = any_design.total_mass_kg * any_design.gravity_m_s2
    for q, t in _samples(any_design, rng, random_q):
        loads = loads_kernel(q, t, params).loads
        _assert_close("mount force", loads.base_force_N, [-weight, 0.0, 0.0], 1e-11)
        want = np.cross(loads.com_m, [-weight, 0.0, 0.0])
        _assert_close("mount moment", loads.base_moment_Nm, want, 1e-11)
