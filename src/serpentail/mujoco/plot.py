"""The figure of a simulation: angles, tensions and the loads on the robot against time.

Solid lines are MuJoCo's motion; dashed lines in the same colour are the exact static
values (``solve_statics``) at the start command (over the first tenth of the time axis)
and at the end command (over the whole axis).  matplotlib is imported here, headless
(Agg), only when a figure is drawn.
"""

from __future__ import annotations

import numpy as np

from ..plotting._save import save_figure
from .trajectory import Trajectory

__all__ = ["figure_trajectory", "plot_trajectory"]

#: Joints whose angle never leaves this band [deg] are left out of the angle panel.
_IDLE_JOINT_DEG = 1e-3


def _static_lines(ax, t, start, end, color) -> None:
    t_end = t[-1] if t[-1] > 0 else 1.0
    ax.plot([0.0, 0.1 * t_end], [start, start], ls="--", lw=0.9, color=color)
    ax.plot([0.0, t_end], [end, end], ls="--", lw=0.9, color=color, alpha=0.8)


def figure_trajectory(traj: Trajectory):
    """Draw ``traj`` on a new matplotlib figure and return it (Agg backend)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = traj.t_s
    free = traj.body_rpy_rad is not None
    n_rows = 5 if free else 4
    fig, axes = plt.subplots(
        n_rows, 1, figsize=(8, 2.3 * n_rows), sharex=True, layout="constrained"
    )
    ax = axes[0]
    q_deg = np.degrees(traj.q_rad)
    names = traj.design.joint_names
    shown = [m for m in range(q_deg.shape[1]) if np.max(np.abs(q_deg[:, m])) > _IDLE_JOINT_DEG]
    for i, m in enumerate(shown):
        color = f"C{i % 10}"
        ax.plot(t, q_deg[:, m], color=color, lw=1.2, label=names[m].replace("_", " "))
        _static_lines(ax, t, np.degrees(traj.start.q[m]), np.degrees(traj.end.q[m]), color)
    ax.set_ylabel("joint angle [deg]")
    ax = axes[1]
    for c, name in enumerate(traj.design.cable_names):
        color = f"C{c % 10}"
        ax.plot(t, traj.tensions_N[:, c], color=color, lw=1.2, label=f"$T_{{{name}}}$")
        _static_lines(ax, t, traj.start.tensions_N[c], traj.end.tensions_N[c], color)
    ax.set_ylabel("cable tension [N]")
    for ax, arr, s0, s1, label, unit in (
        (axes[2], traj.base_force_N, traj.start.base_force_N, traj.end.base_force_N, "F", "N"),
        (axes[3], traj.base_moment_Nm, traj.start.base_moment_Nm, traj.end.base_moment_Nm,
         "M", "N m"),
    ):  # fmt: skip
        for a, axis in enumerate("xyz"):
            color = f"C{a}"
            ax.plot(t, arr[:, a], color=color, lw=1.2, label=f"${label}_{axis}$")
            _static_lines(ax, t, s0[a], s1[a], color)
        what = "force" if label == "F" else "moment (about base origin)"
        ax.set_ylabel(f"{what}\non robot [{unit}]")
    if free:
        ax = axes[4]
        for a, name in enumerate(("roll", "pitch", "yaw")):
            ax.plot(t, np.degrees(traj.body_rpy_rad[:, a]), color=f"C{a}", lw=1.2, label=name)
        ax.set_ylabel("body rotation [deg]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    axes[-1].set_xlabel("time [s]")
    title = traj.design.name or "tail"
    fig.suptitle(
        f"{title}: {traj.profile.kind} in MuJoCo ({'free' if free else 'fixed'} mount); "
        "dashed: exact statics at start and end command",
        fontsize=9,
    )
    return fig


def plot_trajectory(traj: Trajectory, path) -> list:
    """Draw ``traj`` and save it to ``path`` (its suffix gives the format, e.g. ``.png``)."""
    from pathlib import Path

    import matplotlib.pyplot as plt

    fig = figure_trajectory(traj)
    try:
        suffix = Path(path).suffix.lstrip(".") or "png"
        return save_figure(fig, path, formats=(suffix,), dpi=120)
    finally:
        plt.close(fig)
