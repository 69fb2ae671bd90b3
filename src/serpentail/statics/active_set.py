"""Active-set Newton method on the KKT equations of the statics.

For a guessed set of taut cables and joints on stops, Newton's method solves the
equality-constrained stationarity conditions with the exact Hessian, inside the joint
range; a primal-dual loop around it releases constraints whose multiplier has the wrong
sign and adds cables that end up too long, until every complementarity condition holds.
The iteration itself is compiled (:mod:`serpentail.kernels.newton`); this module is its
Python face.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..kernels.newton import active_set_kernel, guess_active_set_kernel
from .equilibrium import Tolerances

__all__ = ["Candidate", "active_set_guesses", "solve_active_set"]

#: A cable within this of its commanded length starts out taut [m].
ACTIVE_LENGTH_M = 1e-7
#: A joint within this of its limit starts out on the stop [rad].
ACTIVE_LIMIT_RAD = 1e-7


@dataclass
class Candidate:
    q: np.ndarray
    active: np.ndarray
    stop_sign: np.ndarray
    nit: int
    note: str = ""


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
    max_changes = max_changes or 4 * (len(lcmd) + len(q))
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
    """Active sets to try from a point: the near-active constraints, and those of them
    that carry load (a non-negative least-squares support is minimal, which prunes
    redundant near-active cables); the pruned set first with ``pruned_first``.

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
