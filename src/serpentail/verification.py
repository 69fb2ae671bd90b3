"""The self-check that every returned equilibrium passes, whatever solver produced it.

Given joint angles, tensions, the taut set and the stops, :func:`verify` recomputes the
joint moments with the independent tip-to-base force recursion (:mod:`serpentail.loads`),
the complementarity conditions and the reduced-Hessian stability test, and packs them
into a :class:`~serpentail.equilibrium.StaticEquilibrium`.
"""

from __future__ import annotations

import numpy as np

from .design import TailDesign
from .equilibrium import Residuals, StaticEquilibrium, Tolerances
from .gravity import tail_com
from .kkt import constraint_normals, reduced_hessian_margin
from .loads import axis_moments, body_loads, mount_wrench
from .potential import Evaluation

__all__ = ["verify"]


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
        :func:`serpentail.potential.evaluate` at ``q`` (``order=2``).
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
    normals = constraint_normals(ev.jac, taut, stop_sign)
    lam = np.concatenate([tensions_N[taut], stop_reactions_Nm[np.flatnonzero(stop_sign)]])
    strong = lam > tol.strong_multiplier
    margin, direction = reduced_hessian_margin(ev.lagrangian_hessian(tensions_N), normals[strong])
    stable = margin > tol.stability

    loads = body_loads(design, q, tensions_N)  # the force view, independent of ev
    moments = axis_moments(loads)
    signed_stop = -stop_sign * stop_reactions_Nm
    lengths = ev.lengths_m
    lim = design.joint_limit_rad
    residuals = Residuals(
        equilibrium_Nm=float(np.max(np.abs(moments + signed_stop))),
        length_error_m=float(np.max(np.abs(lengths - lcmd)[taut], initial=0.0)),
        slack_violation_m=float(np.max((lengths - lcmd)[~taut], initial=0.0)),
        negative_tension_N=float(max(0.0, -tensions_N.min(initial=0.0))),
        negative_stop_reaction_Nm=float(max(0.0, -stop_reactions_Nm.min(initial=0.0))),
        limit_violation_rad=float(max(0.0, np.max(np.abs(q)) - lim)),
    )
    pose = loads.pose
    f_base, m_base, f_j1, m_j1 = mount_wrench(loads)
    failures = residuals.failures(tol)
    result = StaticEquilibrium(
        design=design,
        q=q,
        commanded_lengths_m=lcmd.copy(),
        cable_lengths_m=lengths,
        tensions_N=tensions_N,
        taut=taut.copy(),
        stop_sign=stop_sign.copy(),
        stop_reactions_Nm=stop_reactions_Nm,
        energy_J=ev.energy_J,
        stability_margin=margin,
        stable=bool(stable),
        residuals=residuals,
        base_force_N=f_base,
        base_moment_Nm=m_base,
        joint1_force_N=f_j1,
        joint1_moment_Nm=m_j1,
        com_m=tail_com(design, pose),
        tip_position_m=pose.tip_position_m,
        tip_rotation=pose.tip_rotation,
        nit=nit,
        success=not failures,
        message="; ".join(failures) if failures else note,
        tension_rule=tension_rule,
        method=method,
    )
    return result, direction
