"""The naive baseline: SLSQP with finite-difference gradients, from the solver's own start.

:func:`solve_slsqp_fd` minimises the same potential under the same cable constraints and
joint limits as :func:`serpentail.solve_statics`, with :func:`scipy.optimize.minimize`
(SLSQP) and scipy's finite differences, from the start that ``solve_statics`` uses (the
uniform bend of the kinematic model, :func:`serpentail.statics.start.uniform_bend_start`).
Its tensions are the multipliers of the constraints active at its end point, and its end
point is checked for feasibility and stability like serpentail's results (docs/model.md,
"The statics, as solved").  ``scipy.optimize`` is imported on the first solve.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..model.cables import cable_lengths, check_cable_lengths
from ..model.potential import potential_energy
from ..statics.evaluation import evaluate
from ..statics.kkt import constraint_normals, multipliers, reduced_hessian_margin
from ..statics.start import uniform_bend_start

__all__ = [
    "BASELINE_ACTIVE_TOL",
    "BASELINE_STRONG_MULTIPLIER",
    "BASELINE_STABILITY",
    "BaselineResult",
    "solve_slsqp_fd",
]

#: A cable is active at the SLSQP-FD end point within this of its command [m]; a joint is
#: on a stop within this of its limit [rad].
BASELINE_ACTIVE_TOL = 1e-6
#: Multiplier above which a constraint counts as strongly active in the SLSQP-FD end
#: point's stability test [N or N m] (as :class:`serpentail.Tolerances`).
BASELINE_STRONG_MULTIPLIER = 1e-8
#: Reduced-Hessian margin above which the SLSQP-FD end point is a minimum [N m/rad^2].
BASELINE_STABILITY = 1e-9


@dataclass(frozen=True)
class BaselineResult:
    """End point of the SLSQP-FD baseline, with its multipliers and checks.

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    tensions_N : ndarray (C,)
        Non-negative multipliers of the active cables [N] (0 for the others).
    taut : ndarray (C,) of bool
        Cables within :data:`BASELINE_ACTIVE_TOL` of their command.
    stop_sign : ndarray (2N,) of int
        Joints within :data:`BASELINE_ACTIVE_TOL` of a stop (+1 upper, -1 lower).
    success : bool
        SLSQP reported success, the end point meets the commands (within
        :data:`BASELINE_ACTIVE_TOL`) and it is a minimum (positive reduced-Hessian margin).
    status : str
        ``"ok"``, ``"not_converged"`` (SLSQP failed), ``"infeasible"`` (the end point
        violates a command or a limit), ``"unstable"`` (a saddle) or ``"singular"``.
    message : str
        What happened, one line.
    nit, nfev : int
        SLSQP iterations and energy evaluations (finite differences included).
    kkt_residual_Nm : float
        ``max |grad V + N^T lam|`` at the end point, with the exact gradient [N m].
    stability_margin : float
        Smallest reduced-Hessian eigenvalue [N m/rad^2].
    """

    q: np.ndarray
    tensions_N: np.ndarray
    taut: np.ndarray
    stop_sign: np.ndarray
    success: bool
    status: str
    message: str
    nit: int
    nfev: int
    kkt_residual_Nm: float
    stability_margin: float


def solve_slsqp_fd(
    design: TailDesign, lengths_m, *, ftol: float = 1e-12, maxiter: int = 500
) -> BaselineResult:
    """Naive statics: SLSQP with finite-difference gradients, then the multipliers.

    Minimises :func:`serpentail.potential_energy` subject to ``lcmd -
    cable_lengths(design, q) >= 0`` and ``|q| <= design.joint_limit_rad`` with
    :func:`scipy.optimize.minimize` (``method="SLSQP"``, no ``jac``: scipy's 2-point
    finite differences for the gradient and the constraint Jacobian), from the default
    start of :func:`serpentail.solve_statics`
    (:func:`serpentail.statics.start.uniform_bend_start`: the compiled uniform-bend guess of
    :func:`serpentail.kernels.guess.uniform_bend_guess_kernel`, the kinematic model of
    :mod:`serpentail.model.kinematic_model`, within the joint range).  The tensions are
    the non-negative multipliers (:func:`serpentail.statics.kkt.multipliers`) of the
    constraints active at the end point, with the exact gradient and Jacobian of
    :func:`serpentail.statics.evaluation.evaluate`.

    Parameters
    ----------
    design : TailDesign
        The tail.
    lengths_m : array_like (C,)
        Commanded cable lengths [m].
    ftol : float
        SLSQP's ``ftol``.
    maxiter : int
        SLSQP's iteration limit.

    Returns
    -------
    BaselineResult
    """
    from scipy.optimize import minimize

    lcmd = check_cable_lengths(design, lengths_m)
    lim = design.joint_limit_rad
    q0 = uniform_bend_start(design, lcmd)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Values in x were outside bounds")
        res = minimize(
            lambda q: float(potential_energy(design, q)),
            q0,
            method="SLSQP",
            bounds=[(-lim, lim)] * len(q0),
            constraints=[{"type": "ineq", "fun": lambda q: lcmd - cable_lengths(design, q)}],
            options={"ftol": ftol, "maxiter": maxiter},
        )
    return _end_point(design, lcmd, res)


def _end_point(design: TailDesign, lcmd: np.ndarray, res) -> BaselineResult:
    """Check SLSQP's end point ``res``: its multipliers, feasibility and stability."""
    lim = design.joint_limit_rad
    q = np.asarray(res.x, dtype=float)
    nit, nfev = int(res.get("nit", 0)), int(res.get("nfev", 0))
    zeros_c, zeros_j = np.zeros(design.n_cables), np.zeros(design.n_joints, dtype=int)
    if not np.all(np.isfinite(q)):
        return BaselineResult(
            q, zeros_c, zeros_c > 0, zeros_j, False, "singular",
            f"SLSQP: non-finite end point ({res.message})", nit, nfev, math.inf, math.nan,
        )  # fmt: skip
    ev = evaluate(design, q, order=2)
    taut = lcmd - ev.lengths_m <= BASELINE_ACTIVE_TOL
    stop_sign = np.where(
        q >= lim - BASELINE_ACTIVE_TOL, 1, np.where(q <= -lim + BASELINE_ACTIVE_TOL, -1, 0)
    )
    normals = constraint_normals(ev.jac, taut, stop_sign)
    lam, _ = multipliers(ev.grad, normals)
    n_taut = int(taut.sum())
    tensions = zeros_c.copy()
    tensions[taut] = lam[:n_taut]
    kkt = float(np.max(np.abs(ev.grad + normals.T @ lam))) if len(q) else 0.0
    strong = normals[lam > BASELINE_STRONG_MULTIPLIER]
    margin, _ = reduced_hessian_margin(ev.lagrangian_hessian(tensions), strong)
    violation = max(float(np.max(ev.lengths_m - lcmd)), float(np.max(np.abs(q) - lim)), 0.0)
    if not res.success:
        status, message = "not_converged", f"SLSQP: {res.message}"
    elif violation > BASELINE_ACTIVE_TOL:
        status, message = "infeasible", f"end point violates a command by {violation:.3g}"
    elif not margin > BASELINE_STABILITY:
        status = "unstable"
        message = f"end point is a saddle (reduced-Hessian margin {margin:.3g} N m/rad^2)"
    else:
        status, message = "ok", f"SLSQP: {res.message}"
    return BaselineResult(
        q, tensions, taut, stop_sign, status == "ok", status, message, nit, nfev, kkt,
        float(margin),
    )  # fmt: skip
