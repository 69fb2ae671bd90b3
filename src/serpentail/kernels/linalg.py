"""Small dense linear algebra for the compiled solver.

Null spaces, multipliers, NNLS and the reduced-Hessian test: the compiled counterparts of
:mod:`serpentail.statics.kkt`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "constraint_normals_kernel",
    "householder_vectors_kernel",
    "solve_kernel",
    "least_squares_kernel",
    "min_norm_lstsq_kernel",
    "cholesky_kernel",
    "is_positive_definite_kernel",
    "null_space_kernel",
    "nnls_kernel",
    "multipliers_kernel",
    "reduced_hessian_margin_kernel",
    "RULE_UNIQUE",
    "RULE_MINIMUM_NORM",
    "RULE_NNLS",
]

#: Relative singular-value cutoff for dependent constraint normals (= kkt.RANK_RTOL).
RANK_RTOL = 1e-10
RULE_UNIQUE, RULE_MINIMUM_NORM, RULE_NNLS = 0, 1, 2
#: Above this size, dense factorizations call LAPACK instead of the inline loops (which
#: avoid LAPACK's call overhead on the small systems of a typical tail).
LAPACK_MIN_SIZE = 40
#: Machine epsilon; singular values below ``n * EPS`` of the largest count as zero in a
#: square solve (numpy's ``lstsq(..., rcond=None)``).
EPS = float(np.finfo(np.float64).eps)


@njit(cache=True)
def constraint_normals_kernel(jac, active, stop_sign):
    """Stack the gradients of the active constraints as rows, cables first, then stops.

    The compiled :func:`serpentail.statics.kkt.constraint_normals`.

    Parameters
    ----------
    jac : ndarray (C, n)
        Cable-length Jacobian [m/rad].
    active : ndarray (C,) of bool
    stop_sign : ndarray (n,) of int64
        +1 at an upper stop, -1 at a lower stop, 0 for a free joint.
    """
    act_idx = np.flatnonzero(active)
    stops = np.flatnonzero(stop_sign)
    out = np.zeros((act_idx.shape[0] + stops.shape[0], jac.shape[1]))
    for c in range(act_idx.shape[0]):
        out[c, :] = jac[act_idx[c], :]
    for s in range(stops.shape[0]):
        out[act_idx.shape[0] + s, stops[s]] = stop_sign[stops[s]]
    return out


@njit(cache=True)
def _null_space_qr(a, n):
    """Find the null space of ``a`` (m, n) by a column-pivoted Householder QR of ``a^T``.

    ``ok`` is False when ``a`` is not clearly of full row rank (the caller then uses the
    SVD).
    """
    vs, ok = householder_vectors_kernel(a, n)
    if not ok:
        return np.zeros((n, 0)), False
    m = a.shape[0]
    # Q = H_0 H_1 ... H_{m-1}; the null space is spanned by its last n - m columns
    z = np.zeros((n, n - m))
    for c in range(n - m):
        z[m + c, c] = 1.0
    for k in range(m - 1, -1, -1):
        for c in range(n - m):
            dot = 0.0
            for i in range(k, n):
                dot += vs[k, i] * z[i, c]
            for i in range(k, n):
                z[i, c] -= 2.0 * dot * vs[k, i]
    return z, True


@njit(cache=True)
def householder_vectors_kernel(a, n):
    """Return the unit Householder vectors ``(m, n)`` of a column-pivoted QR of ``a^T``.

    ``Q = H_0 ... H_{m-1}`` with ``H_k = I - 2 v_k v_k^T``: its last ``n - m`` columns
    span the null space of ``a`` (m, n).  ``ok`` is False when ``a`` is not clearly of
    full row rank.
    """
    _, vs, _, ok = _pivoted_qr(np.ascontiguousarray(a.T))
    return vs, ok


@njit(cache=True)
def null_space_kernel(a, n):
    """Return an orthonormal basis ``(n, k)`` of the null space of ``a`` ``(m, n)``.

    A pivoted Householder QR when ``a`` clearly has full row rank, else the SVD with the
    relative cutoff :data:`RANK_RTOL`.
    """
    m = a.shape[0]
    if m == 0:
        return np.eye(n)
    if m < n:
        z, ok = _null_space_qr(a, n)
        if ok:
            return z
    _, s, vt = np.linalg.svd(np.ascontiguousarray(a), full_matrices=True)
    rank = 0
    if s.shape[0] > 0 and s[0] > 0.0:
        for v in s:
            if v > RANK_RTOL * s[0]:
                rank += 1
    return np.ascontiguousarray(vt[rank:, :].T)


@njit(cache=True)
def _gauss(a, b, rel_pivot, scale):
    """Solve by Gaussian elimination with partial pivoting.

    ``ok`` is False (and ``x`` undefined) when a pivot is at most ``rel_pivot * scale``.
    """
    n = a.shape[0]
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
            x[k], x[p] = x[p], x[k]
        for i in range(k + 1, n):
            f = m[i, k] / m[k, k]
            if f != 0.0:
                for j in range(k, n):
                    m[i, j] -= f * m[k, j]
                x[i] -= f * x[k]
    for k in range(n - 1, -1, -1):
        s = x[k]
        for j in range(k + 1, n):
            s -= m[k, j] * x[j]
        x[k] = s / m[k, k]
    return x, True


@njit(cache=True)
def solve_kernel(a, b):
    """Solve ``a x = b`` for a square ``a``.

    Gaussian elimination with partial pivoting (LAPACK above :data:`LAPACK_MIN_SIZE`),
    or, when the system is singular or nearly so (a pivot below 1e-13 of the largest
    entry; a LAPACK solution that blows up), the minimum-norm least-squares solution.
    """
    n = a.shape[0]
    if n == 0:
        return b.copy()
    scale = 0.0
    for i in range(n):
        for j in range(n):
            scale = max(scale, abs(a[i, j]))
    if n > LAPACK_MIN_SIZE:
        try:
            x = np.linalg.solve(a, b)
        except Exception:  # LAPACK's getrf met an exactly zero pivot
            return _solve_ls(a, b, EPS * n)
        big_x = np.max(np.abs(x))
        if np.all(np.isfinite(x)) and scale * big_x <= 1e8 * np.max(np.abs(b)):
            return x
        return _solve_ls(a, b, EPS * n)
    x, ok = _gauss(a, b, 1e-13, scale)
    return x if ok else _solve_ls(a, b, EPS * n)


@njit(cache=True)
def cholesky_kernel(a, floor):
    """Return ``(ok, ell)``: the Cholesky factor of the symmetric ``a - floor I``.

    ``ok`` is False when there is none (an eigenvalue of ``a`` at most ``floor``):
    LAPACK's potrf on the symmetrized matrix above :data:`LAPACK_MIN_SIZE`, inline loops
    on the lower triangle below.  :func:`is_positive_definite_kernel` is its ``ok``, so
    the test and the factor always agree.
    """
    n = a.shape[0]
    if n > LAPACK_MIN_SIZE:
        shifted = a - floor * np.eye(n)
        try:
            ell = np.linalg.cholesky(0.5 * (shifted + shifted.T))
        except Exception:  # LAPACK's potrf: not positive definite
            return False, np.zeros((0, 0))
        return True, np.ascontiguousarray(ell)
    ell = np.zeros((n, n))
    for j in range(n):
        s = a[j, j] - floor
        for k in range(j):
            s -= ell[j, k] * ell[j, k]
        if s <= 0.0:
            return False, ell
        ell[j, j] = np.sqrt(s)
        for i in range(j + 1, n):
            t = a[i, j]
            for k in range(j):
                t -= ell[i, k] * ell[j, k]
            ell[i, j] = t / ell[j, j]
    return True, ell


@njit(cache=True)
def is_positive_definite_kernel(a, floor):
    """Tell whether the symmetric ``a`` minus ``floor`` times the identity is definite.

    That is, whether it has a Cholesky factor (all eigenvalues of ``a`` exceed
    ``floor``): the ``ok`` of :func:`cholesky_kernel`.
    """
    ok, _ = cholesky_kernel(a, floor)
    return ok


@njit(cache=True)
def _independent_ls(a, b):
    """Solve ``a x = b`` (``a`` tall, ``m >= n``) in least squares by the normal equations.

    Also returns whether the columns of ``a`` are clearly independent (else the caller
    falls back to the SVD).
    """
    n = a.shape[1]
    g = a.T @ a
    scale = 0.0
    for i in range(n):
        scale = max(scale, g[i, i])
    return _gauss(g, a.T @ b, 1e-10, scale)


@njit(cache=True)
def least_squares_kernel(a, b):
    """Solve ``a x = b`` in least squares (minimum norm); tell whether ``a`` has full rank.

    Full column rank, that is.  The normal equations when the columns are clearly
    independent, else the SVD with the relative cutoff :data:`RANK_RTOL`.
    """
    if a.shape[1] == 0:
        return np.zeros(0), True
    if a.shape[0] >= a.shape[1]:
        x, independent = _independent_ls(a, b)
        if independent:
            return x, True
    x, rank = _svd_lstsq(a, b, RANK_RTOL)
    return x, rank == a.shape[1]


@njit(cache=True)
def _svd_lstsq(a, b, rcond):
    """Return the minimum-norm least-squares solution of ``a x = b`` and the rank (SVD).

    From the thin SVD: singular values at most ``rcond`` times the largest are dropped
    (numpy's ``lstsq(a, b, rcond)``, without compiling LAPACK's gelsd as well).
    """
    m, n = a.shape
    x = np.zeros(n)
    if m == 0 or n == 0:
        return x, 0
    u, sv, vt = np.linalg.svd(np.ascontiguousarray(a), full_matrices=False)
    if sv[0] == 0.0:
        return x, 0
    utb = u.T @ np.ascontiguousarray(b)
    rank = 0
    for i in range(sv.shape[0]):
        if sv[i] > rcond * sv[0]:
            rank += 1
            coef = utb[i] / sv[i]
            for j in range(n):
                x[j] += coef * vt[i, j]
    return x, rank


@njit(cache=True)
def _pivoted_qr(m_in):
    """Householder QR with column pivoting of ``m_in`` (p, s), ``p >= s``: ``M P = Q R``.

    Returns ``(r, vs, perm, ok)``: ``r`` (p, s) holds ``R`` in its upper triangle, row
    ``k`` of ``vs`` (s, p) the unit Householder vector of ``H_k`` (``Q = H_0 ... H_{s-1}``),
    ``perm`` the column order.  ``ok`` is False when ``M`` is not clearly of full column
    rank (a pivot at most ``1e3 RANK_RTOL`` of the first, as :func:`_null_space_qr`).
    """
    p, s = m_in.shape
    r = m_in.copy()
    vs = np.zeros((s, p))
    perm = np.arange(s)
    norms = np.zeros(s)
    for j in range(s):
        for i in range(p):
            norms[j] += r[i, j] * r[i, j]
    first = -1.0
    for k in range(s):
        piv = k
        for j in range(k + 1, s):
            if norms[j] > norms[piv]:
                piv = j
        if piv != k:
            for i in range(p):
                r[i, k], r[i, piv] = r[i, piv], r[i, k]
            norms[k], norms[piv] = norms[piv], norms[k]
            perm[k], perm[piv] = perm[piv], perm[k]
        sigma = 0.0
        for i in range(k, p):
            sigma += r[i, k] * r[i, k]
        alpha = np.sqrt(sigma)
        if first < 0.0:
            first = alpha
        if alpha <= 1e3 * RANK_RTOL * first or alpha == 0.0:
            return r, vs, perm, False
        if r[k, k] > 0:
            alpha = -alpha
        vnorm2 = 0.0
        for i in range(k, p):
            vs[k, i] = r[i, k]
        vs[k, k] -= alpha
        for i in range(k, p):
            vnorm2 += vs[k, i] * vs[k, i]
        for j in range(k, s):
            dot = 0.0
            for i in range(k, p):
                dot += vs[k, i] * r[i, j]
            f = 2.0 * dot / vnorm2
            for i in range(k, p):
                r[i, j] -= f * vs[k, i]
        for j in range(k + 1, s):
            norms[j] = 0.0
            for i in range(k + 1, p):
                norms[j] += r[i, j] * r[i, j]
        vs[k, k:] /= np.sqrt(vnorm2)
    return r, vs, perm, True


@njit(cache=True)
def min_norm_lstsq_kernel(a, b):
    """Return the minimum-norm least-squares solution of ``a x = b``, ``a`` (m, n).

    numpy's ``lstsq(a, b)`` for the small systems of the inverse statics,
    without LAPACK's call overhead: a column-pivoted Householder QR of ``a^T`` (wide or
    square ``a``: ``x = Q R^-T b``) or of ``a`` (tall: ``x = R^-1 Q^T b``) when ``a``
    clearly has full rank; otherwise the SVD with numpy's default cutoff
    (``rcond=None``: singular values below ``max(m, n) eps`` of the largest dropped).
    """
    m, n = a.shape
    x = np.zeros(n)
    if m == 0 or n == 0:
        return x
    if m <= n:
        r, vs, perm, ok = _pivoted_qr(np.ascontiguousarray(a.T))
        if not ok:
            return _svd_lstsq(a, b, EPS * max(m, n))[0]
        y = np.zeros(n)
        for k in range(m):  # R^T y = b[perm], R upper triangular (m, m)
            acc = b[perm[k]]
            for j in range(k):
                acc -= r[j, k] * y[j]
            y[k] = acc / r[k, k]
        for k in range(m - 1, -1, -1):  # x = H_0 ... H_{m-1} y
            dot = 0.0
            for i in range(k, n):
                dot += vs[k, i] * y[i]
            for i in range(k, n):
                y[i] -= 2.0 * dot * vs[k, i]
        return y
    r, vs, perm, ok = _pivoted_qr(np.ascontiguousarray(a))
    if not ok:
        return _svd_lstsq(a, b, EPS * max(m, n))[0]
    c = np.ascontiguousarray(b).copy()
    for k in range(n):  # Q^T b = H_{n-1} ... H_0 b
        dot = 0.0
        for i in range(k, m):
            dot += vs[k, i] * c[i]
        for i in range(k, m):
            c[i] -= 2.0 * dot * vs[k, i]
    z = np.zeros(n)
    for k in range(n - 1, -1, -1):
        acc = c[k]
        for j in range(k + 1, n):
            acc -= r[k, j] * z[j]
        z[k] = acc / r[k, k]
    for k in range(n):
        x[perm[k]] = z[k]
    return x


@njit(cache=True)
def _solve_ls(a, b, rcond):
    """Minimum-norm least-squares solution of ``a x = b`` (:func:`_svd_lstsq`)."""
    return _svd_lstsq(a, b, rcond)[0]


@njit(cache=True)
def nnls_kernel(a, b, max_iter):
    """Non-negative least squares ``min |a x - b|, x >= 0`` (Lawson-Hanson)."""
    m, n = a.shape
    x = np.zeros(n)
    passive = np.zeros(n, dtype=np.bool_)
    it = 0
    while True:
        r = b - a @ x
        w = a.T @ r
        best, j = 0.0, -1
        for k in range(n):
            if not passive[k] and w[k] > best:
                best, j = w[k], k
        if j < 0 or best <= 1e-12 * max(1.0, np.max(np.abs(w))):
            break
        passive[j] = True
        while True:
            it += 1
            if it > max_iter:
                return x
            idx = np.flatnonzero(passive)
            sub = np.empty((m, idx.shape[0]))
            for c in range(idx.shape[0]):
                sub[:, c] = a[:, idx[c]]
            z_p = _solve_ls(sub, b, RANK_RTOL)
            if np.all(z_p > 0.0):
                x[:] = 0.0
                for c in range(idx.shape[0]):
                    x[idx[c]] = z_p[c]
                break
            alpha = 1.0
            for c in range(idx.shape[0]):
                if z_p[c] <= 0.0:
                    xi = x[idx[c]]
                    alpha = min(alpha, xi / (xi - z_p[c]))
            for c in range(idx.shape[0]):
                x[idx[c]] += alpha * (z_p[c] - x[idx[c]])
            for c in range(idx.shape[0]):
                if x[idx[c]] <= 1e-15:
                    x[idx[c]] = 0.0
                    passive[idx[c]] = False
    return x


@njit(cache=True)
def multipliers_kernel(grad, normals):
    """Find the non-negative ``lam`` that best satisfies ``grad + normals^T lam = 0``.

    The rule of :func:`serpentail.statics.kkt.multipliers` (minimum norm if non-negative,
    else NNLS).

    Returns ``(lam, rule)`` with ``rule`` one of :data:`RULE_UNIQUE`,
    :data:`RULE_MINIMUM_NORM`, :data:`RULE_NNLS`.
    """
    k = normals.shape[0]
    if k == 0:
        return np.zeros(0), RULE_UNIQUE
    a = np.ascontiguousarray(normals.T)
    lam, independent = least_squares_kernel(a, -grad)
    dependent = not independent
    scale = max(1.0, np.max(np.abs(lam)))
    if np.all(lam >= -1e-12 * scale):
        return np.maximum(lam, 0.0), RULE_MINIMUM_NORM if dependent else RULE_UNIQUE
    return nnls_kernel(a, -grad, 50 * k), RULE_NNLS


@njit(cache=True)
def _pinned_joints(normals, n):
    """Split ``normals`` into joint pins (rows +-e_j: joint stops) and the other rows.

    Returns ``(free, rows)``: the joints no pin holds, and the indices of the other rows.
    """
    pinned = np.zeros(n, dtype=np.bool_)
    keep = np.ones(normals.shape[0], dtype=np.bool_)
    for r in range(normals.shape[0]):
        j_one, count = -1, 0
        for j in range(n):
            if normals[r, j] != 0.0:
                count += 1
                j_one = j
        if count == 1 and abs(normals[r, j_one]) == 1.0:
            pinned[j_one] = True
            keep[r] = False
    return np.flatnonzero(~pinned), np.flatnonzero(keep)


@njit(cache=True)
def reduced_hessian_margin_kernel(hess, normals):
    """Return the smallest eigenvalue of ``hess`` on the null space of ``normals``.

    With its direction (:func:`serpentail.statics.kkt.reduced_hessian_margin`); ``inf``
    when that space is {0}.  Rows that are unit vectors ``+-e_j`` (joints on a stop) pin
    joint ``j``: the null space is then that of the other rows restricted to the free
    joints, embedded with zeros on the pinned ones (the same space, found by a QR of the
    cable rows alone instead of all rows: on a tail with most joints on their stops this
    is most of the self-check's time).  Where the cable rows are not clearly independent
    the whole matrix goes to :func:`null_space_kernel` as before.
    """
    n = hess.shape[0]
    free, rows = _pinned_joints(normals, n)
    nf, nr = free.shape[0], rows.shape[0]
    if nf < n and nr < nf:
        sub = np.empty((nr, nf))
        for a in range(nr):
            for b in range(nf):
                sub[a, b] = normals[rows[a], free[b]]
        if nr == 0:
            zf, ok = np.eye(nf), True
        else:
            zf, ok = _null_space_qr(sub, nf)
        if ok:
            hf = np.empty((nf, nf))
            for a in range(nf):
                for b in range(nf):
                    hf[a, b] = hess[free[a], free[b]]
            reduced = zf.T @ hf @ zf
            reduced = 0.5 * (reduced + reduced.T)
            w, v = np.linalg.eigh(reduced)
            vf = zf @ np.ascontiguousarray(v[:, 0])
            direction = np.zeros(n)
            for b in range(nf):
                direction[free[b]] = vf[b]
            return w[0], direction
    z = null_space_kernel(normals, n)
    if z.shape[1] == 0:
        return np.inf, np.zeros(n)
    reduced = z.T @ hess @ z
    reduced = 0.5 * (reduced + reduced.T)
    w, v = np.linalg.eigh(reduced)
    return w[0], z @ np.ascontiguousarray(v[:, 0])
