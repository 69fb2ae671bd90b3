"""The scaling section: cold solves on the paper's tail refined to 2 x 3 ... 2 x 48.

:func:`run_scaling` times both commands of :func:`~serpentail.bench.cases.scaling_cases`
at every size (and the SLSQP-FD baseline on the smallest ones), fits the exponent ``p``
of ``time ~ n_joints^p`` (:func:`fit_exponent`) and measures what limiting BLAS to one
thread costs in the large solves (:func:`blas_limit_overhead`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from ..kernels.linalg import LAPACK_MIN_SIZE
from .agreement import agreement_row
from .cases import SCALING_COMMANDS, SCALING_SEGMENT_BEND_DEG, SCALING_WHY, Case, scaling_cases
from .methods import baseline_solve, cold_solve
from .timing import median_call_us, time_cases

__all__ = ["SCALING_NOTE", "fit_exponent", "blas_limit_overhead", "run_scaling"]

_B, _G = SCALING_SEGMENT_BEND_DEG
#: What the scaling table shows (printed and in JSON).
SCALING_NOTE = (
    "The paper's tail refined to 2 segments x n subsegments: with f = 3/n, the "
    "subsegment lengths, spring anchor offsets and rest length, tip COM offset, disk, "
    "tip-disk and joint-center masses and the joint limit are the paper's times f, each "
    "segment's spring stiffness the paper's divided by f, hole and spring radii the "
    "paper's; so the tail stays 480 mm long. Commands: 'bent', a uniform bend with "
    f"segment totals beta {_B[0]:+g} / {_B[1]:+g} deg and gamma {_G[0]:+g} / {_G[1]:+g} deg "
    "spread equally over the segment's joints (lengths from cable_lengths()), and "
    "'straight', the straight tail's cable lengths; cold solve, median of the runs. T1-1: "
    "the tension of cable 1-1 found (it settles as n grows: the same tail)"
)


def fit_exponent(sizes, seconds) -> float:
    """Fit the exponent ``p`` of ``seconds ~ c * sizes^p`` by least squares on log-log axes.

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


def _fit_or_none(sizes: Sequence[float], times: Sequence[float]) -> float | None:
    """Fit :func:`fit_exponent`, or None with fewer than two distinct sizes."""
    if len(set(sizes)) < 2:
        return None
    return fit_exponent(sizes, times)


def _blas_threads() -> list[int]:
    """Count the threads of every BLAS library loaded in the process (threadpoolctl)."""
    try:
        from threadpoolctl import threadpool_info

        info = threadpool_info()
    except Exception:
        return []
    return [i.get("num_threads") for i in info if i.get("user_api") == "blas"]


def blas_limit_overhead(n_joints: int, calls: int = 200) -> dict:
    """Measure what :func:`serpentail.kernels.blas_threads_for` costs at ``n_joints``.

    Parameters
    ----------
    n_joints : int
        The solve's size (joint angles).
    calls : int
        Timed calls.

    Returns
    -------
    dict
        ``n_joints``, ``limited`` (whether BLAS is limited to one thread for a solve of
        that size: more than :data:`serpentail.kernels.linalg.LAPACK_MIN_SIZE` joints),
        ``above_joints`` (that size), ``threads_inside`` / ``threads_outside`` (BLAS
        threads of each loaded library inside the limit and after it) and ``median_us``
        (entering and leaving the limit once, median of ``calls``) [us].
    """
    from ..kernels import blas_threads_for

    with blas_threads_for(n_joints):
        inside = _blas_threads()
    outside = _blas_threads()

    def enter_and_leave():
        with blas_threads_for(n_joints):
            pass

    median, _ = median_call_us(enter_and_leave, (), calls)
    return {
        "n_joints": int(n_joints),
        "limited": n_joints > LAPACK_MIN_SIZE,
        "above_joints": LAPACK_MIN_SIZE,
        "threads_inside": inside,
        "threads_outside": outside,
        "median_us": median,
    }


def _scaling_command(case: Case, config, with_baseline: bool) -> tuple[dict, list]:
    """Time one scaling command cold (and with SLSQP-FD); its row entry and results."""
    t = time_cases(
        cold_solve,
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
            baseline_solve, [case], config.baseline_repeats, raise_errors=config.raise_errors
        )
        entry["slsqp_fd_ms"] = float(np.median(tb.seconds[0])) * 1e3
        entry["slsqp_fd_success"] = bool(tb.results[0].success)
        results.append(tb.results[0])
    return entry, results


def _size_row(n: int, cases: list[Case], commands: dict, with_baseline: bool) -> dict:
    """Build the scaling table's row of size ``2 x n`` from its commands' entries."""
    design = cases[0].design
    pooled = [x for e in commands.values() for x in e["times_ms"]]
    row = {
        "subsegments_per_segment": n,
        "n_joints": design.n_joints,
        "tail_length_mm": float(2 * n * (design.disk_to_joint_m + design.joint_to_disk_m) * 1e3),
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
    return row


def _size_line(n: int, commands: dict, with_baseline: bool) -> str:
    msg = f"  2 x {n}: " + ", ".join(f"{c} {e['median_ms']:.1f} ms" for c, e in commands.items())
    if with_baseline:
        msg += "; SLSQP-FD " + ", ".join(
            f"{c} {e['slsqp_fd_ms']:.0f} ms" for c, e in commands.items()
        )
    return msg


def _summary(rows: list[dict], sizes: list[int], config) -> dict:
    """Build the scaling section's report: its rows, exponents, BLAS limit and notes."""
    ok = [r for r in rows if r["success"]]
    exponents, largest_pair = {}, {}
    for command in SCALING_COMMANDS:
        good = [r for r in rows if r["commands"][command]["success"]]
        joints = [r["n_joints"] for r in good]
        times = [r["commands"][command]["median_ms"] for r in good]
        exponents[command] = _fit_or_none(joints, times)
        largest_pair[command] = _fit_or_none(joints[-2:], times[-2:])
    skipped = [n for n in sizes if n > config.baseline_scaling_max]
    slsqp_note = None
    if config.baseline and skipped:
        slsqp_note = (
            f"SLSQP-FD only up to 2 x {config.baseline_scaling_max} subsegments "
            f"(not run for {', '.join(f'2 x {n}' for n in skipped)}: too slow)"
        )
    largest = max(r["n_joints"] for r in rows)
    return {
        "note": SCALING_NOTE,
        "why": SCALING_WHY,
        "commands": list(SCALING_COMMANDS),
        "segment_bend_deg": {"beta": list(_B), "gamma": list(_G)},
        "sizes": rows,
        "exponent": _fit_or_none([r["n_joints"] for r in ok], [r["median_ms"] for r in ok]),
        "exponent_fit_on": [r["n_joints"] for r in ok],
        "exponents": exponents,
        "exponents_largest_pair": largest_pair,
        "blas_limit": blas_limit_overhead(largest, calls=50 if config.quick else 200),
        "limited_sizes": [
            r["subsegments_per_segment"] for r in rows if r["n_joints"] > LAPACK_MIN_SIZE
        ],
        "slsqp_fd_note": slsqp_note,
    }


def run_scaling(config, log: Callable[[str], None]) -> tuple[dict, list]:
    """Time cold solves of every scaling command at every size of ``config``.

    Parameters
    ----------
    config : BenchConfig
        ``scaling_subsegments``, ``repeats``, ``time_budget_s``, ``baseline``,
        ``baseline_scaling_max``, ``baseline_repeats``, ``quick``, ``raise_errors``.
    log : callable
        Receives one progress line per size.

    Returns
    -------
    scaling : dict
        The report's ``scaling`` section.
    agreement : list of dict
        The SLSQP-FD agreement row on the sizes where it ran (empty without it).
    """
    sizes = list(config.scaling_subsegments)
    rows, cold_res, base_res, base_cases = [], [], [], []
    for n in sizes:
        cases = scaling_cases(n)
        with_baseline = config.baseline and n <= config.baseline_scaling_max
        commands = {}
        for command, case in zip(SCALING_COMMANDS, cases, strict=True):
            entry, results = _scaling_command(case, config, with_baseline)
            commands[command] = entry
            if with_baseline:
                cold_res.append(results[0])
                base_res.append(results[1])
                base_cases.append(case)
        rows.append(_size_row(n, cases, commands, with_baseline))
        log(_size_line(n, commands, with_baseline))
    agree = []
    if base_res:
        on = ", ".join(f"2 x {n}" for n in sizes if n <= config.baseline_scaling_max)
        agree.append(
            agreement_row(
                "cold vs SLSQP-FD", "scaling " + on, cold_res, base_res, base_cases, "SLSQP-FD"
            )
        )
    return _summary(rows, sizes, config), agree
