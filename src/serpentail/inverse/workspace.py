"""The workspace: the tip or COM positions the tail can hold in stable equilibrium.

:func:`workspace` tries many cable commands (:mod:`serpentail.inverse.sampling`: the
paper's uniform-bend recipe with cables let out, and independent joint angles with every
cable taut, on short lines through their parameter boxes), solves each line by
continuation (:func:`serpentail.sweep`), and keeps every sample whose equilibrium is
certified (equilibrium through the force recursion, complementarity, limits), stable,
and within the tension bounds.  The kept points, their commands and tensions, and a
summary (extent, convex-hull volume, static base-moment envelope, counts of the samples
rejected by reason) form a :class:`WorkspaceResult`.

What a sampled workspace can miss (docs/workspace.md): positions held only by commands
outside the sampled families (cables let out by more than the offset range, for
instance), thin regions that no sample lands in, equilibria on another branch than the
one the continuation follows (snap-through), and, by its nature, the hull volume counts
the non-convex set's dents and holes as reachable: it overestimates.

The static base moment on the robot is the tail's weight times the lever of its COM,
``M = r_com x (m g)``, read from each held equilibrium's base loads (with gravity along
-x its x component is zero); the envelope is its per-axis minimum and maximum.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from collections import Counter
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..fileio import write_atomic
from ..model.cables import cable_lengths
from ..progress import Progress
from ..statics.equilibrium import StaticEquilibrium, Tolerances
from ..statics.solver import solve_statics
from ..statics.symmetry import canonical_configuration, command_mirrors
from ..sweep import _warm_batch as warm_batch
from .sampling import LINE_STEPS, OFFSET_FRACTION, PRETENSION_FRACTION, sample_plan

__all__ = ["KINDS", "REJECTION_REASONS", "WorkspaceResult", "workspace"]

#: What a workspace point is: the tip (center of the last disk) or the tail's COM.
KINDS = ("tip", "com")
#: Why a sample is not held: the solve's status when it failed, or the tension bound.
REJECTION_REASONS = (
    "not_converged",
    "infeasible",
    "singular",
    "unstable",
    "below_min_tension",
    "above_max_tension",
)
#: Workspaces with at least this many samples show a progress bar (on a terminal).
PROGRESS_MIN_SAMPLES = 200
#: Tensions may pass a bound by the solver's own multiplier tolerance [N] (round-off).
TENSION_BOUND_TOL_N = Tolerances().multiplier
#: Steps of the continuation from the command a "joint" sample's configuration meets to
#: its shortened command (one compiled call).
SHORTENING_STEPS = 4
#: Files that :meth:`WorkspaceResult.write` writes.
POINTS_FILE, SUMMARY_FILE = "points.csv", "summary.json"


def _frozen(array) -> np.ndarray:
    array = np.asarray(array)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class WorkspaceResult:
    """The held samples of :func:`workspace` and their summary (SI units inside).

    Attributes
    ----------
    design : TailDesign
    kind : str
        ``"tip"`` or ``"com"``: what ``points_m`` holds.
    points_m : ndarray, shape (K, 3)
        The workspace points, base frame [m]: ``tip_m`` or ``com_m``.
    tip_m, com_m : ndarray, shape (K, 3)
        Tip (center of the last disk) and COM of every held equilibrium [m].
    commanded_lengths_m : ndarray, shape (K, C)
        The commands that hold them [m].
    q : ndarray, shape (K, 2N)
        Joint angles of the held equilibria [rad], chain order.
    tensions_N : ndarray, shape (K, C)
        Cable tensions [N].
    max_tension_N, min_tension_N : ndarray, shape (K,)
        Largest and smallest cable tension of each held equilibrium [N].
    base_moment_Nm : ndarray, shape (K, 3)
        Static moment the tail exerts on its mount, about the base origin [N m].
    family : ndarray of str, shape (K,)
        ``"bend"`` or ``"joint"``: the family of the sample's command.
    sample : ndarray of int, shape (K,)
        Index of each held sample among those tried (the order of the sample plan).
    samples : int
        Samples tried.
    rejected : dict
        Samples not held, by reason (:data:`REJECTION_REASONS`).
    tension_min_N : float
    tension_max_N : float or None
        The tension bounds [N] (None: no upper bound).
    seed : int
    seconds : float
        Wall time of the sampling and solves [s].
    """

    design: TailDesign = field(repr=False)
    kind: str
    points_m: np.ndarray = field(repr=False)
    tip_m: np.ndarray = field(repr=False)
    com_m: np.ndarray = field(repr=False)
    commanded_lengths_m: np.ndarray = field(repr=False)
    q: np.ndarray = field(repr=False)
    tensions_N: np.ndarray = field(repr=False)
    max_tension_N: np.ndarray = field(repr=False)
    min_tension_N: np.ndarray = field(repr=False)
    base_moment_Nm: np.ndarray = field(repr=False)
    family: np.ndarray = field(repr=False)
    sample: np.ndarray = field(repr=False)
    samples: int
    rejected: dict
    tension_min_N: float = 0.0
    tension_max_N: float | None = None
    seed: int = 0
    seconds: float = 0.0

    def __len__(self) -> int:
        return int(self.points_m.shape[0])

    @property
    def held(self) -> int:
        """Number of samples held (points of the workspace)."""
        return len(self)

    # ------------------------------------------------------------------ summary
    @cached_property
    def extent_m(self) -> np.ndarray:
        """(3, 2) smallest and largest coordinate of the points along x, y, z [m] (NaN if none)."""
        if not len(self):
            return _frozen(np.full((3, 2), np.nan))
        return _frozen(np.stack([self.points_m.min(axis=0), self.points_m.max(axis=0)], axis=1))

    @cached_property
    def hull_volume_m3(self) -> float | None:
        """Volume of the points' convex hull [m^3] (None with fewer than 4 points).

        An upper estimate of the sampled set's volume: the hull fills the set's dents
        and holes.  A flat set (all points in a plane) has volume 0.
        """
        if len(self) < 4:
            return None
        from scipy.spatial import ConvexHull, QhullError

        try:
            return float(ConvexHull(self.points_m).volume)
        except QhullError:  # degenerate: coplanar or collinear points
            return 0.0

    @cached_property
    def base_moment_envelope_Nm(self) -> np.ndarray:
        """(3, 2) smallest and largest static base moment along x, y, z [N m] (NaN if none)."""
        if not len(self):
            return _frozen(np.full((3, 2), np.nan))
        m = self.base_moment_Nm
        return _frozen(np.stack([m.min(axis=0), m.max(axis=0)], axis=1))

    def to_dict(self, *, include_points: bool = False) -> dict:
        """JSON-ready summary (mm, mm^3, N, N m): what ``summary.json`` holds.

        Parameters
        ----------
        include_points : bool
            Also list every point [mm] and its maximum tension [N].

        Returns
        -------
        dict
        """
        axes = ("x", "y", "z")

        def pair(v, scale):
            return [_number(v[0] * scale), _number(v[1] * scale)]

        volume = self.hull_volume_m3
        out = {
            "design": self.design.name,
            "kind": self.kind,
            "samples": int(self.samples),
            "held": self.held,
            "rejected": {k: int(self.rejected.get(k, 0)) for k in REJECTION_REASONS},
            "tension_min_N": float(self.tension_min_N),
            "tension_max_N": None if self.tension_max_N is None else float(self.tension_max_N),
            "seed": int(self.seed),
            "sampling": {
                "families": {f: int(np.sum(self.family == f)) for f in ("bend", "joint")},
                "line_steps": LINE_STEPS,
                "offset_fraction": OFFSET_FRACTION,
                "pretension_fraction": PRETENSION_FRACTION,
            },
            "extent_mm": {a: pair(self.extent_m[i], 1e3) for i, a in enumerate(axes)},
            "hull_volume_mm3": None if volume is None else volume * 1e9,
            "base_moment_envelope_Nm": {
                a: pair(self.base_moment_envelope_Nm[i], 1.0) for i, a in enumerate(axes)
            },
            "max_tension_N": _number(self.max_tension_N.max()) if len(self) else None,
            "tail_weight_N": float(self.design.total_mass_kg * self.design.gravity_m_s2),
            "seconds": float(self.seconds),
        }
        if include_points:
            out["points_mm"] = (self.points_m * 1e3).tolist()
            out["max_tension_per_point_N"] = self.max_tension_N.tolist()
        return out

    def to_json(self, path: str | os.PathLike | None = None, **kwargs) -> str:
        """JSON text of :meth:`to_dict` (``kwargs`` go to it); written atomically to ``path``."""
        text = json.dumps(self.to_dict(**kwargs), indent=2) + "\n"
        if path is not None:
            _write_text(path, text)
        return text

    def summary_text(self) -> str:
        """Summarize in a few lines for a human: counts, extent, hull volume, moment envelope."""
        d = self.to_dict()
        rejected = ", ".join(f"{k} {v}" for k, v in d["rejected"].items() if v) or "none"
        bounds = f"tension >= {self.tension_min_N:g} N" + (
            "" if self.tension_max_N is None else f", <= {self.tension_max_N:g} N"
        )
        lines = [
            f"{self.kind} workspace of {d['design'] or 'the tail'}: {d['held']} of "
            f"{d['samples']} samples held ({bounds}; seed {self.seed}, {self.seconds:.1f} s)",
            f"rejected: {rejected}",
        ]
        if self.held:
            for a, (lo, hi) in d["extent_mm"].items():
                lines.append(f"{a}: {lo:9.1f} .. {hi:8.1f} mm")
            volume = d["hull_volume_mm3"]
            if volume is not None:
                lines.append(
                    f"convex hull: {volume / 1e6:.2f} dm^3 (an overestimate of a non-convex set)"
                )
            for a, pair in d["base_moment_envelope_Nm"].items():
                lo, hi = (0.0 if abs(v) < 5e-4 else v for v in pair)  # no "-0.000"
                lines.append(f"base moment {a}: {lo:8.3f} .. {hi:7.3f} N m")
            lines.append(f"largest tension: {d['max_tension_N']:.2f} N")
        return "\n".join(lines)

    # ------------------------------------------------------------------ files
    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV of the held samples (mm, N, N m, deg); written atomically to ``path``.

        Columns: ``sample``, ``family``, the point ``{kind}_x_mm`` .. ``_z_mm``, the
        commands ``L_<cable>_mm``, ``max_tension_N``, ``min_tension_N``, every tension
        ``T_<cable>_N``, ``base_moment_x_Nm`` .. ``_z_Nm`` and the joint angles
        ``beta_<i>_deg``, ``gamma_<i>_deg``.
        """
        names = self.design.cable_names
        n_sub = self.design.n_subsegments
        header = ["sample", "family"]
        header += [f"{self.kind}_{a}_mm" for a in "xyz"]
        header += [f"L_{n}_mm" for n in names] + ["max_tension_N", "min_tension_N"]
        header += [f"T_{n}_N" for n in names] + [f"base_moment_{a}_Nm" for a in "xyz"]
        header += [f"{b}_{i + 1}_deg" for i in range(n_sub) for b in ("beta", "gamma")]
        columns = np.concatenate(
            [
                self.points_m * 1e3,
                self.commanded_lengths_m * 1e3,
                self.max_tension_N[:, None],
                self.min_tension_N[:, None],
                self.tensions_N,
                self.base_moment_Nm,
                np.degrees(self.q),
            ],
            axis=1,
        )
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(header)
        for k, fam, values in zip(
            self.sample.tolist(), self.family.tolist(), columns.tolist(), strict=True
        ):
            writer.writerow([k, fam, *values])
        text = buf.getvalue()
        if path is not None:
            _write_text(path, text)
        return text

    def write(self, out_dir: str | os.PathLike) -> list[Path]:
        """Write ``points.csv`` and ``summary.json`` into ``out_dir`` (created if needed).

        The figures are drawn by :func:`serpentail.plotting.figure_workspace` (the
        ``serpentail workspace`` command writes both).

        Returns
        -------
        list of Path
            The files written.
        """
        out = Path(out_dir)
        paths = [out / POINTS_FILE, out / SUMMARY_FILE]
        self.to_csv(paths[0])
        self.to_json(paths[1])
        return paths


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _write_text(path: str | os.PathLike, text: str) -> None:
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(target, text)


def _check_arguments(kind, samples, tension_min_N, tension_max_N, seed) -> None:
    """One clear message for each bad argument of :func:`workspace`."""
    if kind not in KINDS:
        raise CommandError(f"kind = {kind!r}: must be one of {', '.join(KINDS)}")
    for name, value in (("samples", samples), ("seed", seed)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
            raise CommandError(f"{name} = {value!r}: need an integer")
    if samples < 1:
        raise CommandError(f"samples = {samples}: need an integer >= 1 (commands tried)")
    if seed < 0:
        raise CommandError(f"seed = {seed}: need an integer >= 0")
    if not (isinstance(tension_min_N, (int, float)) and math.isfinite(tension_min_N)):
        raise CommandError(f"tension_min_N = {tension_min_N!r}: need a finite tension >= 0 N")
    if tension_min_N < 0:
        raise CommandError(f"tension_min_N = {tension_min_N:g} N: need a tension >= 0 N")
    if tension_max_N is not None:
        if not (isinstance(tension_max_N, (int, float)) and math.isfinite(tension_max_N)):
            raise CommandError(
                f"tension_max_N = {tension_max_N!r}: need a finite tension in N, or None"
            )
        if tension_max_N <= tension_min_N:
            raise CommandError(
                f"tension_max_N = {tension_max_N:g} N: must exceed tension_min_N = "
                f"{tension_min_N:g} N"
            )


def _canonical(design: TailDesign, eq: StaticEquilibrium) -> StaticEquilibrium:
    """For a mirror-symmetric command, the answer on the side of the documented rule.

    :func:`serpentail.statics.symmetry.canonical_configuration`; the mirror image is
    solved again from the mirrored configuration, so it is certified like any result.
    """
    if not eq.success or not command_mirrors(design, eq.commanded_lengths_m):
        return eq
    q, flipped = canonical_configuration(design, eq.commanded_lengths_m, eq.q)
    if not flipped:
        return eq
    return solve_statics(design, eq.commanded_lengths_m, q)


def _rejection(eq: StaticEquilibrium, tension_min_N: float, tension_max_N) -> str | None:
    """Why ``eq`` is not held (a key of :data:`REJECTION_REASONS`), or None."""
    if not (eq.success and eq.stable):
        return eq.status if eq.status in REJECTION_REASONS else "not_converged"
    tensions = eq.tensions_N
    if tension_min_N > 0 and not np.all(eq.taut):
        return "below_min_tension"
    if np.min(tensions) < tension_min_N - TENSION_BOUND_TOL_N:
        return "below_min_tension"
    if tension_max_N is not None and np.max(tensions) > tension_max_N + TENSION_BOUND_TOL_N:
        return "above_max_tension"
    return None


def _solve_cold(design: TailDesign, lengths_m: np.ndarray, q_start: np.ndarray):
    """Solve from the solver's own start (the uniform bend), else from ``q_start``."""
    eq = solve_statics(design, lengths_m)
    return eq if eq.success else solve_statics(design, lengths_m, q_start)


def _solve_from(design: TailDesign, lengths_m: np.ndarray, q_start: np.ndarray):
    """Solve one command that starts a line or that the warm start did not finish.

    From the solver's own start (the uniform bend that best meets the command), and, if
    that fails, from the sampled configuration ``q_start``.  When ``q_start`` does not
    meet the command (a shortened "joint" command), the command it does meet (every
    shortened cable at its path length) is solved first, and the command itself reached
    from that equilibrium by a short continuation (:data:`SHORTENING_STEPS` steps in one
    compiled call): the shortened command is never searched for from far away.
    """
    paths = cable_lengths(design, q_start)
    if np.all(paths <= lengths_m):
        return _solve_cold(design, lengths_m, q_start)
    met_lengths = np.maximum(paths, lengths_m)
    met = _solve_cold(design, met_lengths, q_start)
    if not met.success:
        return _solve_cold(design, lengths_m, q_start)
    s = np.linspace(0.0, 1.0, SHORTENING_STEPS + 1)[1:, None]
    path = met_lengths + s * (lengths_m - met_lengths)
    steps = warm_batch([design] * SHORTENING_STEPS, path, 0, met, None)
    if len(steps) == SHORTENING_STEPS:
        return steps[-1]
    return solve_statics(design, lengths_m, steps[-1] if steps else met)


def solve_line(design: TailDesign, lengths_m: np.ndarray, q_start: np.ndarray) -> list:
    """Solve one line of commands by continuation, as :func:`serpentail.sweep` does.

    Consecutive commands are solved in one batched compiled call, each warm-started from
    the last (``serpentail.sweep``'s batched path).  A command that the warm start does
    not finish, and the first of the line, is solved by :func:`serpentail.solve_statics`
    as :func:`_solve_from` says, with the sampled configuration ``q_start`` as a second
    start.

    Parameters
    ----------
    design : TailDesign
    lengths_m : ndarray, shape (S, C)
        Commanded cable lengths [m].
    q_start : ndarray, shape (S, 2N)
        The sampled configuration of each command [rad].

    Returns
    -------
    list of StaticEquilibrium (S,)
    """
    designs = [design] * len(lengths_m)
    results: list[StaticEquilibrium] = []
    previous = None
    k = 0
    while k < len(lengths_m):
        if previous is not None:
            batch = warm_batch(designs, lengths_m, k, previous, None)
            results.extend(batch)
            k += len(batch)
            if batch:
                previous = batch[-1]
                continue
        eq = _solve_from(design, lengths_m[k], q_start[k])
        results.append(eq)
        previous = eq if eq.success else None
        k += 1
    return results


def workspace(
    design: TailDesign,
    *,
    kind: str = "tip",
    samples: int = 10_000,
    tension_min_N: float = 0.0,
    tension_max_N: float | None = None,
    seed: int = 0,
    progress: bool | None = None,
) -> WorkspaceResult:
    """Sample the tip (or COM) positions the tail holds in stable equilibrium.

    Parameters
    ----------
    design : TailDesign
    kind : {"tip", "com"}
        The point of each equilibrium: the tip (center of the last disk) or the COM.
    samples : int
        Cable commands tried (:mod:`serpentail.inverse.sampling`), >= 1.
    tension_min_N : float
        Every cable of a held equilibrium carries at least this tension [N]; above 0,
        no cable of a held equilibrium is slack.
    tension_max_N : float, optional
        And at most this tension [N] (default: no upper bound).
    seed : int
        Seed of the sampling (same seed, same commands on every machine), >= 0.
    progress : bool, optional
        Show a progress bar on stderr; by default for 200 samples or more on a terminal.

    Returns
    -------
    WorkspaceResult
        The held samples: certified, stable, within the tension bounds.

    Raises
    ------
    CommandError
        For a bad argument (one message naming it, its value and what is allowed).

    Examples
    --------
    >>> import serpentail as st
    >>> ws = st.workspace(st.TailDesign.paper(), samples=64)
    >>> ws.samples, ws.held == 64 - sum(ws.rejected.values()), ws.points_m.shape[1]
    (64, True, 3)
    """
    _check_arguments(kind, samples, tension_min_N, tension_max_N, seed)
    tension_min_N = float(tension_min_N)
    tension_max_N = None if tension_max_N is None else float(tension_max_N)
    t0 = time.perf_counter()
    plan = sample_plan(design, int(samples), int(seed))
    bar = Progress(int(samples), f"workspace ({kind})", progress, min_total=PROGRESS_MIN_SAMPLES)
    held: list[tuple[int, StaticEquilibrium]] = []
    rejected: Counter = Counter()
    for line in plan.lines():
        results = solve_line(design, plan.lengths_m[line], plan.q_start[line])
        for k, eq in zip(range(line.start, line.stop), results, strict=True):
            eq = _canonical(design, eq)
            reason = _rejection(eq, tension_min_N, tension_max_N)
            if reason is None:
                held.append((k, eq))
            else:
                rejected[reason] += 1
        bar.update(line.stop)
    return _result(design, kind, plan, held, rejected, tension_min_N, tension_max_N, seed, t0)


def _result(design, kind, plan, held, rejected, tension_min_N, tension_max_N, seed, t0):
    """Stack the held equilibria into a :class:`WorkspaceResult`."""
    n_joints, n_cables = design.n_joints, design.n_cables

    def stack(get, width):
        if not held:
            return _frozen(np.zeros((0, width)))
        return _frozen(np.stack([np.asarray(get(eq), dtype=float) for _, eq in held]))

    tip = stack(lambda eq: eq.tip_position_m, 3)
    com = stack(lambda eq: eq.com_m, 3)
    tensions = stack(lambda eq: eq.tensions_N, n_cables)
    index = np.array([k for k, _ in held], dtype=np.int64)
    return WorkspaceResult(
        design=design,
        kind=kind,
        points_m=tip if kind == "tip" else com,
        tip_m=tip,
        com_m=com,
        commanded_lengths_m=stack(lambda eq: eq.commanded_lengths_m, n_cables),
        q=stack(lambda eq: eq.q, n_joints),
        tensions_N=tensions,
        max_tension_N=_frozen(tensions.max(axis=1) if held else np.zeros(0)),
        min_tension_N=_frozen(tensions.min(axis=1) if held else np.zeros(0)),
        base_moment_Nm=stack(lambda eq: eq.base_moment_Nm, 3),
        family=_frozen(plan.family[index]),
        sample=_frozen(index),
        samples=len(plan.line),
        rejected={k: int(rejected.get(k, 0)) for k in REJECTION_REASONS},
        tension_min_N=tension_min_N,
        tension_max_N=tension_max_N,
        seed=int(seed),
        seconds=time.perf_counter() - t0,
    )
