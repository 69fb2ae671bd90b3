"""Compiled Newton's method for the tail held by given tensions, and its ``dq/dT``.

The compiled counterpart of the loop documented in :mod:`serpentail.inverse.sensitivity`:
a root of ``grad V + J^T T = 0`` on the free joints, with one-way stops, from the exact
energy view of :func:`serpentail.kernels.energy.evaluate_kernel`.  One call does every
iteration and the sensitivity, so an inverse step pays one Python call, not dozens.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..kernels.energy import evaluate_kernel, lagrangian_hessian_kernel
from ..kernels.linalg import LAPACK_MIN_SIZE, solve_kernel

__all__ = ["ForcedResult", "forced_newton_kernel"]

#: The relative pivot below which :func:`serpentail.kernels.linalg.solve_kernel` leaves
#: elimination for its least-squares path (the same value).
GAUSS_REL_PIVOT = 1e-13


class ForcedResult(NamedTuple):
    """The tail held by tensions (:func:`forced_newton_kernel`).

    Attributes
    ----------
    q : ndarray (2N,)  [rad]
    stop_sign : ndarray (2N,) of int
    stop_reactions_Nm : ndarray (2N,)
    residual_Nm : float
    converged : bool
    hess : ndarray (2N, 2N)
        Lagrangian Hessian at ``q`` [N m/rad^2].
    jac : ndarray (C, 2N)
        Cable-length Jacobian at ``q`` [m/rad].
    dq_dt : ndarray (2N, C)
        ``-H_F^-1 J_F^T`` on the free joints, 0 on the stops [rad/N].
    """

    q: np.ndarray
    stop_sign: np.ndarray
    stop_reactions_Nm: np.ndarray
    residual_Nm: float
    converged: bool
    hess: np.ndarray
    jac: np.ndarray
    dq_dt: np.ndarray


@njit(cache=True)
def _gauss_columns(a, b, rel_pivot, scale):
    """Gaussian elimination with partial pivoting of ``a`` (k, k) on every column of ``b``.

    The row operations of :func:`serpentail.kernels.linalg.solve_kernel`'s elimination,
    applied to all columns at once (one factorisation), so each column's result is the
    one that elimination gives for it.  ``ok`` is False (``x`` undefined) when a pivot is
    at most ``rel_pivot * scale``.
    """
    n, ncol = b.shape
    m = a.copy()
    x = b.copy()
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(m[i, k]) > abs(m[p, k]):
                p = i
        if abs(m[p, k]) <= rel_pivot * scale:
            return x, False
        if p != k:
            for j in range(n):
                m[k, j], m[p, j] = m[p, j], m[k, j]
            for col in range(ncol):
                x[k, col], x[p, col] = x[p, col], x[k, col]
        for i in range(k + 1, n):
            f = m[i, k] / m[k, k]
            if f != 0.0:
                for j in range(k, n):
                    m[i, j] -= f * m[k, j]
                for col in range(ncol):
                    x[i, col] -= f * x[k, col]
    for col in range(ncol):
        for k in range(n - 1, -1, -1):
            s = x[k, col]
            for j in range(k + 1, n):
                s -= m[k, j] * x[j, col]
            x[k, col] = s / m[k, k]
    return x, True


@njit(cache=True)
def _free_solve(hess, rhs, free):
    """Solve ``H_FF X = rhs_F`` (columns of ``rhs``) and scatter into the full rows.

    One elimination for all columns (:func:`_gauss_columns`) for the small systems
    :func:`serpentail.kernels.linalg.solve_kernel` eliminates itself; a column at a
    time through ``solve_kernel`` (its singular and large-system paths) otherwise.
    """
    idx = np.flatnonzero(free)
    k = idx.shape[0]
    out = np.zeros(rhs.shape)
    if k == 0:
        return out
    h = np.empty((k, k))
    scale = 0.0
    for a in range(k):
        for b in range(k):
            h[a, b] = hess[idx[a], idx[b]]
            scale = max(scale, abs(h[a, b]))
    bs = np.empty((k, rhs.shape[1]))
    for a in range(k):
        for col in range(rhs.shape[1]):
            bs[a, col] = rhs[idx[a], col]
    ok = False
    if k <= LAPACK_MIN_SIZE:
        x, ok = _gauss_columns(h, bs, GAUSS_REL_PIVOT, scale)
    if not ok:
        x = np.empty((k, rhs.shape[1]))
        for col in range(rhs.shape[1]):
            x[:, col] = solve_kernel(h, np.ascontiguousarray(bs[:, col]))
    for a in range(k):
        for col in range(rhs.shape[1]):
            out[idx[a], col] = x[a, col]
    return out


@njit(cache=True)
def forced_newton_kernel(q0, tensions, sign0, params, limit, tol, max_step, max_iter):
    """Newton on ``grad V + J^T T = 0`` with one-way stops; then ``dq/dT``.

    Parameters
    ----------
    q0 : ndarray (2N,)
        Start [rad].
    tensions : ndarray (C,)  [N]
    sign0 : ndarray (2N,) of int64
        Stops active at the start.
    params : KernelParams
    limit, tol, max_step : float
        Joint limit [rad], residual tolerance [N m], largest step of one joint [rad].
    max_iter : int

    Returns
    -------
    ForcedResult
    """
    n = q0.shape[0]
    q = np.minimum(np.maximum(q0.copy(), -limit), limit)
    sign = sign0.copy()
    for m in range(n):
        if sign[m] != 0:
            q[m] = sign[m] * limit
    res = np.inf
    converged = False
    for _ in range(max_iter + 1):
        ev = evaluate_kernel(q, params, 2)
        r = ev.grad + ev.jac.T @ tensions
        hess = lagrangian_hessian_kernel(ev.hess, ev.cable_hess_blocks, tensions)
        released = False
        for m in range(n):
            if sign[m] != 0 and -sign[m] * r[m] < -tol:
                sign[m] = 0
                released = True
        res = 0.0
        for m in range(n):
            if sign[m] == 0:
                res = max(res, abs(r[m]))
        free = sign == 0
        if res <= tol and not released:
            converged = True
            break
        step = _free_solve(hess, -r.reshape(n, 1), free)[:, 0]
        big = np.max(np.abs(step))
        if big > max_step:
            step *= max_step / big
        for m in range(n):
            q[m] += step[m]
            if abs(q[m]) > limit:
                sign[m] = 1 if q[m] > 0 else -1
                q[m] = sign[m] * limit
    reactions = np.zeros(n)
    for m in range(n):
        if sign[m] != 0:
            reactions[m] = -sign[m] * r[m]
    free = sign == 0
    dq_dt = _free_solve(hess, -np.ascontiguousarray(ev.jac.T), free)
    return ForcedResult(q, sign, reactions, res, converged, hess, ev.jac, dq_dt)
