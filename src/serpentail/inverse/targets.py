"""What an inverse solve aims at: tip, COM, base moment or segment ends, and their Jacobians.

A target is a list of scalar equations ``h(q) = p`` on the joint angles ``q`` (2N,) [rad]:

=================  =========  ================================================================
kind               rows       ``h(q)``
=================  =========  ================================================================
``tip``            3 (+3)     center of the last disk [m] (and, with ``tip_axis``, the unit
                              z axis of the last disk, the tail's direction at its tip)
``com``            3          center of mass of the whole tail [m]
``base_moment``    2          static moment of the tail's weight about the base [N m], y and z
``segment_ends``   3 n_seg    center of the end disk of every segment [m]
``bend``           3 n_seg    ``segment_ends`` at the paper's uniform-bend kinematic positions
=================  =========  ================================================================

The base moment is the COM target seen from the robot: gravity acts along -x with
``W = m_tail g``, so the moment of the weight about the base is
``M = com x (-W e_x) = W (0, -com_z, com_y)``.  Its x component is always 0 and
``com_x`` does not enter it, so ``base_moment_Nm`` fixes ``com_y = M_z / W`` and
``com_z = -M_y / W`` and leaves the height of the COM free (docs/inverse.md).

Every Jacobian is exact: joint ``m`` turns about the axis ``w_m`` through the joint center
``o_m``, so a point ``p`` moved by it has ``dp/dq_m = w_m x (p - o_m)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..kernels.energy import frames_kernel
from ..model.gravity import body_masses
from ..model.kinematic_model import uniform_bend_rad
from ..model.kinematics import forward_kinematics
from .target_kernel import KIND_COM, KIND_ENDS, KIND_TIP, TargetArgs, target_kernel

__all__ = [
    "TARGET_KINDS",
    "Target",
    "make_target",
    "target_values",
    "target_jacobian",
    "target_args",
]

#: Every target kind, as ``InverseResult.target_kind`` and the CLI's ``target.kind`` name it.
TARGET_KINDS = ("tip", "com", "base_moment", "segment_ends", "bend")
#: A base moment about the gravity axis (x) must be below this [N m]: gravity along -x has
#: no moment about x, so a larger value cannot be met by any configuration.
MOMENT_X_TOL_NM = 1e-9
#: A tip axis shorter than this (before normalising) is not a direction.
AXIS_MIN_NORM = 1e-9


@dataclass(frozen=True)
class Target:
    """A validated target, in SI units.

    Attributes
    ----------
    kind : str
        One of :data:`TARGET_KINDS`.
    value : ndarray (m,)
        The target values ``p`` [m] (``base_moment``: [N m]), flat.
    points_m : ndarray (k, 3)
        The target points [m] (tip: 1, com: 1, segment ends: n_seg); for ``base_moment``
        the COM positions it allows, with x = nan.
    tip_axis : ndarray (3,) or None
        Unit direction of the last disk's z axis, tip targets only.
    given : list of float
        The target as the user gave it (mm, deg or N m), for ``to_dict``.
    """

    kind: str
    value: np.ndarray
    points_m: np.ndarray
    tip_axis: np.ndarray | None
    given: list

    @property
    def n_rows(self) -> int:
        """Number of scalar target equations."""
        return int(self.value.shape[0])


def _points(name: str, value, shape: tuple[int, ...], unit: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise CommandError(f"{name} = {value!r}: must be numbers [{unit}], shape {shape}") from None
    if arr.shape != shape:
        raise CommandError(
            f"{name}: need shape {shape} [{unit}], got shape {arr.shape} ({arr.size} values)"
        )
    if not np.all(np.isfinite(arr)):
        raise CommandError(f"{name} = {arr.tolist()} [{unit}]: every value must be finite")
    return arr


def make_target(
    design: TailDesign,
    *,
    tip_m=None,
    tip_axis=None,
    com_m=None,
    base_moment_Nm=None,
    segment_ends_m=None,
    bend_deg=None,
) -> Target:
    """Validate exactly one target and return it.

    Raises
    ------
    CommandError
        No target or more than one, a wrong shape, a non-numeric or non-finite value, a
        tip axis that is not a direction or is given without ``tip_m``, a base moment
        about x.
    """
    given = {
        "tip_m": tip_m,
        "com_m": com_m,
        "base_moment_Nm": base_moment_Nm,
        "segment_ends_m": segment_ends_m,
        "bend_deg": bend_deg,
    }
    named = [k for k, v in given.items() if v is not None]
    if len(named) != 1:
        raise CommandError(
            f"give exactly one target of {', '.join(given)}; got "
            f"{', '.join(named) if named else 'none'}"
        )
    if tip_axis is not None and tip_m is None:
        raise CommandError("tip_axis is a direction for a tip target: give tip_m too")
    n_seg = design.n_segments
    if tip_m is not None:
        p = _points("tip_m", tip_m, (3,), "m")
        axis = None
        if tip_axis is not None:
            a = _points("tip_axis", tip_axis, (3,), "unit vector")
            norm = float(np.linalg.norm(a))
            if norm < AXIS_MIN_NORM:
                raise CommandError(f"tip_axis = {a.tolist()}: must be a non-zero direction")
            axis = a / norm
        value = p if axis is None else np.concatenate([p, axis])
        return Target("tip", value, p[None, :], axis, [float(v * 1e3) for v in p])
    if com_m is not None:
        p = _points("com_m", com_m, (3,), "m")
        return Target("com", p, p[None, :], None, [float(v * 1e3) for v in p])
    if base_moment_Nm is not None:
        m = _points("base_moment_Nm", base_moment_Nm, (3,), "N m")
        if abs(m[0]) > MOMENT_X_TOL_NM:
            raise CommandError(
                f"base_moment_Nm[0] = {m[0]:g} N m: gravity acts along -x, so the tail's "
                "weight has no moment about x; it must be 0"
            )
        weight = design.total_mass_kg * design.gravity_m_s2
        if weight <= 0:
            raise CommandError("base_moment_Nm: this design has no weight to make a moment")
        com = np.array([np.nan, m[2] / weight, -m[1] / weight])
        return Target("base_moment", m[1:].copy(), com[None, :], None, [float(v) for v in m])
    if segment_ends_m is not None:
        p = _points("segment_ends_m", segment_ends_m, (n_seg, 3), "m")
        return Target("segment_ends", p.reshape(-1), p, None, (p * 1e3).tolist())
    return _bend_target(design, bend_deg)


def _bend_target(design: TailDesign, bend_deg) -> Target:
    n_seg = design.n_segments
    try:
        betas, gammas = bend_deg
    except (TypeError, ValueError):
        raise CommandError(
            f"bend_deg = {bend_deg!r}: must be (betas, gammas), {n_seg} angles each [deg]"
        ) from None
    b = _points("bend_deg betas", betas, (n_seg,), "deg")
    g = _points("bend_deg gammas", gammas, (n_seg,), "deg")
    q = uniform_bend_rad(design, np.radians(b), np.radians(g))
    p = kinematic_segment_ends(design, q)
    return Target("bend", p.reshape(-1), p, None, b.tolist() + g.tolist())


def segment_end_disks(design: TailDesign) -> np.ndarray:
    """Index (0-based) of the end disk of every segment, ``(n_seg,)``."""
    return np.cumsum([s.subsegments for s in design.segments]) - 1


def kinematic_segment_ends(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """Centers of the segment end disks of configuration ``q`` (2N,), ``(n_seg, 3)`` [m]."""
    pose = forward_kinematics(design, np.asarray(q, dtype=float))
    return pose.disk_center_m[segment_end_disks(design)]


def _frames(design: TailDesign, q: np.ndarray):
    fr = frames_kernel(
        np.ascontiguousarray(q, dtype=float), design.disk_to_joint_m, design.joint_to_disk_m
    )
    axes = np.empty((design.n_joints, 3))
    axes[0::2] = fr.joint2base[:, :, 1]  # beta_i about the joint-center y axis
    axes[1::2] = fr.joint2base[:, :, 0]  # gamma_i about its x axis
    origins = np.repeat(fr.joint_center_m, 2, axis=0)
    return fr, axes, origins


def _body_coms(design: TailDesign, fr) -> np.ndarray:
    off = design.arrays.disk_com_offset_m
    disk_com = fr.disk_center_m - off[:, None] * fr.disk2base[:, :, 2]
    out = np.empty((design.n_joints, 3))
    out[0::2], out[1::2] = fr.joint_center_m, disk_com
    return out


def target_values(design: TailDesign, target: Target, q: np.ndarray) -> np.ndarray:
    """``h(q)``: what configuration ``q`` (2N,) achieves, in the target's rows ``(m,)``."""
    return _values_and_jacobian(design, target, q, jacobian=False)[0]


def target_jacobian(design: TailDesign, target: Target, q: np.ndarray):
    """``(h(q), dh/dq)``: shapes ``(m,)`` and ``(m, 2N)`` (exact, see the module)."""
    return _values_and_jacobian(design, target, q, jacobian=True)


#: The target kernel's code of each target kind (segment ends otherwise).
_KIND_CODES = {"tip": KIND_TIP, "com": KIND_COM, "base_moment": KIND_COM}


def _kernel_args(design: TailDesign) -> tuple:
    """Return the target kernel's design arguments, built once per design (cached on it)."""
    cached = design._cache.get("inverse_target_args")
    if cached is None:
        cached = (
            float(design.disk_to_joint_m),
            float(design.joint_to_disk_m),
            np.ascontiguousarray(body_masses(design), dtype=float),
            np.ascontiguousarray(design.arrays.disk_com_offset_m, dtype=float),
            np.ascontiguousarray(segment_end_disks(design), dtype=np.int64),
        )
        design._cache["inverse_target_args"] = cached
    return cached


def _moment_rows(design: TailDesign) -> np.ndarray:
    """Return the base moment's rows from the COM's: ``M_y = -W com_z``, ``M_z = W com_y``."""
    weight = design.total_mass_kg * design.gravity_m_s2
    return np.array([[0.0, 0.0, -weight], [0.0, weight, 0.0]])


def target_args(design: TailDesign, target: Target) -> TargetArgs:
    """Return the target as the compiled outer loop takes it (``select @ h0 = h``)."""
    kind = target.kind
    code = _KIND_CODES.get(kind, KIND_ENDS)
    d2j, j2d, masses, offsets, ends = _kernel_args(design)
    if kind == "base_moment":
        select = _moment_rows(design)
    else:
        select = np.eye(target.n_rows)
    return TargetArgs(
        d2j,
        j2d,
        code,
        target.tip_axis is not None,
        masses,
        offsets,
        ends,
        np.ascontiguousarray(select, dtype=float),
        np.ascontiguousarray(target.value, dtype=float),
    )


def _values_and_jacobian(design, target, q, jacobian):
    kind = target.kind
    code = _KIND_CODES.get(kind, KIND_ENDS)
    d2j, j2d, masses, offsets, ends = _kernel_args(design)
    h, jac = target_kernel(
        np.ascontiguousarray(q, dtype=float),
        d2j,
        j2d,
        code,
        target.tip_axis is not None,
        masses,
        offsets,
        ends,
    )
    if kind == "base_moment":  # M_y = -W com_z, M_z = W com_y
        sel = _moment_rows(design)
        h, jac = sel @ h, sel @ jac
    return h, (jac if jacobian else None)
