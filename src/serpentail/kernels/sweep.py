"""Compiled continuation over a sequence of commands: the batched path of sweeps.

Each step starts the active-set Newton method from the previous step's solution and
active set, computes the tensions and stop reactions, and runs the full self-check of
:func:`.check.check_kernel`.  The loop stops at the first step that does not converge, or
that is not a verified stable equilibrium, and reports how far it got; the caller solves
that step with the full solver (descent phases, saddle escapes) and resumes from there.

:func:`warm_step_kernel` is one such step on its own, for a warm ``solve_statics``: the
active-set Newton method and the self-check in one call, so that the Python caller
crosses into compiled code once.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .check import finish_kernel
from .newton import active_set_kernel
from .results import Loads, SweepSteps, WarmStep, WarmSweep

__all__ = ["warm_step_kernel", "warm_sweep_kernel"]


@njit(cache=True)
def _empty_steps(n_steps, n_c, n_j):
    """Allocate the per-step arrays of :class:`.results.SweepSteps` (zeros)."""
    loads = Loads(
        np.zeros((n_steps, 3)),
        np.zeros((n_steps, 3)),
        np.zeros((n_steps, 3)),
        np.zeros((n_steps, 3)),
        np.zeros((n_steps, 3)),
        np.zeros((n_steps, 3)),
        np.zeros((n_steps, 3, 3)),
    )
    return SweepSteps(
        np.zeros((n_steps, n_j)),
        np.zeros((n_steps, n_c), dtype=np.bool_),
        np.zeros((n_steps, n_j), dtype=np.int64),
        np.zeros((n_steps, n_c)),
        np.zeros((n_steps, n_j)),
        np.zeros((n_steps, 6)),
        np.zeros(n_steps),
        np.zeros(n_steps),
        np.zeros((n_steps, n_c)),
        np.zeros(n_steps, dtype=np.int64),
        np.zeros(n_steps, dtype=np.int64),
        loads,
    )


@njit(cache=True)
def _store(steps, k, aset, fin):
    """Write step ``k``: the active-set result ``aset`` and its check ``fin``."""
    steps.q[k] = aset.q
    steps.taut[k] = aset.active
    steps.stop_sign[k] = aset.stop_sign
    steps.nit[k] = aset.nit
    steps.tensions_N[k] = fin.tensions_N
    steps.reactions_Nm[k] = fin.reactions_Nm
    steps.residuals[k] = fin.residuals
    steps.margin[k] = fin.margin
    steps.energy_J[k] = fin.energy_J
    steps.lengths_m[k] = fin.lengths_m
    steps.rule[k] = fin.rule
    dst, src = steps.loads, fin.loads
    dst.base_force_N[k] = src.base_force_N
    dst.base_moment_Nm[k] = src.base_moment_Nm
    dst.joint1_force_N[k] = src.joint1_force_N
    dst.joint1_moment_Nm[k] = src.joint1_moment_Nm
    dst.com_m[k] = src.com_m
    dst.tip_position_m[k] = src.tip_position_m
    dst.tip_rotation[k] = src.tip_rotation


@njit(cache=True)
def warm_sweep_kernel(q0, active0, stop0, lcmds, params, tols, max_changes):
    """Solve ``lcmds[k]`` for k = 0, 1, ... each from the previous solution.

    Parameters
    ----------
    q0 : ndarray (2N,)
        Joint angles [rad] the first step starts from.
    active0 : ndarray (C,) of bool
    stop0 : ndarray (2N,) of int64
        The active set the first step starts from.
    lcmds : ndarray (S, C)
        Commanded lengths of every step [m].
    params : KernelParams
    tols : ndarray (6,)
        equilibrium [N m], length [m], multiplier, limit [rad], strong multiplier and
        stability [N m/rad^2] tolerances of :class:`serpentail.Tolerances`, in that order.
    max_changes : int
        Active-set changes allowed per step.

    Returns
    -------
    WarmSweep
        ``done`` steps solved and verified (``lcmds[:done]``), and their arrays.
    """
    n_steps, n_c = lcmds.shape
    steps = _empty_steps(n_steps, n_c, q0.shape[0])
    q, active, stop_sign = q0.copy(), active0.copy(), stop0.copy()
    tol_eq, tol_len, tol_mult, tol_lim = tols[0], tols[1], tols[2], tols[3]
    strong, stability = tols[4], tols[5]
    for k in range(n_steps):
        lcmd = np.ascontiguousarray(lcmds[k])
        aset = active_set_kernel(
            q, active, stop_sign, lcmd, params, tol_eq, tol_len, tol_mult, tol_lim, max_changes
        )
        if not aset.ok:
            return WarmSweep(k, steps)
        fin = finish_kernel(aset.q, lcmd, aset.active, aset.stop_sign, params, strong)
        res = fin.residuals
        passed = (
            res[0] <= tol_eq
            and res[1] <= tol_len
            and res[2] <= tol_len
            and res[3] <= tol_mult
            and res[4] <= tol_mult
            and res[5] <= tol_lim
            and fin.margin > stability
        )
        if not passed:
            return WarmSweep(k, steps)
        _store(steps, k, aset, fin)
        q, active, stop_sign = aset.q, aset.active, aset.stop_sign
    return WarmSweep(n_steps, steps)


@njit(cache=True)
def warm_step_kernel(q0, active0, stop0, lcmd, params, tols, max_changes):
    """Solve ``lcmd`` from a previous solution and check the result, in one call.

    :func:`.newton.active_set_kernel` from ``(q0, active0, stop0)``, then, if it
    converged, :func:`.check.finish_kernel` (tensions, stop reactions, every residual,
    the stability margin and the loads): what ``solve_active_set`` and
    ``build_equilibrium`` of :mod:`serpentail.statics.active_set` compute in two calls.
    The verdict is the caller's.

    Parameters
    ----------
    q0, active0, stop0, params, tols, max_changes
        As :func:`warm_sweep_kernel`.
    lcmd : ndarray (C,)
        Commanded lengths [m].

    Returns
    -------
    WarmStep
    """
    n_c, n_j = lcmd.shape[0], q0.shape[0]
    aset = active_set_kernel(
        q0, active0, stop0, lcmd, params, tols[0], tols[1], tols[2], tols[3], max_changes
    )
    flat = np.zeros(27)
    if not aset.ok:
        zc, zj = np.zeros(n_c), np.zeros(n_j)
        return WarmStep(
            False, aset.q, aset.active, aset.stop_sign, aset.nit, 0.0, zc, zc, zj, 0,
            np.zeros(6), 0.0, flat,
        )  # fmt: skip
    fin = finish_kernel(aset.q, lcmd, aset.active, aset.stop_sign, params, tols[4])
    src = fin.loads
    for i in range(3):
        flat[i] = src.base_force_N[i]
        flat[3 + i] = src.base_moment_Nm[i]
        flat[6 + i] = src.joint1_force_N[i]
        flat[9 + i] = src.joint1_moment_Nm[i]
        flat[12 + i] = src.com_m[i]
        flat[15 + i] = src.tip_position_m[i]
        for j in range(3):
            flat[18 + 3 * i + j] = src.tip_rotation[i, j]
    return WarmStep(
        True,
        aset.q,
        aset.active,
        aset.stop_sign,
        aset.nit,
        fin.energy_J,
        fin.lengths_m,
        fin.tensions_N,
        fin.reactions_Nm,
        fin.rule,
        fin.residuals,
        fin.margin,
        flat,
    )
