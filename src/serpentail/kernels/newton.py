"""Compiled active-set Newton method on the KKT equations of the statics.

For a guessed set of taut cables and joints on stops, :func:`newton_kernel` solves the
equality-constrained stationarity conditions

    grad V(q) + J_A(q)^T T_A = 0   (free joints),    L_A(q) = L_cmd,A

with the exact Hessian of the Lagrangian, inside the joint range (a ratio test stops a
step at the first joint stop it reaches).  Where the reduced Hessian is not positive
definite it is shifted (IPOPT's inertia correction) and the step is accepted on an exact
l1 penalty function, so the iteration descends instead of climbing to a saddle; near a
stable equilibrium the step is the pure Newton step, accepted on the KKT residual, and
converges quadratically.

:func:`active_set_kernel` is the primal-dual loop around it: a joint reaching its stop is
held there, a constraint whose multiplier has the wrong sign is released, and a cable
longer than commanded is added, until every complementarity condition holds.  The caller
then checks the result independently (:mod:`serpentail.statics.verification`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .cholesky import augmented_kkt_solve_kernel, cholesky_kernel
from .energy import GRADIENT, HESSIAN, evaluate_kernel, lagrangian_hessian_kernel
from .linalg import (
    LAPACK_MIN_SIZE,
    constraint_normals_kernel,
    householder_vectors_kernel,
    is_positive_definite_kernel,
    least_squares_kernel,
    multipliers_kernel,
    nnls_kernel,
    null_space_kernel,
    solve_kernel,
)
from .results import ActiveSetGuess, ActiveSetResult, NewtonResult

__all__ = [
    "newton_kernel",
    "active_set_kernel",
    "guess_active_set_kernel",
    "MAX_NEWTON_STEP_RAD",
    "INERTIA_FLOOR_REL",
]

#: Largest joint step of one Newton iteration [rad].
MAX_NEWTON_STEP_RAD = 0.2
#: Smallest reduced-Hessian eigenvalue accepted unshifted in a Newton step, relative to
#: the largest.
INERTIA_FLOOR_REL = 1e-8
#: Weight of the constraint term in the augmented positive-definiteness test, relative to
#: the largest Hessian diagonal over the largest squared constraint-normal norm.
AUGMENTATION = 10.0
#: Weight of length errors against moment errors in the KKT-residual merit [N].
KAPPA_N = 100.0
#: From this many free joints on, a step whose augmented Hessian has a Cholesky factor
#: is solved on that factor (:func:`.cholesky.augmented_kkt_solve_kernel`) instead of
#: by an LU factorization of the KKT matrix (docs/performance.md, "General designs"):
#: where the LU is LAPACK's, on the long tails.  Below, the inline LU stays: its cost
#: is small there, and a different round-off changes which side of a mirror-symmetric
#: bifurcation a warm step falls to (tests/test_continuation.py's chain).
CHOLESKY_KKT_MIN_FREE = LAPACK_MIN_SIZE + 1

NEWTON_CONVERGED, NEWTON_FAILED, NEWTON_HIT = 0, 1, 2
#: Newton iterations per active set in :func:`active_set_kernel` (a numpy integer, not a
#: literal: see :data:`.energy.HESSIAN`).
NEWTON_MAX_ITER = np.int64(60)


@njit(cache=True)
def _reduced_hessian(hl, jaf):
    """Return ``z^T hl z`` for an orthonormal basis ``z`` of the null space of ``jaf``.

    Above :data:`LAPACK_MIN_SIZE` free joints, from the Householder QR of ``jaf^T``
    that gives ``z`` (:func:`~serpentail.kernels.linalg.householder_vectors_kernel`):
    the trailing block of ``Q^T hl Q``, the reflections applied from both sides in
    ``O(m n^2)``, instead of the two products with ``z`` in ``O(n^3)``; the same matrix
    in another orthonormal basis, so the same eigenvalues.  Otherwise (and for
    dependent normals) the products with the basis of
    :func:`~serpentail.kernels.linalg.null_space_kernel`.
    """
    nf, na = hl.shape[0], jaf.shape[0]
    if nf > LAPACK_MIN_SIZE and na == 0:
        return hl.copy()
    if nf > LAPACK_MIN_SIZE and na < nf:
        vs, ok = householder_vectors_kernel(jaf, nf)
        if ok:
            a = hl.copy()
            p = np.empty(nf)
            for k in range(na):
                v = vs[k]
                for i in range(nf):  # p = a v (v is zero above k)
                    acc = 0.0
                    for j in range(k, nf):
                        acc += a[i, j] * v[j]
                    p[i] = acc
                c = 0.0
                for j in range(k, nf):
                    c += v[j] * p[j]
                # H a H = a - 2 v p^T - 2 p v^T + 4 c v v^T, with H = I - 2 v v^T
                for i in range(nf):
                    for j in range(nf):
                        a[i, j] += 4.0 * c * v[i] * v[j] - 2.0 * (v[i] * p[j] + p[i] * v[j])
            return np.ascontiguousarray(a[na:, na:])
    z = null_space_kernel(jaf, nf)
    if z.shape[1] == 0:
        return np.zeros((0, 0))
    return z.T @ hl @ z


@njit(cache=True)
def _inertia_shift(reduced):
    """Return the diagonal shift that makes ``hl`` positive definite on the null space.

    ``reduced`` is ``hl`` on the null space of the active normals
    (:func:`_reduced_hessian`).  The shift is zero near a stable equilibrium, so Newton
    keeps its quadratic convergence there; elsewhere the shifted step is a descent
    step, which keeps the iteration from climbing towards saddles and maxima (the idea
    of IPOPT's inertia correction).  The normals may lag the iterate by a few steps:
    the shift only chooses the step, the final check of every result is exact.
    """
    if reduced.shape[0] == 0:
        return 0.0
    big = 0.0
    for i in range(reduced.shape[0]):
        big = max(big, abs(reduced[i, i]))
    if is_positive_definite_kernel(reduced, INERTIA_FLOOR_REL * max(1.0, big)):
        return 0.0
    w = np.linalg.eigvalsh(0.5 * (reduced + reduced.T))
    floor = INERTIA_FLOOR_REL * max(1.0, np.max(np.abs(w)))
    return 0.0 if w[0] > floor else floor - w[0]


@njit(cache=True)
def _augmented_factor(hl, jaf):
    """Test (sufficient) that ``hl`` is positive definite on the null space of ``jaf``.

    The test: ``hl + sigma jaf^T jaf`` has a Cholesky factor (then ``z^T hl z > 0`` for
    every ``z`` with ``jaf z = 0``; Finsler's lemma gives the converse for ``sigma`` large
    enough).  One Cholesky factorization instead of a null-space basis and a projected
    matrix; a False answer only means that the exact test decides.  Returns ``(ok,
    ell, sigma)``: the factor (of the augmented matrix less the test's floor) and the
    weight, which :func:`.cholesky.augmented_kkt_solve_kernel` solves the step on.
    """
    nf, na = hl.shape[0], jaf.shape[0]
    if nf == 0:
        return True, np.zeros((0, 0)), 0.0
    big = 0.0
    for f in range(nf):
        big = max(big, abs(hl[f, f]))
    rows = 0.0
    for c in range(na):
        s = 0.0
        for f in range(nf):
            s += jaf[c, f] * jaf[c, f]
        rows = max(rows, s)
    aug = hl.copy()
    sigma = 0.0
    if na > 0 and rows > 0.0:
        sigma = AUGMENTATION * max(big, 1e-300) / rows
        aug += sigma * (jaf.T @ jaf)
    ok, ell = cholesky_kernel(aug, INERTIA_FLOOR_REL * max(1.0, big))
    return ok, ell, sigma


@njit(cache=True)
def _kkt_step(hl, jaf, shift, factored, ell, sigma, r1, r2, kkt):
    """Solve the Newton step's KKT system ``[hl + shift I, J^T; J, 0] step = -[r1; r2]``.

    On the augmented Hessian's Cholesky factor when the positive-definiteness test made
    one (``factored``, then ``shift = 0``) and there are at least
    :data:`CHOLESKY_KKT_MIN_FREE` free joints; otherwise, or if that solve is not clean,
    by LU of the KKT matrix assembled in ``kkt`` (``(nf + na)`` square, overwritten).
    """
    nf, na = hl.shape[0], jaf.shape[0]
    b1 = np.empty(nf)
    b2 = np.empty(na)
    for f in range(nf):
        b1[f] = -r1[f]
    for c in range(na):
        b2[c] = -r2[c]
    if factored and nf >= CHOLESKY_KKT_MIN_FREE:
        step, solved = augmented_kkt_solve_kernel(hl, jaf, ell, sigma, b1, b2)
        if solved:
            return step
    kkt[:, :] = 0.0
    for f in range(nf):
        for g in range(nf):
            kkt[f, g] = hl[f, g]
        kkt[f, f] += shift
        for c in range(na):
            kkt[f, nf + c] = jaf[c, f]
            kkt[nf + c, f] = jaf[c, f]
    rhs = np.empty(nf + na)
    rhs[:nf] = b1
    rhs[nf:] = b2
    return solve_kernel(kkt, rhs)


@njit(cache=True)
def _residual(grad, jac, lengths, lcmd, free_idx, act_idx, t_a):
    nf, na = free_idx.shape[0], act_idx.shape[0]
    r1 = np.empty(nf)
    r2 = np.empty(na)
    for f in range(nf):
        j = free_idx[f]
        s = grad[j]
        for c in range(na):
            s += jac[act_idx[c], j] * t_a[c]
        r1[f] = s
    for c in range(na):
        r2[c] = lengths[act_idx[c]] - lcmd[act_idx[c]]
    return r1, r2


@njit(cache=True)
def _free_jacobian(jac, free_idx, act_idx):
    out = np.empty((act_idx.shape[0], free_idx.shape[0]))
    for c in range(act_idx.shape[0]):
        for f in range(free_idx.shape[0]):
            out[c, f] = jac[act_idx[c], free_idx[f]]
    return out


@njit(cache=True)
def _absmax(v):
    m = 0.0
    for x in v:
        if abs(x) > m:
            m = abs(x)
    return m


@njit(cache=True)
def _ratio_test(q, free_idx, dq, lim):
    """Find the longest step along ``dq`` that keeps every free joint within its range.

    Returns the index into ``free_idx`` of the first joint to reach its stop (-1 if none)
    and the step fraction at which it does (``inf`` if none).
    """
    j_hit, room_min = -1, np.inf
    for f in range(free_idx.shape[0]):
        x = q[free_idx[f]]
        if dq[f] > 0:
            room = (lim - x) / dq[f]
        elif dq[f] < 0:
            room = (-lim - x) / dq[f]
        else:
            room = np.inf
        if room < room_min:
            room_min, j_hit = room, f
    return j_hit, room_min


@njit(cache=True)
def newton_kernel(q_in, active, stop_sign, lcmd, params, tol_eq, tol_len, max_iter):
    """Run Newton on the KKT equations for a fixed active set.

    Parameters
    ----------
    q_in : ndarray (2N,)
        Start [rad]; joints on a stop are moved onto it, the others into the range.
    active : ndarray (C,) of bool
        Cables held at their commanded length.
    stop_sign : ndarray (2N,) of int64
        +1 / -1 for joints held on their upper / lower stop, else 0.
    lcmd : ndarray (C,)
        Commanded lengths [m].
    params : KernelParams
    tol_eq, tol_len : float
        Equilibrium [N m] and length [m] tolerances; the iteration stops at 5 % of them.
    max_iter : int

    Returns
    -------
    NewtonResult
    """
    lim = params.joint_limit_rad
    n_j = q_in.shape[0]
    q = q_in.copy()
    free_idx = np.flatnonzero(stop_sign == 0)
    act_idx = np.flatnonzero(active)
    nf, na = free_idx.shape[0], act_idx.shape[0]
    for j in range(n_j):
        if stop_sign[j] != 0:
            q[j] = stop_sign[j] * lim
        else:
            q[j] = min(max(q[j], -lim), lim)
    ev = evaluate_kernel(q, params, HESSIAN)
    jaf = _free_jacobian(ev.jac, free_idx, act_idx)
    t_a = np.zeros(na)
    if na > 0:
        rhs = np.empty(nf)
        for f in range(nf):
            rhs[f] = -ev.grad[free_idx[f]]
        if nf > 0:  # least-squares tensions: (J J^T) t = -J g
            t_a = solve_kernel(jaf @ jaf.T, jaf @ rhs)
    r1, r2 = _residual(ev.grad, ev.jac, ev.lengths_m, lcmd, free_idx, act_idx, t_a)
    t_full = np.zeros(lcmd.shape[0])
    kkt = np.zeros((nf + na, nf + na))
    for it in range(1, max_iter + 1):
        if _absmax(r1) <= 0.05 * tol_eq and _absmax(r2) <= 0.05 * tol_len:
            return NewtonResult(q, t_a, it - 1, NEWTON_CONVERGED, -1)
        t_full[:] = 0.0
        for c in range(na):
            t_full[act_idx[c]] = t_a[c]
        hl_all = lagrangian_hessian_kernel(ev.hess, ev.cable_hess_blocks, t_full)
        hl = np.empty((nf, nf))
        for f in range(nf):
            for g in range(nf):
                hl[f, g] = hl_all[free_idx[f], free_idx[g]]
        factored, ell, sigma = _augmented_factor(hl, jaf)
        if factored:
            shift = 0.0  # the cheap sufficient test: no shift, the pure Newton step
        else:
            shift = _inertia_shift(_reduced_hessian(hl, jaf))
        step = _kkt_step(hl, jaf, shift, factored, ell, sigma, r1, r2, kkt)
        dq = step[:nf]
        dt = step[nf:]
        big = _absmax(dq)
        scale = 1.0 if big <= MAX_NEWTON_STEP_RAD else MAX_NEWTON_STEP_RAD / big
        j_hit, room_min = _ratio_test(q, free_idx, dq, lim)
        if j_hit >= 0 and room_min < scale:
            for f in range(nf):
                q[free_idx[f]] += room_min * dq[f]
            joint = free_idx[j_hit]
            q[joint] = lim if dq[j_hit] > 0 else -lim
            for f in range(nf):
                q[free_idx[f]] = min(max(q[free_idx[f]], -lim), lim)
            return NewtonResult(q, t_a + room_min * dt, it, NEWTON_HIT, joint)
        penalty = 1.0 + 2.0 * _absmax(t_a)
        if shift > 0:
            merit0 = ev.energy_J + penalty * np.sum(np.abs(r2))
        else:
            merit0 = np.sum(r1**2) + np.sum((KAPPA_N * r2) ** 2)
        q_try = q.copy()
        for _ in range(30):
            for j in range(n_j):
                q_try[j] = q[j]
            for f in range(nf):
                q_try[free_idx[f]] += scale * dq[f]
            ev_t = evaluate_kernel(q_try, params, HESSIAN)
            t_try = t_a + scale * dt
            r1_t, r2_t = _residual(
                ev_t.grad, ev_t.jac, ev_t.lengths_m, lcmd, free_idx, act_idx, t_try
            )
            if shift > 0:
                merit = ev_t.energy_J + penalty * np.sum(np.abs(r2_t))
            else:
                merit = np.sum(r1_t**2) + np.sum((KAPPA_N * r2_t) ** 2)
            if merit < merit0 or scale < 1e-6:
                break
            scale *= 0.5
        q = q_try.copy()
        ev = ev_t
        jaf = _free_jacobian(ev.jac, free_idx, act_idx)
        t_a, r1, r2 = t_try, r1_t, r2_t
    return NewtonResult(q, t_a, max_iter, NEWTON_FAILED, -1)


#: Outcomes of :func:`active_set_decision`.
SET_DONE, SET_CHANGED, SET_FAILED = 0, 1, 2


@njit(cache=True)
def active_set_decision(
    q, active, stop_sign, lcmd, params, seen, n_seen, tol_eq, tol_len, tol_mult, tol_limit
):
    """Decide the active set at a converged Newton point ``q``: done, changed or failed.

    The primal-dual rules of :func:`active_set_kernel`: a repeated active set fails
    (cycling, recorded in ``seen``); a taut cable or stop with a clearly negative
    multiplier is released; else the cable most over its command becomes taut; else the
    point is done if it is within the joint limits.

    Parameters
    ----------
    q : ndarray (2N,)
        The Newton solution [rad].
    active, stop_sign : ndarray (C,) of bool, ndarray (2N,) of int64
        The active set, changed in place when a cable or stop is added or released.
    lcmd : ndarray (C,)
        Commanded lengths [m].
    params : KernelParams
    seen : ndarray (K, C + 2N) of int64
        The active sets met so far (rows ``:n_seen``); the current one is added.
    n_seen : int
    tol_eq, tol_len, tol_mult, tol_limit : float
        The acceptance thresholds of :class:`serpentail.Tolerances` [N m, m, -, rad].

    Returns
    -------
    decision : int
        :data:`SET_DONE`, :data:`SET_CHANGED` or :data:`SET_FAILED`.
    n_seen : int
        Rows of ``seen`` in use now.
    """
    n_c, n_j = lcmd.shape[0], q.shape[0]
    key = np.empty(n_c + n_j, dtype=np.int64)
    for c in range(n_c):
        key[c] = 1 if active[c] else 0
    for j in range(n_j):
        key[n_c + j] = stop_sign[j]
    for s in range(n_seen):
        if np.all(seen[s] == key):
            return SET_FAILED, n_seen  # cycling
    if n_seen < seen.shape[0]:
        seen[n_seen] = key
        n_seen += 1
    ev = evaluate_kernel(q, params, GRADIENT)
    grad, lengths = ev.grad, ev.lengths_m
    normals = constraint_normals_kernel(ev.jac, active, stop_sign)
    n_a = int(np.sum(active))
    stops = np.flatnonzero(stop_sign)
    if normals.shape[0] > 0:
        signed, _ = least_squares_kernel(np.ascontiguousarray(normals.T), -grad)
        if np.min(signed) < -tol_mult:
            lam, _ = multipliers_kernel(grad, normals)
            bal = grad + normals.T @ lam
            if _absmax(bal) > 0.05 * tol_eq:  # dependent normals may admit lam >= 0
                worst = int(np.argmin(signed))
                if worst < n_a:
                    active[np.flatnonzero(active)[worst]] = False
                else:
                    stop_sign[stops[worst - n_a]] = 0
                return SET_CHANGED, n_seen
    c_worst, excess = -1, -np.inf
    for c in range(n_c):
        if not active[c] and lengths[c] - lcmd[c] > excess:
            excess, c_worst = lengths[c] - lcmd[c], c
    if c_worst >= 0 and excess > tol_len:
        active[c_worst] = True
        return SET_CHANGED, n_seen
    if _absmax(q) > params.joint_limit_rad + tol_limit:
        return SET_FAILED, n_seen
    return SET_DONE, n_seen


@njit(cache=True)
def active_set_kernel(
    q, active_in, stop_in, lcmd, params, tol_eq, tol_len, tol_mult, tol_limit, max_changes
):
    """Run the primal-dual active-set loop around :func:`newton_kernel`.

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
    n_seen = np.int64(0)  # not the literal 0: numba would compile a second signature
    while n_changes <= max_changes:
        nr = newton_kernel(q, active, stop_sign, lcmd, params, tol_eq, tol_len, NEWTON_MAX_ITER)
        nit += nr.nit
        if nr.status == NEWTON_FAILED:
            return ActiveSetResult(nr.q, active, stop_sign, False, nit)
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


@njit(cache=True)
def guess_active_set_kernel(q, lcmd, params, length_tol, limit_tol, prune):
    """Read an active set off a point.

    Cables within ``length_tol`` [m] of their command and joints within ``limit_tol``
    [rad] of a stop; with ``prune``, only those of them that carry load in the
    non-negative least-squares balance of the gradient.

    Returns
    -------
    ActiveSetGuess
    """
    lim = params.joint_limit_rad
    ev = evaluate_kernel(q, params, GRADIENT)
    grad, lengths = ev.grad, ev.lengths_m
    n_c, n_j = lcmd.shape[0], q.shape[0]
    active = np.zeros(n_c, dtype=np.bool_)
    stop_sign = np.zeros(n_j, dtype=np.int64)
    for c in range(n_c):
        active[c] = lengths[c] >= lcmd[c] - length_tol
    for j in range(n_j):
        if abs(q[j]) >= lim - limit_tol:
            stop_sign[j] = 1 if q[j] > 0 else -1
    if prune:
        normals = constraint_normals_kernel(ev.jac, active, stop_sign)
        if normals.shape[0] > 0:
            lam = nnls_kernel(np.ascontiguousarray(normals.T), -grad, 50 * normals.shape[0])
            act_idx = np.flatnonzero(active)
            stops = np.flatnonzero(stop_sign)
            for k in range(act_idx.shape[0]):
                if lam[k] <= 0:
                    active[act_idx[k]] = False
            for k in range(stops.shape[0]):
                if lam[act_idx.shape[0] + k] <= 0:
                    stop_sign[stops[k]] = 0
    return ActiveSetGuess(active, stop_sign)
