"""Compiled primal-dual interior-point method for the statics (a globalised cold solve).

The statics are a local minimum of the potential ``V(q)`` subject to ``L_c(q) <= L_cmd,c``
for every cable and ``-limit <= q_m <= limit`` for every joint (docs/model.md).  The
active-set Newton method (:mod:`serpentail.kernels.newton`) guesses which constraints
hold and changes one at a time; from a poor guess on a long or strongly bent tail that
takes many restarts, or fails.  This kernel treats every constraint at once, as a
log-barrier problem with slacks ``s = L_cmd - L(q) >= 0`` and the tensions as their
multipliers:

    minimise  V(q) - mu sum log s - mu sum log(limit + q) - mu sum log(limit - q)
    subject to  L(q) - L_cmd + s = 0,

for a decreasing barrier parameter ``mu`` [J] (Fiacco and McCormick's monotone rule, as
in IPOPT: ``mu <- max(MU_END_J, min(MU_FACTOR mu, mu^MU_POWER))`` once the barrier
problem is solved to ``KAPPA_EPS mu``).  Each iteration is one primal-dual Newton step:

* the bound and slack multipliers are eliminated, which leaves one symmetric ``(2N, 2N)``
  system ``(W + Sigma_q + J^T Sigma_s J + delta I) dq = rhs``, with ``W`` the exact
  Hessian of the Lagrangian, ``Sigma_q = z / gap`` for the joint bounds and ``Sigma_s =
  T / s`` for the cables;
* where that matrix is not positive definite, ``delta`` grows until it is (IPOPT's
  inertia correction), so every step descends the barrier problem and the iteration is
  drawn to minima, not to saddles or maxima;
* the step keeps ``s``, ``T``, the joint gaps and their multipliers positive (fraction to
  the boundary, :data:`TAU`), moves no joint by more than
  :data:`MAX_STEP_RAD`, and is accepted on the exact l1 merit function
  ``phi = barrier + nu ||L - L_cmd + s||_1`` with Armijo's condition.

The kernel returns where it ended, the tensions, and the active set it reads off the end
point: a cable is taut where its tension exceeds its slack times :data:`SPLIT_N_PER_M`,
a joint is on a stop where the stop's multiplier exceeds the gap times
:data:`SPLIT_NM_PER_RAD2`.  At ``mu = 1e-8 J`` this splits a constraint carrying more than
1e-4 N (N m) from one clear by more than 0.1 mm (1e-4 rad).  The caller then polishes
the point with the active-set Newton method, whose result is checked like any other.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .cholesky import cho_solve_kernel, cholesky_kernel
from .energy import ENERGY, HESSIAN, evaluate_kernel, lagrangian_hessian_kernel
from .results import InteriorResult

__all__ = [
    "interior_point_kernel",
    "INTERIOR_CONVERGED",
    "INTERIOR_FAILED",
    "MU_START_J",
    "MU_END_J",
    "MAX_STEP_RAD",
]

INTERIOR_CONVERGED, INTERIOR_FAILED = 0, 1

#: First barrier parameter [J]: a tension of 10 N over the first slack, SLACK_MIN_M.
MU_START_J = 1e-1
#: Last barrier parameter [J]: once its barrier problem is solved, the kernel stops
#: and hands over to the polish.
MU_END_J = 1e-10
#: Monotone barrier update: ``mu <- min(MU_FACTOR mu, mu ** MU_POWER)``.
MU_FACTOR, MU_POWER = 0.2, 1.5
#: A barrier problem counts as solved when its scaled error is below this times ``mu``.
KAPPA_EPS = 10.0
#: Fraction to the boundary: a step closes at most this much of any gap.  Fixed, not
#: IPOPT's ``max(0.99, 1 - mu)``: ``mu`` here is in J, far below 1, and a gap closed to
#: ``mu`` of itself would be lost in the round-off of the joint angle.
TAU = 0.99
#: Largest joint move of one step [rad].
MAX_STEP_RAD = 0.2
#: Weight of cable-length residuals against moment residuals in the error [N].
FORCE_SCALE_N = 100.0
#: Joints start at least this fraction of the limit inside their range.
BOUND_PUSH = 1e-2
#: Slacks start at least at this [m].
SLACK_MIN_M = 1e-2
#: Armijo's constant and the most step halvings.
ARMIJO, MAX_HALVINGS = 1e-4, 40
#: Steps recomputed with a larger regularisation when no step length is acceptable.
MAX_REGULARIZATIONS = 6
#: Saddles of the barrier problem left at most this many times, by a step of this
#: length [rad] along the least eigenvector, and the least barrier parameter then [J].
MAX_ESCAPES, ESCAPE_STEP_RAD, MU_ESCAPE_J = 2, 0.05, 1e-4
#: An eigenvector this close to orthogonal to the step's right-hand side (relative to
#: its norm) is one the steps cannot follow.
BLIND_REL = 1e-9
#: A point whose error is below this [N m, J] and whose condensed matrix needed the
#: inertia correction is a saddle (near a minimum the matrix is positive definite), even
#: before the last barrier problem is solved.
SADDLE_ERR = 1e-6
#: The last barrier problem counts as solved at this error [N m, J] if round-off keeps
#: it from ``KAPPA_EPS * MU_END_J`` (long tails: sums over 160 joints); the polish and
#: the self-check decide the rest.
CONVERGED_ERR = 1e-7
#: Below this barrier parameter [J], a step that round-off keeps from being accepted
#: ends the method as converged (the polish and the self-check decide).
MU_STALL_J = 1e-8
#: The filter's margins and switching exponents (IPOPT's defaults).
GAMMA_THETA, GAMMA_PHI, S_THETA, S_PHI = 1e-5, 1e-5, 1.1, 2.3
#: Active-set split of the end point: taut where ``T > SPLIT_N_PER_M * s`` [N/m], on a
#: stop where ``z > SPLIT_NM_PER_RAD2 * gap`` [N m / rad^2].
SPLIT_N_PER_M = 1.0
SPLIT_NM_PER_RAD2 = 1.0


@njit(cache=True)
def _barrier(energy, s, gl, gu, mu):
    """Return the barrier function [J] at slacks ``s`` and joint gaps ``gl``, ``gu``."""
    phi = energy
    for i in range(s.shape[0]):
        phi -= mu * np.log(s[i])
    for j in range(gl.shape[0]):
        phi -= mu * (np.log(gl[j]) + np.log(gu[j]))
    return phi


@njit(cache=True)
def _in_filter(filt, n_filt, theta, phi):
    """Whether ``(theta, phi)`` is dominated by a pair in the filter (rows ``:n_filt``)."""
    for k in range(n_filt):
        if theta >= filt[k, 0] and phi >= filt[k, 1]:
            return True
    return False


@njit(cache=True)
def _max_step(x, dx, tau):
    """Largest ``alpha <= 1`` with ``x + alpha dx >= (1 - tau) x`` (``x > 0``)."""
    alpha = 1.0
    for i in range(x.shape[0]):
        if dx[i] < 0.0:
            a = -tau * x[i] / dx[i]
            if a < alpha:
                alpha = a
    return alpha


@njit(cache=True)
def _error(grad, jac, t, zl, zu, r_p, s, gl, gu, mu):
    """Scaled KKT error of the barrier problem at ``mu`` (0 for the original problem)."""
    n_j, n_c = grad.shape[0], s.shape[0]
    err = 0.0
    for j in range(n_j):
        d = grad[j] - zl[j] + zu[j]
        for c in range(n_c):
            d += jac[c, j] * t[c]
        err = max(err, abs(d))
        err = max(err, abs(gl[j] * zl[j] - mu), abs(gu[j] * zu[j] - mu))
    for c in range(n_c):
        err = max(err, FORCE_SCALE_N * abs(r_p[c]), abs(s[c] * t[c] - mu))
    return err


@njit(cache=True)
def _condensed(ev, t, s, zl, zu, gl, gu, r_p, mu, k_mat, rhs):
    """Fill ``(W + Sigma_q + J^T Sigma_s J)`` and the right-hand side; return max |W_ii|."""
    n_j, n_c = gl.shape[0], s.shape[0]
    w = lagrangian_hessian_kernel(ev.hess, ev.cable_hess_blocks, t)
    big = 1.0
    for i in range(n_j):
        for j in range(n_j):
            k_mat[i, j] = w[i, j]
        k_mat[i, i] += zl[i] / gl[i] + zu[i] / gu[i]
        big = max(big, abs(w[i, i]))
    for c in range(n_c):
        sig = t[c] / s[c]
        for i in range(n_j):
            a = ev.jac[c, i]
            if a == 0.0:
                continue
            a *= sig
            for j in range(n_j):
                k_mat[i, j] += a * ev.jac[c, j]
    _rhs(ev, t, s, gl, gu, r_p, mu, rhs)
    return big


@njit(cache=True)
def _rhs(ev, t, s, gl, gu, r_p, mu, rhs):
    """Fill the condensed system's right-hand side (the matrix does not depend on ``mu``)."""
    for j in range(gl.shape[0]):
        d = ev.grad[j] - mu / gl[j] + mu / gu[j]  # the barrier gradient, with T below
        for c in range(s.shape[0]):
            d += ev.jac[c, j] * (t[c] * r_p[c] / s[c] + mu / s[c])
        rhs[j] = -d


@njit(cache=True)
def _factor(k_mat, big, delta_last, delta_floor):
    """Inertia correction: the least ``delta >= delta_floor`` (0, else growing) that factors."""
    if delta_floor == 0.0:
        ok, ell = cholesky_kernel(k_mat, 0.0)
        if ok:
            return True, ell, 0.0
        delta = 1e-4 * big if delta_last == 0.0 else max(1e-20 * big, delta_last / 3.0)
    else:
        delta = delta_floor
    while delta < 1e40:
        ok, ell = cholesky_kernel(k_mat, -delta)
        if ok:
            return True, ell, delta
        delta *= 8.0
    return False, ell, delta


@njit(cache=True)
def _on_mirror(q, mirror_signs):
    """Whether ``q`` is its own image under one of the mirrors (rows of signs) to 1e-12 rad."""
    for m in range(mirror_signs.shape[0]):
        same = True
        for j in range(q.shape[0]):
            if abs(mirror_signs[m, j] * q[j] - q[j]) > 1e-12:
                same = False
                break
        if same:
            return True
    return False


@njit(cache=True)
def _escape(k_mat, q, lim, rhs, blind_only):
    """Step off a saddle of the barrier problem, if ``k_mat`` says it is one.

    ``k_mat`` is the condensed matrix at the point ``q``: positive definite at a minimum
    of the barrier problem.  Otherwise ``q`` moves along the eigenvector of its least
    eigenvalue, scaled so that its largest component (the first of equal ones) is
    :data:`ESCAPE_STEP_RAD`, positive, and stays inside the joint range.  With
    ``blind_only`` (a barrier problem solved before the last), only if that eigenvector is
    orthogonal to the step's right-hand side ``rhs`` within :data:`BLIND_REL`: a saddle
    the Newton steps cannot leave by themselves, such as the mirror plane of a symmetric
    command (their steps keep the symmetry).  Returns whether it moved.
    """
    ok, _ = cholesky_kernel(k_mat, 0.0)
    if ok:
        return False
    w, v = np.linalg.eigh(0.5 * (k_mat + k_mat.T))
    if w[0] >= 0.0:
        return False
    n_j = q.shape[0]
    if blind_only:
        along, norm = 0.0, 0.0
        for j in range(n_j):
            along += v[j, 0] * rhs[j]
            norm += rhs[j] * rhs[j]
        if abs(along) > BLIND_REL * np.sqrt(norm):
            return False  # the steps see the negative curvature: they leave by themselves
    k_big, big = 0, 0.0
    for j in range(n_j):
        if abs(v[j, 0]) > big * (1.0 + 1e-9):
            k_big, big = j, abs(v[j, 0])
    scale = ESCAPE_STEP_RAD / v[k_big, 0]  # the largest component moves by the step
    edge = (1.0 - BOUND_PUSH) * lim
    for j in range(n_j):
        q[j] = min(max(q[j] + scale * v[j, 0], -edge), edge)
    return True


@njit(cache=True)
def _direction(ev, ell, rhs, t, s, zl, zu, gl, gu, r_p, mu, ds, dt, dzl, dzu):
    """Solve for the step; return ``(dq, alpha, alpha_d, slope)``.

    ``alpha`` and ``alpha_d`` are the longest primal and dual steps the fraction to the
    boundary and :data:`MAX_STEP_RAD` allow; ``slope`` is the barrier's derivative along
    the primal step.  ``ds``, ``dt``, ``dzl``, ``dzu`` are filled.
    """
    n_j, n_c = gl.shape[0], s.shape[0]
    dq = cho_solve_kernel(ell, rhs)
    for c in range(n_c):
        jdq = 0.0
        for j in range(n_j):
            jdq += ev.jac[c, j] * dq[j]
        ds[c] = -r_p[c] - jdq
        dt[c] = (mu - s[c] * t[c] - t[c] * ds[c]) / s[c]  # s dT + T ds = mu - s T
    for j in range(n_j):
        dzl[j] = (mu - gl[j] * zl[j] - zl[j] * dq[j]) / gl[j]
        dzu[j] = (mu - gu[j] * zu[j] + zu[j] * dq[j]) / gu[j]
    alpha = min(_max_step(s, ds, TAU), _max_step(gl, dq, TAU), _max_step(gu, -dq, TAU))
    big_dq = 0.0
    for j in range(n_j):
        big_dq = max(big_dq, abs(dq[j]))
    if big_dq * alpha > MAX_STEP_RAD:
        alpha = MAX_STEP_RAD / big_dq
    alpha_d = min(_max_step(t, dt, TAU), _max_step(zl, dzl, TAU), _max_step(zu, dzu, TAU))
    slope = 0.0
    for j in range(n_j):
        slope += (ev.grad[j] - mu / gl[j] + mu / gu[j]) * dq[j]
    for c in range(n_c):
        slope -= mu * ds[c] / s[c]
    return dq, alpha, alpha_d, slope


@njit(cache=True)
def _line_search(state, dq, ds, alpha, slope, theta0, phi0, bounds, filt, n_filt, trial):
    """Filter line search (IPOPT's, without its restoration phase).

    ``theta`` is the cable-length violation [J at FORCE_SCALE_N], ``phi`` the barrier
    [J]; a trial point is accepted if the filter does not dominate it and it improves
    one of them enough, or, close to feasibility along a descent direction, if it meets
    Armijo's condition on ``phi`` (an "f-type" step, which does not grow the filter).
    Returns ``(accepted, f_type, alpha)``; ``trial`` holds the accepted point.
    """
    q, s, gl, gu, lcmd, params, mu = state
    theta_min, theta_max = bounds
    q_try, gl_try, gu_try, s_try = trial
    n_j, n_c = q.shape[0], s.shape[0]
    for _ in range(MAX_HALVINGS):
        for j in range(n_j):
            q_try[j] = q[j] + alpha * dq[j]
            gl_try[j] = gl[j] + alpha * dq[j]
            gu_try[j] = gu[j] - alpha * dq[j]
        for c in range(n_c):
            s_try[c] = s[c] + alpha * ds[c]
        ev_t = evaluate_kernel(q_try, params, ENERGY)
        theta = 0.0
        for c in range(n_c):
            theta += FORCE_SCALE_N * abs(ev_t.lengths_m[c] - lcmd[c] + s_try[c])
        phi = _barrier(ev_t.energy_J, s_try, gl_try, gu_try, mu)
        if theta <= theta_max and not _in_filter(filt, n_filt, theta, phi):
            switching = slope < 0.0 and alpha * (-slope) ** S_PHI > theta0**S_THETA
            if theta0 <= theta_min and switching:
                if phi <= phi0 + ARMIJO * alpha * slope:
                    return True, True, alpha
            elif theta <= (1.0 - GAMMA_THETA) * theta0 or phi <= phi0 - GAMMA_PHI * theta0:
                return True, False, alpha
        alpha *= 0.5
    return False, False, alpha


@njit(cache=True)
def _accept(trial, state, dual_step, alpha_d, lcmd, params):
    """Move to the accepted trial point and the dual step; return the evaluation there."""
    q_try, gl_try, gu_try, s_try = trial
    q, s, t, gl, gu, zl, zu, r_p = state
    dt, dzl, dzu = dual_step
    lim = params.joint_limit_rad
    for j in range(q.shape[0]):
        q[j] = min(max(q_try[j], -lim), lim)
        gl[j] = gl_try[j]  # kept apart from q: a gap far below q's round-off is exact
        gu[j] = gu_try[j]
        zl[j] += alpha_d * dzl[j]
        zu[j] += alpha_d * dzu[j]
    for c in range(s.shape[0]):
        s[c] = s_try[c]
        t[c] += alpha_d * dt[c]
    ev = evaluate_kernel(q, params, HESSIAN)
    for c in range(s.shape[0]):
        r_p[c] = ev.lengths_m[c] - lcmd[c] + s[c]
    return ev


@njit(cache=True)
def _restart(q, ev, lcmd, lim, mu, s, t, gl, gu, zl, zu, r_p):
    """Set the slacks, gaps and multipliers at ``q`` for barrier parameter ``mu``.

    Slacks at least :data:`SLACK_MIN_M` and their present value, multipliers at least
    ``mu`` over their slack or gap (all of them positive).
    """
    for j in range(q.shape[0]):
        gl[j] = lim + q[j]
        gu[j] = lim - q[j]
        zl[j] = max(zl[j], mu / gl[j])
        zu[j] = max(zu[j], mu / gu[j])
    for c in range(lcmd.shape[0]):
        s[c] = max(lcmd[c] - ev.lengths_m[c], s[c], SLACK_MIN_M if t[c] == 0.0 else 0.0)
        t[c] = max(t[c], mu / s[c])
        r_p[c] = ev.lengths_m[c] - lcmd[c] + s[c]


@njit(cache=True)
def _read_active_set(t, s, zl, zu, gl, gu):
    """Split the constraints at the end point (:data:`SPLIT_N_PER_M`, ...)."""
    active = np.zeros(s.shape[0], dtype=np.bool_)
    stop_sign = np.zeros(gl.shape[0], dtype=np.int64)
    for c in range(s.shape[0]):
        active[c] = t[c] > SPLIT_N_PER_M * s[c]
    for j in range(gl.shape[0]):
        if zu[j] > SPLIT_NM_PER_RAD2 * gu[j]:
            stop_sign[j] = 1
        elif zl[j] > SPLIT_NM_PER_RAD2 * gl[j]:
            stop_sign[j] = -1
    return active, stop_sign


@njit(cache=True)
def interior_point_kernel(q0, lcmd, params, max_iter, mirror_signs):
    """Run the primal-dual interior-point method from ``q0`` (see the module).

    Parameters
    ----------
    q0 : ndarray (2N,)
        Start [rad]; moved at least ``BOUND_PUSH * limit`` inside the joint range.
    lcmd : ndarray (C,)
        Commanded lengths [m].
    params : KernelParams
    max_iter : int
        Newton steps allowed.
    mirror_signs : ndarray (M, 2N)
        The joint-angle signs of the design's mirrors that leave the command unchanged
        (:func:`serpentail.statics.symmetry.command_mirrors`; ``(0, 2N)`` for none).  Only
        on such a mirror plane are the steps blind to a saddle before the last barrier
        problem (:func:`_escape`), so only there is it looked for early.

    Returns
    -------
    InteriorResult
    """
    lim = params.joint_limit_rad
    n_j, n_c = q0.shape[0], lcmd.shape[0]
    q = np.empty(n_j)
    for j in range(n_j):
        q[j] = min(max(q0[j], -lim + BOUND_PUSH * lim), lim - BOUND_PUSH * lim)
    mu = MU_START_J
    ev = evaluate_kernel(q, params, HESSIAN)
    s, t, r_p = np.zeros(n_c), np.zeros(n_c), np.empty(n_c)
    gl, gu, zl, zu = np.empty(n_j), np.empty(n_j), np.zeros(n_j), np.zeros(n_j)
    _restart(q, ev, lcmd, lim, mu, s, t, gl, gu, zl, zu, r_p)
    filt = np.empty((max_iter + 1, 2))
    n_filt = np.int64(0)  # not the literal 0: numba would compile _in_filter twice
    theta_max, theta_min, delta_last, delta_prev = -1.0, 0.0, 0.0, 0.0
    k_mat, rhs = np.empty((n_j, n_j)), np.empty(n_j)
    trial = (np.empty(n_j), np.empty(n_j), np.empty(n_j), np.empty(n_c))
    ds, dt, dzl, dzu = np.empty(n_c), np.empty(n_c), np.empty(n_j), np.empty(n_j)
    nit, escapes, stalled, status = 0, 0, False, INTERIOR_FAILED
    while nit < max_iter:
        err = _error(ev.grad, ev.jac, t, zl, zu, r_p, s, gl, gu, mu)
        big = _condensed(ev, t, s, zl, zu, gl, gu, r_p, mu, k_mat, rhs)
        level_solved = err <= KAPPA_EPS * mu
        solved = mu <= MU_END_J and err <= max(KAPPA_EPS * mu, CONVERGED_ERR)
        # a solved barrier problem, or a point close to stationary, whose last step
        # needed the inertia correction may be a saddle: _escape decides (before the last
        # barrier problem, only a saddle the steps are blind to)
        near = solved or stalled or (delta_prev > 0.0 and err <= SADDLE_ERR)
        early = delta_prev > 0.0 and level_solved and not near and _on_mirror(q, mirror_signs)
        if near or early:
            if escapes < MAX_ESCAPES and _escape(k_mat, q, lim, rhs, early):
                escapes += 1  # a saddle of the barrier problem: off it, and on
                mu, n_filt, stalled = max(mu, MU_ESCAPE_J), np.int64(0), False
                ev = evaluate_kernel(q, params, HESSIAN)
                _restart(q, ev, lcmd, lim, mu, s, t, gl, gu, zl, zu, r_p)
                continue
            if solved or stalled:
                status = INTERIOR_CONVERGED
                break
        # barrier update, possibly several times at once (IPOPT's "fast" update)
        if level_solved and mu > MU_END_J:
            while err <= KAPPA_EPS * mu and mu > MU_END_J:
                mu = max(MU_END_J, min(MU_FACTOR * mu, mu**MU_POWER))
                err = _error(ev.grad, ev.jac, t, zl, zu, r_p, s, gl, gu, mu)
            n_filt = np.int64(0)  # a new barrier problem: a new filter
            if mu <= MU_END_J and err <= max(KAPPA_EPS * mu, CONVERGED_ERR):
                continue  # the last one is solved already: to the final test above
            _rhs(ev, t, s, gl, gu, r_p, mu, rhs)
        nit += 1
        theta0 = 0.0
        for c in range(n_c):
            theta0 += FORCE_SCALE_N * abs(r_p[c])
        phi0 = _barrier(ev.energy_J, s, gl, gu, mu)
        if theta_max < 0.0:
            theta_max, theta_min = 1e4 * max(1.0, theta0), 1e-4 * max(1.0, theta0)
        accepted, f_type, alpha, alpha_d, delta_floor = False, False, 0.0, 0.0, 0.0
        for _attempt in range(MAX_REGULARIZATIONS):
            ok, ell, delta = _factor(k_mat, big, delta_last, delta_floor)
            if not ok:
                break
            if _attempt == 0:
                delta_prev = delta
            if delta > 0.0:
                delta_last = delta
            dq, alpha, alpha_d, slope = _direction(
                ev, ell, rhs, t, s, zl, zu, gl, gu, r_p, mu, ds, dt, dzl, dzu
            )
            accepted, f_type, alpha = _line_search(
                (q, s, gl, gu, lcmd, params, mu), dq, ds, alpha, slope, theta0, phi0,
                (theta_min, theta_max), filt, n_filt, trial,
            )  # fmt: skip
            if accepted:
                break
            # no acceptable step: a more regularised, shorter, more gradient-like one
            delta_floor = max(8.0 * delta, 1e-4 * big)
        if not accepted:
            if mu <= MU_STALL_J:  # round-off stalls the last barrier problems: done
                stalled = True
                continue
            break
        if not f_type and n_filt < filt.shape[0]:
            filt[n_filt, 0] = (1.0 - GAMMA_THETA) * theta0
            filt[n_filt, 1] = phi0 - GAMMA_PHI * theta0
            n_filt += 1
        ev = _accept(trial, (q, s, t, gl, gu, zl, zu, r_p), (dt, dzl, dzu), alpha_d, lcmd, params)
    active, stop_sign = _read_active_set(t, s, zl, zu, gl, gu)
    return InteriorResult(q, t, active, stop_sign, status, nit, mu)
