"""Compiled step of the continuation behind the solver's fallback.

:func:`continuation_step_kernel` is the primal-dual active-set loop of
:func:`.newton.active_set_kernel` with a cap on each Newton solve's iterations, for
:mod:`serpentail.statics.continuation` (a warm step from the previous point of the path
either converges in a few iterations or is halved).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import GRADIENT, evaluate_kernel
from .newton import (
    NEWTON_FAILED,
    NEWTON_HIT,
    SET_CHANGED,
    SET_DONE,
    active_set_decision,
    newton_kernel,
)
from .results import ActiveSetResult

__all__ = ["continuation_step_kernel"]


@njit(cache=True)
def _stop_to_release(q, active, stop_sign, lcmd, params):
    """Return the joint on a stop that the longest taut cable pulls off it, or -1.

    When Newton fails on an active set, a taut cable may be too long with only joints
    on stops able to shorten it (its normal has no component on the free joints): the
    joint whose leaving its stop shortens that cable fastest is released.
    """
    ev = evaluate_kernel(q, params, GRADIENT)
    c_worst, excess = -1, 0.0
    for c in range(lcmd.shape[0]):
        if active[c] and ev.lengths_m[c] - lcmd[c] > excess:
            excess, c_worst = ev.lengths_m[c] - lcmd[c], c
    if c_worst < 0:
        return -1
    joint, best = -1, 0.0
    for j in range(q.shape[0]):
        if stop_sign[j] != 0:
            rate = ev.jac[c_worst, j] * stop_sign[j]  # lengthening rate towards the stop
            if rate > best:
                best, joint = rate, j
    return joint


@njit(cache=True)
def continuation_step_kernel(
    q,
    active_in,
    stop_in,
    lcmd,
    params,
    tol_eq,
    tol_len,
    tol_mult,
    tol_limit,
    max_changes,
    max_newton,
    max_total,
):
    """Run the primal-dual active-set loop of one continuation step.

    :func:`serpentail.kernels.newton.active_set_kernel` with one more rule (a Newton
    failure with a taut cable too long releases the stop that cable pulls a joint off,
    :func:`_stop_to_release`, the event "a joint leaves a stop" when only that joint
    can shorten the cable) and with caps on the iterations of
    each Newton solve (``max_newton``) and of the whole loop (``max_total``): a warm
    step converges in a few, and a step that does not is cheaper to halve than to
    pursue.

    Parameters
    ----------
    q : ndarray (2N,)
        Start [rad].
    active_in : ndarray (C,) of bool
        Cables assumed taut.
    stop_in : ndarray (2N,) of int64
        +1 / -1 for joints assumed on their upper / lower stop, else 0.
    lcmd : ndarray (C,)
        Commanded lengths [m].
    params : KernelParams
    tol_eq, tol_len, tol_mult, tol_limit : float
        The acceptance thresholds of :class:`serpentail.Tolerances` [N m, m, -, rad].
    max_changes : int
        Active-set changes allowed.
    max_newton : int
        Iterations of each Newton solve at most.
    max_total : int
        Newton iterations of the whole loop at most (then it fails).

    Returns
    -------
    ActiveSetResult
    """
    active = active_in.copy()
    stop_sign = stop_in.copy()
    n_c, n_j = lcmd.shape[0], q.shape[0]
    nit = 0
    n_changes = 0
    seen = np.zeros((max_changes + 2, n_c + n_j), dtype=np.int64)
    n_seen = 0
    while n_changes <= max_changes:
        nr = newton_kernel(q, active, stop_sign, lcmd, params, tol_eq, tol_len, max_newton)
        nit += nr.nit
        if nit > max_total:
            return ActiveSetResult(nr.q, active, stop_sign, False, nit)
        if nr.status == NEWTON_FAILED:
            joint = _stop_to_release(nr.q, active, stop_sign, lcmd, params)
            if joint < 0:
                return ActiveSetResult(nr.q, active, stop_sign, False, nit)
            stop_sign[joint] = 0  # a taut cable pulls this joint off its stop
            n_changes += 1
            continue
        q = nr.q
        if nr.status == NEWTON_HIT:
            stop_sign[nr.joint] = 1 if q[nr.joint] > 0 else -1
            n_changes += 1
            continue
        decision, n_seen = active_set_decision(
            q, active, stop_sign, lcmd, params, seen, n_seen, tol_eq, tol_len, tol_mult, tol_limit
        )
        if decision == SET_CHANGED:
            n_changes += 1
            continue
        return ActiveSetResult(q, active, stop_sign, decision == SET_DONE, nit)
    return ActiveSetResult(q, active, stop_sign, False, nit)
