"""The benchmark's cases: the paper's Section 5 studies, the fine sweep, the scaling tails.

Every case is a :class:`Case`: a design and its commanded cable lengths.  The Section 5
cases are the steps of :data:`serpentail.studies.STUDY_NAMES` on the paper's tail
(:func:`section5_cases`); the warm sweep is the parallel study in finer steps
(:func:`fine_parallel_study`); the scaling tails are the paper's tail refined to
``2 x n`` subsegments (:func:`scaling_design`), each with a bent and a straight command
(:func:`scaling_cases`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..model.cables import cable_lengths, straight_cable_lengths
from ..model.kinematic_model import uniform_bend
from ..studies import STUDY_NAMES, Study, bend_study, paper_study

__all__ = [
    "Case",
    "QUICK_CASES",
    "SCALING_SUBSEGMENTS",
    "SCALING_SEGMENT_BEND_DEG",
    "SCALING_COMMANDS",
    "SCALING_SCALED_FIELDS",
    "SCALING_WHY",
    "study_cases",
    "section5_cases",
    "baseline_case",
    "fine_parallel_study",
    "scaling_design",
    "scaling_case",
    "scaling_cases",
]

#: The quick run's Section 5 cases: (study, step index).
QUICK_CASES = (("parallel", 0), ("parallel", 3), ("antagonistic", 3))
#: Subsegments per segment of the scaling tails (two segments each; 3 is the paper's tail).
SCALING_SUBSEGMENTS = (3, 6, 12, 24, 48)
#: Per-segment bend of the scaling's bent command [deg]: the total bend of segment 1 and 2
#: in beta, then in gamma, spread evenly over the segment's joints (10 / -10 deg in beta,
#: 5 / 3 deg in gamma per joint at three subsegments, the paper's tail).
SCALING_SEGMENT_BEND_DEG = ((30.0, -30.0), (15.0, 9.0))
#: The scaling's commands: the bent one above, and the straight tail's cable lengths.
SCALING_COMMANDS = ("bent", "straight")
#: Fields of :class:`TailDesign` that :func:`scaling_design` scales with the subsegment
#: length (lengths along the tail, masses per subsegment, the joint range).
SCALING_SCALED_FIELDS = (
    "disk_to_joint_m",
    "joint_to_disk_m",
    "spring_joint_offset_m",
    "spring_disk_offset_m",
    "spring_rest_length_m",
    "disk_com_offset_m",
    "tip_com_offset_m",
    "disk_mass_kg",
    "tip_disk_mass_kg",
    "joint_center_mass_kg",
    "joint_limit_rad",
)
#: Why the scaling refines the paper's tail instead of growing it (printed and in JSON).
SCALING_WHY = (
    "Why refine rather than grow: this is the same physical tail (480 mm, the paper's "
    "masses, each segment's spring compliance and bending range; only the geometric "
    "stiffness of the springs' pre-stretch fades with n) discretized more finely, "
    "the cost-versus-joints question of a researcher refining the model; adding "
    "subsegments of the paper's 80 mm geometry instead makes a 2 x 48 x 80 mm = 7.7 m tail "
    "that hangs down under its own weight with its base joints on their stops, a different "
    "and degenerate problem"
)


@dataclass(frozen=True)
class Case:
    """One statics problem: a design and its commanded cable lengths.

    Attributes
    ----------
    name : str
        The study and its parameter, e.g. ``"parallel 15 deg"``, ``"mass-tip 25 g"``.
    design : TailDesign
        The tail.
    lengths_m : ndarray (C,)
        Commanded cable lengths [m].
    """

    name: str
    design: TailDesign = field(repr=False)
    lengths_m: np.ndarray = field(repr=False)


def study_cases(study: Study, steps: Sequence[int] | None = None) -> list[Case]:
    """Turn the steps of a study into cases, named ``"<study> <value><unit>"``.

    Parameters
    ----------
    study : Study
        A study of :mod:`serpentail.studies`.
    steps : sequence of int, optional
        Indices of the steps to take (default: every step).

    Returns
    -------
    list of Case
    """
    unit = f" {study.parameter_unit}" if study.parameter_unit else ""
    picked = range(len(study.values)) if steps is None else steps
    return [
        Case(
            f"{study.name} {study.values[k]:g}{unit}",
            study.designs[k],
            np.array(study.lengths_m[k], dtype=float),
        )
        for k in picked
    ]


def section5_cases(quick: bool = False) -> list[Case]:
    """Every step of the paper's Section 5 studies, on the paper's tail.

    Parameters
    ----------
    quick : bool
        Only the three steps of :data:`QUICK_CASES`.

    Returns
    -------
    list of Case
        34 cases (six of them the baseline command on the paper's tail, once per study),
        in the order of :data:`serpentail.studies.STUDY_NAMES`.
    """
    if quick:
        cases = []
        for name, k in QUICK_CASES:
            cases += study_cases(paper_study(name), [k])
        return cases
    return [case for name in STUDY_NAMES for case in study_cases(paper_study(name))]


def baseline_case() -> Case:
    """Build the paper's baseline: :meth:`TailDesign.paper`, cables at straight lengths.

    Returns
    -------
    Case
    """
    design = TailDesign.paper()
    return Case("paper baseline (straight)", design, straight_cable_lengths(design))


def fine_parallel_study(to_deg: float = 30.0, step_deg: float = 0.1) -> Study:
    """Build the "parallel" study in finer steps: every beta joint 0 -> ``to_deg`` [deg].

    Built like :func:`serpentail.studies.paper_study` ``("parallel")`` (uniform-bend
    commands of :func:`serpentail.studies.bend_study`), with ``round(to_deg / step_deg)
    + 1`` steps, both ends included.

    Parameters
    ----------
    to_deg : float
        The last bend [deg].
    step_deg : float
        The step [deg].

    Returns
    -------
    Study
    """
    design = TailDesign.paper()
    n = int(round(to_deg / step_deg)) + 1
    b = np.linspace(0.0, to_deg, n)
    return bend_study(
        design,
        np.stack([b] * design.n_segments, axis=1),
        name="sweep",
        title=f"Parallel bending 0 -> {to_deg:g} deg in {step_deg:g} deg steps",
    )


def scaling_design(subsegments: int) -> TailDesign:
    """Refine the paper's tail to ``subsegments`` subsegments in each of its two segments.

    The same physical tail, discretized more finely: with ``f = 3 / subsegments`` (1 for
    the paper's three subsegments), every field of :data:`SCALING_SCALED_FIELDS` (the
    subsegment's lengths and spring anchors, the disk and joint-center masses, the tip
    disk's mass and COM offset, the joint limit) is multiplied by ``f`` and each segment's
    spring stiffness is divided by ``f``; the hole and spring radii, the cables and gravity
    are the paper's.  So the tail stays 480 mm long with (nearly) the paper's mass (the
    joint centers' total is the same; the disks' total grows by ``(1 - f)`` times the
    difference between a whole disk and the lighter tip disk, 3 % of the tail's mass at
    ``n = 48``, as more whole disks stand in for part of the tip disk), and each
    segment's bending range (the sum of its joint limits) and the elastic part of its
    bending compliance (the sum over its joints of ``1 / (k (dL_sp/dq)^2)``, the spring
    moment arm being the unscaled spring radius) stay the same.  The geometric stiffness of
    the springs' pre-stretch (``F dL_sp^2/dq^2``: the paper's springs pull about 30 N at
    the straight tail, and ``d2L/dq2`` scales with ``f``) does not: it is about 44 % of a
    joint's stiffness at the straight pose of the paper's tail and fades as ``n`` grows, so
    the refined tail is somewhat softer (docs/performance.md).

    Parameters
    ----------
    subsegments : int
        Subsegments per segment, >= 1.

    Returns
    -------
    TailDesign
    """
    paper = TailDesign.paper()
    f = 3.0 / subsegments
    design = paper.replace(
        **{key: getattr(paper, key) * f for key in SCALING_SCALED_FIELDS},
        name=f"paper, refined to 2 x {subsegments} subsegments",
    )
    for j, seg in enumerate(paper.segments):
        design = design.replace_segment(
            j, subsegments=subsegments, spring_stiffness_N_per_m=seg.spring_stiffness_N_per_m / f
        )
    return design


def scaling_case(subsegments: int, command: str = "bent", design: TailDesign | None = None) -> Case:
    """Build a scaling command on :func:`scaling_design`.

    Parameters
    ----------
    subsegments : int
        Subsegments per segment.
    command : {"bent", "straight"}
        ``"bent"``: a uniform bend of each segment with the segment totals of
        :data:`SCALING_SEGMENT_BEND_DEG` (beta +30 / -30 deg, gamma +15 / +9 deg), spread
        evenly over the segment's joints, as the cable lengths of that configuration
        (:func:`serpentail.cable_lengths`).  ``"straight"``: the straight tail's cable
        lengths (the paper's baseline command).
    design : TailDesign, optional
        :func:`scaling_design` ``(subsegments)``, when already built.

    Returns
    -------
    Case
        Named ``"2 x <subsegments> <command>"``.
    """
    design = scaling_design(subsegments) if design is None else design
    if command == "straight":
        lengths = straight_cable_lengths(design)
    elif command == "bent":
        (b1, b2), (g1, g2) = SCALING_SEGMENT_BEND_DEG
        n = subsegments
        q = uniform_bend(design, [b1 / n, b2 / n], [g1 / n, g2 / n])
        lengths = cable_lengths(design, q)
    else:
        raise CommandError(f"scaling command {command!r}: must be one of {SCALING_COMMANDS}")
    return Case(f"2 x {subsegments} {command}", design, lengths)


def scaling_cases(subsegments: int) -> list[Case]:
    """Build both scaling commands (:data:`SCALING_COMMANDS`) on :func:`scaling_design`.

    Parameters
    ----------
    subsegments : int
        Subsegments per segment.

    Returns
    -------
    list of Case
        The bent case, then the straight one, on one shared design.
    """
    design = scaling_design(subsegments)
    return [scaling_case(subsegments, command, design) for command in SCALING_COMMANDS]
