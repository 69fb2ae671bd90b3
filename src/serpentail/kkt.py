"""Optimality conditions of the statics: multipliers, residuals and the stability test.

The statics are the KKT conditions of ``min V(q)`` s.t. ``L_c(q) <= L_cmd,c`` (multiplier:
the tension ``T_c >= 0``) and ``-limit <= q_m <= limit`` (multiplier: the stop reaction
``mu_m >= 0``).  Stationarity reads ``grad V + J^T T + sigma * mu = 0`` with ``sigma = +1``
at an upper stop and ``-1`` at a lower one.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import null_space
from scipy.optimize import nnls

__all__ = ["constraint_normals", "multipliers", "reduced_hessian_margin"]

#: Relative singular-value cutoff used to decide that constraint normals are dependent.
RANK_RTOL = 1e-10


def constraint_normals(
    jac: np.ndarray, active_cables: np.ndarray, stop_sign: np.ndarray
) -> np.ndarray:
    """Rows: gradients of the active constraints, cables first, then stops.

    Parameters
    ----------
    jac : ndarray (C, n)
        Cable-length Jacobian [m/rad].
    active_cables : ndarray (C,) of bool
    stop_sign : ndarray (n,)
        +1 at an upper stop, -1 at a lower stop, 0 for a free joint.
    """
    n = jac.shape[1]
    stops = np.flatnonzero(stop_sign)
    rows = np.zeros((len(stops), n))
    rows[np.arange(len(stops)), stops] = stop_sign[stops]
    return np.vstack([jac[active_cables], rows])


def multipliers(grad: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, str]:
    """Non-negative multipliers ``lam`` that best satisfy ``grad + normals^T lam = 0``.

    Rule, for the non-unique case (dependent normals, e.g. every cable of a segment taut):
    the minimum-norm solution when it is non-negative, otherwise the non-negative
    least-squares solution.

    Returns
    -------
    lam : ndarray (n_active,)
    rule : str
        ``"unique"``, ``"minimum-norm"`` or ``"nnls"``.
    """
    if normals.shape[0] == 0:
        return np.zeros(0), "unique"
    a = normals.T
    lam, _, rank, sv = np.linalg.lstsq(a, -grad, rcond=RANK_RTOL)
    dependent = rank < normals.shape[0]
    if np.all(lam >= -1e-12 * max(1.0, float(np.max(np.abs(lam))))):
        return np.maximum(lam, 0.0), "minimum-norm" if dependent else "unique"
    lam_nn, _ = nnls(a, -grad, maxiter=50 * a.shape[1])
    return lam_nn, "nnls"


def reduced_hessian_margin(
    hess: np.ndarray, strong_normals: np.ndarray
) -> tuple[float, np.ndarray]:
    """Smallest eigenvalue of the Hessian on the tangent space of the strongly active set.

    Constraints with a positive multiplier are "strong".  Weakly active ones (zero
    multiplier) are left out, so the test space contains the critical cone: a positive
    margin is a sufficient condition for a strict local minimum.  Dependent normals are
    handled by the SVD inside ``null_space``.

    Returns
    -------
    margin : float
        [N m/rad^2]; ``inf`` when the tangent space is {0} (fully constrained).
    direction : ndarray (n,)
        Unit eigenvector of the smallest eigenvalue, in joint space (zeros if none).
    """
    n = hess.shape[0]
    if strong_normals.shape[0]:
        z = null_space(strong_normals, rcond=RANK_RTOL)
    else:
        z = np.eye(n)
    if z.shape[1] == 0:
        return float("inf"), np.zeros(n)
    reduced = z.T @ hess @ z
    reduced = 0.5 * (reduced + reduced.T)
    w, v = np.linalg.eigh(reduced)
    return float(w[0]), z @ v[:, 0]
