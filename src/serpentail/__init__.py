"""serpentail: kinematics and exact statics of cable-driven serpentine robotic tails.

Quick start::

    import serpentail as st
    design = st.TailDesign.paper()
    q = st.uniform_bend(design, beta_deg=[10, 10], gamma_deg=[0, 0])
    eq = st.solve_statics(design, st.cable_lengths(design, q))
    print(eq.beta_deg, eq.tensions_N, eq.stable)

Conventions (frames, signs, numbering, and the readings of the paper) are in
``docs/model.md``.
"""

from .cables import (
    cable_jacobian,
    cable_lengths,
    check_cable_lengths,
    straight_cable_lengths,
)
from .design import Segment, TailDesign
from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .errors import (
    CommandError,
    ConvergenceError,
    DesignError,
    InfeasibleCommandError,
    SerpentailError,
    SingularSystemError,
    SolverError,
    UnstableEquilibriumError,
)
from .feasibility import Infeasibility, check_feasibility
from .kinematic_model import KinematicSolution, solve_kinematic, uniform_bend, uniform_bend_rad
from .kinematics import TailPose, forward_kinematics, join_angles, split_angles
from .loads import base_wrench, joint_moments
from .paper_method import solve_statics_paper
from .potential import potential_energy
from .statics import require_success, solve_statics
from .studies import STUDY_NAMES, Study, paper_study, run_study
from .sweep import SweepResult, sweep

__version__ = "0.1.0"

__all__ = [
    "CommandError",
    "ConvergenceError",
    "DesignError",
    "InfeasibleCommandError",
    "Infeasibility",
    "KinematicSolution",
    "Residuals",
    "Segment",
    "SerpentailError",
    "SingularSystemError",
    "SolverError",
    "STUDY_NAMES",
    "StaticEquilibrium",
    "Study",
    "SweepResult",
    "TailDesign",
    "TailPose",
    "Tolerances",
    "UnstableEquilibriumError",
    "base_wrench",
    "cable_jacobian",
    "cable_lengths",
    "check_cable_lengths",
    "check_feasibility",
    "forward_kinematics",
    "join_angles",
    "joint_moments",
    "potential_energy",
    "paper_study",
    "require_success",
    "run_study",
    "solve_kinematic",
    "solve_statics",
    "solve_statics_paper",
    "split_angles",
    "straight_cable_lengths",
    "sweep",
    "uniform_bend",
    "uniform_bend_rad",
]
