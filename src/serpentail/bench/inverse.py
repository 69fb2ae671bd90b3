"""The inverse section: cold inverse solves for tip and COM targets, and a path of 1 mm steps.

Targets are read off forward solves of seeded random uniform-bend commands on the paper's
tail (so every one is reachable); each is solved cold (no ``initial``) and timed.  The
path walks the tip in 1 mm steps around a circle of radius ``PATH_RADIUS_M``, each step
warm-started from the last (:func:`serpentail.solve_inverse_path`).  Targets of the issue:
a cold solve <= 2 ms median, >= 1 000 path solves per second.  Nothing asserts a time.
"""

from __future__ import annotations

import time

import numpy as np

__all__ = ["INVERSE_CASES", "PATH_STEPS", "time_inverse"]

#: Cold targets per kind in a full run.
INVERSE_CASES = 20
#: Steps of the path in a full run (1 mm apart).
PATH_STEPS = 200
#: The path circles the tip of the 10 deg parallel bend at this radius [m] (inside the
#: workspace: examples/inverse_tip.py reaches a 30 mm circle).
PATH_RADIUS_M = 0.02


def _targets(design, n: int, rng) -> list:
    from ..model.cables import cable_lengths
    from ..model.kinematic_model import uniform_bend
    from ..statics.solver import solve_statics

    out = []
    while len(out) < n:
        q = uniform_bend(design, rng.uniform(-12, 12, 2), rng.uniform(-12, 12, 2))
        eq = solve_statics(design, cable_lengths(design, q))
        if eq.success and eq.stable:
            out.append(eq)
    return out


def time_inverse(
    cases: int = INVERSE_CASES, path_steps: int = PATH_STEPS, repeats: int = 1
) -> dict:
    """Time cold inverse solves (tip, COM) and a warm path of 1 mm tip steps.

    Parameters
    ----------
    cases, path_steps : int
    repeats : int
        Solve every cold target and the path this many times and keep each one's least
        time (wall and CPU separately): on a shared machine the least of a few runs is
        the one least disturbed by other work.

    Returns
    -------
    dict
        ``cold``: per kind (``tip``, ``com``) ``median_ms``, ``p90_ms``, ``solved`` (status
        ok), ``cases``, ``reached_cold``; ``path``: ``steps``, ``seconds``,
        ``solves_per_s``, ``solved``, ``jumps``; and the CPU time of this process
        (``time.process_time``, less inflated on a shared machine than the wall time):
        ``cpu_median_ms`` per kind, ``cpu_seconds`` and ``cpu_solves_per_s`` of the path;
        ``repeats``.
    """
    from ..design.tail import TailDesign
    from ..inverse import solve_inverse, solve_inverse_path

    design = TailDesign.paper()
    rng = np.random.default_rng(13)
    sources = _targets(design, cases, rng)
    first = solve_inverse(design, tip_m=sources[0].tip_position_m)  # compile, fill the cache
    # and one warm step, so that the path does not time loading the warm step's kernel
    solve_inverse(design, tip_m=sources[0].tip_position_m + [0.0, 1e-3, 0.0], initial=first)
    out: dict = {"cold": {}}
    for kind, attr in (("tip", "tip_position_m"), ("com", "com_m")):
        times, cpu, ok, cold, steps = [], [], 0, 0, []
        for eq in sources:
            best_wall = best_cpu = np.inf
            for _ in range(max(1, repeats)):
                t0, c0 = time.perf_counter(), time.process_time()
                inv = solve_inverse(design, **{f"{kind}_m": getattr(eq, attr)})
                best_wall = min(best_wall, time.perf_counter() - t0)
                best_cpu = min(best_cpu, time.process_time() - c0)
            times.append(best_wall)
            cpu.append(best_cpu)
            ok += inv.success
            cold += inv.reached_cold
            steps.append(inv.iterations)
        out["cold"][kind] = {
            "cases": len(sources),
            "median_ms": float(np.median(times) * 1e3),
            "p90_ms": float(np.percentile(times, 90) * 1e3),
            "cpu_median_ms": float(np.median(cpu) * 1e3),
            "solved": int(ok),
            "reached_cold": int(cold),
            "mean_iterations": float(np.mean(steps)),
        }
    from ..model.cables import cable_lengths
    from ..model.kinematic_model import uniform_bend
    from ..statics.solver import solve_statics

    center = solve_statics(
        design, cable_lengths(design, uniform_bend(design, [10, 10], [0, 0]))
    ).tip_position_m
    phi = np.arange(path_steps) * 1e-3 / PATH_RADIUS_M  # 1 mm of arc per step
    ring = np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], axis=1)
    steps = center + PATH_RADIUS_M * ring
    seconds = cpu_seconds = np.inf
    for _ in range(max(1, repeats)):
        t0, c0 = time.perf_counter(), time.process_time()
        path = solve_inverse_path(design, tip_m=steps, progress=False)
        seconds = min(seconds, time.perf_counter() - t0)
        cpu_seconds = min(cpu_seconds, time.process_time() - c0)
    out["path"] = {
        "steps": int(path_steps),
        "seconds": float(seconds),
        "solves_per_s": float(path_steps / seconds),
        "cpu_seconds": float(cpu_seconds),
        "cpu_solves_per_s": float(path_steps / max(cpu_seconds, 1e-9)),
        "solved": int(np.sum(path.success)),
        "jumps": int(len(path.jumps)),
    }
    out["repeats"] = int(max(1, repeats))
    return out
