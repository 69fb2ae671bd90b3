"""Compiled force view at one configuration: the tip-to-base recursion of internal loads.

The same construction as :mod:`serpentail.model.loads` (Eqs. 10-28), written as loops without
temporary arrays: world-frame forces on every body (gravity at the COMs, the springs at
their Table 1 anchors, the cables at the holes), their moments about the base origin, and
the suffix sums from the tip to the base.  It does not use the energy derivatives of
:mod:`serpentail.kernels.energy` (only its frames), so the two kernels check each other
through the virtual-work identity ``moments = -(dV/dq + J^T T)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import frames_kernel

__all__ = ["loads_kernel"]


@njit(cache=True)
def _add(acc_f, acc_m, row, p0, p1, p2, f0, f1, f2):
    """Add force ``f`` applied at point ``p`` to row ``row`` (0: mount, ``k + 1``: body k)."""
    acc_f[row, 0] += f0
    acc_f[row, 1] += f1
    acc_f[row, 2] += f2
    acc_m[row, 0] += p1 * f2 - p2 * f1
    acc_m[row, 1] += p2 * f0 - p0 * f2
    acc_m[row, 2] += p0 * f1 - p1 * f0


@njit(cache=True)
def _spring(acc_f, acc_m, parent, child, rp, pp, x0, x1, x2, rc, pc, y0, y1, y2, k, f_pre, rest):
    """One spring from ``pp + rp @ x`` (row ``parent``) to ``pc + rc @ y`` (row ``child``)."""
    a0 = pp[0] + rp[0, 0] * x0 + rp[0, 1] * x1 + rp[0, 2] * x2
    a1 = pp[1] + rp[1, 0] * x0 + rp[1, 1] * x1 + rp[1, 2] * x2
    a2 = pp[2] + rp[2, 0] * x0 + rp[2, 1] * x1 + rp[2, 2] * x2
    b0 = pc[0] + rc[0, 0] * y0 + rc[0, 1] * y1 + rc[0, 2] * y2
    b1 = pc[1] + rc[1, 0] * y0 + rc[1, 1] * y1 + rc[1, 2] * y2
    b2 = pc[2] + rc[2, 0] * y0 + rc[2, 1] * y1 + rc[2, 2] * y2
    d0, d1, d2 = b0 - a0, b1 - a1, b2 - a2
    length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    s = (k * (length - rest) + f_pre) / length  # tension over length: f u = s d
    _add(acc_f, acc_m, parent, a0, a1, a2, s * d0, s * d1, s * d2)
    _add(acc_f, acc_m, child, b0, b1, b2, -s * d0, -s * d1, -s * d2)


@njit(cache=True)
def loads_kernel(q, tensions, params):
    """Internal joint moments, mount wrench, COM and tip pose at one configuration.

    Parameters
    ----------
    q : ndarray (2N,)
        Joint angles [rad], chain order.
    tensions : ndarray (C,)
        Cable tensions [N].
    params : KernelParams

    Returns
    -------
    moments : ndarray (2N,)
        Axis component of the internal moment at every joint (Eq. 10) [N m], as
        :func:`serpentail.model.loads.joint_moments`.
    mount_force_N, mount_moment_Nm : ndarray (3,)
        Total load of the tail on its mount, about the base origin (through the first
        joint, the first springs and the cable eyelets).
    joint1_force_N, joint1_moment_Nm : ndarray (3,)
        The part carried by the first universal joint (:func:`serpentail.base_wrench`).
    com_m : ndarray (3,)
        Center of mass of the tail [m] (the origin if it is massless).
    tip_position_m : ndarray (3,)
    tip_rotation : ndarray (3, 3)
        Center and orientation of the last disk.
    """
    a, b = params.disk_to_joint_m, params.joint_to_disk_m
    hole, mask = params.hole_m, params.cable_mask
    k_sub, f0_sub, rest = params.stiffness_N_per_m, params.preload_N, params.spring_rest_length_m
    masses, com_off, g = params.body_mass_kg, params.disk_com_offset_m, params.gravity_m_s2
    r_sp = params.spring_radius_m
    dj, dd = params.spring_joint_offset_m, params.spring_disk_offset_m
    n_j = q.shape[0]
    n = n_j // 2
    n_cables = hole.shape[0]
    r_jnt, r_dsk, p_jnt, p_dsk = frames_kernel(q, a, b)

    # net force and moment about the base origin: row 0 the mount, row k + 1 body k
    acc_f = np.zeros((n_j + 1, 3))
    acc_m = np.zeros((n_j + 1, 3))

    # gravity, Eqs. (16)-(17): along -x at each COM
    total_mass = 0.0
    cm0 = cm1 = cm2 = 0.0
    for k in range(n_j):
        i = k // 2
        if k % 2 == 0:
            c0, c1, c2 = p_jnt[i, 0], p_jnt[i, 1], p_jnt[i, 2]
        else:
            off = com_off[i]
            c0 = p_dsk[i, 0] - off * r_dsk[i, 0, 2]
            c1 = p_dsk[i, 1] - off * r_dsk[i, 1, 2]
            c2 = p_dsk[i, 2] - off * r_dsk[i, 2, 2]
        m = masses[k]
        total_mass += m
        cm0 += m * c0
        cm1 += m * c1
        cm2 += m * c2
        _add(acc_f, acc_m, k + 1, c0, c1, c2, -g * m, 0.0, 0.0)

    # springs, Eqs. (18)-(24), anchors of Table 1: tension pulls each anchor to the other
    eye = np.eye(3)
    origin = np.zeros(3)
    for i in range(n):
        k, f_pre = k_sub[i], f0_sub[i]
        rp = eye if i == 0 else r_dsk[i - 1]
        pp = origin if i == 0 else p_dsk[i - 1]
        rj, pj, rd, pd = r_jnt[i], p_jnt[i], r_dsk[i], p_dsk[i]
        for sp in range(2):
            x = r_sp if sp == 0 else -r_sp
            # beta: disk i-1 (the mount if i = 0) -> joint center i, in the x-z plane
            _spring(
                acc_f, acc_m, 2 * i, 2 * i + 1,
                rp, pp, x, 0.0, dd, rj, pj, x, 0.0, -dj, k, f_pre, rest,
            )  # fmt: skip
            # gamma: joint center i -> disk i, in the y-z plane (mirror reading of the tip)
            _spring(
                acc_f, acc_m, 2 * i + 1, 2 * i + 2,
                rj, pj, 0.0, x, dj, rd, pd, 0.0, x, -dd, k, f_pre, rest,
            )  # fmt: skip

    # cables, Eqs. (25)-(26): frictionless holes, straight pieces from the base eyelet
    # (rho_c in the base plate) through disks 1 .. end_c
    for c in range(n_cables):
        t = tensions[c]
        if t == 0.0:
            continue
        end = 0
        for i in range(n):
            if mask[c, i] != 0.0:
                end = i + 1
        h0, h1, h2 = hole[c, 0], hole[c, 1], hole[c, 2]
        x0, x1, x2 = h0, h1, h2  # previous hole, in the base frame
        for i in range(end):
            y0 = p_dsk[i, 0] + r_dsk[i, 0, 0] * h0 + r_dsk[i, 0, 1] * h1 + r_dsk[i, 0, 2] * h2
            y1 = p_dsk[i, 1] + r_dsk[i, 1, 0] * h0 + r_dsk[i, 1, 1] * h1 + r_dsk[i, 1, 2] * h2
            y2 = p_dsk[i, 2] + r_dsk[i, 2, 0] * h0 + r_dsk[i, 2, 1] * h1 + r_dsk[i, 2, 2] * h2
            d0, d1, d2 = y0 - x0, y1 - x1, y2 - x2
            s = t / np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            # the piece pulls its base-side hole (disk i, row 2i; the mount if i = 0) toward
            # disk i + 1, and disk i + 1 (row 2i + 2) back toward the base
            _add(acc_f, acc_m, 2 * i, x0, x1, x2, s * d0, s * d1, s * d2)
            _add(acc_f, acc_m, 2 * i + 2, y0, y1, y2, -s * d0, -s * d1, -s * d2)
            x0, x1, x2 = y0, y1, y2

    # tip-to-base suffix sums; moment about joint center o_m: M_O - o_m x F (Eqs. 11-15)
    moments = np.empty(n_j)
    f0 = f1 = f2 = 0.0
    m0 = m1 = m2 = 0.0
    for k in range(n_j - 1, -1, -1):
        f0 += acc_f[k + 1, 0]
        f1 += acc_f[k + 1, 1]
        f2 += acc_f[k + 1, 2]
        m0 += acc_m[k + 1, 0]
        m1 += acc_m[k + 1, 1]
        m2 += acc_m[k + 1, 2]
        i = k // 2
        col = 1 if k % 2 == 0 else 0  # beta: joint-center y axis, gamma: its x axis
        o0, o1, o2 = p_jnt[i, 0], p_jnt[i, 1], p_jnt[i, 2]
        j0 = m0 - (o1 * f2 - o2 * f1)
        j1 = m1 - (o2 * f0 - o0 * f2)
        j2 = m2 - (o0 * f1 - o1 * f0)
        moments[k] = r_jnt[i, 0, col] * j0 + r_jnt[i, 1, col] * j1 + r_jnt[i, 2, col] * j2

    joint1_force = np.empty(3)
    joint1_moment = np.empty(3)
    mount_force = np.empty(3)
    mount_moment = np.empty(3)
    joint1_force[0], joint1_force[1], joint1_force[2] = f0, f1, f2
    joint1_moment[0], joint1_moment[1], joint1_moment[2] = m0, m1, m2
    for r in range(3):
        mount_force[r] = joint1_force[r] + acc_f[0, r]
        mount_moment[r] = joint1_moment[r] + acc_m[0, r]

    com = np.zeros(3)
    if total_mass > 0.0:
        com[0], com[1], com[2] = cm0 / total_mass, cm1 / total_mass, cm2 / total_mass
    tip_position = np.empty(3)
    tip_rotation = np.empty((3, 3))
    for r in range(3):
        tip_position[r] = p_dsk[n - 1, r]
        for c in range(3):
            tip_rotation[r, c] = r_dsk[n - 1, r, c]
    return (
        moments,
        mount_force,
        mount_moment,
        joint1_force,
        joint1_moment,
        com,
        tip_position,
        tip_rotation,
    )
