"""The small quadratic program of one inverse step: least tensions that meet a linear target.

``min 1/2 |x|^2  s.t.  A x = b,  lo <= x <= hi``, with ``x`` the cable tensions (C,) [N].
When no ``x`` within the bounds meets ``A x = b`` (the target is out of reach in this
linearisation), the answer is the least-squares one, ``min |A x - b|`` within the bounds,
and among those the smallest ``|x|``.  An active-set method on the bounds: the free
tensions are the minimum-norm (least-squares) solution given the fixed ones; a bound is
added when it is crossed and released when its multiplier has the wrong sign.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..kernels.linalg import min_norm_lstsq_kernel

__all__ = ["least_tensions", "least_tensions_kernel", "wrong_sign_bound"]

#: Relative residual below which ``A x = b`` counts as met by the free tensions.
CONSISTENT_RTOL = 1e-10


def least_tensions(
    a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the step's program (module docstring).

    Parameters
    ----------
    a : ndarray (m, C)
    b : ndarray (m,)
    lo, hi : ndarray (C,)
        Bounds (``hi`` may be ``inf``).

    Returns
    -------
    x : ndarray (C,)
        Tensions within the bounds.
    at_bound : ndarray (C,) of int
        -1 at ``lo``, +1 at ``hi``, 0 free.
    """
    return least_tensions_kernel(
        np.ascontiguousarray(a, dtype=float),
        np.ascontiguousarray(b, dtype=float),
        np.ascontiguousarray(lo, dtype=float),
        np.ascontiguousarray(hi, dtype=float),
    )


@njit(cache=True)
def wrong_sign_bound(fixed, grad):
    """Return the fixed variable whose bound the gradient pushes away from most, or -1.

    A variable fixed at its lower bound (``fixed[i] < 0``) with ``grad[i] < 0``, or at
    its upper bound with ``grad[i] > 0``, would improve the objective by leaving it; the
    one with the largest ``|grad[i]|`` is released first (ties: the lowest index).
    """
    worst, worst_size = -1, 0.0
    for i in range(fixed.shape[0]):
        if (fixed[i] < 0 and grad[i] < 0) or (fixed[i] > 0 and grad[i] > 0):
            if abs(grad[i]) > worst_size:
                worst, worst_size = i, abs(grad[i])
    return worst


@njit(cache=True)
def _columns(a, idx):
    out = np.empty((a.shape[0], idx.shape[0]))
    for k in range(idx.shape[0]):
        out[:, k] = a[:, idx[k]]
    return out


@njit(cache=True)
def least_tensions_kernel(a, b, lo, hi):
    """Solve the program of :func:`least_tensions`, compiled (contiguous float arrays)."""
    n = a.shape[1]
    fixed = np.zeros(n, dtype=np.int64)
    x = np.minimum(np.maximum(np.zeros(n), lo), hi)
    scale = max(np.sqrt(np.sum(b * b)), 1e-300)
    for _ in range(4 * n + 4):
        for i in range(n):
            if fixed[i] < 0:
                x[i] = lo[i]
            elif fixed[i] > 0:
                x[i] = hi[i]
        free = np.flatnonzero(fixed == 0)
        held = np.flatnonzero(fixed != 0)
        rhs = b - _columns(a, held) @ x[held] if held.shape[0] else b.copy()
        af = _columns(a, free)
        if free.shape[0]:
            sol = min_norm_lstsq_kernel(af, rhs)
            for k in range(free.shape[0]):
                x[free[k]] = sol[k]
        crossed = False
        for k in range(free.shape[0]):
            i = free[k]
            if x[i] < lo[i]:
                fixed[i], crossed = -1, True
            elif x[i] > hi[i]:
                fixed[i], crossed = 1, True
        if crossed:
            continue
        if held.shape[0] == 0:
            break
        resid = a @ x - b
        if np.sqrt(np.sum(resid * resid)) <= CONSISTENT_RTOL * scale:  # min |x|, A x = b
            if free.shape[0]:
                nu = min_norm_lstsq_kernel(np.ascontiguousarray(af.T), x[free])
                grad = x - a.T @ nu
            else:
                grad = x.copy()
        else:  # min |A x - b|
            grad = a.T @ resid
        worst = wrong_sign_bound(fixed, grad)
        if worst < 0:
            break
        fixed[worst] = 0
    return np.minimum(np.maximum(x, lo), hi), fixed
