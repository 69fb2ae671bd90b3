"""Mirror symmetries of a design, and the rule that picks one of two mirror answers.

A design is mirror-symmetric when flipping the sign of every ``gamma`` (or every
``beta``, or both) maps cable paths onto cable paths and leaves the potential energy
unchanged: ``L(S q) = P L(q)`` for a permutation ``P`` of the cables and ``V(S q) = V(q)``
for every configuration ``q``.  The paper's tail has one such mirror, ``gamma -> -gamma``,
which swaps cables 1-2 with 1-3 and 2-2 with 2-3.

When a command is itself symmetric (``P L_cmd = L_cmd``), every answer ``q`` has a
mirror image ``S q`` that is an equally good answer: the same energy, the same
shortfalls, tensions permuted by ``P``.  Which of the two a search ends on depends on
round-off, which differs between CPUs and BLAS builds.  :func:`canonical_configuration`
removes that freedom by a documented rule (docs/model.md, "Mirror-symmetric answers"):

1. a configuration within :data:`SYMMETRIC_Q_TOL_RAD` of its mirror image is replaced by
   the exact midpoint ``(q + S q) / 2`` (the symmetric answer, with its odd angles exactly
   zero);
2. otherwise the mirror image is taken when the first odd joint angle, base to tip, whose
   magnitude exceeds :data:`SIDE_THRESHOLD_RAD` is negative.  For ``gamma -> -gamma`` that
   reads: the first clearly non-zero ``gamma`` is positive.

The same rule orients a step off a mirror-symmetric saddle (:func:`oriented_direction`,
used by MuJoCo's settle nudge), and decides which of two mirror answers a caller keeps
when its start did not pick a side (:func:`start_picks_no_side`: the sweep's fallback
solves, MuJoCo settling, the global search's ties).

The symmetries are found numerically once per design (:func:`design_mirrors`), from the
compiled energy evaluation (:func:`serpentail.kernels.energy.evaluate_kernel`, the
counterpart of the model layer's references) at a few seeded configurations, so the rule
needs no case analysis of hole angles, spring anchors or masses.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..kernels.energy import evaluate_kernel

__all__ = [
    "DIRECTION_SIGN_TOL",
    "MIRROR_TOL",
    "SIDE_THRESHOLD_RAD",
    "SYMMETRIC_COMMAND_TOL_M",
    "SYMMETRIC_Q_TOL_RAD",
    "Mirror",
    "canonical_configuration",
    "command_mirrors",
    "design_mirrors",
    "oriented_direction",
    "start_picks_no_side",
]

#: Relative agreement of lengths and energies that makes a sign flip a symmetry of the
#: design.  Round-off in the references is ~1e-16; a real asymmetry (a hole angle off by
#: 1e-6 rad, a mass off by 1 mg) is orders of magnitude above this.
MIRROR_TOL = 1e-10
#: A command is symmetric when ``|P L_cmd - L_cmd|`` is below this [m] for every cable:
#: far above round-off of commands built in mm or from joint angles, far below a
#: deliberate difference (0.1 um).
SYMMETRIC_COMMAND_TOL_M = 1e-10
#: A configuration this close to its mirror image (max-norm) [rad] is the symmetric
#: answer; the solvers' own tolerances are ~1e-10 rad.
SYMMETRIC_Q_TOL_RAD = 1e-7
#: The side is read off the first odd joint angle larger than this [rad] (about 0.06 mdeg).
SIDE_THRESHOLD_RAD = 1e-6
#: A direction's sign is read off its first component larger than this fraction of its
#: largest one (:func:`oriented_direction`): far above round-off of an eigenvector
#: (~1e-15), far below a component that matters.
DIRECTION_SIGN_TOL = 1e-6
#: Seeded sample configurations on which a candidate symmetry is tested (exact agreement
#: to :data:`MIRROR_TOL` at random configurations is generic: a real asymmetry shows at
#: every one of them).
N_SAMPLES = 3


@dataclass(frozen=True)
class Mirror:
    """One sign-flip symmetry of a design.

    Attributes
    ----------
    name : str
        ``"gamma"``, ``"beta"`` or ``"beta+gamma"``: which joint angles change sign.
    signs : ndarray, shape (2N,)
        ``S`` as a vector: ``S q = signs * q``.
    cable_permutation : ndarray of int, shape (C,)
        ``P``: cable ``c`` of ``q`` is cable ``cable_permutation[c]`` of ``S q``, so
        ``L(S q)[cable_permutation] = L(q)``.
    """

    name: str
    signs: np.ndarray
    cable_permutation: np.ndarray

    def apply(self, q: np.ndarray) -> np.ndarray:
        """Return the mirror image ``S q`` of configurations ``(..., 2N)`` [rad]."""
        return self.signs * np.asarray(q, dtype=float)

    def permute_cables(self, values: np.ndarray) -> np.ndarray:
        """Return per-cable values ``(..., C)`` of ``q`` as the cables of ``S q`` carry them."""
        out = np.empty_like(np.asarray(values, dtype=float))
        out[..., self.cable_permutation] = values
        return out


def _candidate_signs(n_subsegments: int) -> dict[str, np.ndarray]:
    beta_flip = np.tile([-1.0, 1.0], n_subsegments)
    return {"gamma": -beta_flip, "beta": beta_flip, "beta+gamma": -np.ones(2 * n_subsegments)}


def _permutation(lengths: np.ndarray, mirrored: np.ndarray, scale: float) -> np.ndarray | None:
    """``P`` with ``mirrored[:, P] = lengths``, or None if no cable matches exactly."""
    n_cables = lengths.shape[-1]
    perm = np.full(n_cables, -1)
    for c in range(n_cables):
        close = np.flatnonzero(
            np.all(np.abs(mirrored - lengths[:, [c]]) <= MIRROR_TOL * scale, axis=0)
        )
        if len(close) != 1:
            return None
        perm[c] = close[0]
    if len(set(perm.tolist())) != n_cables:
        return None
    return perm


def _lengths_and_energy(params, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cable lengths (K, C) [m] and energies (K,) [J] at configurations ``q`` (K, 2N)."""
    evs = [evaluate_kernel(np.ascontiguousarray(row), params, 0) for row in q]
    return np.array([ev.lengths_m for ev in evs]), np.array([ev.energy_J for ev in evs])


@lru_cache(maxsize=64)
def design_mirrors(design: TailDesign) -> tuple[Mirror, ...]:
    """Find every sign-flip symmetry of ``design``: ``gamma``, ``beta``, ``beta+gamma``.

    Parameters
    ----------
    design : TailDesign

    Returns
    -------
    tuple of Mirror
        Empty for an asymmetric design.  ``beta+gamma`` is listed only when neither
        single flip is a symmetry (it is their product otherwise).
    """
    rng = np.random.default_rng(0)
    lim = design.joint_limit_rad
    q = rng.uniform(-lim, lim, (N_SAMPLES, design.n_joints))
    params = kernel_params(design)
    lengths, energy = _lengths_and_energy(params, q)
    scale = float(np.max(np.abs(lengths)))
    energy_scale = max(float(np.max(np.abs(energy))), 1e-300)
    found = []
    for name, signs in _candidate_signs(design.n_subsegments).items():
        if name == "beta+gamma" and found:
            break
        mirrored_lengths, mirrored_energy = _lengths_and_energy(params, signs * q)
        perm = _permutation(lengths, mirrored_lengths, scale)
        if perm is None:
            continue
        d_energy = np.max(np.abs(mirrored_energy - energy))
        if d_energy <= MIRROR_TOL * energy_scale:
            found.append(Mirror(name, signs, perm))
    return tuple(found)


def _may_be_symmetric(design: TailDesign, lcmd: np.ndarray) -> bool:
    """Tell whether any mirror of ``design`` could leave the command ``lcmd`` unchanged.

    A mirror maps every cable to a cable (its permutation), so it leaves a command
    unchanged only if two cables have equal commands (within
    :data:`SYMMETRIC_COMMAND_TOL_M`), or if it maps every cable to itself, which needs
    every hole on the mirror's plane through the tail's axis (``x = 0`` or ``y = 0`` in
    the disk frame).  Where neither holds (a generic command), no mirror needs to be
    found: :func:`design_mirrors` costs a few tenths of a millisecond on a new design.
    """
    close = np.abs(lcmd[:, None] - lcmd[None, :]) <= SYMMETRIC_COMMAND_TOL_M
    if np.count_nonzero(close) > lcmd.shape[0]:  # more than the diagonal
        return True
    holes = design.arrays.hole_local_m
    scale = max(float(np.max(np.abs(holes))), 1e-300)
    on_plane = np.abs(holes[:, :2]) <= MIRROR_TOL * scale
    return bool(np.all(on_plane[:, 0]) or np.all(on_plane[:, 1]))


def command_mirrors(design: TailDesign, lengths_m: np.ndarray) -> tuple[Mirror, ...]:
    """Return the mirrors of ``design`` that leave the command ``lengths_m`` (C,) [m] unchanged."""
    lcmd = np.asarray(lengths_m, dtype=float)
    if not _may_be_symmetric(design, lcmd):
        return ()
    return tuple(
        m
        for m in design_mirrors(design)
        if np.max(np.abs(lcmd[m.cable_permutation] - lcmd)) <= SYMMETRIC_COMMAND_TOL_M
    )


def _side(mirror: Mirror, q: np.ndarray) -> float:
    """Sign of the first odd joint angle above :data:`SIDE_THRESHOLD_RAD` (0 if none)."""
    odd = q[mirror.signs < 0]
    big = np.flatnonzero(np.abs(odd) > SIDE_THRESHOLD_RAD)
    return float(np.sign(odd[big[0]])) if len(big) else 0.0


def canonical_configuration(
    design: TailDesign, lengths_m: np.ndarray, q: np.ndarray
) -> tuple[np.ndarray, tuple[Mirror, ...]]:
    """Pick ``q`` or its mirror image by the documented rule, for a symmetric command.

    Parameters
    ----------
    design : TailDesign
    lengths_m : ndarray, shape (C,)
        The command [m]; only the mirrors that leave it unchanged are used.
    q : ndarray, shape (2N,)
        An answer for that command [rad].

    Returns
    -------
    q : ndarray, shape (2N,)
        The canonical configuration [rad]: symmetrised if it was symmetric within
        :data:`SYMMETRIC_Q_TOL_RAD`, else on the side the rule picks.
    flipped : tuple of Mirror
        The mirrors applied (empty: ``q`` returned as given or only symmetrised).
    """
    q = np.asarray(q, dtype=float)
    flipped = []
    for mirror in command_mirrors(design, lengths_m):
        image = mirror.apply(q)
        if np.max(np.abs(image - q)) <= SYMMETRIC_Q_TOL_RAD:
            q = 0.5 * (q + image)  # odd angles exactly zero: q_i + (-q_i) = 0
        elif _side(mirror, q) < 0:
            q = image
            flipped.append(mirror)
    return q, tuple(flipped)


def start_picks_no_side(design: TailDesign, lengths_m: np.ndarray, q0) -> bool:
    """Tell whether a start leaves the choice between mirror answers to the rule.

    True when the command is symmetric under some mirror of the design and the start
    ``q0`` (2N,) [rad] is its own mirror image within :data:`SYMMETRIC_Q_TOL_RAD` (or
    ``q0`` is None: a cold start).  A search from such a start ends on one side or the
    other by round-off, so the caller applies :func:`canonical_configuration`.  A start
    on one side (a warm start along a branch) picks that side itself.
    """
    mirrors = command_mirrors(design, lengths_m)
    if not mirrors:
        return False
    if q0 is None:
        return True
    q0 = np.asarray(q0, dtype=float)
    return any(np.max(np.abs(m.apply(q0) - q0)) <= SYMMETRIC_Q_TOL_RAD for m in mirrors)


def oriented_direction(
    design: TailDesign, lengths_m: np.ndarray, q: np.ndarray, direction: np.ndarray
) -> np.ndarray:
    """Give a direction of negative curvature a sign that does not depend on round-off.

    An eigenvector's sign is arbitrary (it differs between LAPACK builds).  The returned
    direction is scaled to a largest component of 1 and signed so that its first
    component (base to tip) above :data:`DIRECTION_SIGN_TOL` is positive.  At a saddle
    ``q`` that is its own mirror image under a mirror of the command, with ``direction``
    odd under it (``S d = -d``: the step leaves the mirror plane), the first *odd*
    component above the tolerance is made positive instead: the step then goes to the
    side that :func:`canonical_configuration` keeps.

    Parameters
    ----------
    design : TailDesign
    lengths_m : ndarray, shape (C,)
        The command [m].
    q : ndarray, shape (2N,)
        The saddle [rad].
    direction : ndarray, shape (2N,)
        A direction of negative curvature (any scale, not all zero).

    Returns
    -------
    ndarray, shape (2N,)
        ``+-direction / max|direction|``.
    """
    d = np.asarray(direction, dtype=float)
    d = d / max(float(np.max(np.abs(d))), 1e-300)
    q = np.asarray(q, dtype=float)
    pick = np.ones(d.shape, dtype=bool)
    for mirror in command_mirrors(design, lengths_m):
        symmetric = np.max(np.abs(mirror.apply(q) - q)) <= SYMMETRIC_Q_TOL_RAD
        if symmetric and np.max(np.abs(mirror.apply(d) + d)) <= DIRECTION_SIGN_TOL:
            pick = mirror.signs < 0
            break
    values = d[pick]
    big = np.flatnonzero(np.abs(values) > DIRECTION_SIGN_TOL)
    return -d if len(big) and values[big[0]] < 0 else d
