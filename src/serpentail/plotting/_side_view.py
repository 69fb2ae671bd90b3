"""Side views of one configuration: the points drawn, and drawing them on an axes.

The side view looks along the base y axis: z (along the straight tail) is horizontal
and x (up) vertical, both in mm, with equal aspect.  Every disk is a short line (its
diameter ``2 * hole_radius``), the links base disk -> joint center -> disk are thin lines
and the joint centers small dots; the base plate sits at z = 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..model.kinematics import forward_kinematics

if TYPE_CHECKING:
    from ..design.tail import TailDesign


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
#: A disk whose normal is within this of the viewing axis is drawn along its own x axis.
EDGE_ON_TOL = 1e-9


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
    """Draw the base plate at z = 0 and a hatched block for the actuation module behind it."""
    from matplotlib.patches import Rectangle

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
    from matplotlib.collections import LineCollection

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
    """Find the common (z, x) limits [mm] of several side views, with a relative margin."""
    pts = np.concatenate(
        [np.concatenate([v.disk_edge_m.reshape(-1, 3), v.joint_center_m]) for v in views]
    )
    pts = pts * 1e3
    z0, z1 = min(pts[:, 2].min(), -25.0), pts[:, 2].max()
    x0, x1 = pts[:, 0].min(), pts[:, 0].max()
    pad = margin * max(z1 - z0, x1 - x0)
    return (z0 - pad, z1 + pad), (x0 - pad, x1 + pad)
