"""Seeds for the inverse from an atlas of held equilibria, for targets far from straight.

The inverse search (:mod:`serpentail.inverse.solver`) is local: it starts from the
straight tail (or a warm start) and follows the tensions toward the target. A target
that the tail can hold but only in a strongly bent shape (joints on their stops, cables
slack) may lie beyond a local minimum of the distance, and the search then ends on
``"unreachable"`` although the target is in the workspace.

The atlas removes most of these false verdicts. It is the sampled workspace of the
design (:func:`serpentail.inverse.workspace.workspace`, :func:`atlas_samples` seeded
samples, every one a certified stable equilibrium), computed once per design and cached
(:data:`ATLAS_CACHE` designs). For a target that the first searches could not reach, the
:data:`ATLAS_SEEDS` held samples whose achieved target values lie nearest to the target
seed further searches. The atlas only supplies starts: every answer still comes from the
search and is re-verified by :func:`~serpentail.statics.solver.solve_statics` like any
other. A target that is still not reached after the atlas starts is reported
unreachable, with the nearest point found by any of the searches.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import lru_cache

import numpy as np

from ..design.tail import TailDesign
from .targets import Target, target_values
from .workspace import WorkspaceResult, workspace

__all__ = [
    "ATLAS_CACHE",
    "ATLAS_FULL_JOINTS",
    "ATLAS_MIN_SAMPLES",
    "ATLAS_SAMPLES",
    "ATLAS_SEEDS",
    "atlas",
    "atlas_samples",
    "atlas_starts",
]

#: Samples of the atlas of a design of up to :data:`ATLAS_FULL_JOINTS` joints (the
#: workspace's sampler, seed 0); a design with more joints gets proportionally fewer,
#: at least :data:`ATLAS_MIN_SAMPLES` (:func:`atlas_samples`).
ATLAS_SAMPLES = 1024
ATLAS_FULL_JOINTS = 12
ATLAS_MIN_SAMPLES = 128
#: Atlas samples that seed further searches for a target not reached otherwise.
ATLAS_SEEDS = 12
#: Designs whose atlas is kept in memory.
ATLAS_CACHE = 8


def atlas_samples(design: TailDesign) -> int:
    """Return the atlas's number of samples for ``design``.

    :data:`ATLAS_SAMPLES` up to :data:`ATLAS_FULL_JOINTS` joints, then in inverse
    proportion to the joint count (a forward solve costs more on a longer chain), at
    least :data:`ATLAS_MIN_SAMPLES`: 512 for 24 joints, 192 for 64.
    """
    scaled = ATLAS_SAMPLES * ATLAS_FULL_JOINTS // max(design.n_joints, 1)
    return int(max(ATLAS_MIN_SAMPLES, min(ATLAS_SAMPLES, scaled)))


@lru_cache(maxsize=ATLAS_CACHE)
def atlas(design: TailDesign) -> WorkspaceResult:
    """Return the atlas of ``design``: its sampled workspace, computed once and cached.

    Parameters
    ----------
    design : TailDesign

    Returns
    -------
    WorkspaceResult
        :func:`atlas_samples` samples (seed 0, no tension bounds); each held sample a
        certified stable equilibrium with its commands, joint angles and tensions.
    """
    return workspace(design, kind="tip", samples=atlas_samples(design), seed=0, progress=False)


def _achieved(design: TailDesign, target: Target, ws: WorkspaceResult) -> np.ndarray:
    """Return what every atlas sample achieves in the target's rows, shape (K, m)."""
    if target.kind == "tip" and target.tip_axis is None:
        return ws.tip_m
    if target.kind == "com":
        return ws.com_m
    return np.array([target_values(design, target, q) for q in ws.q])


def atlas_starts(
    design: TailDesign, target: Target, lo_n: float, hi_n: float, seeds: int = ATLAS_SEEDS
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Yield starts ``(q, tensions, stop_sign)`` at the atlas samples nearest to the target.

    Parameters
    ----------
    design : TailDesign
    target : Target
    lo_n, hi_n : float
        The tension bounds [N]; the samples' tensions are clipped to them.
    seeds : int, optional
        How many samples, nearest first (ties broken by sample order).

    Yields
    ------
    q : ndarray, shape (2N,)
        Joint angles of the sample [rad].
    tensions : ndarray, shape (C,)
        Its tensions [N], clipped to the bounds.
    stop_sign : ndarray of int64, shape (2N,)
        Its joints on a stop: +1 upper, -1 lower, 0 free.
    """
    ws = atlas(design)
    if len(ws.q) == 0:
        return
    values = _achieved(design, target, ws)
    distance = np.linalg.norm(values - target.value[None, :], axis=1)
    order = np.argsort(distance, kind="stable")[:seeds]
    limit = design.joint_limit_rad
    for i in order:
        q = np.array(ws.q[i], dtype=float)
        sign = np.where(q >= limit - 1e-9, 1, np.where(q <= -limit + 1e-9, -1, 0))
        yield q, np.clip(ws.tensions_N[i], lo_n, hi_n), sign.astype(np.int64)
