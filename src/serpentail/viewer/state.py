"""What the viewer shows, as plain data: from a design and a command to a scene description.

Nothing here imports viser.  :class:`ViewerState` holds the one piece of state a live
viewer has, the last verified equilibrium (every solve warm-starts from it), and turns a
:class:`Command` into a :class:`SceneDescription`: the disks and links, every cable
through its holes with its tension, the joints on a stop, the COM, the base wrench as
arrows scaled to the robot, the kinematic uniform-bend ghost, and the panel text.  A
failed solve never raises: the description carries its one-line message and, for an
infeasible command, the nearest feasible one; the drawn shape stays the last verified
equilibrium.
"""

from __future__ import annotations

import importlib
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..design.tail import TailDesign
from ..errors import SerpentailError
from ..model.cables import cable_lengths, hole_positions, straight_cable_lengths
from ..model.kinematic_model import solve_kinematic, uniform_bend
from ..model.kinematics import forward_kinematics
from ..statics.equilibrium import StaticEquilibrium
from ..statics.solver import solve_statics
from ..sweep import PLANAR_TOL_DEG

__all__ = [
    "Command",
    "SceneDescription",
    "ViewerState",
    "inverse_solver",
    "nice_ceiling",
    "solve_json_text",
    "json_file_name_ok",
]

#: Arrow length of a base force equal to the tail's weight, as a fraction of the tail's
#: straight length (and of a base moment equal to weight x length).
ARROW_FRACTION = 0.4
#: The colour scale of the tensions never goes below this [N] (a straight, unloaded tail
#: would otherwise stretch tiny tensions over the whole colour map).
MIN_TENSION_SCALE_N = 1.0


@dataclass(frozen=True)
class Command:
    """One command of the viewer: a uniform bend, or cable length offsets.

    Parameters
    ----------
    beta_deg, gamma_deg : tuple of float, shape (n_segments,)
        Uniform-bend angles of every segment [deg] (the paper's recipe, Sec. 4.1), used
        when ``mode == "bend"``.
    offsets_mm : tuple of float, shape (C,)
        Commanded length minus straight length of every cable [mm], used when
        ``mode == "lengths"``.
    mode : {"bend", "lengths"}
    """

    beta_deg: tuple[float, ...]
    gamma_deg: tuple[float, ...]
    offsets_mm: tuple[float, ...]
    mode: str = "bend"

    @classmethod
    def straight(cls, design: TailDesign) -> Command:
        """Build the straight-tail command (every angle and offset 0)."""
        n, c = design.n_segments, design.n_cables
        return cls((0.0,) * n, (0.0,) * n, (0.0,) * c)

    def lengths_m(self, design: TailDesign) -> np.ndarray:
        """Commanded cable lengths, ``(C,)`` [m] (what ``serpentail solve`` would solve)."""
        if self.mode == "bend":
            return cable_lengths(design, uniform_bend(design, self.beta_deg, self.gamma_deg))
        if self.mode == "lengths":
            offsets = np.asarray(self.offsets_mm, dtype=float)
            return straight_cable_lengths(design) + offsets * 1e-3
        raise ValueError(f"mode = {self.mode!r}: must be 'bend' or 'lengths'")

    def cli_arguments(self, design: TailDesign) -> str:
        """Give this command as ``serpentail solve`` arguments (``--bend-deg``/``--lengths-mm``)."""
        if self.mode == "bend":
            values = [*self.beta_deg, *self.gamma_deg]
            return "--bend-deg " + " ".join(f"{v:g}" for v in values)
        lengths_mm = self.lengths_m(design) * 1e3
        return "--lengths-mm " + " ".join(f"{v:.6f}".rstrip("0").rstrip(".") for v in lengths_mm)


@dataclass(frozen=True)
class SceneDescription:
    """Everything the viewer draws and prints for one command (SI units, base frame).

    Shapes use ``N`` subsegments, ``C`` cables.  The base frame has z along the straight
    tail and x up (gravity along -x), as in docs/model.md.

    Attributes
    ----------
    command : Command
    success : bool
        A verified, stable equilibrium was found for ``command``.  When False the
        geometry is that of the last verified equilibrium.
    status, message : str
        The solve's status and its one-line message.
    nearest_offsets_mm : tuple of float or None
        For an infeasible command: the nearest feasible command, as offsets from straight
        [mm] (``Infeasibility.nearest_feasible_lengths_m``).
    disk_center_m : ndarray, shape (N + 1, 3)
        Base plate, then every disk.
    disk2base : ndarray, shape (N + 1, 3, 3)
        Orientation of the base plate and of every disk.
    joint_center_m : ndarray, shape (N, 3)
    link_polyline_m : ndarray, shape (2N + 1, 3)
        Base plate, joint center 1, disk 1, joint center 2, ... along the backbone.
    cable_polylines_m : tuple of ndarray, each (end_c + 1, 3)
        Cable ``c`` through its hole in the base plate and in disks ``1 .. end_c``.
    tensions_N : ndarray, shape (C,)
    taut : ndarray of bool, shape (C,)
        Taut cables (complementarity's active set); the others are slack, tension 0.
    stop_joints : tuple of (int, str, float)
        ``(subsegment index, "beta" or "gamma", stop reaction [N m])`` of every joint on
        a stop.
    com_m, base_force_N, base_moment_Nm : ndarray, shape (3,)
        Tail COM; force and moment of the tail on its mount (about the base origin).
    force_arrow_m, moment_arrow_m : ndarray, shape (3,)
        The base force and moment as arrows scaled to the robot (:data:`ARROW_FRACTION`).
    ghost_polyline_m : ndarray, shape (2N + 1, 3) or None
        Backbone of the kinematic uniform-bend shape of the command (None if it has none).
    tension_scale_N : float
        Upper end of the colour scale [N].
    stable, planar : bool
        Flags as ``serpentail reproduce`` sets them.
    stability_margin : float
        Reduced-Hessian margin [N m/rad^2] (inf when every joint is on a stop or cable).
    solve_time_s : float
        Wall-clock time of the solve [s].
    cli : str
        The equivalent ``serpentail solve`` command line.
    equilibrium : StaticEquilibrium or None
        The result of this command's solve (None if it raised).
    cable_names : tuple of str
    """

    command: Command
    success: bool
    status: str
    message: str
    nearest_offsets_mm: tuple[float, ...] | None
    disk_center_m: np.ndarray
    disk2base: np.ndarray
    joint_center_m: np.ndarray
    link_polyline_m: np.ndarray
    cable_polylines_m: tuple[np.ndarray, ...]
    tensions_N: np.ndarray
    taut: np.ndarray
    stop_joints: tuple[tuple[int, str, float], ...]
    com_m: np.ndarray
    base_force_N: np.ndarray
    base_moment_Nm: np.ndarray
    force_arrow_m: np.ndarray
    moment_arrow_m: np.ndarray
    ghost_polyline_m: np.ndarray | None
    tension_scale_N: float
    stable: bool
    planar: bool
    stability_margin: float
    solve_time_s: float
    cli: str
    equilibrium: StaticEquilibrium | None = field(repr=False, default=None)
    cable_names: tuple[str, ...] = ()

    @property
    def slack(self) -> np.ndarray:
        """(C,) bool: slack cables (drawn grey and dashed)."""
        return ~self.taut

    def panel_markdown(self) -> str:
        """Write the panel text: status, flags, tensions (two decimals), margin, solve time."""
        lines = []
        if self.success:
            lines.append(f"**equilibrium** ({self.status}), solved in {_ms(self.solve_time_s)}")
        else:
            lines.append(f"**NO EQUILIBRIUM** ({self.status}): {self.message}")
            if self.nearest_offsets_mm is not None:
                off = ", ".join(f"{v:+.3f}" for v in self.nearest_offsets_mm)
                lines.append(f"\nnearest feasible command, offsets [mm]: {off}")
            lines.append("\n*showing the last verified equilibrium*")
        flags = []
        if not self.stable:
            flags.append("UNSTABLE")
        if not self.planar:
            flags.append("non-planar")
        if flags:
            lines.append("\n**flags: " + ", ".join(flags) + "**")
        margin = (
            "inf" if not math.isfinite(self.stability_margin) else f"{self.stability_margin:.4g}"
        )
        lines.append(f"\nstability margin: {margin} N m/rad²")
        lines.append("\n| cable | tension [N] | state |\n|---|---|---|")
        for name, t, taut in zip(self.cable_names, self.tensions_N, self.taut, strict=True):
            lines.append(f"| {name} | {t:.2f} | {'taut' if taut else 'slack'} |")
        taut = [n for n, t in zip(self.cable_names, self.taut, strict=True) if t]
        lines.append(f"\ntaut: {', '.join(taut) if taut else 'none'}")
        if self.stop_joints:
            stops = ", ".join(f"{h}_{i + 1} ({r:.3g} N m)" for i, h, r in self.stop_joints)
            lines.append(f"\non a stop: {stops}")
        lines.append(f"\n`serpentail solve {self.cli}`")
        return "\n".join(lines)


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.2f} ms"


def nice_ceiling(value: float) -> float:
    """Round ``value`` (> 0) up to the nearest 1, 2, 2.5 or 5 x 10^k."""
    value = max(float(value), 1e-12)
    power = 10.0 ** math.floor(math.log10(value))
    for step in (1.0, 2.0, 2.5, 5.0, 10.0):
        if step * power >= value * (1 - 1e-12):
            return step * power
    return 10.0 * power  # pragma: no cover


def solve_json_text(eq: StaticEquilibrium) -> str:
    """``eq`` as ``serpentail solve --json`` prints it (``eq.to_dict()``, indented)."""
    return json.dumps(eq.to_dict(), indent=2)


def json_file_name_ok(name: str) -> bool:
    """Tell whether the JSON button may write ``name``: a file name ending in ``.json``.

    No folders (the button writes only into the folder of the viewer's default JSON
    file, whatever the page sends), and not ``.`` or ``..``.
    """
    return Path(name).name == name and name not in (".", "..") and name.endswith(".json")


def inverse_solver():
    """``serpentail.solve_inverse`` when the installed serpentail has it, else None.

    The viewer's target mode needs it; without it the mode switch is hidden.
    """
    try:
        package = importlib.import_module(__name__.split(".")[0])
        return getattr(package, "solve_inverse", None)
    except ImportError:  # pragma: no cover
        return None


def backbone(design: TailDesign, q: np.ndarray):
    """Disk centres and frames (with the base plate), joint centres, backbone polyline."""
    pose = forward_kinematics(design, q)
    centers = np.vstack([np.zeros((1, 3)), pose.disk_center_m])
    frames = np.concatenate([np.eye(3)[None], pose.disk2base], axis=0)
    polyline = np.empty((2 * design.n_subsegments + 1, 3))
    polyline[0] = 0.0
    polyline[1::2] = pose.joint_center_m
    polyline[2::2] = pose.disk_center_m
    return pose, centers, frames, polyline


def cable_polylines(design: TailDesign, pose) -> tuple[np.ndarray, ...]:
    """Every cable through its base-plate hole and its disks' holes, each ``(end_c + 1, 3)``."""
    arr = design.arrays
    holes = hole_positions(design, pose)  # (C, N, 3)
    return tuple(
        np.vstack([arr.hole_local_m[c][None], holes[c, : arr.cable_end_disk[c]]])
        for c in range(design.n_cables)
    )


class ViewerState:
    """The viewer's state: a design and its last verified equilibrium (the warm start).

    Parameters
    ----------
    design : TailDesign

    Examples
    --------
    >>> import serpentail as st
    >>> from serpentail.viewer.state import Command, ViewerState
    >>> state = ViewerState(st.TailDesign.paper())
    >>> scene = state.update(Command.straight(state.design))
    >>> f"{scene.tensions_N[0]:.2f} N"
    '14.37 N'
    """

    def __init__(self, design: TailDesign) -> None:
        self.design = design
        self.last: StaticEquilibrium | None = None
        self.scene: SceneDescription | None = None
        a = design.disk_to_joint_m + design.joint_to_disk_m
        self.length_m = a * design.n_subsegments
        self.weight_N = design.total_mass_kg * abs(design.gravity_m_s2)

    def update(self, command: Command) -> SceneDescription:
        """Solve ``command`` (warm-started from the last verified equilibrium) and describe it.

        Never raises for a bad or infeasible command: the description says why it failed.
        """
        design = self.design
        t0 = time.perf_counter()
        eq, error = None, ""
        try:
            lengths = command.lengths_m(design)
            eq = solve_statics(design, lengths, initial=self.last)
        except (SerpentailError, ValueError, FloatingPointError) as exc:
            error = " ".join(str(exc).splitlines())
        elapsed = time.perf_counter() - t0
        if eq is not None and eq.success:
            self.last = eq
        shown = self.last if self.last is not None else eq
        if eq is not None and eq.status == "unstable":
            shown = eq  # a verified saddle: drawn, flagged UNSTABLE, never a warm start
        if shown is None:  # no equilibrium yet: draw the straight tail, tension-free
            shown = solve_statics(design, straight_cable_lengths(design))
        nearest = None
        if eq is not None and eq.infeasibility is not None:
            lmin = eq.infeasibility.nearest_feasible_lengths_m - straight_cable_lengths(design)
            nearest = tuple(float(v) for v in lmin * 1e3)
        self.scene = self._describe(
            command,
            shown,
            ok=eq is not None and eq.success,
            status=eq.status if eq is not None else "command",
            message=eq.message if eq is not None else error,
            nearest=nearest,
            elapsed=elapsed,
            current=eq,
        )
        return self.scene

    def _ghost(self, command: Command) -> np.ndarray | None:
        """Backbone of the kinematic uniform-bend shape for ``command`` (or None)."""
        design = self.design
        try:
            if command.mode == "bend":
                q = uniform_bend(design, command.beta_deg, command.gamma_deg)
            else:
                kin = solve_kinematic(design, command.lengths_m(design))
                if not kin.success:
                    return None
                q = kin.q
        except (SerpentailError, ValueError, FloatingPointError):
            return None
        return backbone(design, q)[3]

    def _describe(self, command, shown, *, ok, status, message, nearest, elapsed, current):
        design = self.design
        pose, centers, frames, polyline = backbone(design, shown.q)
        stops = tuple(
            (int(m // 2), "beta" if m % 2 == 0 else "gamma", float(shown.stop_reactions_Nm[m]))
            for m in np.flatnonzero(shown.at_limit)
        )
        force_scale = ARROW_FRACTION * self.length_m / self.weight_N
        moment_scale = force_scale / self.length_m
        tensions = np.asarray(shown.tensions_N, dtype=float)
        return SceneDescription(
            command=command,
            success=ok,
            status=str(status),
            message=" ".join(str(message).splitlines()),
            nearest_offsets_mm=nearest,
            disk_center_m=centers,
            disk2base=frames,
            joint_center_m=pose.joint_center_m,
            link_polyline_m=polyline,
            cable_polylines_m=cable_polylines(design, pose),
            tensions_N=tensions,
            taut=np.asarray(shown.taut, dtype=bool),
            stop_joints=stops,
            com_m=np.asarray(shown.com_m, dtype=float),
            base_force_N=np.asarray(shown.base_force_N, dtype=float),
            base_moment_Nm=np.asarray(shown.base_moment_Nm, dtype=float),
            force_arrow_m=np.asarray(shown.base_force_N) * force_scale,
            moment_arrow_m=np.asarray(shown.base_moment_Nm) * moment_scale,
            ghost_polyline_m=self._ghost(command),
            tension_scale_N=nice_ceiling(max(MIN_TENSION_SCALE_N, float(tensions.max()))),
            stable=bool(shown.stable),
            planar=bool(np.max(np.abs(shown.gamma_deg)) <= PLANAR_TOL_DEG),
            stability_margin=float(shown.stability_margin),
            solve_time_s=elapsed,
            cli=command.cli_arguments(design),
            equilibrium=current,
            cable_names=tuple(design.cable_names),
        )
