"""Tension plots: cable tensions against the swept parameter (Fig. 4, 6)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ._labels import STATUS_COLORS, _handle, _value_text, parameter_label, step_status

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..sweep import SweepResult

#: Marker of a paper-procedure point that is not a physical equilibrium.
_NOT_EQUILIBRIUM = {"marker": "x", "markersize": 4.5, "markeredgewidth": 0.9, "color": "#7b1e12"}
#: Shading of exact-method steps that are non-planar ("warning") or failed/unstable.
_BAND_ALPHA = 0.13


def _status_bands(ax, result: SweepResult) -> set:
    """Shade every marked step of ``result`` across the plot; return the severities."""
    values = np.asarray(result.values, dtype=float)
    gaps = np.diff(values)
    half = 0.5 * (np.min(np.abs(gaps)) if gaps.size else 1.0)
    seen = set()
    for k in range(len(result)):
        status = step_status(result, k)
        if status is not None:
            seen.add(status[1])
            ax.axvspan(
                values[k] - 0.5 * half,
                values[k] + 0.5 * half,
                zorder=0,
                lw=0,
                color=STATUS_COLORS[status[1]],
                alpha=_BAND_ALPHA,
            )
    return seen


def _band_notes(result: SweepResult, severity: str) -> str:
    """One line per marked step of ``severity``: its value and what is wrong."""
    texts = []
    for k in range(len(result)):
        status = step_status(result, k)
        if status is not None and status[1] == severity:
            texts.append(f"{_value_text(result, k)}: {status[0].removeprefix('non-planar: ')}")
    return "\n".join(texts)


def _tension_handles(cables, colors, markers, paper, bands: set, exact) -> list:
    from matplotlib.patches import Rectangle

    single = len(cables) == 1
    handles = []
    if not single:
        for name, color, marker in zip(cables, colors, markers, strict=True):
            handles.append(_handle(f"$T_{{{name}}}$", color=color, marker=marker))
    method_color = colors[0] if single else "0.25"
    handles.append(_handle("exact statics", color=method_color, marker="o"))
    if paper is not None:
        handles.append(
            _handle(
                "paper procedure (Sec. 4.2)",
                color=method_color,
                marker="o",
                markerfacecolor="white",
                linestyle="--",
            )
        )
        if not paper.success.all():
            n_bad, n = int((~paper.success).sum()), len(paper)
            label = f"paper's solution is not a physical\nequilibrium ({n_bad} of {n} steps)"
            handles.append(_handle(label, linestyle="none", **_NOT_EQUILIBRIUM))
    names = {"warning": "non-planar equilibrium (shaded)", "error": "failed or unstable (shaded)"}
    for key in ("warning", "error"):
        if key in bands:
            label = f"{names[key]}:\n{_band_notes(exact, key)}"
            handles.append(
                Rectangle((0, 0), 1, 1, color=STATUS_COLORS[key], alpha=0.35, label=label)
            )
    return handles


def figure_tension(
    exact: SweepResult,
    paper: SweepResult | None = None,
    *,
    cables: Sequence[str] = ("1-1",),
    title: str | None = None,
    xlabel: str | None = None,
    figsize=(7.6, 4.4),
) -> Figure:
    """Cable tensions against the swept parameter: the paper's Fig. 4 and Fig. 6.

    The exact statics are solid lines with filled markers; the paper's procedure
    (Sec. 4.2), when given, dashed with hollow markers, labelled "paper procedure
    (Sec. 4.2)".  Each cable has its colour and marker; later cables get thinner lines
    and smaller markers, so coinciding curves (T₂₋₂ = T₂₋₃) stay visible.  Exact steps
    that are non-planar, unstable or failed are shaded across the plot and listed in the
    legend; paper-procedure points that are not physical equilibria are crossed.

    Parameters
    ----------
    exact : SweepResult
    paper : SweepResult, optional
        The same study by ``method="paper"``.
    cables : sequence of str
        Cable names, e.g. ``("1-1",)`` for Fig. 4 or ``("2-1", "2-2", "2-3")`` for Fig. 6.
    title, xlabel : str, optional
    figsize : (float, float)
        [in]

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib as mpl
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    ax = fig.subplots()
    palette = mpl.colormaps["tab10"].colors
    colors = [palette[i % 10] for i in range(len(cables))]
    markers = [("o", "s", "^", "v", "D", "P")[i % 6] for i in range(len(cables))]
    bands = _status_bands(ax, exact)
    for i, (name, color, marker) in enumerate(zip(cables, colors, markers, strict=True)):
        size, width = 8.0 - 1.8 * min(i, 3), 2.8 - 0.8 * min(i, 3)
        ax.plot(
            exact.values,
            exact.tension(name),
            color=color,
            marker=marker,
            markersize=size,
            linestyle="-",
            linewidth=width,
            zorder=4,
        )
        if paper is None:
            continue
        yp = paper.tension(name)
        ax.plot(
            paper.values,
            yp,
            color=color,
            marker=marker,
            markersize=size * 0.85,
            markerfacecolor="white",
            linestyle="--",
            linewidth=1.1,
            zorder=3,
        )
        bad = ~paper.success
        ax.plot(paper.values[bad], yp[bad], linestyle="none", zorder=5, **_NOT_EQUILIBRIUM)
    ax.set_xticks(exact.values)
    ax.set_xlabel(xlabel or parameter_label(exact))
    ax.set_ylabel("cable tension [N]" if len(cables) > 1 else f"$T_{{{cables[0]}}}$ [N]")
    ax.grid(True, color="0.9", linewidth=0.6)
    ax.set_axisbelow(True)
    handles = _tension_handles(cables, colors, markers, paper, bands, exact)
    fig.legend(handles=handles, loc="outside right upper", fontsize=8.5, frameon=False)
    if title:
        ax.set_title(title, fontsize=11)
    return fig
