"""Exact statics: a stable equilibrium with unilateral cables and one-way joint stops.

The equilibrium is found as a local minimum of the potential ``V(q)`` (gravity plus
springs) subject to ``L_c(q) <= L_cmd,c`` for every cable and ``|q_m| <= limit`` for every
joint (MODEL_NOTES, "Identities worth testing").  Steps (docs/model.md, "How the solver
finds it"):

1. a start: the previous result (warm start) or the uniform-bend configuration that
   best meets the commands (the paper's own initial guess);
2. the fast path: an active-set Newton method on the KKT equations with the exact
   Hessian (:mod:`serpentail.statics.active_set`, compiled), which adds and releases cables and
   stops until every complementarity condition holds: from the warm start's active set,
   else from the active set read off the start (the load-carrying near-taut cables
   first); a verified stable result is returned at once;
3. only if that fails: feasibility (:mod:`serpentail.statics.feasibility`: commands that no
   configuration within the joint limits can meet are reported with the cables
   involved, their shortfall and the nearest feasible command), then SLSQP with exact
   gradients to locate the active set and the same Newton polish (and, failing that,
   SLSQP from a feasible start and an augmented-Lagrangian search);
4. the stability test on the reduced Hessian; at a saddle, a step along the direction of
   negative curvature and a new solve (this breaks mirror symmetry when it must).

Every result is checked against its own equilibrium (through the force recursion, the
compiled counterpart of :mod:`serpentail.model.loads`, independent of the energy derivatives
the solver used) and complementarity conditions.

Failures are returned, not raised: the result has ``success = False`` and a ``status``
(``"infeasible"``, ``"not_converged"``, ``"singular"`` or ``"unstable"``) with a one-line
``message`` that gives the residuals, the iteration count and a hint.
:func:`require_success` turns them into the matching exception of
:mod:`serpentail.errors`.  Only malformed input (a wrong number of lengths, a bad
``initial``) raises :class:`~serpentail.errors.CommandError` directly.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
from scipy.optimize import minimize

from ..design.tail import TailDesign
from ..errors import (
    CommandError,
    ConvergenceError,
    InfeasibleCommandError,
    SingularSystemError,
    SolverError,
    UnstableEquilibriumError,
)
from ..kernels import blas_threads_for, kernel_params
from ..kernels.check import finish_kernel
from ..kernels.guess import uniform_bend_guess_kernel
from ..model.cables import check_cable_lengths
from .active_set import Candidate, active_set_guesses, solve_active_set
from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .evaluation import Evaluation, evaluate
from .feasibility import FEASIBILITY_TOL_M, check_feasibility, describe, least_violation
from .kkt import TENSION_RULES
from .verification import equilibrium_from_check, verify

__all__ = ["Tolerances", "Residuals", "StaticEquilibrium", "solve_statics", "require_success"]

#: What the user can try, per failure status.
HINTS = {
    "not_converged": (
        "approach the command in smaller steps, warm-starting each solve from the previous "
        "result (solve_statics(..., initial=previous)), or loosen the Tolerances"
    ),
    "singular": (
        "check the design for extreme values (stiffness, masses, geometry) and the "
        "command for a degenerate configuration; a slightly different command usually "
        "avoids it"
    ),
    "neutral": (
        "the tail has (almost) no stiffness along some direction: stiffer springs, gravity "
        "or a taut cable make the equilibrium isolated; require_stable=False accepts it"
    ),
    "unstable": (
        "accept it with require_stable=False, allow more saddle escapes "
        "(max_saddle_escapes), or change the command slightly"
    ),
}

#: First penalty of the augmented-Lagrangian fallback [N/m]: a cable then acts like a
#: spring of this stiffness, comparable to the tail's own springs.
AL_INITIAL_PENALTY_N_PER_M = 1e4
#: Size of the step off a saddle, along the negative-curvature direction [rad].
SADDLE_STEP_RAD = 0.05
#: Iteration limit of one SLSQP descent (the fallback when the Newton iteration from the
#: start fails, e.g. long tails that sag onto many stops).  SLSQP only has to hand a point
#: near the active set to the Newton polish; on tails of 2 x 40 subsegments it needs
#: 200 to 310 iterations (tests/test_extreme.py), and with the compiled evaluation an
#: iteration costs well under a millisecond there.
SLSQP_MAX_ITERATIONS = 500


def _slsqp(design, lcmd, q0, maxiter=SLSQP_MAX_ITERATIONS):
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


#: ``newton`` argument of :func:`_local_solve`: the Newton attempts have not run yet.
_UNTRIED = object()


def _newton_attempts(design, lcmd, q0, tol, warm: Candidate | None) -> Candidate | None:
    """The compiled Newton iteration from the warm start's active set, else from the
    active sets read off ``q0`` (the load-carrying near-taut cables first): the first
    candidate that meets every complementarity condition, with its note, or None."""
    if warm is not None:
        cand = solve_active_set(design, lcmd, warm.q, warm.active, warm.stop_sign, tol)
        if cand is not None:
            cand.note = "converged (warm start)"
            return cand
    for active, stop_sign in active_set_guesses(design, lcmd, q0, pruned_first=True):
        cand = solve_active_set(design, lcmd, q0, active, stop_sign, tol)
        if cand is not None:
            cand.note = "converged (Newton from the start)"
            return cand
    return None


def _local_solve(design, lcmd, q0, tol, warm: Candidate | None = None, newton=_UNTRIED):
    """The Newton attempts; if none converges, a descent phase and the active-set polish.

    ``newton``: the outcome of :func:`_newton_attempts` when the caller already ran them
    (a candidate, or None), so that they do not run twice.  The descent phase is SLSQP;
    when its end point does not lead the polish to a KKT point, SLSQP again from a
    feasible start (the least-violation configuration, cheap), then a bound-constrained
    augmented-Lagrangian search.
    """
    cand = _newton_attempts(design, lcmd, q0, tol, warm) if newton is _UNTRIED else newton
    if cand is not None:
        return cand, True
    nit = 0
    notes = []
    for phase in ("SLSQP", "feasibility restoration", "augmented Lagrangian"):
        if phase == "SLSQP":
            res = _slsqp(design, lcmd, q0)
            q, it = np.asarray(res.x, dtype=float), int(res.nit)
            notes.append(f"SLSQP: {res.message}")
        elif phase == "augmented Lagrangian":
            q, it = _augmented_lagrangian(design, lcmd, q0)
            notes.append("augmented Lagrangian: no KKT point")
        else:
            q_feasible, excess, it_feasible = least_violation(design, lcmd, q0)
            nit += it_feasible
            if excess > FEASIBILITY_TOL_M:
                names = design.cable_names
                over = evaluate(design, q_feasible, order=1).lengths_m - lcmd
                worst = int(np.argmax(over))
                notes.append(
                    f"the commands look infeasible within the joint limits: the best "
                    f"configuration found still has cable {names[worst]} "
                    f"{over[worst] * 1e3:.3g} mm longer than commanded"
                )
                continue
            if it_feasible == 0:  # the start itself was feasible: SLSQP ran from it already
                continue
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
    """The verified result of a converged candidate, and its least-curvature direction:
    tensions and stop reactions from the KKT multipliers, then the self-check
    (:func:`serpentail.kernels.check.finish_kernel`, the compiled :func:`verify`)."""
    energy, lengths, tensions, reactions, rule, res, margin, direction, loads = finish_kernel(
        np.ascontiguousarray(cand.q, dtype=float),
        np.ascontiguousarray(lcmd, dtype=float),
        np.asarray(cand.active, dtype=np.bool_),
        np.asarray(cand.stop_sign, dtype=np.int64),
        kernel_params(design),
        tol.strong_multiplier,
    )
    result = equilibrium_from_check(
        design,
        lcmd,
        cand.q,
        lengths,
        energy,
        tensions,
        cand.active,
        cand.stop_sign,
        reactions,
        res,
        margin,
        loads,
        tol,
        nit=nit,
        note=note,
        tension_rule=TENSION_RULES[int(rule)],
    )
    return result, direction


def _initial_guess(design: TailDesign, lcmd: np.ndarray) -> np.ndarray:
    """The uniform-bend configuration that best meets the commands (the kinematic model
    of :func:`serpentail.solve_kinematic`, compiled), within the joint range; segments
    with a single cable start straight."""
    arr = design.arrays
    q, _ = uniform_bend_guess_kernel(
        np.ascontiguousarray(lcmd, dtype=float),
        kernel_params(design),
        np.asarray(arr.sub_segment, dtype=np.int64),
        np.asarray(arr.cable_segment, dtype=np.int64),
        design.n_segments,
    )
    return q


def solve_statics(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    tolerances: Tolerances | None = None,
    require_stable: bool = True,
    max_saddle_escapes: int = 4,
    method: str = "exact",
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
    method : {"exact", "paper"}
        ``"exact"`` (default): the unilateral statics described above.  ``"paper"``: the
        paper's own procedure of Sec. 4.2 (two enforced cable lengths per segment, DOF
        reduction), :func:`serpentail.statics.paper_method.solve_statics_paper`, for comparison;
        its result is checked the same way, and ``require_stable`` and
        ``max_saddle_escapes`` do not apply to it.

    Returns
    -------
    StaticEquilibrium
        ``success`` is True only if every residual is within tolerance (and the
        equilibrium is stable when ``require_stable``).  Otherwise ``status`` names the
        kind of failure (``"infeasible"``, ``"not_converged"``, ``"singular"``,
        ``"unstable"``) and ``message`` says why, with the residuals, the iteration count
        and a hint; :func:`require_success` raises the matching error.  For infeasible
        commands ``infeasibility`` holds the cables involved, their shortfall and the
        nearest feasible command (docs/errors.md).

    Raises
    ------
    CommandError
        Only for malformed input: a wrong number of lengths, a length that is not finite
        and > 0, a bad ``initial`` or ``max_saddle_escapes``.  Failures of the solve are
        returned, never raised.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> eq = st.solve_statics(d, st.straight_cable_lengths(d))
    >>> eq.success, eq.stable, round(float(eq.tensions_N[0]), 2)
    (True, True, 14.37)
    """
    if method == "paper":
        from .paper_method import solve_statics_paper

        return solve_statics_paper(design, lengths_m, initial, tolerances=tolerances)
    if method != "exact":
        raise CommandError(f"method = {method!r}: must be 'exact' or 'paper'")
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
        try:
            q0 = np.asarray(initial, dtype=float)
        except (TypeError, ValueError):
            raise CommandError(
                f"initial: need {design.n_joints} joint angles in rad or a previous result, "
                f"got {type(initial).__name__}"
            ) from None
        if q0.shape != (design.n_joints,) or not np.all(np.isfinite(q0)):
            raise CommandError(
                f"initial: need {design.n_joints} finite joint angles in rad, got {q0.shape}"
            )
    if not isinstance(max_saddle_escapes, (int, np.integer)) or max_saddle_escapes < 0:
        raise CommandError(f"max_saddle_escapes = {max_saddle_escapes!r}: must be an integer >= 0")
    with blas_threads_for(design.n_joints):
        return _solve_checked(design, lcmd, q0, warm, tol, require_stable, max_saddle_escapes)


def _solve_checked(design, lcmd, q0, warm, tol, require_stable, max_saddle_escapes):
    """Fast path, feasibility, the full sequence and the verdict (see the module)."""
    fast, newton = _fast_path(design, lcmd, q0, warm, tol, require_stable)
    if fast is not None:
        return fast
    infeasible = check_feasibility(design, lcmd, q0)
    if infeasible is not None:
        return _infeasible_result(design, lcmd, infeasible, tol)
    try:
        best, total_nit, escapes = _solve(
            design, lcmd, q0, warm, tol, require_stable, max_saddle_escapes, newton
        )
    except (np.linalg.LinAlgError, FloatingPointError) as exc:
        # a singular or overflowing computation inside the solver, reported, never raised
        return _failure_at(
            design,
            lcmd,
            q0,
            tol,
            0,
            "singular",
            f"singular system: the solve stopped on {type(exc).__name__} ({exc}); the "
            f"residuals are those of the start",
        )
    return _classify(_with_nit(best, total_nit), tol, total_nit, require_stable, escapes)


def _fast_path(design, lcmd, q0, warm, tol, require_stable):
    """The common case in a few hundred microseconds: the Newton attempts of
    :func:`_newton_attempts`, and the self-check of the candidate they find.

    Returns ``(result, newton)``: ``result`` when it passes every check (and is stable if
    required), else None; ``newton`` is what the attempts found (a candidate or None), or
    :data:`_UNTRIED` when they stopped on a numerical error, for the full sequence to
    reuse instead of repeating them.
    """
    try:
        cand = _newton_attempts(design, lcmd, q0, tol, warm)
        if cand is None:
            return None, None
        result, _ = _build(design, lcmd, cand, tol, cand.nit, cand.note)
    except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError):
        return None, _UNTRIED
    # success means every residual is finite and within tolerance (NaN fails)
    if (
        result.success
        and (result.stable or not require_stable)
        and math.isfinite(result.energy_J)
        and not math.isnan(result.stability_margin)
    ):
        return result, cand
    return None, cand  # a saddle or a rejected point: the full sequence decides


def _solve(design, lcmd, q0, warm, tol, require_stable, max_saddle_escapes, newton=_UNTRIED):
    """The descent, polish and saddle-escape loop; ``newton``: the fast path's Newton
    outcome for the first start (see :func:`_local_solve`).

    Returns ``(best result, iterations, saddle escapes tried)``.
    """
    total_nit = 0
    best: StaticEquilibrium | None = None
    start, warm_cand = q0, warm
    escapes = 0
    for attempt in range(max_saddle_escapes + 1):
        escapes = attempt
        found = []
        starts = [(start, warm_cand)] if attempt == 0 else start
        for q_start, w in starts:
            first = newton if attempt == 0 else _UNTRIED
            cand, ok = _local_solve(design, lcmd, q_start, tol, w, first)
            total_nit += cand.nit
            result, direction = _build(design, lcmd, cand, tol, total_nit, cand.note or "converged")
            if not ok:
                result = dataclasses.replace(result, success=False, message=cand.note)
            found.append((result, direction))
        good = [f for f in found if f[0].success]
        if not good:
            if best is None:  # keep a verified saddle over an unverified point
                best = min((f[0] for f in found), key=lambda r: _nan_last(r.residuals))
            break
        stable = [f for f in good if f[0].stable]
        if stable or not require_stable:
            pool = stable or good
            best = min((f[0] for f in pool), key=lambda r: r.energy_J)
            break
        saddle, direction = min(good, key=lambda f: f[0].energy_J)
        best = saddle
        if not np.all(np.isfinite(direction)) or not np.any(direction):
            break
        step = SADDLE_STEP_RAD * direction / max(np.max(np.abs(direction)), 1e-300)
        start = [(saddle.q + step, None), (saddle.q - step, None)]
    return best, total_nit, escapes


def _nan_last(residuals: Residuals) -> float:
    """Sort key: the equilibrium residual, with non-finite residuals last."""
    value = residuals.equilibrium_Nm
    return value if np.isfinite(value) else np.inf


def _finite(result: StaticEquilibrium) -> bool:
    """Every number the result's verdict rests on is finite."""
    numbers = [result.energy_J, *result.residuals.to_dict().values()]
    return (
        all(math.isfinite(v) for v in numbers)
        and bool(np.isfinite(result.q).all() and np.isfinite(result.tensions_N).all())
        and not math.isnan(result.stability_margin)
    )


def _classify(
    best: StaticEquilibrium, tol: Tolerances, nit: int, require_stable: bool, escapes: int
) -> StaticEquilibrium:
    """Give the solver's best result its status, and a failure its message and hint."""
    if not _finite(best):
        return _with_status(
            best,
            "singular",
            f"singular system: non-finite numbers at the last point after {nit} iterations "
            f"({best.message})",
        )
    if best.success and (best.stable or not require_stable):
        return best
    if best.success:  # verified, but not stable while a stable equilibrium was asked for
        margin = best.stability_margin
        if abs(margin) <= tol.stability:
            return _with_status(
                best,
                "singular",
                f"singular system: the equilibrium found is not isolated (its reduced Hessian "
                f"is singular: stability margin {margin:.3g} N m/rad^2, within "
                f"+-{tol.stability:.1g}) after {nit} iterations",
                hint_key="neutral",
            )
        return _with_status(
            best,
            "unstable",
            f"only an unstable equilibrium was found (stability margin {margin:.3g} N m/rad^2) "
            f"after {escapes} saddle escape{'' if escapes == 1 else 's'} and {nit} iterations; "
            f"residuals within tolerance",
        )
    failures = best.residuals.failures(tol)
    detail = "; ".join(failures) if failures else "no residual exceeds its tolerance"
    phases = f" (solver phases: {best.message})" if best.message and best.message != detail else ""
    return _with_status(
        best, "not_converged", f"no verified equilibrium after {nit} iterations: {detail}{phases}"
    )


def _with_status(
    result: StaticEquilibrium, status: str, message: str, hint_key: str | None = None
) -> StaticEquilibrium:
    """A failed copy of ``result`` with ``status``, its message and the hint."""
    hint = HINTS[hint_key or status]
    return dataclasses.replace(
        result, success=False, status=status, message=f"{message}; try: {hint}", hint=hint
    )


def _with_nit(result: StaticEquilibrium, nit: int) -> StaticEquilibrium:
    """``result`` reporting ``nit`` iterations (the whole solve, not its last phase)."""
    return result if result.nit == nit else dataclasses.replace(result, nit=nit)


def _failure_at(design, lcmd, q, tol, nit, status, message) -> StaticEquilibrium:
    """A failed result at configuration ``q`` (no cable taut, no stop), for ``status``."""
    lim = design.joint_limit_rad
    q = np.clip(np.where(np.isfinite(q), q, 0.0), -lim, lim)
    zero_c = np.zeros(design.n_cables)
    zero_j = np.zeros(design.n_joints)
    with np.errstate(all="ignore"):
        result, _ = verify(
            design,
            lcmd,
            q,
            evaluate(design, q),
            zero_c,
            np.zeros(design.n_cables, dtype=bool),
            np.zeros(design.n_joints, dtype=int),
            zero_j,
            tol,
            nit=nit,
            note=message,
        )
    if status in HINTS:
        return _with_status(result, status, message)
    return dataclasses.replace(result, success=False, status=status, message=message)


def _infeasible_result(design, lcmd, info, tol) -> StaticEquilibrium:
    """The result for commands that no configuration meets: the least-violation point."""
    message, hint = describe(design, lcmd, info)
    result = _failure_at(design, lcmd, info.q, tol, info.nit, "infeasible", message)
    return dataclasses.replace(result, hint=hint, infeasibility=info)


def require_success(result: StaticEquilibrium) -> StaticEquilibrium:
    """Return ``result`` if it succeeded, else raise the error that matches its status.

    Raises
    ------
    InfeasibleCommandError
        ``status == "infeasible"`` (a :class:`~serpentail.errors.CommandError`), with the
        cables involved, their shortfall [mm] and the nearest feasible command [m].
    ConvergenceError, SingularSystemError, UnstableEquilibriumError
        ``"not_converged"``, ``"singular"``, ``"unstable"``; each a
        :class:`~serpentail.errors.SolverError` with the residuals, the iteration count,
        a hint and the result itself.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> eq = st.solve_statics(d, [0.18, 0.24, 0.24, 0.42, 0.48, 0.48])
    >>> eq.status
    'infeasible'
    >>> try:
    ...     st.require_success(eq)
    ... except st.InfeasibleCommandError as exc:
    ...     print(exc.cables)
    ('1-1', '1-2', '1-3', '2-1')
    """
    if result.success:
        return result
    common = {
        "hint": result.hint,
        "residuals": result.residuals.to_dict(),
        "iterations": int(result.nit),
        "result": result,
    }
    if result.status == "infeasible":
        info = result.infeasibility
        names = result.design.cable_names
        cables = info.cables if info is not None else ()
        shortfall = tuple(info.shortfall_m[names.index(n)] * 1e3 for n in cables) if info else ()
        raise InfeasibleCommandError(
            result.message,
            cables=cables,
            shortfall_mm=shortfall,
            nearest_feasible_lengths_m=None if info is None else info.nearest_feasible_lengths_m,
            **common,
        )
    if result.status == "unstable":
        raise UnstableEquilibriumError(
            result.message, stability_margin=result.stability_margin, **common
        )
    cls = {"singular": SingularSystemError, "not_converged": ConvergenceError}.get(
        result.status, SolverError
    )
    raise cls(result.message, **common)
