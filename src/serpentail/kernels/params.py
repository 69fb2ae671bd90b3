"""The design as the flat tuple of arrays and numbers that every compiled kernel takes."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..design.tail import TailDesign
from ..model.springs import spring_coefficients

__all__ = ["KernelParams", "kernel_params"]


class KernelParams(NamedTuple):
    """Flat description of a design for the kernels (SI units; ``N`` subsegments, ``C``
    cables).

    Attributes
    ----------
    disk_to_joint_m, joint_to_disk_m : float
        ``a`` and ``b`` of every subsegment [m].
    hole_m : ndarray (C, 3)
        Hole of every cable in a disk frame [m].
    cable_mask : ndarray (C, N) of float
        1.0 where subsegment ``i`` carries cable ``c``.
    spring_c0_m2, spring_p_m2, spring_q_m2 : ndarray (2, 2)
        Closed-form spring coefficients ``[joint type (beta, gamma), spring n]`` [m^2]
        (:mod:`serpentail.model.springs`).
    stiffness_N_per_m, preload_N : ndarray (N,)
        Spring stiffness and preload of every subsegment.
    spring_rest_length_m : float
    body_mass_kg : ndarray (2N,)
        Masses in chain order (joint center 1, disk 1, ...).
    disk_com_offset_m : ndarray (N,)
        Disk COM offset from the disk center toward the base [m].
    gravity_m_s2 : float
        Along -x of the base frame.
    joint_limit_rad : float
    spring_radius_m : float
        Radial distance of every spring anchor from the tail axis [m] (Table 1).
    spring_joint_offset_m, spring_disk_offset_m : float
        Axial offset of the spring anchors from the joint center and from the disk [m]
        (Table 1); used by the force view (:mod:`serpentail.kernels.loads`).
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
    spring_radius_m: float
    spring_joint_offset_m: float
    spring_disk_offset_m: float


def kernel_params(design: TailDesign) -> KernelParams:
    """The kernels' view of ``design`` (built once per design, then cached on it)."""
    cached = design._cache.get("kernel_params")
    if cached is not None:
        return cached
    arr = design.arrays
    c0, p, q = spring_coefficients(design)
    masses = np.stack([arr.joint_center_mass_kg, arr.disk_mass_kg], axis=-1).reshape(-1)
    params = KernelParams(
        float(design.disk_to_joint_m),
        float(design.joint_to_disk_m),
        np.ascontiguousarray(arr.hole_local_m, dtype=float),
        np.ascontiguousarray(arr.cable_mask, dtype=float),
        np.ascontiguousarray(c0),
        np.ascontiguousarray(p),
        np.ascontiguousarray(q),
        np.ascontiguousarray(arr.sub_stiffness_N_per_m, dtype=float),
        np.ascontiguousarray(arr.sub_preload_N, dtype=float),
        float(design.spring_rest_length_m),
        np.ascontiguousarray(masses, dtype=float),
        np.ascontiguousarray(arr.disk_com_offset_m, dtype=float),
        float(design.gravity_m_s2),
        float(design.joint_limit_rad),
        float(design.spring_radius_m),
        float(design.spring_joint_offset_m),
        float(design.spring_disk_offset_m),
    )
    design._cache["kernel_params"] = params
    return params
