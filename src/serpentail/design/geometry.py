"""Where the springs sit (Table 1, written once) and whether a tail can be built.

:func:`spring_anchor_local_m` is the one place that writes out the spring anchors of
Table 1 of Rone and Ben-Tzvi; :attr:`TailDesign.arrays
<serpentail.design.tail.TailDesign.arrays>` stores them (``spring_anchor_local_m``), and
the model, the kernels and the MuJoCo export take them from there.
:func:`check_geometry` holds the cross-field rules of a design (spring inside the hole
circle, anchors apart, springs and disks clear of each other over the joint range), for
both the dataclass (SI field names) and the file reader (file keys in mm), told apart by
:class:`FieldLabels`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import DesignError
from .vocabulary import ANCHOR_GAP_TOL_M, MIN_CLEARANCE_M

__all__ = [
    "FieldLabels",
    "check_geometry",
    "spring_anchor_local_m",
    "spring_anchors_about_joint_m",
]

#: The axis of each joint type in the joint-center frame: beta about y, gamma about x.
JOINT_AXES = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def spring_anchor_local_m(
    spring_radius_m: float, spring_joint_offset_m: float, spring_disk_offset_m: float
) -> np.ndarray:
    """Return the spring anchors of Table 1, each in the frame of the body it is fixed to.

    The beta springs (``h = 1``) join disk ``i-1`` to joint center ``i`` in the x-z
    plane, the gamma springs (``h = 2``) joint center ``i`` to disk ``i`` in the y-z plane;
    spring ``n = 1`` sits at ``+r_sp``, ``n = 2`` at ``-r_sp``.  The gamma springs' anchor
    on disk ``i`` is read as ``[0, +-r_sp, -d_sp,dsk]``, the mirror of the beta springs'
    (docs/model.md, "Readings of the paper").

    Parameters
    ----------
    spring_radius_m : float
        ``r_sp``, lateral offset of every anchor from the tail axis [m].
    spring_joint_offset_m : float
        ``d_sp,jnt``, axial offset of the anchors on a joint center [m].
    spring_disk_offset_m : float
        ``d_sp,dsk``, axial offset of the anchors on a disk [m].

    Returns
    -------
    ndarray, shape (2, 2, 2, 3)
        Indexed ``[joint type h (beta, gamma), end (first, second), spring n, xyz]`` [m].
        The first end is the one nearer the base (``q = 1`` in Table 1): on disk ``i-1``
        for beta, on joint center ``i`` for gamma; the second on joint center ``i`` for
        beta, on disk ``i`` for gamma.  Each anchor is relative to its body's origin (disk
        center or joint center) in that body's frame; for ``i = 1`` disk 0 is the base
        plate.
    """
    r, dj, dd = spring_radius_m, spring_joint_offset_m, spring_disk_offset_m
    sgn = np.array([1.0, -1.0])
    local = np.zeros((2, 2, 2, 3))
    local[0, 0, :, 0], local[0, 0, :, 2] = sgn * r, dd  # beta, on disk i-1
    local[0, 1, :, 0], local[0, 1, :, 2] = sgn * r, -dj  # beta, on joint center i
    local[1, 0, :, 1], local[1, 0, :, 2] = sgn * r, dj  # gamma, on joint center i
    local[1, 1, :, 1], local[1, 1, :, 2] = sgn * r, -dd  # gamma, on disk i (mirror reading)
    return local


def spring_anchors_about_joint_m(
    local: np.ndarray, disk_to_joint_m: float, joint_to_disk_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Return the anchors of :func:`spring_anchor_local_m` relative to the joint center.

    A spring spans one joint, so both its anchors can be written in the frame of the
    body on either side with the joint at zero, as vectors from the joint center: the
    disk ``i-1`` origin is ``disk_to_joint_m`` below it, the disk ``i`` origin
    ``joint_to_disk_m`` beyond it.

    Parameters
    ----------
    local : ndarray, shape (2, 2, 2, 3)
        From :func:`spring_anchor_local_m` [m].
    disk_to_joint_m, joint_to_disk_m : float
        The link lengths ``a`` and ``b`` [m].

    Returns
    -------
    parent, child : ndarray, shape (2, 2, 3)
        Indexed ``[joint type h, spring n, xyz]`` [m]: the first and the second end of
        every spring, relative to the joint center.
    """
    parent = local[:, 0].copy()
    child = local[:, 1].copy()
    parent[0, :, 2] -= disk_to_joint_m  # beta: on disk i-1
    child[1, :, 2] += joint_to_disk_m  # gamma: on disk i
    return parent, child


@dataclass(frozen=True)
class FieldLabels:
    """How :func:`check_geometry` names fields in messages.

    Attributes
    ----------
    key : callable
        SI field name (``"hole_radius_m"``) -> the name the user knows
        (``"geometry.hole_radius_mm"`` in a file).
    shown : callable
        SI field name -> its value as the user wrote it, in ``length_unit``.
    length_unit : str
        ``"m"`` (the API) or ``"mm"`` (a design file).
    length_scale : float
        Factor from m to ``length_unit``.
    """

    key: Callable[[str], str]
    shown: Callable[[str], str]
    length_unit: str = "m"
    length_scale: float = 1.0


def _max_tilt_rad(limit_rad: float) -> float:
    """Return the largest tilt of a disk relative to its neighbour within the range [rad].

    The disk normal after ``R_y(beta) R_x(gamma)`` has ``z`` component ``cos(beta)
    cos(gamma)``, smallest with both joints at the limit.
    """
    return math.acos(math.cos(limit_rad) ** 2)


def _spring_min_length(u: np.ndarray, v: np.ndarray, axis: np.ndarray, limit: float):
    """Return the shortest length of a spring over the joint range [m], and that angle.

    The spring joins anchor ``u`` to anchor ``v`` rotated about ``axis`` by an angle in
    ``[-limit, limit]`` (both relative to the joint center).
    ``|u - R v|^2 = |u|^2 + |v|^2 - 2 (c + p cos t + q sin t)`` with ``c = (u.e)(v.e)``,
    ``p = u.v - c`` and ``q = u.(e x v)``: shortest where ``p cos t + q sin t`` is largest.
    """
    c = float(u @ axis) * float(v @ axis)
    p = float(u @ v) - c
    q = float(u @ np.cross(axis, v))
    t_best = math.atan2(q, p)
    candidates = [-limit, limit] + ([t_best] if abs(t_best) <= limit else [])
    best = max(candidates, key=lambda t: p * math.cos(t) + q * math.sin(t))
    l2 = float(u @ u + v @ v) - 2 * (c + p * math.cos(best) + q * math.sin(best))
    return math.sqrt(max(l2, 0.0)), best


def check_geometry(values: Mapping[str, float], labels: FieldLabels) -> None:
    """Check the cross-field rules of a design's geometry (SI values, keyed by field).

    * ``spring_radius_m < hole_radius_m``;
    * the spring anchors neither coincide nor cross: ``spring_disk_offset_m +
      spring_joint_offset_m`` is less than both link lengths;
    * no spring gets shorter than :data:`MIN_CLEARANCE_M` anywhere in the joint range;
    * neighbouring disks keep :data:`MIN_CLEARANCE_M` between them at the cable holes
      with both joints at their limit (the tilt ``phi`` with ``cos phi = cos^2 limit``):
      ``min(a + b cos phi, b + a cos phi) - r_h sin phi``.

    A spring rest length longer than its anchor distance somewhere in the range is *not*
    an error: the model's springs are linear for all lengths and push below their rest
    length (docs/model.md, "Springs").

    Parameters
    ----------
    values : mapping of str to float
        The ``TailDesign`` fields by name, in SI (at least the lengths and
        ``joint_limit_rad``).
    labels : FieldLabels
        How the fields are named and shown in messages.

    Raises
    ------
    DesignError
        Naming the keys involved (through ``labels``), their values and what is allowed.
    """
    key, shown = labels.key, labels.shown
    unit, scale = labels.length_unit, labels.length_scale

    def length(x: float) -> str:
        return f"{x * scale:.4g} {unit}"

    r_h, r_sp = values["hole_radius_m"], values["spring_radius_m"]
    a, b = values["disk_to_joint_m"], values["joint_to_disk_m"]
    dj, dd = values["spring_joint_offset_m"], values["spring_disk_offset_m"]
    lim = values["joint_limit_rad"]
    lim_text = f"{key('joint_limit_rad')} = {math.degrees(lim):.4g} deg"
    if r_sp >= r_h:
        raise DesignError(
            f"{key('spring_radius_m')} = {shown('spring_radius_m')} {unit}: must be smaller "
            f"than {key('hole_radius_m')} = {shown('hole_radius_m')} {unit}"
        )
    offsets = dd + dj
    offsets_key = f"{key('spring_disk_offset_m')} + {key('spring_joint_offset_m')}"
    for field_name, label in (("disk_to_joint_m", "beta"), ("joint_to_disk_m", "gamma")):
        link = values[field_name]
        gap = link - offsets
        if abs(gap) < ANCHOR_GAP_TOL_M:
            raise DesignError(
                f"{offsets_key} = {length(offsets)} equals {key(field_name)} = "
                f"{shown(field_name)} {unit}: the {label} spring anchors coincide (zero spring "
                f"length); the sum must be less than the link length"
            )
        if gap < 0:
            raise DesignError(
                f"{offsets_key} = {length(offsets)} exceeds {key(field_name)} = "
                f"{shown(field_name)} {unit}: the {label} spring anchors cross (the disk anchor "
                f"would sit beyond the joint-center anchor); the sum must be less than the "
                f"link length"
            )
    parent, child = spring_anchors_about_joint_m(spring_anchor_local_m(r_sp, dj, dd), a, b)
    for h, label in enumerate(("beta", "gamma")):
        # spring n = 2 is spring n = 1 mirrored through the tail axis
        for sign in (1.0, -1.0):
            uu, vv = parent[h, 0].copy(), child[h, 0].copy()
            uu[:2] *= sign
            vv[:2] *= sign
            shortest, at = _spring_min_length(uu, vv, JOINT_AXES[h], lim)
            if shortest < MIN_CLEARANCE_M:
                raise DesignError(
                    f"{key('spring_radius_m')} = {shown('spring_radius_m')} {unit} with "
                    f"{offsets_key} = {length(offsets)}: a {label} spring would shrink to "
                    f"{length(shortest)} at {label} = {math.degrees(at):.3g} deg, within "
                    f"{lim_text}; the springs must stay longer than {length(MIN_CLEARANCE_M)} "
                    f"(move the anchors apart along the axis)"
                )
    phi = _max_tilt_rad(lim)
    room = min(a + b * math.cos(phi), b + a * math.cos(phi))
    clearance = room - r_h * math.sin(phi)
    if clearance < MIN_CLEARANCE_M:
        r_max = (room - MIN_CLEARANCE_M) / math.sin(phi)
        raise DesignError(
            f"{key('hole_radius_m')} = {shown('hole_radius_m')} {unit}: with both joints at "
            f"{lim_text}, neighbouring disks would meet at the cable holes; with these link "
            f"lengths the hole radius must be below {length(r_max)}, or the joint limit "
            f"smaller"
        )
