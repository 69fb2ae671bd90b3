"""How the workspace is sampled: cable commands on short lines through a box.

A command is feasible when some configuration within the joint limits has cable paths
no longer than it: ``L_cmd = L(q) + delta`` with ``delta >= 0`` always is, and every
feasible command is of this form.  Infeasible commands are worth avoiding: each costs a
search for the nearest feasible point.  Two families of commands share the samples,
line by line:

``"bend"`` (even lines)
    The paper's recipe: every joint of segment ``j`` bends by the same ``(beta_j,
    gamma_j)``, each uniform in ``[-limit, +limit]``, and each cable is then let out by
    an offset ``delta_c = max(0, 2 u - 1) * delta_max_c`` with ``u`` uniform in
    ``[0, 1]`` (half of the cables keep their recipe length, the others go slack by up
    to ``delta_max_c``).  ``delta_max_c`` is :data:`OFFSET_FRACTION` of the cable's
    first-order length change when every subsegment it spans bends by the joint limit
    toward it (``hole_radius * limit * subsegments spanned``).  These commands are
    feasible by construction and let the tail sag under gravity, on slack cables.
``"joint"`` (odd lines)
    Every joint angle independently uniform in ``[-limit, +limit]``, and every cable
    commanded slightly shorter than that configuration's path, by ``u *
    pretension_max_c`` (``u`` uniform in ``[0, 1]``; :data:`PRETENSION_FRACTION` of the
    same first-order scale).  Non-uniform bends, with every cable pulled: the
    pre-tensioned equilibria that ``tension_min_N > 0`` asks for.  The shortening is small
    enough that the tail can take it up by bending a little more (on the paper's tail no
    such command was infeasible in our runs); an infeasible one is counted as rejected.

The order of the samples comes from integers only (line and step numbers), never from a
computed length, so the same seed gives the same commands, in the same order, on every
machine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..model.cables import cable_lengths
from ..model.kinematic_model import uniform_bend_rad

__all__ = [
    "FAMILIES",
    "LINE_STEPS",
    "OFFSET_FRACTION",
    "PRETENSION_FRACTION",
    "SamplePlan",
    "sample_plan",
]

#: Commands per line; each line is solved by continuation from its first command.
LINE_STEPS = 32
#: Largest offset of a "bend" command, as a fraction of the cable's first-order length
#: change at the joint limits: half the range lets the tail hang on slack cables without
#: spending most samples on the one limp configuration.
OFFSET_FRACTION = 0.5
#: Largest shortening of a "joint" command, as a fraction of the same scale: a few mm on
#: the paper's tail, enough to pre-tension every cable, small enough to stay feasible.
PRETENSION_FRACTION = 0.03
#: The families of commands, in the order of the lines (even lines "bend", odd "joint").
FAMILIES = ("bend", "joint")


@dataclass(frozen=True)
class SamplePlan:
    """The commands a workspace tries, line by line, in the order they are solved.

    Attributes
    ----------
    lengths_m : ndarray, shape (K, C)
        Commanded cable lengths [m].
    q_start : ndarray, shape (K, 2N)
        The sampled configuration behind each command [rad], where a solve starts: it
        meets a "bend" command (``L(q) <= lengths_m``), and nearly meets a "joint" one.
        It is not the equilibrium.
    family : ndarray of str, shape (K,)
        ``"bend"`` or ``"joint"`` (module docstring).
    line : ndarray of int, shape (K,)
        Line number of each command (0, 1, ...); a line is solved by continuation.
    step : ndarray of int, shape (K,)
        Position of each command along its line.
    offset_max_m : ndarray, shape (C,)
        Largest offset ``delta_max_c`` of a "bend" command [m].
    pretension_max_m : ndarray, shape (C,)
        Largest shortening of a "joint" command [m].
    """

    lengths_m: np.ndarray
    q_start: np.ndarray
    family: np.ndarray
    line: np.ndarray
    step: np.ndarray
    offset_max_m: np.ndarray
    pretension_max_m: np.ndarray

    def lines(self) -> list[slice]:
        """One slice of the samples per line, in order."""
        starts = np.flatnonzero(np.diff(self.line, prepend=-1))
        stops = np.append(starts[1:], len(self.line))
        return [slice(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def length_scale_m(design: TailDesign) -> np.ndarray:
    """First-order length change of every cable at the joint limits, ``(C,)`` [m].

    ``hole_radius * joint_limit * subsegments spanned``: what a cable shortens when every
    subsegment it spans bends by the limit toward it.
    """
    spanned = np.asarray(design.arrays.cable_end_disk, dtype=float)
    return design.hole_radius_m * design.joint_limit_rad * spanned


def _sobol(dim: int, n: int, seed: int, family: int) -> np.ndarray:
    """``n`` points of a scrambled Sobol sequence in ``[0, 1)^dim``, seeded."""
    from scipy.stats import qmc

    rng = np.random.default_rng([seed, family])
    try:
        engine = qmc.Sobol(dim, scramble=True, rng=rng)
    except TypeError:  # scipy < 1.15 names it seed
        engine = qmc.Sobol(dim, scramble=True, seed=rng)
    m = max(int(np.ceil(np.log2(max(n, 1)))), 0)
    return engine.random_base2(m)[:n]


def _line_parameters(base: np.ndarray, k: int, n_swept: int, steps: int) -> np.ndarray:
    """Return the ``(steps, d)`` parameters of the family's line ``k`` from its base ``(d,)``."""
    s = np.linspace(0.0, 1.0, LINE_STEPS)[:steps]
    passes, coordinate = divmod(k, n_swept)
    u = np.repeat(base[None, :], steps, axis=0)
    u[:, coordinate] = s if passes % 2 == 0 else 1.0 - s
    return u


def _commands(design: TailDesign, family: str, u: np.ndarray, scale: np.ndarray):
    """Return configurations ``(n, 2N)`` [rad] and commands ``(n, C)`` [m] for ``u``."""
    lim = design.joint_limit_rad
    if family == "bend":
        n_seg = design.n_segments
        angles = (2.0 * u[:, : 2 * n_seg] - 1.0) * lim
        q = uniform_bend_rad(design, angles[:, :n_seg], angles[:, n_seg:])
        delta = np.maximum(0.0, 2.0 * u[:, 2 * n_seg :] - 1.0) * (OFFSET_FRACTION * scale)
        return q, cable_lengths(design, q) + delta
    n_joints = design.n_joints
    q = (2.0 * u[:, :n_joints] - 1.0) * lim
    return q, cable_lengths(design, q) - u[:, n_joints:] * (PRETENSION_FRACTION * scale)


def sample_plan(design: TailDesign, samples: int, seed: int = 0) -> SamplePlan:
    """Build the commands of a workspace of ``samples`` commands (module docstring).

    Parameters
    ----------
    design : TailDesign
    samples : int
        Number of commands, >= 1.  The last line is cut short when ``samples`` is not a
        multiple of :data:`LINE_STEPS`.
    seed : int
        Seed of the Sobol scrambling, >= 0.

    Returns
    -------
    SamplePlan
    """
    n_lines = -(-samples // LINE_STEPS)
    dims = {
        "bend": 2 * design.n_segments + design.n_cables,
        "joint": design.n_joints + design.n_cables,
    }
    swept = {"bend": 2 * design.n_segments, "joint": design.n_joints}
    counts = {"bend": (n_lines + 1) // 2, "joint": n_lines // 2}
    bases = {f: _sobol(dims[f], counts[f], seed, i) for i, f in enumerate(FAMILIES) if counts[f]}
    scale = length_scale_m(design)
    configurations, blocks, families, lines, steps = [], [], [], [], []
    for i in range(n_lines):
        family = FAMILIES[i % 2]
        k = i // 2
        n = min(LINE_STEPS, samples - i * LINE_STEPS)
        u = _line_parameters(bases[family][k], k, swept[family], n)
        q, lengths = _commands(design, family, u, scale)
        configurations.append(q)
        blocks.append(lengths)
        families += [family] * n
        lines.append(np.full(n, i))
        steps.append(np.arange(n))
    return SamplePlan(
        lengths_m=np.concatenate(blocks),
        q_start=np.concatenate(configurations),
        family=np.array(families),
        line=np.concatenate(lines),
        step=np.concatenate(steps),
        offset_max_m=OFFSET_FRACTION * scale,
        pretension_max_m=PRETENSION_FRACTION * scale,
    )
