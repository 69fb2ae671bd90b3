"""Continuation from the slack straight tail to the command: the solver's globalisation.

A cold solve whose Newton phases fail from the uniform-bend start (docs/model.md, "How
the solver finds it") follows a path of problems instead, each solved by the warm
active-set Newton method (:func:`serpentail.kernels.newton.active_set_kernel`) from the
solution of the one before:

* at ``s = 0`` the tail is straight, gravity is off and every cable is
  :data:`SLACK_M` longer than both its straight length and its command: ``q = 0`` with
  no cable taut and no joint on a stop is the exact (stable) equilibrium;
* on the first half of the path gravity grows linearly to the design's value, the cables
  held at those slack lengths (the tail sags, and may come to rest on stops or pull
  cables taut);
* on the second half the cables are reeled in linearly to their commanded lengths.

That is the quasi-static history of a tail released under gravity with its cables paid
out, then commanded by reeling them in: the equilibrium at its end is the one the
physical tail reaches along that history (docs/model.md, "Which equilibrium a cold solve
returns").  Every step is a warm Newton solve; the active-set loop inside it adds a
cable that goes taut, releases one that goes slack, and holds or releases a joint at a
stop, so the events are crossed (and located to within the step) without any special
case.  Step-size control: a step that fails, or that moves a joint by more than
:data:`MAX_STEP_RAD`, is halved; a step that converges in a few iterations is doubled.
A failed short step is retried (:func:`_retry`); a retry that fails too ends the
continuation (:data:`FAILED_RETRIES`), and the solver goes on to its last resort.
The plain steps and their step-size control run in one compiled loop
(:func:`serpentail.kernels.continuation.continuation_steps_kernel`); only the retries
come back to Python.

A fold (snap-through): when the branch ends, no step however short stays near it.  Once
the step has shrunk below :data:`FOLD_STEP`, a step that converges far away (the warm
Newton iteration descends the energy with its inertia correction, so it lands in the
next stable well) is accepted as the jump beyond the fold and recorded as a
:class:`SnapThrough` with where it happened on the path.

:func:`continuation` is internal but stable API of the statics layer (the phases and
the tests use it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..kernels.check import finish_kernel
from ..kernels.continuation import (
    PATH_DONE,
    PATH_RETRY,
    PATH_STEP_TOO_SMALL,
    PATH_TOO_MANY_STEPS,
    continuation_step_kernel,
    continuation_steps_kernel,
)
from ..kernels.energy import evaluate_kernel
from ..kernels.newton import guess_active_set_kernel
from ..model.cables import straight_cable_lengths
from .active_set import ACTIVE_LENGTH_M, ACTIVE_LIMIT_RAD, Candidate, default_max_changes
from .equilibrium import Tolerances

__all__ = [
    "FAILED_RETRIES",
    "FOLD_STEP",
    "MAX_STEP_RAD",
    "MAX_STEPS",
    "SLACK_M",
    "ContinuationResult",
    "SnapThrough",
    "continuation",
    "path_problem",
]

#: How much longer than its straight length and its command every cable starts [m].
SLACK_M = 1e-3
#: Largest joint move of one accepted continuation step on a branch [rad].
MAX_STEP_RAD = 0.35
#: Below this step (in path parameter) a far jump is taken as a snap-through.
FOLD_STEP = 1.0 / 1024
#: Smallest step before the continuation gives up.
MIN_STEP = 1e-7
#: Most steps (accepted or not) of one continuation.
MAX_STEPS = 400
#: First step, and largest step, in path parameter (the first step is short: the
#: predictor's step control lengthens it after one step, where a long first step that
#: fails costs its whole iteration cap, :data:`STEP_TOTAL_ITERATIONS`).
FIRST_STEP, LARGEST_STEP = 1.0 / 16, 0.5
#: A step this short that fails is retried from the active set read off the last point,
#: then skipped over by up to :data:`SKIPS` steps of :data:`SKIP_STEP`.
RETRY_STEP = 1.0 / 4096
#: Skips over a degenerate event, and their length in path parameter.
SKIPS, SKIP_STEP = 4, 1.0 / 64
#: Failed retries after which the continuation gives up.  Each retry already tries the
#: long solve of a jump, the step off a bifurcation, the active sets read off the last
#: point and the skips beyond it; a shorter step from (nearly) the same point repeats
#: the same problems (the skips exactly), and over the general suite (``serpentail bench
#: --suite general``) no continuation that failed a retry ever reached the command,
#: while each failed retry cost up to 0.7 s (docs/performance.md, "General designs").
FAILED_RETRIES = 1
#: Newton iterations allowed in each solve of a step.
STEP_NEWTON_ITERATIONS = 20
#: Newton iterations allowed in a whole step (every active-set change included).  A step
#: from the predicted point converges in a few (6 on average over the general suite);
#: one that has not after this many is failing, and near a fold the failed steps are
#: most of the continuation's time (benchmarks/dev_continuation_profile.py).
STEP_TOTAL_ITERATIONS = 60
#: Newton iterations of each solve, and of the whole step, when jumping a fold (the
#: longest jump of the general suite, ``serpentail bench --suite general``, took 652; a
#: failed one costs the whole cap, several of them per failed step).
FOLD_NEWTON_ITERATIONS, FOLD_TOTAL_ITERATIONS = 60, 800
#: Step off a branch at a bifurcation, along its least-curvature direction [rad].
BIFURCATION_STEP_RAD = 0.05
#: A step that converges within this many Newton iterations doubles the next one.
EASY_ITERATIONS = 8
#: The next step is at most as long as moves the joints by this fraction of
#: :data:`MAX_STEP_RAD`, extrapolated from the last step's move (about proportional to
#: the step on a branch), and starts from the secant predictor (0: neither).
PREDICTED_MOVE = 0.5
#: Whether a step accepted right after a rejected one keeps its length instead of
#: doubling (which, near a fold, would only repeat the rejected step).
NO_GROWTH_AFTER_REJECTION = True


@dataclass(frozen=True)
class SnapThrough:
    """A jump beyond a fold of the equilibrium branch.

    Attributes
    ----------
    s : float
        Where on the path the jump landed (0 to 1; above 0.5 the cables are being
        reeled in).
    s_before : float
        The last point of the branch before it (at most :data:`FOLD_STEP` earlier, or
        ``SKIPS * SKIP_STEP`` after a skip over a degenerate event).
    jump_rad : float
        The largest joint move of the jump [rad].
    q_before, q_after : ndarray (2N,)
        The configurations before and after the jump [rad].
    """

    s: float
    s_before: float
    jump_rad: float
    q_before: np.ndarray
    q_after: np.ndarray


@dataclass(frozen=True)
class ContinuationResult:
    """What :func:`continuation` found.

    Attributes
    ----------
    candidate : Candidate or None
        The equilibrium at the end of the path (``s = 1``: the command), with its active
        set, not yet self-checked; None if the path was not followed to its end.
    s : float
        How far the path was followed (1.0 on success).
    steps : int
        Steps tried, accepted and rejected (a retry of a short step counts as one).
    snap_throughs : tuple of SnapThrough
        The folds jumped, in path order.
    q : ndarray (2N,)
        The last accepted configuration [rad].
    reason : str
        Why it stopped short (empty on success).
    """

    candidate: Candidate | None
    s: float
    steps: int
    snap_throughs: tuple[SnapThrough, ...]
    q: np.ndarray
    reason: str = ""


def path_problem(design: TailDesign, lcmd: np.ndarray, s: float) -> tuple[float, np.ndarray]:
    """Return the gravity [m/s^2] and commanded lengths [m] at ``s`` on the path.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        The command at the end of the path [m].
    s : float
        Path parameter, 0 to 1.

    Returns
    -------
    gravity_m_s2 : float
    lengths_m : ndarray (C,)
    """
    slack = np.maximum(straight_cable_lengths(design), lcmd) + SLACK_M
    return _problem_at(design.gravity_m_s2, slack, lcmd, s)


def _problem_at(gravity, slack, lcmd, s):
    """Gravity and lengths at ``s``: gravity on over the first half, then reeling in."""
    g = gravity * min(1.0, 2.0 * s)
    reel = max(0.0, 2.0 * s - 1.0)
    lengths = lcmd.copy() if reel >= 1.0 else slack + reel * (lcmd - slack)
    return g, lengths


def continuation(
    design: TailDesign, lcmd: np.ndarray, tol: Tolerances, max_steps: int = MAX_STEPS
) -> ContinuationResult:
    """Follow the path from the slack straight tail (``s = 0``) to the command (``s = 1``).

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    tol : Tolerances
        The Newton iteration's thresholds.
    max_steps : int
        Newton solves allowed.

    Returns
    -------
    ContinuationResult
    """
    params = kernel_params(design)
    lcmd = np.ascontiguousarray(lcmd, dtype=float)
    slack = np.maximum(straight_cable_lengths(design), lcmd) + SLACK_M
    n_j, n_c = design.n_joints, design.n_cables
    q = np.zeros(n_j)
    active = np.zeros(n_c, dtype=np.bool_)
    stops = np.zeros(n_j, dtype=np.int64)
    max_changes = default_max_changes(n_c, n_j)
    # s, ds, steps, nit, snap-throughs: the compiled loop's state
    state = np.array([0.0, FIRST_STEP, 0.0, 0.0, 0.0])
    tols = np.array([tol.equilibrium_Nm, tol.length_m, tol.multiplier, tol.limit_rad])
    caps = np.array(
        [max_changes, STEP_NEWTON_ITERATIONS, STEP_TOTAL_ITERATIONS, EASY_ITERATIONS, max_steps],
        dtype=np.int64,
    )
    control = np.array(
        [
            MIN_STEP,
            RETRY_STEP,
            MAX_STEP_RAD,
            FOLD_STEP,
            LARGEST_STEP,
            PREDICTED_MOVE,
            float(NO_GROWTH_AFTER_REJECTION),
        ]
    )
    snaps_s = np.empty((max_steps, 3))
    snaps_q = np.empty((max_steps, 2, n_j))
    while True:
        code = continuation_steps_kernel(
            state, q, active, stops, slack, lcmd, params, tols, caps, control, snaps_s, snaps_q
        )
        if code != PATH_RETRY:
            break
        # a failed short step: a degenerate event (dependent constraints at the step) or
        # a fold; the long solve of a jump, the step off a bifurcation, the active set
        # read off the last point, then a skip over the event (steps counted as before)
        s, ds = float(state[0]), float(state[1])
        q_new, act_new, stops_new, ok, it, s_next = _retry(
            q, active, stops, s, ds, design.gravity_m_s2, slack, lcmd, params, tol, max_changes
        )
        state[2] += 1
        state[3] += int(it)
        if not ok:  # FAILED_RETRIES = 1: a failed retry ends the continuation
            code = PATH_RETRY
            break
        jump = float(np.max(np.abs(q_new - q))) if n_j else 0.0
        if jump > MAX_STEP_RAD:  # ds <= RETRY_STEP < FOLD_STEP: any jump is accepted
            k = int(state[4])
            snaps_s[k] = s_next, s, jump
            snaps_q[k, 0], snaps_q[k, 1] = q, q_new
            state[4] += 1
        q[:], active[:], stops[:] = q_new, act_new, stops_new
        state[0] = s_next
        if it <= EASY_ITERATIONS:
            state[1] = min(2.0 * ds, LARGEST_STEP)
    s, steps, nit = float(state[0]), int(state[2]), int(state[3])
    snaps = tuple(
        SnapThrough(float(a), float(b), float(c), snaps_q[k, 0].copy(), snaps_q[k, 1].copy())
        for k, (a, b, c) in enumerate(snaps_s[: int(state[4])])
    )
    if code != PATH_DONE:
        why = {
            PATH_TOO_MANY_STEPS: "too many steps",
            PATH_STEP_TOO_SMALL: "the step became too small",
            PATH_RETRY: "no step, jump or skip leaves the end of the branch",
        }[code]
        return ContinuationResult(None, s, steps, snaps, q, f"continuation: {why}")
    note = f"{len(snaps)} snap-through{'s' if len(snaps) != 1 else ''}" if snaps else ""
    cand = Candidate(q, active, stops, nit, note)
    return ContinuationResult(cand, 1.0, steps, snaps, q)


def _solve_at(q, active, stops, s, gravity, slack, lcmd, params, tol, max_changes, long=False):
    """One warm active-set Newton solve at ``s`` on the path (``long``: the fold's caps)."""
    g, lengths = _problem_at(gravity, slack, lcmd, s)
    return continuation_step_kernel(
        q.copy(),
        active.copy(),
        stops.copy(),
        lengths,
        params._replace(gravity_m_s2=g),
        tol.equilibrium_Nm,
        tol.length_m,
        tol.multiplier,
        tol.limit_rad,
        max_changes,
        FOLD_NEWTON_ITERATIONS if long else STEP_NEWTON_ITERATIONS,
        FOLD_TOTAL_ITERATIONS if long else STEP_TOTAL_ITERATIONS,
    )


def _leave_bifurcation(q, active, stops, s, gravity, slack, lcmd, params, tol):
    """Step off the branch along its least-curvature direction, both ways, and solve.

    Where a branch loses stability at a bifurcation (a long tail held in a mirror plane
    buckling sideways under gravity), the Newton iteration cannot leave the plane by
    itself: its steps keep the symmetry.  A step of :data:`BIFURCATION_STEP_RAD` along
    the direction of least curvature, both ways, and a long solve from each; of the
    stable ends the lower energy wins, and between mirror images (equal energies) the
    one whose first clearly non-zero odd angle is positive (the rule of
    :mod:`serpentail.statics.symmetry`, applied to the path's symmetric design).
    Returns the kernel's result, or None.
    """
    g, lengths = _problem_at(gravity, slack, lcmd, s)
    p_s = params._replace(gravity_m_s2=g)
    direction = finish_kernel(q, lengths, active, stops, p_s, tol.strong_multiplier).direction
    big = float(np.max(np.abs(direction))) if direction.size else 0.0
    if not np.isfinite(big) or big == 0.0:
        return None
    lim = params.joint_limit_rad
    found = []
    for sign in (1.0, -1.0):
        q_try = np.clip(q + sign * BIFURCATION_STEP_RAD * direction / big, -lim, lim)
        act, stp = guess_active_set_kernel(q_try, lengths, p_s, ACTIVE_LENGTH_M, 1e-7, True)
        res = _solve_at(q_try, act, stp, s, gravity, slack, lcmd, params, tol, 4 * q.size, True)
        if res[3]:
            found.append((evaluate_kernel(res[0], p_s, 0).energy_J, sign, res))
    if not found:
        return None
    low = min(e for e, _, _ in found)
    ties = [f for f in found if f[0] <= low + 1e-9 * max(abs(low), 1.0)]
    odd = [_first_odd_sign(f[2][0]) for f in ties]
    pick = ties[int(np.argmax(odd))] if len(ties) > 1 else ties[0]
    return pick[2]


def _first_odd_sign(q) -> float:
    """Sign of the first gamma angle above 1e-6 rad, base to tip (0 if none)."""
    gamma = q[1::2]
    big = np.flatnonzero(np.abs(gamma) > 1e-6)
    return float(np.sign(gamma[big[0]])) if len(big) else 0.0


def _retry(q, active, stops, s, ds, gravity, slack, lcmd, params, tol, max_changes):
    """Retry a failed short step: a long solve, the guessed active set, skips.

    First the same step with the caps of a jump (:data:`FOLD_NEWTON_ITERATIONS`,
    :data:`FOLD_TOTAL_ITERATIONS`: beyond a fold the descent to the next well takes
    more iterations than a step on the branch), then from the active set read off the
    last point, then skips past a degenerate event.  Returns the kernel's result and
    the ``s`` it belongs to.
    """
    s_next = min(1.0, s + ds)
    res = _solve_at(q, active, stops, s_next, gravity, slack, lcmd, params, tol, max_changes, True)
    if res[3]:
        return (*res, s_next)
    branch = _leave_bifurcation(q, active, stops, s_next, gravity, slack, lcmd, params, tol)
    if branch is not None:
        return (*branch, s_next)
    for prune in (True, False):
        s_next = min(1.0, s + ds)
        g, lengths = _problem_at(gravity, slack, lcmd, s_next)
        active, stops = guess_active_set_kernel(
            q, lengths, params._replace(gravity_m_s2=g), ACTIVE_LENGTH_M, ACTIVE_LIMIT_RAD, prune
        )
        res = _solve_at(q, active, stops, s_next, gravity, slack, lcmd, params, tol, max_changes)
        if res[3]:
            return (*res, s_next)
    for k in range(1, SKIPS + 1):
        s_next = min(1.0, s + k * SKIP_STEP)
        active, stops = guess_active_set_kernel(
            q,
            _problem_at(gravity, slack, lcmd, s_next)[1],
            params,
            ACTIVE_LENGTH_M,
            ACTIVE_LIMIT_RAD,
            True,
        )
        res = _solve_at(q, active, stops, s_next, gravity, slack, lcmd, params, tol, max_changes)
        if res[3]:
            return (*res, s_next)
    return (*res, s_next)
