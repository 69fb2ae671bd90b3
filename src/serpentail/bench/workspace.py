"""The workspace section: a workspace of the paper's tail, end to end.

A researcher planning with the tail wants its workspace in seconds.
:func:`time_workspace` runs :func:`serpentail.workspace` on the paper's tail (tip, no
tension bounds, seed 0) with ``samples`` commands, then writes its CSV and summary and
draws its figure (PNG and SVG) into a temporary folder, as ``serpentail workspace``
does, and reports the times apart.  The issue's target is 10 000 samples in 30 s at most.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable

__all__ = ["WORKSPACE_SAMPLES", "WORKSPACE_TARGET_S", "format_workspace", "time_workspace"]

#: Samples of the workspace in a full run.
WORKSPACE_SAMPLES = 10_000
#: The target for the full run, end to end [s] (printed next to the time, not asserted).
WORKSPACE_TARGET_S = 30.0


def time_workspace(samples: int, log: Callable[[str], None] | None = None) -> dict:
    """Sample, solve and write a workspace of the paper's tail; time each part.

    Parameters
    ----------
    samples : int
        Commands tried.
    log : callable, optional
        Receives one progress line.

    Returns
    -------
    dict
        ``samples``, ``held``, ``rejected`` (by reason), ``solve_s`` (the ``workspace()``
        call), ``write_s`` (CSV, JSON and both figures), ``total_s``, ``samples_per_s``
        (of the solve), ``target_s`` (for the full size) and ``hull_volume_mm3``.
    """
    from ..design import TailDesign
    from ..inverse.workspace import workspace
    from ..plotting import figure_workspace, save_figure

    design = TailDesign.paper()
    t0 = time.perf_counter()
    res = workspace(design, samples=samples, progress=False)
    solve_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res.write(tmp)
        save_figure(figure_workspace(res), f"{tmp}/workspace")
        write_s = time.perf_counter() - t0
    volume = res.hull_volume_m3
    out = {
        "samples": samples,
        "held": res.held,
        "rejected": dict(res.rejected),
        "solve_s": solve_s,
        "write_s": write_s,
        "total_s": solve_s + write_s,
        "samples_per_s": samples / solve_s,
        "target_s": WORKSPACE_TARGET_S,
        "hull_volume_mm3": None if volume is None else volume * 1e9,
    }
    if log:
        log(
            f"  {samples} samples: workspace() {solve_s:.2f} s, files {write_s:.2f} s, "
            f"{res.held} held"
        )
    return out


def format_workspace(report: dict) -> list[str]:
    """Format the "Workspace" section of a benchmark report (markdown lines).

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark` (no lines without its
        ``workspace`` section).

    Returns
    -------
    list of str
    """
    ws = report.get("workspace")
    if not ws:
        return []
    headers = ["samples", "held", "workspace() s", "files s", "total s", "target s", "samples/s"]
    cells = [
        str(ws["samples"]),
        str(ws["held"]),
        f"{ws['solve_s']:.2f}",
        f"{ws['write_s']:.2f}",
        f"{ws['total_s']:.2f}",
        f"{ws['target_s']:g}",
        f"{ws['samples_per_s']:.0f}",
    ]
    widths = [max(len(h), len(c)) for h, c in zip(headers, cells, strict=True)]
    return [
        "## Workspace",
        "",
        "| " + " | ".join(h.rjust(w) for h, w in zip(headers, widths, strict=True)) + " |",
        "|" + "|".join("-" * (w + 1) + ":" for w in widths) + "|",
        "| " + " | ".join(c.rjust(w) for c, w in zip(cells, widths, strict=True)) + " |",
        "",
        "- serpentail.workspace of the paper's tail (tip, no tension bounds, seed 0), then",
        "  points.csv, summary.json and the figure (PNG, SVG), as `serpentail workspace`",
        "  writes them; the target (total, for 10 000 samples) is printed, not asserted",
        "",
    ]
