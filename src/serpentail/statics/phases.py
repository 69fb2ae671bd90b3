"""The solver's local phases as data: what is tried from one start, in order.

:data:`PHASES` is the sequence :func:`serpentail.solve_statics` walks from a start
(docs/model.md, "How the solver finds it"):

1. ``"warm start"``: the compiled active-set Newton iteration
   (:func:`~serpentail.statics.active_set.solve_active_set`) from the previous result's
   configuration and active set (not applicable without a previous result);
2. ``"interior point"``: the primal-dual interior-point method
   (:func:`serpentail.kernels.interior.interior_point_kernel`, every cable and joint
   stop a barrier at once) from the start, then the same Newton iteration from the
   active set it reads off its end point;
3. ``"Newton from the start"``: the Newton iteration from the active sets read off the
   start (the load-carrying near-taut cables first, then all near-taut ones); from a
   start given as angles, or one off a saddle, this runs before 2.
   (:func:`in_order_for`);
4. ``"continuation"``: the path from the slack straight tail to the command
   (:func:`~serpentail.statics.continuation.continuation`: gravity on, then the cables
   reeled in), each step a warm active-set Newton solve; the start plays no part in it,
   so it is not tried again from the starts off a saddle;
5. ``"SLSQP"``, the last resort with the two below: an SLSQP descent with exact
   gradients from the start, then the Newton polish from the active sets read off its end point;
6. ``"feasibility restoration"``: SLSQP again from the least-violation configuration
   (:func:`~serpentail.statics.feasibility.least_violation`) and the polish; not
   applicable when the start already meets the commands (5. ran from it), failed when
   no configuration within the joint limits does;
7. ``"augmented Lagrangian"``: a bound-constrained augmented-Lagrangian search from the
   start, and the polish.

Phases 1 and 3 (:data:`NEWTON_PHASES`) are the Newton phases; 1 to 4
(:data:`FAST_PHASES`) are what a solve tries before the feasibility check, and 5 to 7
(:data:`LAST_RESORT_PHASES`) the scipy descents after it; :data:`ESCAPE_PHASES` (all
but the continuation) are tried from the starts off a saddle.  Every phase returns an
:class:`Outcome`: ``converged`` with a candidate that meets every complementarity
condition, ``failed`` with a reason, or ``not_applicable``.  :func:`walk` runs phases
until one converges; the stability test, the self-check and the saddle escapes around it
are :mod:`serpentail.statics.solver`'s.

:class:`Outcome`, :class:`Phase`, :data:`PHASES`, :func:`walk` and :func:`run_phase` are
internal but stable API of the statics layer (the tests use them).
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..kernels.interior import INTERIOR_CONVERGED, interior_point_kernel
from .active_set import Candidate, active_set_guesses, solve_active_set
from .continuation import continuation
from .descent import augmented_lagrangian, slsqp_descent
from .equilibrium import Tolerances
from .evaluation import evaluate
from .feasibility import FEASIBILITY_TOL_M, least_violation
from .start import Start
from .symmetry import command_mirrors

#: Newton steps of the interior-point phase.
INTERIOR_MAX_ITER = np.int64(150)

__all__ = [
    "DESCENT_PHASES",
    "ESCAPE_PHASES",
    "FAST_PHASES",
    "LAST_RESORT_PHASES",
    "NEWTON_PHASES",
    "PHASES",
    "Kind",
    "Outcome",
    "Phase",
    "phase_named",
    "run_phase",
    "walk",
]


class Kind(enum.Enum):
    """How a phase ended."""

    CONVERGED = "converged"
    FAILED = "failed"
    NOT_APPLICABLE = "not_applicable"


@dataclass(frozen=True)
class Outcome:
    """What a phase (or a walk of phases) found.

    Attributes
    ----------
    kind : Kind
    candidate : Candidate or None
        ``converged`` only: a point that meets every complementarity condition, with its
        active set (not yet self-checked), its iteration count and its note.
    reason : str
        ``failed`` (and ``not_applicable``): why, in words; a failed walk joins the
        reasons of its reported phases with ``"; "``.
    q : ndarray (2N,) or None
        ``failed`` only: where the phase ended [rad] (a descent's end point), or None
        when it did not move.
    nit : int
        Iterations spent; for a converged outcome, equal to ``candidate.nit``.
    """

    kind: Kind
    candidate: Candidate | None = None
    reason: str = ""
    q: np.ndarray | None = None
    nit: int = 0

    @classmethod
    def converged(cls, candidate: Candidate) -> Outcome:
        """Return a converged outcome; its ``nit`` is the candidate's."""
        return cls(Kind.CONVERGED, candidate=candidate, nit=candidate.nit)

    @classmethod
    def failed(cls, reason: str, q: np.ndarray | None = None, nit: int = 0) -> Outcome:
        """Return a failed outcome, with the end point ``q`` [rad] if the phase moved."""
        return cls(Kind.FAILED, reason=reason, q=q, nit=nit)

    @classmethod
    def not_applicable(cls, reason: str) -> Outcome:
        """Return the outcome of a phase that does not apply to this start."""
        return cls(Kind.NOT_APPLICABLE, reason=reason)


#: Signature of a phase: ``run(design, lcmd [m], start, tolerances) -> Outcome``.
PhaseFunction = Callable[[TailDesign, np.ndarray, Start, Tolerances], Outcome]


@dataclass(frozen=True)
class Phase:
    """One phase of the solver.

    Attributes
    ----------
    name : str
        Its name; a result it finds has the message ``f"converged ({name})"``.
    run : callable
        ``run(design, lcmd, start, tolerances) -> Outcome``.
    reported : bool
        Whether its failure reason goes into the message of a result no phase found
        (True for the descents; the Newton attempts failing is the ordinary way into
        them).
    """

    name: str
    run: PhaseFunction
    reported: bool


def _polish(design, lcmd, q, tol, nit: int, reason: str) -> Outcome:
    """Newton polish from the active sets read off ``q``, after ``nit`` iterations."""
    for active, stop_sign in active_set_guesses(design, lcmd, q):
        cand = solve_active_set(design, lcmd, q, active, stop_sign, tol)
        if cand is not None:
            return Outcome.converged(
                Candidate(cand.q, cand.active, cand.stop_sign, cand.nit + nit, cand.note)
            )
    return Outcome.failed(reason, q=q, nit=nit)


def newton_from_warm_start(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"warm start"``: Newton from the previous result's active set."""
    warm = start.warm
    if warm is None:
        return Outcome.not_applicable("no previous result")
    cand = solve_active_set(design, lcmd, warm.q, warm.active, warm.stop_sign, tol)
    if cand is None:
        return Outcome.failed("no KKT point from the previous result's active set")
    return Outcome.converged(cand)


def newton_from_start(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"Newton from the start"``: Newton from the active sets read off the start."""
    for active, stop_sign in active_set_guesses(design, lcmd, start.q, pruned_first=True):
        cand = solve_active_set(design, lcmd, start.q, active, stop_sign, tol)
        if cand is not None:
            return Outcome.converged(cand)
    return Outcome.failed("no KKT point from the active sets read off the start")


def interior_point_from_start(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"interior point"``: the barrier method from the start, then the polish.

    :func:`serpentail.kernels.interior.interior_point_kernel` from the start's
    configuration, then the active-set Newton method from its end point: from the
    load-carrying set of the constraints within 1e-7 of their bound there (a
    non-negative least-squares support, :func:`active_set_guesses`), else from the set
    the kernel read off its multipliers, else from every near-active constraint.  The
    first is tried first because it fails least: a weakly active cable or stop, with both
    its slack and its multiplier near zero, can make the kernel's set degenerate, and a
    failed Newton attempt costs 60 iterations.  When none finds a KKT point, the next
    phase runs.
    """
    params = kernel_params(design)
    mirrors = command_mirrors(design, lcmd)
    signs = np.array([m.signs for m in mirrors], dtype=float).reshape(len(mirrors), len(start.q))
    r = interior_point_kernel(
        np.ascontiguousarray(start.q, dtype=float), lcmd, params, INTERIOR_MAX_ITER, signs
    )
    if r.status != INTERIOR_CONVERGED:
        return Outcome.failed(f"interior point: no convergence in {r.nit} steps", nit=r.nit)
    guesses = active_set_guesses(design, lcmd, r.q, pruned_first=True)
    pruned = next(guesses)
    tried = []
    cand = None
    for active, stop_sign in itertools.chain((pruned, (r.active, r.stop_sign)), guesses):
        if any(np.array_equal(active, a) and np.array_equal(stop_sign, s) for a, s in tried):
            continue
        tried.append((active, stop_sign))
        cand = solve_active_set(design, lcmd, r.q, active, stop_sign, tol)
        if cand is not None:
            break
    if cand is None:
        return Outcome.failed("interior point: no KKT point from its active set", nit=r.nit)
    return Outcome.converged(Candidate(cand.q, cand.active, cand.stop_sign, cand.nit + r.nit))


def continuation_from_slack_straight(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"continuation"``: from the slack straight tail to the command.

    The candidate's note names the snap-throughs on the way, if any (``"1
    snap-through"``); the result's message then reads ``"converged (continuation, 1
    snap-through)"``.
    """
    path = continuation(design, lcmd, tol)
    if path.candidate is None:
        return Outcome.failed(f"{path.reason} at {path.s:.3g} of the path", nit=path.steps)
    return Outcome.converged(path.candidate)


def slsqp_then_polish(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"SLSQP"``: SLSQP from the start, then the Newton polish."""
    q, nit, message = slsqp_descent(design, lcmd, start.q)
    return _polish(design, lcmd, q, tol, nit, f"SLSQP: {message}")


def restore_feasibility_then_polish(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"feasibility restoration"``: SLSQP from the least-violation configuration."""
    q_feasible, excess, nit = least_violation(design, lcmd, start.q)
    if excess > FEASIBILITY_TOL_M:
        names = design.cable_names
        over = evaluate(design, q_feasible, order=1).lengths_m - lcmd
        worst = int(np.argmax(over))
        return Outcome.failed(
            f"the commands look infeasible within the joint limits: the best "
            f"configuration found still has cable {names[worst]} "
            f"{over[worst] * 1e3:.3g} mm longer than commanded",
            nit=nit,
        )
    if nit == 0:
        return Outcome.not_applicable("the start meets the commands: SLSQP ran from it")
    q, it, _ = slsqp_descent(design, lcmd, q_feasible)
    return _polish(design, lcmd, q, tol, nit + it, "no KKT point from a restored feasible start")


def augmented_lagrangian_then_polish(design, lcmd, start: Start, tol: Tolerances) -> Outcome:
    """Phase ``"augmented Lagrangian"``: the augmented-Lagrangian search, then the polish."""
    q, nit = augmented_lagrangian(design, lcmd, start.q)
    return _polish(design, lcmd, q, tol, nit, "augmented Lagrangian: no KKT point")


#: Every local phase, in the order they are tried from a start.
PHASES: tuple[Phase, ...] = (
    Phase("warm start", newton_from_warm_start, reported=False),
    Phase("interior point", interior_point_from_start, reported=False),
    Phase("Newton from the start", newton_from_start, reported=False),
    Phase("continuation", continuation_from_slack_straight, reported=True),
    Phase("SLSQP", slsqp_then_polish, reported=True),
    Phase("feasibility restoration", restore_feasibility_then_polish, reported=True),
    Phase("augmented Lagrangian", augmented_lagrangian_then_polish, reported=True),
)
#: The Newton phases (compiled Newton only, no barrier and no descent).
NEWTON_PHASES: tuple[Phase, ...] = (PHASES[0], PHASES[2])
#: The continuation and the descents with their polish, for when the Newton phases and
#: the interior-point method find nothing.
DESCENT_PHASES: tuple[Phase, ...] = PHASES[3:]
#: What a cold solve tries before the feasibility check: Newton, the interior point
#: method, then the continuation.
FAST_PHASES: tuple[Phase, ...] = PHASES[:4]
#: The last resort, after the feasibility check: the scipy descents and their polish.
LAST_RESORT_PHASES: tuple[Phase, ...] = PHASES[4:]
#: The phases tried from a start off a saddle (the continuation does not use the start).
ESCAPE_PHASES: tuple[Phase, ...] = tuple(p for p in PHASES if p.name != "continuation")


def _found(phase: Phase, outcome: Outcome, nit_before: int) -> Outcome:
    """Name the converged ``outcome`` of ``phase``; count ``nit_before`` iterations too."""
    c = outcome.candidate  # built field by field: dataclasses.replace costs ~8 us a solve
    how = f"{phase.name}, {c.note}" if c.note else phase.name
    cand = Candidate(c.q, c.active, c.stop_sign, nit_before + outcome.nit, f"converged ({how})")
    return Outcome.converged(cand)


def in_order_for(phases: Sequence[Phase], start: Start) -> tuple[Phase, ...]:
    """Return ``phases`` in the order they are tried from ``start``.

    From the cold start (``start.cold``) as listed: the interior-point method before
    Newton from the start.  From a start given as angles, or one off a saddle, Newton
    first: the start was chosen to lie in the basin it is meant for, and Newton
    converges there in a few steps where the interior-point method would first move it
    off the joint stops and relax it under the barrier.
    """
    phases = tuple(phases)
    if start.cold:
        return phases
    names = [p.name for p in phases]
    if "interior point" in names and "Newton from the start" in names:
        i, j = names.index("interior point"), names.index("Newton from the start")
        if i < j:
            phases = (*phases[:i], phases[j], *phases[i + 1 : j], phases[i], *phases[j + 1 :])
    return phases


def walk(
    phases: Sequence[Phase], design: TailDesign, lcmd: np.ndarray, start: Start, tol: Tolerances
) -> Outcome:
    """Run ``phases`` from ``start`` in order until one converges.

    The order is that of :func:`in_order_for`: as given from the cold start, Newton from
    the start before the interior-point method from any other.

    Parameters
    ----------
    phases : sequence of Phase
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    start : Start
    tol : Tolerances

    Returns
    -------
    Outcome
        ``converged``: the first phase's candidate, with the note
        ``f"converged ({phase.name})"`` and the iterations of every phase walked.
        Otherwise ``failed``, with the reasons of the reported phases joined by
        ``"; "``, the last end point of a phase that moved (else the start's ``q``) and
        the iterations of every phase.
    """
    nit = 0
    reasons = []
    q_end = start.q
    for phase in in_order_for(phases, start):
        outcome = phase.run(design, lcmd, start, tol)
        if outcome.kind is Kind.CONVERGED:
            return _found(phase, outcome, nit)
        nit += outcome.nit
        if outcome.kind is Kind.FAILED:
            if phase.reported:
                reasons.append(outcome.reason)
            if outcome.q is not None:
                q_end = outcome.q
    return Outcome.failed("; ".join(reasons), q=q_end, nit=nit)


def phase_named(name: str) -> Phase:
    """Return the phase of :data:`PHASES` called ``name``.

    Raises
    ------
    KeyError
        No phase has that name.
    """
    for phase in PHASES:
        if phase.name == name:
            return phase
    raise KeyError(f"no phase {name!r}; the phases are {[p.name for p in PHASES]}")


def run_phase(
    name: str,
    design: TailDesign,
    lengths_m,
    start: Start | np.ndarray,
    tolerances: Tolerances | None = None,
) -> Outcome:
    """Run the one phase called ``name`` from ``start``, as the solver would.

    Internal but stable (for tests that compare phases): no stability test and no
    self-check; :func:`serpentail.statics.active_set.build_equilibrium` turns a converged
    outcome's candidate into a verified result.

    Parameters
    ----------
    name : str
        One of the names in :data:`PHASES`.
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded cable lengths [m].
    start : Start or array_like (2N,)
        The start, or joint angles [rad] (no warm start).
    tolerances : Tolerances, optional

    Returns
    -------
    Outcome
        The phase's own outcome; when converged, its candidate has the note
        ``f"converged ({name})"`` (as from :func:`walk`).
    """
    if not isinstance(start, Start):
        start = Start(np.ascontiguousarray(start, dtype=float))
    lcmd = np.ascontiguousarray(lengths_m, dtype=float)
    phase = phase_named(name)
    outcome = phase.run(design, lcmd, start, tolerances or Tolerances())
    return _found(phase, outcome, 0) if outcome.kind is Kind.CONVERGED else outcome
