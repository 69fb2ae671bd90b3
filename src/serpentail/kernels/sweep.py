"""Compiled continuation over a sequence of commands: the batched path of sweeps.

Each step starts the active-set Newton method from the previous step's solution and
active set, computes the tensions and stop reactions, and runs the full self-check of
:func:`.check.check_kernel`.  The loop stops at the first step that does not converge, or
that is not a verified stable equilibrium, and reports how far it got; the caller solves
that step with the full solver (descent phases, saddle escapes) and resumes from there.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .check import finish_kernel
from .newton import active_set_kernel

__all__ = ["warm_sweep_kernel"]


@njit(cache=True)
def warm_sweep_kernel(q0, active0, stop0, lcmds, params, tols, max_changes):
    """Solve ``lcmds[k]`` for k = 0, 1, ... each from the previous solution.

    Parameters
    ----------
    q0 : ndarray (2N,)
    active0 : ndarray (C,) of bool
    stop0 : ndarray (2N,) of int64
        The solution and active set the first step starts from.
    lcmds : ndarray (S, C)
        Commanded lengths of every step [m].
    params : KernelParams
    tols : ndarray (6,)
        equilibrium [N m], length [m], multiplier, limit [rad], strong multiplier and
        stability [N m/rad^2] tolerances of :class:`serpentail.Tolerances`, in that order.
    max_changes : int

    Returns
    -------
    done : int
        Steps solved and verified (``lcmds[:done]``).
    out : tuple of ndarray
        Per step: q (S, 2N), taut (S, C), stop_sign (S, 2N), tensions (S, C),
        reactions (S, 2N), residuals (S, 6), margin (S,), energy (S,), lengths (S, C),
        rule (S,), nit (S,), mount force, mount moment, joint-1 force, joint-1 moment,
        COM, tip position (each (S, 3)) and tip rotation (S, 3, 3).  Rows from ``done``
        on are undefined.
    """
    n_steps, n_c = lcmds.shape
    n_j = q0.shape[0]
    q_all = np.zeros((n_steps, n_j))
    taut_all = np.zeros((n_steps, n_c), dtype=np.bool_)
    stop_all = np.zeros((n_steps, n_j), dtype=np.int64)
    t_all = np.zeros((n_steps, n_c))
    mu_all = np.zeros((n_steps, n_j))
    res_all = np.zeros((n_steps, 6))
    margin_all = np.zeros(n_steps)
    energy_all = np.zeros(n_steps)
    len_all = np.zeros((n_steps, n_c))
    rule_all = np.zeros(n_steps, dtype=np.int64)
    nit_all = np.zeros(n_steps, dtype=np.int64)
    vec_all = np.zeros((6, n_steps, 3))
    rot_all = np.zeros((n_steps, 3, 3))
    out = (
        q_all,
        taut_all,
        stop_all,
        t_all,
        mu_all,
        res_all,
        margin_all,
        energy_all,
        len_all,
        rule_all,
        nit_all,
        vec_all,
        rot_all,
    )  # filled row by row below
    q, active, stop_sign = q0.copy(), active0.copy(), stop0.copy()
    tol_eq, tol_len, tol_mult, tol_lim, strong, stability = (
        tols[0],
        tols[1],
        tols[2],
        tols[3],
        tols[4],
        tols[5],
    )
    for k in range(n_steps):
        lcmd = np.ascontiguousarray(lcmds[k])
        q_new, act_new, stop_new, ok, nit = active_set_kernel(
            q, active, stop_sign, lcmd, params, tol_eq, tol_len, tol_mult, tol_lim, max_changes
        )
        if not ok:
            return k, out
        energy, lengths, tensions, reactions, rule, res, margin, _, loads = finish_kernel(
            q_new, lcmd, act_new, stop_new, params, strong
        )
        passed = (
            res[0] <= tol_eq
            and res[1] <= tol_len
            and res[2] <= tol_len
            and res[3] <= tol_mult
            and res[4] <= tol_mult
            and res[5] <= tol_lim
            and margin > stability
        )
        if not passed:
            return k, out
        q_all[k] = q_new
        taut_all[k] = act_new
        stop_all[k] = stop_new
        t_all[k] = tensions
        mu_all[k] = reactions
        res_all[k] = res
        margin_all[k] = margin
        energy_all[k] = energy
        len_all[k] = lengths
        rule_all[k] = rule
        nit_all[k] = nit
        f_base, m_base, f_j1, m_j1, com, tip_p, tip_r = loads
        vec_all[0, k] = f_base
        vec_all[1, k] = m_base
        vec_all[2, k] = f_j1
        vec_all[3, k] = m_j1
        vec_all[4, k] = com
        vec_all[5, k] = tip_p
        rot_all[k] = tip_r
        q, active, stop_sign = q_new, act_new, stop_new
    return n_steps, out
