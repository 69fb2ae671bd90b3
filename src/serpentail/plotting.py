"""Figures of the tail: side views of configurations, and the plots of the paper's Sec. 5.

Everything here builds :class:`matplotlib.figure.Figure` objects directly (no pyplot, no
``show``), so it runs headless and leaves no global state behind.  Plots use mm and
degrees; the geometry comes from :func:`serpentail.forward_kinematics` (SI).

The side view looks along the base y axis: z (along the straight tail) is horizontal
and x (up) vertical, both in mm, with equal aspect.  As in the paper's figures, every
disk is a short line (its diameter ``2 * hole_radius``), the links base disk -> joint
center -> disk are thin lines and the joint centers small dots; the base plate sits at
z = 0.  The kinematic (uniform-bend) configuration is dashed, the static one solid.

A step whose equilibrium failed its checks, is unstable, or is not planar is marked in
every figure (:func:`step_status`): a coloured panel title and frame in configuration
figures, a ringed marker with its own legend entry in tension plots, a note in the
legend of family plots.

Examples
--------
>>> import serpentail as st
>>> from serpentail.plotting import side_view
>>> view = side_view(st.TailDesign.paper(), [0.0] * 12)
>>> view.disk_center_m.shape, round(float(view.disk_center_m[-1, 2]), 3)
((7, 3), 0.48)
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib as mpl
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from .design.tail import TailDesign
from .model.kinematics import forward_kinematics, split_angles
from .sweep import SweepResult

__all__ = [
    "SideView",
    "side_view",
    "draw_base",
    "draw_side_view",
    "format_side_axes",
    "step_status",
    "parameter_label",
    "step_label",
    "figure_configurations",
    "figure_tension",
    "figure_family",
    "save_figure",
    "STYLES",
    "STATUS_COLORS",
    "STOP_MARKER",
]

#: Line styles of the configurations: colour, line style, disk and link widths [pt].
STYLES: dict[str, dict] = {
    "static": {"color": "#1f3b73", "linestyle": "-", "disk_width": 2.2, "link_width": 1.0},
    "kinematic": {"color": "#8c8c8c", "linestyle": "--", "disk_width": 1.6, "link_width": 0.9},
}
#: Ring around a joint center whose beta or gamma joint rests on its stop.
STOP_MARKER = {
    "marker": "o",
    "markersize": 7.5,
    "markerfacecolor": "none",
    "markeredgecolor": "#b03a2e",
    "markeredgewidth": 1.1,
}
#: Colours of the step markings: a failed or unstable step, a non-planar one.
STATUS_COLORS = {"error": "#c0392b", "warning": "#d35400"}
#: A disk whose normal is within this of the viewing axis is drawn along its own x axis.
EDGE_ON_TOL = 1e-9

_PARAMETER_LABELS = {
    "beta_kinematic": r"kinematic $\beta_i$ (every joint) [deg]",
    "beta_1_3_kinematic": r"kinematic $\beta_{1-3}$ ($\beta_{4-6} = -\beta_{1-3}$) [deg]",
    "k_segment_1": "segment-1 spring stiffness [N/m]",
    "k_segment_2": "segment-2 spring stiffness [N/m]",
    "added_mass_per_disk": "mass added to every disk [g]",
    "added_tip_mass": "mass added to the tip disk [g]",
}


# ---------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class SideView:
    """What a side view draws of one configuration (base frame, SI).

    Attributes
    ----------
    joint_center_m : ndarray, shape (N, 3)
        Joint centers 1..N [m].
    disk_center_m : ndarray, shape (N + 1, 3)
        Disk centers, the base plate (disk 0, at the origin) first [m].
    disk_edge_m : ndarray, shape (N + 1, 2, 3)
        The two ends of the line that stands for each disk: its center
        ``± hole_radius`` along the disk-plane direction perpendicular to the base y
        axis, so that its projection on the x-z plane has the disk's full diameter [m].
    """

    joint_center_m: np.ndarray
    disk_center_m: np.ndarray
    disk_edge_m: np.ndarray

    @property
    def chain_m(self) -> np.ndarray:
        """(2N + 1, 3) the link polyline: base, joint center 1, disk 1, ... [m]."""
        n = self.joint_center_m.shape[0]
        out = np.empty((2 * n + 1, 3))
        out[0] = self.disk_center_m[0]
        out[1::2] = self.joint_center_m
        out[2::2] = self.disk_center_m[1:]
        return out


def _disk_directions(disk2base: np.ndarray) -> np.ndarray:
    """(K, 3) unit in-plane direction of each disk that is perpendicular to base y."""
    normal = disk2base[:, :, 2]
    direction = np.cross(normal, np.array([0.0, 1.0, 0.0]))
    norm = np.linalg.norm(direction, axis=1)
    edge_on = norm < EDGE_ON_TOL  # disk plane is the x-z plane: use its own x axis
    direction[edge_on] = disk2base[edge_on, :, 0]
    norm[edge_on] = 1.0
    return direction / norm[:, None]


def side_view(design: TailDesign, q) -> SideView:
    """Points that a side view of configuration ``q`` draws.

    Parameters
    ----------
    design : TailDesign
    q : array_like, shape (2N,)
        Joint angles in chain order [rad].

    Returns
    -------
    SideView
    """
    pose = forward_kinematics(design, np.asarray(q, dtype=float))
    disk2base = np.concatenate([np.eye(3)[None], pose.disk2base], axis=0)
    centers = np.concatenate([np.zeros((1, 3)), pose.disk_center_m], axis=0)
    half = design.hole_radius_m * _disk_directions(disk2base)
    edges = np.stack([centers + half, centers - half], axis=1)
    return SideView(pose.joint_center_m.copy(), centers, edges)


# ---------------------------------------------------------------------- drawing
def draw_base(ax, design: TailDesign, *, color: str = "0.15"):
    """The base plate at z = 0 and a hatched block for the actuation module behind it."""
    r_mm = design.hole_radius_m * 1e3
    depth = 0.45 * r_mm
    block = Rectangle(
        (-depth, -1.25 * r_mm),
        depth,
        2.5 * r_mm,
        facecolor="0.92",
        edgecolor="0.55",
        hatch="///",
        linewidth=0.6,
        zorder=1,
    )
    ax.add_patch(block)
    (plate,) = ax.plot([0.0, 0.0], [-1.25 * r_mm, 1.25 * r_mm], color=color, lw=2.6, zorder=2)
    return [block, plate]


def draw_side_view(
    ax,
    design: TailDesign,
    q,
    *,
    style: str = "static",
    label: str | None = None,
    color=None,
    linestyle: str | None = None,
    alpha: float = 1.0,
    width_scale: float = 1.0,
    at_stop=None,
    show_base: bool = True,
    zorder: float = 3.0,
):
    """Draw the side view of one configuration on ``ax`` (z horizontal, x up, in mm).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    design : TailDesign
    q : array_like, shape (2N,)
        Joint angles in chain order [rad].
    style : {"static", "kinematic"}
        Default colour, line style and widths (:data:`STYLES`): static solid, kinematic
        dashed.
    label : str, optional
        Legend label (put on the link line).
    color, linestyle : optional
        Override the style's colour and line style (e.g. ``linestyle="--"``).
    alpha : float
    width_scale : float
        Factor on the style's disk and link line widths (thinner for overlays).
    at_stop : array_like (2N,), optional
        Stop sign of every joint (``StaticEquilibrium.stop_sign``): a joint center with a
        joint on its stop gets a ring (:data:`STOP_MARKER`).
    show_base : bool
        Also draw the base plate (:func:`draw_base`); turn it off when overlaying several
        configurations on one axes.
    zorder : float

    Returns
    -------
    list of matplotlib artists
    """
    if style not in STYLES:
        raise ValueError(f"style = {style!r}: must be one of {', '.join(STYLES)}")
    st = STYLES[style]
    color = st["color"] if color is None else color
    linestyle = st["linestyle"] if linestyle is None else linestyle
    view = side_view(design, q)
    artists = draw_base(ax, design) if show_base else []
    chain = view.chain_m * 1e3
    (links,) = ax.plot(
        chain[:, 2],
        chain[:, 0],
        color=color,
        linestyle=linestyle,
        linewidth=st["link_width"] * width_scale,
        alpha=alpha,
        label=label,
        zorder=zorder,
    )
    edges = view.disk_edge_m[1:] * 1e3  # the base plate is drawn by draw_base
    disks = LineCollection(
        edges[:, :, [2, 0]],
        colors=[color],
        linestyles=linestyle,
        linewidths=st["disk_width"] * width_scale,
        alpha=alpha,
        zorder=zorder,
        capstyle="butt",
    )
    ax.add_collection(disks, autolim=True)
    joints = view.joint_center_m * 1e3
    (dots,) = ax.plot(
        joints[:, 2],
        joints[:, 0],
        linestyle="none",
        marker="o",
        markersize=2.6,
        color=color,
        alpha=alpha,
        zorder=zorder + 0.1,
    )
    artists += [links, disks, dots]
    if at_stop is not None:
        on_stop = np.asarray(at_stop).reshape(-1, 2).any(axis=1)
        (rings,) = ax.plot(
            joints[on_stop, 2],
            joints[on_stop, 0],
            linestyle="none",
            zorder=zorder + 0.2,
            **STOP_MARKER,
        )
        artists.append(rings)
    return artists


def format_side_axes(ax, *, xlabel: bool = True, ylabel: bool = True) -> None:
    """Equal aspect, light grid and the axis labels of a side view."""
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, color="0.9", linewidth=0.6, zorder=0)
    ax.set_axisbelow(True)
    if xlabel:
        ax.set_xlabel("z [mm]")
    if ylabel:
        ax.set_ylabel("x (up) [mm]")


def _extent_mm(views: Sequence[SideView], margin: float = 0.06) -> tuple[tuple, tuple]:
    """Common (z, x) limits [mm] of several side views, with a relative margin."""
    pts = np.concatenate(
        [np.concatenate([v.disk_edge_m.reshape(-1, 3), v.joint_center_m]) for v in views]
    )
    pts = pts * 1e3
    z0, z1 = min(pts[:, 2].min(), -25.0), pts[:, 2].max()
    x0, x1 = pts[:, 0].min(), pts[:, 0].max()
    pad = margin * max(z1 - z0, x1 - x0)
    return (z0 - pad, z1 + pad), (x0 - pad, x1 + pad)


# ---------------------------------------------------------------------- labels
def step_status(result: SweepResult, k: int) -> tuple[str, str] | None:
    """What is wrong with step ``k`` of a sweep, for a figure, or ``None``.

    Returns
    -------
    (text, severity) or None
        ``text`` lists every applicable condition: ``"no verified equilibrium"``,
        ``"UNSTABLE (margin ... N m/rad²)"``, ``"non-planar: max |γ| = 2.1°"``;
        ``severity`` is ``"error"`` (failed or unstable) or ``"warning"`` (only
        non-planar), a key of :data:`STATUS_COLORS`.
    """
    eq = result.results[k]
    parts, severity = [], "warning"
    if not eq.success:
        parts.append("no verified equilibrium")
        severity = "error"
    if not eq.stable:
        parts.append(f"UNSTABLE (margin {eq.stability_margin:.2g} N m/rad²)")
        severity = "error"
    if not result.planar[k]:
        parts.append(f"non-planar: max |γ| = {_angle_text(np.max(np.abs(eq.gamma_deg)))}")
    return ("; ".join(parts), severity) if parts else None


def _angle_text(deg: float) -> str:
    return f"{deg:.1f}°" if abs(deg) >= 0.05 else f"{deg:.2g}°"


def parameter_label(result: SweepResult) -> str:
    """Axis label of the swept parameter, with its unit."""
    if result.parameter_name in _PARAMETER_LABELS:
        return _PARAMETER_LABELS[result.parameter_name]
    unit = f" [{result.parameter_unit}]" if result.parameter_unit else ""
    return result.parameter_name.replace("_", " ") + unit


def _segment_joint_text(design: TailDesign, j: int) -> str:
    sl = design.segment_slices()[j]
    first, last = sl.start + 1, sl.stop
    return f"{first}" if first == last else f"{first}-{last}"


def _segment_angles_deg(result: SweepResult, k: int) -> list[tuple[float, float]]:
    """Kinematic (beta, gamma) of the first joint of every segment at step ``k`` [deg]."""
    beta, gamma = (np.degrees(a) + 0.0 for a in split_angles(result.kinematic_q[k]))  # no -0
    return [(beta[s.start], gamma[s.start]) for s in result.results[k].design.segment_slices()]


def _is_command_sweep(result: SweepResult) -> bool:
    """A sweep of uniform-bend commands (rather than of designs at one command)."""
    return result.kinematic_q is not None and bool(np.any(result.kinematic_q))


def step_label(result: SweepResult, k: int) -> str:
    """Panel title of step ``k``: the kinematic angles of a command sweep, else the value.

    For uniform-bend commands that give every segment the same angle: ``β = 15°``;
    otherwise one term per segment, ``β₁₋₃ = 15°, β₄₋₆ = −15°`` (mathtext).  The form is
    chosen once for the whole sweep, so that its panels read alike.
    """
    if not _is_command_sweep(result):
        return _value_text(result, k)
    per_step = [_segment_angles_deg(result, i) for i in range(len(result))]
    same = all(np.allclose(segments, segments[0]) for segments in per_step)
    design = result.results[k].design
    terms = []
    for j, (b, g) in enumerate(per_step[k][:1] if same else per_step[k]):
        idx = "" if same else f"_{{{_segment_joint_text(design, j)}}}"
        terms.append(rf"$\beta{idx}$ = {b:g}°")
        if any(abs(p[j][1]) > 0 for p in per_step):
            terms.append(rf"$\gamma{idx}$ = {g:g}°")
    return ", ".join(terms).replace("= -", "= −")


def _value_text(result: SweepResult, k: int) -> str:
    if result.parameter_unit == "deg":
        return f"{result.values[k]:g}°"
    return f"{result.values[k]:g} {result.parameter_unit}".strip()


def _mark_panel(ax, title: str, status: tuple[str, str] | None) -> None:
    if status is None:
        ax.set_title(title, fontsize=10)
        return
    color = STATUS_COLORS[status[1]]
    ax.set_title(f"{title}\n{status[0]}", fontsize=9, color=color)
    for spine in ax.spines.values():
        spine.set_edgecolor(color)
        spine.set_linewidth(1.6)


def _handle(label: str, **style) -> Line2D:
    """A legend entry drawn with ``style`` (keyword arguments of Line2D)."""
    return Line2D([], [], label=label, **style)


def _stop_handle(design: TailDesign) -> Line2D:
    limit = math.degrees(design.joint_limit_rad)
    return _handle(f"joint on its stop (±{limit:g}°)", linestyle="none", **STOP_MARKER)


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


def figure_family(
    results: Sequence[SweepResult],
    titles: Sequence[str] | None = None,
    *,
    suptitle: str | None = None,
    cmap: str = "viridis",
    panel_width_in: float = 6.0,
) -> Figure:
    """Static configurations of design sweeps overlaid, one panel per sweep.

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


# ---------------------------------------------------------------------- output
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
