"""Optimality conditions of the statics: multipliers, residuals and the stability test.

The statics are the KKT conditions of ``min V(q)`` s.t. ``L_c(q) <= L_cmd,c`` (multiplier:
the tension ``T_c >= 0``) and ``-limit <= q_m <= limit`` (multiplier: the stop reaction
``mu_m >= 0``).  Stationarity reads ``grad V + J^T T + sigma * mu = 0`` with ``sigma = +1``
at an upper stop and ``-1`` at a lower one.
"""

from __future__ import annotations

import numpy as np

from ..kernels.linalg import (
    RULE_MINIMUM_NORM,
    RULE_NNLS,
    RULE_UNIQUE,
    constraint_normals_kernel,
    multipliers_kernel,
    reduced_hessian_margin_kernel,
)

__all__ = [
    "TENSION_RULES",
    "constraint_normals",
    "multipliers",
    "reduced_hessian_margin",
]

#: Name of each tension rule code of :func:`serpentail.kernels.linalg.multipliers_kernel`.
TENSION_RULES = {RULE_UNIQUE: "unique", RULE_MINIMUM_NORM: "minimum-norm", RULE_NNLS: "nnls"}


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
    return constraint_normals_kernel(
        np.ascontiguousarray(jac, dtype=float),
        np.asarray(active_cables, dtype=np.bool_),
        np.asarray(stop_sign, dtype=np.int64),
    )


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
    lam, code = multipliers_kernel(
        np.ascontiguousarray(grad, dtype=float), np.ascontiguousarray(normals, dtype=float)
    )
    return lam, TENSION_RULES[int(code)]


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
    margin, direction = reduced_hessian_margin_kernel(
        np.ascontiguousarray(hess, dtype=float),
        np.ascontiguousarray(strong_normals, dtype=float).reshape(-1, hess.shape[0]),
    )
    return float(margin), direction
