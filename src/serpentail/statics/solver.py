"""Exact statics: a stable equilibrium with unilateral cables and one-way joint stops.

The equilibrium is found as a local minimum of the potential ``V(q)`` (gravity plus
springs) subject to ``L_c(q) <= L_cmd,c`` for every cable and ``|q_m| <= limit`` for every
joint (docs/model.md, "The statics, as solved").  Steps (docs/model.md, "How the solver
finds it"):

1. a start (:mod:`serpentail.statics.start`): the previous result (warm start) or the
   uniform-bend configuration that best meets the commands (the paper's own guess);
2. the fast path: the Newton phases of :mod:`serpentail.statics.phases`, an active-set
   Newton method on the KKT equations with the exact Hessian (compiled), which adds and
   releases cables and stops until every complementarity condition holds: from the warm
   start's active set, else from the active sets read off the start (the load-carrying
   near-taut cables first); if they find nothing, the continuation from the slack
   straight tail (:mod:`serpentail.statics.continuation`: warm Newton steps along
   gravity and the reeling-in of the cables, snap-throughs taken and named in the
   message); a verified stable result is returned at once;
3. only if that fails: feasibility (:mod:`serpentail.statics.feasibility`: commands that no
   configuration within the joint limits can meet are reported with the cables
   involved, their shortfall and the nearest feasible command), then, as the last
   resort, the descent phases (SLSQP with exact gradients, SLSQP from a least-violation
   start, an augmented-Lagrangian search), each followed by the same Newton polish; the
   first start reuses what the fast path found instead of running it again;
4. the stability test on the reduced Hessian; at a saddle, a step of
   :data:`SADDLE_STEP_RAD` both ways along the direction of negative curvature and all
   the phases but the continuation again from each (this breaks mirror symmetry when
   it must), at most ``max_saddle_escapes`` times; between two stable ends of equal
   energy (mirror images) the rule of :mod:`serpentail.statics.symmetry` picks;
5. a cold solve (no ``initial``) of a mirror-symmetric command returns the side that
   rule picks (docs/model.md, "Which equilibrium a cold solve returns").

Every result is checked against its own equilibrium (through the force recursion, the
compiled counterpart of :mod:`serpentail.model.loads`, independent of the energy derivatives
the solver used) and complementarity conditions
(:func:`serpentail.statics.active_set.build_equilibrium`).

Failures are returned, not raised: the result has ``success = False`` and a ``status``
(``"infeasible"``, ``"not_converged"``, ``"singular"`` or ``"unstable"``) with a one-line
``message`` that gives the residuals, the iteration count and a hint
(:mod:`serpentail.statics.verdicts`).  :func:`require_success` turns them into the
matching exception of :mod:`serpentail.errors`.  Only malformed input (a wrong number of
lengths, a bad ``initial``) raises :class:`~serpentail.errors.CommandError` directly.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..kernels import LAPACK_MIN_SIZE, Loads, blas_threads_for, kernel_params
from ..kernels.sweep import warm_step_kernel
from ..model.cables import check_cable_lengths
from .active_set import (
    Candidate,
    active_set_guesses,
    build_equilibrium,
    default_max_changes,
    solve_active_set,
)
from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .feasibility import check_feasibility
from .kkt import TENSION_RULES
from .phases import (
    ESCAPE_PHASES,
    FAST_PHASES,
    LAST_RESORT_PHASES,
    NEWTON_PHASES,
    PHASES,
    Kind,
    Outcome,
    Phase,
    walk,
)
from .start import Start, start_from
from .symmetry import canonical_configuration
from .verdicts import classify, infeasible_result, require_success, singular_result
from .verification import equilibrium_from_check

__all__ = ["Tolerances", "Residuals", "StaticEquilibrium", "solve_statics", "require_success"]

#: Size of the step off a saddle, along the negative-curvature direction [rad].
SADDLE_STEP_RAD = 0.05
#: Energies within this (relative, at least 1 J absolute scale) are a tie between mirror
#: images, decided by the rule of :mod:`serpentail.statics.symmetry`.
MIRROR_ENERGY_TOL_REL = 1e-9


#: The default acceptance thresholds, built once (a frozen dataclass: shared safely).
_DEFAULT_TOLERANCES = Tolerances()
#: The message of a result found by the warm-start phase (as :func:`walk` names it).
_WARM_NOTE = f"converged ({NEWTON_PHASES[0].name})"


def solve_statics(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    tolerances: Tolerances | None = None,
    require_stable: bool = True,
    max_saddle_escapes: int = 4,
    method: str = "exact",
    search: str = "local",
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
    search : {"local", "global"}
        ``"local"`` (default): the stable equilibrium this start leads to.  ``"global"``:
        the lowest-energy stable equilibrium over many starts, the others in
        ``other_equilibria`` (:func:`serpentail.statics.global_search.solve_global`);
        ``initial`` is then one more start, and the local solves use the defaults of
        ``require_stable`` and ``max_saddle_escapes``.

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
    if search == "global":
        from .global_search import solve_global

        return solve_global(
            design,
            lengths_m,
            initial,
            local_solve=solve_statics,
            tolerances=tolerances,
            method=method,
        )
    if search != "local":
        raise CommandError(f"search = {search!r}: must be 'local' or 'global'")
    if method == "paper":
        from .paper_method import solve_statics_paper

        return solve_statics_paper(design, lengths_m, initial, tolerances=tolerances)
    if method != "exact":
        raise CommandError(f"method = {method!r}: must be 'exact' or 'paper'")
    tol = tolerances or _DEFAULT_TOLERANCES
    lcmd = check_cable_lengths(design, lengths_m)
    start = start_from(design, lcmd, initial)
    if not isinstance(max_saddle_escapes, (int, np.integer)) or max_saddle_escapes < 0:
        raise CommandError(f"max_saddle_escapes = {max_saddle_escapes!r}: must be an integer >= 0")
    if start.warm is not None and design.n_joints <= LAPACK_MIN_SIZE:
        warm = _warm_result(design, lcmd, start, tol, require_stable)
        if warm is not None:  # the common warm step: no BLAS limit to set (~14 us)
            return warm
    # one BLAS thread at every size: below LAPACK_MIN_SIZE joints the kernels still call
    # LAPACK for eigenvalues and SVDs, and threaded OpenBLAS on a loaded machine made a
    # failed 30-joint Newton attempt 60 times slower (docs/performance.md)
    with blas_threads_for(max(design.n_joints, LAPACK_MIN_SIZE + 1)):
        result = _solve_checked(design, lcmd, start, tol, require_stable, max_saddle_escapes)
        if initial is None and result.success:
            result = _canonical_result(design, lcmd, result, tol)
        return result


def _solve_checked(design, lcmd, start: Start, tol, require_stable, max_saddle_escapes):
    """Fast path, feasibility, the full sequence and the verdict (see the module)."""
    fast = _fast_path(design, lcmd, start, tol, require_stable)
    if fast.result is not None:
        return fast.result
    infeasible = check_feasibility(design, lcmd, start.q)
    if infeasible is not None:
        return infeasible_result(design, lcmd, infeasible, tol)
    try:
        best, total_nit, escapes = _escape_saddles(
            design, lcmd, start, fast, tol, require_stable, max_saddle_escapes
        )
    except (np.linalg.LinAlgError, FloatingPointError) as exc:
        # a singular or overflowing computation inside the solver, reported, never raised
        return singular_result(design, lcmd, start.q, tol, exc)
    return classify(_with_nit(best, total_nit), tol, total_nit, require_stable, escapes)


@dataclass(frozen=True)
class _FastPath:
    """What the fast path found from the first start.

    ``result``: the accepted result, or None.  ``newton``: the outcome of the Newton
    phases (a converged candidate that was rejected, or a failure); ``remaining``: the
    phases the full sequence still has to walk from the first start when ``newton`` did
    not converge (all of them when the fast path stopped on a numerical error, so that
    the full sequence meets the error again and reports it).
    """

    result: StaticEquilibrium | None
    newton: Outcome
    remaining: tuple[Phase, ...]


def _fast_path(design, lcmd, start: Start, tol, require_stable) -> _FastPath:
    """Run the common case in a few hundred microseconds, and the continuation if need be.

    The Newton phases, then the continuation (:data:`FAST_PHASES`), and the self-check
    of the candidate they find.  The result is kept only if it passes every check (and
    is stable if required).
    """
    try:
        newton = walk(FAST_PHASES, design, lcmd, start, tol)
        if newton.kind is not Kind.CONVERGED:
            return _FastPath(None, newton, LAST_RESORT_PHASES)
        cand = newton.candidate
        result, _ = build_equilibrium(design, lcmd, cand, tol, cand.nit, cand.note)
    except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError) as exc:
        return _FastPath(None, Outcome.failed(f"{type(exc).__name__} ({exc})"), PHASES)
    if _accepted(result, require_stable):
        return _FastPath(result, newton, ())
    return _FastPath(None, newton, ())  # a saddle or a rejected point: the full sequence decides


def _accepted(result: StaticEquilibrium, require_stable: bool) -> bool:
    """Tell whether the fast path keeps ``result``: every residual finite and within tolerance."""
    return (
        result.success
        and (result.stable or not require_stable)
        and math.isfinite(result.energy_J)
        and not math.isnan(result.stability_margin)
    )


def _warm_result(design, lcmd, start: Start, tol, require_stable) -> StaticEquilibrium | None:
    """Return the warm-start phase's accepted result, or None (then the whole solve runs).

    Small warm steps converge in a few pure Newton steps without LAPACK, so this runs
    before the BLAS limit of :func:`solve_statics`; what it finds is what the fast path
    would return: the first phase of :data:`NEWTON_PHASES` (``"warm start"``) and the
    self-check of :func:`~serpentail.statics.active_set.build_equilibrium`, in one
    compiled call (:func:`serpentail.kernels.sweep.warm_step_kernel`: the same kernels,
    the same candidate, note and count).
    """
    warm = start.warm
    try:
        out = warm_step_kernel(
            warm.q,
            np.asarray(warm.active, dtype=np.bool_),
            np.asarray(warm.stop_sign, dtype=np.int64),
            np.ascontiguousarray(lcmd, dtype=float),
            kernel_params(design),
            tol.kernel_array(),
            default_max_changes(len(lcmd), len(warm.q)),
        )
    except (np.linalg.LinAlgError, FloatingPointError, ZeroDivisionError):
        return None
    if not out.converged:
        return None
    flat = out.loads_flat
    loads = Loads(
        flat[0:3],
        flat[3:6],
        flat[6:9],
        flat[9:12],
        flat[12:15],
        flat[15:18],
        flat[18:27].reshape(3, 3),
    )
    result = equilibrium_from_check(
        design,
        lcmd,
        out.q,
        out.lengths_m,
        out.energy_J,
        out.tensions_N,
        out.taut,
        out.stop_sign,
        out.reactions_Nm,
        out.residuals,
        out.margin,
        loads,
        tol,
        nit=out.nit,
        note=_WARM_NOTE,
        tension_rule=TENSION_RULES[out.rule],
    )
    return result if _accepted(result, require_stable) else None


def _local_solve(design, lcmd, start: Start, tol, fast: _FastPath | None) -> tuple[Candidate, bool]:
    """Walk the phases from one start: ``(candidate, converged)``.

    An unconverged candidate sits at the last descent's end point, with the phases'
    notes.  ``fast``: what the fast path found from this start, reused (None for the
    starts off a saddle).
    """
    if fast is None:
        outcome = walk(ESCAPE_PHASES, design, lcmd, start, tol)
    elif fast.newton.kind is Kind.CONVERGED:
        outcome = fast.newton
    else:
        outcome = walk(fast.remaining, design, lcmd, start, tol)
    if outcome.kind is Kind.CONVERGED:
        return outcome.candidate, True
    active, stop_sign = next(active_set_guesses(design, lcmd, outcome.q))
    return Candidate(outcome.q, active, stop_sign, outcome.nit, outcome.reason), False


def _escape_saddles(design, lcmd, start: Start, fast: _FastPath, tol, require_stable, max_escapes):
    """Walk the phases from the start, and at a saddle from a step off it both ways.

    Returns ``(best result, iterations, saddle escapes tried)``.
    """
    total_nit = 0
    best: StaticEquilibrium | None = None
    starts: list[tuple[Start, _FastPath | None]] = [(start, fast)]
    escapes = 0
    for attempt in range(max_escapes + 1):
        escapes = attempt
        found = []
        for s, known in starts:
            cand, ok = _local_solve(design, lcmd, s, tol, known)
            total_nit += cand.nit
            result, direction = build_equilibrium(
                design, lcmd, cand, tol, total_nit, cand.note or "converged"
            )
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
            best = _pick(design, lcmd, [f[0] for f in (stable or good)])
            break
        saddle, direction = min(good, key=lambda f: f[0].energy_J)
        best = saddle
        if not np.all(np.isfinite(direction)) or not np.any(direction):
            break
        step = SADDLE_STEP_RAD * direction / max(np.max(np.abs(direction)), 1e-300)
        starts = [(Start(saddle.q + step), None), (Start(saddle.q - step), None)]
    return best, total_nit, escapes


def _pick(design, lcmd, pool: list[StaticEquilibrium]) -> StaticEquilibrium:
    """Return the lowest-energy result of ``pool``; between mirror images, by the rule.

    Results whose energies agree within :data:`MIRROR_ENERGY_TOL_REL` are ties (two
    mirror images have the same energy but for round-off); among ties the one that is
    its own canonical configuration (:func:`~serpentail.statics.symmetry.
    canonical_configuration`: the first clearly non-zero odd angle positive) wins.
    """
    low = min(r.energy_J for r in pool)
    tie = MIRROR_ENERGY_TOL_REL * max(abs(low), 1.0)
    ties = [r for r in pool if r.energy_J <= low + tie]
    canonical = [r for r in ties if not canonical_configuration(design, lcmd, r.q)[1]]
    return min(canonical or ties, key=lambda r: r.energy_J)


def _canonical_result(design, lcmd, result: StaticEquilibrium, tol) -> StaticEquilibrium:
    """Return ``result``, or its mirror image if the rule picks that side (cold solves).

    For a mirror-symmetric command the mirror image of an answer is an equally good
    answer; which one a cold solve reaches can depend on round-off (a Newton step off
    the mirror plane along a direction whose sign LAPACK chooses).  The mirror image is
    solved again from its configuration (Newton converges at once) and self-checked; if
    that fails for any reason, ``result`` is returned unchanged.
    """
    q_c, flipped = canonical_configuration(design, lcmd, result.q)
    if not flipped:
        return result
    for active, stop_sign in active_set_guesses(design, lcmd, q_c):
        cand = solve_active_set(design, lcmd, q_c, active, stop_sign, tol)
        if cand is None:
            continue
        image, _ = build_equilibrium(design, lcmd, cand, tol, result.nit, result.message)
        if image.success and image.stable == result.stable:
            return image
    return result


def _nan_last(residuals: Residuals) -> float:
    """Sort key: the equilibrium residual, with non-finite residuals last."""
    value = residuals.equilibrium_Nm
    return value if np.isfinite(value) else np.inf


def _with_nit(result: StaticEquilibrium, nit: int) -> StaticEquilibrium:
    """Return ``result`` reporting ``nit`` iterations (the whole solve, not its last phase)."""
    return result if result.nit == nit else dataclasses.replace(result, nit=nit)
