"""MuJoCo export of a tail, and MuJoCo as an independent check of serpentail's statics.

:func:`to_mjcf` builds the MJCF text and needs nothing beyond serpentail.  Everything else
needs MuJoCo, the optional extra ``pip install 'serpentail[mujoco]'``; it is imported
only when used.  See ``docs/mujoco.md``.

Quick start::

    import serpentail as st
    from serpentail import mujoco as stmj

    design = st.TailDesign.paper()
    lengths = st.cable_lengths(design, st.uniform_bend(design, [10, 10], [0, 0]))
    xml = stmj.to_mjcf(design, lengths)          # the tail as MJCF text
    model, data = stmj.load_model(design, lengths)  # compiled MuJoCo model
    eq = stmj.settle(design, lengths)            # MuJoCo's equilibrium (StaticEquilibrium)
    prof = stmj.named_profile(design, "sine", st.straight_cable_lengths(design), lengths)
    traj = stmj.simulate(design, prof)           # dynamics: loads on the robot in time
"""

from ._import import MujocoNotInstalledError
from .free_mount import FreeMount
from .mjcf import (
    BodyInertias,
    SimulationOptions,
    body_inertias,
    cable_tendon_name,
    disk_body_name,
    hole_site_name,
    joint_body_name,
    spring_anchor_local_m,
    spring_name,
    spring_rest_lengths_m,
    to_mjcf,
)
from .model import (
    ConstraintForces,
    TailIndex,
    balance_residual,
    base_wrench,
    constraint_forces,
    load_model,
    set_cable_lengths,
    tail_index,
    tendon_jacobian,
)
from .profiles import PROFILES, CommandProfile, as_profile, named_profile
from .settling import MUJOCO_TOLERANCES, SettleOptions, settle, settling_options
from .simulate import dynamics_options, simulate
from .trajectory import Trajectory

__all__ = [
    "BodyInertias",
    "CommandProfile",
    "ConstraintForces",
    "FreeMount",
    "MUJOCO_TOLERANCES",
    "MujocoNotInstalledError",
    "PROFILES",
    "SettleOptions",
    "SimulationOptions",
    "TailIndex",
    "Trajectory",
    "as_profile",
    "balance_residual",
    "base_wrench",
    "body_inertias",
    "cable_tendon_name",
    "constraint_forces",
    "disk_body_name",
    "dynamics_options",
    "hole_site_name",
    "joint_body_name",
    "load_model",
    "named_profile",
    "set_cable_lengths",
    "settle",
    "settling_options",
    "simulate",
    "spring_anchor_local_m",
    "spring_name",
    "spring_rest_lengths_m",
    "tail_index",
    "tendon_jacobian",
    "to_mjcf",
]
