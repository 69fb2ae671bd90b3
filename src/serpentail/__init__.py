"""serpentail: kinematics and exact statics of cable-driven serpentine robotic tails.

Quick start::

    import serpentail as st
    design = st.TailDesign.paper()
    q = st.uniform_bend(design, beta_deg=[10, 10], gamma_deg=[0, 0])
    eq = st.solve_statics(design, st.cable_lengths(design, q))
    print(eq.beta_deg, eq.tensions_N, eq.stable)

Conventions (frames, signs, numbering, and the readings of the paper) are in
``docs/model.md``; the layers of the package and the rule that ties them in
``docs/architecture.md``.

The public names are loaded on first use (PEP 562, as scikit-image does), so that
``import serpentail`` and ``serpentail --help`` do not pay for numba, scipy.optimize or
matplotlib.  ``dir(serpentail)`` and ``from serpentail import *`` list them all.
"""

from __future__ import annotations

import importlib
import sys
import types

from ._version import __version__ as __version__

#: Each public name and the module that defines it.
_SOURCES = {
    "CommandError": "errors",
    "ConvergenceError": "errors",
    "DesignError": "errors",
    "InfeasibleCommandError": "errors",
    "SerpentailError": "errors",
    "SingularSystemError": "errors",
    "SolverError": "errors",
    "UnstableEquilibriumError": "errors",
    "Segment": "design",
    "TailDesign": "design",
    "TailPose": "model.kinematics",
    "forward_kinematics": "model.kinematics",
    "join_angles": "model.kinematics",
    "split_angles": "model.kinematics",
    "cable_jacobian": "model.cables",
    "cable_lengths": "model.cables",
    "check_cable_lengths": "model.cables",
    "straight_cable_lengths": "model.cables",
    "base_wrench": "model.loads",
    "joint_moments": "model.loads",
    "potential_energy": "model.potential",
    "KinematicSolution": "model.kinematic_model",
    "solve_kinematic": "model.kinematic_model",
    "uniform_bend": "model.kinematic_model",
    "uniform_bend_rad": "model.kinematic_model",
    "Residuals": "statics.equilibrium",
    "StaticEquilibrium": "statics.equilibrium",
    "Tolerances": "statics.equilibrium",
    "Infeasibility": "statics.feasibility",
    "check_feasibility": "statics.feasibility",
    "solve_statics_paper": "statics.paper_method",
    "require_success": "statics.solver",
    "solve_statics": "statics.solver",
    "SweepResult": "sweep",
    "sweep": "sweep",
    "STUDY_NAMES": "studies",
    "Study": "studies",
    "paper_study": "studies",
    "run_study": "studies",
    "WorkspaceResult": "inverse.workspace",
    "workspace": "inverse.workspace",
    "InversePathResult": "inverse",
    "InverseResult": "inverse",
    "solve_inverse": "inverse",
    "solve_inverse_path": "inverse",
}

__all__ = sorted(_SOURCES)


def __getattr__(name: str):
    """Import the module that defines a public name on first use, and keep the name."""
    try:
        source = _SOURCES[name]
    except KeyError:
        raise AttributeError(f"module 'serpentail' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f"{__name__}.{source}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """List the public names and the loaded submodules."""
    return sorted(set(globals()) | set(__all__))


class _Package(types.ModuleType):
    """The package module: keeps ``serpentail.sweep`` the function.

    ``serpentail.sweep`` is both a submodule and the public function defined in it.
    Python binds a submodule to its package's attribute when it first imports it; that
    rebinding is turned back into the function, as ``from .sweep import sweep`` in an
    eager ``__init__`` always gave.  ``from serpentail.sweep import SweepResult`` is
    unaffected.
    """

    def __setattr__(self, name: str, value) -> None:
        if name == "sweep" and isinstance(value, types.ModuleType):
            value = value.sweep
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
