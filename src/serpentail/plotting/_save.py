"""Saving figures: one file per format, each written atomically, SVGs reproducible."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def save_figure(
    fig: Figure,
    path: str | os.PathLike,
    *,
    formats: Sequence[str] = ("png", "svg"),
    dpi: int = 150,
) -> list[Path]:
    """Save ``fig`` once per format, each through a temporary file (atomic replace).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path-like
        Target without or with a suffix; the suffix is replaced by each format's.
    formats : sequence of str
        e.g. ``("png", "svg")``.
    dpi : int
        Resolution of raster formats [dots per inch].

    Returns
    -------
    list of Path
        The files written, in the order of ``formats``.

    Notes
    -----
    The SVG carries no date and fixed element ids, so an unchanged figure gives an
    unchanged file.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    written = []
    engine = fig.get_layout_engine()
    if engine is not None and len(formats) > 1:
        fig.draw_without_rendering()  # lay out once, then keep it for every format
        fig.set_layout_engine("none")
    try:
        for fmt in formats:
            written.append(_save_one(fig, target.with_suffix(f".{fmt}"), fmt, dpi))
    finally:
        fig.set_layout_engine(engine)
    return written


def _save_one(fig: Figure, out: Path, fmt: str, dpi: int) -> Path:
    """Save through a temporary file in the same folder, then rename it into place."""
    import matplotlib as mpl

    tmp = out.with_name(f".{out.name}.tmp{os.getpid()}")
    metadata = {"Date": None} if fmt == "svg" else None
    try:
        with mpl.rc_context({"svg.hashsalt": "serpentail", "svg.fonttype": "path"}):
            fig.savefig(tmp, format=fmt, dpi=dpi, metadata=metadata)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return out
