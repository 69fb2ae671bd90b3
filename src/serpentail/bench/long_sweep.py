"""The long-sweep section: a sweep of many steps, solved and written to CSV, end to end.

A researcher who sweeps a command finely wants the file as fast as the solves.
:func:`time_long_sweep` runs ``sweep()`` over a spatial uniform-bend command (segment
totals beta 0 -> +30 / +30 deg, gamma 0 -> +10 / -10 deg) in ``steps`` steps and writes
its CSV to a temporary file, and reports the two times apart: the output must cost time
linear in the steps, and no more than the solves.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

__all__ = ["LONG_SWEEP_STEPS", "time_long_sweep"]

#: Steps of the long sweep in a full run.
LONG_SWEEP_STEPS = 100_000


def time_long_sweep(steps: int, log: Callable[[str], None] | None = None) -> dict:
    """Solve a long sweep with ``sweep()`` and write it as CSV; time both.

    Parameters
    ----------
    steps : int
        Steps of the sweep.
    log : callable, optional
        Receives one progress line.

    Returns
    -------
    dict
        ``steps``, ``solve_s`` (the ``sweep()`` call), ``csv_s`` (``to_csv`` to a file),
        ``csv_bytes``, ``verified`` (steps with a verified equilibrium) and
        ``output_per_solve`` (``csv_s / solve_s``).
    """
    from ..design import TailDesign
    from ..model.cables import cable_lengths
    from ..model.kinematic_model import uniform_bend
    from ..sweep import sweep

    design = TailDesign.paper()
    s = np.linspace(0.0, 1.0, steps)[:, None]
    q = uniform_bend(design, s * [30.0, 30.0], s * [10.0, -10.0])
    lengths = cable_lengths(design, q)
    t0 = time.perf_counter()
    res = sweep(design, lengths, progress=False)
    solve_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long_sweep.csv"
        t0 = time.perf_counter()
        res.to_csv(path)
        csv_s = time.perf_counter() - t0
        size = path.stat().st_size
    out = {
        "steps": steps,
        "solve_s": solve_s,
        "csv_s": csv_s,
        "csv_bytes": size,
        "verified": int(res.success.sum()),
        "output_per_solve": csv_s / solve_s,
    }
    if log:
        log(f"  {steps} steps: sweep() {solve_s:.2f} s, CSV {csv_s:.2f} s ({size / 1e6:.1f} MB)")
    return out
