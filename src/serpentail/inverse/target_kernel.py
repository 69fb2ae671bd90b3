"""Compiled target maps and their exact Jacobians (the closed forms of ``targets.py``).

``dp/dq_m = w_m x (p - o_m)`` for a point ``p`` moved by joint ``m`` (axis ``w_m``
through the joint center ``o_m``); the COM row sums it over the bodies beyond ``m``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..kernels.energy import frames_kernel

__all__ = ["KIND_TIP", "KIND_COM", "KIND_ENDS", "TargetArgs", "target_kernel"]

KIND_TIP, KIND_COM, KIND_ENDS = 0, 1, 2


class TargetArgs(NamedTuple):
    """A target as the compiled loop sees it (:mod:`serpentail.inverse.target_kernel`).

    Attributes
    ----------
    disk_to_joint_m, joint_to_disk_m : float
    kind : int
        ``KIND_TIP``, ``KIND_COM`` or ``KIND_ENDS``.
    with_axis : bool
    masses : ndarray (2N,)  [kg]
    com_offset : ndarray (N,)  [m]
    ends : ndarray (n_seg,) of int64
    select : ndarray (m, m0)
        Rows of the target: ``h = select @ h0`` of the kernel's ``h0`` (identity, or the
        base-moment map of the COM).
    value : ndarray (m,)
        The target values ``p``.
    """

    disk_to_joint_m: float
    joint_to_disk_m: float
    kind: int
    with_axis: bool
    masses: np.ndarray
    com_offset: np.ndarray
    ends: np.ndarray
    select: np.ndarray
    value: np.ndarray


@njit(cache=True)
def _cross_into(w, v, out, row, col):
    out[row, col] = w[1] * v[2] - w[2] * v[1]
    out[row + 1, col] = w[2] * v[0] - w[0] * v[2]
    out[row + 2, col] = w[0] * v[1] - w[1] * v[0]


@njit(cache=True)
def target_kernel(q, a, b, kind, with_axis, masses, com_offset, ends):
    """Return ``(h, dh/dq)`` of a target at configuration ``q`` (2N,).

    ``kind``: 0 the tip (with its z axis when ``with_axis``), 1 the COM, 2 the segment-end
    disks ``ends``.

    Returns
    -------
    h : ndarray (m,)
    jac : ndarray (m, 2N)
    """
    n = q.shape[0]
    fr = frames_kernel(q, a, b)
    axes = np.empty((n, 3))
    origins = np.empty((n, 3))
    for i in range(n // 2):
        for r in range(3):
            axes[2 * i, r] = fr.joint2base[i, r, 1]
            axes[2 * i + 1, r] = fr.joint2base[i, r, 0]
            origins[2 * i, r] = fr.joint_center_m[i, r]
            origins[2 * i + 1, r] = fr.joint_center_m[i, r]
    if kind == KIND_TIP:
        rows = 6 if with_axis else 3
        h = np.zeros(rows)
        jac = np.zeros((rows, n))
        p = fr.disk_center_m[n // 2 - 1]
        z = fr.disk2base[n // 2 - 1, :, 2].copy()
        h[:3] = p
        for m in range(n):
            _cross_into(axes[m], p - origins[m], jac, 0, m)
            if with_axis:
                _cross_into(axes[m], z, jac, 3, m)
        if with_axis:
            h[3:] = z
        return h, jac
    if kind == KIND_COM:
        bodies = np.empty((n, 3))
        for i in range(n // 2):
            for r in range(3):
                bodies[2 * i, r] = fr.joint_center_m[i, r]
                bodies[2 * i + 1, r] = (
                    fr.disk_center_m[i, r] - com_offset[i] * fr.disk2base[i, r, 2]
                )
        total = masses.sum()
        h = np.zeros(3)
        for k in range(n):
            h += masses[k] * bodies[k]
        h /= total
        jac = np.zeros((3, n))
        suffix = np.zeros(3)
        mass_suffix = 0.0
        for m in range(n - 1, -1, -1):
            suffix += masses[m] * bodies[m]
            mass_suffix += masses[m]
            _cross_into(axes[m], (suffix - mass_suffix * origins[m]) / total, jac, 0, m)
        return h, jac
    k_ends = ends.shape[0]
    h = np.zeros(3 * k_ends)
    jac = np.zeros((3 * k_ends, n))
    for e in range(k_ends):
        p = fr.disk_center_m[ends[e]]
        h[3 * e : 3 * e + 3] = p
        for m in range(2 * ends[e] + 2):
            _cross_into(axes[m], p - origins[m], jac, 3 * e, m)
    return h, jac
