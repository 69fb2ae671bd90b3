"""Forces on the tail's bodies and the tip-to-base recursion of internal loads (Eqs. 10-28).

This is the paper's force view of the statics, computed from world-frame forces:
gravity at each COM (Eq. 16-17), the spring forces at their Table 1 anchors (Eqs. 18-24)
and the cable forces at the holes (Eqs. 25-28).  The internal moment at joint ``m`` is the
moment about its joint center of every force on the bodies beyond it (Eqs. 11-15 summed
tip to base), and its component along the joint axis is the residual of Eq. (10).

It is independent of :mod:`serpentail.model.potential`; the two must satisfy the virtual-work
identity ``joint_moments(q, T) = -dV/dq - J(q)^T T`` (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from .cables import hole_positions
from .gravity import body_com_positions, body_masses
from .kinematics import TailPose, forward_kinematics
from .springs import spring_anchor_positions

__all__ = [
    "BodyLoads",
    "body_loads",
    "joint_moments",
    "base_wrench",
    "axis_moments",
    "mount_wrench",
]


@dataclass(frozen=True)
class BodyLoads:
    """Net applied force and moment (about the base origin) on each body, chain order.

    Attributes
    ----------
    force_N : ndarray, shape (2N, 3)
    moment_Nm : ndarray, shape (2N, 3)
    mount_force_N, mount_moment_Nm : ndarray, shape (3,)
        Loads that the first subsegment's springs and the cables apply directly to the
        mount (the base plate and the actuators behind it), about the base origin.
    pose : TailPose
        The configuration the loads were computed in.
    """

    force_N: np.ndarray
    moment_Nm: np.ndarray
    mount_force_N: np.ndarray
    mount_moment_Nm: np.ndarray
    pose: TailPose


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / n, n[..., 0]


def body_loads(design: TailDesign, q: np.ndarray, tensions_N: np.ndarray) -> BodyLoads:
    """Compute the applied forces on every body for one configuration and set of tensions."""
    q = np.asarray(q, dtype=float)
    tensions_N = np.asarray(tensions_N, dtype=float)
    arr = design.arrays
    n_sub = arr.n_subsegments
    pose = forward_kinematics(design, q)
    force = np.zeros((2 * n_sub, 3))
    moment = np.zeros((2 * n_sub, 3))
    mount_f = np.zeros(3)
    mount_m = np.zeros(3)

    def add(body: int, point: np.ndarray, f: np.ndarray) -> None:
        nonlocal mount_f, mount_m
        if body < 0:
            mount_f = mount_f + f
            mount_m = mount_m + np.cross(point, f)
        else:
            force[body] += f
            moment[body] += np.cross(point, f)

    # gravity, Eq. (16)-(17): along -x at each COM
    g = np.array([-design.gravity_m_s2, 0.0, 0.0])
    com = body_com_positions(design, pose)
    for b, mass in enumerate(body_masses(design)):
        add(b, com[b], mass * g)

    # springs, Eqs. (18)-(24): tension pulls each anchor toward the other
    first, second = spring_anchor_positions(design, pose)  # (N, 2, 2, 3)
    k = arr.sub_stiffness_N_per_m
    for i in range(n_sub):
        for h in range(2):
            parent = 2 * i - 1 if h == 0 else 2 * i  # disk i-1 (mount if i = 0) / center i
            child = 2 * i if h == 0 else 2 * i + 1  # joint center i / disk i
            for n in range(2):
                u, length = _unit(second[i, h, n] - first[i, h, n])
                f = k[i] * (length - design.spring_rest_length_m) + arr.sub_preload_N[i]
                add(parent, first[i, h, n], f * u)  # Eq. (22), q = 1
                add(child, second[i, h, n], -f * u)  # q = 2

    # cables, Eqs. (25)-(26): frictionless holes, piecewise-straight paths
    holes = hole_positions(design, pose)  # (C, N, 3)
    rho = arr.hole_local_m
    for c in range(arr.n_cables):
        end = arr.cable_end_disk[c]
        path = np.concatenate([rho[c][None], holes[c, :end]], axis=0)  # disks 0..end
        u, _ = _unit(np.diff(path, axis=0))  # u[i-1] points from disk i-1 to disk i
        t = tensions_N[c]
        add(-1, path[0], t * u[0])  # the cable pulls the base eyelet toward disk 1
        for i in range(1, end + 1):
            f = -t * u[i - 1] + (t * u[i] if i < end else 0.0)
            add(2 * (i - 1) + 1, path[i], f)
    return BodyLoads(force, moment, mount_f, mount_m, pose)


def axis_moments(loads: BodyLoads) -> np.ndarray:
    """Axis component of the internal moment at every joint (Eq. 10), ``(2N,)`` [N m]."""
    pose = loads.pose
    suffix_f = np.flip(np.cumsum(np.flip(loads.force_N, 0), 0), 0)
    suffix_m = np.flip(np.cumsum(np.flip(loads.moment_Nm, 0), 0), 0)
    # moment about the joint center o_m: sum (p - o_m) x f = M_O - o_m x F   (Eqs. 13-15)
    about_joint = suffix_m - np.cross(pose.joint_origins_m, suffix_f)
    return np.einsum("mi,mi->m", about_joint, pose.joint_axes)


def mount_wrench(loads: BodyLoads):
    """Return ``(force_N, moment_Nm, joint1_force_N, joint1_moment_Nm)`` on the mount.

    See :func:`base_wrench`.
    """
    joint_f = loads.force_N.sum(0)
    joint_m = loads.moment_Nm.sum(0)
    return (joint_f + loads.mount_force_N, joint_m + loads.mount_moment_Nm, joint_f, joint_m)


def joint_moments(design: TailDesign, q: np.ndarray, tensions_N: np.ndarray) -> np.ndarray:
    """Axis component of the internal moment at every joint (Eq. 10), ``(2N,)`` [N m].

    Zero at every free joint of an equilibrium.  At a joint on a stop it equals the
    stop's reaction with opposite sign.
    """
    return axis_moments(body_loads(design, q, tensions_N))


def base_wrench(design: TailDesign, q: np.ndarray, tensions_N: np.ndarray):
    """Force and moment that the tail exerts on its mount, about the base origin.

    The mount is the base plate with the actuation module, cables included up to their
    actuators.  Returns ``(force_N, moment_Nm, joint1_force_N, joint1_moment_Nm)``: the
    total (through the first universal joint, the first springs and the cable eyelets)
    and the part carried by the first universal joint alone, all ``(3,)``.
    """
    return mount_wrench(body_loads(design, q, tensions_N))
