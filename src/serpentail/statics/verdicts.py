"""The verdict on a solve.

A failed result's ``status``, ``message`` and ``hint``, and the error
:func:`require_success` raises for it (docs/errors.md).

A result that passes the self-check (and is stable when required) keeps its message.
Any other gets one of the statuses ``"infeasible"``, ``"not_converged"``,
``"singular"`` or ``"unstable"``, a one-line message with the residuals, the iteration
count and a hint (``"...; try: <hint>"``), and the hint on its own in ``hint``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..design.tail import TailDesign
from ..errors import (
    ConvergenceError,
    InfeasibleCommandError,
    SingularSystemError,
    SolverError,
    UnstableEquilibriumError,
)
from .equilibrium import StaticEquilibrium, Tolerances
from .evaluation import evaluate
from .feasibility import Infeasibility, describe
from .verification import verify

__all__ = [
    "HINTS",
    "classify",
    "failure_at",
    "infeasible_result",
    "require_success",
    "singular_result",
    "with_status",
]

#: What the user can try, per failure status.
HINTS = {
    "not_converged": (
        "approach the command in smaller steps, warm-starting each solve from the previous "
        "result (solve_statics(..., initial=previous)), or loosen the Tolerances"
    ),
    "singular": (
        "check the design for extreme values (stiffness, masses, geometry) and the "
        "command for a degenerate configuration; a slightly different command usually "
        "avoids it"
    ),
    "neutral": (
        "the tail has (almost) no stiffness along some direction: stiffer springs, gravity "
        "or a taut cable make the equilibrium isolated; require_stable=False accepts it"
    ),
    "unstable": (
        "accept it with require_stable=False, allow more saddle escapes "
        "(max_saddle_escapes), or change the command slightly"
    ),
}


def _finite(result: StaticEquilibrium) -> bool:
    """Tell whether every number the result's verdict rests on is finite."""
    numbers = [result.energy_J, *result.residuals.to_dict().values()]
    return (
        all(math.isfinite(v) for v in numbers)
        and bool(np.isfinite(result.q).all() and np.isfinite(result.tensions_N).all())
        and not math.isnan(result.stability_margin)
    )


def with_status(
    result: StaticEquilibrium, status: str, message: str, hint_key: str | None = None
) -> StaticEquilibrium:
    """Return a failed copy of ``result`` with ``status``, its message and the hint.

    Parameters
    ----------
    result : StaticEquilibrium
    status : str
        A key of :data:`HINTS` other than ``"neutral"``.
    message : str
        The message without its hint.
    hint_key : str, optional
        Key of the hint, if not ``status`` (``"neutral"`` for a singular, non-isolated
        equilibrium).

    Returns
    -------
    StaticEquilibrium
        ``message`` is ``f"{message}; try: {hint}"``.
    """
    hint = HINTS[hint_key or status]
    return dataclasses.replace(
        result, success=False, status=status, message=f"{message}; try: {hint}", hint=hint
    )


def classify(
    best: StaticEquilibrium, tol: Tolerances, nit: int, require_stable: bool, escapes: int
) -> StaticEquilibrium:
    """Give the solver's best result its status, and a failure its message and hint.

    Parameters
    ----------
    best : StaticEquilibrium
        The best result of the solve (self-checked; ``message`` holds the solver phases'
        notes when it failed).
    tol : Tolerances
    nit : int
        Iterations of the whole solve.
    require_stable : bool
        Whether a saddle is a failure.
    escapes : int
        Saddle escapes tried.

    Returns
    -------
    StaticEquilibrium
        ``best`` itself when it is accepted, else a failed copy with ``status``
        ``"singular"``, ``"unstable"`` or ``"not_converged"``.
    """
    if not _finite(best):
        return with_status(
            best,
            "singular",
            f"singular system: non-finite numbers at the last point after {nit} iterations "
            f"({best.message})",
        )
    if best.success and (best.stable or not require_stable):
        return best
    if best.success:  # verified, but not stable while a stable equilibrium was asked for
        margin = best.stability_margin
        if abs(margin) <= tol.stability:
            return with_status(
                best,
                "singular",
                f"singular system: the equilibrium found is not isolated (its reduced Hessian "
                f"is singular: stability margin {margin:.3g} N m/rad^2, within "
                f"+-{tol.stability:.1g}) after {nit} iterations",
                hint_key="neutral",
            )
        return with_status(
            best,
            "unstable",
            f"only an unstable equilibrium was found (stability margin {margin:.3g} N m/rad^2) "
            f"after {escapes} saddle escape{'' if escapes == 1 else 's'} and {nit} iterations; "
            f"residuals within tolerance",
        )
    failures = best.residuals.failures(tol)
    detail = "; ".join(failures) if failures else "no residual exceeds its tolerance"
    phases = f" (solver phases: {best.message})" if best.message and best.message != detail else ""
    return with_status(
        best, "not_converged", f"no verified equilibrium after {nit} iterations: {detail}{phases}"
    )


def failure_at(
    design: TailDesign,
    lcmd: np.ndarray,
    q: np.ndarray,
    tol: Tolerances,
    nit: int,
    status: str,
    message: str,
) -> StaticEquilibrium:
    """Return a failed result at configuration ``q`` (no cable taut, no stop).

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].
    q : ndarray (2N,)
        Configuration [rad]; non-finite angles become 0, all are clipped into range.
    tol : Tolerances
    nit : int
        Iterations reported.
    status, message : str
        The status and its message; the hint of :data:`HINTS` is added when there is one.

    Returns
    -------
    StaticEquilibrium
    """
    lim = design.joint_limit_rad
    q = np.clip(np.where(np.isfinite(q), q, 0.0), -lim, lim)
    zero_c = np.zeros(design.n_cables)
    zero_j = np.zeros(design.n_joints)
    with np.errstate(all="ignore"):
        result, _ = verify(
            design,
            lcmd,
            q,
            evaluate(design, q),
            zero_c,
            np.zeros(design.n_cables, dtype=bool),
            np.zeros(design.n_joints, dtype=int),
            zero_j,
            tol,
            nit=nit,
            note=message,
        )
    if status in HINTS:
        return with_status(result, status, message)
    return dataclasses.replace(result, success=False, status=status, message=message)


def singular_result(
    design: TailDesign, lcmd: np.ndarray, q: np.ndarray, tol: Tolerances, exc: Exception
) -> StaticEquilibrium:
    """Return the ``"singular"`` result of a solve that stopped on a numerical error.

    The residuals are those of the start ``q`` [rad]; no iterations are reported.
    """
    return failure_at(
        design,
        lcmd,
        q,
        tol,
        0,
        "singular",
        f"singular system: the solve stopped on {type(exc).__name__} ({exc}); the "
        f"residuals are those of the start",
    )


def infeasible_result(
    design: TailDesign, lcmd: np.ndarray, info: Infeasibility, tol: Tolerances
) -> StaticEquilibrium:
    """Return the result for commands that no configuration meets: the least-violation point.

    Its ``message`` and ``hint`` are :func:`serpentail.statics.feasibility.describe`'s,
    and ``infeasibility`` is ``info``.
    """
    message, hint = describe(design, lcmd, info)
    result = failure_at(design, lcmd, info.q, tol, info.nit, "infeasible", message)
    return dataclasses.replace(result, hint=hint, infeasibility=info)


def require_success(result: StaticEquilibrium) -> StaticEquilibrium:
    """Return ``result`` if it succeeded, else raise the error that matches its status.

    Raises
    ------
    InfeasibleCommandError
        ``status == "infeasible"`` (a :class:`~serpentail.errors.CommandError`), with the
        cables involved, their shortfall [mm] and the nearest feasible command [m].
    ConvergenceError, SingularSystemError, UnstableEquilibriumError
        ``"not_converged"``, ``"singular"``, ``"unstable"``; each a
        :class:`~serpentail.errors.SolverError` with the residuals, the iteration count,
        a hint and the result itself.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> eq = st.solve_statics(d, [0.18, 0.24, 0.24, 0.42, 0.48, 0.48])
    >>> eq.status
    'infeasible'
    >>> try:
    ...     st.require_success(eq)
    ... except st.InfeasibleCommandError as exc:
    ...     print(exc.cables)
    ('1-1', '1-2', '1-3', '2-1')
    """
    if result.success:
        return result
    common = {
        "hint": result.hint,
        "residuals": result.residuals.to_dict(),
        "iterations": int(result.nit),
        "result": result,
    }
    if result.status == "infeasible":
        info = result.infeasibility
        names = result.design.cable_names
        cables = info.cables if info is not None else ()
        shortfall = tuple(info.shortfall_m[names.index(n)] * 1e3 for n in cables) if info else ()
        raise InfeasibleCommandError(
            result.message,
            cables=cables,
            shortfall_mm=shortfall,
            nearest_feasible_lengths_m=None if info is None else info.nearest_feasible_lengths_m,
            **common,
        )
    if result.status == "unstable":
        raise UnstableEquilibriumError(
            result.message, stability_margin=result.stability_margin, **common
        )
    cls = {"singular": SingularSystemError, "not_converged": ConvergenceError}.get(
        result.status, SolverError
    )
    raise cls(result.message, **common)
