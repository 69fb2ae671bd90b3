"""One segment of a tail: a run of identical subsegments driven by its own cables.

:class:`Segment` sits below :class:`~serpentail.design.tail.TailDesign` (which holds a
tuple of them) and below the file reader (:mod:`~serpentail.design.toml_read`), which
builds each segment as soon as its table is read, so a file's segments are checked in
the order they are written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import DesignError
from .vocabulary import (
    DUPLICATE_ANGLE_TOL_RAD,
    MAX_CABLES_PER_SEGMENT,
    check_field,
    check_number,
    duplicate_angle,
)

__all__ = ["Segment"]


@dataclass(frozen=True)
class Segment:
    """One segment: a run of identical subsegments driven by its own cables.

    Parameters
    ----------
    subsegments : int
        Number of subsegments (universal joints) in the segment, >= 1.
    cable_angles_rad : tuple of float
        Hole angle of each cable, measured in the disk plane from +x toward +y [rad].
        Cable ``k`` of segment ``j`` is named ``"j-k"`` (1-based).
    spring_stiffness_N_per_m : float
        Stiffness of each antagonistic spring of the segment's subsegments [N/m].
    spring_preload_N : float
        Spring force at the rest length [N] (Eq. 21).
    disk_mass_kg : float or None
        Mass of this segment's whole disks [kg]; ``None`` uses the tail's ``disk_mass_kg``.
        The tail's tip disk always uses ``tip_disk_mass_kg``.
    """

    subsegments: int
    cable_angles_rad: tuple[float, ...]
    spring_stiffness_N_per_m: float
    spring_preload_N: float = 0.0
    disk_mass_kg: float | None = None

    def __post_init__(self) -> None:
        """Store the angles as a tuple of floats and validate every field."""
        try:
            angles = tuple(self.cable_angles_rad)
        except TypeError:
            raise DesignError(
                f"Segment.cable_angles_rad = {self.cable_angles_rad!r}: must be a sequence of "
                f"angles in rad"
            ) from None
        if len(angles) > MAX_CABLES_PER_SEGMENT:
            raise DesignError(
                f"Segment.cable_angles_rad: {len(angles)} cables, at most "
                f"{MAX_CABLES_PER_SEGMENT} per segment are allowed"
            )
        for k, a in enumerate(angles):
            check_number(f"Segment.cable_angles_rad[{k + 1}]", a, "rad", "finite")
        object.__setattr__(self, "cable_angles_rad", tuple(float(a) for a in angles))
        self.validate("Segment")

    def validate(self, where: str) -> None:
        """Check the values; ``where`` prefixes the field names in messages.

        Raises
        ------
        DesignError
            Naming the field (``<where>.<field>``), its value, its unit and what is
            allowed.
        """
        check_field(
            f"{where}.subsegments", self.subsegments, "", ">=1", "subsegments", integer=True
        )
        check_field(
            f"{where}.spring_stiffness_N_per_m",
            self.spring_stiffness_N_per_m,
            "N/m",
            ">0",
            "spring_stiffness_N_per_m",
        )
        check_field(
            f"{where}.spring_preload_N", self.spring_preload_N, "N", "finite", "spring_preload_N"
        )
        if self.disk_mass_kg is not None:
            check_field(f"{where}.disk_mass_kg", self.disk_mass_kg, "kg", ">=0", "disk_mass_kg")
        angles = self.cable_angles_rad
        if len(angles) == 0:
            raise DesignError(f"{where}.cable_angles_rad = []: a segment needs at least one cable")
        if len(angles) > MAX_CABLES_PER_SEGMENT:
            raise DesignError(
                f"{where}.cable_angles_rad: {len(angles)} cables, at most "
                f"{MAX_CABLES_PER_SEGMENT} per segment are allowed"
            )
        for k, a in enumerate(angles):
            check_field(
                f"{where}.cable_angles_rad[{k + 1}]", a, "rad", "finite", "cable_angles_rad"
            )
        m, k = duplicate_angle(angles, 2 * math.pi, DUPLICATE_ANGLE_TOL_RAD)
        if k >= 0:
            raise DesignError(
                f"{where}.cable_angles_rad: cables {m + 1} and {k + 1} share the angle "
                f"{math.degrees(angles[k]):g} deg; each cable needs its own hole"
            )
