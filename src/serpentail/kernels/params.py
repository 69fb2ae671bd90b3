"""The design as the flat named tuple of arrays and numbers that every compiled kernel takes."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..design.tail import TailDesign
from ..model.springs import spring_coefficients

__all__ = ["KernelParams", "kernel_params"]


class KernelParams(NamedTuple):
    """Flat description of a design for the kernels.

    SI units; ``N`` subsegments, ``C`` cables.  Every field is a number or a contiguous
    float array taken from the design or its derived arrays
    (:attr:`serpentail.TailDesign.arrays`); the kernels read it by name.

    Attributes
    ----------
    disk_to_joint_m, joint_to_disk_m : float
        ``a`` and ``b`` of every subsegment [m] (``TailDesign.disk_to_joint_m``,
        ``joint_to_disk_m``).
    hole_m : ndarray (C, 3)
        Hole of every cable in a disk frame [m] (``arrays.hole_local_m``).
    cable_mask : ndarray (C, N) of float
        1.0 where subsegment ``i`` carries cable ``c`` (``arrays.cable_mask``).
    spring_c0_m2, spring_p_m2, spring_q_m2 : ndarray (2, 2)
        Closed-form spring coefficients ``[joint type (beta, gamma), spring n]`` [m^2]
        (:func:`serpentail.model.springs.spring_coefficients` of the anchors below).
    stiffness_N_per_m, preload_N : ndarray (N,)
        Spring stiffness [N/m] and preload [N] of every subsegment
        (``arrays.sub_stiffness_N_per_m``, ``arrays.sub_preload_N``).
    spring_rest_length_m : float
        Rest length of every spring [m].
    body_mass_kg : ndarray (2N,)
        Masses in chain order (joint center 1, disk 1, ...) [kg]
        (``arrays.joint_center_mass_kg`` and ``arrays.disk_mass_kg`` interleaved).
    disk_com_offset_m : ndarray (N,)
        Disk COM offset from the disk center toward the base [m]
        (``arrays.disk_com_offset_m``).
    gravity_m_s2 : float
        Along -x of the base frame [m/s^2].
    joint_limit_rad : float
        Symmetric range of every joint [rad].
    spring_parent_anchor_m, spring_child_anchor_m : ndarray (2, 2, 3)
        The spring anchors of Table 1, ``[joint type (beta, gamma), spring n, xyz]``,
        relative to the joint center the spring spans, in the frame of the body on the
        base side and on the tip side of that joint [m] (``arrays.spring_parent_anchor_m``,
        ``arrays.spring_child_anchor_m``: the same source as the spring coefficients).
    """

    disk_to_joint_m: float
    joint_to_disk_m: float
    hole_m: np.ndarray
    cable_mask: np.ndarray
    spring_c0_m2: np.ndarray
    spring_p_m2: np.ndarray
    spring_q_m2: np.ndarray
    stiffness_N_per_m: np.ndarray
    preload_N: np.ndarray
    spring_rest_length_m: float
    body_mass_kg: np.ndarray
    disk_com_offset_m: np.ndarray
    gravity_m_s2: float
    joint_limit_rad: float
    spring_parent_anchor_m: np.ndarray
    spring_child_anchor_m: np.ndarray


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def kernel_params(design: TailDesign) -> KernelParams:
    """Return the kernels' view of ``design`` (built once per design, then cached on it)."""
    cached = design._cache.get("kernel_params")
    if cached is not None:
        return cached
    arr = design.arrays
    c0, p, q = spring_coefficients(design)
    masses = np.stack([arr.joint_center_mass_kg, arr.disk_mass_kg], axis=-1).reshape(-1)
    params = KernelParams(
        disk_to_joint_m=float(design.disk_to_joint_m),
        joint_to_disk_m=float(design.joint_to_disk_m),
        hole_m=_f64(arr.hole_local_m),
        cable_mask=_f64(arr.cable_mask),
        spring_c0_m2=_f64(c0),
        spring_p_m2=_f64(p),
        spring_q_m2=_f64(q),
        stiffness_N_per_m=_f64(arr.sub_stiffness_N_per_m),
        preload_N=_f64(arr.sub_preload_N),
        spring_rest_length_m=float(design.spring_rest_length_m),
        body_mass_kg=_f64(masses),
        disk_com_offset_m=_f64(arr.disk_com_offset_m),
        gravity_m_s2=float(design.gravity_m_s2),
        joint_limit_rad=float(design.joint_limit_rad),
        spring_parent_anchor_m=_f64(arr.spring_parent_anchor_m),
        spring_child_anchor_m=_f64(arr.spring_child_anchor_m),
    )
    design._cache["kernel_params"] = params
    return params
