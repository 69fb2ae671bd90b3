"""A one-line progress bar on stderr, shown only on a terminal.

Long work (sweeps, inverse paths, workspaces, simulations) reports its progress through
:class:`Progress`.  It writes nothing unless stderr is a terminal (or it is enabled
explicitly), so piped output and tests stay clean.
"""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """A one-line progress bar on stderr.

    Parameters
    ----------
    total : int
        Number of units of work.
    label : str
        Text in front of the bar.
    enabled : bool or None
        Show the bar; by default (None) only when ``total >= min_total`` and stderr is a
        terminal.
    min_total : int, optional
        Smallest ``total`` that shows a bar by default.
    unit : str, optional
        Name of one unit of work per second, for the rate (default ``"solves/s"``).
    """

    def __init__(
        self,
        total: int,
        label: str,
        enabled: bool | None,
        *,
        min_total: int = 0,
        unit: str = "solves/s",
    ):
        if enabled is None:
            enabled = total >= min_total and sys.stderr.isatty()
        self.enabled, self.total, self.label, self.unit = enabled, total, label, unit
        self.t0 = time.perf_counter()

    def update(self, done: int) -> None:
        """Redraw the bar after ``done`` units of work (a newline at the end)."""
        if not self.enabled:
            return
        width = 30
        fill = int(width * done / max(self.total, 1))
        rate = done / max(time.perf_counter() - self.t0, 1e-9)
        sys.stderr.write(
            f"\r{self.label} [{'#' * fill}{'.' * (width - fill)}] {done}/{self.total} "
            f"({rate:.0f} {self.unit})"
        )
        if done >= self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()
