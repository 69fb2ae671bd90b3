"""Compiled force view at one configuration: the tip-to-base recursion of internal loads.

The same construction as :mod:`serpentail.model.loads` (Eqs. 10-28), written as loops without
temporary arrays: world-frame forces on every body (gravity at the COMs, the springs at
their Table 1 anchors, the cables at the holes), their moments about the base origin, and
the suffix sums from the tip to the base.  The spring anchors are the design's
(:attr:`serpentail.TailDesign.arrays`, through :class:`.params.KernelParams`), the same
arrays the energy view's spring coefficients come from.  It does not use the energy derivatives of
:mod:`serpentail.kernels.energy` (only its frames), so the two kernels check each other
through the virtual-work identity ``moments = -(dV/dq + J^T T)``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import frames_kernel
from .results import ForceView, Loads

__all__ = ["loads_kernel"]

#: Joint types, the first index of the spring arrays of :class:`.params.KernelParams`
#: (numpy integers, so that numba compiles :func:`_spring` once, not once per literal:
#: see :data:`.energy.HESSIAN`).
BETA, GAMMA = np.int64(0), np.int64(1)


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
def _spring(acc_f, acc_m, parent, o, r_parent, r_child, h, sp, params, k, f_pre):
    """Add spring ``sp`` of joint type ``h`` (0 beta, 1 gamma) of one joint.

    Its ends are ``o + r_parent @ u`` (on row ``parent``) and ``o + r_child @ v`` (on row
    ``parent + 1``), with ``o`` the joint center it spans and ``u``, ``v`` its anchors
    about it (``params.spring_parent_anchor_m[h, sp]``, ``spring_child_anchor_m[h, sp]``).
    """
    us, vs = params.spring_parent_anchor_m, params.spring_child_anchor_m
    u0, u1, u2 = us[h, sp, 0], us[h, sp, 1], us[h, sp, 2]
    v0, v1, v2 = vs[h, sp, 0], vs[h, sp, 1], vs[h, sp, 2]
    a0 = o[0] + r_parent[0, 0] * u0 + r_parent[0, 1] * u1 + r_parent[0, 2] * u2
    a1 = o[1] + r_parent[1, 0] * u0 + r_parent[1, 1] * u1 + r_parent[1, 2] * u2
    a2 = o[2] + r_parent[2, 0] * u0 + r_parent[2, 1] * u1 + r_parent[2, 2] * u2
    b0 = o[0] + r_child[0, 0] * v0 + r_child[0, 1] * v1 + r_child[0, 2] * v2
    b1 = o[1] + r_child[1, 0] * v0 + r_child[1, 1] * v1 + r_child[1, 2] * v2
    b2 = o[2] + r_child[2, 0] * v0 + r_child[2, 1] * v1 + r_child[2, 2] * v2
    d0, d1, d2 = b0 - a0, b1 - a1, b2 - a2
    length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    s = (k * (length - params.spring_rest_length_m) + f_pre) / length  # f u = s d
    _add(acc_f, acc_m, parent, a0, a1, a2, s * d0, s * d1, s * d2)
    _add(acc_f, acc_m, parent + 1, b0, b1, b2, -s * d0, -s * d1, -s * d2)


@njit(cache=True)
def _gravity_loads(acc_f, acc_m, fr, params):
    """Add gravity, Eqs. (16)-(17): along -x at each COM.

    Returns the total mass [kg] and the mass-weighted COM sum [kg m] (three numbers).
    """
    masses, com_off, g = params.body_mass_kg, params.disk_com_offset_m, params.gravity_m_s2
    p_jnt, p_dsk, r_dsk = fr.joint_center_m, fr.disk_center_m, fr.disk2base
    total_mass = 0.0
    cm0 = cm1 = cm2 = 0.0
    for k in range(masses.shape[0]):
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
    return total_mass, cm0, cm1, cm2


@njit(cache=True)
def _spring_loads(acc_f, acc_m, fr, params):
    """Add the springs, Eqs. (18)-(24): the tension pulls each anchor toward the other.

    Beta springs of subsegment ``i`` join disk ``i-1`` (the mount if ``i = 0``) to joint
    center ``i``, gamma springs joint center ``i`` to disk ``i``.
    """
    k_sub, f0_sub = params.stiffness_N_per_m, params.preload_N
    eye = np.eye(3)
    for i in range(k_sub.shape[0]):
        k, f_pre = k_sub[i], f0_sub[i]
        r_prev = eye if i == 0 else fr.disk2base[i - 1]
        o, rj, rd = fr.joint_center_m[i], fr.joint2base[i], fr.disk2base[i]
        for sp in range(2):
            _spring(acc_f, acc_m, 2 * i, o, r_prev, rj, BETA, sp, params, k, f_pre)
            _spring(acc_f, acc_m, 2 * i + 1, o, rj, rd, GAMMA, sp, params, k, f_pre)


@njit(cache=True)
def _cable_loads(acc_f, acc_m, fr, tensions, params):
    """Add the cables, Eqs. (25)-(26).

    Frictionless holes, straight pieces from the base eyelet (rho_c in the base plate)
    through disks 1 .. end_c.
    """
    hole, mask = params.hole_m, params.cable_mask
    p_dsk, r_dsk = fr.disk_center_m, fr.disk2base
    for c in range(hole.shape[0]):
        t = tensions[c]
        if t == 0.0:
            continue
        end = 0
        for i in range(mask.shape[1]):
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


@njit(cache=True)
def _joint_moments(acc_f, acc_m, fr, joint1_force, joint1_moment):
    """Sum the loads from the tip to the base (Eqs. 11-15).

    The moment about joint center o_m is ``M_O - o_m x F``.  Returns the axis moments
    ``(2N,)`` [N m] and writes the load carried by the first joint into ``joint1_force``
    and ``joint1_moment``.
    """
    r_jnt, p_jnt = fr.joint2base, fr.joint_center_m
    n_j = acc_f.shape[0] - 1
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
    joint1_force[0], joint1_force[1], joint1_force[2] = f0, f1, f2
    joint1_moment[0], joint1_moment[1], joint1_moment[2] = m0, m1, m2
    return moments


@njit(cache=True)
def loads_kernel(q, tensions, params):
    """Compute the joint moments, mount wrench, COM and tip pose at one configuration.

    Parameters
    ----------
    q : ndarray (2N,)
        Joint angles [rad], chain order.
    tensions : ndarray (C,)
        Cable tensions [N].
    params : KernelParams

    Returns
    -------
    ForceView
        The joint moments and the :class:`.results.Loads` (mount wrench, first-joint
        wrench, COM, tip pose).
    """
    n_j = q.shape[0]
    n = n_j // 2
    fr = frames_kernel(q, params.disk_to_joint_m, params.joint_to_disk_m)
    # net force and moment about the base origin: row 0 the mount, row k + 1 body k
    acc_f = np.zeros((n_j + 1, 3))
    acc_m = np.zeros((n_j + 1, 3))
    total_mass, cm0, cm1, cm2 = _gravity_loads(acc_f, acc_m, fr, params)
    _spring_loads(acc_f, acc_m, fr, params)
    _cable_loads(acc_f, acc_m, fr, tensions, params)
    joint1_force = np.empty(3)
    joint1_moment = np.empty(3)
    moments = _joint_moments(acc_f, acc_m, fr, joint1_force, joint1_moment)
    mount_force = np.empty(3)
    mount_moment = np.empty(3)
    for r in range(3):
        mount_force[r] = joint1_force[r] + acc_f[0, r]
        mount_moment[r] = joint1_moment[r] + acc_m[0, r]
    com = np.zeros(3)
    if total_mass > 0.0:
        com[0], com[1], com[2] = cm0 / total_mass, cm1 / total_mass, cm2 / total_mass
    tip_position = fr.disk_center_m[n - 1].copy()
    tip_rotation = fr.disk2base[n - 1].copy()
    loads = Loads(
        mount_force, mount_moment, joint1_force, joint1_moment, com, tip_position, tip_rotation
    )
    return ForceView(moments, loads)
