"""Gravity (Sec. 3.6): body masses, centers of mass, and the exact gravitational potential.

The tail's bodies, in chain order, are ``[joint center 1, disk 1, joint center 2, ...]``
(``2N`` bodies); joint ``m`` of the chain-ordered joint vector moves bodies ``m, m+1, ...``.
Gravity acts along -x of the base frame, so ``V = g * sum(m_b * x_b)``.

Disk COMs sit ``L_COM`` from the disk center toward the base (the reading of
Eq. 16/17 in docs/model.md, "Readings of the paper"); the joint-center COM lies on both joint axes.
"""

from __future__ import annotations

import numpy as np

from ..design.tail import TailDesign
from .kinematics import TailPose, join_axes

__all__ = ["body_masses", "body_com_positions", "gravity_energy", "tail_com"]


def body_masses(design: TailDesign) -> np.ndarray:
    """Masses of the ``2N`` bodies in chain order [kg]."""
    arr = design.arrays
    return np.stack([arr.joint_center_mass_kg, arr.disk_mass_kg], axis=-1).reshape(-1)


def body_com_positions(design: TailDesign, pose: TailPose) -> np.ndarray:
    """COM of every body in chain order, ``(..., 2N, 3)`` [m]."""
    off = design.arrays.disk_com_offset_m  # (N,)
    disk_com = pose.disk_center_m - off[:, None] * pose.disk2base[..., :, :, 2]
    return join_axes(pose.joint_center_m, disk_com)


def tail_com(design: TailDesign, pose: TailPose) -> np.ndarray:
    """Center of mass of the whole tail, ``(..., 3)`` [m] (origin if the tail is massless)."""
    m = body_masses(design)
    total = m.sum()
    p = body_com_positions(design, pose)
    if total <= 0:
        return np.zeros(p.shape[:-2] + (3,))
    return np.einsum("b,...bi->...i", m, p) / total


def gravity_energy(design: TailDesign, pose: TailPose, order: int = 0):
    """Gravitational potential and its exact gradient and Hessian.

    With joint axis ``w_m`` through ``o_m``, ``S_m = sum_{b>=m} m_b p_b`` and
    ``M_m = sum_{b>=m} m_b``:

    * ``dV/dq_m = g * [w_m x (S_m - M_m o_m)]_x``
    * ``d2V/dq_n dq_m = g * [w_n x (w_m x (S_m - M_m o_m))]_x`` for ``n <= m``.

    Returns
    -------
    energy : ndarray, shape (...)  [J]
    grad : ndarray, shape (..., 2N)  [N m/rad]  (order >= 1)
    hess : ndarray, shape (..., 2N, 2N)  [N m/rad^2]  (order >= 2)
    """
    g = design.gravity_m_s2
    m = body_masses(design)
    p = body_com_positions(design, pose)
    energy = g * np.einsum("b,...b->...", m, p[..., 0])
    if order == 0:
        return energy
    weighted = m[:, None] * p  # (..., 2N, 3)
    s = np.flip(np.cumsum(np.flip(weighted, -2), axis=-2), -2)  # suffix sums S_m
    mm = np.flip(np.cumsum(np.flip(m)))  # M_m
    axes = pose.joint_axes
    origins = pose.joint_origins_m
    w = np.cross(axes, s - mm[:, None] * origins)  # (..., 2N, 3)
    grad = g * w[..., 0]
    if order == 1:
        return energy, grad
    # [a x b]_x = a_y b_z - a_z b_y, with a = axes[n], b = w[m]
    upper = g * (
        np.einsum("...n,...m->...nm", axes[..., 1], w[..., 2])
        - np.einsum("...n,...m->...nm", axes[..., 2], w[..., 1])
    )
    upper = np.triu(upper)
    hess = upper + np.swapaxes(upper, -1, -2) - np.eye(upper.shape[-1]) * upper
    return energy, grad, hess
