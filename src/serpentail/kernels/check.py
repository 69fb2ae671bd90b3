"""Compiled self-check of a candidate equilibrium, in one call.

Every residual of :class:`serpentail.statics.equilibrium.Residuals`, the stability margin
and the loads.  The joint moments come from the force recursion
(:func:`.loads.loads_kernel`), not from the energy gradient the solver used; the
stability margin is the smallest eigenvalue of the Lagrangian Hessian on the tangent
space of the strongly active constraints.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import HESSIAN, evaluate_kernel, lagrangian_hessian_kernel
from .linalg import (
    constraint_normals_kernel,
    multipliers_kernel,
    reduced_hessian_margin_kernel,
)
from .loads import loads_kernel
from .results import CheckResult, FinishResult

__all__ = ["check_kernel", "finish_kernel"]


@njit(cache=True)
def check_kernel(
    q, lcmd, tensions, taut, stop_sign, reactions, hess, blocks, lengths, jac, params, strong
):
    """Residuals, stability and loads of a candidate.

    Parameters
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    tensions : ndarray (C,)
        Cable tensions [N].
    taut : ndarray (C,) of bool
    stop_sign : ndarray (2N,) of int64
    reactions : ndarray (2N,)
        Stop reaction magnitudes [N m].
    hess, blocks, lengths, jac : ndarray
        ``hess``, ``cable_hess_blocks``, ``lengths_m`` and ``jac`` of
        :func:`.energy.evaluate_kernel` at ``q`` (order 2).
    params : KernelParams
    strong : float
        Multipliers above this count as strongly active (for the stability test).

    Returns
    -------
    CheckResult
    """
    n_c, n_j = lcmd.shape[0], q.shape[0]
    lim = params.joint_limit_rad
    strong_taut = np.zeros(n_c, dtype=np.bool_)
    for c in range(n_c):
        strong_taut[c] = taut[c] and tensions[c] > strong
    strong_stops = np.zeros(n_j, dtype=np.int64)
    for j in range(n_j):
        if reactions[j] > strong:
            strong_stops[j] = stop_sign[j]
    normals = constraint_normals_kernel(jac, strong_taut, strong_stops)
    hl = lagrangian_hessian_kernel(hess, blocks, tensions)
    margin, direction = reduced_hessian_margin_kernel(hl, normals)

    view = loads_kernel(q, tensions, params)
    moments = view.moments_Nm
    res = np.zeros(6)
    for j in range(n_j):
        res[0] = max(res[0], abs(moments[j] - stop_sign[j] * reactions[j]))
        res[4] = max(res[4], -reactions[j])
        res[5] = max(res[5], abs(q[j]) - lim)
    for c in range(n_c):
        e = lengths[c] - lcmd[c]
        if taut[c]:
            res[1] = max(res[1], abs(e))
        else:
            res[2] = max(res[2], e)
        res[3] = max(res[3], -tensions[c])
    if np.isnan(np.sum(moments)) or np.isnan(np.sum(lengths)) or np.isnan(np.sum(q)):
        res[0] = np.nan
    return CheckResult(res, margin, direction, view.loads)


@njit(cache=True)
def finish_kernel(q, lcmd, taut, stop_sign, params, strong):
    """Compute a converged candidate's multipliers, then run :func:`check_kernel`.

    The tensions and stop reactions follow the rule of :func:`.linalg.multipliers_kernel`.

    Parameters
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    taut : ndarray (C,) of bool
    stop_sign : ndarray (2N,) of int64
    params : KernelParams
    strong : float
        As :func:`check_kernel`.

    Returns
    -------
    FinishResult
    """
    n_c, n_j = lcmd.shape[0], q.shape[0]
    ev = evaluate_kernel(q, params, HESSIAN)
    normals = constraint_normals_kernel(ev.jac, taut, stop_sign)
    lam, rule = multipliers_kernel(ev.grad, normals)
    tensions = np.zeros(n_c)
    reactions = np.zeros(n_j)
    r = 0
    for c in range(n_c):
        if taut[c]:
            tensions[c] = lam[r]
            r += 1
    for j in range(n_j):
        if stop_sign[j] != 0:
            reactions[j] = lam[r]
            r += 1
    chk = check_kernel(
        q,
        lcmd,
        tensions,
        taut,
        stop_sign,
        reactions,
        ev.hess,
        ev.cable_hess_blocks,
        ev.lengths_m,
        ev.jac,
        params,
        strong,
    )
    return FinishResult(
        ev.energy_J,
        ev.lengths_m,
        tensions,
        reactions,
        rule,
        chk.residuals,
        chk.margin,
        chk.direction,
        chk.loads,
    )
