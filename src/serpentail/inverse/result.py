"""The result of an inverse solve: the commands, the equilibrium they hold, and the verdict."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..statics.equilibrium import StaticEquilibrium

__all__ = ["INVERSE_STATUSES", "InverseResult"]

#: Every ``InverseResult.status``: ``"ok"`` exactly when ``success``.
INVERSE_STATUSES = ("ok", "unreachable", "not_converged")


@dataclass(frozen=True)
class InverseResult:
    """Result of :func:`serpentail.solve_inverse` (SI units; cables in design order).

    Attributes
    ----------
    commanded_lengths_m : ndarray (C,)
        The answer: the cable commands [m].  Taut cables at their path length, slack
        cables at their path length plus :data:`serpentail.inverse.solver.SLACK_MARGIN_M`.
    equilibrium : StaticEquilibrium
        ``solve_statics(design, commanded_lengths_m, initial=...)`` at those commands,
        re-verified (certified by the force recursion and complementarity; stable when
        ``success``).
    target_kind : str
        ``"tip"``, ``"com"``, ``"base_moment"``, ``"segment_ends"`` or ``"bend"``.
    target_m : ndarray (3,) or (n_seg, 3)
        The target point(s) [m] (``base_moment``: the COM it asks for, x = nan).
    target_value : list of float
        The target as given (mm, deg, or N m for a base moment).
    achieved_m : ndarray (3,) or (n_seg, 3)
        What the equilibrium achieves: the tip, the COM or the segment-end disk centers [m].
    point_errors_m : ndarray (k,)
        Distance of every achieved point from its target [m] (``base_moment``: the COM's
        distance in the y-z plane, the moment error divided by the weight).
    error_m : float
        The largest of ``point_errors_m`` [m].
    axis_error_rad : float or None
        Angle between the tip axis reached and the one asked for [rad] (tip-axis targets).
    tolerance_m : float
        A target counts as met when ``error_m <= tolerance_m``.
    success : bool
        The target is met by a certified, stable equilibrium at the returned commands.
    status : str
        ``"ok"``, ``"unreachable"`` (the nearest achievable point is returned) or
        ``"not_converged"``.
    message, hint : str
        One line each.
    binding : tuple of str
        For ``unreachable``: what stops the tail from going further (``"joint stops: ..."``,
        ``"tension_max_N: ..."``, ``"cables that would have to push: ..."``,
        ``"tension_min_N: ..."``; empty when it is the geometry of stable equilibria).
    reached_cold : bool
        A cold ``solve_statics(design, commanded_lengths_m)`` returns this same
        equilibrium (joint angles within :data:`serpentail.inverse.solver.REACHED_COLD_TOL_RAD`).
    objective_N2 : float
        ``sum T^2`` of the equilibrium [N^2], the quantity minimised over the family.
    tension_min_N, tension_max_N : float
        The tension bounds used [N].
    iterations : int
        Outer iterations (each a linearised step in the tensions).
    """

    commanded_lengths_m: np.ndarray
    equilibrium: StaticEquilibrium = field(repr=False)
    target_kind: str
    target_m: np.ndarray
    target_value: list
    achieved_m: np.ndarray
    point_errors_m: np.ndarray
    error_m: float
    axis_error_rad: float | None
    tolerance_m: float
    success: bool
    status: str
    message: str
    hint: str = ""
    binding: tuple[str, ...] = ()
    reached_cold: bool = False
    objective_N2: float = 0.0
    tension_min_N: float = 0.0
    tension_max_N: float = float("inf")
    iterations: int = 0

    def __post_init__(self) -> None:
        if self.status not in INVERSE_STATUSES:
            raise ValueError(f"status = {self.status!r}: must be one of {INVERSE_STATUSES}")
        if self.success != (self.status == "ok"):
            raise ValueError(f"success = {self.success} contradicts status {self.status!r}")

    @property
    def x(self) -> np.ndarray:
        """Alias of ``commanded_lengths_m``, as in ``scipy.optimize.OptimizeResult``."""
        return self.commanded_lengths_m

    @property
    def tensions_N(self) -> np.ndarray:
        """Tensions of the equilibrium (C,) [N]."""
        return self.equilibrium.tensions_N

    def to_dict(self) -> dict:
        """JSON-ready: every key of ``solve --json`` for the equilibrium, plus the target.

        ``target`` is ``{"kind", "value"}`` (the value as given: mm, deg for ``bend``,
        N m for ``base_moment``); ``achieved_mm`` is a point, or one point per segment
        for segment-end targets.
        """
        out = self.equilibrium.to_dict()
        achieved = np.asarray(self.achieved_m) * 1e3
        out.update(
            {
                "target": {"kind": self.target_kind, "value": list(self.target_value)},
                "achieved_mm": achieved.tolist(),
                "error_mm": float(self.error_m * 1e3),
                "point_errors_mm": [float(v * 1e3) for v in self.point_errors_m],
                "axis_error_deg": None
                if self.axis_error_rad is None
                else float(np.degrees(self.axis_error_rad)),
                "tolerance_mm": float(self.tolerance_m * 1e3),
                "status": self.status,
                "success": bool(self.success),
                "message": self.message,
                "hint": self.hint,
                "binding": list(self.binding),
                "reached_cold": bool(self.reached_cold),
                "objective_N2": float(self.objective_N2),
                "tension_min_N": float(self.tension_min_N),
                "tension_max_N": None
                if not np.isfinite(self.tension_max_N)
                else float(self.tension_max_N),
                "inverse_iterations": int(self.iterations),
                "equilibrium_status": self.equilibrium.status,
            }
        )
        return out
