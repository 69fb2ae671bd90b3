"""The viewer's target mode as plain data: from a tip or COM target to a scene description.

Nothing here imports viser.  :class:`TargetState` holds the last inverse answer that held
the tail (every solve warm-starts from it) and turns a target point into a
:class:`TargetDescription`: the scene of the equilibrium found (drawn with the command
mode's :class:`~serpentail.viewer.state.SceneDescription`), the target, and for an
unreachable target the nearest point found and its distance.  A failed or raising solve
never raises here: the description carries its one-line message and the drawn shape
stays the last verified equilibrium.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..design.tail import TailDesign
from ..errors import SerpentailError
from ..model.cables import straight_cable_lengths
from ..statics.solver import solve_statics
from .state import Command, SceneDescription, ViewerState, inverse_solver

__all__ = ["TARGET_KINDS", "TargetDescription", "TargetState", "point_of"]

#: The targets the viewer offers: the tip (center of the last disk) or the tail's COM.
TARGET_KINDS = ("tip", "com")


def point_of(scene: SceneDescription, kind: str) -> np.ndarray:
    """Return the tip (last disk center) or the COM of ``scene``, ``(3,)`` [m]."""
    if kind == "tip":
        return np.asarray(scene.disk_center_m[-1], dtype=float)
    if kind == "com":
        return np.asarray(scene.com_m, dtype=float)
    raise ValueError(f"target kind = {kind!r}: must be one of {TARGET_KINDS}")


def _mm(point_m) -> str:
    # round first: -0.0 + 0.0 is 0.0, so a point on a plane of symmetry never prints "-0.0"
    return ", ".join(f"{round(v * 1e3, 1) + 0.0:.1f}" for v in np.asarray(point_m, dtype=float))


@dataclass(frozen=True)
class TargetDescription:
    """What the viewer draws and prints for one target (SI units, base frame).

    Attributes
    ----------
    kind : {"tip", "com"}
    target_m : ndarray, shape (3,)
        The target point [m].
    success : bool
        The target is held by a verified, stable equilibrium (``InverseResult.success``).
    status : str
        ``"ok"``, ``"unreachable"``, ``"not_converged"`` or ``"error"`` (the solve raised).
    message : str
        One line.
    scene : SceneDescription
        The equilibrium drawn: the inverse's, or the last verified one when it has none.
    nearest_m : ndarray, shape (3,) or None
        For an unreachable target: the nearest point found [m].
    error_m : float
        Distance of the achieved point from the target [m] (nan if the solve raised).
    inverse : InverseResult or None
        The answer of ``solve_inverse`` (None if it raised).
    """

    kind: str
    target_m: np.ndarray
    success: bool
    status: str
    message: str
    scene: SceneDescription
    nearest_m: np.ndarray | None
    error_m: float
    inverse: object = field(repr=False, default=None)

    def headline(self) -> str:
        """Write the target's line of the panel (``unreachable: ...; nearest point ...``)."""
        what = "tip" if self.kind == "tip" else "COM"
        if self.success:
            return (
                f"**target {what}** {_mm(self.target_m)} mm: held, {self.error_m * 1e3:.4f} mm away"
            )
        if self.status == "unreachable" and self.nearest_m is not None:
            return (
                f"**unreachable**: {self.message}; nearest point {_mm(self.nearest_m)} mm, "
                f"{self.error_m * 1e3:.1f} mm away"
            )
        return f"**{self.status}** (target {what} {_mm(self.target_m)} mm): {self.message}"

    def panel_markdown(self) -> str:
        """Write the panel text: the target's line, then the equilibrium's panel."""
        lines = [self.headline()]
        if self.scene.equilibrium is None or not self.scene.success:
            lines.append("\n*showing the last verified equilibrium*")
        lines.append("\n" + self.scene.panel_markdown())
        return "\n".join(lines)


class TargetState:
    """Target mode's state: a design, the target kind and the last answer (the warm start).

    Parameters
    ----------
    design : TailDesign
    kind : {"tip", "com"}
    initial : InverseResult or StaticEquilibrium, optional
        The first warm start (the viewer passes the equilibrium shown in command mode).
    solve : callable, optional
        ``solve_inverse`` (default: :func:`serpentail.solve_inverse`).
    """

    def __init__(self, design: TailDesign, kind: str = "tip", initial=None, solve=None) -> None:
        if kind not in TARGET_KINDS:
            raise ValueError(f"target kind = {kind!r}: must be one of {TARGET_KINDS}")
        self.design = design
        self.kind = kind
        self.last = initial
        self.solve = solve or inverse_solver()
        self.view = ViewerState(design)
        self.shown = getattr(initial, "equilibrium", initial)
        self.description: TargetDescription | None = None

    def _solve(self, target_m: np.ndarray, initial):
        key = "tip_m" if self.kind == "tip" else "com_m"
        return self.solve(self.design, initial=initial, **{key: target_m})

    def update(self, target_m) -> TargetDescription:
        """Solve for ``target_m`` ``(3,)`` [m] (warm-started) and describe the answer.

        A warm start that ends short of the target is retried cold (``solve_inverse``
        searches other starts only then), and the closer answer is kept.  Never raises
        for a bad target or a failed solve.
        """
        target = np.asarray(target_m, dtype=float).reshape(-1)
        t0 = time.perf_counter()
        inv, error = None, ""
        try:
            inv = self._solve(target, self.last)
            if inv.status != "ok" and self.last is not None:
                cold = self._solve(target, None)
                if cold.status == "ok" or (cold.equilibrium.success and cold.error_m < inv.error_m):
                    inv = cold
        except (SerpentailError, ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:
            error = " ".join(str(exc).splitlines()) or type(exc).__name__
        elapsed = time.perf_counter() - t0
        eq = inv.equilibrium if inv is not None else None
        held = eq is not None and bool(eq.success)
        if held:
            self.last, self.shown = inv, eq
        shown = self.shown
        if shown is None:  # nothing verified yet: the straight tail
            shown = solve_statics(self.design, straight_cable_lengths(self.design))
        offsets = (
            np.asarray(shown.commanded_lengths_m) - straight_cable_lengths(self.design)
        ) * 1e3
        n = self.design.n_segments
        command = Command((0.0,) * n, (0.0,) * n, tuple(float(v) for v in offsets), "lengths")
        scene = self.view._describe(
            command,
            shown,
            ok=held,
            status=eq.status if eq is not None else "error",
            message=eq.message if eq is not None else error,
            nearest=None,
            elapsed=elapsed,
            current=eq if held else None,
        )
        unreachable = inv is not None and inv.status == "unreachable" and held
        self.description = TargetDescription(
            kind=self.kind,
            target_m=target,
            success=inv is not None and bool(inv.success),
            status=inv.status if inv is not None else "error",
            message=" ".join(str(inv.message if inv is not None else error).splitlines()),
            scene=scene,
            nearest_m=np.asarray(inv.achieved_m, dtype=float) if unreachable else None,
            error_m=float(inv.error_m) if inv is not None else float("nan"),
            inverse=inv,
        )
        return self.description
