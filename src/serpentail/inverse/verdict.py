"""Status, message and binding reason of an inverse solve, read off its verified equilibrium."""

from __future__ import annotations

import numpy as np

from ..design.tail import TailDesign
from ..statics.equilibrium import StaticEquilibrium
from .result import InverseResult
from .targets import Target, target_values

__all__ = [
    "verdict",
    "point_errors",
    "achieved_errors",
    "binding_reasons",
    "AXIS_TOL_RAD",
    "BINDING_RTOL",
]

#: A tip axis counts as met within this angle [rad] (about 0.006 deg).
AXIS_TOL_RAD = 1e-4
#: A bound binds when the least-squares gradient pushing against it exceeds this fraction
#: of the largest gradient component.
BINDING_RTOL = 1e-6


def point_errors(design: TailDesign, target: Target, q: np.ndarray) -> np.ndarray:
    """Distance of every point of configuration ``q`` from its target [m] (``(k,)``)."""
    h = target_values(design, target, q)
    if target.kind == "base_moment":
        weight = design.total_mass_kg * design.gravity_m_s2
        return np.array([float(np.linalg.norm(h - target.value)) / weight])
    n_pts = target.points_m.shape[0]
    return np.linalg.norm(h[: 3 * n_pts].reshape(n_pts, 3) - target.points_m, axis=1)


def achieved_errors(design: TailDesign, target: Target, eq: StaticEquilibrium):
    """``(achieved_m, point_errors_m, axis_error_rad)`` of an equilibrium."""
    h = target_values(design, target, eq.q)
    if target.kind == "base_moment":
        return eq.com_m.copy(), point_errors(design, target, eq.q), None
    n_pts = target.points_m.shape[0]
    pts = h[: 3 * n_pts].reshape(n_pts, 3)
    errs = np.linalg.norm(pts - target.points_m, axis=1)
    axis_err = None
    if target.tip_axis is not None:
        cos = float(np.clip(h[3:6] @ target.tip_axis, -1.0, 1.0))
        axis_err = float(np.arccos(cos))
    achieved = pts[0] if target.kind in ("tip", "com") else pts
    return achieved, errs, axis_err


def binding_reasons(design, eq, at_bound, grad, lo_n) -> tuple[str, ...]:
    """Name what holds an unreachable target back: stops, tension bounds, pushing cables."""
    names = design.cable_names
    scale = max(float(np.max(np.abs(grad), initial=0.0)), 1e-300)
    pushes = [
        n
        for n, b, g in zip(names, at_bound, grad, strict=True)
        if b < 0 and g > BINDING_RTOL * scale
    ]
    capped = [
        n
        for n, b, g in zip(names, at_bound, grad, strict=True)
        if b > 0 and g < -BINDING_RTOL * scale
    ]
    out = []
    stops = [design.joint_names[m] for m in np.flatnonzero(eq.stop_sign)]
    if stops:
        out.append("joint stops: " + ", ".join(stops))
    if pushes:
        out.append(
            ("tension_min_N: " if lo_n > 0 else "cables that would have to push: ")
            + ", ".join(pushes)
        )
    if capped:
        out.append("tension_max_N: " + ", ".join(capped))
    return tuple(out)


def verdict(
    design,
    target: Target,
    eq,
    cmd,
    planned_residual,
    at_bound,
    grad,
    lo_n,
    hi_n,
    tolerance_m,
    reached_cold,
    iterations,
    achieved=None,
) -> InverseResult:
    """Build the :class:`InverseResult` of a verified equilibrium (see ``InverseResult``).

    ``achieved``: :func:`achieved_errors` of ``eq`` when the caller has it already.
    """
    achieved, errs, axis_err = achieved_errors(design, target, eq) if achieved is None else achieved
    error = float(np.max(errs))
    met = error <= tolerance_m and (axis_err is None or axis_err <= AXIS_TOL_RAD)
    certified = bool(eq.success and eq.stable)
    binding: tuple[str, ...] = ()
    what = {
        "tip": "tip",
        "com": "COM",
        "base_moment": "base moment",
        "segment_ends": "segment ends",
        "bend": "segment ends",
    }[target.kind]
    taut = ", ".join(n for n, t in zip(design.cable_names, eq.taut, strict=True) if t) or "none"
    obj = float(np.sum(eq.tensions_N**2))
    if certified and met:
        status, hint = "ok", ""
        message = (
            f"{what} within {error * 1e3:.3g} mm of the target, stable; taut cables: "
            f"{taut}; sum T^2 = {obj:.4g} N^2"
        )
    elif certified and planned_residual > tolerance_m:
        status = "unreachable"
        binding = binding_reasons(design, eq, at_bound, grad, lo_n)
        why = "; ".join(binding) if binding else "the reach of the tail's stable equilibria"
        message = (
            f"target unreachable: the nearest {what} found is {error * 1e3:.4g} mm "
            f"away (binding: {why})"
        )
        hint = "move the target toward the returned achieved_m, or widen the tension bounds"
        if axis_err is not None and axis_err > AXIS_TOL_RAD:
            message += f"; tip axis off by {np.degrees(axis_err):.3g} deg"
    else:
        status = "not_converged"
        message = (
            f"no verified stable equilibrium at the target: {eq.message}"
            if not certified
            else f"the verified equilibrium misses the target by {error * 1e3:.3g} mm"
        )
        hint = "start from a nearby answer (initial=) or move the target"
    return InverseResult(
        commanded_lengths_m=np.asarray(cmd, dtype=float).copy(),
        equilibrium=eq,
        target_kind=target.kind,
        target_m=target.points_m[0].copy()
        if target.points_m.shape[0] == 1 and target.kind != "segment_ends" and target.kind != "bend"
        else target.points_m.copy(),
        target_value=list(target.given),
        achieved_m=achieved,
        point_errors_m=errs,
        error_m=error,
        axis_error_rad=axis_err,
        tolerance_m=float(tolerance_m),
        success=status == "ok",
        status=status,
        message=message,
        hint=hint,
        binding=binding,
        reached_cold=reached_cold,
        objective_N2=obj,
        tension_min_N=float(lo_n),
        tension_max_N=float(hi_n),
        iterations=int(iterations),
    )
