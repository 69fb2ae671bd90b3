"""How the workspace is sampled: cable commands on short lines through a box.

A command is feasible exactly when some configuration within the joint limits has cable
paths no longer than it: ``L_cmd = L(q) + delta`` with ``delta >= 0``.  Sampling ``q``
within the limits and ``delta >= 0`` therefore never wastes a solve on an infeasible
command (those cost a feasibility search each), and every feasible command is of this
form.  Two families of commands share the samples, line by line:

``"bend"`` (even lines)
    The paper's recipe: every joint of segment ``j`` bends by the same ``(beta_j,
    gamma_j)``, each uniform in ``[-limit, +limit]``, and each cable is then let out by
    an offset ``delta_c = max(0, 2 u - 1) * delta_max_c`` with ``u`` uniform in
    ``[0, 1]`` (half of the cables keep their recipe length, the others go slack by up
    to ``delta_max_c``).  ``delta_max_c`` is :data:`OFFSET_FRACTION` of the cable's
    first-order length change when every subsegment it spans bends by the joint limit
    toward it (``hole_radius * limit * subsegments spanned``).  These commands let the
    tail sag under gravity, with slack cables.
``"joint"`` (odd lines)
    Every joint angle independently uniform in ``[-limit, +limit]``, and the command is
    exactly that configuration's cable paths (``delta = 0``): non-uniform bends, and the
    commands on the edge of the feasible set, where every cable is taut and pre-tensioned.

Each family's box of parameters (``2 n_segments + C`` for "bend", ``2N`` for "joint")
is sampled by lines of :data:`LINE_STEPS` commands: a line's base point is the next
point of a scrambled Sobol sequence (seeded), and along the line one coordinate (the
family's ``k``-th line sweeps bend or joint coordinate ``k mod d``) runs over its whole
range, upwards on even passes over the coordinates and downwards on odd ones.  Every
sample is thus uniform in its family's box, the box's faces (joint limits) are sampled
exactly, and consecutive commands of a line are close, so that each line is solved by
continuation (:func:`serpentail.sweep`) in one batched compiled call where it can.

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

__all__ = ["FAMILIES", "LINE_STEPS", "OFFSET_FRACTION", "SamplePlan", "sample_plan"]

#: Commands per line; each line is solved by continuation from its first command.
LINE_STEPS = 32
#: Largest offset of a "bend" command, as a fraction of the cable's first-order length
#: change at the joint limits: half the range lets the tail hang on slack cables without
#: spending most samples on the one limp configuration.
OFFSET_FRACTION = 0.5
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
        The sampled configuration behind each command [rad]: it meets the command
        (``L(q) <= lengths_m``), so a solve that starts from it needs no search for a
        feasible point.  It is not the equilibrium.
    family : ndarray of str, shape (K,)
        ``"bend"`` or ``"joint"`` (module docstring).
    line : ndarray of int, shape (K,)
        Line number of each command (0, 1, ...); a line is solved by continuation.
    step : ndarray of int, shape (K,)
        Position of each command along its line.
    offset_max_m : ndarray, shape (C,)
        Largest offset ``delta_max_c`` of a "bend" command [m].
    """

    lengths_m: np.ndarray
    q_start: np.ndarray
    family: np.ndarray
    line: np.ndarray
    step: np.ndarray
    offset_max_m: np.ndarray

    def lines(self) -> list[slice]:
        """One slice of the samples per line, in order."""
        starts = np.flatnonzero(np.diff(self.line, prepend=-1))
        stops = np.append(starts[1:], len(self.line))
        return [slice(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def offset_max_m(design: TailDesign) -> np.ndarray:
    """``delta_max_c`` of every cable, ``(C,)`` [m] (module docstring)."""
    spanned = np.asarray(design.arrays.cable_end_disk, dtype=float)
    return OFFSET_FRACTION * design.hole_radius_m * design.joint_limit_rad * spanned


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


def _commands(design: TailDesign, family: str, u: np.ndarray, offsets: np.ndarray):
    """Return configurations ``(n, 2N)`` [rad] and commands ``(n, C)`` [m] for ``u``."""
    lim = design.joint_limit_rad
    if family == "bend":
        n_seg = design.n_segments
        angles = (2.0 * u[:, : 2 * n_seg] - 1.0) * lim
        q = uniform_bend_rad(design, angles[:, :n_seg], angles[:, n_seg:])
        delta = np.maximum(0.0, 2.0 * u[:, 2 * n_seg :] - 1.0) * offsets
        return q, cable_lengths(design, q) + delta
    q = (2.0 * u - 1.0) * lim
    return q, cable_lengths(design, q)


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
    dims = {"bend": 2 * design.n_segments + design.n_cables, "joint": design.n_joints}
    swept = {"bend": 2 * design.n_segments, "joint": design.n_joints}
    counts = {"bend": (n_lines + 1) // 2, "joint": n_lines // 2}
    bases = {f: _sobol(dims[f], counts[f], seed, i) for i, f in enumerate(FAMILIES) if counts[f]}
    offsets = offset_max_m(design)
    configurations, blocks, families, lines, steps = [], [], [], [], []
    for i in range(n_lines):
        family = FAMILIES[i % 2]
        k = i // 2
        n = min(LINE_STEPS, samples - i * LINE_STEPS)
        u = _line_parameters(bases[family][k], k, swept[family], n)
        q, lengths = _commands(design, family, u, offsets)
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
        offset_max_m=offsets,
    )
