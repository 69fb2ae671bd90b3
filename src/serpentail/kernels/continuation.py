"""Compiled steps of the continuation behind the solver's fallback.

:func:`continuation_steps_kernel` runs the continuation's plain steps with their
step-size control and snap-through records, and :func:`continuation_step_kernel`, one
step, is the primal-dual active-set loop of
:func:`.newton.active_set_kernel` with a cap on each Newton solve's iterations, for
:mod:`serpentail.statics.continuation` (a warm step from the previous point of the path
either converges in a few iterations or is halved).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import GRADIENT, evaluate_kernel
from .newton import (
    NEWTON_FAILED,
    NEWTON_HIT,
    SET_CHANGED,
    SET_DONE,
    active_set_decision,
    newton_kernel,
)
from .params import KernelParams
from .results import ActiveSetResult

__all__ = [
    "PATH_DONE",
    "PATH_RETRY",
    "PATH_STEP_TOO_SMALL",
    "PATH_TOO_MANY_STEPS",
    "continuation_step_kernel",
    "continuation_steps_kernel",
]


@njit(cache=True)
def _stop_to_release(q, active, stop_sign, lcmd, params):
    """Return the joint on a stop that the longest taut cable pulls off it, or -1.

    When Newton fails on an active set, a taut cable may be too long with only joints
    on stops able to shorten it (its normal has no component on the free joints): the
    joint whose leaving its stop shortens that cable fastest is released.
    """
    ev = evaluate_kernel(q, params, GRADIENT)
    c_worst, excess = -1, 0.0
    for c in range(lcmd.shape[0]):
        if active[c] and ev.lengths_m[c] - lcmd[c] > excess:
            excess, c_worst = ev.lengths_m[c] - lcmd[c], c
    if c_worst < 0:
        return -1
    joint, best = -1, 0.0
    for j in range(q.shape[0]):
        if stop_sign[j] != 0:
            rate = ev.jac[c_worst, j] * stop_sign[j]  # lengthening rate towards the stop
            if rate > best:
                best, joint = rate, j
    return joint


@njit(cache=True)
def continuation_step_kernel(
    q,
    active_in,
    stop_in,
    lcmd,
    params,
    tol_eq,
    tol_len,
    tol_mult,
    tol_limit,
    max_changes,
    max_newton,
    max_total,
):
    """Run the primal-dual active-set loop of one continuation step.

    :func:`serpentail.kernels.newton.active_set_kernel` with one more rule (a Newton
    failure with a taut cable too long releases the stop that cable pulls a joint off,
    :func:`_stop_to_release`, the event "a joint leaves a stop" when only that joint
    can shorten the cable) and with caps on the iterations of
    each Newton solve (``max_newton``) and of the whole loop (``max_total``): a warm
    step converges in a few, and a step that does not is cheaper to halve than to
    pursue.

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
    max_newton : int
        Iterations of each Newton solve at most.
    max_total : int
        Newton iterations of the whole loop at most (then it fails).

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
    n_seen = np.int64(0)
    while n_changes <= max_changes:
        nr = newton_kernel(q, active, stop_sign, lcmd, params, tol_eq, tol_len, max_newton)
        nit += nr.nit
        if nit > max_total:
            return ActiveSetResult(nr.q, active, stop_sign, False, nit)
        if nr.status == NEWTON_FAILED:
            joint = _stop_to_release(nr.q, active, stop_sign, lcmd, params)
            if joint < 0:
                return ActiveSetResult(nr.q, active, stop_sign, False, nit)
            stop_sign[joint] = 0  # a taut cable pulls this joint off its stop
            n_changes += 1
            continue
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


#: Why :func:`continuation_steps_kernel` returned.
PATH_DONE, PATH_TOO_MANY_STEPS, PATH_STEP_TOO_SMALL, PATH_RETRY = 0, 1, 2, 3


@njit(cache=True)
def _with_gravity(params, g):
    """Return ``params`` with gravity ``g`` [m/s^2] (``_replace``, which numba lacks)."""
    return KernelParams(
        params.disk_to_joint_m,
        params.joint_to_disk_m,
        params.hole_m,
        params.cable_mask,
        params.spring_c0_m2,
        params.spring_p_m2,
        params.spring_q_m2,
        params.stiffness_N_per_m,
        params.preload_N,
        params.spring_rest_length_m,
        params.body_mass_kg,
        params.disk_com_offset_m,
        g,
        params.joint_limit_rad,
        params.spring_parent_anchor_m,
        params.spring_child_anchor_m,
    )


@njit(cache=True)
def _predict(q_start, q, q_prev, s_prev, s, s_next, on):
    """Set ``q_start`` to the secant predictor at ``s_next`` (or to ``q``).

    The last two accepted points ``q_prev`` (at ``s_prev``, negative if there is none)
    and ``q`` (at ``s``), extrapolated linearly, when both steps lie on one half of the
    path (gravity growing, or the cables reeled in: the path has a corner at 0.5).
    """
    q_start[:] = q
    if on and s_prev >= 0.0 and (s_prev >= 0.5 or s_next <= 0.5):
        rate = (s_next - s) / (s - s_prev)
        for j in range(q.shape[0]):
            q_start[j] += rate * (q[j] - q_prev[j])


@njit(cache=True)
def _next_step(ds, taken, jump, easy, halved, control):
    """Return the step after an accepted one of ``taken`` that moved a joint by ``jump``.

    Doubled (up to ``control[4]``) if the step was ``easy`` and, with ``control[6]``,
    the step tried before it was not rejected (``halved``); with ``control[5] > 0``, at
    most as long as moves the joints by ``control[5] * control[2]`` at the last step's
    rate (the move is about proportional to the step on a branch), and not below
    ``control[1]``.
    """
    if easy and not (halved and control[6] > 0.0):
        ds = min(2.0 * ds, control[4])
    if control[5] > 0.0 and 0.0 < jump <= control[2]:
        ds = min(ds, max(control[5] * control[2] * taken / jump, control[1]))
    return ds


@njit(cache=True)
def continuation_steps_kernel(
    state, q, active, stops, slack, lcmd, params, tols, caps, control, snaps_s, snaps_q
):
    """Run the plain steps of the continuation until it ends or needs a retry.

    The loop of :func:`serpentail.statics.continuation.continuation` without its retry
    (the long solve, the step off a bifurcation, the guessed active sets and the skips,
    which stay in Python and are rare): each step solves the path's problem at
    ``s + ds`` (gravity ``g min(1, 2 s)``, lengths reeled in from ``slack`` to ``lcmd``
    over ``s`` in 0.5 ... 1) by :func:`continuation_step_kernel` from the last point;
    a step that converges and moves no joint by more than ``control[2]`` (or, once
    ``ds <= control[3]``, any converged step: a jump over a fold, recorded) is
    accepted, and doubles the next one (up to ``control[4]``) if it took at most
    ``caps[3]`` iterations and (with ``control[6]``) the step tried before it was not
    rejected; any other is halved.  With ``control[5] > 0`` each step starts from the
    secant predictor (the last two accepted points extrapolated to ``s + ds``, when
    both steps lie on one half of the path and no snap-through lies between them), and
    the next step is at most as long as moves the joints by ``control[5] * control[2]``
    at the last step's rate (never below ``control[1]``).

    Parameters
    ----------
    state : ndarray (5,)
        ``s, ds, steps, nit, n_snaps`` (path parameter, step, steps tried, Newton
        iterations, snap-throughs recorded); updated in place.
    q, active, stops : ndarray (2N,), ndarray (C,) of bool, ndarray (2N,) of int64
        The last accepted point and its active set; updated in place.
    slack, lcmd : ndarray (C,)
        The paid-out lengths at ``s = 0`` and the command [m].
    params : KernelParams
        The design, at its own gravity.
    tols : ndarray (4,)
        ``tol_eq, tol_len, tol_mult, tol_limit`` of :class:`serpentail.Tolerances`.
    caps : ndarray (5,) of int64
        Active-set changes, Newton iterations per solve and per step, the iterations
        of an easy step, and the most steps.
    control : ndarray (7,)
        ``MIN_STEP, RETRY_STEP, MAX_STEP_RAD, FOLD_STEP, LARGEST_STEP, PREDICTED_MOVE,
        NO_GROWTH_AFTER_REJECTION`` (of :mod:`serpentail.statics.continuation`).
    snaps_s : ndarray (K, 3)
        Rows ``s, s_before, jump_rad`` of the snap-throughs, filled from row
        ``state[4]`` on (``K`` at least the steps left: one snap-through a step).
    snaps_q : ndarray (K, 2, 2N)
        Their configurations before and after [rad].

    Returns
    -------
    code : int
        :data:`PATH_DONE` (``s = 1``), :data:`PATH_TOO_MANY_STEPS`,
        :data:`PATH_STEP_TOO_SMALL` or :data:`PATH_RETRY` (a step no longer than
        ``control[1]`` failed: the caller retries it; ``state`` counts that step).
    """
    s, ds = state[0], state[1]
    steps, nit = np.int64(state[2]), np.int64(state[3])
    n_snaps = np.int64(state[4])
    gravity = params.gravity_m_s2
    n_j = q.shape[0]
    code = PATH_DONE
    # the secant predictor: the last two accepted points (none yet after a retry)
    q_prev = q.copy()
    s_prev = -1.0
    q_start = q.copy()
    halved = False  # the last step tried was rejected
    while s < 1.0:
        if steps >= caps[4]:
            code = PATH_TOO_MANY_STEPS
            break
        if ds < control[0]:
            code = PATH_STEP_TOO_SMALL
            break
        s_next = min(1.0, s + ds)
        g = gravity * min(1.0, 2.0 * s_next)
        reel = max(0.0, 2.0 * s_next - 1.0)
        lengths = lcmd.copy() if reel >= 1.0 else slack + reel * (lcmd - slack)
        _predict(q_start, q, q_prev, s_prev, s, s_next, control[5] > 0.0)
        res = continuation_step_kernel(
            q_start,
            active.copy(),
            stops.copy(),
            lengths,
            _with_gravity(params, g),
            tols[0],
            tols[1],
            tols[2],
            tols[3],
            caps[0],
            caps[1],
            caps[2],
        )
        steps += 1
        nit += res.nit
        if not res.ok and ds <= control[1]:
            code = PATH_RETRY
            break
        jump = 0.0
        for j in range(n_j):
            jump = max(jump, abs(res.q[j] - q[j]))
        if res.ok and (jump <= control[2] or ds <= control[3]):
            if jump > control[2]:
                snaps_s[n_snaps, 0], snaps_s[n_snaps, 1], snaps_s[n_snaps, 2] = s_next, s, jump
                snaps_q[n_snaps, 0, :] = q
                snaps_q[n_snaps, 1, :] = res.q
                n_snaps += 1
            taken = s_next - s
            if jump > control[2]:
                s_prev = -1.0  # no secant across a snap-through
            else:
                q_prev[:] = q
                s_prev = s
            q[:] = res.q
            active[:] = res.active
            stops[:] = res.stop_sign
            s = s_next
            ds = _next_step(ds, taken, jump, res.nit <= caps[3], halved, control)
            halved = False
        else:
            ds *= 0.5
            halved = True
    state[0], state[1], state[2], state[3], state[4] = s, ds, steps, nit, n_snaps
    return code
