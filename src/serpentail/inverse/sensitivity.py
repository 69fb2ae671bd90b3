"""The tail under given cable tensions, and exact sensitivities by the implicit function theorem.

Two views of the same equilibrium conditions ``grad V(q) + J(q)^T T + sigma * mu = 0``
(docs/model.md, "The statics, as solved"; ``sigma`` = +1 at an upper stop, -1 at a lower):

* **tensions given** (:func:`forced_equilibrium`): for tensions ``T`` (C,) the
  configuration solves the stationarity equations alone, a root of
  ``r(q) = grad V + J^T T`` on the free joints, with the joints on a stop held there.  Its
  derivative is ``dq/dT = -H_F^-1 J_F^T`` on the free joints ``F`` (0 on the stops), with
  the Lagrangian Hessian ``H = d2V/dq2 + sum_c T_c d2L_c/dq2``.  This is the inverse
  solver's parametrisation (:mod:`serpentail.inverse.solver`).
* **commands given** (:func:`command_sensitivity`): at an equilibrium of
  :func:`serpentail.solve_statics` with taut set ``A`` and stops ``S``, differentiating
  the active-set KKT system ``grad V + J_A^T T_A + E_S^T sigma mu = 0``,
  ``L_A(q) = L_cmd,A``, ``q_S = sigma * limit`` with respect to ``L_cmd`` gives
  ``dq/dL_cmd`` (slack cables: 0).  The inverse solver's command polish uses it; a test
  checks it against finite differences of ``solve_statics``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..statics.equilibrium import StaticEquilibrium
from ..statics.evaluation import evaluate
from .forced_kernel import forced_newton_kernel

__all__ = ["Forced", "forced_equilibrium", "tension_sensitivity", "command_sensitivity"]

#: Newton on the stationarity equations stops when the largest joint moment residual is
#: below this [N m] (the statics' own acceptance is 1e-8 N m).
FORCED_RESIDUAL_NM = 1e-11
#: Largest Newton step of one joint [rad]; longer steps are scaled down.
MAX_NEWTON_STEP_RAD = 0.2
#: Newton iterations before giving up.
MAX_NEWTON_ITERATIONS = 40


@dataclass(frozen=True)
class Forced:
    """The tail held by given tensions (one configuration).

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    stop_sign : ndarray (2N,) of int
        +1 / -1 at an upper / lower stop, 0 free.
    stop_reactions_Nm : ndarray (2N,)
        Reaction of every stop, >= 0 when it pushes back [N m].
    residual_Nm : float
        Largest joint moment residual on the free joints [N m].
    converged : bool
    hess : ndarray (2N, 2N)
        Lagrangian Hessian at ``q`` for the tensions [N m/rad^2].
    jac : ndarray (C, 2N)
        Cable-length Jacobian at ``q`` [m/rad].
    dq_dt : ndarray (2N, C)
        ``dq/dT`` [rad/N] (:func:`tension_sensitivity`).
    """

    q: np.ndarray
    stop_sign: np.ndarray
    stop_reactions_Nm: np.ndarray
    residual_Nm: float
    converged: bool
    hess: np.ndarray
    jac: np.ndarray
    dq_dt: np.ndarray


def forced_equilibrium(
    design: TailDesign, tensions_N: np.ndarray, q0: np.ndarray, stop_sign0=None
) -> Forced:
    """Newton's method on ``grad V + J^T T = 0`` with one-way stops, from ``q0``.

    A joint that a step carries past its limit is put on the stop; a stop whose reaction
    would pull (negative) is released.  The root is any stationary point (a later check
    decides stability under the cable commands).  Compiled:
    :func:`serpentail.inverse.forced_kernel.forced_newton_kernel`.

    Parameters
    ----------
    design : TailDesign
    tensions_N : ndarray (C,)
    q0 : ndarray (2N,)
        Start [rad].
    stop_sign0 : ndarray (2N,) of int, optional
        Stops active at the start.
    """
    sign = (
        np.zeros(design.n_joints, dtype=np.int64)
        if stop_sign0 is None
        else np.asarray(stop_sign0, dtype=np.int64)
    )
    out = forced_newton_kernel(
        np.ascontiguousarray(q0, dtype=float),
        np.ascontiguousarray(tensions_N, dtype=float),
        sign,
        kernel_params(design),
        float(design.joint_limit_rad),
        FORCED_RESIDUAL_NM,
        MAX_NEWTON_STEP_RAD,
        MAX_NEWTON_ITERATIONS,
    )
    return Forced(
        out.q,
        out.stop_sign,
        out.stop_reactions_Nm,
        float(out.residual_Nm),
        bool(out.converged),
        out.hess,
        out.jac,
        out.dq_dt,
    )


def tension_sensitivity(forced: Forced) -> np.ndarray:
    """``dq/dT`` (2N, C) [rad/N] of the tail held by tensions (0 on the stopped joints)."""
    return forced.dq_dt


def command_sensitivity(design: TailDesign, eq: StaticEquilibrium) -> np.ndarray:
    """``dq/dL_cmd`` (2N, C) [rad/m] at an equilibrium of :func:`serpentail.solve_statics`.

    The implicit function theorem on the active-set KKT system (module docstring): with
    ``K = [[H, J_A^T, E_S^T], [J_A, 0, 0], [E_S, 0, 0]]``, the columns of the taut cables
    are the first 2N rows of ``K^-1 [0; I; 0]``; slack cables have zero columns.  A
    singular ``K`` (dependent taut cables) is solved in the least-squares sense.
    """
    ev = evaluate(design, eq.q, 2)
    hess = ev.lagrangian_hessian(eq.tensions_N)
    taut = np.flatnonzero(eq.taut)
    stops = np.flatnonzero(eq.stop_sign != 0)
    n, a, s = design.n_joints, len(taut), len(stops)
    k = np.zeros((n + a + s, n + a + s))
    k[:n, :n] = hess
    k[n : n + a, :n] = ev.jac[taut]
    k[:n, n : n + a] = ev.jac[taut].T
    e = np.zeros((s, n))
    e[np.arange(s), stops] = 1.0
    k[n + a :, :n] = e
    k[:n, n + a :] = e.T
    rhs = np.zeros((n + a + s, a))
    rhs[n : n + a] = np.eye(a)
    try:
        sol = np.linalg.solve(k, rhs)
    except np.linalg.LinAlgError:
        sol = np.linalg.lstsq(k, rhs, rcond=None)[0]
    out = np.zeros((n, design.n_cables))
    out[:, taut] = sol[:n]
    return out
