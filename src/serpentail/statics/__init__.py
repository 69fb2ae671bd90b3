"""Exact statics: the solver, its result object, and the check every result passes.

:func:`solve_statics` (the unilateral statics), :func:`solve_statics_paper` (the
paper's Sec. 4.2 procedure), :func:`check_feasibility`, and the result types
:class:`StaticEquilibrium`, :class:`Residuals` and :class:`Tolerances`.
"""

from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .feasibility import Infeasibility, check_feasibility
from .paper_method import solve_statics_paper
from .solver import require_success, solve_statics

__all__ = [
    "Infeasibility",
    "Residuals",
    "StaticEquilibrium",
    "Tolerances",
    "check_feasibility",
    "require_success",
    "solve_statics",
    "solve_statics_paper",
]
