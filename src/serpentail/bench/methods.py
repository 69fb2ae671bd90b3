"""The methods the benchmark compares, each as a call on one :class:`~.cases.Case`.

serpentail cold (:func:`cold_solve`, ``solve_statics`` from its default start), warm
(:func:`warm_solve`, from the previous step's result), the naive SLSQP-FD baseline
(:func:`baseline_solve`, :func:`serpentail.bench.baseline.solve_slsqp_fd`) and MuJoCo
settling (:func:`settle_case`, :func:`serpentail.mujoco.settle`; ``mujoco`` is imported
on the first call, and :func:`mujoco_missing` tells whether it can be).
"""

from __future__ import annotations

import importlib

from ..statics.solver import solve_statics
from .baseline import BaselineResult, solve_slsqp_fd
from .cases import Case

__all__ = [
    "MUJOCO_SKIP_MESSAGE",
    "cold_solve",
    "warm_solve",
    "baseline_solve",
    "settle_case",
    "mujoco_missing",
]

#: The line printed instead of the MuJoCo results when MuJoCo cannot be imported.
MUJOCO_SKIP_MESSAGE = "MuJoCo: skipped (mujoco not installed; pip install 'serpentail[mujoco]')"


def cold_solve(case: Case):
    """Solve ``case`` with :func:`serpentail.solve_statics` from its default start.

    Parameters
    ----------
    case : Case
        The problem.

    Returns
    -------
    StaticEquilibrium
    """
    return solve_statics(case.design, case.lengths_m)


def warm_solve(item: tuple):
    """Solve with :func:`serpentail.solve_statics`, warm-started from a previous result.

    Parameters
    ----------
    item : (TailDesign, ndarray (C,), StaticEquilibrium)
        The design, its commanded lengths [m] and the previous step's result.

    Returns
    -------
    StaticEquilibrium
    """
    design, lengths, previous = item
    return solve_statics(design, lengths, initial=previous)


def baseline_solve(case: Case) -> BaselineResult:
    """Solve ``case`` with the SLSQP-FD baseline (:func:`.baseline.solve_slsqp_fd`).

    Parameters
    ----------
    case : Case
        The problem.

    Returns
    -------
    BaselineResult
    """
    return solve_slsqp_fd(case.design, case.lengths_m)


def settle_case(case: Case):
    """Settle ``case`` in MuJoCo (:func:`serpentail.mujoco.settle`).

    Parameters
    ----------
    case : Case
        The problem.

    Returns
    -------
    object
        The settled state, with ``q``, ``tensions_N`` and ``success``.
    """
    from ..mujoco import settle

    return settle(case.design, case.lengths_m)


def mujoco_missing() -> str | None:
    """Tell whether ``import mujoco`` works.

    Returns
    -------
    str or None
        None when it works, else why it does not (one line).
    """
    try:
        importlib.import_module("mujoco")
    except ImportError as exc:
        return f"{type(exc).__name__}: {exc}"
    return None
