"""Labels of the figures: panel titles, axis labels, step markings, legend entries."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..model.kinematics import split_angles
from ._side_view import STOP_MARKER

if TYPE_CHECKING:
    from matplotlib.lines import Line2D

    from ..design.tail import TailDesign
    from ..sweep import SweepResult

#: Colours of the step markings: a failed or unstable step, a non-planar one.
STATUS_COLORS = {"error": "#c0392b", "warning": "#d35400"}

_PARAMETER_LABELS = {
    "beta_kinematic": r"kinematic $\beta_i$ (every joint) [deg]",
    "beta_1_3_kinematic": r"kinematic $\beta_{1-3}$ ($\beta_{4-6} = -\beta_{1-3}$) [deg]",
    "k_segment_1": "segment-1 spring stiffness [N/m]",
    "k_segment_2": "segment-2 spring stiffness [N/m]",
    "added_mass_per_disk": "mass added to every disk [g]",
    "added_tip_mass": "mass added to the tip disk [g]",
}


def step_status(result: SweepResult, k: int) -> tuple[str, str] | None:
    """Say what is wrong with step ``k`` of a sweep, for a figure, or give ``None``.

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
    """Whether ``result`` sweeps uniform-bend commands (not designs at one command)."""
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
    """Make a legend entry drawn with ``style`` (keyword arguments of Line2D)."""
    from matplotlib.lines import Line2D

    return Line2D([], [], label=label, **style)


def _stop_handle(design: TailDesign) -> Line2D:
    limit = math.degrees(design.joint_limit_rad)
    return _handle(f"joint on its stop (±{limit:g}°)", linestyle="none", **STOP_MARKER)
