"""Cable routing and path lengths (Eqs. 4-8), with exact first and second derivatives.

Cable ``c`` passes through the same hole ``rho_c`` (in disk coordinates) of disks
``0 .. end_c``; disk 0 is the base plate.  Between disk ``i-1`` and disk ``i`` the
hole-to-hole vector, written in the frame of disk ``i-1``, is

    d_i = a z + R_y(beta_i) R_x(gamma_i) (b z + rho_c) - rho_c,

so each piece length depends only on that subsegment's two angles.  This makes the
cable-length Jacobian sparse and its Hessian block-diagonal (2 x 2 per subsegment).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from .kinematics import TailPose, forward_kinematics, split_angles
from .rotations import rot_x_derivatives, rot_y_derivatives

__all__ = [
    "CablePieces",
    "cable_pieces",
    "cable_lengths",
    "cable_jacobian",
    "straight_cable_lengths",
    "hole_positions",
    "cable_lengths_from_holes",
    "check_cable_lengths",
]


@dataclass(frozen=True)
class CablePieces:
    """Per-subsegment cable piece lengths and their derivatives.

    Attributes
    ----------
    length_m : ndarray, shape (..., C, N)
        Hole-to-hole length in subsegment ``i`` of cable ``c`` [m]; 0 where the cable
        does not pass.
    grad_m : ndarray, shape (..., C, N, 2)
        Derivative with respect to ``(beta_i, gamma_i)`` [m/rad].
    hess_m : ndarray, shape (..., C, N, 2, 2)
        Second derivatives [m/rad^2] (only when requested).
    """

    length_m: np.ndarray
    grad_m: np.ndarray | None = None
    hess_m: np.ndarray | None = None


def cable_pieces(design: TailDesign, q: np.ndarray, order: int = 0) -> CablePieces:
    """Hole-to-hole lengths per subsegment and, for ``order`` >= 1 or 2, derivatives.

    Parameters
    ----------
    design : TailDesign
    q : array_like, shape (..., 2N)
        Joint angles [rad].
    order : {0, 1, 2}
        Highest derivative to compute.
    """
    arr = design.arrays
    beta, gamma = split_angles(q)
    ry, ry1, ry2 = rot_y_derivatives(beta)  # (..., N, 3, 3)
    rx, rx1, rx2 = rot_x_derivatives(gamma)
    a, b = design.disk_to_joint_m, design.joint_to_disk_m
    rho = arr.hole_local_m  # (C, 3)
    w = rho + np.array([0.0, 0.0, b])  # (C, 3)
    mask = arr.cable_mask  # (C, N)

    def apply(m: np.ndarray) -> np.ndarray:  # (..., N, 3, 3) x (C, 3) -> (..., C, N, 3)
        return np.einsum("...nij,cj->...cni", m, w)

    d = apply(ry @ rx) - rho[:, None, :]
    d[..., 2] += a
    length = np.sqrt(np.einsum("...k,...k->...", d, d))
    if order == 0:
        return CablePieces(np.where(mask, length, 0.0))
    d_b = apply(ry1 @ rx)
    d_g = apply(ry @ rx1)
    dl_b = np.einsum("...k,...k->...", d, d_b) / length
    dl_g = np.einsum("...k,...k->...", d, d_g) / length
    grad = np.stack([dl_b, dl_g], axis=-1) * mask[..., None]
    if order == 1:
        return CablePieces(np.where(mask, length, 0.0), grad)
    d_bb = apply(ry2 @ rx)
    d_bg = apply(ry1 @ rx1)
    d_gg = apply(ry @ rx2)

    def second(di, dj, dij, li, lj):
        return (
            np.einsum("...k,...k->...", di, dj) + np.einsum("...k,...k->...", d, dij) - li * lj
        ) / length

    h_bb = second(d_b, d_b, d_bb, dl_b, dl_b)
    h_bg = second(d_b, d_g, d_bg, dl_b, dl_g)
    h_gg = second(d_g, d_g, d_gg, dl_g, dl_g)
    hess = np.stack([np.stack([h_bb, h_bg], -1), np.stack([h_bg, h_gg], -1)], -2)
    hess = hess * mask[..., None, None]
    return CablePieces(np.where(mask, length, 0.0), grad, hess)


def cable_lengths(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """Path length of every cable from the base plate to its terminating disk (Eq. 8).

    Parameters
    ----------
    design : TailDesign
    q : array_like, shape (..., 2N)
        Joint angles [rad], chain order.

    Returns
    -------
    ndarray, shape (..., C)
        Lengths [m] in cable order (``design.cable_names``).

    Examples
    --------
    >>> import numpy as np, serpentail as st
    >>> d = st.TailDesign.paper()
    >>> L = st.cable_lengths(d, np.zeros(d.n_joints))
    >>> np.round(L * 1000, 6).tolist()
    [240.0, 240.0, 240.0, 480.0, 480.0, 480.0]
    """
    return cable_pieces(design, q).length_m.sum(axis=-1)


def straight_cable_lengths(design: TailDesign) -> np.ndarray:
    """Cable lengths of the straight tail, ``(C,)`` [m]."""
    return cable_lengths(design, np.zeros(design.n_joints))


def cable_jacobian(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """d(cable length)/dq, shape ``(..., C, 2N)`` [m/rad]."""
    grad = cable_pieces(design, q, order=1).grad_m  # (..., C, N, 2)
    return grad.reshape(grad.shape[:-2] + (-1,))


def hole_positions(design: TailDesign, pose: TailPose) -> np.ndarray:
    """Every cable's hole in every disk, in the base frame, ``(..., C, N, 3)`` [m] (Eq. 5).

    Holes a cable does not pass through are included too (disks beyond its end).
    """
    return pose.disk_points(design.arrays.hole_local_m)


def cable_lengths_from_holes(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """Cable lengths computed from world-frame hole positions (Eqs. 5-8 literally).

    An independent route to :func:`cable_lengths`, used to test it.
    """
    pose = forward_kinematics(design, q)
    holes = hole_positions(design, pose)  # (..., C, N, 3)
    rho = design.arrays.hole_local_m
    base = np.broadcast_to(rho[:, None, :], holes.shape[:-2] + (1, 3))
    prev = np.concatenate([base, holes[..., :-1, :]], axis=-2)
    pieces = np.linalg.norm(holes - prev, axis=-1)  # Eqs. (6)-(7)
    return np.sum(np.where(design.arrays.cable_mask, pieces, 0.0), axis=-1)


def check_cable_lengths(design: TailDesign, lengths_m) -> np.ndarray:
    """Validate a vector of commanded cable lengths and return it as float array [m].

    Any finite positive length is a valid command: one longer than every path the cable
    can take leaves it slack, and one that no configuration can meet is reported by
    :func:`serpentail.solve_statics` (status ``"infeasible"``), not here.

    Raises
    ------
    CommandError
        For non-numbers, a wrong count, or a length that is not finite and > 0 m.
    """
    if (
        type(lengths_m) is np.ndarray
        and lengths_m.dtype == np.float64
        and lengths_m.shape == (design.n_cables,)
        and lengths_m.size > 0
    ):
        values = lengths_m.tolist()  # the common case in Python floats: ~1 us, not ~5 us
        if min(values) > 0.0 and math.isfinite(sum(values)):  # a NaN or inf makes the sum so
            return lengths_m
    try:
        lengths = np.asarray(lengths_m, dtype=float)
    except (TypeError, ValueError, OverflowError) as exc:
        raise CommandError(f"cable lengths must be numbers in m: {exc}") from None
    if lengths.shape != (design.n_cables,):
        raise CommandError(
            f"cable lengths: need {design.n_cables} values in m (cables "
            f"{', '.join(design.cable_names)}), got shape {lengths.shape}"
        )
    bad = ~np.isfinite(lengths) | (lengths <= 0)
    if np.any(bad):
        c = int(np.argmax(bad))
        raise CommandError(
            f"cable {design.cable_names[c]} length = {float(lengths[c])!r} m: must be finite "
            f"and > 0 m (a command longer than the cable's path is fine: it goes slack)"
        )
    return lengths
