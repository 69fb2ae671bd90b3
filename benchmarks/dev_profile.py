"""Where the time goes, for ``python benchmarks/run.py --profile``.

A cProfile of cold solves (:func:`profile_cold_solves`), the time of every compiled
kernel called on its own (:func:`kernel_breakdown`; cProfile cannot see inside them),
and the split of cold and warm solves into kernels and the Python layer
(:func:`python_share`); :func:`profile_report` runs all three, :func:`format_profile`
prints them.
"""

from __future__ import annotations

import cProfile
import importlib
import io
import os
import pstats
import textwrap
import time
from collections.abc import Callable, Sequence

import numpy as np

from serpentail.bench.cases import Case, fine_parallel_study
from serpentail.bench.methods import cold_solve, warm_solve
from serpentail.bench.report import bullet, fmt_us, markdown_table
from serpentail.bench.timing import call, median_call_us
from serpentail.statics.kkt import constraint_normals
from serpentail.statics.solver import solve_statics
from serpentail.studies import Study

__all__ = [
    "KERNEL_MODULES",
    "KERNEL_STEP",
    "profile_cold_solves",
    "python_share",
    "kernel_breakdown",
    "profile_report",
    "format_profile",
]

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
        call(fn, item)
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
    """The ``top`` functions of ``n_solves`` cold solves (cycling through ``cases``), by
    cumulative time, then by internal time (``tottime``)."""
    stats = _profile(cold_solve, cases, n_solves)
    return _top_text(stats, f"cProfile of {n_solves} cold solves", top)


def python_share(stats: pstats.Stats, n_solves: int, unprofiled_s: Sequence[float]) -> dict:
    """Split the time of profiled solves into compiled kernels and the Python layer.

    cProfile sees a call of a compiled kernel as one function (the dispatcher); its
    cumulative time (the compiled code, argument unboxing and the boxing of the results,
    ``_numba_unpickle`` included) is the kernel's.  Everything else is the Python layer.
    The profiler slows Python code much more than the kernels, so the Python layer's share
    is also estimated against the solves timed without the profiler: ``Python ~ mean
    unprofiled solve - kernel time per solve``.

    Returns ``solves``, ``mean_us`` / ``median_us`` (unprofiled), ``profiled_mean_us``,
    ``kernel_us`` (per solve), ``python_us`` and ``python_share`` (unprofiled estimate),
    ``python_share_profiled``, and ``calls``: kernel name -> calls per solve.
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


def _kernel_inputs() -> dict:
    """The arguments the solver passes its kernels at :data:`KERNEL_STEP` of the sweep."""
    from serpentail.kernels import kernel_params
    from serpentail.kernels.energy import evaluate_kernel, lagrangian_hessian_kernel
    from serpentail.statics.equilibrium import Tolerances

    study = fine_parallel_study(30.0, 0.1)
    k = KERNEL_STEP
    design = study.designs[k]
    tol = Tolerances()
    lcmd = np.ascontiguousarray(study.lengths_m[k], dtype=float)
    prev = solve_statics(study.designs[k - 1], study.lengths_m[k - 1])
    eq = solve_statics(design, lcmd, initial=prev)
    if not (prev.success and eq.success):
        raise RuntimeError(f"kernel_breakdown: the solve at step {k} failed: {eq.message}")
    x = {"study": study, "design": design, "params": kernel_params(design), "tol": tol}
    x.update(lcmd=lcmd, q=np.ascontiguousarray(eq.q, dtype=float))
    x.update(taut=np.asarray(eq.taut, dtype=np.bool_), stops=np.asarray(eq.stop_sign, np.int64))
    x["tensions"] = np.ascontiguousarray(eq.tensions_N, dtype=float)
    x["reactions"] = np.ascontiguousarray(eq.stop_reactions_Nm, dtype=float)
    x["q_prev"] = np.ascontiguousarray(prev.q, dtype=float)
    x["taut_prev"] = np.asarray(prev.taut, dtype=np.bool_)
    x["stops_prev"] = np.asarray(prev.stop_sign, dtype=np.int64)
    energy, grad, hess, lengths, jac, blocks = evaluate_kernel(x["q"], x["params"], 2)
    x.update(grad=grad, hess=hess, lengths=lengths, jac=jac, blocks=blocks)
    x["normals"] = np.ascontiguousarray(constraint_normals(jac, x["taut"], x["stops"]), dtype=float)
    x["hl"] = lagrangian_hessian_kernel(hess, blocks, x["tensions"])
    x["max_changes"] = 4 * (design.n_cables + design.n_joints)
    x["tols"] = (tol.equilibrium_Nm, tol.length_m, tol.multiplier, tol.limit_rad)
    start = solve_statics(study.designs[0], study.lengths_m[0])
    x["sweep_args"] = (
        np.ascontiguousarray(start.q, dtype=float),
        np.asarray(start.taut, dtype=np.bool_),
        np.asarray(start.stop_sign, dtype=np.int64),
        np.ascontiguousarray(study.lengths_m[1:], dtype=float),
        x["params"],
        np.array([*x["tols"], tol.strong_multiplier, tol.stability]),
        x["max_changes"],
    )
    return x


def _kernel_specs(x: dict) -> list[tuple]:
    """``(name, what it computes, kernel, arguments, note)`` of every kernel timed."""
    from serpentail.kernels.check import check_kernel, finish_kernel
    from serpentail.kernels.energy import evaluate_kernel, lagrangian_hessian_kernel
    from serpentail.kernels.guess import uniform_bend_guess_kernel
    from serpentail.kernels.linalg import (
        multipliers_kernel,
        null_space_kernel,
        reduced_hessian_margin_kernel,
    )
    from serpentail.kernels.loads import loads_kernel
    from serpentail.kernels.newton import active_set_kernel, guess_active_set_kernel, newton_kernel

    q, lcmd, p, tols, tol = x["q"], x["lcmd"], x["params"], x["tols"], x["tol"]
    taut, stops, tensions = x["taut"], x["stops"], x["tensions"]
    prev = (x["q_prev"], x["taut_prev"], x["stops_prev"])
    arr, design = x["design"].arrays, x["design"]
    n_a, n_j = x["normals"].shape[0], design.n_joints
    status = {0: "converged", 1: "failed", 2: "hit a stop"}
    warm = newton_kernel(*prev, lcmd, p, *tols[:2], 60)
    conv = newton_kernel(q, taut, stops, lcmd, p, *tols[:2], 60)
    aset = active_set_kernel(
        prev[0], prev[1].copy(), prev[2].copy(), lcmd, p, *tols, x["max_changes"]
    )
    check_args = (q, lcmd, tensions, taut, stops, x["reactions"], x["hess"], x["blocks"],
                  x["lengths"], x["jac"], p, tol.strong_multiplier)  # fmt: skip
    guess_args = (lcmd, p, np.asarray(arr.sub_segment, dtype=np.int64),
                  np.asarray(arr.cable_segment, dtype=np.int64), design.n_segments)  # fmt: skip
    return [
        ("energy.evaluate_kernel", "V, grad, Hessian, L, J, cable Hessian blocks (order 2)",
         evaluate_kernel, (q, p, 2), ""),
        ("energy.lagrangian_hessian_kernel", "Hessian of V + sum T d2L",
         lagrangian_hessian_kernel, (x["hess"], x["blocks"], tensions), ""),
        ("loads.loads_kernel", "force recursion: joint moments, mount wrench, COM, tip",
         loads_kernel, (q, tensions, p), ""),
        ("check.check_kernel", "the self-check of a result (loads, residuals, stability)",
         check_kernel, check_args, ""),
        ("check.finish_kernel", "the result at the solution: evaluation, multipliers, self-check",
         finish_kernel, (q, lcmd, taut, stops, p, tol.strong_multiplier), ""),
        ("linalg.multipliers_kernel", f"tensions and reactions ({n_a} normals)",
         multipliers_kernel, (x["grad"], x["normals"]), ""),
        ("linalg.null_space_kernel", f"null space of the {n_a} x {n_j} active normals",
         null_space_kernel, (x["normals"], n_j), ""),
        ("linalg.reduced_hessian_margin_kernel", "stability margin on that null space",
         reduced_hessian_margin_kernel, (x["hl"], x["normals"]), ""),
        ("guess.uniform_bend_guess_kernel", "the cold start (uniform bend meeting lcmd)",
         uniform_bend_guess_kernel, guess_args, ""),
        ("newton.guess_active_set_kernel", "active set read off the start (pruned, NNLS)",
         guess_active_set_kernel, (prev[0], lcmd, p, 1e-7, 1e-7, True), ""),
        ("newton.newton_kernel", "warm 0.1 deg step, fixed active set", newton_kernel,
         (*prev, lcmd, p, *tols[:2], 60), f"{warm[2]} iterations, {status[int(warm[3])]}"),
        ("newton.newton_kernel", "at the converged point (residual test only)", newton_kernel,
         (q, taut, stops, lcmd, p, *tols[:2], 60),
         f"{conv[2]} iterations, {status[int(conv[3])]}"),
        ("newton.active_set_kernel", "warm 0.1 deg step, with active-set changes",
         active_set_kernel, (*prev, lcmd, p, *tols, x["max_changes"]),
         f"{aset[4]} iterations, {'ok' if aset[3] else 'failed'}"),
    ]  # fmt: skip


def kernel_breakdown(calls: int = 2000, sweep_calls: int = 20) -> list[dict]:
    """The time of each compiled kernel called on its own, on the paper's tail.

    At step :data:`KERNEL_STEP` (parallel bend 15.0 deg) of the parallel sweep 0 -> 30 deg
    in 0.1 deg steps, with the arguments that :mod:`serpentail.statics.solver`,
    :mod:`serpentail.statics.verification` and :mod:`serpentail.sweep` pass: the converged
    solution ``q``, its taut cables (bool), stop signs (int64) and tensions, contiguous
    float arrays.  Each kernel is compiled (or loaded from the cache) by a first call,
    then called ``calls`` times (``sweep_calls`` for the whole sweep), each call timed.

    Returns one dict per kernel: ``kernel``, ``call`` (what it computes, with which
    arguments), ``median_us``, ``min_us``, ``calls``, ``info`` and ``at``; the whole-sweep
    row also ``per_step_us``.
    """
    from serpentail.kernels.sweep import warm_sweep_kernel

    x = _kernel_inputs()
    rows = []
    for name, what, fn, args, info in _kernel_specs(x):
        median, low = median_call_us(fn, args, calls)
        rows.append({"kernel": name, "call": what, "median_us": median, "min_us": low,
                     "calls": calls, "info": info})  # fmt: skip
    done, _ = warm_sweep_kernel(*x["sweep_args"])
    median, low = median_call_us(warm_sweep_kernel, x["sweep_args"], sweep_calls)
    steps = x["sweep_args"][3].shape[0]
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
    n_taut, n_stops = int(x["taut"].sum()), int(np.count_nonzero(x["stops"]))
    at = f"paper tail, parallel {x['study'].values[KERNEL_STEP]:g} deg "
    at += f"({n_taut} taut cables, {n_stops} stops)"
    for row in rows:
        row["at"] = at
    return rows


def _warm_chain(study: Study, n_solves: int) -> list[tuple]:
    """``(design, lengths, previous result)`` of ``n_solves`` warm steps of ``study``."""
    items, eq = [], solve_statics(study.designs[0], study.lengths_m[0])
    for k in range(1, min(n_solves, len(study.values) - 1) + 1):
        items.append((study.designs[k], study.lengths_m[k], eq))
        eq = solve_statics(study.designs[k], study.lengths_m[k], initial=eq)
    return items


def _share(fn: Callable, items: Sequence, n: int) -> tuple[pstats.Stats, dict]:
    stats = _profile(fn, items, n)
    unprof = []
    for k in range(n):
        t0 = time.perf_counter()
        call(fn, items[k % len(items)])
        unprof.append(time.perf_counter() - t0)
    return stats, python_share(stats, n, unprof)


def profile_report(cases: Sequence[Case], n_solves: int, quick: bool, log=None) -> dict:
    """Everything ``--profile`` adds: ``text`` (cProfile's top functions of the cold
    solves), ``kernels`` (:func:`kernel_breakdown`), ``python_share`` with ``cold`` and
    ``warm`` (:func:`python_share`) and ``note``."""
    log = log or (lambda line: None)
    chain = _warm_chain(fine_parallel_study(30.0, 0.1), n_solves)
    for case in cases:  # compilation and cache loads stay out of the profiles
        call(cold_solve, case)
    call(warm_solve, chain[0])
    log(f"bench: cProfile of {n_solves} cold and {len(chain)} warm solves ...")
    cold_stats, cold = _share(cold_solve, cases, n_solves)
    _, warm = _share(warm_solve, chain, len(chain))
    log("bench: compiled kernels, one at a time ...")
    kernels = kernel_breakdown(calls=200 if quick else 2000, sweep_calls=5 if quick else 20)
    return {
        "text": _top_text(cold_stats, f"cProfile of {n_solves} cold solves", 20),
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


def _share_table(share: dict) -> str:
    table = []
    for label in ("cold", "warm"):
        sh = share[label]
        prof = sh["python_share_profiled"]
        table.append(
            [label, str(sh["solves"]), fmt_us(sh["mean_us"]), fmt_us(sh["median_us"]),
             fmt_us(sh["kernel_us"]), fmt_us(sh["python_us"]),
             "-" if sh["python_share"] is None else f"{100 * sh['python_share']:.0f}%",
             fmt_us(sh["profiled_mean_us"]), "-" if prof is None else f"{100 * prof:.0f}%"]
        )  # fmt: skip
    headers = ["solve_statics", "solves", "mean us", "median us", "in kernels us", "Python us",
               "Python share", "profiled mean us", "Python share profiled"]  # fmt: skip
    return markdown_table(headers, table)


def format_kernels(kb: dict) -> list[str]:
    """The kernel table and the Python layer's share (``--profile``)."""
    rows = kb["kernels"]
    out = ["## Compiled kernels", ""]
    out.append(
        textwrap.fill(
            "cProfile cannot see inside the compiled (numba) kernels, so each is timed on "
            f"its own: {rows[0]['at']}; after compilation, median of {rows[0]['calls']} "
            "calls (the sweep row: of fewer calls of the whole sweep). calls/solve: how "
            "often a cold / warm solve_statics called it (cProfile).",
            width=100,
        )
    )
    share = kb["python_share"]
    cold_calls, warm_calls = share["cold"]["calls"], share["warm"]["calls"]

    def per_solve(calls: dict, r: dict) -> str:
        if "converged" in r["call"]:
            return ""
        return "-" if r["kernel"] not in calls else f"{calls[r['kernel']]:.3g}"

    table = [
        [r["kernel"], r["call"], fmt_us(r["median_us"]), fmt_us(r["min_us"]),
         per_solve(cold_calls, r), per_solve(warm_calls, r), r["info"]]
        for r in rows
    ]  # fmt: skip
    headers = ["kernel", "call", "median us", "min us", "calls/cold", "calls/warm", "note"]
    out += ["", markdown_table(headers, table, right={2, 3, 4, 5}), ""]
    out.append(
        bullet(
            "calls/cold, calls/warm '-': solve_statics does not call it from Python (it runs "
            "inside another kernel: newton_kernel in active_set_kernel, check_kernel and "
            "multipliers_kernel in finish_kernel, loads_kernel and "
            "reduced_hessian_margin_kernel in check_kernel; or only sweep() calls it)."
        )
    )
    out += ["", _share_table(share), "", bullet(kb["note"] + "."), ""]
    return out


def format_profile(report: dict) -> list[str]:
    """The ``## Profile`` section (cProfile text) and :func:`format_kernels`."""
    out = []
    if report.get("profile"):
        out += ["## Profile", "", "```", report["profile"], "```", ""]
    if report.get("kernel_breakdown"):
        out += format_kernels(report["kernel_breakdown"])
    return out
