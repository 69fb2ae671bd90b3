"""Frames and points of the tail (Sec. 3.2, Eqs. 1-3 and 5), batched over configurations.

A configuration ``q`` is a vector of ``2N`` joint angles in chain order
``[beta_1, gamma_1, beta_2, gamma_2, ...]`` [rad]; any leading batch shape is allowed.
The base frame has z along the straight tail and x up (gravity along -x).  Disk 0 is the
base plate, at the origin with the base orientation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from .rotations import rot_x, rot_y

__all__ = ["JointAngles", "TailPose", "forward_kinematics", "split_angles", "join_angles"]


def split_angles(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(beta, gamma)``, each ``(..., N)``, from a joint vector ``q`` of shape ``(..., 2N)``."""
    q = np.asarray(q, dtype=float)
    return q[..., 0::2], q[..., 1::2]


def join_angles(beta: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """Joint vector ``(..., 2N)`` in chain order from ``beta`` and ``gamma`` ``(..., N)``."""
    beta, gamma = np.broadcast_arrays(np.asarray(beta, float), np.asarray(gamma, float))
    return np.stack([beta, gamma], axis=-1).reshape(beta.shape[:-1] + (2 * beta.shape[-1],))


class JointAngles:
    """Mixin for results that hold a chain-ordered joint vector ``q`` [rad]."""

    q: np.ndarray

    @property
    def beta_rad(self) -> np.ndarray:
        """beta_1 .. beta_N [rad], base to tip."""
        return self.q[..., 0::2]

    @property
    def gamma_rad(self) -> np.ndarray:
        """gamma_1 .. gamma_N [rad], base to tip."""
        return self.q[..., 1::2]

    @property
    def beta_deg(self) -> np.ndarray:
        """beta_1 .. beta_N [deg], base to tip."""
        return np.degrees(self.beta_rad)

    @property
    def gamma_deg(self) -> np.ndarray:
        """gamma_1 .. gamma_N [deg], base to tip."""
        return np.degrees(self.gamma_rad)


@dataclass(frozen=True)
class TailPose:
    """Frames and points of every body for a batch of configurations (SI, base frame).

    Attributes
    ----------
    joint2base : ndarray, shape (..., N, 3, 3)
        Orientation of joint center ``i`` (R_jnt,i).
    disk2base : ndarray, shape (..., N, 3, 3)
        Orientation of disk ``i`` (R_dsk,i).
    joint_center_m : ndarray, shape (..., N, 3)
        Joint center positions p_jnt,i [m].
    disk_center_m : ndarray, shape (..., N, 3)
        Disk center positions p_dsk,i [m].
    """

    joint2base: np.ndarray
    disk2base: np.ndarray
    joint_center_m: np.ndarray
    disk_center_m: np.ndarray

    @property
    def joint_axes(self) -> np.ndarray:
        """Unit axis of every joint in the base frame, ``(..., 2N, 3)``, chain order.

        beta_i turns about the joint-center y axis, gamma_i about its x axis.
        """
        beta_axis = self.joint2base[..., :, 1]
        gamma_axis = self.joint2base[..., :, 0]
        return join_axes(beta_axis, gamma_axis)

    @property
    def joint_origins_m(self) -> np.ndarray:
        """A point on every joint axis (the joint center), ``(..., 2N, 3)`` [m]."""
        return np.repeat(self.joint_center_m, 2, axis=-2)

    @property
    def tip_position_m(self) -> np.ndarray:
        """Center of the last disk, ``(..., 3)`` [m]."""
        return self.disk_center_m[..., -1, :]

    @property
    def tip_rotation(self) -> np.ndarray:
        """Orientation of the last disk, ``(..., 3, 3)``."""
        return self.disk2base[..., -1, :, :]

    def disk_points(self, local_m: np.ndarray) -> np.ndarray:
        """Points fixed in every disk: ``local_m`` ``(K, 3)`` -> ``(..., K, N, 3)`` (Eq. 5)."""
        local_m = np.asarray(local_m, dtype=float)
        rotated = np.einsum("...nij,kj->...kni", self.disk2base, local_m)
        return self.disk_center_m[..., None, :, :] + rotated


def join_axes(beta_axis: np.ndarray, gamma_axis: np.ndarray) -> np.ndarray:
    out = np.stack([beta_axis, gamma_axis], axis=-2)  # (..., N, 2, 3)
    return out.reshape(out.shape[:-3] + (-1, 3))


def forward_kinematics(design: TailDesign, q: np.ndarray) -> TailPose:
    """Frames and centers of all joint centers and disks (Eqs. 1-3).

    Parameters
    ----------
    design : TailDesign
    q : array_like, shape (..., 2N)
        Joint angles in chain order [rad].

    Returns
    -------
    TailPose
    """
    q = np.asarray(q, dtype=float)
    beta, gamma = split_angles(q)
    n_sub = design.n_subsegments
    if beta.shape[-1] != n_sub or gamma.shape[-1] != n_sub:
        raise ValueError(f"q must have {2 * n_sub} joint angles, got {q.shape[-1]}")
    batch = q.shape[:-1]
    r_beta = rot_y(beta)  # (..., N, 3, 3)
    r_gamma = rot_x(gamma)
    a, b = design.disk_to_joint_m, design.joint_to_disk_m
    joint2base = np.empty(batch + (n_sub, 3, 3))
    disk2base = np.empty(batch + (n_sub, 3, 3))
    joint_center = np.empty(batch + (n_sub, 3))
    disk_center = np.empty(batch + (n_sub, 3))
    prev_r = np.broadcast_to(np.eye(3), batch + (3, 3))
    prev_p = np.zeros(batch + (3,))
    for i in range(n_sub):  # Eqs. (2)-(3), base to tip
        r_jnt = prev_r @ r_beta[..., i, :, :]
        r_dsk = r_jnt @ r_gamma[..., i, :, :]
        p_jnt = prev_p + a * prev_r[..., :, 2]
        p_dsk = p_jnt + b * r_dsk[..., :, 2]
        joint2base[..., i, :, :], disk2base[..., i, :, :] = r_jnt, r_dsk
        joint_center[..., i, :], disk_center[..., i, :] = p_jnt, p_dsk
        prev_r, prev_p = r_dsk, p_dsk
    return TailPose(joint2base, disk2base, joint_center, disk_center)
