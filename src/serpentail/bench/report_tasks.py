"""The benchmark report's tables of the newer capabilities: global search, dynamics.

Each function takes the report of :func:`serpentail.bench.run.run_benchmark` and returns a
list of lines (none when the report lacks its section).
"""

from __future__ import annotations

from .tables import bullet, fmt_ms, markdown_table

__all__ = ["format_global_search", "format_dynamics"]


def format_global_search(report: dict) -> list[str]:
    """Format the global-search table: cold and global solves of the paper's tail.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark` (no lines without its
        ``global_search`` section).

    Returns
    -------
    list of str
    """
    gs = report.get("global_search")
    if not gs:
        return []
    rows = [
        [
            c["command"],
            fmt_ms(c["cold_ms"]),
            fmt_ms(c["global_ms"]),
            f"{c['ratio']:.0f}x",
            str(c["equilibria"]),
            f"{c['energy_below_cold_J']:.3g}" if c["energy_below_cold_J"] > 1e-9 else "0",
        ]
        for c in gs["cases"]
    ]
    headers = ["command", "cold ms", "global ms", "global / cold", "equilibria", "dE vs cold J"]
    out = ["## Global search", "", markdown_table(headers, rows, right=set(range(1, 6))), ""]
    out.append(
        bullet(
            f"solve_statics(..., search='global') on the paper's tail: the cold default, "
            f"continuation from the straight tail, {gs['n_random']} random starts (seed "
            f"{gs['seed']}) and mirror images; medians of {gs['repeats']} run(s); "
            f"equilibria: distinct stable ones found; dE: how much lower the global "
            f"answer's energy is than the cold default's"
        )
    )
    return out + [""]


def format_dynamics(report: dict) -> list[str]:
    """Format the dynamics rows: real-time factors of ``serpentail.mujoco.simulate``."""
    dyn = report.get("dynamics")
    if not dyn:
        return []
    if "skipped" in dyn:
        return ["## Dynamics", "", f"MuJoCo: skipped ({dyn['skipped']})", ""]
    rows = [
        [
            f"2 x {r['subsegments']}",
            f"{r['timestep_ms']:g}",
            str(r["steps"]),
            f"{r['wall_s'] * 1e3:.0f}",
            f"{r['realtime_factor_wall']:.0f}x",
            f"{r['realtime_factor_cpu']:.0f}x",
        ]
        for r in dyn["rows"]
    ]
    headers = ["tail", "step ms", "MuJoCo steps", "wall ms", "real time (wall)", "real time (CPU)"]
    out = ["## Dynamics", "", markdown_table(headers, rows, right={1, 2, 3, 4, 5}), ""]
    out.append(
        bullet(
            f"serpentail.mujoco.simulate: a sideways swing (one 1 s sine period to gamma = "
            f"10 deg), {dyn['duration_s']:g} s simulated, 1 ms samples; the best of "
            f"the runs; target >= {dyn['target_rtf']:g}x real time for the paper's tail"
        )
    )
    return out + [""]
