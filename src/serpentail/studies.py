"""The paper's Section 5 studies, as named presets of :func:`serpentail.sweep`.

Each study is a list of steps (a design and a cable command per step) plus the name and
unit of what varies.  Presets work for any two-segment tail; the parameters they vary
(stiffness of segment 1 or 2, added disk mass) exist on every design.

=====================  ==========================================================  =====
name                   steps                                                       paper
=====================  ==========================================================  =====
``parallel``           kinematic beta of every joint 0..30 deg, step 5              Fig. 3, 4
``antagonistic``       beta_1-3 = b, beta_4-6 = -b, b = 0..30 deg, step 5           Fig. 5, 6
``stiffness-1``        segment-1 springs 4500..16500 N/m, step 3000, straight cmd   Fig. 7
``stiffness-2``        segment-2 springs 1000..7000 N/m, step 1500, straight cmd    Fig. 7
``mass-distributed``   0..20 g added to every disk, step 5, straight command        Fig. 8a
``mass-tip``           0..100 g added to the tip disk, step 25, straight command    Fig. 8b
=====================  ==========================================================  =====
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .design.tail import TailDesign
from .errors import CommandError
from .model.cables import cable_lengths, straight_cable_lengths
from .model.kinematic_model import uniform_bend
from .sweep import SweepResult, sweep

__all__ = ["Study", "STUDY_NAMES", "paper_study", "run_study", "bend_study"]


@dataclass(frozen=True)
class Study:
    """A named sweep: designs and commands for every step.

    Attributes
    ----------
    name, title : str
    parameter_name, parameter_unit : str
    values : ndarray (S,)
        The swept parameter, in ``parameter_unit``.
    designs : tuple of TailDesign (S,)
    lengths_m : ndarray (S, C)
        Commanded cable lengths [m].
    kinematic_q : ndarray (S, 2N)
        Kinematic-model (uniform-bend) joint angles of each command [rad].
    """

    name: str
    title: str
    parameter_name: str
    parameter_unit: str
    values: np.ndarray
    designs: tuple[TailDesign, ...] = field(repr=False)
    lengths_m: np.ndarray = field(repr=False)
    kinematic_q: np.ndarray = field(repr=False)

    def run(self, method: str = "exact", **kwargs) -> SweepResult:
        """Solve every step by continuation (see :func:`serpentail.sweep`)."""
        return sweep(
            list(self.designs),
            self.lengths_m,
            values=self.values,
            parameter_name=self.parameter_name,
            parameter_unit=self.parameter_unit,
            kinematic_q=self.kinematic_q,
            method=method,
            **kwargs,
        )


def bend_study(
    design: TailDesign,
    beta_deg,
    gamma_deg=None,
    *,
    values=None,
    name: str = "bend",
    title: str = "uniform-bend commands",
    parameter_name: str = "beta_kinematic",
    parameter_unit: str = "deg",
) -> Study:
    """Build a sweep of uniform-bend commands (the paper's recipe for cable lengths).

    Parameters
    ----------
    design : TailDesign
    beta_deg, gamma_deg : array_like (S, n_segments)
        Per-segment kinematic angles of every step [deg] (gamma defaults to 0).
    values : array_like (S,), optional
        The swept parameter (default: the first segment's beta).
    """
    beta = np.atleast_2d(np.asarray(beta_deg, dtype=float))
    gamma = np.zeros_like(beta) if gamma_deg is None else np.atleast_2d(gamma_deg)
    q = uniform_bend(design, beta, gamma)
    lengths = cable_lengths(design, q)
    vals = beta[:, 0] if values is None else np.asarray(values, dtype=float)
    return Study(
        name,
        title,
        parameter_name,
        parameter_unit,
        vals,
        (design,) * len(vals),
        lengths,
        q,
    )


def _design_study(name, title, pname, unit, values, designs) -> Study:
    lengths = np.stack([straight_cable_lengths(d) for d in designs])
    q = np.zeros((len(designs), designs[0].n_joints))
    return Study(name, title, pname, unit, np.asarray(values, float), tuple(designs), lengths, q)


def _two_segments(design: TailDesign, name: str) -> None:
    if design.n_segments != 2:
        raise CommandError(
            f"study {name!r} is the paper's two-segment study; this design has "
            f"{design.n_segments} segments"
        )


def _parallel(d: TailDesign) -> Study:
    b = np.arange(0.0, 30.0 + 1e-9, 5.0)
    return bend_study(
        d,
        np.stack([b] * d.n_segments, axis=1),
        name="parallel",
        title="Parallel bending: every beta joint commanded to the same angle",
    )


def _antagonistic(d: TailDesign) -> Study:
    _two_segments(d, "antagonistic")
    b = np.arange(0.0, 30.0 + 1e-9, 5.0)
    return bend_study(
        d,
        np.stack([b, -b], axis=1),
        name="antagonistic",
        title="Antagonistic bending: beta_1-3 = b, beta_4-6 = -b",
        parameter_name="beta_1_3_kinematic",
    )


def _stiffness(d: TailDesign, seg: int, values: Sequence[float]) -> Study:
    _two_segments(d, f"stiffness-{seg + 1}")
    designs = [d.replace_segment(seg, spring_stiffness_N_per_m=float(k)) for k in values]
    return _design_study(
        f"stiffness-{seg + 1}",
        f"Segment-{seg + 1} spring stiffness, zero cable displacement",
        f"k_segment_{seg + 1}",
        "N/m",
        values,
        designs,
    )


def _disk_masses(d: TailDesign) -> list[float]:
    """Mass of every whole disk [kg] (per-segment overrides included)."""
    return [d.disk_mass_kg if s.disk_mass_kg is None else s.disk_mass_kg for s in d.segments]


def _mass_distributed(d: TailDesign) -> Study:
    added_g = np.arange(0.0, 20.0 + 1e-9, 5.0)
    base = _disk_masses(d)
    designs = []
    for m in added_g * 1e-3:
        new = d.replace(disk_mass_kg=d.disk_mass_kg + m, tip_disk_mass_kg=d.tip_disk_mass_kg + m)
        for j, s in enumerate(d.segments):
            if s.disk_mass_kg is not None:
                new = new.replace_segment(j, disk_mass_kg=base[j] + m)
        designs.append(new)
    return _design_study(
        "mass-distributed",
        "Mass added to every disk, zero cable displacement",
        "added_mass_per_disk",
        "g",
        added_g,
        designs,
    )


def _mass_tip(d: TailDesign) -> Study:
    added_g = np.arange(0.0, 100.0 + 1e-9, 25.0)
    designs = [d.replace(tip_disk_mass_kg=d.tip_disk_mass_kg + m * 1e-3) for m in added_g]
    return _design_study(
        "mass-tip",
        "Mass added to the tip disk, zero cable displacement",
        "added_tip_mass",
        "g",
        added_g,
        designs,
    )


_BUILDERS = {
    "parallel": _parallel,
    "antagonistic": _antagonistic,
    "stiffness-1": lambda d: _stiffness(d, 0, np.arange(4500.0, 16500.0 + 1e-9, 3000.0)),
    "stiffness-2": lambda d: _stiffness(d, 1, np.arange(1000.0, 7000.0 + 1e-9, 1500.0)),
    "mass-distributed": _mass_distributed,
    "mass-tip": _mass_tip,
}
#: Names of the paper's studies, in the order of its figures.
STUDY_NAMES: tuple[str, ...] = tuple(_BUILDERS)


def paper_study(name: str, design: TailDesign | None = None) -> Study:
    """Return the paper's study ``name`` (see the module table) on ``design`` (default: Table 3)."""
    if name not in _BUILDERS:
        raise CommandError(f"study {name!r}: must be one of {', '.join(STUDY_NAMES)}")
    return _BUILDERS[name](TailDesign.paper() if design is None else design)


def run_study(
    name: str, design: TailDesign | None = None, method: str = "exact", **kwargs
) -> SweepResult:
    """Build and solve a paper study: ``paper_study(name, design).run(method)``."""
    return paper_study(name, design).run(method, **kwargs)
