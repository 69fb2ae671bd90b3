"""Can the commands be met at all?  Least-violation configurations and nearest commands.

A command ``L_cmd`` is *feasible* when some configuration within the joint limits has no
cable path longer than commanded: ``L_c(q) <= L_cmd,c`` for every cable ``c`` and
``|q_m| <= limit``.  Cables may be slack, so a command longer than any path is always
fine; what can fail is a cable so short that a joint would have to pass its stop, or two
cables that pull against each other (shortening both sides of a segment).

:func:`least_violation` minimises the squared length excess
``sum_c max(L_c(q) - L_cmd,c, 0)^2 / 2`` over the joint range, from the given start and
from seeded random starts (the feasible set need not be connected).  Its minimiser ``q*``
gives, at no extra cost, the *nearest feasible command*: ``max(L_cmd, L(q*))`` is met at
``q*``, and no command closer to ``L_cmd`` (Euclidean distance, lengthening only) can be
met, because ``|max(L(q) - L_cmd, 0)|`` is the distance from ``L_cmd`` to the commands that
``q`` meets.  (Local minima of the excess make it the nearest one found.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from .evaluation import evaluate
from .symmetry import canonical_configuration

__all__ = [
    "FEASIBILITY_TOL_M",
    "Infeasibility",
    "least_violation",
    "check_feasibility",
]

#: A command violated by less than this at the least-violation configuration counts as
#: feasible [m].  It equals ``active_set.ACTIVE_LENGTH_M``: closer than this, SLSQP end
#: points are treated as taut and the Newton polish meets the length exactly.
FEASIBILITY_TOL_M = 1e-7
#: Starts of the least-violation search: the given start, then seeded random ones.
N_STARTS = 8
#: The nearest feasible command is rounded up to this [m] (1 um, the 0.001 mm that the
#: messages print), so that the printed command is itself feasible.
NEAREST_ROUNDING_M = 1e-6
#: Iteration limit of one least-violation descent (L-BFGS-B).
MAX_DESCENT_ITERATIONS = 1000


@dataclass(frozen=True)
class Infeasibility:
    """Why a command cannot be met, and the nearest one that can.

    Attributes
    ----------
    q : ndarray (2N,)
        Least-violation configuration found, within the joint limits [rad].
    lengths_m : ndarray (C,)
        Cable path lengths at ``q`` [m].
    shortfall_m : ndarray (C,)
        ``max(L(q) - L_cmd, 0)`` for every cable [m]: how much too short each command is.
    cables : tuple of str
        Names of the cables whose shortfall exceeds :data:`FEASIBILITY_TOL_M`.
    nearest_feasible_lengths_m : ndarray (C,)
        ``max(L_cmd, L(q))``, rounded up to :data:`NEAREST_ROUNDING_M` where it changes [m].
    nit : int
        Descent iterations spent.
    """

    q: np.ndarray
    lengths_m: np.ndarray
    shortfall_m: np.ndarray
    cables: tuple[str, ...]
    nearest_feasible_lengths_m: np.ndarray
    nit: int

    @property
    def worst_shortfall_m(self) -> float:
        """Largest shortfall [m]."""
        return float(np.max(self.shortfall_m))


def _excess(design: TailDesign, lcmd: np.ndarray):
    def fun(x):
        ev = evaluate(design, x, order=1)
        excess = np.maximum(ev.lengths_m - lcmd, 0.0)
        return 0.5 * float(excess @ excess), ev.jac.T @ excess

    return fun


def least_violation(
    design: TailDesign,
    lcmd: np.ndarray,
    q0: np.ndarray,
    n_starts: int = N_STARTS,
    tol_m: float = FEASIBILITY_TOL_M,
) -> tuple[np.ndarray, float, int]:
    """Find the configuration within the limits that comes closest to meeting the commands.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded lengths [m].
    q0 : ndarray (2N,)
        First start [rad] (clipped to the joint range).
    n_starts : int
        Starts in all: ``q0``, then seeded random configurations in the joint range.
    tol_m : float
        Stop at the first start whose worst excess is at most this [m].

    Returns
    -------
    q : ndarray (2N,)
        The best configuration found [rad].
    worst_excess_m : float
        ``max_c (L_c(q) - L_cmd,c)`` there [m] (negative: every cable has room).
    nit : int
        L-BFGS-B iterations spent.
    """
    from scipy.optimize import minimize  # only for commands the start does not meet

    lim = design.joint_limit_rad
    rng = np.random.default_rng(0)
    fun = _excess(design, lcmd)
    best_q = np.clip(np.asarray(q0, dtype=float), -lim, lim)
    best_excess = float(np.max(evaluate(design, best_q, order=1).lengths_m - lcmd))
    nit = 0
    if best_excess <= tol_m:
        return best_q, best_excess, nit
    starts = [best_q] + [rng.uniform(-lim, lim, len(best_q)) for _ in range(n_starts - 1)]
    for start in starts:
        res = minimize(
            fun,
            start,
            jac=True,
            method="L-BFGS-B",
            bounds=[(-lim, lim)] * len(best_q),
            options={"maxiter": MAX_DESCENT_ITERATIONS, "gtol": 1e-14, "ftol": 1e-16},
        )
        nit += int(res.nit)
        q = np.clip(res.x, -lim, lim)
        excess = float(np.max(evaluate(design, q, order=1).lengths_m - lcmd))
        if excess < best_excess:
            best_q, best_excess = q, excess
        if best_excess <= tol_m:
            break
    return best_q, best_excess, nit


def check_feasibility(
    design: TailDesign, lcmd: np.ndarray, q0: np.ndarray, n_starts: int = N_STARTS
) -> Infeasibility | None:
    """``None`` if the commands can be met within the joint limits, else why not.

    Cheap for the usual commands: when the start ``q0`` (for example the uniform bend
    that meets the commands) already meets them, nothing is minimised.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded lengths [m] (validated).
    q0 : ndarray (2N,)
        First start of the search [rad].
    n_starts : int
        Starts of :func:`least_violation`.

    Returns
    -------
    Infeasibility or None
    """
    q, worst, nit = least_violation(design, lcmd, q0, n_starts=n_starts)
    if worst <= FEASIBILITY_TOL_M:
        return None
    # A symmetric command has mirror-image least-violation configurations; which one the
    # descent ends on is round-off.  Report the one the documented rule picks.
    q, _ = canonical_configuration(design, lcmd, q)
    lengths = evaluate(design, q, order=1).lengths_m
    shortfall = np.maximum(lengths - lcmd, 0.0)
    involved = np.flatnonzero(shortfall > FEASIBILITY_TOL_M)
    nearest = lcmd.copy()
    grow = lengths > lcmd
    step = NEAREST_ROUNDING_M
    rounded = np.ceil(lengths[grow] / step) * step
    nearest[grow] = np.maximum(rounded, np.nextafter(lengths[grow], np.inf))
    names = design.cable_names
    return Infeasibility(
        q=q,
        lengths_m=lengths,
        shortfall_m=shortfall,
        cables=tuple(names[c] for c in involved),
        nearest_feasible_lengths_m=nearest,
        nit=nit,
    )


def describe(design: TailDesign, lcmd: np.ndarray, info: Infeasibility) -> tuple[str, str]:
    """One-line message and hint for an infeasible command.

    Returns
    -------
    message : str
        Which cables fall short, by how much [mm], and the nearest feasible command [mm].
    hint : str
        What the user can try.
    """
    names = design.cable_names
    involved = [names.index(n) for n in info.cables]
    short = ", ".join(f"{names[c]} by {info.shortfall_m[c] * 1e3:.3g} mm" for c in involved)
    limit_deg = np.degrees(design.joint_limit_rad)
    nearest = " ".join(f"{v * 1e3:.3f}" for v in info.nearest_feasible_lengths_m)
    one = len(involved) == 1
    why = (
        "would have to bend a joint past its stop"
        if one
        else "pull against each other or would bend joints past their stops"
    )
    message = (
        f"infeasible command: no configuration within the joint limits (+-{limit_deg:.4g} deg) "
        f"was found that meets the commanded lengths; cable{'' if one else 's'} "
        f"{', '.join(info.cables)} {why}: too short {short}; nearest feasible command [mm]: "
        f"{nearest} (cables {names[0]} .. {names[-1]})"
    )
    hint = "lengthen the cables named, for example to the nearest feasible command"
    straight = evaluate(design, np.zeros(design.n_joints), order=1).lengths_m
    if np.all(lcmd < 0.01 * straight):
        unit_hint = (
            f"the commands are below 1% of the straight-tail lengths "
            f"({straight[0] * 1e3:.4g} mm for cable {names[0]}): check their unit (m or mm)"
        )
        message += f"; {unit_hint}"
    return f"{message}; try: {hint}", hint
