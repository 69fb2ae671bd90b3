"""The physical parameters that dynamics need and the paper does not give.

A design file may carry them in an optional ``[dynamics]`` table (units in every key,
see :data:`DYNAMICS_KEYS`); :func:`serpentail.mujoco.simulate` uses them, statics never.
Each has a default with its reason (``docs/dynamics.md``, "Assumptions").
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import DesignError
from .vocabulary import check_number

__all__ = [
    "DEFAULT_CABLE_TIME_CONSTANT_S",
    "DEFAULT_JOINT_DAMPING_NMS_PER_RAD",
    "DYNAMICS_KEYS",
    "DynamicsKey",
    "DynamicsParameters",
]

#: Default viscous damping of every joint [N m s/rad]: the paper gives none.  This much
#: brings the paper's tail to rest within about a second after a move (its slowest mode
#: has a time constant of a fraction of a second), while a 1 Hz swing loses little to it;
#: explicit Euler stays stable for ``damping * dt / joint inertia`` well below 2 even on
#: the light tip of a 2 x 12 tail.
DEFAULT_JOINT_DAMPING_NMS_PER_RAD = 0.005
#: Default time constant of the cable limits and joint stops (MuJoCo ``solref``) [s].
#: The stiffest setting (two time steps) makes cables that go slack and taut chatter on
#: the light distal disks, which flings the tail about and breaks the conservation of
#: angular momentum; at 10 ms a taut cable of the paper's tail stretches by about
#: 0.1 um per N, and a 5 s ramp still ends within 0.01 deg of the exact statics.
DEFAULT_CABLE_TIME_CONSTANT_S = 0.01


@dataclass(frozen=True)
class DynamicsKey:
    """One key of the ``[dynamics]`` table: file name, unit, rule, field, factor to SI."""

    key: str
    unit: str
    rule: str
    attr: str
    factor: float
    comment: str


#: The keys of the ``[dynamics]`` table, in the order the writer writes them.
DYNAMICS_KEYS: tuple[DynamicsKey, ...] = (
    DynamicsKey(
        "timestep_ms", "ms", ">0", "timestep_s", 1e-3, "MuJoCo time step (default: automatic)"
    ),
    DynamicsKey(
        "joint_damping_Nms_per_rad",
        "N m s/rad",
        ">=0",
        "joint_damping_Nms_per_rad",
        1.0,
        "viscous damping of every joint",
    ),
    DynamicsKey(
        "joint_friction_Nm", "N m", ">=0", "joint_friction_Nm", 1.0, "dry friction of every joint"
    ),
    DynamicsKey(
        "cable_time_constant_ms",
        "ms",
        ">0",
        "cable_time_constant_s",
        1e-3,
        "softness of the cable limits and stops",
    ),
    DynamicsKey(
        "cable_impedance", "", "(0,1)", "cable_impedance", 1.0, "MuJoCo solimp of the limits"
    ),
    DynamicsKey(
        "disk_inertia_radius_mm",
        "mm",
        ">0",
        "disk_inertia_radius_m",
        1e-3,
        "disks are thin uniform disks of this radius (default: hole radius)",
    ),
)


#: Fields whose None means "the default by rule" (see the attributes).
_OPTIONAL = ("timestep_s", "cable_time_constant_s", "disk_inertia_radius_m")


@dataclass(frozen=True)
class DynamicsParameters:
    """Parameters of the tail's dynamics (SI), the ``[dynamics]`` table of a design file.

    Attributes
    ----------
    timestep_s : float or None
        MuJoCo time step [s].  None: automatic, 1 ms (the default output sample) or the
        largest 1 ms / n that resolves the tail's fastest spring mode
        (:func:`serpentail.mujoco.dynamics_options`).
    joint_damping_Nms_per_rad : float
        Viscous damping of every beta and gamma joint [N m s/rad]; default
        :data:`DEFAULT_JOINT_DAMPING_NMS_PER_RAD`.
    joint_friction_Nm : float
        Dry (Coulomb) friction of every joint [N m] (MuJoCo ``frictionloss``).  0: the
        statics are frictionless, and friction would make the rest state depend on the
        path.
    cable_time_constant_s : float or None
        Time constant of the cable limits and joint stops (MuJoCo ``solref``) [s];
        default :data:`DEFAULT_CABLE_TIME_CONSTANT_S`.  None: twice the time step, the
        stiffest MuJoCo allows.
    cable_impedance : float
        MuJoCo ``solimp`` impedance of the same constraints, in (0, 1); 0.9999, the
        hardest MuJoCo allows: a taut cable stretches by about 1e-7 m.
    disk_inertia_radius_m : float or None
        The disks' inertias are those of thin uniform disks of this radius [m].  None: the
        hole radius, as in the MuJoCo export (the paper gives no inertias).
    """

    timestep_s: float | None = None
    joint_damping_Nms_per_rad: float = DEFAULT_JOINT_DAMPING_NMS_PER_RAD
    joint_friction_Nm: float = 0.0
    cable_time_constant_s: float | None = DEFAULT_CABLE_TIME_CONSTANT_S
    cable_impedance: float = 0.9999
    disk_inertia_radius_m: float | None = None

    def __post_init__(self) -> None:
        for k in DYNAMICS_KEYS:
            value = getattr(self, k.attr)
            if value is None and k.attr in _OPTIONAL:
                continue
            if k.rule == "(0,1)":
                check_number(f"DynamicsParameters.{k.attr}", value, "", "finite")
                if not 0 < value < 1:
                    raise DesignError(
                        f"DynamicsParameters.{k.attr} = {value!r}: must lie strictly between "
                        f"0 and 1 (MuJoCo clamps it to at most 0.9999)"
                    )
                continue
            check_number(f"DynamicsParameters.{k.attr}", value, "", k.rule)

    def to_dict(self) -> dict:
        """Return the parameters as the file's keys and units (None for a default by rule)."""
        out = {}
        for k in DYNAMICS_KEYS:
            value = getattr(self, k.attr)
            out[k.key] = None if value is None else float(value) / k.factor
        return out
