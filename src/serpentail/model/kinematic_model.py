"""The uniform-curvature kinematic model (Secs. 3.3 and 4.1).

Every subsegment of segment ``j`` bends by the same ``(beta_j, gamma_j)``.  Commanded
cable lengths follow from such a configuration; conversely two (or more) cable lengths per
segment fix its two angles, solved segment by segment from the base as in Sec. 4.1.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from .cables import cable_pieces, check_cable_lengths
from .kinematics import JointAngles, join_angles

__all__ = ["uniform_bend", "uniform_bend_rad", "solve_kinematic", "KinematicSolution"]


def uniform_bend_rad(design: TailDesign, beta_rad, gamma_rad) -> np.ndarray:
    """Joint vector ``(..., 2N)`` [rad] from per-segment angles ``(..., n_segments)`` [rad]."""
    beta = np.asarray(beta_rad, dtype=float)
    gamma = np.asarray(gamma_rad, dtype=float)
    n_seg = design.n_segments
    for name, v in (("beta", beta), ("gamma", gamma)):
        if v.shape[-1:] != (n_seg,):
            raise CommandError(
                f"{name}: need one angle per segment ({n_seg} values), got shape {v.shape}"
            )
        if not np.all(np.isfinite(v)):
            raise CommandError(f"{name} = {v.tolist()}: angles must be finite")
    counts = [s.subsegments for s in design.segments]
    return join_angles(np.repeat(beta, counts, axis=-1), np.repeat(gamma, counts, axis=-1))


def uniform_bend(design: TailDesign, beta_deg: Sequence[float], gamma_deg: Sequence[float]):
    """Joint angles of the uniform-bend configuration, from per-segment angles in degrees.

    Parameters
    ----------
    design : TailDesign
    beta_deg, gamma_deg : array_like, shape (..., n_segments)
        Angle of every beta (gamma) joint of each segment [deg].

    Returns
    -------
    ndarray, shape (..., 2N)
        Joint angles in chain order [rad].

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> q = st.uniform_bend(d, beta_deg=[10, -10], gamma_deg=[0, 0])
    >>> q.shape
    (12,)
    """
    return uniform_bend_rad(design, np.radians(beta_deg), np.radians(gamma_deg))


@dataclass(frozen=True)
class KinematicSolution(JointAngles):
    """Result of :func:`solve_kinematic`.

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad], chain order.
    segment_beta_deg, segment_gamma_deg : ndarray (n_segments,)
        The uniform angle of each segment [deg].
    lengths_m : ndarray (C,)
        Cable lengths of the solution [m].
    residual_m : ndarray (C,)
        ``lengths_m - commanded`` for every cable [m] (zero for the cables used).
    used : ndarray (C,) of bool
        Cables whose lengths were imposed.
    success : bool
    message : str
    nfev : int
    """

    q: np.ndarray
    segment_beta_deg: np.ndarray
    segment_gamma_deg: np.ndarray
    lengths_m: np.ndarray
    residual_m: np.ndarray
    used: np.ndarray
    success: bool
    message: str
    nfev: int


#: A segment is solved when its imposed lengths match to this (m).
KINEMATIC_TOL_M = 1e-10


def solve_kinematic(
    design: TailDesign, lengths_m, cables: Sequence[Sequence[int]] | None = None
) -> KinematicSolution:
    """Uniform-bend configuration that meets the commanded cable lengths (Sec. 4.1).

    Segments are solved one at a time from the base; segment ``j``'s cables also run
    through the segments before it, whose angles are then known.

    Parameters
    ----------
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded length of every cable [m].
    cables : sequence of sequences of int, optional
        For each segment, the 1-based cable numbers whose lengths are imposed (at least
        two).  By default every cable of the segment is used, in least squares; for
        lengths that come from a uniform bend all choices give the same answer.

    Returns
    -------
    KinematicSolution
    """
    lengths = check_cable_lengths(design, lengths_m)
    arr = design.arrays
    n_seg = design.n_segments
    used = np.zeros(design.n_cables, dtype=bool)
    for j in range(n_seg):
        idx = np.flatnonzero(arr.cable_segment == j)
        if cables is None:
            chosen = idx
        else:
            if len(cables) != n_seg:
                raise CommandError(f"cables: need one list per segment ({n_seg}), got {cables}")
            ks = list(cables[j])
            if any(not (1 <= k <= len(idx)) for k in ks) or len(set(ks)) != len(ks):
                raise CommandError(
                    f"cables[{j + 1}] = {ks}: must be distinct cable numbers 1..{len(idx)}"
                )
            chosen = idx[np.array(ks, dtype=int) - 1]
        if len(chosen) < 2:
            raise CommandError(
                f"segment {j + 1}: the kinematic model needs at least two cable lengths, "
                f"got {len(chosen)}"
            )
        used[chosen] = True

    beta = np.zeros(n_seg)
    gamma = np.zeros(n_seg)
    slices = design.segment_slices()
    nfev = 0
    ok = True
    msgs = []
    for j in range(n_seg):
        sel = np.flatnonzero(used & (arr.cable_segment == j))

        def configuration(x, j=j):  # segments before j solved, j trial, later ones straight
            b, g = beta.copy(), gamma.copy()
            b[j], g[j] = x
            return uniform_bend_rad(design, b, g)

        def residual(x, sel=sel):
            return cable_pieces(design, configuration(x)).length_m[sel].sum(-1) - lengths[sel]

        def jacobian(x, j=j, sel=sel):
            grad = cable_pieces(design, configuration(x), order=1).grad_m
            return grad[sel][:, slices[j], :].sum(axis=1)

        from scipy.optimize import least_squares  # imported on first use: start-up time

        sol = least_squares(
            residual, np.zeros(2), jac=jacobian, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15
        )
        nfev += int(sol.nfev)
        beta[j], gamma[j] = sol.x
        if not sol.success:
            ok = False
            msgs.append(f"segment {j + 1}: {sol.message}")
    q = uniform_bend_rad(design, beta, gamma)
    achieved = cable_pieces(design, q).length_m.sum(-1)
    residual_all = achieved - lengths
    if np.max(np.abs(residual_all[used])) > KINEMATIC_TOL_M:
        ok = False
        msgs.append(
            f"commanded lengths are not those of a uniform bend (worst misfit "
            f"{np.max(np.abs(residual_all[used])) * 1e3:.3g} mm); least-squares fit returned"
        )
    return KinematicSolution(
        q=q,
        segment_beta_deg=np.degrees(beta),
        segment_gamma_deg=np.degrees(gamma),
        lengths_m=achieved,
        residual_m=residual_all,
        used=used,
        success=ok,
        message="; ".join(msgs) if msgs else "all imposed cable lengths met",
        nfev=nfev,
    )
