"""The global-search section: what ``search="global"`` costs on the paper's tail.

:func:`time_global_search` solves a few commands of the paper's tail cold
(``solve_statics``) and with ``search="global"`` (cold default, continuation from the
straight tail, :data:`~serpentail.statics.global_search.N_RANDOM` seeded random starts,
mirror images), alternating the two, and reports both medians, their ratio, how many
distinct stable equilibria the search found and how much lower its energy is than the
cold default's.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

__all__ = ["GLOBAL_SEARCH_COMMANDS", "time_global_search"]

#: The commands [deg]: name -> (beta per segment, gamma per segment) of a uniform bend.
GLOBAL_SEARCH_COMMANDS = {
    "straight": ([0.0, 0.0], [0.0, 0.0]),
    "parallel 20": ([20.0, 20.0], [0.0, 0.0]),
    "antagonistic 25": ([25.0, -25.0], [0.0, 0.0]),
    "antagonistic 30": ([30.0, -30.0], [0.0, 0.0]),
    "spatial": ([20.0, -5.0], [10.0, 15.0]),
}


def time_global_search(
    quick: bool = False, repeats: int = 5, log: Callable[[str], None] | None = None
) -> dict:
    """Time cold and global solves of :data:`GLOBAL_SEARCH_COMMANDS` on the paper's tail.

    Parameters
    ----------
    quick : bool
        Two commands (straight, antagonistic 25), one repeat.
    repeats : int
        Timed repeats of each solve (medians are reported).
    log : callable, optional
        Receives one progress line.

    Returns
    -------
    dict
        ``n_random``, ``seed``, and ``cases``: one entry per command with ``cold_ms`` and
        ``global_ms`` (medians), ``ratio`` (global / cold), ``equilibria`` (distinct
        stable equilibria found), ``energy_below_cold_J`` (cold energy minus global
        energy, >= 0) and ``success``.
    """
    from ..design import TailDesign
    from ..model.cables import cable_lengths
    from ..model.kinematic_model import uniform_bend
    from ..statics.global_search import N_RANDOM, SEED
    from ..statics.solver import solve_statics

    design = TailDesign.paper()
    names = ["straight", "antagonistic 25"] if quick else list(GLOBAL_SEARCH_COMMANDS)
    repeats = 1 if quick else repeats
    if log:
        log(f"bench: global search, {len(names)} commands x {repeats} ...")
    cases = []
    for name in names:
        beta, gamma = GLOBAL_SEARCH_COMMANDS[name]
        lengths = cable_lengths(design, uniform_bend(design, beta, gamma))
        solve_statics(design, lengths, search="global")  # first calls, untimed
        cold_t, global_t = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            cold = solve_statics(design, lengths)
            t1 = time.perf_counter()
            found = solve_statics(design, lengths, search="global")
            t2 = time.perf_counter()
            cold_t.append(t1 - t0)
            global_t.append(t2 - t1)
        cold_ms = 1e3 * float(np.median(cold_t))
        global_ms = 1e3 * float(np.median(global_t))
        cases.append(
            {
                "command": name,
                "cold_ms": cold_ms,
                "global_ms": global_ms,
                "ratio": global_ms / cold_ms,
                "equilibria": 1 + len(found.other_equilibria) if found.success else 0,
                "energy_below_cold_J": float(cold.energy_J - found.energy_J),
                "success": bool(found.success),
            }
        )
    return {"n_random": N_RANDOM, "seed": SEED, "repeats": repeats, "cases": cases}
