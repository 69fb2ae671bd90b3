"""Workspace figures: the held points in three projections, coloured by maximum tension."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ._side_view import draw_base, draw_side_view

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..inverse.workspace import WorkspaceResult

#: The panels: title, (horizontal, vertical) coordinate index, axis labels.
PANELS = (
    ("side (x-z)", (2, 0), ("z [mm]", "x (up) [mm]")),
    ("top (y-z)", (2, 1), ("z [mm]", "y [mm]")),
    ("end (x-y)", (1, 0), ("y [mm]", "x (up) [mm]")),
)
#: The colour scale ends at this percentile of the maximum tensions, so that a few
#: strongly pre-tensioned points do not wash out the rest (the colorbar's arrow marks them).
CLIP_PERCENTILE = 99.0
#: Marker area of one point [pt^2]: small, so that 10 000 points stay readable.
POINT_SIZE = 3.0


def _limits(points_mm: np.ndarray, design, margin: float = 0.05) -> np.ndarray:
    """(3, 2) common limits per axis [mm]: the points and the straight tail, padded."""
    length = 1e3 * (design.disk_to_joint_m + design.joint_to_disk_m) * design.n_subsegments
    ref = np.array([[0.0, 0.0, -25.0], [0.0, 0.0, length]])
    pts = np.concatenate([points_mm, ref]) if len(points_mm) else ref
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = margin * float(np.max(hi - lo))
    return np.stack([lo - pad, hi + pad], axis=1)


def figure_workspace(
    result: WorkspaceResult,
    *,
    title: str | None = None,
    cmap: str = "viridis",
    panel_height_in: float = 4.2,
) -> Figure:
    """Draw a workspace: side, top and end projections, coloured by maximum tension.

    Every held point is a dot coloured by the largest cable tension of its equilibrium
    (one colorbar, in N, ending at the :data:`CLIP_PERCENTILE` th percentile), drawn in
    order of increasing tension so that the high-tension points stay visible.  The base
    plate and the straight tail (grey) give the scale.

    Parameters
    ----------
    result : WorkspaceResult
        Of :func:`serpentail.workspace`.
    title : str, optional
        Default: the kind, the design and the counts.
    cmap : str
        A sequential matplotlib colormap name.
    panel_height_in : float
        [in]

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    design = result.design
    pts = result.points_m * 1e3
    lim = _limits(pts, design)
    widths = [lim[h, 1] - lim[h, 0] for _, (h, _v), _ in PANELS]
    heights = [lim[v, 1] - lim[v, 0] for _, (_h, v), _ in PANELS]
    ratios = [w / h for w, h in zip(widths, heights, strict=True)]
    fig = Figure(
        figsize=(panel_height_in * (sum(ratios) + 0.45), panel_height_in + 0.7),
        layout="constrained",
    )
    axes = fig.subplots(1, 3, width_ratios=ratios)
    order = np.argsort(result.max_tension_N, kind="stable")
    tension = result.max_tension_N[order]
    top = float(np.percentile(tension, CLIP_PERCENTILE)) if len(tension) else 1.0
    norm = Normalize(0.0, max(top, 1e-9))
    scatter = None
    for ax, (name, (h, v), (xlabel, ylabel)) in zip(axes, PANELS, strict=True):
        if v == 0 and h == 2:
            draw_side_view(ax, design, np.zeros(design.n_joints), color="0.6", width_scale=0.8)
        elif h == 2:
            draw_base(ax, design)
        else:
            r_mm = design.hole_radius_m * 1e3
            ax.add_patch(Circle((0, 0), r_mm, fill=False, color="0.15", lw=1.6))
        if len(pts):
            scatter = ax.scatter(
                pts[order, h],
                pts[order, v],
                c=tension,
                s=POINT_SIZE,
                cmap=cmap,
                norm=norm,
                linewidths=0,
                zorder=5,
                rasterized=len(pts) > 2000,
            )
        else:
            ax.text(0.5, 0.5, "no sample held", transform=ax.transAxes, ha="center")
        ax.set_xlim(*lim[h])
        ax.set_ylim(*lim[v])
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, color="0.9", linewidth=0.6, zorder=0)
        ax.set_axisbelow(True)
        ax.set_title(name, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
    mappable = scatter or ScalarMappable(norm=norm, cmap=cmap)
    extend = "max" if len(tension) and tension[-1] > top else "neither"
    fig.colorbar(
        mappable, ax=list(axes), label="largest cable tension [N]", shrink=0.85, extend=extend
    )
    if title is None:
        name = design.name or "the tail"
        bounds = f"tension >= {result.tension_min_N:g} N" + (
            "" if result.tension_max_N is None else f", <= {result.tension_max_N:g} N"
        )
        title = (
            f"{result.kind} workspace of {name}\n{result.held} of {result.samples} sampled "
            f"commands held in stable equilibrium ({bounds})"
        )
    fig.suptitle(title, fontsize=11)
    return fig
