"""Sweeps: a sequence of statics solves by continuation, with CSV and JSON output.

A sweep is a list of steps, each a design and a cable command.  Step ``k`` is
warm-started from the result of step ``k - 1`` (its joint angles and active set); a step
whose warm start fails is solved again from its own uniform-bend guess, so continuation
only ever saves time, never changes which checks a result must pass.

Where a step is solved by :func:`serpentail.solve_statics` from a start that picks no side
of a mirror-symmetric command (a cold solve, or a warm start on the mirror plane: the
step where a symmetric pitchfork is crossed), the side is chosen by the mirror rule
(:func:`_mirror_ruled`, docs/model.md, "Mirror-symmetric answers"); later steps follow
that branch by continuation.

The paper's studies of its Section 5 are presets of this one mechanism
(:mod:`serpentail.studies`).
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from .design.tail import TailDesign
from .errors import CommandError
from .fileio import csv_text, write_atomic
from .kernels import Loads, blas_threads_for, kernel_params
from .kernels.sweep import warm_sweep_kernel
from .model.kinematics import split_angles
from .progress import Progress
from .statics.active_set import default_max_changes
from .statics.equilibrium import Residuals, StaticEquilibrium, Tolerances
from .statics.kkt import TENSION_RULES
from .statics.solver import solve_statics
from .statics.symmetry import (
    SYMMETRIC_COMMAND_TOL_M,
    SYMMETRIC_Q_TOL_RAD,
    canonical_configuration,
    design_mirrors,
    start_picks_no_side,
)

__all__ = ["SweepResult", "sweep", "METHODS", "PLANAR_TOL_DEG"]

#: Solvers a sweep can use: the exact statics, and the paper's own procedure (Sec. 4.2).
METHODS = ("exact", "paper")
#: A solution is reported as planar when every |gamma| is below this [deg].
PLANAR_TOL_DEG = 1e-6
#: A re-solve from the mirror image of a step's answer must end within this of that
#: image (max-norm) [rad] to replace it (the solver's accuracy is ~1e-10 rad).
MIRROR_RESOLVE_TOL_RAD = 1e-6
#: The load fields of a result, in the order of :class:`serpentail.kernels.Loads`.
_LOAD_FIELDS = Loads._fields
#: Sweeps with at least this many steps show a progress bar (on a terminal).
PROGRESS_MIN_STEPS = 20


@dataclass(frozen=True)
class SweepResult:
    """Results of a sweep, one entry per step (SI units inside).

    Attributes
    ----------
    parameter_name : str
        What varies along the sweep, e.g. ``"beta_kinematic"``.
    parameter_unit : str
        Unit of ``values`` as a human reads it, e.g. ``"deg"``, ``"N/m"``, ``"g"``.
    values : ndarray (S,)
        The swept parameter at each step, in ``parameter_unit``.
    results : tuple of StaticEquilibrium (S,)
    method : str
        ``"exact"`` or ``"paper"``.
    kinematic_q : ndarray (S, 2N) or None
        Joint angles of the kinematic (uniform-bend) model for each command [rad], when
        the sweep was built from uniform-bend commands.
    warm_started : ndarray (S,) of bool
        Whether the step's returned result came from the warm start.
    seconds : float
        Wall time of the whole sweep [s].
    """

    parameter_name: str
    parameter_unit: str
    values: np.ndarray
    results: tuple[StaticEquilibrium, ...] = field(repr=False)
    method: str = "exact"
    kinematic_q: np.ndarray | None = field(default=None, repr=False)
    warm_started: np.ndarray | None = field(default=None, repr=False)
    seconds: float = 0.0

    def __len__(self) -> int:
        return len(self.results)

    # ------------------------------------------------------------------ arrays
    # Each array is stacked from the per-step results once, on first use, and kept
    # (read-only), so that reading it per row keeps the output linear in the steps.
    @cached_property
    def q(self) -> np.ndarray:
        """(S, 2N) joint angles [rad]."""
        return _frozen(np.stack([r.q for r in self.results]))

    @cached_property
    def beta_deg(self) -> np.ndarray:
        """(S, N) beta angles [deg]."""
        return _frozen(np.degrees(split_angles(self.q)[0]))

    @cached_property
    def gamma_deg(self) -> np.ndarray:
        """(S, N) gamma angles [deg]."""
        return _frozen(np.degrees(split_angles(self.q)[1]))

    @cached_property
    def tensions_N(self) -> np.ndarray:
        """(S, C) cable tensions [N]."""
        return _frozen(np.stack([r.tensions_N for r in self.results]))

    @cached_property
    def success(self) -> np.ndarray:
        """(S,) bool: the step passed every equilibrium and complementarity check."""
        return _frozen(np.array([r.success for r in self.results]))

    @cached_property
    def stable(self) -> np.ndarray:
        """(S,) bool: positive reduced-Hessian margin."""
        return _frozen(np.array([r.stable for r in self.results]))

    @cached_property
    def planar(self) -> np.ndarray:
        """(S,) bool: every |gamma| below :data:`PLANAR_TOL_DEG`."""
        return _frozen(np.max(np.abs(self.gamma_deg), axis=1) <= PLANAR_TOL_DEG)

    def tension(self, cable: str) -> np.ndarray:
        """(S,) tension of the cable named e.g. ``"1-1"`` [N]."""
        names = self.results[0].design.cable_names
        if cable not in names:
            raise CommandError(f"cable {cable!r}: not a cable of this tail ({', '.join(names)})")
        return self.tensions_N[:, names.index(cable)]

    # ------------------------------------------------------------------ output
    def rows(self) -> list[dict]:
        """One flat dict per step: degrees, N, mm, N m (what the CSV holds).

        Built from the stacked arrays (``tolist`` once per column), so the cost is linear
        in the number of steps; every design of a sweep has the same cables and joints.
        """
        if not self.results:
            return []
        first = self.results[0].design
        unit = f"_{self.parameter_unit}" if self.parameter_unit else ""  # no "step_"
        key = f"{self.parameter_name}{unit}"
        n_sub = self.q.shape[1] // 2
        beta_keys = [f"beta_{i + 1}_deg" for i in range(n_sub)]
        gamma_keys = [f"gamma_{i + 1}_deg" for i in range(n_sub)]
        tension_keys = [f"T_{name}_N" for name in first.cable_names]
        joint_names = first.joint_names
        kin = None
        if self.kinematic_q is not None:
            kin = np.degrees(np.asarray(self.kinematic_q, dtype=float))
            kin_beta, kin_gamma = kin[:, 0::2].tolist(), kin[:, 1::2].tolist()
            kin_beta_keys = [f"kinematic_beta_{i + 1}_deg" for i in range(n_sub)]
            kin_gamma_keys = [f"kinematic_gamma_{i + 1}_deg" for i in range(n_sub)]
        values = np.asarray(self.values, dtype=float).tolist()
        planar = self.planar.tolist()
        betas, gammas = self.beta_deg.tolist(), self.gamma_deg.tolist()
        tensions = self.tensions_N.tolist()
        out = []
        for k, r in enumerate(self.results):
            row: dict = {key: values[k], "method": self.method}
            row["success"] = bool(r.success)
            row["stable"] = bool(r.stable)
            row["planar"] = planar[k]
            margin = r.stability_margin
            row["stability_margin_Nm_per_rad"] = float(margin) if math.isfinite(margin) else ""
            for bk, gk, b, g in zip(beta_keys, gamma_keys, betas[k], gammas[k], strict=True):
                row[bk] = b
                row[gk] = g
            row.update(zip(tension_keys, tensions[k], strict=True))
            stops = r.stop_sign.tolist()
            row["at_limit"] = " ".join(n for n, s in zip(joint_names, stops, strict=True) if s)
            if kin is not None:
                for bk, gk, b, g in zip(
                    kin_beta_keys, kin_gamma_keys, kin_beta[k], kin_gamma[k], strict=True
                ):
                    row[bk] = b
                    row[gk] = g
            tip_mm = (np.asarray(r.tip_position_m) * 1e3).tolist()
            row.update(zip(("tip_x_mm", "tip_y_mm", "tip_z_mm"), tip_mm, strict=True))
            moment = np.asarray(r.base_moment_Nm).tolist()
            row.update(
                zip(
                    ("base_moment_x_Nm", "base_moment_y_Nm", "base_moment_z_Nm"),
                    moment,
                    strict=True,
                )
            )
            row["energy_J"] = float(r.energy_J)
            row["equilibrium_residual_Nm"] = float(r.residuals.equilibrium_Nm)
            row["message"] = r.message
            out.append(row)
        return out

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text of :meth:`rows`; written to ``path`` (atomically) when given."""
        text = csv_text(self.rows())
        if path is not None:
            write_text_atomic(path, text)
        return text

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """JSON text: the sweep's description and each step's full ``to_dict()``.

        The description is indented; each step is one compact line of ``"steps"`` (the
        compact form is encoded in C, so long sweeps write in time linear in their steps).
        """
        head = {
            "parameter": {"name": self.parameter_name, "unit": self.parameter_unit},
            "method": self.method,
            "values": [float(v) for v in self.values],
            "seconds": self.seconds,
        }
        steps = ",\n    ".join(json.dumps(r.to_dict()) for r in self.results)
        text = json.dumps(head, indent=2)[: -len("\n}")]
        text += f',\n  "steps": [\n    {steps}\n  ]\n}}\n'
        if path is not None:
            write_text_atomic(path, text)
        return text


def _frozen(array: np.ndarray) -> np.ndarray:
    """Mark a cached array read-only, so that no caller changes it for the others."""
    array.setflags(write=False)
    return array


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically, creating its folder if needed."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(target, text)


def _warm_batch(design_list, lengths, start, previous, tolerances) -> list[StaticEquilibrium]:
    """Solve steps ``start, start + 1, ...`` that share one design in one compiled call.

    Each is warm-started from the last (:func:`serpentail.kernels.sweep.warm_sweep_kernel`).

    Returns the verified stable results of the leading steps; it stops at the first step
    that the warm Newton iteration cannot finish with a verified stable equilibrium (the
    caller solves that one with the full solver).
    """
    design = design_list[start]
    stop = start
    while stop < len(design_list) and design_list[stop] is design:
        stop += 1
    tol = tolerances or Tolerances()
    tols = tol.kernel_array()
    lcmds = np.ascontiguousarray(lengths[start:stop], dtype=float)
    with blas_threads_for(design.n_joints):
        done, steps = warm_sweep_kernel(
            np.ascontiguousarray(previous.q, dtype=float),
            np.asarray(previous.taut, dtype=np.bool_),
            np.asarray(previous.stop_sign, dtype=np.int64),
            lcmds,
            kernel_params(design),
            tols,
            default_max_changes(design.n_cables, design.n_joints),
        )
    return _batch_results(design, lcmds[:done], steps, done, tol)


def _batch_results(design, lcmds, steps, done: int, tol: Tolerances) -> list[StaticEquilibrium]:
    """Build the results of the first ``done`` steps of a warm sweep kernel's output.

    The fields of :func:`serpentail.statics.verification.equilibrium_from_check`, each
    step's arrays a row of the kernel's (fresh) arrays, the verdict re-read from the
    residuals against ``tol`` for the whole batch at once; the results up to the first
    step that is not a verified stable equilibrium (the kernel stops before one).
    """
    if done == 0:
        return []
    rows = slice(0, done)
    res = np.asarray(steps.residuals[rows], dtype=float)
    limits = [tol.equilibrium_Nm, tol.length_m, tol.length_m, tol.multiplier, tol.multiplier]
    passed = np.all(res <= np.array([*limits, tol.limit_rad]), axis=1).tolist()
    margins = steps.margin[rows].tolist()
    columns = zip(
        np.array(lcmds[rows], dtype=float),  # one copy: the caller's commands may change
        steps.q[rows],
        steps.lengths_m[rows],
        steps.tensions_N[rows],
        steps.taut[rows],
        steps.stop_sign[rows],
        steps.reactions_Nm[rows],
        steps.energy_J[rows].tolist(),
        res.tolist(),
        steps.nit[rows].tolist(),
        steps.rule[rows].tolist(),
        *(field[rows] for field in steps.loads),
        strict=True,
    )
    batch = []
    for k, (
        lcmd,
        q,
        lengths,
        tensions,
        taut,
        stops,
        reactions,
        energy,
        r,
        nit,
        rule,
        *loads,
    ) in enumerate(columns):
        checked = Residuals(*r)
        failures = [] if passed[k] else checked.failures(tol)
        result = StaticEquilibrium.from_fields(
            {
                "design": design,
                "q": q,
                "commanded_lengths_m": lcmd,
                "cable_lengths_m": lengths,
                "tensions_N": tensions,
                "taut": taut,
                "stop_sign": stops,
                "stop_reactions_Nm": reactions,
                "energy_J": energy,
                "stability_margin": margins[k],
                "stable": margins[k] > tol.stability,
                "residuals": checked,
                **dict(zip(_LOAD_FIELDS, loads, strict=True)),
                "nit": nit,
                "success": not failures,
                "message": "; ".join(failures) if failures else "converged (warm start)",
                "tension_rule": TENSION_RULES[rule],
                "method": "exact",
                "status": None,
                "hint": "",
                "infeasibility": None,
                "search": "local",
                "other_equilibria": (),
            }
        )
        if not (result.success and result.stable):  # the kernel's verdict, re-read
            break
        batch.append(result)
    return batch


def _mirror_ruled(design, lcmd, res: StaticEquilibrium, tolerances, method) -> StaticEquilibrium:
    """``res``, or its mirror image when the command is symmetric and the rule keeps that.

    The image is solved from the mirrored joint angles and replaces ``res`` only if it is
    a verified success as stable as ``res``, within :data:`MIRROR_RESOLVE_TOL_RAD` of the
    mirrored angles.
    """
    if not res.success:
        return res
    q_rule, flipped = canonical_configuration(design, lcmd, res.q)
    if not flipped:
        return res
    image = solve_statics(design, lcmd, q_rule, tolerances=tolerances, method=method)
    close = np.max(np.abs(image.q - q_rule)) <= MIRROR_RESOLVE_TOL_RAD
    return image if image.success and image.stable == res.stable and close else res


def _rule_at_forks(
    batch: list[StaticEquilibrium], lengths_m: np.ndarray, previous, tolerances
) -> list[StaticEquilibrium]:
    """Apply the mirror rule where a warm batch left a mirror plane.

    A step whose command and warm start are both mirror-symmetric but whose answer is
    not has crossed a symmetric pitchfork, and the compiled Newton iteration chose a
    side by round-off.  The batch is cut after the first such step, and that step is
    replaced by :func:`_mirror_ruled`.  ``lengths_m`` (>= len(batch), C): the batch's
    commands [m].  Vectorised over the batch: a batch without symmetric commands costs
    one comparison per mirror.
    """
    if not batch:
        return batch
    design = batch[0].design
    mirrors = design_mirrors(design)
    if not mirrors:
        return batch
    lcmds = lengths_m[: len(batch)]
    sym_cmd = {
        m.name: np.max(np.abs(lcmds[:, m.cable_permutation] - lcmds), axis=1)
        <= SYMMETRIC_COMMAND_TOL_M
        for m in mirrors
    }
    if not any(v.any() for v in sym_cmd.values()):
        return batch  # the common case: no symmetric command in the batch
    qs = np.stack([r.q for r in batch])
    starts = np.vstack([previous.q[None, :], qs[:-1]])
    fork = np.zeros(len(batch), dtype=bool)
    for m in mirrors:
        sym_start = np.max(np.abs(m.apply(starts) - starts), axis=1) <= SYMMETRIC_Q_TOL_RAD
        sym_q = np.max(np.abs(m.apply(qs) - qs), axis=1) <= SYMMETRIC_Q_TOL_RAD
        fork |= sym_cmd[m.name] & sym_start & ~sym_q
    if not fork.any():
        return batch
    j = int(np.argmax(fork))
    ruled = _mirror_ruled(design, lcmds[j], batch[j], tolerances, "exact")
    return [*batch[:j], ruled]


def _steps(designs, lengths_m, values) -> tuple[list[TailDesign], np.ndarray, np.ndarray]:
    """Check and broadcast the arguments of :func:`sweep` to one entry per step.

    Returns
    -------
    design_list : list of TailDesign (S,)
    lengths : ndarray (S, C)
        Commanded cable lengths of every step [m].
    values : ndarray (S,)
        The swept parameter (0, 1, 2, ... by default).
    """
    lengths = np.asarray(lengths_m, dtype=float)
    if isinstance(designs, TailDesign):
        n_steps = 1 if lengths.ndim == 1 else lengths.shape[0]
        design_list = [designs] * n_steps
    else:
        design_list = list(designs)
        n_steps = len(design_list)
    if n_steps == 0:
        raise CommandError("sweep: no steps (empty list of designs or commands)")
    if lengths.ndim == 1:
        lengths = np.broadcast_to(lengths, (n_steps, lengths.shape[0]))
    if lengths.ndim != 2 or lengths.shape[0] != n_steps:
        raise CommandError(
            f"lengths_m: need shape (C,) or ({n_steps}, C) for {n_steps} steps, "
            f"got {np.shape(lengths_m)}"
        )
    shape0 = (design_list[0].n_joints, design_list[0].n_cables)
    for k, d in enumerate(design_list):
        if (d.n_joints, d.n_cables) != shape0:
            raise CommandError(
                f"designs[{k}]: every design of a sweep needs {shape0[0]} joints and "
                f"{shape0[1]} cables, got {d.n_joints} and {d.n_cables}"
            )
    vals = np.arange(n_steps, dtype=float) if values is None else np.asarray(values, float)
    if vals.shape != (n_steps,):
        raise CommandError(f"values: need {n_steps} values, got shape {vals.shape}")
    return design_list, lengths, vals


def sweep(
    designs: TailDesign | Sequence[TailDesign],
    lengths_m,
    *,
    values=None,
    parameter_name: str = "step",
    parameter_unit: str = "",
    kinematic_q=None,
    method: str = "exact",
    continuation: bool = True,
    tolerances: Tolerances | None = None,
    progress: bool | None = None,
) -> SweepResult:
    """Solve a sequence of statics problems, each warm-started from the previous one.

    Parameters
    ----------
    designs : TailDesign or sequence of TailDesign (S,)
        One design for every step, or one per step (a design sweep).  All designs of a
        sweep must have the same number of joints and cables.
    lengths_m : array_like (C,) or (S, C)
        Commanded cable lengths [m]: one command for every step, or one per step.
    values : array_like (S,), optional
        The swept parameter for reports and CSV columns (default: 0, 1, 2, ...).
    parameter_name, parameter_unit : str
        Its name and unit, e.g. ``"beta_kinematic"``, ``"deg"``.
    kinematic_q : array_like (S, 2N), optional
        Kinematic-model joint angles of each command, kept for plots and CSVs [rad].
    method : {"exact", "paper"}
        The exact statics (:func:`serpentail.solve_statics`) or the paper's procedure
        (:func:`serpentail.statics.paper_method.solve_statics_paper`).
    continuation : bool
        Warm-start each step from the previous result (default).  A failed warm start
        is retried from the step's own initial guess.
    tolerances : Tolerances, optional
    progress : bool, optional
        Show a progress bar on stderr; by default only for long sweeps on a terminal.

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> import numpy as np, serpentail as st
    >>> d = st.TailDesign.paper()
    >>> betas = np.arange(0.0, 31.0, 10.0)
    >>> cmds = [st.cable_lengths(d, st.uniform_bend(d, [b, b], [0, 0])) for b in betas]
    >>> res = st.sweep(d, cmds, values=betas, parameter_name="beta", parameter_unit="deg")
    >>> bool(res.success.all()), res.tension("1-1").round(1).tolist()
    (True, [14.4, 16.7, 15.1, 12.0])
    """
    if method not in METHODS:  # before any step is solved
        raise CommandError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    design_list, lengths, vals = _steps(designs, lengths_m, values)
    n_steps = len(design_list)
    kin = None if kinematic_q is None else np.asarray(kinematic_q, dtype=float)

    bar = Progress(n_steps, f"sweep {parameter_name}", progress, min_total=PROGRESS_MIN_STEPS)
    t0 = time.perf_counter()
    results: list[StaticEquilibrium] = []
    warm_used = np.zeros(n_steps, dtype=bool)
    previous = None
    k = 0
    while k < n_steps:
        d, lc = design_list[k], lengths[k]
        if continuation and previous is not None and previous.success:
            if method == "exact":  # the batched compiled path, as far as it verifies
                batch = _warm_batch(design_list, lengths, k, previous, tolerances)
                batch = _rule_at_forks(batch, lengths[k:], previous, tolerances)
                results.extend(batch)
                warm_used[k : k + len(batch)] = True
                k += len(batch)
                if batch:
                    previous = batch[-1]
                    bar.update(k)
                    continue
            res = solve_statics(d, lc, previous, tolerances=tolerances, method=method)
            warm_used[k] = res.success
            if not res.success:
                res = None
            elif start_picks_no_side(d, lc, previous.q):
                res = _mirror_ruled(d, lc, res, tolerances, method)
        else:
            res = None
        if res is None:
            res = solve_statics(d, lc, tolerances=tolerances, method=method)
            res = _mirror_ruled(d, lc, res, tolerances, method)
        results.append(res)
        previous = res
        k += 1
        bar.update(k)
    return SweepResult(
        parameter_name=parameter_name,
        parameter_unit=parameter_unit,
        values=vals,
        results=tuple(results),
        method=method,
        kinematic_q=kin,
        warm_started=warm_used,
        seconds=time.perf_counter() - t0,
    )
