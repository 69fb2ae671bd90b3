"""Plain-text / markdown building blocks of the benchmark report: tables and number formats."""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

__all__ = ["markdown_table", "bullet", "fmt_ms", "fmt_us", "fmt_ratio", "fmt_rate", "fmt_sci"]


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[str]], right=None) -> str:
    """Format a markdown table with aligned columns.

    Parameters
    ----------
    headers : sequence of str
        The column titles.
    rows : sequence of sequence of str
        The cells.
    right : set of int, optional
        Indices of the right-aligned columns (default: all but the first).

    Returns
    -------
    str
    """
    right = set(range(1, len(headers))) if right is None else set(right)
    widths = [max(len(str(x)) for x in col) for col in zip(headers, *rows, strict=True)]

    def line(cells):
        parts = [
            str(c).rjust(w) if i in right else str(c).ljust(w)
            for i, (c, w) in enumerate(zip(cells, widths, strict=True))
        ]
        return "| " + " | ".join(parts) + " |"

    sep = "|".join(
        "-" * (w + 1) + ":" if i in right else "-" * (w + 2) for i, w in enumerate(widths)
    )
    return "\n".join([line(headers), "|" + sep + "|"] + [line(r) for r in rows])


def bullet(text: str) -> str:
    """Format a markdown list item wrapped at 100 columns.

    Parameters
    ----------
    text : str
        The item.

    Returns
    -------
    str
    """
    return textwrap.fill(text, width=100, initial_indent="- ", subsequent_indent="  ")


def fmt_ms(x) -> str:
    """Format a time in ms (or any positive number) to three digits, ``"-"`` for None."""
    if x is None:
        return "-"
    return f"{x:.3g}" if x < 100 else f"{x:.0f}"


fmt_us = fmt_ms


def fmt_ratio(r) -> str:
    """Format a ratio to serpentail cold: ``"1.00x"``, ``"3.2x slower"``, ``"2.1x faster"``."""
    if r is None:
        return "-"
    if 0.95 <= r <= 1.05:
        return f"{r:.2f}x"
    return f"{r:.3g}x slower" if r > 1 else f"{1 / r:.3g}x faster"


def fmt_rate(x) -> str:
    """Format a rate (solves per second), ``"-"`` for None."""
    return "-" if x is None else (f"{x:.3g}" if x < 1000 else f"{x:.0f}")


def fmt_sci(x) -> str:
    """Format a difference to two significant digits, ``"-"`` for None."""
    return "-" if x is None else f"{x:.2g}"
