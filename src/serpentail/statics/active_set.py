"""Active-set Newton method on the KKT equations of the statics.

For a guessed set of taut cables and joints on stops, Newton's method solves the
equality-constrained stationarity conditions with the exact Hessian, inside the joint
range; a primal-dual loop around it releases constraints whose multiplier has the wrong
sign and adds cables that end up too long, until every complementarity condition holds.
The iteration itself is compiled (:mod:`serpentail.kernels.newton`); this module is its
Python face, and :func:`build_equilibrium` turns a converged :class:`Candidate` into a
verified result (the compiled self-check).

:class:`Candidate`, :func:`solve_active_set`, :func:`active_set_guesses` and
:func:`build_equilibrium` are internal but stable API of the statics layer (the solver's
phases and the tests use them).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..kernels.check import finish_kernel
from ..kernels.newton import active_set_kernel, guess_active_set_kernel
from .equilibrium import StaticEquilibrium, Tolerances
from .kkt import TENSION_RULES
from .verification import equilibrium_from_check

__all__ = ["Candidate", "active_set_guesses", "build_equilibrium", "solve_active_set"]

#: A cable within this of its commanded length starts out taut [m].
ACTIVE_LENGTH_M = 1e-7
#: A joint within this of its limit starts out on the stop [rad].
ACTIVE_LIMIT_RAD = 1e-7


@dataclass
class Candidate:
    """A configuration and the active set the solver holds it at.

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    active : ndarray (C,) of bool
        Cables held taut.
    stop_sign : ndarray (2N,) of int
        +1 / -1 for joints on their upper / lower stop, else 0.
    nit : int
        Iterations spent reaching it.
    note : str
        How it was found (the message of its result, e.g. ``"converged (SLSQP)"``).
    """

    q: np.ndarray
    active: np.ndarray
    stop_sign: np.ndarray
    nit: int
    note: str = ""


def default_max_changes(n_cables: int, n_joints: int) -> int:
    """Return the active-set changes allowed by default, ``4 (C + 2N)``."""
    return 4 * (n_cables + n_joints)


def solve_active_set(
    design: TailDesign,
    lcmd: np.ndarray,
    q: np.ndarray,
    active: np.ndarray,
    stop_sign: np.ndarray,
    tol: Tolerances,
    max_changes: int | None = None,
) -> Candidate | None:
    """Primal-dual active-set Newton from ``q`` and a guessed active set.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded lengths [m].
    q : ndarray (2N,)
        Start [rad].
    active : ndarray (C,) of bool
        Cables assumed taut.
    stop_sign : ndarray (2N,) of int
        +1 / -1 for joints assumed on their upper / lower stop, else 0.
    tol : Tolerances
    max_changes : int, optional
        Active-set changes allowed (default ``4 (C + 2N)``).

    Returns
    -------
    Candidate or None
        None when Newton fails or the active set cycles.
    """
    max_changes = max_changes or default_max_changes(len(lcmd), len(q))
    q_out, act, stops, ok, nit = active_set_kernel(
        np.ascontiguousarray(q, dtype=float),
        np.asarray(active, dtype=np.bool_).copy(),
        np.asarray(stop_sign, dtype=np.int64).copy(),
        np.ascontiguousarray(lcmd, dtype=float),
        kernel_params(design),
        tol.equilibrium_Nm,
        tol.length_m,
        tol.multiplier,
        tol.limit_rad,
        int(max_changes),
    )
    return Candidate(q_out, act, stops, int(nit)) if ok else None


def active_set_guesses(
    design: TailDesign, lcmd: np.ndarray, q: np.ndarray, *, pruned_first: bool = False
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Yield the active sets to try from a point.

    The near-active constraints, and those of them that carry load (a non-negative
    least-squares support is minimal, which prunes redundant near-active cables); the
    pruned set first with ``pruned_first``.

    Near-active: cables within :data:`ACTIVE_LENGTH_M` of their command, joints within
    :data:`ACTIVE_LIMIT_RAD` of a stop.
    """
    q = np.ascontiguousarray(q, dtype=float)
    lcmd = np.ascontiguousarray(lcmd, dtype=float)
    params = kernel_params(design)
    order = (True, False) if pruned_first else (False, True)
    tried = []
    for prune in order:
        active, stop_sign = guess_active_set_kernel(
            q, lcmd, params, ACTIVE_LENGTH_M, ACTIVE_LIMIT_RAD, prune
        )
        if any(np.array_equal(active, a) and np.array_equal(stop_sign, s) for a, s in tried):
            continue
        tried.append((active, stop_sign))
        yield active, stop_sign


def build_equilibrium(
    design: TailDesign,
    lcmd: np.ndarray,
    cand: Candidate,
    tol: Tolerances,
    nit: int,
    note: str,
) -> tuple[StaticEquilibrium, np.ndarray]:
    """Return the verified result of a candidate, and its least-curvature direction.

    Tensions and stop reactions come from the KKT multipliers of the candidate's active
    set, then the self-check (:func:`serpentail.kernels.check.finish_kernel`, the compiled
    :func:`serpentail.statics.verification.verify`) decides ``success``.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    cand : Candidate
        Configuration and active set.
    tol : Tolerances
    nit : int
        Iterations reported in the result.
    note : str
        Message of the result when every check passes.

    Returns
    -------
    result : StaticEquilibrium
        Stability is reported, not required.
    direction : ndarray (2N,)
        Direction of least curvature on the tangent space of the strongly active
        constraints (unscaled), for a step off a saddle.
    """
    energy, lengths, tensions, reactions, rule, res, margin, direction, loads = finish_kernel(
        np.ascontiguousarray(cand.q, dtype=float),
        np.ascontiguousarray(lcmd, dtype=float),
        np.asarray(cand.active, dtype=np.bool_),
        np.asarray(cand.stop_sign, dtype=np.int64),
        kernel_params(design),
        tol.strong_multiplier,
    )
    result = equilibrium_from_check(
        design,
        lcmd,
        cand.q,
        lengths,
        energy,
        tensions,
        cand.active,
        cand.stop_sign,
        reactions,
        res,
        margin,
        loads,
        tol,
        nit=nit,
        note=note,
        tension_rule=TENSION_RULES[int(rule)],
    )
    return result, direction
