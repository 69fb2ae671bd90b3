"""Total potential energy of the tail: gravity plus springs (batched numpy).

This is the energy view of the statics: equilibria are the KKT points of
``min V(q)`` subject to ``L_c(q) <= L_c,cmd`` and ``|q| <= limit`` (docs/model.md,
"The statics, as solved").  The compiled counterpart with exact
derivatives is :mod:`serpentail.statics.evaluation`.
"""

from __future__ import annotations

import numpy as np

from ..design.tail import TailDesign
from .gravity import gravity_energy
from .kinematics import forward_kinematics
from .springs import spring_energy

__all__ = ["potential_energy"]


def potential_energy(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """Gravity plus spring potential, ``(...)`` [J], batched over ``q`` ``(..., 2N)``."""
    pose = forward_kinematics(design, q)
    return gravity_energy(design, pose) + spring_energy(design, q)
