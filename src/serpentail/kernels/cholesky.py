"""The Newton step's KKT solve on the augmented Hessian's Cholesky factor.

The Newton iteration (:mod:`serpentail.kernels.newton`) tests every step's Hessian for
positive definiteness on the constraints' null space with one Cholesky factorization of
the augmented matrix ``hl + sigma J^T J`` (Finsler's lemma).  When the test passes (near
a stable equilibrium, most iterations), :func:`augmented_kkt_solve_kernel` solves the
KKT system of the step

    [hl  J^T] [dq]   [b1]
    [J    0 ] [dt] = [b2]

on that factor (a Schur complement on the few active constraints) instead of a second,
LU factorization of the whole ``(n + m)`` KKT matrix: the same solution, in the
triangular solves' ``O(n^2 m)`` instead of the LU's ``2/3 (n + m)^3``.  The factor
itself is :func:`serpentail.kernels.linalg.cholesky_kernel`, re-exported here.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .linalg import cholesky_kernel

__all__ = [
    "EPS",
    "REFINE_SWEEPS",
    "augmented_kkt_solve_kernel",
    "cho_solve_kernel",
    "cholesky_kernel",
]

#: Machine epsilon.
EPS = float(np.finfo(np.float64).eps)
#: Sweeps of iterative refinement against the exact KKT matrix: the factor is that of
#: the augmented matrix less the positive-definiteness test's floor (1e-8 relative), so
#: the first solve is off by about that much, and each sweep gains as much again.
REFINE_SWEEPS = 3
#: The refined solution is accepted when its KKT residual is below this many epsilons
#: per unknown of the system's scale (that of a backward-stable LU solve); otherwise
#: the caller solves by LU.
RESIDUAL_EPS = 16.0


@njit(cache=True)
def _cho_solve(ell, b):
    """Solve ``ell ell^T x = b`` (forward, then back substitution)."""
    n = ell.shape[0]
    y = b.copy()
    for i in range(n):
        s = y[i]
        for k in range(i):
            s -= ell[i, k] * y[k]
        y[i] = s / ell[i, i]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= ell[k, i] * y[k]
        y[i] = s / ell[i, i]
    return y


#: Public name of :func:`_cho_solve` (the interior-point kernel solves on its own factor).
cho_solve_kernel = _cho_solve


@njit(cache=True)
def _schur_solve(ell, jaf, w, ls, c1, c2):
    """Solve ``[A J^T; J 0] [x; t] = [c1; c2]`` with ``A = ell ell^T``, ``w = A^-1 J^T``.

    ``ls`` is the Cholesky factor of the Schur complement ``J w``.
    """
    u = _cho_solve(ell, c1)
    na = jaf.shape[0]
    rhs = np.empty(na)
    for c in range(na):
        s = -c2[c]
        for f in range(u.shape[0]):
            s += jaf[c, f] * u[f]
        rhs[c] = s
    t = _cho_solve(ls, rhs)
    for c in range(na):
        for f in range(u.shape[0]):
            u[f] -= w[f, c] * t[c]
    return u, t


@njit(cache=True)
def augmented_kkt_solve_kernel(hl, jaf, ell, sigma, b1, b2):
    """Solve the KKT system of a Newton step on the augmented Hessian's Cholesky factor.

    Solves ``hl dq + jaf^T dt = b1``, ``jaf dq = b2``: adding ``sigma jaf^T`` times the
    second row to the first gives the same system with ``hl + sigma jaf^T jaf``, whose
    factor ``ell`` (less a small floor) the positive-definiteness test made; a Schur
    complement on the active constraints then needs only triangular solves.  A few
    sweeps of iterative refinement against the exact system remove the floor's effect.

    Parameters
    ----------
    hl : ndarray (n, n)
        The Lagrangian's Hessian on the free joints [N m/rad^2].
    jaf : ndarray (m, n)
        The active constraints' normals on the free joints [m/rad].
    ell : ndarray (n, n)
        Lower Cholesky factor of ``hl + sigma jaf^T jaf - floor I``.
    sigma : float
        The augmentation weight.
    b1, b2 : ndarray (n,), ndarray (m,)
        Right-hand sides.

    Returns
    -------
    step : ndarray (n + m,)
        ``dq`` then ``dt``.
    ok : bool
        False when the Schur complement is not clearly positive definite (dependent
        normals) or the refined residual is not at the level of a backward-stable
        solve: the caller then solves by LU.
    """
    nf, na = hl.shape[0], jaf.shape[0]
    step = np.zeros(nf + na)
    w = np.empty((nf, na))
    col = np.empty(nf)
    for c in range(na):
        for f in range(nf):
            col[f] = jaf[c, f]
        w[:, c] = _cho_solve(ell, col)
    schur = np.zeros((na, na))
    big = 0.0
    for a in range(na):
        for b in range(na):
            s = 0.0
            for f in range(nf):
                s += jaf[a, f] * w[f, b]
            schur[a, b] = s
        big = max(big, abs(schur[a, a]))
    ok, ls = cholesky_kernel(schur, 1e-12 * big)
    if not ok or (na > 0 and big == 0.0):
        return step, False
    scale = 0.0
    for f in range(nf):
        for g in range(nf):
            scale = max(scale, abs(hl[f, g]))
        for c in range(na):
            scale = max(scale, abs(jaf[c, f]))
    bmax = max(np.max(np.abs(b1)) if nf else 0.0, np.max(np.abs(b2)) if na else 0.0)
    r1, r2 = b1.copy(), b2.copy()
    for _ in range(REFINE_SWEEPS + 1):
        c1 = r1.copy()
        for f in range(nf):
            for c in range(na):
                c1[f] += sigma * jaf[c, f] * r2[c]
        dq, dt = _schur_solve(ell, jaf, w, ls, c1, r2)
        step[:nf] += dq
        step[nf:] += dt
        res = _kkt_residual(hl, jaf, step, b1, b2, r1, r2)  # of the exact system
        if res <= RESIDUAL_EPS * (nf + na) * EPS * (scale * np.max(np.abs(step)) + bmax):
            return step, True
    return step, False


@njit(cache=True)
def _kkt_residual(hl, jaf, step, b1, b2, r1, r2):
    """Set ``r1, r2`` to the KKT residual ``b - K step``; return its largest entry."""
    nf, na = hl.shape[0], jaf.shape[0]
    res = 0.0
    for f in range(nf):
        s = b1[f]
        for g in range(nf):
            s -= hl[f, g] * step[g]
        for c in range(na):
            s -= jaf[c, f] * step[nf + c]
        r1[f] = s
        res = max(res, abs(s))
    for c in range(na):
        s = b2[c]
        for f in range(nf):
            s -= jaf[c, f] * step[f]
        r2[c] = s
        res = max(res, abs(s))
    return res
