"""``solve_inverse``: the cable commands that hold the tail, stable, at a target.

The method (docs/inverse.md).  Every equilibrium satisfies ``grad V + J^T T + stops = 0``
for its tensions ``T``, so the tensions parametrise the equilibria: for given ``T`` the
configuration ``q(T)`` is a root of those equations (:func:`.sensitivity.forced_equilibrium`),
with the exact derivative ``dq/dT`` of the implicit function theorem.  The inverse
problem is then small and smooth in ``T`` (C unknowns):

    min sum_c T_c^2   s.t.   h(q(T)) = p,   tension_min_N <= T <= tension_max_N

solved by sequential quadratic programming: at each step ``h`` is linearised,
``h + (dh/dq)(dq/dT) dT = p``, and the least tensions meeting it within the bounds are
found exactly (:func:`.qp.least_tensions`); where no tensions within the bounds meet it,
the least-squares step is taken instead, so an unreachable target ends at the nearest
point this search finds.  A step is scaled to move no joint more than
:data:`MAX_STEP_RAD`.

The commands are then read off ``q``: a cable with positive tension is commanded to its
path length ``L_c(q)``, a cable with zero tension to ``L_c(q) + SLACK_MARGIN_M``.  The
answer is re-verified by :func:`serpentail.solve_statics` (certified, stable): a cold
solve of the commands, which is the verification when it reaches ``q`` (``reached_cold``),
else a solve from ``q``; if the verified equilibrium misses the target, Gauss-Newton
steps on the commands with :func:`.sensitivity.command_sensitivity` correct it (and a
cold solve of the corrected commands decides ``reached_cold``).  With ``prefer_cold`` a
pre-tensioned member of the family is tried when the least-tension one is not reached
cold.  A solve warm-started from an ``ok`` answer first tries :func:`_warm_step`.
"""

from __future__ import annotations

from functools import lru_cache
from itertools import chain

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..kernels import kernel_params
from ..model.cables import cable_lengths
from ..statics.equilibrium import StaticEquilibrium, Tolerances
from ..statics.evaluation import evaluate
from ..statics.kkt import multipliers
from ..statics.solver import solve_statics
from ..statics.symmetry import design_mirrors
from .atlas import atlas_starts
from .outer_kernel import OuterSettings, outer_kernel, warm_kernel
from .result import InverseResult
from .sensitivity import command_sensitivity
from .symmetric import (
    SYMMETRIC_TARGET_TOL,
    canonical_solution,
    mirror_target_value,
    symmetric_commands,
)
from .targets import Target, make_target, target_args, target_jacobian
from .verdict import achieved_errors, point_errors, verdict

__all__ = [
    "solve_inverse",
    "SLACK_MARGIN_M",
    "REACHED_COLD_TOL_RAD",
    "PRETENSION_N",
    "DEFAULT_TOLERANCE_M",
]

#: A target is met when every point is this close [m] (0.01 mm).
DEFAULT_TOLERANCE_M = 1e-5
#: A slack cable is commanded this much longer than its path [m]: well above the
#: statics' length tolerance (1e-10 m), small enough that the cable stays a real limit.
SLACK_MARGIN_M = 1e-3
#: A cold solve "reaches" the inverse's equilibrium when every joint angle agrees within
#: this [rad] (0.06 mdeg); the solver's own convergence is ~1e-10 rad.
REACHED_COLD_TOL_RAD = 1e-6
#: With ``prefer_cold``, the pre-tension floor of the second member of the family tried [N].
PRETENSION_N = 1.0
#: A tension above this makes its cable a strong constraint in the stability test [N]
#: (the statics' ``Tolerances.strong_multiplier``).
STRONG_TENSION_N = 1e-8
#: The reduced-Hessian margin a planned configuration must exceed [N m/rad^2]
#: (the statics' ``Tolerances.stability``).
STABILITY_MARGIN = 1e-9
#: Restarts for unreachable targets shorten every cable by this much [m] (all taut).
RESTART_PRETENSION_M = 2e-3
#: Largest joint motion of one outer step [rad].
MAX_STEP_RAD = 0.15
#: Smallest fraction of the step toward fewer tensions tried before stopping.
MIN_TANGENT_FRACTION = 1e-3
#: Gauss-Newton steps that restore the target after a step toward fewer tensions.
RESTORE_STEPS = 4
#: Their Levenberg-Marquardt damping, relative as below.
RESTORE_DAMPING = 1e-9
#: Levenberg-Marquardt damping at the start, and its floor, relative to the largest
#: squared row norm of ``d h / d T``; and the tries per step before giving up.
LM_DAMPING_START = 1e-3
LM_DAMPING_MIN = 1e-12
LM_TRIES = 8
#: Restoration stops at a nearest point when a step lowers the squared distance by less
#: than this fraction.
LM_STALL_RTOL = 1e-8
#: Outer steps before giving up.
MAX_OUTER_ITERATIONS = 60
#: Tension change below which the outer iteration has converged [N].
STEP_TOL_N = 1e-5
#: Forward-difference step of the descent's projected Newton step [N] (0: first-order
#: steps only); it sets how fast the descent converges, not where it stops.
NEWTON_FD_STEP_N = 1e-4
#: The outer iteration aims at this fraction of ``tolerance_m``.
INNER_TOL_FRACTION = 1e-3
#: Gauss-Newton steps on the commands when the verified equilibrium misses the target.
MAX_POLISH_STEPS = 4


def solve_inverse(
    design: TailDesign,
    *,
    tip_m=None,
    tip_axis=None,
    com_m=None,
    base_moment_Nm=None,
    segment_ends_m=None,
    bend_deg=None,
    initial=None,
    tension_min_N: float = 0.0,
    tension_max_N: float = float("inf"),
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    prefer_cold: bool = True,
    tolerances: Tolerances | None = None,
) -> InverseResult:
    """Cable commands that hold the tail in stable equilibrium at a target.

    Give exactly one target.

    Parameters
    ----------
    design : TailDesign
    tip_m : array_like (3,), optional
        Center of the last disk [m], base frame (z along the straight tail, x up).
    tip_axis : array_like (3,), optional
        With ``tip_m``: direction of the last disk's z axis (normalised here).
    com_m : array_like (3,), optional
        The tail's center of mass [m].
    base_moment_Nm : array_like (3,), optional
        Static moment of the tail's weight on the robot [N m], the same target as the COM
        seen from the base: ``M = W (0, -com_z, com_y)``; ``M_x`` must be 0 and the COM
        height ``com_x`` stays free (docs/inverse.md).
    segment_ends_m : array_like (n_seg, 3), optional
        Center of the end disk of every segment [m]; the least-squares best when they
        cannot all be reached, each end's error reported.
    bend_deg : (betas, gammas), optional
        Per-segment angles [deg] of the paper's uniform-bend kinematic model: the segment
        ends it predicts are the target (gravity compensation).
    initial : InverseResult, StaticEquilibrium or array_like (2N,), optional
        Warm start (a previous answer along a path, or joint angles [rad]).
    tension_min_N, tension_max_N : float
        Bounds on every cable's tension [N]; ``tension_min_N > 0`` keeps every cable taut.
    tolerance_m : float
        A target is met when every point is within this distance [m] (default 0.01 mm).
    prefer_cold : bool
        If the least-tension answer is not reached by a cold solve, also try a
        pre-tensioned one (:data:`PRETENSION_N`) and keep it if a cold solve reaches it.
    tolerances : Tolerances, optional
        Of the verifying :func:`serpentail.solve_statics`.

    Returns
    -------
    InverseResult
        ``status`` is ``"ok"``, ``"unreachable"`` (with the nearest point found and what
        binds) or ``"not_converged"``; failures are returned, never raised.

    Raises
    ------
    CommandError
        For malformed input only: no target or two, a wrong shape, a non-numeric or
        non-finite value, bad tension bounds or tolerance.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> inv = st.solve_inverse(d, tip_m=[-0.10, 0.0, 0.44])
    >>> inv.status, inv.error_m < 1e-5, inv.equilibrium.stable
    ('ok', True, True)
    """
    target = make_target(
        design,
        tip_m=tip_m,
        tip_axis=tip_axis,
        com_m=com_m,
        base_moment_Nm=base_moment_Nm,
        segment_ends_m=segment_ends_m,
        bend_deg=bend_deg,
    )
    lo_n, hi_n = _check_bounds(tension_min_N, tension_max_N, tolerance_m)
    tol = tolerances or Tolerances()
    if isinstance(initial, InverseResult):
        warm = _warm_step(design, target, initial, lo_n, hi_n, tolerance_m, tol, prefer_cold)
        if warm is not None:
            return warm
    q0, t0, sign0 = _start(design, target, initial, lo_n, hi_n)
    first = _solve_family_member(design, target, q0, t0, sign0, lo_n, hi_n, tolerance_m, tol)
    if first.status == "unreachable" and initial is None:
        starts = chain(
            _other_starts(design, target, lo_n, hi_n), atlas_starts(design, target, lo_n, hi_n)
        )
        for q1, t1, s1 in starts:
            other = _solve_family_member(design, target, q1, t1, s1, lo_n, hi_n, tolerance_m, tol)
            if other.status == "ok" or (
                other.status == "unreachable"
                and np.sum(other.point_errors_m**2) < np.sum(first.point_errors_m**2)
            ):
                first = other
            if first.status == "ok":
                break
    if first.status != "ok":
        first = _cold_checked(design, first, tol)
    if first.reached_cold or not prefer_cold or first.status != "ok":
        return first
    floor = max(lo_n, PRETENSION_N)
    if floor >= hi_n or floor == lo_n:
        return first
    q1, t1 = first.equilibrium.q, np.maximum(first.equilibrium.tensions_N, floor)
    second = _solve_family_member(
        design, target, q1, t1, first.equilibrium.stop_sign, floor, hi_n, tolerance_m, tol
    )
    if second.status == "ok" and second.reached_cold:
        return _with_bounds(second, lo_n)
    return first


def _cold_checked(design, result: InverseResult, tol) -> InverseResult:
    """Return ``result`` with ``reached_cold`` decided by a cold solve of its commands.

    For an answer that misses its target, whose family members were verified from their
    own configuration only (one cold solve per answer instead of one per start).
    """
    import dataclasses

    eq = result.equilibrium
    cold = solve_statics(design, result.commanded_lengths_m, tolerances=tol)
    reached = bool(
        eq.success and cold.success and np.max(np.abs(cold.q - eq.q)) <= REACHED_COLD_TOL_RAD
    )
    return dataclasses.replace(result, reached_cold=reached)


def _with_bounds(result: InverseResult, lo_n: float) -> InverseResult:
    import dataclasses

    return dataclasses.replace(result, tension_min_N=lo_n)


def _check_bounds(tmin, tmax, tolerance_m) -> tuple[float, float]:
    for name, v in (("tension_min_N", tmin), ("tension_max_N", tmax), ("tolerance_m", tolerance_m)):
        try:
            float(v)
        except (TypeError, ValueError):
            raise CommandError(f"{name} = {v!r}: must be a number") from None
    tmin, tmax = float(tmin), float(tmax)
    if not (np.isfinite(tmin) and tmin >= 0):
        raise CommandError(f"tension_min_N = {tmin:g} N: must be finite and >= 0")
    if not tmax > tmin:
        raise CommandError(
            f"tension_max_N = {tmax:g} N: must be larger than tension_min_N = {tmin:g} N"
        )
    if not (np.isfinite(tolerance_m) and tolerance_m > 0):
        raise CommandError(f"tolerance_m = {tolerance_m!r} m: must be finite and > 0")
    return tmin, tmax


def _start(design, target: Target, initial, lo_n, hi_n):
    """Joint angles, tensions and stops to start from."""
    n, c = design.n_joints, design.n_cables
    sign = np.zeros(n, dtype=np.int64)
    if isinstance(initial, InverseResult):
        initial = initial.equilibrium
    if isinstance(initial, StaticEquilibrium):
        if initial.q.shape != (n,):
            raise CommandError(
                f"initial: an equilibrium of {initial.q.size // 2} subsegments, "
                f"this design has {n // 2}"
            )
        t = np.clip(initial.tensions_N, lo_n, hi_n)
        return initial.q.copy(), t, initial.stop_sign.astype(np.int64)
    if initial is not None:
        try:
            q = np.asarray(initial, dtype=float)
        except (TypeError, ValueError):
            raise CommandError(f"initial = {initial!r}: must be joint angles [rad]") from None
        if q.shape != (n,) or not np.all(np.isfinite(q)):
            raise CommandError(f"initial: need {n} finite joint angles [rad], got shape {q.shape}")
    else:
        from ..model.kinematic_model import uniform_bend_rad

        if target.kind == "bend":
            b, g = np.split(np.radians(np.asarray(target.given, dtype=float)), 2)
            eq = solve_statics(design, cable_lengths(design, uniform_bend_rad(design, b, g)))
        else:
            eq = _straight_start(design)
        if eq.success and eq.stable:
            t = np.clip(eq.tensions_N, lo_n, hi_n)
            return eq.q.copy(), t, eq.stop_sign.astype(np.int64)
        q = np.zeros(n)
    q = np.clip(q, -design.joint_limit_rad, design.joint_limit_rad)
    ev = evaluate(design, q, 1)
    t, _ = multipliers(ev.grad, ev.jac)  # tensions that best hold q: T >= 0
    return q, np.clip(t, lo_n, hi_n) if np.all(np.isfinite(t)) else np.full(c, lo_n), sign


def _other_starts(design, target: Target, lo_n, hi_n):
    """Further cold starts for a target the first search could not reach.

    The equilibria of the straight and of the kinematic (uniform-bend) commands, plain
    and shortened by :data:`RESTART_PRETENSION_M` (every cable taut): the distance to an
    unreachable target has local minima, and the least of them is kept.
    """
    from ..model.cables import straight_cable_lengths
    from ..model.kinematic_model import uniform_bend_rad

    straight = straight_cable_lengths(design)
    if target.kind == "bend":  # the first search started from the kinematic command
        b, g = np.split(np.radians(np.asarray(target.given, dtype=float)), 2)
        kinematic = cable_lengths(design, uniform_bend_rad(design, b, g))
        out = [kinematic - RESTART_PRETENSION_M, straight, straight - RESTART_PRETENSION_M]
    else:  # ... from the straight command
        out = [straight - RESTART_PRETENSION_M]
    for lc in out:
        eq = solve_statics(design, lc)
        if eq.success and eq.stable:
            yield eq.q.copy(), np.clip(eq.tensions_N, lo_n, hi_n), eq.stop_sign.astype(np.int64)


@lru_cache(maxsize=16)
def _straight_start(design: TailDesign) -> StaticEquilibrium:
    """Solve the straight-tail command: where a cold inverse solve starts."""
    from ..model.cables import straight_cable_lengths

    return solve_statics(design, straight_cable_lengths(design))


def _outer(design, target: Target, q, t, sign, lo_n, hi_n, aim_m):
    """Restore the target, then descend ``sum T^2`` along it (module docstring).

    One call of the compiled loop (:func:`.outer_kernel.outer_kernel`).  Returns
    ``(q, tensions, steps, at_bound, grad)``: the last configuration, its tensions, the
    steps taken, the bounds the last program held, and the gradient of ``1/2 |r|^2`` in
    the tensions there (for the binding reason).
    """
    c = design.n_cables
    q, t, steps, at_bound, grad = outer_kernel(
        np.ascontiguousarray(q, dtype=float),
        np.ascontiguousarray(t, dtype=float),
        np.ascontiguousarray(sign, dtype=np.int64),
        target_args(design, target),
        kernel_params(design),
        _settings(design),
        np.full(c, float(lo_n)),
        np.full(c, float(hi_n)),
        float(aim_m),
    )
    return q, t, int(steps), at_bound, grad


def _settings(design) -> OuterSettings:
    """Return the compiled loop's constants (this module's and the forced Newton's)."""
    from .sensitivity import FORCED_RESIDUAL_NM, MAX_NEWTON_ITERATIONS, MAX_NEWTON_STEP_RAD

    return OuterSettings(
        float(design.joint_limit_rad),
        FORCED_RESIDUAL_NM,
        MAX_NEWTON_STEP_RAD,
        MAX_NEWTON_ITERATIONS,
        MAX_STEP_RAD,
        STRONG_TENSION_N,
        STABILITY_MARGIN,
        LM_DAMPING_START,
        LM_DAMPING_MIN,
        LM_TRIES,
        LM_STALL_RTOL,
        MAX_OUTER_ITERATIONS,
        RESTORE_STEPS,
        RESTORE_DAMPING,
        STEP_TOL_N,
        MIN_TANGENT_FRACTION,
        NEWTON_FD_STEP_N,
    )


def _solve_family_member(design, target, q0, t0, sign0, lo_n, hi_n, tolerance_m, tol):
    """One member of the family: the least ``sum T^2`` within the bounds, verified."""
    aim = tolerance_m * INNER_TOL_FRACTION
    q, t, it, at_bound, grad = _outer(design, target, q0, t0, sign0, lo_n, hi_n, aim)
    self_mirror = _self_mirror(design, target)
    if self_mirror:  # (both are the identity for a target no mirror leaves unchanged)
        q, t = canonical_solution(design, target, q, t)
    planned = float(np.max(point_errors(design, target, q)))
    slack = (t <= 0.0) if lo_n == 0.0 else np.zeros(design.n_cables, dtype=bool)
    lengths = evaluate(design, q, 0).lengths_m  # the compiled L_c(q)
    cmd = lengths + np.where(slack, SLACK_MARGIN_M, 0.0)
    if self_mirror:
        cmd = symmetric_commands(design, target, q, cmd)
    if planned > tolerance_m:
        # a missed target (unreachable from this start): verified from q only; whether a
        # cold solve reaches it is decided once, for the answer returned (_cold_checked)
        eq = solve_statics(design, cmd, initial=q, tolerances=tol)
        return verdict(
            design, target, eq, cmd, planned, at_bound, grad, lo_n, hi_n, tolerance_m, False, it
        )
    cold = solve_statics(design, cmd, tolerances=tol)
    reached_cold = bool(cold.success and np.max(np.abs(cold.q - q)) <= REACHED_COLD_TOL_RAD)
    # a cold solve that reaches the planned point verifies it (one solve instead of two)
    # (not for a target that is its own mirror image: the solve from the symmetrised q
    # keeps the symmetry exact)
    if reached_cold and not self_mirror:
        eq = cold
    else:
        eq = solve_statics(design, cmd, initial=q, tolerances=tol)
    polished, new = _polish(design, target, eq, cmd, tolerance_m, tol)
    if polished is not eq:
        eq, cmd = polished, new
        cold = solve_statics(design, cmd, tolerances=tol)
        reached_cold = bool(cold.success and np.max(np.abs(cold.q - eq.q)) <= REACHED_COLD_TOL_RAD)
    return verdict(
        design, target, eq, cmd, planned, at_bound, grad, lo_n, hi_n, tolerance_m, reached_cold, it
    )


def _self_mirror(design, target) -> bool:
    """Whether a mirror of the design leaves the target unchanged (docs/model.md)."""
    for m in design_mirrors(design):
        if np.abs(mirror_target_value(target, m) - target.value).max() <= SYMMETRIC_TARGET_TOL:
            return True
    return False


def _warm_step(design, target, prev, lo_n, hi_n, tolerance_m, tol, prefer_cold):
    """Step from a verified answer by Gauss-Newton in its tensions; keep it if optimal.

    From ``prev`` (an ``ok`` answer with the same bounds): Gauss-Newton on the taut
    cables' tensions (slack ones stay 0), the tail held by them (compiled:
    :func:`.outer_kernel.warm_kernel`), until the target is met to the outer
    iteration's aim.  The point is kept only if it passes the outer iteration's own
    stopping test: the least-tension program linearised there moves no tension more than
    :data:`STEP_TOL_N`, so it is the least ``sum T^2`` member the full solve would stop
    at.  Its commands are read off as in the full solve (path lengths, slack cables
    :data:`SLACK_MARGIN_M` longer) and verified by :func:`serpentail.solve_statics`: the
    cold solve, when it reaches the point (``reached_cold``), else a solve from it; the
    verified equilibrium must be certified, stable and at the target.  ``None`` when any
    test fails (and, with ``prefer_cold``, when the cold solve does not reach it), and
    for targets that are their own mirror image: the caller then runs the full solve
    from ``prev``.
    """
    old = prev.equilibrium
    if (
        not prev.success
        or prev.tension_min_N != lo_n
        or prev.tension_max_N != hi_n
        or old.q.shape != (design.n_joints,)
    ):
        return None
    if _self_mirror(design, target):
        return None
    aim = tolerance_m * INNER_TOL_FRACTION
    c = design.n_cables
    ok, q, t, steps, at_bound, grad = warm_kernel(
        np.ascontiguousarray(old.q, dtype=float),
        np.array(old.tensions_N, dtype=float),
        np.ascontiguousarray(old.stop_sign, dtype=np.int64),
        target_args(design, target),
        kernel_params(design),
        _settings(design),
        np.full(c, float(lo_n)),
        np.full(c, float(hi_n)),
        float(aim),
        MAX_POLISH_STEPS,
    )
    if not ok:
        return None  # not the least-tension member: the full solve takes over
    slack = (t <= 0.0) if lo_n == 0.0 else np.zeros(design.n_cables, dtype=bool)
    lengths = evaluate(design, q, 0).lengths_m  # the compiled L_c(q)
    cmd = lengths + np.where(slack, SLACK_MARGIN_M, 0.0)
    cold = solve_statics(design, cmd, tolerances=tol)
    reached_cold = bool(cold.success and np.max(np.abs(cold.q - q)) <= REACHED_COLD_TOL_RAD)
    if prefer_cold and not reached_cold:
        return None
    eq = cold if reached_cold else solve_statics(design, cmd, initial=q, tolerances=tol)
    if not (eq.success and eq.stable):
        return None
    achieved = achieved_errors(design, target, eq)  # (point_errors of eq.q, and the axis)
    planned = float(np.max(achieved[1]))
    if planned > aim:
        return None
    return verdict(
        design,
        target,
        eq,
        cmd,
        planned,
        at_bound,
        grad,
        lo_n,
        hi_n,
        tolerance_m,
        reached_cold,
        steps,
        achieved,
    )


def _polish(design, target, eq, cmd, tolerance_m, tol):
    """Gauss-Newton on the taut cables' commands while the verified point misses the target."""
    for _ in range(MAX_POLISH_STEPS):
        if not eq.success:
            return eq, cmd
        h, jh = target_jacobian(design, target, eq.q)
        r = target.value - h
        if np.max(np.abs(r)) <= tolerance_m * INNER_TOL_FRACTION:
            return eq, cmd
        sens = jh @ command_sensitivity(design, eq)
        step = np.linalg.lstsq(sens, r, rcond=None)[0]
        new = solve_statics(design, cmd + step, initial=eq, tolerances=tol)
        if not new.success:
            return eq, cmd
        eq, cmd = new, cmd + step
    return eq, cmd
