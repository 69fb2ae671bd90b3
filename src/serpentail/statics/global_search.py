"""Global search: every stable equilibrium that a set of starts reaches, and the lowest.

A cold :func:`serpentail.solve_statics` returns one stable equilibrium, the one its start
leads to.  A command can have several (a mirror pair, a snap-through pair, joints on
different stops), and ``solve_statics(design, lengths, search="global")`` looks for all
of them (docs/model.md, "Global search"):

1. **starts**, solved one after another by the local solver, in this order:

   * the cold default (the uniform-bend start), and ``initial`` if one is given;
   * continuation from the straight tail: the commands stepped linearly from the
     straight-tail lengths to the target in :data:`CONTINUATION_STEPS` steps, each
     warm-started from the last;
   * ``n_random`` seeded random starts (:data:`N_RANDOM` = 32, seed :data:`SEED` = 0 by
     default, :func:`random_starts`): the even ones uniform in the joint box
     ``[-limit, limit]^(2N)``, the odd ones uniform bends with every segment's beta and
     gamma uniform in ``[-limit, limit]``;
   * the mirror images (:func:`serpentail.statics.symmetry.design_mirrors`, and their
     products) of every stable equilibrium found, until no new one appears;

2. **distinct** stable equilibria: two results whose joint angles agree within
   :data:`DISTINCT_Q_TOL_RAD` (max-norm) are one equilibrium, kept once;
3. **the answer**: the lowest-energy one.  Energies within :data:`ENERGY_TIE_TOL_J` of the
   lowest are a tie (round-off and the solver's tolerances differ between machines);
   among tied equilibria the one the mirror rule keeps
   (:func:`serpentail.statics.symmetry.canonical_configuration`) wins, then the
   lexicographically larger joint angles.  ``other_equilibria`` holds the others, sorted
   by energy (ties in the same order).

Every equilibrium returned passed the local solver's self-check (equilibrium,
complementarity, stability).  An infeasible command is reported as the local solver
reports it, without a search.  When no start reaches a stable equilibrium the cold
default's failure is returned.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Callable

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..model.cables import check_cable_lengths, straight_cable_lengths
from ..model.kinematic_model import uniform_bend_rad
from ..progress import Progress
from .equilibrium import StaticEquilibrium, Tolerances
from .symmetry import canonical_configuration, design_mirrors

__all__ = [
    "CONTINUATION_STEPS",
    "DISTINCT_Q_TOL_RAD",
    "ENERGY_TIE_TOL_J",
    "N_RANDOM",
    "SEED",
    "random_starts",
    "solve_global",
]

#: Seeded random starts of a global search, by default.  On the paper's tail (12 joints)
#: a solve from a random start costs about as much as a cold one (see the bench's
#: "global search" row, ``serpentail bench``).
N_RANDOM = 32
#: Seed of the random starts, by default (``numpy.random.default_rng(seed)``).
SEED = 0
#: Steps of the continuation from the straight tail to the command.
CONTINUATION_STEPS = 8
#: Two stable equilibria are the same when their joint angles agree within this
#: (max-norm) [rad]: far above the solver's accuracy (~1e-10 rad), far below any
#: physically distinct pair (a mirror pair of the paper's tail differs by 0.07 rad).
DISTINCT_Q_TOL_RAD = 1e-6
#: Energies closer than this are a tie [J]: above the energy error of a verified
#: equilibrium (residual 1e-8 N m times a 1e-10 rad error, plus round-off of a few J),
#: far below any energy difference worth choosing by.
ENERGY_TIE_TOL_J = 1e-9
#: At most this many rounds of mirror-image starts (each round mirrors the new finds).
MAX_MIRROR_ROUNDS = 4

LocalSolve = Callable[..., StaticEquilibrium]


def random_starts(design: TailDesign, n_random: int, seed: int) -> np.ndarray:
    """Seeded random starts within the joint limits.

    Parameters
    ----------
    design : TailDesign
    n_random : int
        Number of starts.
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    ndarray, shape (n_random, 2N)
        Joint angles [rad]: even rows uniform in ``[-limit, limit]`` per joint, odd rows
        uniform bends (one beta and one gamma per segment, uniform in the same range).
    """
    rng = np.random.default_rng(seed)
    lim = design.joint_limit_rad
    joints = rng.uniform(-lim, lim, (n_random, design.n_joints))
    bends = rng.uniform(-lim, lim, (n_random, 2, design.n_segments))
    uniform = uniform_bend_rad(design, bends[:, 0], bends[:, 1])
    return np.where((np.arange(n_random) % 2 == 1)[:, None], uniform, joints)


def _mirror_group(design: TailDesign) -> list[np.ndarray]:
    """Sign vectors of every non-trivial product of the design's mirrors."""
    mirrors = design_mirrors(design)
    group = {}
    for r in range(1, len(mirrors) + 1):
        for combo in itertools.combinations(mirrors, r):
            signs = np.prod([m.signs for m in combo], axis=0)
            if np.any(signs < 0):
                group[tuple(signs.tolist())] = signs
    return list(group.values())


@dataclasses.dataclass
class _Finds:
    """The distinct stable equilibria found so far, and how many starts were tried."""

    found: list[StaticEquilibrium] = dataclasses.field(default_factory=list)
    starts: int = 0

    def add(self, result: StaticEquilibrium) -> bool:
        """Keep ``result`` if it is a stable success not yet found; True if kept."""
        self.starts += 1
        if not (result.success and result.stable and np.isfinite(result.energy_J)):
            return False
        for i, known in enumerate(self.found):
            if np.max(np.abs(known.q - result.q)) <= DISTINCT_Q_TOL_RAD:
                if result.energy_J < known.energy_J - ENERGY_TIE_TOL_J:
                    self.found[i] = result  # (the same equilibrium, better converged)
                return False
        self.found.append(result)
        return True


def _continuation(local_solve: LocalSolve, design, lcmd, tol, finds: _Finds) -> None:
    """Step the commands from the straight tail to ``lcmd``, warm-starting each step."""
    straight = straight_cable_lengths(design)
    previous = res = None
    for k in range(CONTINUATION_STEPS + 1):
        lk = straight + (k / CONTINUATION_STEPS) * (lcmd - straight)
        if k == CONTINUATION_STEPS:
            lk = lcmd  # exactly the command, not its round-off
        res = local_solve(design, lk, previous, tolerances=tol)
        if res.success:
            previous = res
    finds.add(res)


def _canonical_rank(design, lcmd, eq: StaticEquilibrium) -> int:
    """0 when the mirror rule keeps ``eq`` as it is, 1 when it would take its image."""
    _, flipped = canonical_configuration(design, lcmd, eq.q)
    return 1 if flipped else 0


def _ordered(design, lcmd, found: list[StaticEquilibrium]) -> list[StaticEquilibrium]:
    """Sort by energy; within a tie (chained within ENERGY_TIE_TOL_J), by the rule."""
    by_energy = sorted(found, key=lambda e: e.energy_J)
    groups: list[list[StaticEquilibrium]] = []
    for eq in by_energy:
        if groups and eq.energy_J - groups[-1][-1].energy_J <= ENERGY_TIE_TOL_J:
            groups[-1].append(eq)
        else:
            groups.append([eq])
    out = []
    for group in groups:
        # canonical side first, then the larger joint angles (rounded far above round-off)
        out += sorted(
            group,
            key=lambda e: (
                _canonical_rank(design, lcmd, e),
                tuple((-np.round(e.q / DISTINCT_Q_TOL_RAD)).tolist()),
            ),
        )
    return out


def solve_global(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    local_solve: LocalSolve,
    n_random: int = N_RANDOM,
    seed: int = SEED,
    tolerances: Tolerances | None = None,
    method: str = "exact",
    progress: bool | None = None,
) -> StaticEquilibrium:
    """Lowest-energy stable equilibrium over many starts, and the other ones found.

    What ``solve_statics(design, lengths_m, search="global")`` runs (the module
    docstring lists the starts and the rules).

    Parameters
    ----------
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded cable lengths [m].
    initial : StaticEquilibrium or array_like (2N,), optional
        One more start, solved right after the cold default.
    local_solve : callable
        The local solver, called as ``local_solve(design, lengths_m, initial,
        tolerances=...)``; :func:`serpentail.solve_statics` passes itself.
    n_random : int
        Number of seeded random starts (:func:`random_starts`), >= 0.
    seed : int
        Seed of the random starts.
    tolerances : Tolerances, optional
        Acceptance thresholds of every local solve.
    method : {"exact"}
        Only the exact statics (the paper's procedure has no energy to compare).
    progress : bool or None
        Show a progress bar on stderr (one unit per start, the mirror images as one); by
        default only on a terminal.

    Returns
    -------
    StaticEquilibrium
        The lowest-energy stable equilibrium found (ties broken by the mirror rule), with
        ``search = "global"`` and ``other_equilibria`` the other distinct stable
        equilibria, sorted by energy.  Its ``message`` ends with the number of starts and
        of distinct stable equilibria.  Without any stable equilibrium: the cold
        default's result (``success = False`` unless it is a success).

    Raises
    ------
    CommandError
        Malformed input, as :func:`serpentail.solve_statics`, a bad ``n_random`` or
        ``seed``, or a ``method`` other than ``"exact"``.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> lengths = st.cable_lengths(d, st.uniform_bend(d, [25, -25], [0, 0]))
    >>> eq = st.solve_statics(d, lengths, search="global")
    >>> eq.success, len(eq.other_equilibria), bool(eq.gamma_deg[0] > 0)
    (True, 1, True)
    """
    if not isinstance(n_random, (int, np.integer)) or isinstance(n_random, bool) or n_random < 0:
        raise CommandError(f"n_random = {n_random!r}: must be an integer >= 0 (random starts)")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise CommandError(f"seed = {seed!r}: must be an integer >= 0")
    if method != "exact":
        raise CommandError(f"method = {method!r}: search='global' needs method='exact'")
    tol = tolerances or Tolerances()
    lcmd = check_cable_lengths(design, lengths_m)
    cold = local_solve(design, lcmd, None, tolerances=tol)
    if cold.status == "infeasible":
        return dataclasses.replace(cold, search="global")
    finds = _Finds()
    finds.add(cold)
    bar = Progress(n_random + 3 + (initial is not None), "global search", progress, unit="starts/s")
    if initial is not None:
        finds.add(local_solve(design, lcmd, initial, tolerances=tol))
    _continuation(local_solve, design, lcmd, tol, finds)
    bar.update(finds.starts)
    for q0 in random_starts(design, n_random, seed):
        finds.add(local_solve(design, lcmd, q0, tolerances=tol))
        bar.update(finds.starts)
    group = _mirror_group(design)
    new = list(finds.found)
    for _ in range(MAX_MIRROR_ROUNDS):
        if not new or not group:
            break
        added = []
        for eq, signs in itertools.product(new, group):
            res = local_solve(design, lcmd, signs * eq.q, tolerances=tol)
            if finds.add(res):
                added.append(res)
        new = added
    bar.update(bar.total)
    if not finds.found:
        return dataclasses.replace(cold, search="global")
    best, *others = _ordered(design, lcmd, finds.found)
    note = (
        f"; global search: {finds.starts} starts, {len(finds.found)} distinct stable "
        f"equilibri{'um' if len(finds.found) == 1 else 'a'}"
    )
    return dataclasses.replace(
        best, message=best.message + note, search="global", other_equilibria=tuple(others)
    )
