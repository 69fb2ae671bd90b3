"""Compiled self-check of a candidate equilibrium: every residual of
:class:`serpentail.statics.equilibrium.Residuals`, the stability margin and the loads, in one call.

The joint moments come from the force recursion (:func:`.loads.loads_kernel`), not from
the energy gradient the solver used; the stability margin is the smallest eigenvalue of
the Lagrangian Hessian on the tangent space of the strongly active constraints.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import evaluate_kernel, lagrangian_hessian_kernel
from .linalg import (
    constraint_normals_kernel,
    multipliers_kernel,
    reduced_hessian_margin_kernel,
)
from .loads import loads_kernel

__all__ = ["check_kernel", "finish_kernel"]


@njit(cache=True)
def check_kernel(
    q, lcmd, tensions, taut, stop_sign, reactions, hess, blocks, lengths, jac, params, strong
):
    """Residuals, stability and loads of a candidate.

    Parameters
    ----------
    q : ndarray (2N,)
    lcmd : ndarray (C,)
    tensions : ndarray (C,)
    taut : ndarray (C,) of bool
    stop_sign : ndarray (2N,) of int64
    reactions : ndarray (2N,)
        Stop reaction magnitudes [N m].
    hess, blocks, lengths, jac : ndarray
        :func:`.energy.evaluate_kernel` at ``q`` (order 2).
    params : KernelParams
    strong : float
        Multipliers above this count as strongly active (for the stability test).

    Returns
    -------
    residuals : ndarray (6,)
        equilibrium [N m], length error [m], slack violation [m], negative tension [N],
        negative stop reaction [N m], limit violation [rad].
    margin : float
    direction : ndarray (2N,)
    loads : tuple
        The outputs of :func:`.loads.loads_kernel` after ``moments``: mount force and
        moment, joint-1 force and moment, COM, tip position, tip rotation.
    """
    n_c, n_j = lcmd.shape[0], q.shape[0]
    lim = params[13]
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

    moments, f_base, m_base, f_j1, m_j1, com, tip_p, tip_r = loads_kernel(q, tensions, params)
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
    return res, margin, direction, (f_base, m_base, f_j1, m_j1, com, tip_p, tip_r)


@njit(cache=True)
def finish_kernel(q, lcmd, taut, stop_sign, params, strong):
    """A converged candidate's tensions and stop reactions (the rule of
    :func:`.linalg.multipliers_kernel`), then :func:`check_kernel`.

    Parameters
    ----------
    q : ndarray (2N,)
    lcmd : ndarray (C,)
    taut : ndarray (C,) of bool
    stop_sign : ndarray (2N,) of int64
    params : KernelParams
    strong : float

    Returns
    -------
    energy : float
    lengths : ndarray (C,)
    tensions : ndarray (C,)
    reactions : ndarray (2N,)
    rule : int
    residuals, margin, direction, loads
        As :func:`check_kernel`.
    """
    n_c, n_j = lcmd.shape[0], q.shape[0]
    energy, grad, hess, lengths, jac, blocks = evaluate_kernel(q, params, 2)
    normals = constraint_normals_kernel(jac, taut, stop_sign)
    lam, rule = multipliers_kernel(grad, normals)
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
    res, margin, direction, loads = check_kernel(
        q, lcmd, tensions, taut, stop_sign, reactions, hess, blocks, lengths, jac, params, strong
    )
    return energy, lengths, tensions, reactions, rule, res, margin, direction, loads
