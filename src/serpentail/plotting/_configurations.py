"""Configuration figures: one panel per step (Fig. 3, 5), overlaid sweeps (Fig. 7, 8)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ._labels import (
    STATUS_COLORS,
    _handle,
    _mark_panel,
    _stop_handle,
    _value_text,
    parameter_label,
    step_label,
    step_status,
)
from ._side_view import STYLES, _extent_mm, draw_base, draw_side_view, format_side_axes, side_view

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from ..sweep import SweepResult


def _configuration_handles(marked: set, stop: Line2D | None) -> list:
    kin, static = STYLES["kinematic"]["color"], STYLES["static"]["color"]
    handles = [
        _handle("kinematic model (uniform bend)", color=kin, linestyle="--", lw=1.6),
        _handle("exact statics", color=static, linestyle="-", lw=2.0),
        _handle("joint center", color="0.3", linestyle="none", marker="o", markersize=3.5),
        _handle("base plate (z = 0)", color="0.15", lw=2.6),
    ]
    if stop is not None:
        handles.append(stop)
    notes = {
        "warning": "non-planar equilibrium (orange frame)",
        "error": "failed or unstable step (red frame)",
    }
    for key, label in notes.items():
        if key in marked:
            handles.append(_handle(label, color=STATUS_COLORS[key], lw=1.6))
    return handles


# ---------------------------------------------------------------------- figures
def figure_configurations(
    result: SweepResult,
    title: str | None = None,
    *,
    ncols: int = 4,
    panel_size_in: float = 3.1,
) -> Figure:
    """Kinematic (dashed) and static (solid) configurations, one panel per step.

    The paper's Fig. 3 (parallel bending) and Fig. 5 (antagonistic bending).  All panels
    share their axis limits; one legend serves the figure (in a spare grid cell when
    there is one, else below the panels).

    Parameters
    ----------
    result : SweepResult
        A command sweep with ``kinematic_q`` (e.g. ``paper_study("parallel").run()``).
    title : str, optional
        Figure title.
    ncols : int
        Panels per row.
    panel_size_in : float
        Width and height of one panel [in].

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    n = len(result)
    ncols = max(1, min(ncols, n + 1))
    nrows = math.ceil(n / ncols)
    spare = nrows * ncols > n  # a free grid cell holds the legend
    fig = Figure(figsize=(panel_size_in * ncols, panel_size_in * nrows + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False))
    axes = axes.reshape(nrows, ncols)
    views = []
    for k, eq in enumerate(result.results):
        views.append(side_view(eq.design, eq.q))
        if result.kinematic_q is not None:
            views.append(side_view(eq.design, result.kinematic_q[k]))
    zlim, xlim = _extent_mm(views)
    marked: set = set()
    for k, eq in enumerate(result.results):
        r, c = divmod(k, ncols)
        ax = axes[r, c]
        below_empty = r + 1 >= nrows or (r + 1) * ncols + c >= n
        draw_base(ax, eq.design)
        if result.kinematic_q is not None:
            draw_side_view(
                ax, eq.design, result.kinematic_q[k], style="kinematic", show_base=False, zorder=3
            )
        draw_side_view(
            ax, eq.design, eq.q, style="static", show_base=False, zorder=4, at_stop=eq.stop_sign
        )
        format_side_axes(ax, xlabel=below_empty, ylabel=c == 0)
        if below_empty:
            ax.tick_params(labelbottom=True)
        status = step_status(result, k)
        if status is not None:
            marked.add(status[1])
        _mark_panel(ax, step_label(result, k), status)
    axes[0, 0].set_xlim(*zlim)
    axes[0, 0].set_ylim(*xlim)
    any_stop = any(eq.at_limit.any() for eq in result.results)
    stop = _stop_handle(result.results[0].design) if any_stop else None
    handles = _configuration_handles(marked, stop)
    if spare:
        for k in range(n, nrows * ncols):
            axes.flat[k].set_axis_off()
        axes.flat[n].legend(handles=handles, loc="center", frameon=False, fontsize=9)
    else:
        fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)
    if title:
        fig.suptitle(title, fontsize=12)
    return fig


def figure_family(
    results: Sequence[SweepResult],
    titles: Sequence[str] | None = None,
    *,
    suptitle: str | None = None,
    cmap: str = "viridis",
    panel_width_in: float = 6.0,
) -> Figure:
    """Overlay the static configurations of design sweeps, one panel per sweep.

    The paper's Fig. 7 (spring stiffness of segment 1 and of segment 2) and Fig. 8
    (added mass along the tail and at the tip).  Each panel overlays the static
    configuration of every step, coloured by a sequential colormap with a legend of
    the values and units, over the dashed kinematic configuration(s) for reference.

    Parameters
    ----------
    results : sequence of SweepResult
        One per panel (e.g. the ``stiffness-1`` and ``stiffness-2`` studies).
    titles : sequence of str, optional
        Panel titles (default: the swept parameter).
    suptitle : str, optional
    cmap : str
        A sequential matplotlib colormap name.
    panel_width_in : float
        [in]

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib as mpl
    from matplotlib.figure import Figure

    results = list(results)
    titles = list(titles) if titles is not None else [parameter_label(r) for r in results]
    views = []
    for r in results:
        views += [side_view(eq.design, eq.q) for eq in r.results]
        if r.kinematic_q is not None:
            views += [side_view(r.results[0].design, qk) for qk in r.kinematic_q]
    zlim, xlim = _extent_mm(views)
    aspect = (xlim[1] - xlim[0]) / (zlim[1] - zlim[0])
    fig = Figure(
        figsize=(panel_width_in * len(results), (panel_width_in - 0.7) * aspect + 1.1),
        layout="constrained",
    )
    axes = np.atleast_1d(fig.subplots(1, len(results), sharex=True, sharey=True, squeeze=False))
    colormap = mpl.colormaps[cmap]
    for i, (ax, r, panel_title) in enumerate(zip(axes.flat, results, titles, strict=True)):
        design0 = r.results[0].design
        draw_base(ax, design0)
        if r.kinematic_q is not None:
            shapes = np.unique(np.round(r.kinematic_q, 12), axis=0)
            for j, qk in enumerate(shapes):
                label = "kinematic model" if j == 0 else None
                draw_side_view(
                    ax, design0, qk, style="kinematic", show_base=False, label=label, zorder=3
                )
        shades = np.linspace(0.0, 0.85, len(r)) if len(r) > 1 else [0.4]
        flagged = []
        for k, eq in enumerate(r.results):
            status = step_status(r, k)
            label = _value_text(r, k)
            if status is not None:
                label += f" ({status[0]})"
                flagged.append(status[1])
            draw_side_view(
                ax,
                eq.design,
                eq.q,
                color=colormap(shades[k]),
                show_base=False,
                label=label,
                width_scale=0.8,
                at_stop=eq.stop_sign,
                zorder=4 + 0.01 * k,
            )
        format_side_axes(ax, ylabel=i == 0)
        severity = "error" if "error" in flagged else "warning"
        note = (f"{len(flagged)} step(s) marked in the legend", severity) if flagged else None
        _mark_panel(ax, panel_title, note)
        handles, _ = ax.get_legend_handles_labels()
        if any(eq.at_limit.any() for eq in r.results):
            handles.append(_stop_handle(design0))
        ax.legend(
            handles=handles,
            loc="best",
            fontsize=8.5,
            framealpha=0.9,
            title=parameter_label(r),
            title_fontsize=8.5,
        )
    axes.flat[0].set_xlim(*zlim)
    axes.flat[0].set_ylim(*xlim)
    if suptitle:
        fig.suptitle(suptitle, fontsize=12)
    return fig
