"""One run of the benchmark: speed and agreement of the statics, side by side.

:func:`run_benchmark` (the ``serpentail bench`` command) measures, on the same cases and
in the same process:

1. **serpentail cold**: :func:`serpentail.solve_statics` from its default start on every
   step of the paper's Section 5 studies (:func:`~serpentail.bench.cases.section5_cases`),
   and on the paper's baseline command (straight tail) on its own;
2. **serpentail warm**: the parallel bending sweep 0 -> 30 deg in 0.1 deg steps, once
   through :func:`serpentail.sweep` and once as a plain loop
   ``eq = solve_statics(d, L_k, initial=eq)``;
3. **SLSQP-FD**: the naive baseline of :mod:`serpentail.bench.baseline`;
4. **MuJoCo**: :func:`serpentail.mujoco.settle` (skipped when MuJoCo is not installed);
5. **start-up**: ``import serpentail``, ``serpentail --help`` and ``serpentail solve
   --json`` in fresh processes (:mod:`serpentail.bench.startup`);
6. **scaling**: the paper's tail refined to 2 x 3 ... 2 x 48 subsegments
   (:mod:`serpentail.bench.scaling`);
7. **global search**: ``solve_statics(..., search="global")`` against a cold solve on a
   few commands of the paper's tail (:mod:`serpentail.bench.global_search`);
8. **agreement**: the largest angle and tension differences between the methods
   (:mod:`serpentail.bench.agreement`).

:func:`serpentail.bench.report.format_report` turns the report (a JSON-ready ``dict``)
into the tables that the command prints.  Nothing here asserts a time.
"""

from __future__ import annotations

import contextlib
import gc
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..errors import CommandError
from ..statics.solver import solve_statics
from ..studies import Study
from ..sweep import sweep
from .agreement import agreement_row
from .cases import (
    SCALING_SUBSEGMENTS,
    Case,
    baseline_case,
    fine_parallel_study,
    section5_cases,
    study_cases,
)
from .dynamics import run_dynamics
from .global_search import time_global_search
from .inverse import INVERSE_CASES, time_inverse
from .long_sweep import LONG_SWEEP_STEPS, time_long_sweep
from .machine import load_average, machine_info
from .methods import (
    MUJOCO_SKIP_MESSAGE,
    baseline_solve,
    cold_solve,
    mujoco_missing,
    settle_case,
)
from .scaling import run_scaling
from .startup import fresh_process, time_startup
from .timing import Raised, Timings, call, summarize, time_cases
from .workspace import WORKSPACE_SAMPLES, time_workspace

__all__ = ["BenchConfig", "method_summary", "run_benchmark"]


@dataclass(frozen=True)
class BenchConfig:
    """What :func:`run_benchmark` measures, and how often.

    Attributes
    ----------
    repeats : int
        Timed repeats of every cold case and every scaling size (``R``).
    quick : bool
        A smoke run: three cases, one repeat, scaling 2 x 3 and 2 x 6 only, the sweep
        0 -> 2 deg, two start-up runs (see :meth:`quick_config`).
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
        Also time ``import serpentail`` and the first solve inside a new Python process.
    startup : bool
        Also time the start-up commands, each in fresh processes
        (:func:`~serpentail.bench.startup.time_startup`).
    startup_runs : int
        Fresh processes per start-up command.
    first_use : bool
        With ``startup``, also time the first solve with an empty numba cache
        (:func:`~serpentail.bench.startup.time_first_use`; off in the smoke run).
    long_sweep_steps : int
        Steps of the long sweep solved and written to CSV end to end (0: not run;
        :mod:`~serpentail.bench.long_sweep`).
    workspace_samples : int
        Samples of the workspace of the paper's tail, sampled, solved and written end to
        end (0: not run; :mod:`~serpentail.bench.workspace`).
    inverse_cases : int
        Cold inverse targets per kind (tip, COM); 0: the inverse section is not run
        (:mod:`~serpentail.bench.inverse`).
    raise_errors : bool
        Let an exception of a method propagate (``--debug``) instead of counting it as
        that case's failure.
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
    startup: bool = True
    startup_runs: int = 5
    first_use: bool = True
    long_sweep_steps: int = LONG_SWEEP_STEPS
    workspace_samples: int = WORKSPACE_SAMPLES
    raise_errors: bool = False
    inverse_cases: int = INVERSE_CASES

    def __post_init__(self) -> None:
        """Check the counts, the scaling sizes and the sweep."""
        for key in ("repeats", "baseline_repeats", "mujoco_repeats", "startup_runs"):
            value = getattr(self, key)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise CommandError(f"{key} = {value!r}: need an integer >= 1")
        steps = self.long_sweep_steps
        if not isinstance(steps, (int, np.integer)) or isinstance(steps, bool) or steps < 0:
            raise CommandError(f"long_sweep_steps = {steps!r}: need an integer >= 0")
        ws = self.workspace_samples
        if not isinstance(ws, (int, np.integer)) or isinstance(ws, bool) or ws < 0:
            raise CommandError(f"workspace_samples = {ws!r}: need an integer >= 0")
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
        """Configure the smoke run: 3 cases, R = 1, scaling 2 x 3 and 2 x 6, sweep 0 -> 2 deg.

        Parameters
        ----------
        **changes
            Fields to change from the smoke run's.

        Returns
        -------
        BenchConfig
        """
        base = cls(
            repeats=1,
            quick=True,
            scaling_subsegments=(3, 6),
            sweep_to_deg=2.0,
            baseline_repeats=1,
            mujoco_repeats=1,
            time_budget_s=2.0,
            startup_runs=2,
            first_use=False,
            long_sweep_steps=2000,
            workspace_samples=256,
            inverse_cases=3,
        )
        return replace(base, **changes)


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


def method_summary(
    label: str, cases: Sequence[Case], timings: Timings, ref_ms: float | None, **extra
) -> dict:
    """Summarize one method for the report: failures, timing summary and per-case rows.

    Parameters
    ----------
    label : str
        The method's name in the tables.
    cases : sequence of Case
        The cases it was timed on.
    timings : Timings
        Its times and results (:func:`~serpentail.bench.timing.time_cases`).
    ref_ms : float or None
        serpentail cold's median [ms], for ``ratio``.
    **extra
        Further keys.

    Returns
    -------
    dict
        ``method``, ``cases``, ``failures``, ``failed``, the keys of
        :func:`~serpentail.bench.timing.summarize`, ``repeats``, ``extra`` and
        ``per_case``.
    """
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


def _rate(x) -> str:
    return "-" if x is None else (f"{x:.3g}" if x < 1000 else f"{x:.0f}")


def _step_failures(study: Study, results: Sequence) -> list[dict]:
    return [
        {"case": f"{study.name} {study.values[k]:g} deg", "status": r.status, "message": r.message}
        for k, r in enumerate(results)
        if not r.success
    ]


def _warm_sweep(study: Study, config: BenchConfig, ref_ms: float, log) -> tuple[dict, list]:
    """Time the sweep through :func:`serpentail.sweep`: its entry and per-step results."""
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
    call(run_sweep, min(3, n), raise_errors=config.raise_errors)
    if n > 1:
        call(warm_step, raise_errors=config.raise_errors)
    first_ms = (time.perf_counter() - t0) * 1e3
    while True:
        t0 = time.perf_counter()
        sweep_res = call(run_sweep, raise_errors=config.raise_errors)
        runs.append(time.perf_counter() - t0)
        if isinstance(sweep_res, Raised):
            break
        if len(runs) >= config.repeats or sum(runs) >= config.time_budget_s:
            break
    if isinstance(sweep_res, Raised):
        results = [sweep_res] * n
        failed = [{"case": "every step", "status": "error", "message": sweep_res.message}]
        timing, extra = summarize(np.zeros(0)), {}
    else:
        results = list(sweep_res.results)
        failed = _step_failures(study, results)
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
    row = {
        "method": "serpentail warm, sweep()",
        "cases": n,
        "failures": n if isinstance(sweep_res, Raised) else len(failed),
        "failed": failed,
        **timing,
        "median_is_mean_per_step": True,
        "repeats": len(runs),
        **extra,
    }
    log(f"  sweep(): {len(runs)} run(s), {_rate(row['solves_per_s'])} solves/s")
    return row, results


def _warm_loop(study: Study, config: BenchConfig, ref_ms: float, log) -> tuple[dict, list]:
    """Time the loop ``eq = solve_statics(d, L_k, initial=eq)``: its entry and results."""
    n = len(study.values)
    step_times: list[list[float]] = []
    results: list = []
    total = 0.0
    for _ in range(config.repeats):
        eq = None
        times, results = [], []
        for k in range(n):
            t0 = time.perf_counter()
            eq = call(
                solve_statics,
                study.designs[k],
                study.lengths_m[k],
                eq,
                raise_errors=config.raise_errors,
            )
            times.append(time.perf_counter() - t0)
            results.append(eq)
            if isinstance(eq, Raised):
                eq = None  # the next step starts cold
        step_times.append(times)
        total += sum(times)
        if total >= config.time_budget_s:
            break
    failed = _step_failures(study, results)
    row = {
        "method": "serpentail warm, loop initial=eq",
        "cases": n,
        "failures": len(failed),
        "failed": failed,
        **summarize(np.array(step_times).ravel(), ref_ms),
        "repeats": len(step_times),
    }
    log(f"  loop: {len(step_times)} run(s), {_rate(row['solves_per_s'])} solves/s")
    return row, results


def _first_call(report: dict, base: Case, config: BenchConfig, log) -> None:
    """Time the first solve (compilation or cache load), a fresh process, the start-up."""
    log("bench: first call (compilation / caches) ...")
    t0 = time.perf_counter()
    first = call(cold_solve, base, raise_errors=config.raise_errors)
    report["first_call_ms"] = (time.perf_counter() - t0) * 1e3
    report["first_call_success"] = bool(first.success)
    report["first_call_message"] = str(first.message)
    if config.fresh_process:
        log("bench: import and first solve in a fresh process ...")
        report["fresh_process"] = fresh_process()
    if config.startup:
        log(f"bench: start-up, {config.startup_runs} fresh process(es) per command ...")
        report["startup"] = time_startup(config.startup_runs, log, config.first_use)


def _baseline_section(report, methods, cases, base, ref, config, log) -> list | None:
    """SLSQP-FD on the cases and the baseline command; its results (None when skipped)."""
    if not config.baseline:
        report["skipped"]["slsqp_fd"] = "--no-baseline"
        return None
    log(f"bench: SLSQP-FD baseline, {len(cases)} cases x {config.baseline_repeats} ...")
    call(baseline_solve, base, raise_errors=config.raise_errors)  # untimed first call
    timings = time_cases(
        baseline_solve,
        cases,
        config.baseline_repeats,
        progress=log,
        label="SLSQP-FD",
        raise_errors=config.raise_errors,
    )
    methods["slsqp_fd"] = method_summary("SLSQP-FD (naive)", cases, timings, ref)
    base_t = time_cases(
        baseline_solve, [base], config.baseline_repeats, raise_errors=config.raise_errors
    )
    report["baseline_case"]["slsqp_fd"] = method_summary("SLSQP-FD", [base], base_t, ref)
    log(f"  SLSQP-FD median {methods['slsqp_fd']['median_ms']:.1f} ms")
    return timings.results


def _mujoco_section(report, methods, cases, base, ref, config, log) -> list | None:
    """MuJoCo settling on the cases and the baseline command; its results (or None)."""
    if not config.mujoco:
        report["skipped"]["mujoco"] = "--no-mujoco"
        return None
    missing = mujoco_missing()
    if missing is not None:
        report["skipped"]["mujoco"] = f"mujoco not installed ({missing})"
        log(MUJOCO_SKIP_MESSAGE)
        return None
    log(f"bench: MuJoCo settle, {len(cases)} cases x {config.mujoco_repeats} ...")
    t0 = time.perf_counter()
    call(settle_case, base, raise_errors=config.raise_errors)
    first = (time.perf_counter() - t0) * 1e3
    timings = time_cases(
        settle_case,
        cases,
        config.mujoco_repeats,
        warmup_each=True,
        progress=log,
        label="MuJoCo",
        raise_errors=config.raise_errors,
    )
    methods["mujoco"] = method_summary(
        "MuJoCo settle", cases, timings, ref, first_call_ms=first, warmup_each=True
    )
    base_t = time_cases(
        settle_case,
        [base],
        config.mujoco_repeats,
        warmup_each=True,
        raise_errors=config.raise_errors,
    )
    report["baseline_case"]["mujoco"] = method_summary("MuJoCo", [base], base_t, ref)
    return timings.results


def _agreements(cases, cold, shared, shared_cases, shared_cold, warm, others) -> list[dict]:
    """Build the agreement rows: cold vs warm on the shared steps, cold vs the others."""
    rows = [
        agreement_row(
            f"cold vs {label}",
            "the sweep's 1-deg steps",
            shared_cold,
            [results[k] for k in shared],
            shared_cases,
            label,
        )
        for label, results in warm.items()
    ]
    on = {
        "SLSQP-FD": "Section 5",
        "MuJoCo": "Section 5; soft-constraint compliance, see docs/mujoco.md",
    }
    for label, results in others.items():
        if results is not None:
            rows.append(agreement_row(f"cold vs {label}", on[label], cold, results, cases, label))
    return rows


def run_benchmark(
    config: BenchConfig | None = None,
    log: Callable[[str], None] | None = None,
    *,
    scaling_context: contextlib.AbstractContextManager | None = None,
) -> dict:
    """Run every measurement of the benchmark; returns the report (JSON-ready ``dict``).

    Parameters
    ----------
    config : BenchConfig, optional
        Default: the full run (``BenchConfig()``).
    log : callable, optional
        Receives progress lines (the command sends them to stderr).
    scaling_context : context manager, optional
        Entered around the scaling section only (the developer's ``--busy N`` of
        ``benchmarks/run.py`` loads the CPU there).

    Returns
    -------
    dict
        ``config``, ``machine``, ``first_call_ms``, ``fresh_process``, ``startup``,
        ``methods`` (one entry per method: cases, failures, median/max ms, solves/s, ratio
        to serpentail cold, per-case times), ``baseline_case``, ``scaling``,
        ``agreement``, ``long_sweep``, ``workspace``, ``skipped`` (method -> reason) and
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
    _first_call(report, base, config, log)

    log(f"bench: serpentail cold, {len(cases)} cases x {config.repeats} ...")
    cold_t = time_cases(
        cold_solve,
        cases,
        config.repeats,
        progress=log,
        label="serpentail cold",
        raise_errors=config.raise_errors,
    )
    cold = method_summary("serpentail cold", cases, cold_t, None)
    ref = cold["median_ms"]
    cold["ratio"] = 1.0
    methods = {"serpentail_cold": cold}
    base_t = time_cases(cold_solve, [base], config.repeats, raise_errors=config.raise_errors)
    report["baseline_case"] = {
        "case": base.name,
        "serpentail_cold": method_summary("serpentail cold", [base], base_t, ref),
    }

    study = fine_parallel_study(config.sweep_to_deg, config.sweep_step_deg)
    log(f"bench: serpentail warm, {len(study.values)}-step sweep ...")
    methods["serpentail_warm_sweep"], sweep_results = _warm_sweep(study, config, ref, log)
    methods["serpentail_warm_loop"], loop_results = _warm_loop(study, config, ref, log)
    shared = [k for k, v in enumerate(study.values) if abs(v - round(v)) < 1e-9]
    shared_cases = study_cases(study, shared)
    log(f"bench: serpentail cold on the {len(shared)} shared 1-deg steps of the sweep ...")
    shared_cold = [call(cold_solve, c, raise_errors=config.raise_errors) for c in shared_cases]

    baseline_results = _baseline_section(report, methods, cases, base, ref, config, log)
    mujoco_results = _mujoco_section(report, methods, cases, base, ref, config, log)
    report["methods"] = methods

    log(f"bench: scaling, 2 x {list(config.scaling_subsegments)} subsegments ...")
    with scaling_context or contextlib.nullcontext():
        report["scaling"], scaling_agree = run_scaling(config, log)

    if config.inverse_cases:
        log(f"bench: inverse statics, {config.inverse_cases} cold targets per kind ...")
        report["inverse"] = time_inverse(
            config.inverse_cases, 20 if config.quick else 200, repeats=min(config.repeats, 3)
        )
    if config.long_sweep_steps:
        log(f"bench: long sweep, {config.long_sweep_steps} steps to CSV ...")
        report["long_sweep"] = time_long_sweep(config.long_sweep_steps, log)
    report["global_search"] = time_global_search(config.quick, log=log)

    if config.mujoco:
        report["dynamics"] = run_dynamics(1 if config.quick else 3, log)

    if config.workspace_samples:
        log(f"bench: workspace, {config.workspace_samples} samples, end to end ...")
        report["workspace"] = time_workspace(config.workspace_samples, log)
    warm = {"warm sweep()": sweep_results, "warm loop": loop_results}
    others = {"SLSQP-FD": baseline_results, "MuJoCo": mujoco_results}
    agree = _agreements(cases, cold_t.results, shared, shared_cases, shared_cold, warm, others)
    report["agreement"] = agree + scaling_agree
    report["machine"]["load_average_end"] = load_average()
    report["wall_s"] = time.perf_counter() - t_start
    return report
