"""The paper's tail: Table 3 of Rone and Ben-Tzvi, in SI, written once.

:meth:`TailDesign.paper() <serpentail.design.tail.TailDesign.paper>` builds the design
from these values; ``designs/paper.toml`` is the same tail as a file (in mm, g and deg),
and tests/test_design_toml.py checks that the two agree.  Where the paper leaves room for
a reading (the hole angles, the COM offsets, the unit of ``k_sp``), docs/model.md,
"Readings of the paper", gives the one chosen.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

__all__ = ["PAPER_FIELDS", "PAPER_SEGMENTS"]


def _deg(*angles: float) -> tuple[float, ...]:
    """Convert hole angles from deg to rad."""
    return tuple(math.radians(a) for a in angles)


#: The keyword arguments of each :class:`~serpentail.design.segment.Segment`, base to
#: tip: three subsegments each, the cables of segment 2 at the hole angles of Eq. 4.
PAPER_SEGMENTS: tuple[Mapping[str, object], ...] = (
    MappingProxyType(
        {
            "subsegments": 3,
            "cable_angles_rad": _deg(0.0, 120.0, 240.0),
            "spring_stiffness_N_per_m": 7500.0,
            "spring_preload_N": 0.0,
        }
    ),
    MappingProxyType(
        {
            "subsegments": 3,
            "cable_angles_rad": _deg(180.0, 300.0, 60.0),
            "spring_stiffness_N_per_m": 2500.0,
            "spring_preload_N": 0.0,
        }
    ),
)

#: The keyword arguments of :class:`~serpentail.design.tail.TailDesign` but ``segments``
#: (SI units: m, kg, rad, m/s^2).
PAPER_FIELDS: Mapping[str, object] = MappingProxyType(
    {
        "name": "Rone & Ben-Tzvi two-segment tail",
        "disk_to_joint_m": 0.040,
        "joint_to_disk_m": 0.040,
        "hole_radius_m": 0.034,
        "spring_radius_m": 0.00594,
        "spring_joint_offset_m": 0.00577,
        "spring_disk_offset_m": 0.00477,
        "spring_rest_length_m": 0.0254,
        "disk_mass_kg": 0.0583,
        "tip_disk_mass_kg": 0.04435,
        "joint_center_mass_kg": 0.01091,
        "disk_com_offset_m": 0.0,
        "tip_com_offset_m": 0.00845,
        "joint_limit_rad": math.radians(35.0),
        "gravity_m_s2": 9.81,
    }
)
