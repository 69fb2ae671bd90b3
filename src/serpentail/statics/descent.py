"""The descent methods of the slow phases: SLSQP and an augmented-Lagrangian search.

Neither has to reach the equilibrium itself: each hands a point near the active set to
the active-set Newton polish (:mod:`serpentail.statics.phases`).  Both minimise the
potential ``V(q)`` [J] under ``L_c(q) <= L_cmd,c`` within the joint range, with the exact
gradients of the compiled evaluation (:func:`serpentail.statics.evaluation.evaluate`).
:mod:`scipy.optimize` is imported inside the functions, so that a solve on the fast
path never imports it.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..design.tail import TailDesign
from .evaluation import Evaluation, evaluate

__all__ = [
    "AL_INITIAL_PENALTY_N_PER_M",
    "SLSQP_MAX_ITERATIONS",
    "augmented_lagrangian",
    "slsqp_descent",
]

#: First penalty of the augmented-Lagrangian fallback [N/m]: a cable then acts like a
#: spring of this stiffness, comparable to the tail's own springs.
AL_INITIAL_PENALTY_N_PER_M = 1e4
#: Iteration limit of one SLSQP descent (the fallback when the Newton iteration from the
#: start fails, e.g. long tails that sag onto many stops).  SLSQP only has to hand a point
#: near the active set to the Newton polish; on tails of 2 x 40 subsegments it needs
#: 200 to 310 iterations (tests/test_extreme.py), and with the compiled evaluation an
#: iteration costs well under a millisecond there.
SLSQP_MAX_ITERATIONS = 500


def slsqp_descent(
    design: TailDesign, lcmd: np.ndarray, q0: np.ndarray, maxiter: int = SLSQP_MAX_ITERATIONS
) -> tuple[np.ndarray, int, str]:
    """Run SLSQP with exact gradients from ``q0`` (clipped into the joint range).

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    q0 : ndarray (2N,)
        Start [rad].
    maxiter : int
        Iteration limit.

    Returns
    -------
    q : ndarray (2N,)
        End point [rad].
    nit : int
        Iterations used.
    message : str
        SLSQP's own word on how it stopped.
    """
    from scipy.optimize import minimize

    lim = design.joint_limit_rad
    cache: dict[bytes, Evaluation] = {}

    def ev_at(q):
        key = q.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = evaluate(design, q, order=1)
        return cache[key]

    def fun(q):
        e = ev_at(q)
        return e.energy_J, e.grad

    constraints = [
        {
            "type": "ineq",
            "fun": lambda q: lcmd - ev_at(q).lengths_m,
            "jac": lambda q: -ev_at(q).jac,
        }
    ]
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Values in x were outside bounds")
        res = minimize(
            fun,
            np.clip(q0, -lim, lim),
            jac=True,
            method="SLSQP",
            bounds=[(-lim, lim)] * len(q0),
            constraints=constraints,
            options={"ftol": 1e-14, "maxiter": maxiter},
        )
    return np.asarray(res.x, dtype=float), int(res.nit), str(res.message)


def augmented_lagrangian(
    design: TailDesign, lcmd: np.ndarray, q0: np.ndarray, max_outer: int = 40
) -> tuple[np.ndarray, int]:
    """Run a bound-constrained augmented-Lagrangian descent (L-BFGS-B inner solves).

    Slower than SLSQP but it does not stall on bad active-set guesses; it hands a point
    near the solution to the active-set Newton polish.  The penalty starts at
    :data:`AL_INITIAL_PENALTY_N_PER_M` and grows tenfold whenever the constraint
    violation falls by less than a factor of four.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    q0 : ndarray (2N,)
        Start [rad].
    max_outer : int
        Multiplier updates at most.

    Returns
    -------
    q : ndarray (2N,)
        End point [rad].
    nit : int
        L-BFGS-B iterations, summed over the inner solves.
    """
    from scipy.optimize import minimize

    lim = design.joint_limit_rad
    lam = np.zeros(len(lcmd))
    rho = AL_INITIAL_PENALTY_N_PER_M
    q = np.clip(q0, -lim, lim)
    violation_prev = np.inf
    nit = 0

    def fun(x):
        ev = evaluate(design, x, order=1)
        shifted = np.maximum(0.0, lam + rho * (ev.lengths_m - lcmd))
        phi = ev.energy_J + (np.sum(shifted**2) - np.sum(lam**2)) / (2 * rho)
        return phi, ev.grad + ev.jac.T @ shifted

    for _ in range(max_outer):
        res = minimize(
            fun,
            q,
            jac=True,
            method="L-BFGS-B",
            bounds=[(-lim, lim)] * len(q),
            options={"maxiter": 2000, "gtol": 1e-11, "ftol": 1e-15},
        )
        q = res.x
        nit += int(res.nit)
        c = evaluate(design, q, order=1).lengths_m - lcmd
        lam = np.maximum(0.0, lam + rho * c)
        violation = float(np.max(np.maximum(c, -lam / rho)))
        if violation < 1e-9:
            break
        if violation > 0.25 * violation_prev:
            rho *= 10.0
        violation_prev = violation
    return q, nit
