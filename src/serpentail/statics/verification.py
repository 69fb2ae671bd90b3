"""The self-check that every returned equilibrium passes, whatever solver produced it.

Given joint angles, tensions, the taut set and the stops, :func:`verify` recomputes the
joint moments with the independent tip-to-base force recursion (the compiled
:func:`serpentail.kernels.loads.loads_kernel`, tested against :mod:`serpentail.model.loads`),
the complementarity conditions and the reduced-Hessian stability test, and packs them
into a :class:`~serpentail.statics.equilibrium.StaticEquilibrium`.
"""

from __future__ import annotations

import numpy as np

from ..design.tail import TailDesign
from ..kernels import Loads, kernel_params
from ..kernels.check import check_kernel
from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .evaluation import Evaluation

__all__ = ["verify", "equilibrium_from_check"]


def verify(
    design: TailDesign,
    lcmd: np.ndarray,
    q: np.ndarray,
    ev: Evaluation,
    tensions_N: np.ndarray,
    taut: np.ndarray,
    stop_sign: np.ndarray,
    stop_reactions_Nm: np.ndarray,
    tol: Tolerances,
    *,
    nit: int,
    note: str,
    tension_rule: str = "unique",
    method: str = "exact",
) -> tuple[StaticEquilibrium, np.ndarray]:
    """Check a candidate equilibrium and build its result.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    q : ndarray (2N,)
        Candidate joint angles [rad].
    ev : Evaluation
        :func:`serpentail.statics.evaluation.evaluate` at ``q`` (``order=2``).
    tensions_N : ndarray (C,)
        Cable tensions [N] (0 for slack cables).
    taut : ndarray (C,) of bool
        Cables held at their commanded length.
    stop_sign : ndarray (2N,) of int
        +1 / -1 for joints on the upper / lower stop, else 0.
    stop_reactions_Nm : ndarray (2N,)
        Reaction magnitudes, >= 0 when the stop pushes back into range [N m].
    tol : Tolerances
    nit : int
        Iterations spent, reported in the result.
    note : str
        Message of the result when every check passes.
    tension_rule, method : str
        Reported in the result.

    Returns
    -------
    result : StaticEquilibrium
        ``success`` is True only when every residual is within ``tol``; stability is
        reported, not required (the caller decides).
    direction : ndarray (2N,)
        Direction of least curvature on the tangent space of the strongly active
        constraints (for a step off a saddle).
    """
    q = np.ascontiguousarray(q, dtype=float)
    tensions_N = np.ascontiguousarray(tensions_N, dtype=float)
    stop_reactions_Nm = np.ascontiguousarray(stop_reactions_Nm, dtype=float)
    taut = np.asarray(taut, dtype=np.bool_)
    stop_sign = np.asarray(stop_sign, dtype=np.int64)
    lengths = ev.lengths_m
    # one compiled call: the force recursion (independent of ev's energy derivatives),
    # complementarity, the joint range, and the reduced-Hessian stability test
    chk = check_kernel(
        q,
        np.ascontiguousarray(lcmd, dtype=float),
        tensions_N,
        taut,
        stop_sign,
        stop_reactions_Nm,
        ev.hess,
        ev.cable_hess_blocks,
        lengths,
        ev.jac,
        kernel_params(design),
        tol.strong_multiplier,
    )
    result = equilibrium_from_check(
        design,
        lcmd,
        q,
        lengths,
        ev.energy_J,
        tensions_N,
        taut,
        stop_sign,
        stop_reactions_Nm,
        chk.residuals,
        chk.margin,
        chk.loads,
        tol,
        nit=nit,
        note=note,
        tension_rule=tension_rule,
        method=method,
    )
    return result, chk.direction


def equilibrium_from_check(
    design: TailDesign,
    lcmd: np.ndarray,
    q: np.ndarray,
    lengths_m: np.ndarray,
    energy_J: float,
    tensions_N: np.ndarray,
    taut: np.ndarray,
    stop_sign: np.ndarray,
    stop_reactions_Nm: np.ndarray,
    residuals: np.ndarray,
    margin: float,
    loads: Loads,
    tol: Tolerances,
    *,
    nit: int,
    note: str,
    tension_rule: str = "unique",
    method: str = "exact",
) -> StaticEquilibrium:
    """Build the result from the outputs of :func:`serpentail.kernels.check.check_kernel`.

    The verdict (``success`` exactly when no residual exceeds ``tol``) and every field.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    q : ndarray (2N,)
        Joint angles [rad].
    lengths_m : ndarray (C,)
        Cable lengths at ``q`` [m].
    energy_J : float
        Potential at ``q`` [J].
    tensions_N : ndarray (C,)
    taut : ndarray (C,) of bool
    stop_sign : ndarray (2N,) of int
    stop_reactions_Nm : ndarray (2N,)
    residuals : ndarray (6,)
        :attr:`serpentail.kernels.results.CheckResult.residuals`.
    margin : float
        Stability margin [N m/rad^2].
    loads : Loads
        :class:`serpentail.kernels.results.Loads` at ``q`` (fields of shape (3,) and
        (3, 3)).
    tol : Tolerances
    nit, note, tension_rule, method
        As :func:`verify`.

    Returns
    -------
    StaticEquilibrium
    """
    margin = float(margin)
    checked = Residuals(*np.asarray(residuals, dtype=float).tolist())
    failures = checked.failures(tol)
    return StaticEquilibrium.from_fields(
        {
            "design": design,
            "q": q,
            "commanded_lengths_m": np.array(lcmd, dtype=float),
            "cable_lengths_m": lengths_m,
            "tensions_N": tensions_N,
            "taut": np.array(taut, dtype=bool),
            "stop_sign": np.array(stop_sign, dtype=int),
            "stop_reactions_Nm": stop_reactions_Nm,
            "energy_J": float(energy_J),
            "stability_margin": margin,
            "stable": bool(margin > tol.stability),
            "residuals": checked,
            "base_force_N": loads.base_force_N,
            "base_moment_Nm": loads.base_moment_Nm,
            "joint1_force_N": loads.joint1_force_N,
            "joint1_moment_Nm": loads.joint1_moment_Nm,
            "com_m": loads.com_m,
            "tip_position_m": loads.tip_position_m,
            "tip_rotation": loads.tip_rotation,
            "nit": nit,
            "success": not failures,
            "message": "; ".join(failures) if failures else note,
            "tension_rule": tension_rule,
            "method": method,
            "status": None,
            "hint": "",
            "infeasibility": None,
            "search": "local",
            "other_equilibria": (),
        }
    )
