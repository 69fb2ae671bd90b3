"""Mirror images of targets, and the rule that picks one of two mirror answers.

A mirror of the design (:func:`serpentail.statics.symmetry.design_mirrors`) flips the
sign of every ``gamma`` (points: ``y -> -y``), of every ``beta`` (``x -> -x``), or both.
It maps an answer for a target onto an answer for the mirrored target: the joint angles
by ``S``, the cables by the permutation ``P`` (for the paper's tail 1-2 <-> 1-3 and
2-2 <-> 2-3).  For a target that is its own mirror image, the two mirror answers are
equally good, and the choice follows the rule of :mod:`serpentail.statics.symmetry`
(docs/model.md, "Mirror-symmetric answers"): an answer within
:data:`~serpentail.statics.symmetry.SYMMETRIC_Q_TOL_RAD` of its image is symmetrised,
otherwise the side is the one whose first clearly non-zero odd joint angle, base to tip,
is positive.
"""

from __future__ import annotations

import numpy as np

from ..design.tail import TailDesign
from ..statics.symmetry import (
    SIDE_THRESHOLD_RAD,
    SYMMETRIC_Q_TOL_RAD,
    Mirror,
    design_mirrors,
)
from .targets import Target

__all__ = ["POINT_SIGNS", "mirror_target_value", "canonical_solution", "symmetric_commands"]

#: How each mirror acts on a point of the base frame (x, y, z).
POINT_SIGNS = {
    "gamma": np.array([1.0, -1.0, 1.0]),
    "beta": np.array([-1.0, 1.0, 1.0]),
    "beta+gamma": np.array([-1.0, -1.0, 1.0]),
}
#: A target is its own mirror image when its values agree within this (m or N m).
SYMMETRIC_TARGET_TOL = 1e-12


def mirror_target_value(target: Target, mirror: Mirror) -> np.ndarray:
    """Return the values ``p`` of the mirrored target (same layout as ``target.value``)."""
    signs = POINT_SIGNS[mirror.name]
    if target.kind == "base_moment":  # (M_y, M_z) = W (-com_z, com_y)
        return target.value * np.array([signs[2], signs[1]])
    return (target.value.reshape(-1, 3) * signs).reshape(-1)


def _side(mirror: Mirror, q: np.ndarray) -> float:
    odd = q[mirror.signs < 0]
    big = np.flatnonzero(np.abs(odd) > SIDE_THRESHOLD_RAD)
    return float(np.sign(odd[big[0]])) if len(big) else 0.0


def canonical_solution(
    design: TailDesign, target: Target, q: np.ndarray, tensions_N: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the rule (module docstring) for every mirror that leaves the target unchanged.

    Returns
    -------
    q : ndarray (2N,)  [rad]
    tensions_N : ndarray (C,)  [N]
    """
    q, t = np.asarray(q, dtype=float), np.asarray(tensions_N, dtype=float)
    for mirror in design_mirrors(design):
        image_p = mirror_target_value(target, mirror)
        if np.max(np.abs(image_p - target.value)) > SYMMETRIC_TARGET_TOL:
            continue
        image = mirror.apply(q)
        if np.max(np.abs(image - q)) <= SYMMETRIC_Q_TOL_RAD:
            q = 0.5 * (q + image)
            t = 0.5 * (t + mirror.permute_cables(t))
        elif _side(mirror, q) < 0:
            q, t = image, mirror.permute_cables(t)
    return q, t


def symmetric_commands(
    design: TailDesign, target: Target, q: np.ndarray, lengths_m: np.ndarray
) -> np.ndarray:
    """Make the commands of a symmetric answer exactly symmetric (mirror cables equal).

    For every mirror that leaves the target and ``q`` (2N,) unchanged, the commands
    ``lengths_m`` (C,) [m] are replaced by the mean of themselves and their mirror image,
    which is exact: ``(a + b) / 2 == (b + a) / 2``.
    """
    out = np.asarray(lengths_m, dtype=float)
    for mirror in design_mirrors(design):
        image_p = mirror_target_value(target, mirror)
        if np.max(np.abs(image_p - target.value)) > SYMMETRIC_TARGET_TOL:
            continue
        if np.array_equal(mirror.apply(q), q):
            out = 0.5 * (out + mirror.permute_cables(out))
    return out
