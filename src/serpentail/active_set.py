"""Active-set Newton method on the KKT equations of the statics.

For a guessed set of taut cables and joints on stops, Newton's method solves the
equality-constrained stationarity conditions with the exact Hessian, inside the joint
range; a primal-dual loop around it releases constraints whose multiplier has the wrong
sign and adds cables that end up too long, until every complementarity condition holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import null_space
from scipy.optimize import nnls

from .design import TailDesign
from .kkt import RANK_RTOL, constraint_normals, multipliers
from .potential import Evaluation, evaluate

__all__ = ["Candidate", "active_set_guesses", "solve_active_set"]

#: A cable within this of its commanded length after SLSQP starts out taut [m].
ACTIVE_LENGTH_M = 1e-7
#: A joint within this of its limit after SLSQP starts out on the stop [rad].
ACTIVE_LIMIT_RAD = 1e-7
#: Largest joint step of one Newton iteration [rad].
MAX_NEWTON_STEP_RAD = 0.2
#: Smallest reduced-Hessian eigenvalue accepted unshifted in a Newton step, relative to
#: the largest (see _inertia_shift).
INERTIA_FLOOR_REL = 1e-8


@dataclass
class Candidate:
    q: np.ndarray
    active: np.ndarray
    stop_sign: np.ndarray
    nit: int
    note: str = ""


def _with_stops(design: TailDesign, q: np.ndarray, stop_sign: np.ndarray) -> np.ndarray:
    q = q.copy()
    fixed = stop_sign != 0
    q[fixed] = stop_sign[fixed] * design.joint_limit_rad
    return q


def _inertia_shift(hess: np.ndarray, normals: np.ndarray) -> float:
    """Diagonal shift that makes ``hess`` positive definite on the null space of ``normals``.

    Zero near a stable equilibrium, so Newton keeps its quadratic convergence there.
    Elsewhere the shifted step is a descent step, which keeps the active-set iteration
    from climbing towards saddles and maxima (the idea of IPOPT's inertia correction).
    """
    n = hess.shape[0]
    if n == 0:
        return 0.0
    z = null_space(normals, rcond=RANK_RTOL) if normals.shape[0] else np.eye(n)
    if z.shape[1] == 0:
        return 0.0
    w = np.linalg.eigvalsh(z.T @ hess @ z)
    floor = INERTIA_FLOOR_REL * max(1.0, float(np.max(np.abs(w))))
    return 0.0 if w[0] > floor else float(floor - w[0])


def _newton(design, lcmd, q, active, stop_sign, tol, max_iter=60):
    """Newton on the KKT equations for a fixed active set, kept inside the joint range.

    Returns ``(q, T_active, nit, status, joint)`` with status ``"converged"``, ``"failed"``,
    or ``"hit"`` when a step reached the stop of free joint ``joint`` (``q`` is then on
    that stop and the caller adds it to the active set).
    """
    lim = design.joint_limit_rad
    free = stop_sign == 0
    free_idx = np.flatnonzero(free)
    idx = np.flatnonzero(active)
    q = _with_stops(design, q, stop_sign)
    q[free] = np.clip(q[free], -lim, lim)
    kappa = 100.0  # N: weighs length errors against moment errors in the merit

    def residual(ev: Evaluation, t_a: np.ndarray):
        r1 = ev.grad[free] + ev.jac[idx][:, free].T @ t_a
        r2 = ev.lengths_m[idx] - lcmd[idx]
        return r1, r2

    ev = evaluate(design, q)
    jaf = ev.jac[idx][:, free]
    t_a = np.linalg.lstsq(jaf.T, -ev.grad[free], rcond=None)[0] if len(idx) else np.zeros(0)
    r1, r2 = residual(ev, t_a)
    for it in range(1, max_iter + 1):
        if (
            np.max(np.abs(r1), initial=0) <= 0.05 * tol.equilibrium_Nm
            and np.max(np.abs(r2), initial=0) <= 0.05 * tol.length_m
        ):
            return q, t_a, it - 1, "converged", -1
        t_full = np.zeros(len(lcmd))
        t_full[idx] = t_a
        hl = ev.lagrangian_hessian(t_full)[np.ix_(free, free)]
        jaf = ev.jac[idx][:, free]
        nf, na = int(free.sum()), len(idx)
        shift = _inertia_shift(hl, jaf)
        k = np.zeros((nf + na, nf + na))
        k[:nf, :nf] = hl + shift * np.eye(nf)
        k[:nf, nf:] = jaf.T
        k[nf:, :nf] = jaf
        step = np.linalg.lstsq(k, -np.concatenate([r1, r2]), rcond=None)[0]
        dq, dt = step[:nf], step[nf:]
        scale = min(1.0, MAX_NEWTON_STEP_RAD / max(np.max(np.abs(dq), initial=0), 1e-300))
        # ratio test: the longest step that keeps every free joint within its range
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(
                dq > 0, (lim - q[free]) / dq, np.where(dq < 0, (-lim - q[free]) / dq, np.inf)
            )
        j_hit = int(np.argmin(room)) if nf else -1
        if nf and room[j_hit] < scale:
            q = q.copy()
            q[free] += room[j_hit] * dq
            joint = int(free_idx[j_hit])
            q[joint] = np.sign(dq[j_hit]) * lim
            q[free] = np.clip(q[free], -lim, lim)
            return q, t_a + room[j_hit] * dt, it, "hit", joint
        # merit: the KKT residual for a true Newton step; an exact l1 penalty function
        # (energy plus weighted length errors) for a curvature-corrected descent step
        penalty = 1.0 + 2.0 * np.max(np.abs(t_a), initial=0.0)

        def merit(e, r1_, r2_, shift=shift, penalty=penalty):
            if shift > 0:
                return e.energy_J + penalty * np.sum(np.abs(r2_))
            return np.sum(r1_**2) + np.sum((kappa * r2_) ** 2)

        merit0 = merit(ev, r1, r2)
        for _ in range(30):
            q_try = q.copy()
            q_try[free] += scale * dq
            ev_try = evaluate(design, q_try)
            t_try = t_a + scale * dt
            r1_t, r2_t = residual(ev_try, t_try)
            if merit(ev_try, r1_t, r2_t) < merit0 or scale < 1e-6:
                break
            scale *= 0.5
        q, ev, t_a, r1, r2 = q_try, ev_try, t_try, r1_t, r2_t
    return q, t_a, max_iter, "failed", -1


def solve_active_set(design, lcmd, q, active, stop_sign, tol, max_changes=None):
    """Primal-dual active-set loop around :func:`_newton`.  Returns a Candidate or None."""
    active = active.copy()
    stop_sign = stop_sign.copy()
    lim = design.joint_limit_rad
    nit = 0
    n_changes = 0
    max_changes = max_changes or 4 * (len(lcmd) + len(q))
    seen = set()
    while n_changes <= max_changes:
        q_new, t_a, it, status, joint = _newton(design, lcmd, q, active, stop_sign, tol)
        nit += it
        if status == "failed":
            return None
        q = q_new
        if status == "hit":
            stop_sign[joint] = int(np.sign(q[joint]))
            n_changes += 1
            continue
        key = (active.tobytes(), stop_sign.tobytes())
        if key in seen:
            return None  # the same converged active set twice: cycling
        seen.add(key)
        ev = evaluate(design, q, order=1)
        normals = constraint_normals(ev.jac, active, stop_sign)
        signed = (
            np.linalg.lstsq(normals.T, -ev.grad, rcond=None)[0] if len(normals) else np.zeros(0)
        )
        n_a = int(active.sum())
        stops = np.flatnonzero(stop_sign)
        # 1. a multiplier of the wrong sign: release that constraint
        if len(signed) and signed.min() < -tol.multiplier:
            lam, _ = multipliers(ev.grad, normals)
            balanced = np.max(np.abs(ev.grad + normals.T @ lam)) <= 0.05 * tol.equilibrium_Nm
            if not balanced:  # dependent normals may still admit a non-negative set
                worst = int(np.argmin(signed))
                if worst < n_a:
                    active[np.flatnonzero(active)[worst]] = False
                else:
                    stop_sign[stops[worst - n_a]] = 0
                n_changes += 1
                continue
        # 2. a primal violation: add the worst cable
        excess = np.where(active, -np.inf, ev.lengths_m - lcmd)
        c_worst = int(np.argmax(excess))
        if excess[c_worst] > tol.length_m:
            active[c_worst] = True
            n_changes += 1
            continue
        if np.max(np.abs(q)) > lim + tol.limit_rad:  # cannot happen: Newton stays in range
            return None
        return Candidate(q, active, stop_sign, nit)
    return None


def active_set_guesses(design, lcmd, q):
    """Active sets to try from a descent end point: near-active constraints, then those of
    them that carry load (a non-negative least-squares support is minimal, which prunes
    redundant near-active cables)."""
    lim = design.joint_limit_rad
    ev = evaluate(design, q, order=1)
    active = ev.lengths_m >= lcmd - ACTIVE_LENGTH_M
    stop_sign = np.where(np.abs(q) >= lim - ACTIVE_LIMIT_RAD, np.sign(q), 0).astype(int)
    yield active, stop_sign
    normals = constraint_normals(ev.jac, active, stop_sign)
    if len(normals):
        lam, _ = nnls(normals.T, -ev.grad, maxiter=50 * normals.shape[0])
        keep = lam > 0
        n_a = int(active.sum())
        pruned_active = active.copy()
        pruned_active[np.flatnonzero(active)[~keep[:n_a]]] = False
        pruned_stops = stop_sign.copy()
        pruned_stops[np.flatnonzero(stop_sign)[~keep[n_a:]]] = 0
        if not (np.array_equal(pruned_active, active) and np.array_equal(pruned_stops, stop_sign)):
            yield pruned_active, pruned_stops
