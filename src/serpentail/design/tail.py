"""Tail designs: frozen, validated parameter sets in SI units.

A tail is an ordered sequence of :class:`~serpentail.design.segment.Segment` objects
sharing one geometry, one mass model, one joint limit and one gravity.  Subsegment ``i``
(1-based, base to tip) holds the universal joint ``(beta_i, gamma_i)`` and ends at disk
``i``; disk 0 is the base plate of the actuation module.  Every cable of segment ``j``
terminates at that segment's last disk.

Inside the package everything is SI (m, kg, N, rad).  The TOML file (see
:mod:`serpentail.design.files`) uses mm, g and degrees, with the unit in every key.

How the modules of :mod:`serpentail.design` depend on each other (one way, no cycle):

* :mod:`~.vocabulary` (fields, units, ranges, thresholds, messages) at the bottom;
  :mod:`~.geometry` (the Table 1 spring anchors, the cross-field rules),
  :mod:`~.segment` and :mod:`~.paper` (the paper's values) on it;
* the file modules below this one: :mod:`~.toml_read` turns a file into the keyword
  arguments of :class:`TailDesign` and :mod:`~.toml_write` writes them back, so neither
  needs the class; ``from_toml`` and ``to_toml`` here call them;
* :mod:`~.files`, the public face of the file format (``load_design``, ``dump_design``),
  above this module.

The shared vocabulary moved below both the dataclass and the file code, rather than the
file code above the dataclass, so that ``TailDesign.from_toml`` stays an ordinary method
with a plain import, and no registry or late binding is needed to break a cycle.

The names that lived here before that split (``check_number``, ``check_geometry``,
``FieldLabels``, ``REALISTIC_RANGES``, the thresholds, ...) are still importable from
this module.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ..errors import DesignError
from .dynamics import DynamicsParameters
from .geometry import (
    FieldLabels,
    check_geometry,
    spring_anchor_local_m,
    spring_anchors_about_joint_m,
)
from .paper import PAPER_FIELDS, PAPER_SEGMENTS
from .segment import Segment
from .toml_read import only_design_errors, parse_design, read_design_file
from .toml_write import design_toml
from .vocabulary import (
    ANCHOR_GAP_TOL_M,
    DEFAULT_GRAVITY_M_S2,
    DEFAULT_JOINT_LIMIT_RAD,
    DUPLICATE_ANGLE_TOL_RAD,
    MAX_CABLES_PER_SEGMENT,
    MAX_SUBSEGMENTS,
    MIN_CLEARANCE_M,
    REALISTIC_RANGES,
    TAIL_FIELD_RULES,
    allowed_text,
    check_field,
    check_field_names,
    check_joint_limit_rad,
    check_number,
    duplicate_angle,
    shown,
)

__all__ = [
    "Segment",
    "TailDesign",
    "TailArrays",
    "FieldLabels",
    "check_number",
    "check_geometry",
    "allowed_text",
    "REALISTIC_RANGES",
    # re-exported from .vocabulary, where they moved
    "ANCHOR_GAP_TOL_M",
    "DUPLICATE_ANGLE_TOL_RAD",
    "MAX_CABLES_PER_SEGMENT",
    "MAX_SUBSEGMENTS",
    "MIN_CLEARANCE_M",
    "duplicate_angle",
]


@dataclass(frozen=True)
class TailArrays:
    """Flat arrays derived from a design, consumed by the numerical core (SI units).

    Shapes use ``N`` subsegments, ``n = 2N`` joints and ``C`` cables.

    Attributes
    ----------
    n_subsegments, n_joints, n_cables : int
        ``N``, ``2N`` and ``C``.
    sub_segment : ndarray of int, shape (N,)
        0-based segment of each subsegment.
    sub_stiffness_N_per_m, sub_preload_N : ndarray, shape (N,)
        Spring stiffness [N/m] and preload [N] of each subsegment.
    cable_segment : ndarray of int, shape (C,)
        0-based segment of each cable.
    cable_end_disk : ndarray of int, shape (C,)
        1-based index of the disk where each cable terminates.
    cable_mask : ndarray of bool, shape (C, N)
        True where subsegment ``i`` carries cable ``c``.
    hole_local_m : ndarray, shape (C, 3)
        Hole of each cable in a disk frame [m].
    joint_center_mass_kg, disk_mass_kg : ndarray, shape (N,)
        Mass of each joint center and disk [kg] (the last disk is the tip disk).
    disk_com_offset_m : ndarray, shape (N,)
        COM offset of each disk from its center toward the base [m].
    spring_anchor_local_m : ndarray, shape (2, 2, 2, 3)
        The spring anchors of Table 1, indexed ``[joint type h (beta, gamma), end (first,
        second), spring n, xyz]``, each in the frame of the body it is fixed to and
        relative to that body's origin [m]: beta from disk ``i-1`` to joint center ``i``,
        gamma from joint center ``i`` to disk ``i``
        (:func:`~serpentail.design.geometry.spring_anchor_local_m`).  The single source
        of the anchors; the next two fields are derived from it.
    spring_parent_anchor_m, spring_child_anchor_m : ndarray, shape (2, 2, 3)
        The first and second end of each spring relative to the joint center, indexed
        ``[joint type h, spring n, xyz]`` [m]
        (:func:`~serpentail.design.geometry.spring_anchors_about_joint_m`).
    """

    n_subsegments: int
    n_joints: int
    n_cables: int
    sub_segment: np.ndarray
    sub_stiffness_N_per_m: np.ndarray
    sub_preload_N: np.ndarray
    cable_segment: np.ndarray
    cable_end_disk: np.ndarray
    cable_mask: np.ndarray
    hole_local_m: np.ndarray
    joint_center_mass_kg: np.ndarray
    disk_mass_kg: np.ndarray
    disk_com_offset_m: np.ndarray
    spring_anchor_local_m: np.ndarray
    spring_parent_anchor_m: np.ndarray
    spring_child_anchor_m: np.ndarray


@dataclass(frozen=True)
class TailDesign:
    """A complete tail design (SI units).

    Parameters
    ----------
    segments : sequence of Segment
        Base to tip.
    disk_to_joint_m, joint_to_disk_m : float
        Distance from a subsegment's base disk to its joint center, and from the joint
        center to its tip disk [m] (L_dsk2jnt, L_jnt2dsk).
    hole_radius_m : float
        Radius of the cable routing holes [m] (r_h).
    spring_radius_m : float
        Lateral offset of the spring anchors from the tail axis [m] (r_sp).
    spring_joint_offset_m, spring_disk_offset_m : float
        Axial offsets of the spring anchors from the joint center and from the disk [m]
        (d_sp,jnt and d_sp,dsk, Table 1).
    spring_rest_length_m : float
        Unloaded spring length [m] (L_sp,0).
    disk_mass_kg, tip_disk_mass_kg, joint_center_mass_kg : float
        Whole disk assembly, tip half-disk assembly and joint center masses [kg].
    disk_com_offset_m, tip_com_offset_m : float
        Offset of the disk COM from the disk center toward the base [m].
    joint_limit_rad : float
        Symmetric limit of every beta and gamma joint [rad], in (0, pi/2).
    gravity_m_s2 : float
        Gravitational acceleration, acting along -x of the base frame [m/s^2].
    name : str
        Free text.
    dynamics : DynamicsParameters or None
        The optional ``[dynamics]`` table: damping, friction, cable-limit softness and
        inertias for :func:`serpentail.mujoco.simulate` (None: its defaults).  Statics
        never use it.
    """

    segments: tuple[Segment, ...]
    disk_to_joint_m: float
    joint_to_disk_m: float
    hole_radius_m: float
    spring_radius_m: float
    spring_joint_offset_m: float
    spring_disk_offset_m: float
    spring_rest_length_m: float
    disk_mass_kg: float
    tip_disk_mass_kg: float
    joint_center_mass_kg: float
    disk_com_offset_m: float = 0.0
    tip_com_offset_m: float = 0.0
    joint_limit_rad: float = DEFAULT_JOINT_LIMIT_RAD
    gravity_m_s2: float = DEFAULT_GRAVITY_M_S2
    name: str = ""
    dynamics: DynamicsParameters | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        """Store the segments as a tuple and validate every field."""
        try:
            segs = tuple(self.segments)
        except TypeError:
            raise DesignError(
                f"segments = {self.segments!r}: must be a sequence of serpentail.Segment"
            ) from None
        object.__setattr__(self, "segments", segs)
        if len(segs) == 0:
            raise DesignError("segments = []: a tail needs at least one segment")
        for j, s in enumerate(segs):
            if not isinstance(s, Segment):
                raise DesignError(f"segments[{j + 1}] = {s!r}: must be a serpentail.Segment")
        if not isinstance(self.name, str):
            raise DesignError(f"name = {self.name!r}: must be a string")
        if self.dynamics is not None and not isinstance(self.dynamics, DynamicsParameters):
            raise DesignError(
                f"dynamics = {self.dynamics!r}: must be a serpentail.design.dynamics."
                f"DynamicsParameters or None"
            )
        if self.n_subsegments > MAX_SUBSEGMENTS:
            raise DesignError(
                f"segments: {self.n_subsegments} subsegments in all, at most "
                f"{MAX_SUBSEGMENTS} are allowed"
            )
        for key, unit, rule in TAIL_FIELD_RULES:
            check_field(key, getattr(self, key), unit, rule, key)
        check_joint_limit_rad(self.joint_limit_rad)
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        check_geometry(
            values, FieldLabels(key=lambda name: name, shown=lambda name: shown(values[name]))
        )

    # ----------------------------------------------------------------- construction
    @classmethod
    def paper(cls) -> TailDesign:
        """Return the two-segment tail of Table 3 of Rone and Ben-Tzvi (``designs/paper.toml``).

        The values are those of :mod:`serpentail.design.paper`.
        """
        return cls(segments=tuple(Segment(**s) for s in PAPER_SEGMENTS), **PAPER_FIELDS)

    @classmethod
    def from_toml(cls, path) -> TailDesign:
        """Load a design from a TOML file (mm, g, deg); see :mod:`serpentail.design.files`.

        Raises
        ------
        DesignError
            For any problem with the file, naming the key, the value as written, its unit
            and what is allowed.
        TypeError
            If ``path`` is not a path at all.
        """
        data, source = read_design_file(path)
        with only_design_errors(source):
            return cls(**parse_design(data, source))

    def to_toml(self, path=None) -> str:
        """Return the design as TOML text, and write it to ``path`` if given.

        The file is written atomically; :meth:`from_toml` reads it back to an equal
        design (see :mod:`serpentail.design.files`).
        """
        fields = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}
        return design_toml(fields, path)

    def replace(self, **changes) -> TailDesign:
        """Return a copy with some fields changed (validated again).

        Raises
        ------
        DesignError
            For a field that does not exist (with a "did you mean" suggestion) or an
            invalid value.
        """
        check_field_names("TailDesign", TailDesign, changes)
        return dataclasses.replace(self, **changes)

    def replace_segment(self, index: int, **changes) -> TailDesign:
        """Return a copy with fields of segment ``index`` (0-based) changed."""
        if not isinstance(index, (int, np.integer)) or not -self.n_segments <= index < (
            self.n_segments
        ):
            raise DesignError(
                f"replace_segment: index = {index!r} must be a segment index 0..."
                f"{self.n_segments - 1} (0-based)"
            )
        check_field_names("Segment", Segment, changes)
        segs = list(self.segments)
        segs[index] = dataclasses.replace(segs[index], **changes)
        return self.replace(segments=tuple(segs))

    # ----------------------------------------------------------------- derived data
    @property
    def n_segments(self) -> int:
        """Number of segments."""
        return len(self.segments)

    @property
    def n_subsegments(self) -> int:
        """Number of subsegments ``N`` (universal joints) in the whole tail."""
        if "n_subsegments" not in self._cache:
            self._cache["n_subsegments"] = sum(s.subsegments for s in self.segments)
        return self._cache["n_subsegments"]

    @property
    def n_joints(self) -> int:
        """Number of joint angles, ``2N``."""
        return 2 * self.n_subsegments

    @property
    def n_cables(self) -> int:
        """Number of cables ``C``, all segments together."""
        if "n_cables" not in self._cache:
            self._cache["n_cables"] = sum(len(s.cable_angles_rad) for s in self.segments)
        return self._cache["n_cables"]

    @property
    def joint_names(self) -> list[str]:
        """``["beta_1", "gamma_1", "beta_2", ...]``: the order of a joint vector ``q``."""
        out = []
        for i in range(1, self.n_subsegments + 1):
            out += [f"beta_{i}", f"gamma_{i}"]
        return out

    @property
    def cable_names(self) -> list[str]:
        """``["1-1", "1-2", ...]``: segment and cable number, the order of a length vector."""
        return [
            f"{j + 1}-{k + 1}"
            for j, s in enumerate(self.segments)
            for k in range(len(s.cable_angles_rad))
        ]

    def segment_slices(self) -> list[slice]:
        """Return the subsegment index range of each segment (0-based, into beta/gamma)."""
        out, start = [], 0
        for s in self.segments:
            out.append(slice(start, start + s.subsegments))
            start += s.subsegments
        return out

    @property
    def arrays(self) -> TailArrays:
        """Flat numpy arrays for the numerical core (computed once, then cached)."""
        if "arrays" not in self._cache:
            self._cache["arrays"] = self._build_arrays()
        return self._cache["arrays"]

    def _build_arrays(self) -> TailArrays:
        """Compute :attr:`arrays`."""
        N = self.n_subsegments
        sub_segment = np.concatenate(
            [np.full(s.subsegments, j) for j, s in enumerate(self.segments)]
        ).astype(int)
        stiff = np.array([self.segments[j].spring_stiffness_N_per_m for j in sub_segment])
        preload = np.array([self.segments[j].spring_preload_N for j in sub_segment])
        ends = np.cumsum([s.subsegments for s in self.segments])
        cable_segment, angles = [], []
        for j, s in enumerate(self.segments):
            cable_segment += [j] * len(s.cable_angles_rad)
            angles += list(s.cable_angles_rad)
        cable_segment = np.array(cable_segment, dtype=int)
        angles = np.array(angles)
        cable_end = ends[cable_segment].astype(int)
        mask = np.arange(1, N + 1)[None, :] <= cable_end[:, None]
        holes = self.hole_radius_m * np.stack(
            [np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1
        )
        disk_mass = np.array(
            [
                self.disk_mass_kg
                if self.segments[j].disk_mass_kg is None
                else self.segments[j].disk_mass_kg
                for j in sub_segment
            ]
        )
        disk_mass[-1] = self.tip_disk_mass_kg
        com = np.full(N, self.disk_com_offset_m)
        com[-1] = self.tip_com_offset_m
        anchors = spring_anchor_local_m(
            self.spring_radius_m, self.spring_joint_offset_m, self.spring_disk_offset_m
        )
        parent, child = spring_anchors_about_joint_m(
            anchors, self.disk_to_joint_m, self.joint_to_disk_m
        )
        return TailArrays(
            n_subsegments=N,
            n_joints=2 * N,
            n_cables=len(angles),
            sub_segment=sub_segment,
            sub_stiffness_N_per_m=stiff,
            sub_preload_N=preload,
            cable_segment=cable_segment,
            cable_end_disk=cable_end,
            cable_mask=mask,
            hole_local_m=holes,
            joint_center_mass_kg=np.full(N, self.joint_center_mass_kg),
            disk_mass_kg=disk_mass,
            disk_com_offset_m=com,
            spring_anchor_local_m=anchors,
            spring_parent_anchor_m=parent,
            spring_child_anchor_m=child,
        )

    @property
    def total_mass_kg(self) -> float:
        """Mass of all joint centers and disks [kg]."""
        arr = self.arrays
        return float(arr.joint_center_mass_kg.sum() + arr.disk_mass_kg.sum())
