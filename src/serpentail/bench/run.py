"""Speed and agreement of serpentail's statics against a naive baseline and MuJoCo.

One run of :func:`run_benchmark` (the ``serpentail bench`` command) measures, side by side
on the same cases and in the same process:

1. **serpentail cold**: :func:`serpentail.solve_statics` from its default start on every
   step of the paper's Section 5 studies (:data:`serpentail.studies.STUDY_NAMES`), and on
   the paper's baseline command (straight tail) on its own;
2. **serpentail warm**: the parallel bending sweep 0 -> 30 deg in 0.1 deg steps, once
   through :func:`serpentail.sweep` and once as a plain loop
   ``eq = solve_statics(d, L_k, initial=eq)``;
3. **SLSQP-FD**: a naive baseline, :func:`scipy.optimize.minimize` (SLSQP) on the same
   energy and cable constraints, with finite-difference gradients
   (:func:`solve_slsqp_fd`);
4. **MuJoCo**: :func:`serpentail.mujoco.settle` (skipped when MuJoCo is not installed);
5. **scaling**: cold solves of a bent and of the straight command on the paper's tail
   refined to 2 x 3 ... 2 x 48 subsegments (the same physical tail, discretized more
   finely: :func:`scaling_design`), and the exponent ``p`` of ``time ~ n_joints^p``
   (:func:`fit_exponent`);
6. **agreement**: the largest angle and tension differences between the methods, case by
   case, wherever both succeeded (:func:`agreement`).

With ``--profile``, also a cProfile of cold solves (:func:`profile_cold_solves`) and the
time of each compiled kernel called on its own (:func:`kernel_breakdown`), which cProfile
cannot see inside.  With ``busy = N`` (``--busy N``), N busy-loop helper processes
(:class:`BusyLoops`) load the CPU during the scaling section only: the scaling under CPU
contention; solves of more than 40 joints run with BLAS limited to one thread
(:func:`serpentail.kernels.blas_threads_for`), whose cost :func:`blas_limit_overhead`
measures.

:func:`format_report` turns the report (a JSON-ready ``dict``) into the tables that the
command prints.  Nothing here asserts a time: the numbers are measured, never expected.
"""

from __future__ import annotations

import contextlib
import cProfile
import gc
import importlib
import io
import math
import os
import platform
import pstats
import subprocess
import sys
import textwrap
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from .._version import __version__
from ..design.tail import TailDesign
from ..errors import CommandError
from ..kernels.linalg import LAPACK_MIN_SIZE
from ..model.cables import cable_lengths, check_cable_lengths, straight_cable_lengths
from ..model.kinematic_model import solve_kinematic, uniform_bend
from ..model.potential import potential_energy
from ..statics.evaluation import evaluate
from ..statics.kkt import constraint_normals, multipliers, reduced_hessian_margin
from ..statics.solver import solve_statics
from ..studies import STUDY_NAMES, Study, bend_study, paper_study
from ..sweep import sweep

__all__ = [
    "BenchConfig",
    "Case",
    "Timings",
    "BaselineResult",
    "Raised",
    "BusyLoops",
    "MUJOCO_SKIP_MESSAGE",
    "MAX_BUSY",
    "section5_cases",
    "baseline_case",
    "fine_parallel_study",
    "scaling_design",
    "scaling_case",
    "scaling_cases",
    "uniform_bend_guess",
    "time_cases",
    "summarize",
    "solve_slsqp_fd",
    "mujoco_missing",
    "agreement",
    "mirror_cables",
    "fit_exponent",
    "blas_limit_overhead",
    "machine_info",
    "profile_cold_solves",
    "kernel_breakdown",
    "python_share",
    "run_benchmark",
    "format_report",
]

#: The line printed instead of the MuJoCo results when MuJoCo cannot be imported.
MUJOCO_SKIP_MESSAGE = "MuJoCo: skipped (mujoco not installed; pip install 'serpentail[mujoco]')"
#: Subsegments per segment of the scaling tails (two segments each; 3 is the paper's tail).
SCALING_SUBSEGMENTS = (3, 6, 12, 24, 48)
#: Per-segment bend of the scaling's bent command [deg]: the total bend of segment 1 and 2
#: in beta, then in gamma, spread evenly over the segment's joints (10 / -10 deg in beta,
#: 5 / 3 deg in gamma per joint at three subsegments, the paper's tail).
SCALING_SEGMENT_BEND_DEG = ((30.0, -30.0), (15.0, 9.0))
#: The scaling's commands: the bent one above, and the straight tail's cable lengths.
SCALING_COMMANDS = ("bent", "straight")
#: Fields of :class:`TailDesign` that :func:`scaling_design` scales with the subsegment
#: length (lengths along the tail, masses per subsegment, the joint range).
SCALING_SCALED_FIELDS = (
    "disk_to_joint_m",
    "joint_to_disk_m",
    "spring_joint_offset_m",
    "spring_disk_offset_m",
    "spring_rest_length_m",
    "disk_com_offset_m",
    "tip_com_offset_m",
    "disk_mass_kg",
    "tip_disk_mass_kg",
    "joint_center_mass_kg",
    "joint_limit_rad",
)
#: Why the scaling refines the paper's tail instead of growing it (printed and in JSON).
SCALING_WHY = (
    "Why refine rather than grow: this is the same physical tail (480 mm, the paper's "
    "masses, each segment's spring compliance and bending range; only the geometric "
    "stiffness of the springs' pre-stretch fades with n) discretized more finely, "
    "the cost-versus-joints question of a researcher refining the model; adding "
    "subsegments of the paper's 80 mm geometry instead makes a 2 x 48 x 80 mm = 7.7 m tail "
    "that hangs down under its own weight with its base joints on their stops, a different "
    "and degenerate problem"
)
#: A cable is active at the SLSQP-FD end point within this of its command [m]; a joint is
#: on a stop within this of its limit [rad].
BASELINE_ACTIVE_TOL = 1e-6
#: Multiplier above which a constraint counts as strongly active in the SLSQP-FD end
#: point's stability test [N or N m] (as :class:`serpentail.Tolerances`).
BASELINE_STRONG_MULTIPLIER = 1e-8
#: Reduced-Hessian margin above which the SLSQP-FD end point is a minimum [N m/rad^2].
BASELINE_STABILITY = 1e-9
#: Most busy-loop helper processes ``--busy`` starts.
MAX_BUSY = 64
#: The busy-loop helper of :class:`BusyLoops`: says it is running, then spins; it checks
#: every few milliseconds that the process that started it is still its parent and exits
#: by itself when it is not (so no helper keeps a core busy after a killed benchmark).
BUSY_LOOP = (
    "import os, sys\n"
    "parent = os.getppid()\n"
    "sys.stdout.write('spinning\\n')\n"
    "sys.stdout.flush()\n"
    "while os.getppid() == parent:\n"
    "    for _ in range(100000):\n"
    "        pass\n"
)
#: The quick run's Section 5 cases: (study, step index).
QUICK_CASES = (("parallel", 0), ("parallel", 3), ("antagonistic", 3))


@dataclass(frozen=True)
class BenchConfig:
    """What :func:`run_benchmark` measures, and how often.

    Attributes
    ----------
    repeats : int
        Timed repeats of every cold case and every scaling size (``R``).
    quick : bool
        A smoke run: three cases, one repeat, scaling 2 x 3 and 2 x 6 only, the sweep
        0 -> 2 deg (see :meth:`quick_config`).
    mujoco, baseline : bool
        Run MuJoCo settling / the SLSQP-FD baseline.
    scaling_subsegments : tuple of int
        Subsegments per segment of the scaling tails.
    baseline_scaling_max : int
        Largest subsegment count at which the (slow) SLSQP-FD baseline joins the scaling.
    sweep_to_deg, sweep_step_deg : float
        The warm sweep: parallel bending from 0 to ``sweep_to_deg`` in steps of
        ``sweep_step_deg`` [deg].
    baseline_repeats, mujoco_repeats : int
        Timed repeats per case of the SLSQP-FD baseline and of MuJoCo.
    time_budget_s : float
        A scaling size, or the warm sweep, is repeated at most ``repeats`` times and stops
        early once it has used this much time (at least one run) [s].
    fresh_process : bool
        Also time ``import serpentail`` and the first solve in a new Python process.
    profile : bool
        Also profile ``profile_solves`` cold and as many warm solves with cProfile, and
        time every compiled kernel on its own (:func:`profile_report`).
    profile_solves : int
    raise_errors : bool
        Let an exception of a method propagate (``--debug``) instead of counting it as
        that case's failure.
    busy : int
        Busy-loop helper processes (:class:`BusyLoops`) that load the CPU during the
        scaling section only (``--busy N``): the scaling under CPU contention.
    """

    repeats: int = 5
    quick: bool = False
    mujoco: bool = True
    baseline: bool = True
    scaling_subsegments: tuple[int, ...] = SCALING_SUBSEGMENTS
    baseline_scaling_max: int = 6
    sweep_to_deg: float = 30.0
    sweep_step_deg: float = 0.1
    baseline_repeats: int = 1
    mujoco_repeats: int = 2
    time_budget_s: float = 10.0
    fresh_process: bool = True
    profile: bool = False
    profile_solves: int = 200
    raise_errors: bool = False
    busy: int = 0

    def __post_init__(self) -> None:
        for key in ("repeats", "baseline_repeats", "mujoco_repeats", "profile_solves"):
            value = getattr(self, key)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise CommandError(f"{key} = {value!r}: need an integer >= 1")
        busy = self.busy
        if (
            not isinstance(busy, (int, np.integer))
            or isinstance(busy, bool)
            or not 0 <= busy <= MAX_BUSY
        ):
            raise CommandError(f"busy = {busy!r}: need an integer from 0 to {MAX_BUSY}")
        if not self.scaling_subsegments or min(self.scaling_subsegments) < 1:
            raise CommandError(
                f"scaling_subsegments = {self.scaling_subsegments!r}: need integers >= 1"
            )
        if not (self.sweep_step_deg > 0 and self.sweep_to_deg >= self.sweep_step_deg):
            raise CommandError(
                f"sweep 0 -> {self.sweep_to_deg:g} deg in {self.sweep_step_deg:g} deg steps: "
                f"need a step > 0 and at most the range"
            )

    @classmethod
    def quick_config(cls, **changes) -> BenchConfig:
        """The smoke run: 3 cases, R = 1, scaling 2 x 3 and 2 x 6, sweep 0 -> 2 deg."""
        base = cls(
            repeats=1,
            quick=True,
            scaling_subsegments=(3, 6),
            sweep_to_deg=2.0,
            baseline_repeats=1,
            mujoco_repeats=1,
            time_budget_s=2.0,
            profile_solves=10,
        )
        return replace(base, **changes)


@dataclass(frozen=True)
class Case:
    """One statics problem: a design and its commanded cable lengths.

    Attributes
    ----------
    name : str
        The study and its parameter, e.g. ``"parallel 15 deg"``, ``"mass-tip 25 g"``.
    design : TailDesign
    lengths_m : ndarray (C,)
        Commanded cable lengths [m].
    """

    name: str
    design: TailDesign = field(repr=False)
    lengths_m: np.ndarray = field(repr=False)


# ---------------------------------------------------------------------------- cases
def _study_cases(study: Study, steps: Sequence[int] | None = None) -> list[Case]:
    unit = f" {study.parameter_unit}" if study.parameter_unit else ""
    picked = range(len(study.values)) if steps is None else steps
    return [
        Case(
            f"{study.name} {study.values[k]:g}{unit}",
            study.designs[k],
            np.array(study.lengths_m[k], dtype=float),
        )
        for k in picked
    ]


def section5_cases(quick: bool = False) -> list[Case]:
    """Every step of the paper's Section 5 studies, on the paper's tail.

    Parameters
    ----------
    quick : bool
        Only the three steps of :data:`QUICK_CASES`.

    Returns
    -------
    list of Case
        34 cases (six of them the baseline command on the paper's tail, once per study),
        in the order of :data:`serpentail.studies.STUDY_NAMES`.
    """
    if quick:
        cases = []
        for name, k in QUICK_CASES:
            cases += _study_cases(paper_study(name), [k])
        return cases
    return [case for name in STUDY_NAMES for case in _study_cases(paper_study(name))]


def baseline_case() -> Case:
    """The paper's baseline: :meth:`TailDesign.paper`, cables at their straight lengths."""
    design = TailDesign.paper()
    return Case("paper baseline (straight)", design, straight_cable_lengths(design))


def fine_parallel_study(to_deg: float = 30.0, step_deg: float = 0.1) -> Study:
    """The "parallel" study with finer steps: every beta joint 0 -> ``to_deg`` [deg].

    Built like :func:`serpentail.studies.paper_study` ``("parallel")`` (uniform-bend
    commands of :func:`serpentail.studies.bend_study`), with ``round(to_deg / step_deg)
    + 1`` steps, both ends included.
    """
    design = TailDesign.paper()
    n = int(round(to_deg / step_deg)) + 1
    b = np.linspace(0.0, to_deg, n)
    return bend_study(
        design,
        np.stack([b] * design.n_segments, axis=1),
        name="sweep",
        title=f"Parallel bending 0 -> {to_deg:g} deg in {step_deg:g} deg steps",
    )


def scaling_design(subsegments: int) -> TailDesign:
    """The paper's tail refined to ``subsegments`` subsegments in each of its two segments.

    The same physical tail, discretized more finely: with ``f = 3 / subsegments`` (1 for
    the paper's three subsegments), every field of :data:`SCALING_SCALED_FIELDS` (the
    subsegment's lengths and spring anchors, the disk and joint-center masses, the tip
    disk's mass and COM offset, the joint limit) is multiplied by ``f`` and each segment's
    spring stiffness is divided by ``f``; the hole and spring radii, the cables and gravity
    are the paper's.  So the tail stays 480 mm long with (nearly) the paper's mass (the
    joint centers' total is the same; the disks' total grows by ``(1 - f)`` times the
    difference between a whole disk and the lighter tip disk, 3 % of the tail's mass at
    ``n = 48``, as more whole disks stand in for part of the tip disk), and each
    segment's bending range (the sum of its joint limits) and the elastic part of its
    bending compliance (the sum over its joints of ``1 / (k (dL_sp/dq)^2)``, the spring
    moment arm being the unscaled spring radius) stay the same.  The geometric stiffness of
    the springs' pre-stretch (``F dL_sp^2/dq^2``: the paper's springs pull about 30 N at
    the straight tail, and ``d2L/dq2`` scales with ``f``) does not: it is about 44 % of a
    joint's stiffness at the straight pose of the paper's tail and fades as ``n`` grows, so
    the refined tail is somewhat softer (docs/performance.md).
    """
    paper = TailDesign.paper()
    f = 3.0 / subsegments
    design = paper.replace(
        **{key: getattr(paper, key) * f for key in SCALING_SCALED_FIELDS},
        name=f"paper, refined to 2 x {subsegments} subsegments",
    )
    for j, seg in enumerate(paper.segments):
        design = design.replace_segment(
            j, subsegments=subsegments, spring_stiffness_N_per_m=seg.spring_stiffness_N_per_m / f
        )
    return design


def scaling_case(subsegments: int, command: str = "bent", design: TailDesign | None = None) -> Case:
    """A scaling command on :func:`scaling_design`.

    ``"bent"``: a uniform bend of each segment with the segment totals of
    :data:`SCALING_SEGMENT_BEND_DEG` (beta +30 / -30 deg, gamma +15 / +9 deg), spread
    evenly over the segment's joints, as the cable lengths of that configuration
    (:func:`serpentail.cable_lengths`).  ``"straight"``: the straight tail's cable
    lengths (the paper's baseline command).  ``design``: :func:`scaling_design`
    ``(subsegments)`` when given (it is built otherwise).
    """
    design = scaling_design(subsegments) if design is None else design
    if command == "straight":
        lengths = straight_cable_lengths(design)
    elif command == "bent":
        (b1, b2), (g1, g2) = SCALING_SEGMENT_BEND_DEG
        n = subsegments
        q = uniform_bend(design, [b1 / n, b2 / n], [g1 / n, g2 / n])
        lengths = cable_lengths(design, q)
    else:
        raise CommandError(f"scaling command {command!r}: must be one of {SCALING_COMMANDS}")
    return Case(f"2 x {subsegments} {command}", design, lengths)


def scaling_cases(subsegments: int) -> list[Case]:
    """Both scaling commands (:data:`SCALING_COMMANDS`) on :func:`scaling_design`."""
    design = scaling_design(subsegments)
    return [scaling_case(subsegments, command, design) for command in SCALING_COMMANDS]


def uniform_bend_guess(design: TailDesign, lengths_m) -> np.ndarray:
    """The uniform-bend configuration meeting the commands, clipped to the joint range.

    The default start of :func:`serpentail.solve_statics` (the paper's initial guess):
    :func:`serpentail.solve_kinematic`, or the straight tail when a segment has fewer
    than two cables.
    """
    lcmd = check_cable_lengths(design, lengths_m)
    try:
        q = solve_kinematic(design, lcmd).q
    except CommandError:
        q = np.zeros(design.n_joints)
    lim = design.joint_limit_rad
    return np.clip(q, -lim, lim)


# ---------------------------------------------------------------------------- timing
@dataclass(frozen=True)
class Raised:
    """The outcome of a call that raised instead of returning: a failure of its method.

    Attributes
    ----------
    error : str
        ``"TypeName: message"`` of the exception.
    """

    error: str
    success: bool = False
    status: str = "error"
    q: None = None
    tensions_N: None = None

    @property
    def message(self) -> str:
        """``"raised TypeName: message"``."""
        return f"raised {self.error}"


def _call(fn: Callable, *args, raise_errors: bool = False):
    """``fn(*args)``, or a :class:`Raised` when it raises (unless ``raise_errors``)."""
    try:
        return fn(*args)
    except Exception as exc:
        if raise_errors:
            raise
        return Raised(f"{type(exc).__name__}: {exc}")


@dataclass(frozen=True)
class Timings:
    """Wall times of repeated calls, case by case.

    Attributes
    ----------
    seconds : list of ndarray
        One array per case: the wall time of each timed call [s].
    results : list
        The result of each case's last call.
    """

    seconds: list[np.ndarray]
    results: list

    @property
    def all_seconds(self) -> np.ndarray:
        """Every timed call of every case, pooled [s]."""
        return np.concatenate(self.seconds) if self.seconds else np.zeros(0)


def time_cases(
    fn: Callable[[Case], object],
    cases: Sequence[Case],
    repeats: int,
    *,
    warmup_each: bool = False,
    budget_s: float | None = None,
    progress: Callable[[str], None] | None = None,
    label: str = "",
    raise_errors: bool = False,
) -> Timings:
    """Time ``fn(case)`` for every case with :func:`time.perf_counter`.

    Parameters
    ----------
    fn : callable
        Called as ``fn(case)``; its return value is kept for the last repeat.
    cases : sequence of Case
    repeats : int
        Timed calls per case (``R``).
    warmup_each : bool
        One untimed call of each case before its timed ones (per-design set-up such as a
        model compilation is then left out).
    budget_s : float, optional
        Stop repeating a case once its timed calls have used this long (at least one).
    progress : callable, optional
        Receives a progress line about every 10 s of a long run.
    label : str
        Name of the method in progress lines.
    raise_errors : bool
        Let an exception of ``fn`` propagate; by default it becomes a :class:`Raised`
        result (a failure of that case) and the timing goes on.

    Returns
    -------
    Timings
        ``seconds[i]`` holds the (up to ``repeats``) times of case ``i``.
    """
    seconds: list[np.ndarray] = []
    results: list = []
    last_report = time.perf_counter()
    for i, case in enumerate(cases):
        if warmup_each:
            _call(fn, case, raise_errors=raise_errors)
        times = []
        result = None
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = _call(fn, case, raise_errors=raise_errors)
            times.append(time.perf_counter() - t0)
            if budget_s is not None and sum(times) >= budget_s:
                break
        seconds.append(np.array(times))
        results.append(result)
        now = time.perf_counter()
        if progress is not None and now - last_report > 10.0 and i + 1 < len(cases):
            progress(f"{label}: {i + 1}/{len(cases)} cases")
            last_report = now
    return Timings(seconds, results)


def summarize(seconds: np.ndarray, reference_ms: float | None = None) -> dict:
    """Median, max and throughput of pooled call times.

    Parameters
    ----------
    seconds : ndarray
        Wall time of every timed call [s].
    reference_ms : float, optional
        The reference median [ms] for ``ratio``.

    Returns
    -------
    dict
        ``solves`` (calls timed), ``median_ms``, ``max_ms``, ``solves_per_s`` (calls per
        second of timed time) and ``ratio`` (median / reference median, or None).
    """
    s = np.asarray(seconds, dtype=float)
    if s.size == 0:
        return {"solves": 0, "median_ms": None, "max_ms": None, "solves_per_s": None, "ratio": None}
    median = float(np.median(s)) * 1e3
    return {
        "solves": int(s.size),
        "median_ms": median,
        "max_ms": float(np.max(s)) * 1e3,
        "solves_per_s": float(s.size / np.sum(s)) if np.sum(s) > 0 else None,
        "ratio": None if not reference_ms else median / reference_ms,
    }


# ---------------------------------------------------------------------------- baseline
@dataclass(frozen=True)
class BaselineResult:
    """End point of the SLSQP-FD baseline, with its multipliers and checks.

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    tensions_N : ndarray (C,)
        Non-negative multipliers of the active cables [N] (0 for the others).
    taut : ndarray (C,) of bool
        Cables within :data:`BASELINE_ACTIVE_TOL` of their command.
    stop_sign : ndarray (2N,) of int
        Joints within :data:`BASELINE_ACTIVE_TOL` of a stop (+1 upper, -1 lower).
    success : bool
        SLSQP reported success, the end point meets the commands (within
        :data:`BASELINE_ACTIVE_TOL`) and it is a minimum (positive reduced-Hessian margin).
    status : str
        ``"ok"``, ``"not_converged"`` (SLSQP failed), ``"infeasible"`` (the end point
        violates a command or a limit), ``"unstable"`` (a saddle) or ``"singular"``.
    message : str
    nit, nfev : int
        SLSQP iterations and energy evaluations (finite differences included).
    kkt_residual_Nm : float
        ``max |grad V + N^T lam|`` at the end point, with the exact gradient [N m].
    stability_margin : float
        Smallest reduced-Hessian eigenvalue [N m/rad^2].
    """

    q: np.ndarray
    tensions_N: np.ndarray
    taut: np.ndarray
    stop_sign: np.ndarray
    success: bool
    status: str
    message: str
    nit: int
    nfev: int
    kkt_residual_Nm: float
    stability_margin: float


def solve_slsqp_fd(
    design: TailDesign, lengths_m, *, ftol: float = 1e-12, maxiter: int = 500
) -> BaselineResult:
    """Naive statics: SLSQP with finite-difference gradients, then the multipliers.

    Minimises :func:`serpentail.potential_energy` subject to ``lcmd -
    cable_lengths(design, q) >= 0`` and ``|q| <= design.joint_limit_rad`` with
    :func:`scipy.optimize.minimize` (``method="SLSQP"``, no ``jac``: scipy's 2-point
    finite differences for the gradient and the constraint Jacobian), from
    :func:`uniform_bend_guess`.  The tensions are the non-negative multipliers
    (:func:`serpentail.statics.kkt.multipliers`) of the constraints active at the end point,
    with the exact gradient and Jacobian of :func:`serpentail.model.potential.evaluate`.

    Parameters
    ----------
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded cable lengths [m].
    ftol : float
        SLSQP's ``ftol``.
    maxiter : int
        SLSQP's iteration limit.

    Returns
    -------
    BaselineResult
    """
    lcmd = check_cable_lengths(design, lengths_m)
    lim = design.joint_limit_rad
    q0 = uniform_bend_guess(design, lcmd)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Values in x were outside bounds")
        res = minimize(
            lambda q: float(potential_energy(design, q)),
            q0,
            method="SLSQP",
            bounds=[(-lim, lim)] * len(q0),
            constraints=[{"type": "ineq", "fun": lambda q: lcmd - cable_lengths(design, q)}],
            options={"ftol": ftol, "maxiter": maxiter},
        )
    q = np.asarray(res.x, dtype=float)
    nit, nfev = int(res.get("nit", 0)), int(res.get("nfev", 0))
    zeros_c, zeros_j = np.zeros(design.n_cables), np.zeros(design.n_joints, dtype=int)
    if not np.all(np.isfinite(q)):
        return BaselineResult(
            q, zeros_c, zeros_c > 0, zeros_j, False, "singular",
            f"SLSQP: non-finite end point ({res.message})", nit, nfev, math.inf, math.nan,
        )  # fmt: skip
    ev = evaluate(design, q, order=2)
    taut = lcmd - ev.lengths_m <= BASELINE_ACTIVE_TOL
    stop_sign = np.where(
        q >= lim - BASELINE_ACTIVE_TOL, 1, np.where(q <= -lim + BASELINE_ACTIVE_TOL, -1, 0)
    )
    normals = constraint_normals(ev.jac, taut, stop_sign)
    lam, _ = multipliers(ev.grad, normals)
    n_taut = int(taut.sum())
    tensions = zeros_c.copy()
    tensions[taut] = lam[:n_taut]
    kkt = float(np.max(np.abs(ev.grad + normals.T @ lam))) if len(q) else 0.0
    strong = normals[lam > BASELINE_STRONG_MULTIPLIER]
    margin, _ = reduced_hessian_margin(ev.lagrangian_hessian(tensions), strong)
    violation = max(float(np.max(ev.lengths_m - lcmd)), float(np.max(np.abs(q) - lim)), 0.0)
    if not res.success:
        status, message = "not_converged", f"SLSQP: {res.message}"
    elif violation > BASELINE_ACTIVE_TOL:
        status, message = "infeasible", f"end point violates a command by {violation:.3g}"
    elif not margin > BASELINE_STABILITY:
        status = "unstable"
        message = f"end point is a saddle (reduced-Hessian margin {margin:.3g} N m/rad^2)"
    else:
        status, message = "ok", f"SLSQP: {res.message}"
    return BaselineResult(
        q, tensions, taut, stop_sign, status == "ok", status, message, nit, nfev, kkt,
        float(margin),
    )  # fmt: skip


# ---------------------------------------------------------------------------- MuJoCo
def mujoco_missing() -> str | None:
    """None when ``import mujoco`` works, else why it does not (one line)."""
    try:
        importlib.import_module("mujoco")
    except ImportError as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


def _settle(case: Case):
    from ..mujoco import settle

    return settle(case.design, case.lengths_m)


# ---------------------------------------------------------------------------- agreement
#: Hole angles equal within this modulo a turn are the same hole [rad].
MIRROR_ANGLE_TOL_RAD = 1e-9


def mirror_cables(design: TailDesign) -> np.ndarray | None:
    """The cable permutation of the tail's mirror symmetry ``y -> -y``, if it has one.

    Reflecting the tail in its x-z plane (gravity along -x stays) keeps every beta,
    negates every gamma and moves the cable at hole angle ``theta`` to the one at
    ``-theta`` of the same segment.  When every segment's holes are symmetric, the mirror
    image of an equilibrium is an equilibrium with the same energy, and either is a
    correct answer (``/work/shared/MODEL_NOTES.md``: "Several stable equilibria").

    Returns
    -------
    ndarray (C,) of int or None
        ``perm`` with ``T_mirror = T[perm]``; None when the holes are not symmetric.
    """
    perm = []
    start = 0
    two_pi = 2 * math.pi
    for seg in design.segments:
        angles = np.mod(np.asarray(seg.cable_angles_rad), two_pi)
        for a in angles:
            d = np.abs(np.mod(-a, two_pi) - angles)
            d = np.minimum(d, two_pi - d)
            k = int(np.argmin(d))
            if d[k] > MIRROR_ANGLE_TOL_RAD:
                return None
            perm.append(start + k)
        start += len(angles)
    return np.array(perm, dtype=int)


def _differences(a, b) -> tuple[float, float]:
    if a.q is None or b.q is None or np.shape(a.q) != np.shape(b.q):
        return math.nan, math.nan
    angle = float(np.degrees(np.max(np.abs(np.asarray(a.q) - np.asarray(b.q)))))
    tension = float(np.max(np.abs(np.asarray(a.tensions_N) - np.asarray(b.tensions_N))))
    return angle, tension


def _mirror_differences(a, b, perm: np.ndarray) -> tuple[float, float]:
    qm = np.array(b.q, dtype=float)
    qm[1::2] *= -1.0
    angle = float(np.degrees(np.max(np.abs(np.asarray(a.q) - qm))))
    tension = float(np.max(np.abs(np.asarray(a.tensions_N) - np.asarray(b.tensions_N)[perm])))
    return angle, tension


def agreement(
    reference: Sequence,
    other: Sequence,
    names: Sequence[str],
    labels: tuple[str, str],
    designs: Sequence[TailDesign] | None = None,
) -> dict:
    """Largest angle and tension differences between two methods, case by case.

    Parameters
    ----------
    reference, other : sequence of results (S,)
        Anything with ``q`` [rad], ``tensions_N`` [N] and ``success`` (a
        :class:`serpentail.StaticEquilibrium` or a :class:`BaselineResult`).
    names : sequence of str (S,)
        Case names.
    labels : (str, str)
        Names of the two methods (for the excluded cases).
    designs : sequence of TailDesign (S,), optional
        The cases' designs: a case where ``other`` is (much closer to) the mirror image of
        ``reference`` (:func:`mirror_cables`) is then listed in ``mirror_images``.

    Returns
    -------
    dict
        ``compared`` (cases where both succeeded); ``max_angle_deg`` and
        ``max_tension_N`` over them as they are (None when there are none), and the cases
        where they are largest (``worst_angle_case``, ``worst_tension_case``);
        ``mirror_images``: the cases where the two are mirror images, with their
        differences after mirroring, and ``max_angle_deg_up_to_mirror`` /
        ``max_tension_N_up_to_mirror`` with those cases mirrored; ``excluded``: one entry
        per case where either failed, with who failed and the differences anyway (when
        finite).
    """
    if not (len(reference) == len(other) == len(names)):
        raise ValueError("agreement: reference, other and names need the same length")
    if designs is not None and len(designs) != len(names):
        raise ValueError("agreement: need one design per case")
    dq, dt, dq_m, dt_m, kept = [], [], [], [], []
    excluded, mirrored = [], []
    for i, (a, b, name) in enumerate(zip(reference, other, names, strict=True)):
        angle, tension = _differences(a, b)
        if not (a.success and b.success):
            failed = [lab for lab, r in zip(labels, (a, b), strict=True) if not r.success]
            excluded.append(
                {
                    "case": name,
                    "failed": failed,
                    "angle_deg": angle if math.isfinite(angle) else None,
                    "tension_N": tension if math.isfinite(tension) else None,
                }
            )
            continue
        dq.append(angle)
        dt.append(tension)
        kept.append(name)
        perm = None if designs is None else mirror_cables(designs[i])
        if perm is not None and angle > 1e-3:
            m_angle, m_tension = _mirror_differences(a, b, perm)
            if m_angle < 0.1 * angle:
                mirrored.append(
                    {
                        "case": name,
                        "angle_deg": angle,
                        "tension_N": tension,
                        "mirrored_angle_deg": m_angle,
                        "mirrored_tension_N": m_tension,
                    }
                )
                angle, tension = m_angle, m_tension
        dq_m.append(angle)
        dt_m.append(tension)
    out: dict = {"compared": len(kept), "excluded": excluded, "mirror_images": mirrored}
    if kept:
        ia, it = int(np.argmax(dq)), int(np.argmax(dt))
        out.update(
            max_angle_deg=dq[ia],
            max_tension_N=dt[it],
            worst_angle_case=kept[ia],
            worst_tension_case=kept[it],
            max_angle_deg_up_to_mirror=max(dq_m),
            max_tension_N_up_to_mirror=max(dt_m),
        )
    else:
        out.update(
            max_angle_deg=None,
            max_tension_N=None,
            worst_angle_case=None,
            worst_tension_case=None,
            max_angle_deg_up_to_mirror=None,
            max_tension_N_up_to_mirror=None,
        )
    return out


# ---------------------------------------------------------------------------- scaling
def fit_exponent(sizes, seconds) -> float:
    """Exponent ``p`` of ``seconds ~ c * sizes^p``, by least squares on log-log axes.

    Parameters
    ----------
    sizes : array_like (K,)
        Problem sizes (e.g. numbers of joints), > 0.
    seconds : array_like (K,)
        Times, > 0.

    Returns
    -------
    float
        The slope of ``log(seconds)`` against ``log(sizes)``.

    Raises
    ------
    ValueError
        Fewer than two distinct sizes, or a size or time that is not finite and > 0.

    Examples
    --------
    >>> round(fit_exponent([12, 24, 48], [1.0, 8.0, 64.0]), 6)
    3.0
    """
    x = np.asarray(sizes, dtype=float)
    y = np.asarray(seconds, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(
            f"fit_exponent: sizes and seconds need one shape (K,), got {x.shape}, {y.shape}"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y)) and np.all(x > 0) and np.all(y > 0)):
        raise ValueError("fit_exponent: every size and time must be finite and > 0")
    if len(np.unique(x)) < 2:
        raise ValueError("fit_exponent: need at least two distinct sizes")
    slope, _ = np.polyfit(np.log(x), np.log(y), 1)
    return float(slope)


# ---------------------------------------------------------------------------- contention
def _cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of a running process [s] (Linux ``/proc``), or None."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def _load_average() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


class BusyLoops:
    """``n`` busy-loop helper processes for the duration of a ``with`` block.

    Each helper is a new interpreter running :data:`BUSY_LOOP`; entering the block
    returns once every helper is spinning.  Leaving it (normally, on an exception or on
    :class:`KeyboardInterrupt`) stops them: ``terminate()``, then ``kill()`` after
    ``timeout_s``, and reaps every one, so none is left behind.  A helper whose parent is
    killed outright exits by itself within milliseconds.  ``n = 0`` starts nothing.

    After the block, :meth:`summary` tells how much CPU each helper used (Linux: from
    ``/proc``), which shows that the contention was real.

    Attributes
    ----------
    n : int
    procs : list of subprocess.Popen
        The helpers (stopped and reaped after the block).
    pids : list of int
    """

    def __init__(self, n: int, timeout_s: float = 5.0):
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 0:
            raise CommandError(f"busy = {n!r}: need an integer >= 0")
        self.n = int(n)
        self.timeout_s = timeout_s
        self.procs: list[subprocess.Popen] = []
        self._t0 = self._t1 = None
        self._cpu0: list[float | None] = []
        self._cpu: list[float | None] = []
        self._load: list = [None, None]

    @property
    def pids(self) -> list[int]:
        return [p.pid for p in self.procs]

    def __enter__(self) -> BusyLoops:
        try:
            for _ in range(self.n):
                self.procs.append(
                    subprocess.Popen(
                        [sys.executable, "-S", "-c", BUSY_LOOP],
                        stdin=subprocess.DEVNULL,
                        stdout=subprocess.PIPE,
                        stderr=subprocess.DEVNULL,
                        text=True,
                    )
                )
            for proc in self.procs:
                if proc.stdout.readline().strip() != "spinning":
                    raise RuntimeError(f"busy-loop helper {proc.pid} did not start")
        except BaseException:
            self.stop()
            raise
        self._cpu0 = [_cpu_seconds(p.pid) for p in self.procs]
        self._load[0] = _load_average()
        self._t0 = time.perf_counter()
        return self

    def __exit__(self, *exc) -> bool:
        self.stop()
        return False

    def stop(self) -> None:
        """Stop and reap every helper (idempotent); record their CPU time first."""
        if self._t0 is not None and self._t1 is None:
            self._t1 = time.perf_counter()
            self._cpu = [
                None if (a is None or b is None) else b - a
                for a, b in zip(self._cpu0, [_cpu_seconds(p.pid) for p in self.procs], strict=True)
            ]
            self._load[1] = _load_average()
        for proc in self.procs:
            if proc.poll() is None:
                with contextlib.suppress(OSError):
                    proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=self.timeout_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            if proc.stdout is not None:
                proc.stdout.close()

    def summary(self) -> dict:
        """``processes``, ``pids``, ``wall_s`` of the block, each helper's ``cpu_s`` and
        ``core_share`` (CPU time / wall time; None where unknown), the load average at the
        block's start and end."""
        wall = None if self._t0 is None or self._t1 is None else self._t1 - self._t0
        shares = [None if (c is None or not wall) else c / wall for c in self._cpu]
        return {
            "processes": self.n,
            "pids": self.pids,
            "during": "scaling",
            "wall_s": wall,
            "cpu_s": list(self._cpu),
            "core_share": shares,
            "load_average_start": self._load[0],
            "load_average_end": self._load[1],
        }


# ---------------------------------------------------------------------------- machine
def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(module: str) -> str | None:
    try:
        mod = importlib.import_module(module)
    except ImportError:
        return None
    return str(getattr(mod, "__version__", "unknown"))


def _git(*args: str) -> str | None:
    """Output of a read-only git command in the package's checkout, or None."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "--no-optional-locks", "-C", str(here), *args],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def _git_commit() -> str | None:
    """The checkout's commit, when serpentail runs from a git checkout (read-only)."""
    out = _git("rev-parse", "--short", "HEAD")
    return out.strip() or None if out is not None else None


def _git_dirty() -> bool | None:
    """Whether the checkout has uncommitted or untracked files (read-only), or None."""
    out = _git("status", "--porcelain")
    return None if out is None else bool(out.strip())


#: Environment variables that set the threads of BLAS / LAPACK (reported per run).
THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _blas() -> str | None:
    """numpy's BLAS library and version, e.g. ``"scipy-openblas 0.3.31.188.0"``."""
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    except Exception:  # older numpy, or a build without this information
        return None
    return f"{blas.get('name', 'unknown')} {blas.get('version', '')}".strip()


def _blas_pools() -> list[dict] | None:
    """Every BLAS library loaded in the process and its threads (threadpoolctl): numpy
    and scipy each ship their own OpenBLAS, and the compiled kernels call LAPACK through
    scipy's; ``loaded_by`` is the package folder it comes from.  None when unreadable."""
    try:
        from threadpoolctl import threadpool_info

        info = threadpool_info()
    except Exception:
        return None
    return [
        {
            "loaded_by": os.path.basename(os.path.dirname(str(i.get("filepath", "")))).split(
                ".libs"
            )[0],
            "library": os.path.basename(str(i.get("filepath", ""))),
            "prefix": i.get("prefix"),
            "internal_api": i.get("internal_api"),
            "version": i.get("version"),
            "num_threads": i.get("num_threads"),
        }
        for i in info
        if i.get("user_api") == "blas"
    ]


def blas_limit_overhead(n_joints: int, calls: int = 200) -> dict:
    """What :func:`serpentail.kernels.blas_threads_for` costs and does at ``n_joints``.

    Returns
    -------
    dict
        ``n_joints``, ``limited`` (whether BLAS is limited to one thread for a solve of
        that size: more than :data:`serpentail.kernels.linalg.LAPACK_MIN_SIZE` joints),
        ``above_joints`` (that size), ``threads_inside`` / ``threads_outside`` (BLAS
        threads of each loaded library inside the limit and after it) and ``median_us``
        (entering and leaving the limit once, median of ``calls``).
    """
    from ..kernels import blas_threads_for

    def pools():
        return [p["num_threads"] for p in (_blas_pools() or [])]

    with blas_threads_for(n_joints):
        inside = pools()
    outside = pools()

    def enter_and_leave():
        with blas_threads_for(n_joints):
            pass

    median, _ = _median_call_us(enter_and_leave, (), calls)
    return {
        "n_joints": int(n_joints),
        "limited": n_joints > LAPACK_MIN_SIZE,
        "above_joints": LAPACK_MIN_SIZE,
        "threads_inside": inside,
        "threads_outside": outside,
        "median_us": median,
    }


def machine_info() -> dict:
    """Platform, CPU, cores, load and the versions of Python and of the numerical stack."""
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    load = _load_average()
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "load_average": load,
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "serpentail": __version__,
        "git_commit": _git_commit(),
        "git_dirty": _git_dirty(),
        "numpy": np.__version__,
        "scipy": _version("scipy"),
        "numba": _version("numba"),
        "mujoco": _version("mujoco"),
        "blas": _blas(),
        "blas_pools": _blas_pools(),
        "thread_env": {k: os.environ[k] for k in THREAD_ENV if k in os.environ},
    }


def _fresh_process() -> dict:
    """Time ``import serpentail`` and its first solve in a new interpreter."""
    code = (
        "import time; t0 = time.perf_counter(); import serpentail as st; "
        "t1 = time.perf_counter(); d = st.TailDesign.paper(); "
        "st.solve_statics(d, st.straight_cable_lengths(d)); t2 = time.perf_counter(); "
        "print(t1 - t0, t2 - t1)"
    )
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    try:
        out = subprocess.run(
            [sys.executable, "-W", "ignore", "-c", code],
            capture_output=True,
            text=True,
            timeout=600,
            env=env,
        )
        t_import, t_solve = (float(v) for v in out.stdout.split())
    except (OSError, subprocess.SubprocessError, ValueError) as exc:
        return {"error": f"{type(exc).__name__}: {exc}"}
    return {"import_ms": t_import * 1e3, "first_solve_ms": t_solve * 1e3}


# ---------------------------------------------------------------------------- profile
#: The modules of :mod:`serpentail.kernels` that hold compiled kernels.
KERNEL_MODULES = ("energy", "newton", "check", "loads", "linalg", "guess", "sweep")
#: Step of the parallel sweep at which :func:`kernel_breakdown` measures (15.0 deg), and
#: the sweep it belongs to: 0 -> 30 deg in 0.1 deg steps.
KERNEL_STEP = 150


def _dispatchers() -> dict[tuple[str, str], str]:
    """Every compiled kernel: ``(source file, function name) -> "module.name"``."""
    from numba.core.dispatcher import Dispatcher

    out = {}
    for mod_name in KERNEL_MODULES:
        mod = importlib.import_module(f"serpentail.kernels.{mod_name}")
        for name, obj in vars(mod).items():
            if isinstance(obj, Dispatcher) and obj.py_func.__module__ == mod.__name__:
                code = obj.py_func.__code__
                out[(os.path.realpath(code.co_filename), code.co_name)] = f"{mod_name}.{name}"
    return out


def _profile(fn: Callable, items: Sequence, n_calls: int) -> pstats.Stats:
    """cProfile of ``fn(items[k % len(items)])`` for k < ``n_calls`` (only those calls)."""
    prof = cProfile.Profile()
    for k in range(n_calls):
        item = items[k % len(items)]
        prof.enable()
        _call(fn, item)
        prof.disable()
    return pstats.Stats(prof)


def _top_text(stats: pstats.Stats, title: str, top: int) -> str:
    out = io.StringIO()
    copy = pstats.Stats(stream=out)
    copy.stats = dict(stats.stats)  # strip_dirs on a copy: ``stats`` keeps its paths
    copy.total_calls, copy.prim_calls = stats.total_calls, stats.prim_calls
    copy.total_tt, copy.top_level = stats.total_tt, set(stats.top_level)
    copy.files = list(stats.files)
    stats = copy.strip_dirs()
    out.write(f"{title}, top {top} by cumulative time\n")
    stats.sort_stats("cumulative").print_stats(top)
    out.write(f"top {top} by internal time (tottime)\n")
    stats.sort_stats("tottime").print_stats(top)
    lines = [ln.rstrip() for ln in out.getvalue().splitlines()]
    return "\n".join(ln for ln in lines if ln.strip() and "Ordered by" not in ln)


def profile_cold_solves(cases: Sequence[Case], n_solves: int = 50, top: int = 20) -> str:
    """cProfile of ``n_solves`` cold solves, cycling through ``cases``.

    Returns
    -------
    str
        The ``top`` functions by cumulative time, then by internal time (``tottime``).
    """
    return _top_text(_profile(_cold, cases, n_solves), f"cProfile of {n_solves} cold solves", top)


def python_share(stats: pstats.Stats, n_solves: int, unprofiled_s: Sequence[float]) -> dict:
    """Split the time of profiled solves into compiled kernels and the Python layer.

    cProfile sees a call of a compiled kernel as one function (the dispatcher); its
    cumulative time (the compiled code, argument unboxing and the boxing of the results,
    ``_numba_unpickle`` included) is the kernel's.  Everything else is the Python layer.
    The profiler slows Python code much more than the kernels, so the Python layer's share
    is also estimated against the solves timed without the profiler: ``Python ~ mean
    unprofiled solve - kernel time per solve``.

    Parameters
    ----------
    stats : pstats.Stats
        The profile of ``n_solves`` solves (full paths: not ``strip_dirs``).
    n_solves : int
    unprofiled_s : sequence of float
        Wall times of the same solves without the profiler [s].

    Returns
    -------
    dict
        ``solves``, ``mean_us`` / ``median_us`` (unprofiled), ``profiled_mean_us``,
        ``kernel_us`` (per solve), ``python_us`` and ``python_share`` (unprofiled
        estimate), ``python_share_profiled``, and ``calls``: kernel name -> calls per solve.
    """
    kernels = _dispatchers()
    kernel_s = 0.0
    calls: dict[str, float] = {}
    for (filename, _line, func), (_cc, nc, _tt, ct, _callers) in stats.stats.items():
        name = kernels.get((os.path.realpath(filename), func))
        if name is not None:
            kernel_s += ct
            calls[name] = calls.get(name, 0.0) + nc / n_solves
    total_s = float(stats.total_tt)
    times = np.asarray(unprofiled_s, dtype=float)
    mean_us = float(np.mean(times)) * 1e6
    kernel_us = kernel_s / n_solves * 1e6
    python_us = max(mean_us - kernel_us, 0.0)
    return {
        "solves": n_solves,
        "mean_us": mean_us,
        "median_us": float(np.median(times)) * 1e6,
        "profiled_mean_us": total_s / n_solves * 1e6,
        "kernel_us": kernel_us,
        "python_us": python_us,
        "python_share": python_us / mean_us if mean_us > 0 else None,
        "python_share_profiled": 1.0 - kernel_s / total_s if total_s > 0 else None,
        "calls": dict(sorted(calls.items(), key=lambda kv: -kv[1])),
    }


def _median_call_us(fn: Callable, args: tuple, calls: int) -> tuple[float, float]:
    """Median and minimum wall time of ``calls`` calls of ``fn(*args)`` [us] (after one)."""
    fn(*args)
    times = np.empty(calls)
    clock = time.perf_counter
    for i in range(calls):
        t0 = clock()
        fn(*args)
        times[i] = clock() - t0
    return float(np.median(times)) * 1e6, float(np.min(times)) * 1e6


def kernel_breakdown(calls: int = 2000, sweep_calls: int = 20) -> list[dict]:
    """The time of each compiled kernel called on its own, on the paper's tail.

    At step :data:`KERNEL_STEP` (parallel bend 15.0 deg) of the parallel sweep 0 -> 30 deg
    in 0.1 deg steps (:func:`fine_parallel_study`), with the arguments that
    :mod:`serpentail.statics.solver`, :mod:`serpentail.statics.verification` and :mod:`serpentail.sweep`
    pass: the converged solution ``q``, its taut cables (bool), stop signs (int64) and
    tensions, contiguous float arrays.  Each kernel is compiled (or loaded from the cache)
    by a first call, then called ``calls`` times (``sweep_calls`` for the whole sweep),
    each call timed with :func:`time.perf_counter`.

    Returns
    -------
    list of dict
        ``kernel``, ``call`` (what it computes, with which arguments), ``median_us``,
        ``min_us``, ``calls`` and ``info`` (e.g. Newton iterations); the whole-sweep row
        also ``per_step_us``.
    """
    from ..kernels import kernel_params
    from ..kernels.check import check_kernel, finish_kernel
    from ..kernels.energy import evaluate_kernel, lagrangian_hessian_kernel
    from ..kernels.guess import uniform_bend_guess_kernel
    from ..kernels.linalg import (
        multipliers_kernel,
        null_space_kernel,
        reduced_hessian_margin_kernel,
    )
    from ..kernels.loads import loads_kernel
    from ..kernels.newton import active_set_kernel, guess_active_set_kernel, newton_kernel
    from ..kernels.sweep import warm_sweep_kernel
    from ..statics.equilibrium import Tolerances

    study = fine_parallel_study(30.0, 0.1)
    k = KERNEL_STEP
    design = study.designs[k]
    params = kernel_params(design)
    tol = Tolerances()
    l_prev = np.ascontiguousarray(study.lengths_m[k - 1], dtype=float)
    lcmd = np.ascontiguousarray(study.lengths_m[k], dtype=float)
    prev = solve_statics(study.designs[k - 1], l_prev)
    eq = solve_statics(design, lcmd, initial=prev)
    if not (prev.success and eq.success):
        raise RuntimeError(f"kernel_breakdown: the solve at step {k} failed: {eq.message}")
    q = np.ascontiguousarray(eq.q, dtype=float)
    taut = np.asarray(eq.taut, dtype=np.bool_)
    stops = np.asarray(eq.stop_sign, dtype=np.int64)
    tensions = np.ascontiguousarray(eq.tensions_N, dtype=float)
    reactions = np.ascontiguousarray(eq.stop_reactions_Nm, dtype=float)
    q_prev = np.ascontiguousarray(prev.q, dtype=float)
    taut_prev = np.asarray(prev.taut, dtype=np.bool_)
    stops_prev = np.asarray(prev.stop_sign, dtype=np.int64)
    energy, grad, hess, lengths, jac, blocks = evaluate_kernel(q, params, 2)
    normals = np.ascontiguousarray(constraint_normals(jac, taut, stops), dtype=float)
    hl = lagrangian_hessian_kernel(hess, blocks, tensions)
    arr = design.arrays
    sub_segment = np.asarray(arr.sub_segment, dtype=np.int64)
    cable_segment = np.asarray(arr.cable_segment, dtype=np.int64)
    max_changes = 4 * (design.n_cables + design.n_joints)
    tols = (tol.equilibrium_Nm, tol.length_m, tol.multiplier, tol.limit_rad)
    n_a = int(taut.sum()) + int(np.count_nonzero(stops))
    n_j = design.n_joints
    active_txt = f"{int(taut.sum())} taut cables, {int(np.count_nonzero(stops))} stops"

    newton_warm = newton_kernel(q_prev, taut_prev, stops_prev, lcmd, params, *tols[:2], 60)
    newton_conv = newton_kernel(q, taut, stops, lcmd, params, *tols[:2], 60)
    aset = active_set_kernel(
        q_prev, taut_prev.copy(), stops_prev.copy(), lcmd, params, *tols, max_changes
    )
    sweep_l = np.ascontiguousarray(study.lengths_m[1:], dtype=float)
    start = solve_statics(study.designs[0], study.lengths_m[0])
    sweep_args = (
        np.ascontiguousarray(start.q, dtype=float),
        np.asarray(start.taut, dtype=np.bool_),
        np.asarray(start.stop_sign, dtype=np.int64),
        sweep_l,
        params,
        np.array([*tols, tol.strong_multiplier, tol.stability]),
        max_changes,
    )
    done, _ = warm_sweep_kernel(*sweep_args)
    status = {0: "converged", 1: "failed", 2: "hit a stop"}

    specs = [
        (
            "energy.evaluate_kernel",
            "V, grad, Hessian, L, J, cable Hessian blocks (order 2)",
            evaluate_kernel,
            (q, params, 2),
            "",
        ),
        (
            "energy.lagrangian_hessian_kernel",
            "Hessian of V + sum T d2L",
            lagrangian_hessian_kernel,
            (hess, blocks, tensions),
            "",
        ),
        (
            "loads.loads_kernel",
            "force recursion: joint moments, mount wrench, COM, tip",
            loads_kernel,
            (q, tensions, params),
            "",
        ),
        (
            "check.check_kernel",
            "the self-check of a result (loads, residuals, stability)",
            check_kernel,
            (
                q,
                lcmd,
                tensions,
                taut,
                stops,
                reactions,
                hess,
                blocks,
                lengths,
                jac,
                params,
                tol.strong_multiplier,
            ),
            "",
        ),
        (
            "check.finish_kernel",
            "the result at the solution: evaluation, multipliers, self-check",
            finish_kernel,
            (q, lcmd, taut, stops, params, tol.strong_multiplier),
            "",
        ),
        (
            "linalg.multipliers_kernel",
            f"tensions and reactions ({n_a} normals)",
            multipliers_kernel,
            (grad, normals),
            "",
        ),
        (
            "linalg.null_space_kernel",
            f"null space of the {n_a} x {n_j} active normals",
            null_space_kernel,
            (normals, n_j),
            "",
        ),
        (
            "linalg.reduced_hessian_margin_kernel",
            "stability margin on that null space",
            reduced_hessian_margin_kernel,
            (hl, normals),
            "",
        ),
        (
            "guess.uniform_bend_guess_kernel",
            "the cold start (uniform bend meeting lcmd)",
            uniform_bend_guess_kernel,
            (lcmd, params, sub_segment, cable_segment, design.n_segments),
            "",
        ),
        (
            "newton.guess_active_set_kernel",
            "active set read off the start (pruned, NNLS)",
            guess_active_set_kernel,
            (q_prev, lcmd, params, 1e-7, 1e-7, True),
            "",
        ),
        (
            "newton.newton_kernel",
            "warm 0.1 deg step, fixed active set",
            newton_kernel,
            (q_prev, taut_prev, stops_prev, lcmd, params, *tols[:2], 60),
            f"{newton_warm[2]} iterations, {status[int(newton_warm[3])]}",
        ),
        (
            "newton.newton_kernel",
            "at the converged point (residual test only)",
            newton_kernel,
            (q, taut, stops, lcmd, params, *tols[:2], 60),
            f"{newton_conv[2]} iterations, {status[int(newton_conv[3])]}",
        ),
        (
            "newton.active_set_kernel",
            "warm 0.1 deg step, with active-set changes",
            active_set_kernel,
            (q_prev, taut_prev, stops_prev, lcmd, params, *tols, max_changes),
            f"{aset[4]} iterations, {'ok' if aset[3] else 'failed'}",
        ),
    ]
    rows = []
    for name, what, fn, args, info in specs:
        median, low = _median_call_us(fn, args, calls)
        rows.append({"kernel": name, "call": what, "median_us": median, "min_us": low,
                     "calls": calls, "info": info})  # fmt: skip
    median, low = _median_call_us(warm_sweep_kernel, sweep_args, sweep_calls)
    steps = sweep_l.shape[0]
    rows.append(
        {
            "kernel": "sweep.warm_sweep_kernel",
            "call": f"the {steps}-step parallel sweep 0.1 -> 30 deg, one call",
            "median_us": median,
            "min_us": low,
            "calls": sweep_calls,
            "info": f"{done} of {steps} steps verified; {median / steps:.1f} us per step",
            "per_step_us": median / steps,
        }
    )
    for row in rows:
        row["at"] = f"paper tail, parallel {study.values[k]:g} deg ({active_txt})"
    return rows


def _warm_chain(study: Study, n_solves: int) -> list[tuple]:
    """``(design, lengths, previous result)`` of ``n_solves`` warm steps of ``study``."""
    items, eq = [], solve_statics(study.designs[0], study.lengths_m[0])
    for k in range(1, min(n_solves, len(study.values) - 1) + 1):
        items.append((study.designs[k], study.lengths_m[k], eq))
        eq = solve_statics(study.designs[k], study.lengths_m[k], initial=eq)
    return items


def _warm_solve(item: tuple):
    design, lengths, previous = item
    return solve_statics(design, lengths, initial=previous)


def profile_report(cases: Sequence[Case], config: BenchConfig, log=None) -> dict:
    """Everything ``--profile`` adds: cProfile text, kernel breakdown, Python share.

    Returns
    -------
    dict
        ``text`` (cProfile top functions of the cold solves), ``kernels``
        (:func:`kernel_breakdown`), ``python_share`` with ``cold`` and ``warm``
        (:func:`python_share`) and ``note``.
    """
    log = log or (lambda line: None)
    n = config.profile_solves
    chain = _warm_chain(fine_parallel_study(30.0, 0.1), n)
    for case in cases:  # compilation and cache loads stay out of the profiles
        _call(_cold, case)
    _call(_warm_solve, chain[0])
    log(f"bench: cProfile of {n} cold and {len(chain)} warm solves ...")
    cold_stats = _profile(_cold, cases, n)
    text = _top_text(cold_stats, f"cProfile of {n} cold solves", 20)
    unprof = []
    for k in range(n):
        t0 = time.perf_counter()
        _call(_cold, cases[k % len(cases)])
        unprof.append(time.perf_counter() - t0)
    cold = python_share(cold_stats, n, unprof)
    warm_stats = _profile(_warm_solve, chain, len(chain))
    unprof = []
    for item in chain:
        t0 = time.perf_counter()
        _call(_warm_solve, item)
        unprof.append(time.perf_counter() - t0)
    warm = python_share(warm_stats, len(chain), unprof)
    log("bench: compiled kernels, one at a time ...")
    calls = 200 if config.quick else 2000
    kernels = kernel_breakdown(calls=calls, sweep_calls=5 if config.quick else 20)
    return {
        "text": text,
        "kernels": kernels,
        "python_share": {"cold": cold, "warm": warm},
        "note": (
            "cold: solve_statics from the default start on the Section 5 cases, cycled; "
            "warm: solve_statics(d, L_k, initial=previous) along the parallel sweep in 0.1 "
            "deg steps from 0.1 deg; kernel time: cProfile's cumulative time of the kernel "
            "dispatchers (compiled code, argument unboxing, result boxing) per solve; "
            "Python layer: mean solve without the profiler minus that"
        ),
    }


# ---------------------------------------------------------------------------- the run
def _per_case(cases: Sequence[Case], timings: Timings) -> list[dict]:
    rows = []
    for case, secs, res in zip(cases, timings.seconds, timings.results, strict=True):
        rows.append(
            {
                "case": case.name,
                "times_ms": [float(s) * 1e3 for s in secs],
                "median_ms": float(np.median(secs)) * 1e3,
                "success": bool(res.success),
                "status": str(getattr(res, "status", None)),
                "message": str(res.message),
            }
        )
    return rows


def _method(label: str, cases: Sequence[Case], timings: Timings, ref_ms, **extra) -> dict:
    rows = _per_case(cases, timings)
    failed = [
        {"case": r["case"], "status": r["status"], "message": r["message"]}
        for r in rows
        if not r["success"]
    ]
    out = {"method": label, "cases": len(cases), "failures": len(failed), "failed": failed}
    out.update(summarize(timings.all_seconds, ref_ms))
    out["repeats"] = max((len(s) for s in timings.seconds), default=0)
    out.update(extra)
    out["per_case"] = rows
    return out


def _cold(case: Case):
    return solve_statics(case.design, case.lengths_m)


def _baseline(case: Case) -> BaselineResult:
    return solve_slsqp_fd(case.design, case.lengths_m)


def _warm(study: Study, config: BenchConfig, ref_ms: float, log) -> tuple[dict, dict, list, list]:
    """The sweep through :func:`serpentail.sweep` and as a Python loop."""
    n = len(study.values)
    designs, lengths = list(study.designs), study.lengths_m
    runs, sweep_res = [], None

    def run_sweep(k: int = n):
        return sweep(designs[:k], lengths[:k], values=study.values[:k], progress=False)

    def warm_step():
        eq = solve_statics(designs[0], lengths[0])
        return solve_statics(designs[1], lengths[1], initial=eq)

    # untimed first calls of the warm paths (their compilation, if any): 3 steps each
    t0 = time.perf_counter()
    _call(run_sweep, min(3, n), raise_errors=config.raise_errors)
    if n > 1:
        _call(warm_step, raise_errors=config.raise_errors)
    first_ms = (time.perf_counter() - t0) * 1e3

    while True:
        t0 = time.perf_counter()
        sweep_res = _call(run_sweep, raise_errors=config.raise_errors)
        runs.append(time.perf_counter() - t0)
        if isinstance(sweep_res, Raised):
            break
        if len(runs) >= config.repeats or sum(runs) >= config.time_budget_s:
            break
    if isinstance(sweep_res, Raised):
        sweep_results = [sweep_res] * n
        failed = [{"case": "every step", "status": "error", "message": sweep_res.message}]
        timing = summarize(np.zeros(0))
        extra = {}
    else:
        sweep_results = list(sweep_res.results)
        failed = [
            {
                "case": f"{study.name} {study.values[k]:g} deg",
                "status": r.status,
                "message": r.message,
            }
            for k, r in enumerate(sweep_results)
            if not r.success
        ]
        per_step = np.array(runs) / n
        timing = {
            "solves": n * len(runs),
            "median_ms": float(np.median(per_step)) * 1e3,
            "max_ms": None,
            "solves_per_s": float(n * len(runs) / np.sum(runs)),
            "ratio": float(np.median(per_step)) * 1e3 / ref_ms if ref_ms else None,
        }
        extra = {
            "first_calls_ms": first_ms,
            "run_seconds": [float(r) for r in runs],
            "warm_started_steps": int(np.sum(sweep_res.warm_started)),
        }
    sweep_row = {
        "method": "serpentail warm, sweep()",
        "cases": n,
        "failures": n if isinstance(sweep_res, Raised) else len(failed),
        "failed": failed,
        **timing,
        "median_is_mean_per_step": True,
        "repeats": len(runs),
        **extra,
    }
    log(f"  sweep(): {len(runs)} run(s), {_rate(sweep_row['solves_per_s'])} solves/s")
    step_times: list[list[float]] = []
    loop_res: list = []
    total = 0.0
    for _ in range(config.repeats):
        eq = None
        times, results = [], []
        for k in range(n):
            t0 = time.perf_counter()
            eq = _call(
                solve_statics, study.designs[k], lengths[k], eq, raise_errors=config.raise_errors
            )
            times.append(time.perf_counter() - t0)
            results.append(eq)
            if isinstance(eq, Raised):
                eq = None  # the next step starts cold
        step_times.append(times)
        loop_res = results
        total += sum(times)
        if total >= config.time_budget_s:
            break
    flat = np.array(step_times).ravel()
    loop_fail = [
        {"case": f"{study.name} {study.values[k]:g} deg", "status": r.status, "message": r.message}
        for k, r in enumerate(loop_res)
        if not r.success
    ]
    loop_row = {
        "method": "serpentail warm, loop initial=eq",
        "cases": n,
        "failures": len(loop_fail),
        "failed": loop_fail,
        **summarize(flat, ref_ms),
        "repeats": len(step_times),
    }
    log(f"  loop: {len(step_times)} run(s), {_rate(loop_row['solves_per_s'])} solves/s")
    return sweep_row, loop_row, sweep_results, loop_res


def run_benchmark(config: BenchConfig | None = None, log: Callable[[str], None] | None = None):
    """Run every measurement of the benchmark; returns the report (JSON-ready ``dict``).

    Parameters
    ----------
    config : BenchConfig, optional
        Default: the full run (``BenchConfig()``).
    log : callable, optional
        Receives progress lines (the command sends them to stderr).

    Returns
    -------
    dict
        ``config``, ``machine``, ``first_call_ms``, ``fresh_process``, ``methods`` (one
        entry per method: cases, failures, median/max ms, solves/s, ratio to serpentail
        cold, per-case times), ``baseline_case``, ``scaling``, ``agreement``, ``skipped``
        (method -> reason), ``profile`` (cProfile text or None), ``kernel_breakdown``
        (None, or the kernel times and the Python layer's share of :func:`profile_report`),
        ``busy`` (:meth:`BusyLoops.summary` of the scaling section's helpers) and
        ``wall_s``.
    """
    config = config or BenchConfig()
    log = log or (lambda line: None)
    t_start = time.perf_counter()
    report: dict = {
        "config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(config).items()},
        "machine": machine_info(),
        "skipped": {},
    }
    cases = section5_cases(config.quick)
    base = baseline_case()
    gc.collect()

    log("bench: first call (compilation / caches) ...")
    t0 = time.perf_counter()
    first = _call(_cold, base, raise_errors=config.raise_errors)
    report["first_call_ms"] = (time.perf_counter() - t0) * 1e3
    report["first_call_success"] = bool(first.success)
    report["first_call_message"] = str(first.message)
    if config.fresh_process:
        log("bench: import and first solve in a fresh process ...")
        report["fresh_process"] = _fresh_process()

    log(f"bench: serpentail cold, {len(cases)} cases x {config.repeats} ...")
    cold_t = time_cases(
        _cold,
        cases,
        config.repeats,
        progress=log,
        label="serpentail cold",
        raise_errors=config.raise_errors,
    )
    cold = _method("serpentail cold", cases, cold_t, None)
    ref = cold["median_ms"]
    cold["ratio"] = 1.0
    methods = {"serpentail_cold": cold}
    base_t = time_cases(_cold, [base], config.repeats, raise_errors=config.raise_errors)
    report["baseline_case"] = {
        "case": base.name,
        "serpentail_cold": _method("serpentail cold", [base], base_t, ref),
    }

    study = fine_parallel_study(config.sweep_to_deg, config.sweep_step_deg)
    log(f"bench: serpentail warm, {len(study.values)}-step sweep ...")
    sweep_row, loop_row, sweep_results, loop_results = _warm(study, config, ref, log)
    methods["serpentail_warm_sweep"] = sweep_row
    methods["serpentail_warm_loop"] = loop_row
    shared = [k for k, v in enumerate(study.values) if abs(v - round(v)) < 1e-9]
    shared_cases = _study_cases(study, shared)
    log(f"bench: serpentail cold on the {len(shared)} shared 1-deg steps of the sweep ...")
    shared_cold = [_call(_cold, c, raise_errors=config.raise_errors) for c in shared_cases]

    baseline_results = None
    if config.baseline:
        log(f"bench: SLSQP-FD baseline, {len(cases)} cases x {config.baseline_repeats} ...")
        _call(_baseline, base, raise_errors=config.raise_errors)  # untimed first call
        bl_t = time_cases(
            _baseline,
            cases,
            config.baseline_repeats,
            progress=log,
            label="SLSQP-FD",
            raise_errors=config.raise_errors,
        )
        methods["slsqp_fd"] = _method("SLSQP-FD (naive)", cases, bl_t, ref)
        base_bl = time_cases(
            _baseline, [base], config.baseline_repeats, raise_errors=config.raise_errors
        )
        report["baseline_case"]["slsqp_fd"] = _method("SLSQP-FD", [base], base_bl, ref)
        baseline_results = bl_t.results
        log(f"  SLSQP-FD median {methods['slsqp_fd']['median_ms']:.1f} ms")
    else:
        report["skipped"]["slsqp_fd"] = "--no-baseline"

    mujoco_results = None
    if config.mujoco:
        missing = mujoco_missing()
        if missing is not None:
            report["skipped"]["mujoco"] = f"mujoco not installed ({missing})"
            log(MUJOCO_SKIP_MESSAGE)
        else:
            log(f"bench: MuJoCo settle, {len(cases)} cases x {config.mujoco_repeats} ...")
            t0 = time.perf_counter()
            _call(_settle, base, raise_errors=config.raise_errors)
            mj_first = (time.perf_counter() - t0) * 1e3
            mj_t = time_cases(
                _settle,
                cases,
                config.mujoco_repeats,
                warmup_each=True,
                progress=log,
                label="MuJoCo",
                raise_errors=config.raise_errors,
            )
            methods["mujoco"] = _method(
                "MuJoCo settle", cases, mj_t, ref, first_call_ms=mj_first, warmup_each=True
            )
            base_mj = time_cases(
                _settle,
                [base],
                config.mujoco_repeats,
                warmup_each=True,
                raise_errors=config.raise_errors,
            )
            report["baseline_case"]["mujoco"] = _method("MuJoCo", [base], base_mj, ref)
            mujoco_results = mj_t.results
    else:
        report["skipped"]["mujoco"] = "--no-mujoco"
    report["methods"] = methods

    busy_txt = f" with {config.busy} busy-loop process(es)" if config.busy else ""
    log(f"bench: scaling, 2 x {list(config.scaling_subsegments)} subsegments{busy_txt} ...")
    with BusyLoops(config.busy) as busy:
        report["scaling"], scaling_agree = _scaling(config, log)
    report["busy"] = busy.summary()
    report["scaling"]["busy"] = config.busy
    if config.busy:
        shares = ", ".join("-" if x is None else f"{x:.2f}" for x in report["busy"]["core_share"])
        log(f"  busy-loop processes stopped (cores used: {shares})")

    cold_res = cold_t.results
    agree = [
        _agreement_row(
            "cold vs warm sweep()",
            "the sweep's 1-deg steps",
            shared_cold,
            [sweep_results[k] for k in shared],
            shared_cases,
            "warm sweep()",
        ),
        _agreement_row(
            "cold vs warm loop",
            "the sweep's 1-deg steps",
            shared_cold,
            [loop_results[k] for k in shared],
            shared_cases,
            "warm loop",
        ),
    ]
    if baseline_results is not None:
        agree.append(
            _agreement_row(
                "cold vs SLSQP-FD",
                "Section 5",
                cold_res,
                baseline_results,
                cases,
                "SLSQP-FD",
            )
        )
    if mujoco_results is not None:
        agree.append(
            _agreement_row(
                "cold vs MuJoCo",
                "Section 5; soft-constraint compliance, see docs/mujoco.md",
                cold_res,
                mujoco_results,
                cases,
                "MuJoCo",
            )
        )
    agree += scaling_agree
    report["agreement"] = agree
    report["profile"] = None
    report["kernel_breakdown"] = None
    if config.profile:
        prof = profile_report(cases, config, log)
        report["profile"] = prof.pop("text")
        report["kernel_breakdown"] = prof
    report["machine"]["load_average_end"] = machine_info()["load_average"]
    report["wall_s"] = time.perf_counter() - t_start
    return report


def _agreement_row(label, on, ref, other, cases: Sequence[Case], other_label) -> dict:
    row = {"comparison": label, "on": on}
    names = [c.name for c in cases]
    designs = [c.design for c in cases]
    row.update(agreement(ref, other, names, ("serpentail cold", other_label), designs))
    return row


def _fit_or_none(sizes: Sequence[float], times: Sequence[float]) -> float | None:
    """:func:`fit_exponent`, or None with fewer than two distinct sizes."""
    if len(set(sizes)) < 2:
        return None
    return fit_exponent(sizes, times)


def _scaling_command(case: Case, config: BenchConfig, with_baseline: bool) -> tuple[dict, list]:
    """Time one scaling command cold (and with SLSQP-FD); its row entry and results."""
    t = time_cases(
        _cold,
        [case],
        config.repeats,
        budget_s=config.time_budget_s,
        raise_errors=config.raise_errors,
    )
    res = t.results[0]
    names = case.design.cable_names
    tensions = getattr(res, "tensions_N", None)
    stop_sign = getattr(res, "stop_sign", None)
    entry = {
        "case": case.name,
        "repeats": len(t.seconds[0]),
        "times_ms": [float(x) * 1e3 for x in t.seconds[0]],
        "median_ms": float(np.median(t.seconds[0])) * 1e3,
        "success": bool(res.success),
        "status": str(getattr(res, "status", None)),
        "message": str(res.message),
        "tension_1_1_N": None if tensions is None else float(tensions[names.index("1-1")]),
        "joints_on_stops": None if stop_sign is None else int(np.count_nonzero(stop_sign)),
        "slsqp_fd_ms": None,
        "slsqp_fd_success": None,
    }
    results = [res]
    if with_baseline:
        tb = time_cases(
            _baseline, [case], config.baseline_repeats, raise_errors=config.raise_errors
        )
        entry["slsqp_fd_ms"] = float(np.median(tb.seconds[0])) * 1e3
        entry["slsqp_fd_success"] = bool(tb.results[0].success)
        results.append(tb.results[0])
    return entry, results


def _scaling(config: BenchConfig, log) -> tuple[dict, list]:
    """Cold solves of :data:`SCALING_COMMANDS` on :func:`scaling_design` of every size."""
    sizes = list(config.scaling_subsegments)
    rows, cold_res, base_res, base_cases = [], [], [], []
    for n in sizes:
        cases = scaling_cases(n)
        design = cases[0].design
        with_baseline = config.baseline and n <= config.baseline_scaling_max
        commands = {}
        for command, case in zip(SCALING_COMMANDS, cases, strict=True):
            entry, results = _scaling_command(case, config, with_baseline)
            commands[command] = entry
            if with_baseline:
                cold_res.append(results[0])
                base_res.append(results[1])
                base_cases.append(case)
        pooled = [x for e in commands.values() for x in e["times_ms"]]
        row = {
            "subsegments_per_segment": n,
            "n_joints": design.n_joints,
            "tail_length_mm": float(
                2 * n * (design.disk_to_joint_m + design.joint_to_disk_m) * 1e3
            ),
            "joint_limit_deg": math.degrees(design.joint_limit_rad),
            "median_ms": float(np.median(pooled)),
            "success": all(e["success"] for e in commands.values()),
            "message": "; ".join(f"{c}: {e['message']}" for c, e in commands.items()),
            "commands": commands,
            "slsqp_fd_ms": None,
            "slsqp_fd_success": None,
        }
        if with_baseline:
            row["slsqp_fd_ms"] = float(np.median([e["slsqp_fd_ms"] for e in commands.values()]))
            row["slsqp_fd_success"] = all(e["slsqp_fd_success"] for e in commands.values())
        rows.append(row)
        msg = f"  2 x {n}: " + ", ".join(
            f"{c} {e['median_ms']:.1f} ms" for c, e in commands.items()
        )
        if with_baseline:
            msg += "; SLSQP-FD " + ", ".join(
                f"{c} {e['slsqp_fd_ms']:.0f} ms" for c, e in commands.items()
            )
        log(msg)
    ok = [r for r in rows if r["success"]]
    exponents, largest_pair = {}, {}
    for command in SCALING_COMMANDS:
        good = [r for r in rows if r["commands"][command]["success"]]
        joints = [r["n_joints"] for r in good]
        times = [r["commands"][command]["median_ms"] for r in good]
        exponents[command] = _fit_or_none(joints, times)
        largest_pair[command] = _fit_or_none(joints[-2:], times[-2:])
    (b1, b2), (g1, g2) = SCALING_SEGMENT_BEND_DEG
    note = (
        "The paper's tail refined to 2 segments x n subsegments: with f = 3/n, the "
        "subsegment lengths, spring anchor offsets and rest length, tip COM offset, disk, "
        "tip-disk and joint-center masses and the joint limit are the paper's times f, each "
        "segment's spring stiffness the paper's divided by f, hole and spring radii the "
        "paper's; so the tail stays 480 mm long. Commands: 'bent', a uniform bend with "
        f"segment totals beta {b1:+g} / {b2:+g} deg and gamma {g1:+g} / {g2:+g} deg spread "
        "equally over the segment's joints (lengths from cable_lengths()), and 'straight', "
        "the straight tail's cable lengths; cold solve, median of the runs. T1-1: the "
        "tension of cable 1-1 found (it settles as n grows: the same tail)"
    )
    skipped = [n for n in sizes if n > config.baseline_scaling_max]
    largest = max(r["n_joints"] for r in rows)
    out = {
        "note": note,
        "why": SCALING_WHY,
        "commands": list(SCALING_COMMANDS),
        "segment_bend_deg": {"beta": [b1, b2], "gamma": [g1, g2]},
        "sizes": rows,
        "exponent": _fit_or_none([r["n_joints"] for r in ok], [r["median_ms"] for r in ok]),
        "exponent_fit_on": [r["n_joints"] for r in ok],
        "exponents": exponents,
        "exponents_largest_pair": largest_pair,
        "blas_limit": blas_limit_overhead(largest, calls=50 if config.quick else 200),
        "limited_sizes": [
            r["subsegments_per_segment"] for r in rows if r["n_joints"] > LAPACK_MIN_SIZE
        ],
        "slsqp_fd_note": (
            None
            if not config.baseline
            else (
                f"SLSQP-FD only up to 2 x {config.baseline_scaling_max} subsegments "
                f"(not run for {', '.join(f'2 x {n}' for n in skipped)}: too slow)"
                if skipped
                else None
            )
        ),
    }
    agree = []
    if base_res:
        agree.append(
            _agreement_row(
                "cold vs SLSQP-FD",
                "scaling "
                + ", ".join(f"2 x {n}" for n in sizes if n <= config.baseline_scaling_max),
                cold_res,
                base_res,
                base_cases,
                "SLSQP-FD",
            )
        )
    return out, agree


# ---------------------------------------------------------------------------- output
def _table(headers: Sequence[str], rows: Sequence[Sequence[str]], right=None) -> str:
    """A markdown table with aligned columns (``right``: indices of right-aligned ones)."""
    right = set(range(1, len(headers))) if right is None else set(right)
    widths = [max(len(str(x)) for x in col) for col in zip(headers, *rows, strict=True)]

    def line(cells):
        parts = [
            str(c).rjust(w) if i in right else str(c).ljust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "| " + " | ".join(parts) + " |"

    sep = (
        "|"
        + "|".join(
            "-" * (w + 1) + ":" if i in right else "-" * (w + 2) for i, w in enumerate(widths)
        )
        + "|"
    )
    return "\n".join([line(headers), sep] + [line(r) for r in rows])


def _bullet(text: str) -> str:
    """A markdown list item wrapped at 100 columns."""
    return textwrap.fill(text, width=100, initial_indent="- ", subsequent_indent="  ")


def _ms(x) -> str:
    if x is None:
        return "-"
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


def _ratio(r) -> str:
    if r is None:
        return "-"
    if 0.95 <= r <= 1.05:
        return f"{r:.2f}x"
    return f"{r:.3g}x slower" if r > 1 else f"{1 / r:.3g}x faster"


def _rate(x) -> str:
    return "-" if x is None else (f"{x:.3g}" if x < 1000 else f"{x:.0f}")


def _sci(x) -> str:
    return "-" if x is None else f"{x:.2g}"


def _us(x) -> str:
    if x is None:
        return "-"
    return f"{x:.3g}" if x < 1000 else f"{x:.0f}"


def _format_kernels(kb: dict) -> list[str]:
    """The kernel table and the Python layer's share (``--profile``)."""
    out = ["## Compiled kernels", ""]
    rows = kb["kernels"]
    out.append(
        textwrap.fill(
            "cProfile cannot see inside the compiled (numba) kernels, so each is timed on "
            f"its own: {rows[0]['at']}; after compilation, median of {rows[0]['calls']} "
            "calls (the sweep row: of fewer calls of the whole sweep). calls/solve: how "
            "often a cold / warm solve_statics called it (cProfile).",
            width=100,
        )
    )
    out.append("")
    share = kb["python_share"]
    cold_calls, warm_calls = share["cold"]["calls"], share["warm"]["calls"]

    def per_solve(calls: dict, name: str) -> str:
        return "-" if name not in calls else f"{calls[name]:.3g}"

    table = []
    for r in rows:
        table.append(
            [
                r["kernel"],
                r["call"],
                _us(r["median_us"]),
                _us(r["min_us"]),
                per_solve(cold_calls, r["kernel"]) if "converged" not in r["call"] else "",
                per_solve(warm_calls, r["kernel"]) if "converged" not in r["call"] else "",
                r["info"],
            ]
        )
    headers = ["kernel", "call", "median us", "min us", "calls/cold", "calls/warm", "note"]
    out.append(_table(headers, table, right={2, 3, 4, 5}))
    out.append("")
    out.append(
        _bullet(
            "calls/cold, calls/warm '-': solve_statics does not call it from Python (it runs "
            "inside another kernel: newton_kernel in active_set_kernel, check_kernel and "
            "multipliers_kernel in finish_kernel, loads_kernel and "
            "reduced_hessian_margin_kernel in check_kernel; or only sweep() calls it)."
        )
    )
    out.append("")
    table = []
    for label, sh in (("cold", share["cold"]), ("warm", share["warm"])):
        table.append(
            [
                label,
                str(sh["solves"]),
                _us(sh["mean_us"]),
                _us(sh["median_us"]),
                _us(sh["kernel_us"]),
                _us(sh["python_us"]),
                "-" if sh["python_share"] is None else f"{100 * sh['python_share']:.0f}%",
                _us(sh["profiled_mean_us"]),
                "-"
                if sh["python_share_profiled"] is None
                else f"{100 * sh['python_share_profiled']:.0f}%",
            ]
        )
    headers = [
        "solve_statics",
        "solves",
        "mean us",
        "median us",
        "in kernels us",
        "Python us",
        "Python share",
        "profiled mean us",
        "Python share profiled",
    ]
    out.append(_table(headers, table))
    out.append("")
    out.append(_bullet(kb["note"] + "."))
    out.append("")
    return out


def _busy_line(busy: dict) -> str:
    """The scaling section's line on CPU contention (``--busy``)."""
    n = busy.get("processes", 0)
    if not n:
        return "CPU contention: none added (--busy 0); see the load averages in the machine block."
    shares = busy.get("core_share") or []
    used = ", ".join("?" if x is None else f"{x:.2f}" for x in shares)
    load = ""
    if busy.get("load_average_start") is not None and busy.get("load_average_end") is not None:
        load = (
            f"; 1-min load average {busy['load_average_start'][0]} at the section's start, "
            f"{busy['load_average_end'][0]} at its end (it lags behind a short section)"
        )
    wall = "" if busy.get("wall_s") is None else f" for {busy['wall_s']:.1f} s"
    return (
        f"CPU contention (--busy {n}): {n} busy-loop helper process(es) ran during this "
        f"section only{wall}, using this share of a core each: {used}{load}."
    )


def format_report(report: dict) -> str:
    """The tables of a :func:`run_benchmark` report, as plain text / markdown."""
    cfg = report["config"]
    out = []
    title = "serpentail bench" + (" --quick" if cfg.get("quick") else "")
    if cfg.get("busy"):
        title += f" --busy {cfg['busy']}"
    out.append(f"# {title}")
    out.append("")
    methods = report["methods"]
    cold = methods["serpentail_cold"]
    intro = (
        f"Cases: {cold['cases']} steps of the paper's Section 5 studies"
        + ("" if cfg.get("quick") else " (six are the same baseline command, once per study)")
        + f"; serpentail cold: {cold['repeats']} timed repeat(s) per case after one untimed "
        f"first call."
    )
    first = f"First call (compilation / cache load): {report['first_call_ms']:.0f} ms"
    fresh = report.get("fresh_process")
    if fresh:
        if "error" in fresh:
            first += f"; fresh process: failed ({fresh['error']})"
        else:
            first += (
                f"; in a fresh process: import serpentail {fresh['import_ms']:.0f} ms, "
                f"first solve {fresh['first_solve_ms']:.0f} ms"
            )
    out.append(textwrap.fill(intro + " " + first + ".", width=100))
    out.append("")
    rows = []
    for key, m in methods.items():
        median = _ms(m["median_ms"]) + ("*" if m.get("median_is_mean_per_step") else "")
        ratio = "1 (reference)" if key == "serpentail_cold" else _ratio(m["ratio"])
        rows.append(
            [
                m["method"],
                str(m["cases"]),
                str(m["failures"]),
                str(m["repeats"]),
                median,
                _ms(m["max_ms"]),
                _rate(m["solves_per_s"]),
                ratio,
            ]
        )
    headers = ["method", "cases", "failures", "runs", "median ms", "max ms", "solves/s", "ratio"]
    out.append(_table(headers, rows))
    out.append("")
    skipped = report.get("skipped", {})
    if "mujoco" in skipped and skipped["mujoco"] != "--no-mujoco":
        out.append(MUJOCO_SKIP_MESSAGE)
    for key, reason in skipped.items():
        if reason.startswith("--"):
            out.append(f"{'SLSQP-FD' if key == 'slsqp_fd' else 'MuJoCo'}: not run ({reason})")
    notes = [
        "median/max: over every timed solve (cases x runs); solves/s: timed solves per "
        "second of timed time; ratio: median / serpentail cold median, this run.",
        f"warm rows: the parallel sweep 0 -> {cfg['sweep_to_deg']:g} deg in "
        f"{cfg['sweep_step_deg']:g} deg steps, cases = steps, after an untimed 3-step sweep "
        "and one untimed warm solve (first calls); * sweep(): mean per step (wall time of the "
        "whole call / steps).",
    ]
    if "slsqp_fd" in methods:
        notes.append(
            "SLSQP-FD: scipy SLSQP, 2-point finite-difference gradients, ftol 1e-12, "
            "maxiter 500, from the uniform-bend guess; a failure is an SLSQP failure, an "
            "end point violating a command, or a saddle (not a minimum)."
        )
    if "mujoco" in methods:
        notes.append(
            "MuJoCo: serpentail.mujoco.settle to its default tolerance; one untimed settle "
            "per case first (the model is compiled once per design); first settle in the "
            f"process {methods['mujoco']['first_call_ms']:.0f} ms."
        )
    out += [_bullet(n) for n in notes]
    base = report["baseline_case"]
    parts = [f"serpentail cold median {_ms(base['serpentail_cold']['median_ms'])} ms"]
    if "slsqp_fd" in base:
        parts.append(f"SLSQP-FD {_ms(base['slsqp_fd']['median_ms'])} ms")
    if "mujoco" in base:
        parts.append(f"MuJoCo {_ms(base['mujoco']['median_ms'])} ms")
    out.append(
        _bullet(f"paper baseline case (straight tail, TailDesign.paper()): {', '.join(parts)}.")
    )
    out.append("")

    sc = report["scaling"]
    out.append("## Scaling")
    out.append("")
    out.append(textwrap.fill(sc["note"] + ".", width=100))
    out.append("")
    if sc.get("why"):
        out.append(textwrap.fill(sc["why"] + ".", width=100))
        out.append("")
    commands = sc.get("commands", list(SCALING_COMMANDS))
    has_bl = any(r["slsqp_fd_ms"] is not None for r in sc["sizes"])
    headers = ["subsegments", "joints", "limit deg", "runs"]
    headers += [f"{c} ms" for c in commands] + ["verified"]
    headers += [f"T1-1 {c} N" for c in commands]
    if has_bl:
        headers += [f"SLSQP-FD {c} ms" for c in commands] + ["SLSQP-FD ok"]
    rows = []
    for r in sc["sizes"]:
        cmd = r["commands"]
        row = [
            f"2 x {r['subsegments_per_segment']}",
            str(r["n_joints"]),
            f"{r['joint_limit_deg']:.3g}",
            str(min(cmd[c]["repeats"] for c in commands)),
        ]
        row += [_ms(cmd[c]["median_ms"]) for c in commands]
        row.append("yes" if r["success"] else "NO")
        row += [
            "-" if cmd[c]["tension_1_1_N"] is None else f"{cmd[c]['tension_1_1_N']:.3f}"
            for c in commands
        ]
        if has_bl:
            row += [_ms(cmd[c]["slsqp_fd_ms"]) for c in commands]
            row.append(
                "-" if r["slsqp_fd_success"] is None else ("yes" if r["slsqp_fd_success"] else "NO")
            )
        rows.append(row)
    out.append(_table(headers, rows))
    out.append("")

    def _p(values: dict) -> str:
        return ", ".join(
            f"{'-' if values.get(c) is None else format(values[c], '.2f')} {c}" for c in commands
        )

    if sc["exponent"] is None:
        out.append("time ~ n_joints^p: not enough verified sizes to fit p")
    else:
        out.append(
            f"time ~ n_joints^p: p = {_p(sc['exponents'])}; {sc['exponent']:.2f} on the "
            f"median of both (least squares on log-log, joints {sc['exponent_fit_on']})"
        )
        if len(sc["exponent_fit_on"]) > 2:
            last = sc["exponent_fit_on"][-2:]
            out.append(
                f"between the two largest sizes ({last[0]} and {last[1]} joints): "
                f"p = {_p(sc['exponents_largest_pair'])}"
            )
    if sc.get("slsqp_fd_note"):
        out.append(sc["slsqp_fd_note"])
    out.append("")
    blas = sc.get("blas_limit")
    if blas:
        limited = sc.get("limited_sizes") or []
        where = (
            "here " + ", ".join(f"2 x {n}" for n in limited) if limited else "none of these sizes"
        )
        out.append(
            textwrap.fill(
                f"BLAS limited to one thread in solves of more than {blas['above_joints']} "
                f"joints ({where}; serpentail.kernels.blas_threads_for, threadpoolctl), "
                f"restored after each: entering and leaving the limit "
                f"{_us(blas['median_us'])} us per solve; BLAS threads per library "
                f"{blas['threads_inside']} inside it, {blas['threads_outside']} outside.",
                width=100,
            )
        )
    out.append(textwrap.fill(_busy_line(report.get("busy") or {}), width=100))
    out.append("")

    out.append("## Agreement")
    out.append("")
    rows = []
    for a in report["agreement"]:
        rows.append(
            [
                a["comparison"],
                a["on"],
                str(a["compared"]),
                str(len(a["excluded"])),
                _sci(a["max_angle_deg"]),
                _sci(a["max_tension_N"]),
                a["worst_angle_case"] or "-",
                str(len(a["mirror_images"])),
            ]
        )
    headers = [
        "serpentail",
        "on",
        "cases",
        "excluded",
        "max |dq| deg",
        "max |dT| N",
        "worst |dq| at",
        "mirror",
    ]
    out.append(_table(headers, rows, right={2, 3, 4, 5, 7}))
    out.append("")
    out.append(
        _bullet("cases: where both methods succeeded; excluded: where either failed (below).")
    )
    out.append(
        _bullet(
            "mirror: cases where the two equilibria are mirror images (y -> -y: every gamma "
            "negated, the cables at hole angles +-theta swapped; the same energy, both "
            "correct; MODEL_NOTES, 'Several stable equilibria'). The max columns compare them "
            "as they are."
        )
    )
    for a in report["agreement"]:
        if a["mirror_images"]:
            cases_txt = ", ".join(m["case"] for m in a["mirror_images"])
            out.append(
                _bullet(
                    f"'{a['comparison']}' ({a['on'].split(';')[0]}): mirror images at "
                    f"{cases_txt}; up to the mirror, max |dq| = "
                    f"{_sci(a['max_angle_deg_up_to_mirror'])} deg, max |dT| = "
                    f"{_sci(a['max_tension_N_up_to_mirror'])} N"
                )
            )
    for a in report["agreement"]:
        for e in a["excluded"]:
            diff = ""
            if e["angle_deg"] is not None:
                diff = f" (there |dq| = {e['angle_deg']:.3g} deg, |dT| = {_sci(e['tension_N'])} N)"
            out.append(
                _bullet(
                    f"excluded from '{a['comparison']}': {e['case']}: failed: "
                    f"{', '.join(e['failed'])}{diff}"
                )
            )
    out.append("")
    out.append("Failures per method:")
    for m in methods.values():
        if not m["failures"]:
            out.append(f"- {m['method']}: 0 of {m['cases']}")
            continue
        shown = "; ".join(
            f"{f['case']}" + (f" ({f.get('status')}: {f['message']})" if f.get("message") else "")
            for f in m["failed"][:6]
        )
        more = f"; ... {m['failures'] - 6} more" if m["failures"] > 6 else ""
        out.append(_bullet(f"{m['method']}: {m['failures']} of {m['cases']}: {shown}{more}"))
    bad_scaling = [r for r in sc["sizes"] if not r["success"]]
    for r in bad_scaling:
        for e in r["commands"].values():
            if not e["success"]:
                out.append(_bullet(f"scaling {e['case']}: serpentail failed: {e['message']}"))
    out.append("")

    if report.get("profile"):
        out.append("## Profile")
        out.append("")
        out.append("```")
        out.append(report["profile"])
        out.append("```")
        out.append("")
    kb = report.get("kernel_breakdown")
    if kb:
        out += _format_kernels(kb)

    mach = report["machine"]
    out.append("## Machine")
    out.append("")
    out.append("```")
    versions = ", ".join(
        f"{k} {mach[k] if mach[k] is not None else 'not installed'}"
        for k in ("numpy", "scipy", "numba", "mujoco")
    )
    commit = ""
    if mach.get("git_commit"):
        dirty = ", with uncommitted changes" if mach.get("git_dirty") else ""
        commit = f" (git {mach['git_commit']}{dirty})"
    lines = [
        f"platform   {mach['platform']} ({mach['machine']})",
        f"cpu        {mach['cpu']}, {mach['cores']} cores ({mach['usable_cores']} usable)",
        f"load avg   {mach['load_average']} at start, {mach.get('load_average_end')} at end",
        f"python     {mach['python']}",
        f"serpentail {mach['serpentail']}{commit}",
        f"versions   {versions}",
        f"blas       {mach.get('blas') or 'unknown'}; "
        + (
            ", ".join(f"{k}={v}" for k, v in mach["thread_env"].items())
            if mach.get("thread_env")
            else "no thread variable set (" + ", ".join(THREAD_ENV) + ")"
        ),
        f"busy       {(report.get('busy') or {}).get('processes', 0)} busy-loop helper "
        "process(es) during the scaling section (--busy)",
        f"wall time  {report['wall_s']:.1f} s",
    ]
    pools = mach.get("blas_pools")
    if pools:
        lines.insert(
            -2,
            "blas pools "
            + ", ".join(
                f"{p['loaded_by']}'s {p['prefix']} {p['version']} ({p['num_threads']} threads)"
                for p in pools
            ),
        )
    out += lines
    out.append("```")
    return "\n".join(out)
