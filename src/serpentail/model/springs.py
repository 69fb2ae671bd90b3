"""The antagonistic springs (Sec. 3.7, Table 1, Eq. 21) in closed form per joint.

Each spring joins two bodies that are separated by exactly one joint, so its length is a
function of that joint's angle alone.  With anchors ``u`` (parent body) and ``v`` (child
body), both relative to the joint center, and unit axis ``e``:

    L^2(theta) = |u|^2 + |v|^2 - 2 u.v_par - 2 (P cos theta + Q sin theta),
    P = u . v_perp,   Q = u . (e x v).

The spring force is ``F = k (L - L0) + F_pre`` (tension positive) and its potential
``E = k (L - L0)^2 / 2 + F_pre (L - L0)``, so that ``dE/dL = F``.
"""

from __future__ import annotations

import numpy as np

from ..design.tail import TailDesign
from .kinematics import TailPose

__all__ = ["spring_lengths", "spring_energy", "spring_anchor_positions"]

_AXES = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])  # beta: y, gamma: x


def spring_coefficients(design: TailDesign) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``c0, P, Q``, each ``(2, 2)`` indexed ``[joint type h, spring n]`` [m^2].

    Four 3-vector formulas, written on Python floats: numpy's per-call cost on these
    (2, 2, 3) arrays was a third of a millisecond, paid by the first solve of a design.
    """
    arr = design.arrays
    u_all, v_all = arr.spring_parent_anchor_m.tolist(), arr.spring_child_anchor_m.tolist()
    c0, p, qq = np.empty((2, 2)), np.empty((2, 2)), np.empty((2, 2))
    for h in range(2):
        e = _AXES[h].tolist()
        for n in range(2):
            u, v = u_all[h][n], v_all[h][n]
            ve = v[0] * e[0] + v[1] * e[1] + v[2] * e[2]
            v_par = [ve * e[0], ve * e[1], ve * e[2]]
            v_perp = [v[0] - v_par[0], v[1] - v_par[1], v[2] - v_par[2]]
            e_x_v = [
                e[1] * v[2] - e[2] * v[1],
                e[2] * v[0] - e[0] * v[2],
                e[0] * v[1] - e[1] * v[0],
            ]
            uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
            vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
            c0[h, n] = uu + vv - 2 * (u[0] * v_par[0] + u[1] * v_par[1] + u[2] * v_par[2])
            p[h, n] = u[0] * v_perp[0] + u[1] * v_perp[1] + u[2] * v_perp[2]
            qq[h, n] = u[0] * e_x_v[0] + u[1] * e_x_v[1] + u[2] * e_x_v[2]
    return c0, p, qq


def spring_lengths(design: TailDesign, q: np.ndarray, order: int = 0):
    """Lengths of all springs and their derivatives with respect to their joint angle.

    Parameters
    ----------
    design : TailDesign
    q : array_like, shape (..., 2N)
        Joint angles [rad], chain order.
    order : {0, 1, 2}

    Returns
    -------
    tuple of ndarray, each shape (..., 2N, 2)
        ``(L,)``, ``(L, dL)`` or ``(L, dL, d2L)``: for every joint (chain order) its two
        springs [m, m/rad, m/rad^2].
    """
    q = np.asarray(q, dtype=float)
    c0, p, qq = spring_coefficients(design)
    n_joint = q.shape[-1]
    kind = np.arange(n_joint) % 2  # 0 beta, 1 gamma
    c0, p, qq = c0[kind], p[kind], qq[kind]  # (2N, 2)
    c, s = np.cos(q)[..., None], np.sin(q)[..., None]
    l2 = c0 - 2 * (p * c + qq * s)
    length = np.sqrt(l2)
    if order == 0:
        return (length,)
    dl2 = 2 * (p * s - qq * c)
    dl = dl2 / (2 * length)
    if order == 1:
        return length, dl
    d2l2 = 2 * (p * c + qq * s)
    d2l = (d2l2 / 2 - dl * dl) / length
    return length, dl, d2l


def spring_energy(design: TailDesign, q: np.ndarray, order: int = 0):
    """Elastic potential, and optionally its gradient and (diagonal) Hessian.

    Returns
    -------
    energy : ndarray, shape (...)  [J]
    grad : ndarray, shape (..., 2N)  [N m/rad]   (order >= 1)
    hess_diag : ndarray, shape (..., 2N)  [N m/rad^2]   (order >= 2; the Hessian is diagonal)
    """
    arr = design.arrays
    k = np.repeat(arr.sub_stiffness_N_per_m, 2)[:, None]  # (2N, 1)
    f0 = np.repeat(arr.sub_preload_N, 2)[:, None]
    out = spring_lengths(design, q, order=max(order, 0))
    stretch = out[0] - design.spring_rest_length_m
    energy = np.sum(0.5 * k * stretch**2 + f0 * stretch, axis=(-1, -2))
    if order == 0:
        return energy
    force = k * stretch + f0
    grad = np.sum(force * out[1], axis=-1)
    if order == 1:
        return energy, grad
    hess = np.sum(k * out[1] ** 2 + force * out[2], axis=-1)
    return energy, grad, hess


def spring_anchor_positions(design: TailDesign, pose: TailPose) -> tuple[np.ndarray, np.ndarray]:
    """Both anchors of every spring in the base frame (Table 1).

    The anchors in their bodies' frames are the design's
    ``design.arrays.spring_anchor_local_m`` (the one place they are written out); here
    they are placed with the pose.

    Returns
    -------
    first, second : ndarray, shape (..., N, 2, 2, 3)
        Indexed ``[subsegment i, joint h (beta, gamma), spring n, xyz]`` [m]; ``first`` is
        the anchor nearer the base (q = 1 in Table 1).
    """
    batch = pose.disk_center_m.shape[:-2]
    eye = np.broadcast_to(np.eye(3), batch + (1, 3, 3))
    zero = np.zeros(batch + (1, 3))
    prev_r = np.concatenate([eye, pose.disk2base[..., :-1, :, :]], axis=-3)  # R_dsk,i-1
    prev_p = np.concatenate([zero, pose.disk_center_m[..., :-1, :]], axis=-2)
    # [beta first (disk i-1), beta second (joint center i), gamma first (joint center i),
    #  gamma second (disk i)], each (2, 3): spring n, xyz
    local = design.arrays.spring_anchor_local_m.reshape(4, 2, 3)

    def place(p, rot, loc):  # p (..., N, 3), rot (..., N, 3, 3), loc (2, 3) -> (..., N, 2, 3)
        return p[..., :, None, :] + np.einsum("...nij,sj->...nsi", rot, loc)

    first = np.stack(
        [place(prev_p, prev_r, local[0]), place(pose.joint_center_m, pose.joint2base, local[2])],
        axis=-3,
    )
    second = np.stack(
        [
            place(pose.joint_center_m, pose.joint2base, local[1]),
            place(pose.disk_center_m, pose.disk2base, local[3]),
        ],
        axis=-3,
    )
    return first, second
