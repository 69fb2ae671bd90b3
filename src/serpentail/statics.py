"""Exact statics: a stable equilibrium with unilateral cables and one-way joint stops.

The equilibrium is found as a local minimum of the potential ``V(q)`` (gravity plus
springs) subject to ``L_c(q) <= L_cmd,c`` for every cable and ``|q_m| <= limit`` for every
joint (MODEL_NOTES, "Identities worth testing").  Steps:

1. a start: the previous result (warm start) or the uniform-bend configuration that
   meets the commands (the paper's own initial guess);
2. SLSQP with exact gradients, to locate the active set (taut cables, joints on stops);
3. an active-set Newton method on the KKT equations with the exact Hessian, which adds
   and releases cables and stops until every complementarity condition holds;
4. the stability test on the reduced Hessian; at a saddle, a step along the direction of
   negative curvature and a new descent (this breaks mirror symmetry when it must).

Every result is then checked against its own equilibrium (through the independent
force recursion of :mod:`serpentail.loads`) and complementarity conditions.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from scipy.optimize import minimize

from .active_set import ACTIVE_LENGTH_M, Candidate, active_set_guesses, solve_active_set
from .cables import check_cable_lengths
from .design import TailDesign
from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .errors import CommandError, SolverError
from .kinematic_model import solve_kinematic
from .kkt import constraint_normals, multipliers
from .potential import Evaluation, evaluate
from .verification import verify

__all__ = ["Tolerances", "Residuals", "StaticEquilibrium", "solve_statics", "require_success"]

#: First penalty of the augmented-Lagrangian fallback [N/m]: a cable then acts like a
#: spring of this stiffness, comparable to the tail's own springs.
AL_INITIAL_PENALTY_N_PER_M = 1e4
#: Size of the step off a saddle, along the negative-curvature direction [rad].
SADDLE_STEP_RAD = 0.05


def _slsqp(design, lcmd, q0, maxiter=500):
    lim = design.joint_limit_rad
    cache: dict[bytes, Evaluation] = {}

    def ev_at(q):
        key = q.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = evaluate(design, q, order=1)
        return cache[key]

    def fun(q):
        e = ev_at(q)
        return e.energy_J, e.grad

    constraints = [
        {
            "type": "ineq",
            "fun": lambda q: lcmd - ev_at(q).lengths_m,
            "jac": lambda q: -ev_at(q).jac,
        }
    ]
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Values in x were outside bounds")
        res = minimize(
            fun,
            np.clip(q0, -lim, lim),
            jac=True,
            method="SLSQP",
            bounds=[(-lim, lim)] * len(q0),
            constraints=constraints,
            options={"ftol": 1e-14, "maxiter": maxiter},
        )
    return res


def _augmented_lagrangian(design, lcmd, q0, max_outer=40):
    """Bound-constrained augmented-Lagrangian descent (L-BFGS-B inner solves).

    Slower than SLSQP but it does not stall on bad active-set guesses; it hands a point
    near the solution to the active-set Newton polish.
    """
    lim = design.joint_limit_rad
    lam = np.zeros(len(lcmd))
    rho = AL_INITIAL_PENALTY_N_PER_M
    q = np.clip(q0, -lim, lim)
    violation_prev = np.inf
    nit = 0

    def fun(x):
        ev = evaluate(design, x, order=1)
        shifted = np.maximum(0.0, lam + rho * (ev.lengths_m - lcmd))
        phi = ev.energy_J + (np.sum(shifted**2) - np.sum(lam**2)) / (2 * rho)
        return phi, ev.grad + ev.jac.T @ shifted

    for _ in range(max_outer):
        res = minimize(
            fun,
            q,
            jac=True,
            method="L-BFGS-B",
            bounds=[(-lim, lim)] * len(q),
            options={"maxiter": 2000, "gtol": 1e-11, "ftol": 1e-15},
        )
        q = res.x
        nit += int(res.nit)
        c = evaluate(design, q, order=1).lengths_m - lcmd
        lam = np.maximum(0.0, lam + rho * c)
        violation = float(np.max(np.maximum(c, -lam / rho)))
        if violation < 1e-9:
            break
        if violation > 0.25 * violation_prev:
            rho *= 10.0
        violation_prev = violation
    return q, nit


def _restore_feasibility(design, lcmd, q0, n_starts=8):
    """A configuration within the limits where no cable is longer than commanded.

    Minimises the squared length excess from ``q0`` and from seeded random starts (the
    feasible set can be disconnected).  Returns ``(q, worst_excess_m)`` of the best try.
    """
    lim = design.joint_limit_rad
    rng = np.random.default_rng(0)

    def fun(x):
        ev = evaluate(design, x, order=1)
        excess = np.maximum(ev.lengths_m - lcmd, 0.0)
        return 0.5 * np.sum(excess**2), ev.jac.T @ excess

    best_q, best_excess = np.clip(q0, -lim, lim), np.inf
    starts = [best_q] + [rng.uniform(-lim, lim, len(q0)) for _ in range(n_starts - 1)]
    for start in starts:
        res = minimize(
            fun,
            start,
            jac=True,
            method="L-BFGS-B",
            bounds=[(-lim, lim)] * len(q0),
            options={"maxiter": 1000, "gtol": 1e-14, "ftol": 1e-16},
        )
        excess = float(np.max(evaluate(design, res.x, order=1).lengths_m - lcmd))
        if excess < best_excess:
            best_q, best_excess = res.x, excess
        if best_excess <= 0:
            break
    return best_q, best_excess


def _local_solve(design, lcmd, q0, tol, warm: Candidate | None = None):
    """Warm active-set Newton if possible; else a descent phase and the active-set polish.

    The descent phase is SLSQP, and an augmented-Lagrangian search when SLSQP's end point
    does not lead the polish to a KKT point.
    """
    if warm is not None:
        cand = solve_active_set(design, lcmd, warm.q, warm.active, warm.stop_sign, tol)
        if cand is not None:
            cand.note = "converged (warm start)"
            return cand, True
    nit = 0
    notes = []
    for phase in ("SLSQP", "augmented Lagrangian", "feasibility restoration"):
        if phase == "SLSQP":
            res = _slsqp(design, lcmd, q0)
            q, it = np.asarray(res.x, dtype=float), int(res.nit)
            notes.append(f"SLSQP: {res.message}")
        elif phase == "augmented Lagrangian":
            q, it = _augmented_lagrangian(design, lcmd, q0)
            notes.append("augmented Lagrangian: no KKT point")
        else:
            q_feasible, excess = _restore_feasibility(design, lcmd, q0)
            if excess > ACTIVE_LENGTH_M:
                names = design.cable_names
                over = evaluate(design, q_feasible, order=1).lengths_m - lcmd
                worst = int(np.argmax(over))
                notes.append(
                    f"the commands look infeasible within the joint limits: the best "
                    f"configuration found still has cable {names[worst]} "
                    f"{over[worst] * 1e3:.3g} mm longer than commanded"
                )
                break
            res = _slsqp(design, lcmd, q_feasible)
            q, it = np.asarray(res.x, dtype=float), int(res.nit)
            notes.append("no KKT point from a restored feasible start")
        nit += it
        for active, stop_sign in active_set_guesses(design, lcmd, q):
            cand = solve_active_set(design, lcmd, q, active, stop_sign, tol)
            if cand is not None:
                cand.nit += nit
                cand.note = f"converged ({phase})"
                return cand, True
    active, stop_sign = next(active_set_guesses(design, lcmd, q))
    return Candidate(q, active, stop_sign, nit, "; ".join(notes)), False


def _build(design, lcmd, cand: Candidate, tol: Tolerances, nit: int, note: str):
    ev = evaluate(design, cand.q)
    normals = constraint_normals(ev.jac, cand.active, cand.stop_sign)
    lam, rule = multipliers(ev.grad, normals)
    n_a = int(cand.active.sum())
    tensions = np.zeros(design.n_cables)
    tensions[cand.active] = lam[:n_a]
    reactions = np.zeros(design.n_joints)
    reactions[np.flatnonzero(cand.stop_sign)] = lam[n_a:]
    return verify(
        design,
        lcmd,
        cand.q,
        ev,
        tensions,
        cand.active,
        cand.stop_sign,
        reactions,
        tol,
        nit=nit,
        note=note,
        tension_rule=rule,
    )


def _initial_guess(design: TailDesign, lcmd: np.ndarray) -> np.ndarray:
    try:
        q = solve_kinematic(design, lcmd).q
    except CommandError:  # a segment with a single cable: no uniform-bend guess
        q = np.zeros(design.n_joints)
    lim = design.joint_limit_rad
    return np.clip(q, -lim, lim)


def solve_statics(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    tolerances: Tolerances | None = None,
    require_stable: bool = True,
    max_saddle_escapes: int = 4,
) -> StaticEquilibrium:
    """Stable static equilibrium of the tail for commanded cable lengths.

    Parameters
    ----------
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded path length of every cable [m], in ``design.cable_names`` order.  A
        cable may be slack (shorter path, zero tension) but never longer.
    initial : StaticEquilibrium or array_like (2N,), optional
        Warm start: a previous result (its active set is reused) or joint angles [rad].
        By default, the uniform-bend configuration meeting the commands.
    tolerances : Tolerances, optional
        Acceptance thresholds of the self-check.
    require_stable : bool
        If True (default), a saddle is never returned as a success: the solver steps
        off it along negative curvature, at most ``max_saddle_escapes`` times.
    max_saddle_escapes : int

    Returns
    -------
    StaticEquilibrium
        ``success`` is True only if every residual is within tolerance (and the
        equilibrium is stable when ``require_stable``).  Otherwise ``message`` says why.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> eq = st.solve_statics(d, st.straight_cable_lengths(d))
    >>> eq.success, eq.stable, round(float(eq.tensions_N[0]), 2)
    (True, True, 14.37)
    """
    tol = tolerances or Tolerances()
    lcmd = check_cable_lengths(design, lengths_m)
    warm = None
    if initial is None:
        q0 = _initial_guess(design, lcmd)
    elif isinstance(initial, StaticEquilibrium):
        if initial.design.n_joints != design.n_joints or initial.design.n_cables != design.n_cables:
            raise CommandError("initial: the previous result belongs to a tail of another shape")
        q0 = initial.q.copy()
        warm = Candidate(initial.q.copy(), initial.taut.copy(), initial.stop_sign.copy(), 0)
    else:
        q0 = np.asarray(initial, dtype=float)
        if q0.shape != (design.n_joints,) or not np.all(np.isfinite(q0)):
            raise CommandError(
                f"initial: need {design.n_joints} finite joint angles in rad, got {q0.shape}"
            )
    total_nit = 0
    best: StaticEquilibrium | None = None
    start, warm_cand = q0, warm
    for attempt in range(max_saddle_escapes + 1):
        found = []
        starts = [(start, warm_cand)] if attempt == 0 else start
        for q_start, w in starts:
            cand, ok = _local_solve(design, lcmd, q_start, tol, w)
            total_nit += cand.nit
            result, direction = _build(design, lcmd, cand, tol, total_nit, cand.note or "converged")
            if not ok:
                result = _failed(result, tol, f"no equilibrium found ({cand.note})")
            found.append((result, direction))
        good = [f for f in found if f[0].success]
        if not good:
            if best is None:  # keep a verified saddle over an unverified point
                best = min((f[0] for f in found), key=lambda r: r.residuals.equilibrium_Nm)
            break
        stable = [f for f in good if f[0].stable]
        if stable or not require_stable:
            pool = stable or good
            best = min((f[0] for f in pool), key=lambda r: r.energy_J)
            break
        saddle, direction = min(good, key=lambda f: f[0].energy_J)
        best = saddle
        step = SADDLE_STEP_RAD * direction / max(np.max(np.abs(direction)), 1e-300)
        start = [(saddle.q + step, None), (saddle.q - step, None)]
    if require_stable and best.success and not best.stable:
        best = _failed(
            best,
            tol,
            f"only an unstable equilibrium was found (stability margin "
            f"{best.stability_margin:.3g} N m/rad^2) after {max_saddle_escapes} escapes",
        )
    return best


def _failed(result: StaticEquilibrium, tol: Tolerances, why: str) -> StaticEquilibrium:
    failures = result.residuals.failures(tol)
    detail = f"{why}; " + "; ".join(failures) if failures else why
    return dataclasses.replace(result, success=False, message=detail)


def require_success(result: StaticEquilibrium) -> StaticEquilibrium:
    """Return ``result`` if it succeeded, else raise :class:`SolverError` with its message."""
    if not result.success:
        raise SolverError(result.message)
    return result
