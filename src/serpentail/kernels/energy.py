"""Compiled energy view at one configuration.

V, its gradient and Hessian, the cable lengths, their Jacobian and per-subsegment Hessian
blocks: the same closed forms as the numpy modules (:mod:`serpentail.model.gravity`,
:mod:`serpentail.model.springs`, :mod:`serpentail.model.cables`), written as loops without
temporary arrays; see those modules for the formulas.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .results import EnergyEval, Frames

__all__ = [
    "evaluate_kernel",
    "lagrangian_hessian_kernel",
    "frames_kernel",
    "ENERGY",
    "GRADIENT",
    "HESSIAN",
]

#: The ``order`` of :func:`evaluate_kernel`: energy and lengths; also the gradient and
#: Jacobian; also the Hessians.  Compiled callers pass these, not the digits: numba types
#: an integer constant (a digit or a global Python int) as a literal and compiles the
#: callee once more for every such value, while a numpy integer is a plain int64, the type
#: a call from Python passes; so each kernel compiles once.
ENERGY, GRADIENT, HESSIAN = np.int64(0), np.int64(1), np.int64(2)


@njit(cache=True)
def frames_kernel(q, a, b):
    """Joint-center and disk frames of one configuration.

    Parameters
    ----------
    q : ndarray (2N,)
        Joint angles [rad], chain order.
    a, b : float
        ``disk_to_joint_m`` and ``joint_to_disk_m`` [m].

    Returns
    -------
    Frames
    """
    n = q.shape[0] // 2
    r_jnt = np.empty((n, 3, 3))
    r_dsk = np.empty((n, 3, 3))
    p_jnt = np.empty((n, 3))
    p_dsk = np.empty((n, 3))
    prev = np.eye(3)
    pp = np.zeros(3)
    for i in range(n):
        cb, sb = np.cos(q[2 * i]), np.sin(q[2 * i])
        cg, sg = np.cos(q[2 * i + 1]), np.sin(q[2 * i + 1])
        for r in range(3):
            x0, x1, x2 = prev[r, 0], prev[r, 1], prev[r, 2]
            # R_jnt = prev @ R_y(beta)
            j0 = cb * x0 - sb * x2
            j1 = x1
            j2 = sb * x0 + cb * x2
            r_jnt[i, r, 0], r_jnt[i, r, 1], r_jnt[i, r, 2] = j0, j1, j2
            # R_dsk = R_jnt @ R_x(gamma)
            r_dsk[i, r, 0] = j0
            r_dsk[i, r, 1] = cg * j1 + sg * j2
            r_dsk[i, r, 2] = -sg * j1 + cg * j2
            p_jnt[i, r] = pp[r] + a * x2
        for r in range(3):
            p_dsk[i, r] = p_jnt[i, r] + b * r_dsk[i, r, 2]
            pp[r] = p_dsk[i, r]
            for c in range(3):
                prev[r, c] = r_dsk[i, r, c]
    return Frames(r_jnt, r_dsk, p_jnt, p_dsk)


@njit(cache=True)
def _gravity(q, params, energy_only, grad, hess):
    masses, com_off, g = params.body_mass_kg, params.disk_com_offset_m, params.gravity_m_s2
    n = q.shape[0] // 2
    fr = frames_kernel(q, params.disk_to_joint_m, params.joint_to_disk_m)
    r_jnt, r_dsk, p_jnt, p_dsk = fr.joint2base, fr.disk2base, fr.joint_center_m, fr.disk_center_m
    m_joints = 2 * n
    com = np.empty((m_joints, 3))
    for i in range(n):
        for r in range(3):
            com[2 * i, r] = p_jnt[i, r]
            com[2 * i + 1, r] = p_dsk[i, r] - com_off[i] * r_dsk[i, r, 2]
    energy = 0.0
    for k in range(m_joints):
        energy += g * masses[k] * com[k, 0]
    if energy_only:
        return energy
    # suffix sums S_m, M_m and W_m = w_m x (S_m - M_m o_m)
    w = np.empty((m_joints, 3))
    axes = np.empty((m_joints, 3))
    s0 = s1 = s2 = 0.0
    mm = 0.0
    for k in range(m_joints - 1, -1, -1):
        s0 += masses[k] * com[k, 0]
        s1 += masses[k] * com[k, 1]
        s2 += masses[k] * com[k, 2]
        mm += masses[k]
        i = k // 2
        col = 1 if k % 2 == 0 else 0  # beta: joint-center y axis, gamma: its x axis
        e0, e1, e2 = r_jnt[i, 0, col], r_jnt[i, 1, col], r_jnt[i, 2, col]
        axes[k, 0], axes[k, 1], axes[k, 2] = e0, e1, e2
        v0 = s0 - mm * p_jnt[i, 0]
        v1 = s1 - mm * p_jnt[i, 1]
        v2 = s2 - mm * p_jnt[i, 2]
        w[k, 0] = e1 * v2 - e2 * v1
        w[k, 1] = e2 * v0 - e0 * v2
        w[k, 2] = e0 * v1 - e1 * v0
        grad[k] += g * w[k, 0]
    for m in range(m_joints):
        for k in range(m + 1):
            h = g * (axes[k, 1] * w[m, 2] - axes[k, 2] * w[m, 1])
            hess[k, m] += h
            if k != m:
                hess[m, k] += h
    return energy


@njit(cache=True)
def _springs(q, params, grad, hess):
    c0s, ps, qs = params.spring_c0_m2, params.spring_p_m2, params.spring_q_m2
    k_sub, f0_sub = params.stiffness_N_per_m, params.preload_N
    rest = params.spring_rest_length_m
    energy = 0.0
    for j in range(q.shape[0]):
        h = j % 2
        i = j // 2
        k, f0 = k_sub[i], f0_sub[i]
        c, s = np.cos(q[j]), np.sin(q[j])
        for sp in range(2):
            p, qq = ps[h, sp], qs[h, sp]
            length = np.sqrt(c0s[h, sp] - 2.0 * (p * c + qq * s))
            dl = (p * s - qq * c) / length
            d2l = ((p * c + qq * s) - dl * dl) / length
            stretch = length - rest
            force = k * stretch + f0
            energy += 0.5 * k * stretch * stretch + f0 * stretch
            grad[j] += force * dl
            hess[j, j] += k * dl * dl + force * d2l
    return energy


@njit(cache=True)
def _cables(q, params, lengths, jac, blocks, order):
    a, b = params.disk_to_joint_m, params.joint_to_disk_m
    hole, mask = params.hole_m, params.cable_mask
    n = q.shape[0] // 2
    n_cables = hole.shape[0]
    for i in range(n):
        cb, sb = np.cos(q[2 * i]), np.sin(q[2 * i])
        cg, sg = np.cos(q[2 * i + 1]), np.sin(q[2 * i + 1])
        for c in range(n_cables):
            if mask[c, i] == 0.0:
                continue
            r0, r1, r2 = hole[c, 0], hole[c, 1], hole[c, 2]
            w0, w1, w2 = r0, r1, r2 + b
            # v = R_x w, vg = R_x' w, vgg = R_x'' w
            v0, v1, v2 = w0, cg * w1 - sg * w2, sg * w1 + cg * w2
            g1, g2 = -sg * w1 - cg * w2, cg * w1 - sg * w2
            # d = R_y v + a z - rho
            d0 = cb * v0 + sb * v2 - r0
            d1 = v1 - r1
            d2 = -sb * v0 + cb * v2 + a - r2
            length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            lengths[c] += length
            if order == 0:
                continue
            # d_b = R_y' v, d_g = R_y vg
            db0, db1, db2 = -sb * v0 + cb * v2, 0.0, -cb * v0 - sb * v2
            dg0, dg1, dg2 = sb * g2, g1, cb * g2
            lb = (d0 * db0 + d1 * db1 + d2 * db2) / length
            lg = (d0 * dg0 + d1 * dg1 + d2 * dg2) / length
            jac[c, 2 * i] = lb
            jac[c, 2 * i + 1] = lg
            if order == 1:
                continue
            # d_bb = R_y'' v, d_bg = R_y' vg, d_gg = R_y (R_x'' w) with R_x'' w = (0, -v1, -v2)
            dbb0, dbb2 = -cb * v0 - sb * v2, sb * v0 - cb * v2
            dbg0, dbg1, dbg2 = cb * g2, 0.0, -sb * g2
            dgg0, dgg1, dgg2 = -sb * v2, -v1, -cb * v2
            hbb = (db0 * db0 + db2 * db2 + d0 * dbb0 + d2 * dbb2 - lb * lb) / length
            hbg = (
                db0 * dg0 + db1 * dg1 + db2 * dg2 + d0 * dbg0 + d1 * dbg1 + d2 * dbg2 - lb * lg
            ) / length
            hgg = (
                dg0 * dg0 + dg1 * dg1 + dg2 * dg2 + d0 * dgg0 + d1 * dgg1 + d2 * dgg2 - lg * lg
            ) / length
            blocks[c, i, 0, 0] = hbb
            blocks[c, i, 0, 1] = hbg
            blocks[c, i, 1, 0] = hbg
            blocks[c, i, 1, 1] = hgg


@njit(cache=True)
def evaluate_kernel(q, params, order):
    """Energy, cable lengths and derivatives at one configuration.

    Parameters
    ----------
    q : ndarray (2N,)
        Joint angles [rad], chain order.
    params : KernelParams
    order : int
        0: energy and lengths; 1: also the gradient and Jacobian; 2: also the Hessian of V
        and the cable Hessian blocks.

    Returns
    -------
    EnergyEval
        Arrays beyond ``order`` are zeros.
    """
    n_j = q.shape[0]
    n = n_j // 2
    n_cables = params.hole_m.shape[0]
    grad = np.zeros(n_j)
    hess = np.zeros((n_j, n_j))
    lengths = np.zeros(n_cables)
    jac = np.zeros((n_cables, n_j))
    blocks = np.zeros((n_cables, n, 2, 2))
    energy = _gravity(q, params, order == 0, grad, hess)
    energy += _springs(q, params, grad, hess)
    _cables(q, params, lengths, jac, blocks, order)
    if order < 2:
        hess[:, :] = 0.0
    if order < 1:
        grad[:] = 0.0
    return EnergyEval(energy, grad, hess, lengths, jac, blocks)


@njit(cache=True)
def lagrangian_hessian_kernel(hess, blocks, tensions):
    """``d2V/dq2 + sum_c T_c d2L_c/dq2`` (2N, 2N) from the parts of :func:`evaluate_kernel`."""
    out = hess.copy()
    n_cables, n = blocks.shape[0], blocks.shape[1]
    for c in range(n_cables):
        t = tensions[c]
        if t == 0.0:
            continue
        for i in range(n):
            for r in range(2):
                for s in range(2):
                    out[2 * i + r, 2 * i + s] += t * blocks[c, i, r, s]
    return out
