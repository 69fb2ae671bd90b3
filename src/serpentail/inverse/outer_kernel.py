"""The inverse solver's outer iteration, compiled: restoration, then the descent of sum T^2.

The compiled counterpart of the loop documented in :mod:`serpentail.inverse.solver`
(``_outer``): Levenberg-Marquardt in the tensions toward the target through stable
equilibria (:func:`restore_kernel`), then steps toward the least-tension member of the
family, each followed by a few restoring steps (:func:`outer_kernel`).  Every step is the
same sequence of compiled calls the Python loop made, so one cold inverse solve pays one
Python call for its whole search instead of several per step:
:func:`serpentail.inverse.forced_kernel.forced_newton_kernel` (the tail held by the
tensions, with ``dq/dT``), :func:`serpentail.inverse.target_kernel.target_kernel` (the
target and its Jacobian), the step's program
(:func:`serpentail.inverse.qp.least_tensions_kernel`) and the statics' reduced-Hessian
stability test (:func:`serpentail.kernels.linalg.reduced_hessian_margin_kernel`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from ..kernels.linalg import (
    constraint_normals_kernel,
    is_positive_definite_kernel,
    min_norm_lstsq_kernel,
    null_space_kernel,
    solve_kernel,
)
from .forced_kernel import forced_newton_kernel
from .qp import least_tensions_kernel, wrong_sign_bound
from .target_kernel import target_kernel

__all__ = ["OuterSettings", "outer_kernel", "restore_kernel", "warm_kernel"]


class OuterSettings(NamedTuple):
    """The outer iteration's constants (``serpentail.inverse.solver``'s module constants)."""

    limit_rad: float
    forced_tol_Nm: float
    newton_step_rad: float
    newton_iterations: int
    max_step_rad: float
    strong_tension_N: float
    stability_margin: float
    lm_damping_start: float
    lm_damping_min: float
    lm_tries: int
    lm_stall_rtol: float
    max_outer: int
    restore_steps: int
    restore_damping: float
    step_tol_N: float
    min_tangent_fraction: float
    fd_step_N: float


@njit(cache=True)
def _linearised(fr, tg):
    """Residual ``p - h(q)`` (m,) and its derivative in the tensions (m, C)."""
    h0, jac0 = target_kernel(
        fr.q,
        tg.disk_to_joint_m,
        tg.joint_to_disk_m,
        tg.kind,
        tg.with_axis,
        tg.masses,
        tg.com_offset,
        tg.ends,
    )
    h = tg.select @ h0
    jh = tg.select @ jac0
    return tg.value - h, jh @ fr.dq_dt


@njit(cache=True)
def _stable(fr, t, st):
    """Apply the statics' reduced-Hessian test, the tensioned cables commanded taut.

    The decision of :func:`serpentail.kernels.linalg.reduced_hessian_margin_kernel`
    (smallest eigenvalue on the tangent space of the strong constraints above
    ``stability_margin``), taken by a Cholesky factorisation of the reduced Hessian
    shifted by the margin instead of its eigenvalues: the same test, cheaper.
    """
    strong = st.strong_tension_N
    n = fr.q.shape[0]
    signs = np.zeros(n, dtype=np.int64)
    for m in range(n):
        if fr.stop_reactions_Nm[m] > strong:
            signs[m] = fr.stop_sign[m]
    normals = constraint_normals_kernel(fr.jac, t > strong, signs)
    z = null_space_kernel(normals, n)
    if z.shape[1] == 0:
        return True  # fully constrained: the margin is infinite
    reduced = z.T @ fr.hess @ z
    return is_positive_definite_kernel(0.5 * (reduced + reduced.T), st.stability_margin)


@njit(cache=True)
def _forced(q, t, sign, params, st):
    return forced_newton_kernel(
        q, t, sign, params, st.limit_rad, st.forced_tol_Nm, st.newton_step_rad, st.newton_iterations
    )


@njit(cache=True)
def _move(fr, t, d, params, st):
    """Step the tensions by ``d``, scaled to move no joint more than ``max_step_rad``.

    Returns ``(ok, forced, tensions)``; on failure the inputs.
    """
    move = 0.0
    dq = fr.dq_dt @ d
    for m in range(dq.shape[0]):
        move = max(move, abs(dq[m]))
    scale = min(1.0, st.max_step_rad / move) if move > 0 else 1.0
    for _ in range(6):  # halve until the tail can be found at the new tensions
        tn = t + scale * d
        # Newton from the first-order prediction q + (dq/dT) dT (fewer iterations)
        trial = _forced(fr.q + scale * dq, tn, fr.stop_sign, params, st)
        if trial.converged:
            return True, trial, tn
        scale *= 0.5
    return False, fr, t


@njit(cache=True)
def _max_abs(x):
    out = 0.0
    for v in x:
        out = max(out, abs(v))
    return out


@njit(cache=True)
def _damped_step(r, a, t, lo, hi, lam):
    """Levenberg-Marquardt step ``min |A y - r|^2 + lam |y|^2``, ``lo <= t + y <= hi``.

    Strictly convex, so its minimiser is unique; found by an active set on the bounds
    (the normal equations ``(A_F^T A_F + lam I) y_F = A_F^T (r - A_B y_B)`` on the free
    steps, or their smaller dual form; every crossed bound fixed, the bound with the
    worst multiplier released).
    """
    m, c = a.shape
    fixed = np.zeros(c, dtype=np.int64)
    y = np.zeros(c)
    for _ in range(4 * c + 4):
        rhs = r.copy()
        for i in range(c):
            if fixed[i] != 0:
                y[i] = (lo[i] if fixed[i] < 0 else hi[i]) - t[i]
                rhs -= a[:, i] * y[i]
        free = np.flatnonzero(fixed == 0)
        k = free.shape[0]
        if k:
            af = np.empty((m, k))
            for j in range(k):
                af[:, j] = a[:, free[j]]
            if k <= m:  # (A_F^T A_F + lam I) y_F = A_F^T rhs
                normal = af.T @ af
                for j in range(k):
                    normal[j, j] += lam
                sol = solve_kernel(normal, af.T @ rhs)
            else:  # the same, y_F = A_F^T (A_F A_F^T + lam I)^-1 rhs (the smaller system)
                normal = af @ af.T
                for j in range(m):
                    normal[j, j] += lam
                sol = af.T @ solve_kernel(normal, rhs)
            for j in range(k):
                y[free[j]] = sol[j]
        crossed = False
        for j in range(k):
            i = free[j]
            if t[i] + y[i] < lo[i]:
                fixed[i], crossed = -1, True
            elif t[i] + y[i] > hi[i]:
                fixed[i], crossed = 1, True
        if crossed:
            continue
        grad = a.T @ (a @ y - r) + lam * y
        worst = wrong_sign_bound(fixed, grad)
        if worst < 0:
            break
        fixed[worst] = 0
    return np.minimum(np.maximum(t + y, lo), hi) - t


@njit(cache=True)
def restore_kernel(fr, t, r, a, stable, steps, tg, params, st, lo, hi, aim, max_steps, damping):
    """Levenberg-Marquardt toward the target, through stable equilibria only.

    ``damping < 0`` uses ``lm_damping_start``.  Returns the new state
    ``(forced, t, r, a, stable, steps)`` and whether the target is met to ``aim``.
    """
    scale = 0.0
    for i in range(a.shape[0]):
        scale = max(scale, np.sum(a[i] ** 2))
    lam = max((st.lm_damping_start if damping < 0 else damping) * scale, 1e-300)
    for _ in range(max_steps):
        if _max_abs(r) <= aim:
            return fr, t, r, a, stable, steps, True
        size = r @ r
        found = False
        fr2, t2, r2, a2, stable2 = fr, t, r, a, stable
        for _ in range(st.lm_tries):
            y = _damped_step(r, a, t, lo, hi, lam)
            ok, fr2, t2 = _move(fr, t, y, params, st)
            if ok:
                r2, a2 = _linearised(fr2, tg)
                # the stability test only for a step that brings the target closer
                stable2 = r2 @ r2 < size and _stable(fr2, t2, st)
                if (stable2 or not stable) and r2 @ r2 < size:
                    lam = max(lam / 10.0, st.lm_damping_min * scale)
                    found = True
                    break
            lam *= 4.0
        if not found:
            return fr, t, r, a, stable, steps, False  # the nearest point found
        stalled = r2 @ r2 > (1.0 - st.lm_stall_rtol) * size
        fr, t, r, a, stable, steps = fr2, t2, r2, a2, stable2, steps + 1
        if stalled and _max_abs(r) > aim:
            return fr, t, r, a, stable, steps, False  # the distance no longer falls
    return fr, t, r, a, stable, steps, _max_abs(r) <= aim


@njit(cache=True)
def _newton_direction(fr, t, r, a, at_bound, d, tg, params, st, lo, hi):
    """Return a projected Newton step on the program's active set, or ``(False, d)``.

    On the free tensions ``F`` (the program's bounds held, and already met by ``t``):
    the target's rows ``h(T) = p`` fix a manifold whose tangent space is the null space
    ``Z`` of ``A_F``; the step is ``A_F^+ r + Z u`` with ``(Z^T H Z) u = -Z^T T_F``,
    ``H = I + sum_i mu_i d2h_i/dT2`` the Hessian of the Lagrangian of ``1/2 |T|^2``
    (multipliers ``mu`` from ``T_F + A_F^T mu = 0``; ``d2h/dT2`` along ``Z`` by forward
    differences of ``A``, one forced equilibrium per column).  Used only when the reduced
    Hessian is positive definite and the step keeps every tension within its bounds;
    else the first-order step ``d`` stands.
    """
    c = t.shape[0]
    m = r.shape[0]
    for i in range(c):
        if at_bound[i] != 0 and d[i] != 0.0:
            return False, d  # the program moves a tension onto a bound: first order
    free = np.flatnonzero(at_bound == 0)
    k = free.shape[0]
    if k <= m:
        return False, d
    af = np.empty((m, k))
    tf = np.empty(k)
    for j in range(k):
        af[:, j] = a[:, free[j]]
        tf[j] = t[free[j]]
    z = null_space_kernel(af, k)
    nz = z.shape[1]
    if nz == 0:
        return False, d
    mu = min_norm_lstsq_kernel(np.ascontiguousarray(af.T), -tf)
    base = a.T @ mu
    wz = np.empty((k, nz))
    for col in range(nz):
        tp = t.copy()
        for j in range(k):
            tp[free[j]] += st.fd_step_N * z[j, col]
        fp = _forced(fr.q, tp, fr.stop_sign, params, st)
        if not fp.converged:
            return False, d
        ap = _linearised(fp, tg)[1]
        g = ap.T @ mu
        for j in range(k):
            wz[j, col] = (g[free[j]] - base[free[j]]) / st.fd_step_N
    hr = np.eye(nz) + z.T @ wz
    hr = 0.5 * (hr + hr.T)
    w, v = np.linalg.eigh(hr)
    if not w[0] > 1e-6 * max(w[-1], 1.0):
        return False, d
    grad = z.T @ tf
    u = v @ ((v.T @ grad) / w)
    step_f = min_norm_lstsq_kernel(af, r) - z @ u
    out = np.zeros(c)
    for j in range(k):
        i = free[j]
        out[i] = step_f[j]
        if t[i] + out[i] < lo[i] or t[i] + out[i] > hi[i]:
            return False, d
    return True, out


@njit(cache=True)
def outer_kernel(q0, t0, sign0, tg, params, st, lo, hi, aim):
    """Restore the target, then descend ``sum T^2`` along it.

    Returns
    -------
    q : ndarray (2N,)
        The last configuration [rad].
    t : ndarray (C,)
        Its tensions [N].
    steps : int
    at_bound : ndarray (C,) of int
        The bounds the last program held.
    grad : ndarray (C,)
        Gradient of ``1/2 |r|^2`` in the tensions there.
    """
    fr = _forced(q0, t0, sign0, params, st)
    t = t0.copy()
    r, a = _linearised(fr, tg)
    stable = _stable(fr, t, st)
    fr, t, r, a, stable, steps, ok = restore_kernel(
        fr, t, r, a, stable, 0, tg, params, st, lo, hi, aim, st.max_outer, -1.0
    )
    at_bound = least_tensions_kernel(a, r + a @ t, lo, hi)[1]
    if not ok:
        return fr.q, t, steps, at_bound, -a.T @ r
    alpha = 1.0
    newton = st.fd_step_N > 0.0
    for _ in range(st.max_outer):
        x, at_bound = least_tensions_kernel(a, r + a @ t, lo, hi)
        d = x - t
        if _max_abs(d) <= st.step_tol_N:
            break
        used = False
        if newton:
            used, d = _newton_direction(fr, t, r, a, at_bound, d, tg, params, st, lo, hi)
        moved, fr2, t2 = _move(fr, t, alpha * d, params, st)
        better = False
        if moved:
            r2, a2 = _linearised(fr2, tg)
            stable2 = _stable(fr2, t2, st)
            fr2, t2, r2, a2, stable2, steps2, ok = restore_kernel(
                fr2, t2, r2, a2, stable2, 0, tg, params, st, lo, hi, aim,
                st.restore_steps, st.restore_damping,
            )  # fmt: skip
            better = ok and stable2 and t2 @ t2 < t @ t
        if better:
            fr, t, r, a, stable = fr2, t2, r2, a2, stable2
            steps += steps2 + 1
            alpha = min(1.0, 2.0 * alpha)
            newton = st.fd_step_N > 0.0
        elif used:
            newton = False  # a rejected Newton step: retry the first-order one, same size
        else:
            alpha *= 0.25
            if alpha < st.min_tangent_fraction:
                break
    return fr.q, t, steps, at_bound, -a.T @ r


@njit(cache=True)
def warm_kernel(q0, t0, sign0, tg, params, st, lo, hi, aim, max_steps):
    """Gauss-Newton in the taut cables' tensions from a verified answer; then its test.

    The compiled loop of ``serpentail.inverse.solver._warm_step``: from ``(q0, t0)`` the
    taut cables' tensions (all, when ``lo > 0``; slack ones stay put) follow
    ``T_F += A_F^+ r`` until the target is met to ``aim``, the tail held by the tensions
    (Newton from the first-order prediction ``q + (dq/dT) dT``).  The point passes when
    the least-tension program linearised there moves no tension more than
    ``step_tol_N`` (the outer iteration's own stopping test).

    Returns
    -------
    ok : bool
        False when a forced equilibrium fails, ``max_steps`` do not meet the target, a
        tension leaves its bounds, or the program would move a tension.
    q : ndarray (2N,)  [rad]
    t : ndarray (C,)  [N]
    steps : int
    at_bound : ndarray (C,) of int
    grad : ndarray (C,)
        Gradient of ``1/2 |r|^2`` in the tensions.
    """
    c = t0.shape[0]
    t = t0.copy()
    free = np.flatnonzero(t > 0.0) if lo[0] == 0.0 else np.arange(c)
    fr = _forced(q0, t, sign0, params, st)
    steps = 0
    none = np.zeros(c, dtype=np.int64)
    while True:
        if not fr.converged:
            return False, fr.q, t, steps, none, np.zeros(c)
        r, a = _linearised(fr, tg)
        if _max_abs(r) <= aim:
            break
        if steps == max_steps:
            return False, fr.q, t, steps, none, np.zeros(c)
        af = np.empty((r.shape[0], free.shape[0]))
        for j in range(free.shape[0]):
            af[:, j] = a[:, free[j]]
        dt = np.zeros(c)
        sol = min_norm_lstsq_kernel(af, r)
        for j in range(free.shape[0]):
            dt[free[j]] = sol[j]
        t = t + dt
        for i in range(c):
            if t[i] < lo[i] or t[i] > hi[i]:
                return False, fr.q, t, steps, none, np.zeros(c)
        fr = _forced(fr.q + fr.dq_dt @ dt, t, fr.stop_sign, params, st)
        steps += 1
    x, at_bound = least_tensions_kernel(a, r + a @ t, lo, hi)
    ok = _max_abs(x - t) <= st.step_tol_N
    return ok, fr.q, t, steps, at_bound, -a.T @ r
