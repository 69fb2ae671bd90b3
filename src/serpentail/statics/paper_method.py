"""The paper's own numerical procedure for the statics (Sec. 4.2), next to the exact one.

Unknowns (16 for the paper's tail): every joint angle, and for each segment its 2-D
resultant cable pull ``w_j`` in the disk plane [N], the Cartesian form of the paper's
``(M_j, phi_j)`` (``M_j = r_h |w_j|``).  Tensions follow from ``w_j`` as its unique
non-negative decomposition onto the two cables whose hole directions bracket it
(Table 2).  Equations: the joint equilibrium of Eq. (10) for every free joint, and two
enforced cable lengths per segment (Eq. 9).  Joint limits by DOF reduction: after a
root solve, the joint furthest past its stop is fixed there and removed, and the solve is
repeated; a fixed joint is never released.

The result is checked like any other (:func:`serpentail.statics.verification.verify`): a
solution of the paper's equations that is not a physical equilibrium (a stretched
unenforced cable, a stop that would have to pull, a tensioned cable not at its length)
is returned with ``success=False`` and the reason.  See ``docs/model.md`` and the
reproduction report for where and why it differs from the exact statics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..model.cables import check_cable_lengths
from ..model.kinematic_model import solve_kinematic
from .equilibrium import StaticEquilibrium, Tolerances
from .evaluation import evaluate
from .verification import verify

__all__ = ["solve_statics_paper", "enforced_cables", "pull_to_tensions", "MAX_REDUCTIONS"]

#: Upper bound on DOF reductions (one joint fixed per reduction).
MAX_REDUCTIONS = 64


def _sorted_cables(design: TailDesign, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Cable indices (global) of segment ``j`` sorted by hole angle, and the angles."""
    arr = design.arrays
    idx = np.flatnonzero(arr.cable_segment == j)
    ang = np.mod(np.asarray(design.segments[j].cable_angles_rad), 2 * np.pi)
    order = np.argsort(ang)
    return idx[order], ang[order]


def _bracket(sorted_angles: np.ndarray, psi: float) -> tuple[int, int]:
    """Neighbouring cables ``(a, b)`` whose angles bracket ``psi``: ``[ang[a], ang[b])``.

    ``sorted_angles`` in ``[0, 2 pi)``, ascending; the bracket wraps past ``2 pi``.
    """
    n = len(sorted_angles)
    a = int(np.searchsorted(sorted_angles, np.mod(psi, 2 * np.pi), side="right") - 1) % n
    return a, (a + 1) % n


def _check_spacing(design: TailDesign) -> None:
    for j in range(design.n_segments):
        _, ang = _sorted_cables(design, j)
        gaps = np.diff(np.concatenate([ang, ang[:1] + 2 * np.pi]))
        if len(ang) < 3 or np.max(gaps) >= np.pi - 1e-9:
            raise CommandError(
                f"method='paper': segment {j + 1} needs at least three cables with no gap of "
                f"180 deg or more between neighbours (the (M, phi) parametrisation of Sec. "
                f"4.2 must reach every pull direction); got angles "
                f"{np.round(np.degrees(ang), 3).tolist()} deg"
            )


def pull_to_tensions(design: TailDesign, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tensions from the per-segment resultant pulls, and their derivative.

    Parameters
    ----------
    design : TailDesign
    w : ndarray (S, 2)
        Resultant pull of each segment's cables in its disk plane, ``sum_k T_k u_k`` with
        ``u_k = (cos theta_k, sin theta_k)`` the hole direction [N].

    Returns
    -------
    tensions : ndarray (C,)
        Non-negative tensions [N]: at most two non-zero per segment, on the cables
        whose directions bracket ``w_j`` (Table 2 of the paper).
    dT_dw : ndarray (C, S, 2)
        Derivative (piecewise constant; one-sided on a bracket boundary) [1].
    """
    tensions = np.zeros(design.n_cables)
    d_t = np.zeros((design.n_cables, design.n_segments, 2))
    for j in range(design.n_segments):
        idx, ang = _sorted_cables(design, j)
        wj = w[j]
        a, b = _bracket(ang, np.arctan2(wj[1], wj[0]))
        u = np.array([[np.cos(ang[a]), np.cos(ang[b])], [np.sin(ang[a]), np.sin(ang[b])]])
        inv = np.linalg.inv(u)
        t = inv @ wj
        tensions[idx[a]], tensions[idx[b]] = max(t[0], 0.0), max(t[1], 0.0)
        d_t[idx[a], j], d_t[idx[b], j] = inv[0], inv[1]
    return tensions, d_t


def enforced_cables(design: TailDesign, lengths_m) -> list[tuple[int, int]]:
    """Choose the paper method's default: two cables per segment whose lengths are enforced.

    For each segment, the two neighbouring cables (in hole angle) that bracket the
    segment's bending direction in the kinematic model, i.e. the cables that the
    paper says are "conventionally" the tensioned ones.  A straight segment is taken
    to bend toward +x (against gravity, the direction its cables must pull to hold
    up the tail).  A direction that falls exactly on a cable takes that cable and its
    counter-clockwise neighbour.

    Returns
    -------
    list of (k1, k2)
        1-based cable numbers within each segment, as in ``solve_kinematic(cables=...)``.
    """
    _check_spacing(design)
    kin = solve_kinematic(design, lengths_m)
    pairs = []
    for j in range(design.n_segments):
        idx, ang = _sorted_cables(design, j)
        b = np.radians(kin.segment_beta_deg[j])
        g = np.radians(kin.segment_gamma_deg[j])
        # bending direction of the segment's tip in its base disk plane: +beta bends
        # toward +x, +gamma toward -y
        bend = np.array([np.sin(b) * np.cos(g), -np.sin(g)])
        psi = 0.0 if np.hypot(*bend) < 1e-12 else np.arctan2(bend[1], bend[0])
        a, c = _bracket(ang, psi + 1e-12)  # a direction on a cable takes that cable
        first = int(np.flatnonzero(design.arrays.cable_segment == j)[0])
        pairs.append((int(idx[a] - first + 1), int(idx[c] - first + 1)))
    return pairs


def solve_statics_paper(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    cables: Sequence[Sequence[int]] | None = None,
    tolerances: Tolerances | None = None,
) -> StaticEquilibrium:
    """Statics by the paper's procedure (Sec. 4.2): a square root solve with DOF reduction.

    Parameters
    ----------
    design : TailDesign
        Every segment needs at least three cables, less than 180 deg apart.
    lengths_m : array_like (C,)
        Commanded cable lengths [m].
    initial : StaticEquilibrium or array_like (2N,), optional
        Start (joint angles [rad]); by default the kinematic model's solution, as in the
        paper.  A previous paper-method result also passes its fixed joints and pulls.
    cables : sequence of (k1, k2), optional
        1-based cable numbers whose lengths are enforced in each segment (default:
        :func:`enforced_cables`).
    tolerances : Tolerances, optional

    Returns
    -------
    StaticEquilibrium
        ``method="paper"``.  ``success`` means that the root solve converged *and* the
        point passes every check of the exact statics; otherwise ``message`` says which
        condition of the unilateral model the paper's solution breaks.
    """
    tol = tolerances or Tolerances()
    lcmd = check_cable_lengths(design, lengths_m)
    _check_spacing(design)
    pairs = enforced_cables(design, lcmd) if cables is None else [tuple(p) for p in cables]
    enforced = _enforced_indices(design, pairs, cables)
    q, fixed = _start(design, lcmd, initial, pairs)
    root = _reduce_and_solve(design, lcmd, enforced, q, fixed, tol)
    return _paper_result(design, lcmd, pairs, enforced, root, tol)


def _enforced_indices(design: TailDesign, pairs, cables) -> np.ndarray:
    """Return the global indices of the enforced cables, two per segment."""
    if len(pairs) != design.n_segments or any(len(p) != 2 or p[0] == p[1] for p in pairs):
        raise CommandError(f"cables = {cables}: need two distinct cable numbers per segment")
    arr = design.arrays
    enforced = []
    for j, p in enumerate(pairs):
        idx = np.flatnonzero(arr.cable_segment == j)
        for k in p:
            if not 1 <= k <= len(idx):
                raise CommandError(f"cables[{j + 1}] = {p}: cable numbers are 1..{len(idx)}")
            enforced.append(int(idx[k - 1]))
    return np.array(enforced)


def _start(design: TailDesign, lcmd: np.ndarray, initial, pairs) -> tuple[np.ndarray, np.ndarray]:
    """Return the start ``q`` [rad] and the stop signs of joints already fixed (2N,)."""
    n = design.n_joints
    fixed = np.zeros(n, dtype=int)  # stop sign of joints removed by DOF reduction
    if isinstance(initial, StaticEquilibrium):
        q = initial.q.copy()
        if initial.method == "paper":
            fixed = initial.stop_sign.copy()
    elif initial is not None:
        q = np.asarray(initial, dtype=float).copy()
        if q.shape != (n,):
            raise CommandError(f"initial: need {n} joint angles in rad, got shape {q.shape}")
    else:
        q = solve_kinematic(design, lcmd, cables=pairs).q
    q[fixed != 0] = fixed[fixed != 0] * design.joint_limit_rad
    return q, fixed


def _root_system(design, lcmd, enforced, free, q_fixed):
    """Return Eq. 10 for the free joints plus the enforced lengths, with its Jacobian."""
    n_seg = design.n_segments
    length_scale = 1.0 / design.hole_radius_m  # length rows in ~rad, like the angles

    def fun(x):
        qq = q_fixed.copy()
        qq[free] = x[: len(free)]
        ww = x[len(free) :].reshape(n_seg, 2)
        ev = evaluate(design, qq)
        t, d_t = pull_to_tensions(design, ww)
        res_q = -(ev.grad + ev.jac.T @ t)
        d_q = -ev.lagrangian_hessian(t)
        d_w = -ev.jac.T @ d_t.reshape(design.n_cables, -1)
        res_l = (ev.lengths_m[enforced] - lcmd[enforced]) * length_scale
        f = np.concatenate([res_q[free], res_l])
        jac = np.vstack(
            [
                np.hstack([d_q[np.ix_(free, free)], d_w[free]]),
                np.hstack(
                    [
                        ev.jac[enforced][:, free] * length_scale,
                        np.zeros((len(enforced), 2 * n_seg)),
                    ]
                ),
            ]
        )
        return f, jac

    return fun


@dataclass(frozen=True)
class _RootOutcome:
    """The paper procedure's end point: angles, pulls, fixed joints and how it ended."""

    q: np.ndarray
    pulls: np.ndarray
    fixed: np.ndarray
    converged: bool
    message: str
    nfev: int


def _reduce_and_solve(design, lcmd, enforced, q, fixed, tol) -> _RootOutcome:
    """Solve, fix the joint furthest past its limit (never released), and solve again."""
    from scipy.optimize import root

    lim = design.joint_limit_rad
    w = _initial_pull(design, q, enforced)
    nfev = 0
    for _ in range(MAX_REDUCTIONS):
        free = np.flatnonzero(fixed == 0)
        fun = _root_system(design, lcmd, enforced, free, q.copy())
        x0 = np.concatenate([q[free], w.ravel()])
        sol = root(fun, x0, jac=True, method="hybr", options={"xtol": 1e-13})
        nfev += int(sol.nfev)
        q[free] = sol.x[: len(free)]
        w = sol.x[len(free) :].reshape(design.n_segments, 2)
        over = np.abs(q) - lim
        over[fixed != 0] = -np.inf
        worst = int(np.argmax(over))
        if over[worst] <= tol.limit_rad:
            return _RootOutcome(q, w, fixed, bool(sol.success), str(sol.message), nfev)
        fixed[worst] = int(np.sign(q[worst]))  # DOF reduction: fix it, never release it
        q[worst] = fixed[worst] * lim
        q = np.clip(q, -lim, lim)
    return _RootOutcome(q, w, fixed, False, f"more than {MAX_REDUCTIONS} DOF reductions", nfev)


def _paper_result(design, lcmd, pairs, enforced, root: _RootOutcome, tol) -> StaticEquilibrium:
    """Check the paper's end point against the exact statics, and say what it breaks."""
    q, fixed = root.q, root.fixed
    tensions, _ = pull_to_tensions(design, root.pulls)
    ev = evaluate(design, q)
    moments = -(ev.grad + ev.jac.T @ tensions)
    reactions = np.where(fixed != 0, fixed * moments, 0.0)
    taut = np.zeros(design.n_cables, dtype=bool)
    taut[enforced] = True
    taut |= tensions > 0.0  # a tensioned cable must sit at its commanded length
    pair_text = ", ".join(f"{j + 1}:{p[0]}&{p[1]}" for j, p in enumerate(pairs))
    note = f"paper procedure (Sec. 4.2), enforced cables {pair_text}"
    result, _ = verify(
        design,
        lcmd,
        q,
        ev,
        tensions,
        taut,
        fixed,
        reactions,
        tol,
        nit=root.nfev,
        note=note,
        method="paper",
    )
    if not root.converged:
        return replace(
            result,
            success=False,
            message=f"root solve did not converge ({root.message}); " + result.message,
            hint="try other enforced cables (cables=...) or method='exact'",
        )
    if not result.success:
        return replace(
            result,
            message=f"{note}: the paper's solution is not an equilibrium of the unilateral "
            f"model: {result.message}",
            hint="the paper's procedure enforces two lengths per segment and cannot "
            "represent slack cables; method='exact' gives the physical equilibrium",
        )
    return result


def _initial_pull(design: TailDesign, q: np.ndarray, enforced: np.ndarray) -> np.ndarray:
    """Find pulls whose tensions best balance the joints at ``q`` (non-negative least squares)."""
    ev = evaluate(design, q, order=1)
    t = np.zeros(design.n_cables)
    from scipy.optimize import nnls

    t[enforced], _ = nnls(ev.jac[enforced].T, -ev.grad)
    w = np.zeros((design.n_segments, 2))
    arr = design.arrays
    for c in enforced:
        j = arr.cable_segment[c]
        k = c - int(np.flatnonzero(arr.cable_segment == j)[0])
        a = design.segments[j].cable_angles_rad[k]
        w[j] += t[c] * np.array([np.cos(a), np.sin(a)])
    return w
