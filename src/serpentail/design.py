"""Tail designs: frozen, validated parameter sets in SI units.

A tail is an ordered sequence of :class:`Segment` objects sharing one geometry, one mass
model, one joint limit and one gravity.  Subsegment ``i`` (1-based, base to tip) holds the
universal joint ``(beta_i, gamma_i)`` and ends at disk ``i``; disk 0 is the base plate of
the actuation module.  Every cable of segment ``j`` terminates at that segment's last disk.

Inside the package everything is SI (m, kg, N, rad).  The TOML file (see
:mod:`serpentail.design_toml`) uses mm, g and degrees, with the unit in every key.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .errors import DesignError

__all__ = ["Segment", "TailDesign", "TailArrays", "check_number"]

#: Two cable angles closer than this (rad) are treated as the same hole.
DUPLICATE_ANGLE_TOL_RAD = 1e-9
#: Spring anchors whose straight-tail distance is below this (m) coincide: the spring
#: direction would be undefined.
ANCHOR_GAP_TOL_M = 1e-6


def check_number(key: str, value: object, unit: str, rule: str, *, integer: bool = False) -> float:
    """Validate one scalar and return it as float (or int).

    Parameters
    ----------
    key : str
        Name shown to the user (a TOML key path or a field name).
    value : object
        The value as given.
    unit : str
        Unit of ``value`` as given, shown in the message.
    rule : str
        One of ``"finite"``, ``">0"``, ``">=0"``, ``"(0,90)"``, ``">=1"``.
    integer : bool
        Require an integer.

    Raises
    ------
    DesignError
        With one line naming key, value, unit and what is allowed.
    """
    unit_txt = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        kind = "an integer" if integer else "a number"
        raise DesignError(
            f"{key} = {value!r}: must be {kind}{' in ' + unit if unit else ''}, "
            f"got {type(value).__name__}"
        )
    if integer and not float(value).is_integer():
        raise DesignError(f"{key} = {value!r}: must be a whole number")
    try:
        x = float(value)
    except OverflowError:
        raise DesignError(f"{key} = {value!r}{unit_txt}: too large") from None
    if not math.isfinite(x):
        raise DesignError(f"{key} = {value!r}{unit_txt}: must be a finite number")
    allowed = {
        "finite": (True, "any finite value"),
        ">0": (x > 0, "must be > 0"),
        ">=0": (x >= 0, "must be >= 0"),
        ">=1": (x >= 1, "must be >= 1"),
        "(0,90)": (0 < x < 90, "must lie strictly between 0 and 90"),
    }
    ok, text = allowed[rule]
    if not ok:
        raise DesignError(f"{key} = {value!r}{unit_txt}: {text}{unit_txt if rule != '>=1' else ''}")
    return int(x) if integer else x


@dataclass(frozen=True)
class Segment:
    """One segment: a run of identical subsegments driven by its own cables.

    Parameters
    ----------
    subsegments : int
        Number of subsegments (universal joints) in the segment, >= 1.
    cable_angles_rad : tuple of float
        Hole angle of each cable, measured in the disk plane from +x toward +y [rad].
        Cable ``k`` of segment ``j`` is named ``"j-k"`` (1-based).
    spring_stiffness_N_per_m : float
        Stiffness of each antagonistic spring of the segment's subsegments [N/m].
    spring_preload_N : float
        Spring force at the rest length [N] (Eq. 21).
    disk_mass_kg : float or None
        Mass of this segment's whole disks [kg]; ``None`` uses the tail's ``disk_mass_kg``.
        The tail's tip disk always uses ``tip_disk_mass_kg``.
    """

    subsegments: int
    cable_angles_rad: tuple[float, ...]
    spring_stiffness_N_per_m: float
    spring_preload_N: float = 0.0
    disk_mass_kg: float | None = None

    def __post_init__(self) -> None:
        try:
            angles = tuple(self.cable_angles_rad)
        except TypeError:
            raise DesignError(
                f"Segment.cable_angles_rad = {self.cable_angles_rad!r}: must be a sequence of "
                f"angles in rad"
            ) from None
        for k, a in enumerate(angles):
            check_number(f"Segment.cable_angles_rad[{k + 1}]", a, "rad", "finite")
        object.__setattr__(self, "cable_angles_rad", tuple(float(a) for a in angles))
        self.validate("Segment")

    def validate(self, where: str) -> None:
        """Check the values; ``where`` prefixes the field names in messages."""
        check_number(f"{where}.subsegments", self.subsegments, "", ">=1", integer=True)
        check_number(
            f"{where}.spring_stiffness_N_per_m", self.spring_stiffness_N_per_m, "N/m", ">0"
        )
        check_number(f"{where}.spring_preload_N", self.spring_preload_N, "N", "finite")
        if self.disk_mass_kg is not None:
            check_number(f"{where}.disk_mass_kg", self.disk_mass_kg, "kg", ">=0")
        angles = self.cable_angles_rad
        if len(angles) == 0:
            raise DesignError(f"{where}.cable_angles_rad = []: a segment needs at least one cable")
        for k, a in enumerate(angles):
            check_number(f"{where}.cable_angles_rad[{k + 1}]", a, "rad", "finite")
        wrapped = np.mod(np.asarray(angles), 2 * np.pi)
        for k in range(len(angles)):
            for m in range(k):
                d = abs(wrapped[k] - wrapped[m])
                if min(d, 2 * np.pi - d) < DUPLICATE_ANGLE_TOL_RAD:
                    raise DesignError(
                        f"{where}.cable_angles_rad: cables {m + 1} and {k + 1} share the angle "
                        f"{math.degrees(angles[k]):g} deg; each cable needs its own hole"
                    )


@dataclass(frozen=True)
class TailArrays:
    """Flat arrays derived from a design, consumed by the numerical core (SI units).

    Shapes use ``N`` subsegments, ``n = 2N`` joints and ``C`` cables.
    """

    n_subsegments: int
    n_joints: int
    n_cables: int
    sub_segment: np.ndarray  # (N,) int, 0-based segment of each subsegment
    sub_stiffness_N_per_m: np.ndarray  # (N,)
    sub_preload_N: np.ndarray  # (N,)
    cable_segment: np.ndarray  # (C,) int, 0-based
    cable_end_disk: np.ndarray  # (C,) int, 1-based index of the terminating disk
    cable_mask: np.ndarray  # (C, N) bool: subsegment i carries cable c
    hole_local_m: np.ndarray  # (C, 3) hole position in a disk frame
    joint_center_mass_kg: np.ndarray  # (N,)
    disk_mass_kg: np.ndarray  # (N,)
    disk_com_offset_m: np.ndarray  # (N,) COM offset from the disk center toward the base
    # spring anchors relative to the joint center, in the frames of the two bodies they join
    # (parent, child); rows are spring n = 1, 2.  Index 0: beta springs, index 1: gamma springs.
    spring_parent_anchor_m: np.ndarray  # (2, 2, 3)
    spring_child_anchor_m: np.ndarray  # (2, 2, 3)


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
    joint_limit_rad: float = math.radians(35.0)
    gravity_m_s2: float = 9.81
    name: str = ""
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        segs = tuple(self.segments)
        object.__setattr__(self, "segments", segs)
        if len(segs) == 0:
            raise DesignError("segments = []: a tail needs at least one segment")
        for j, s in enumerate(segs):
            if not isinstance(s, Segment):
                raise DesignError(f"segments[{j + 1}] = {s!r}: must be a serpentail.Segment")
        if not isinstance(self.name, str):
            raise DesignError(f"name = {self.name!r}: must be a string")
        for key, unit, rule in _SCALAR_RULES:
            check_number(key, getattr(self, key), unit, rule)
        check_number("joint_limit_rad", self.joint_limit_rad, "rad", "finite")
        check_number(
            "joint_limit_rad (in deg)", math.degrees(self.joint_limit_rad), "deg", "(0,90)"
        )
        if self.spring_radius_m >= self.hole_radius_m:
            raise DesignError(
                f"spring_radius_m = {self.spring_radius_m:g} m: must be smaller than "
                f"hole_radius_m = {self.hole_radius_m:g} m"
            )
        offsets = self.spring_disk_offset_m + self.spring_joint_offset_m
        for label, gap in (
            ("beta", self.disk_to_joint_m - offsets),
            ("gamma", self.joint_to_disk_m - offsets),
        ):
            if abs(gap) < ANCHOR_GAP_TOL_M:
                raise DesignError(
                    f"spring anchors coincide: the straight {label} springs would have zero "
                    f"length (spring_disk_offset_m + spring_joint_offset_m equals the link "
                    f"length); move the anchors apart"
                )

    # ----------------------------------------------------------------- construction
    @classmethod
    def paper(cls) -> TailDesign:
        """The two-segment tail of Table 3 of Rone and Ben-Tzvi (see ``designs/paper.toml``)."""
        deg = math.radians
        return cls(
            name="Rone & Ben-Tzvi two-segment tail",
            segments=(
                Segment(3, (deg(0.0), deg(120.0), deg(240.0)), 7500.0, 0.0),
                Segment(3, (deg(180.0), deg(300.0), deg(60.0)), 2500.0, 0.0),
            ),
            disk_to_joint_m=0.040,
            joint_to_disk_m=0.040,
            hole_radius_m=0.034,
            spring_radius_m=0.00594,
            spring_joint_offset_m=0.00577,
            spring_disk_offset_m=0.00477,
            spring_rest_length_m=0.0254,
            disk_mass_kg=0.0583,
            tip_disk_mass_kg=0.04435,
            joint_center_mass_kg=0.01091,
            disk_com_offset_m=0.0,
            tip_com_offset_m=0.00845,
            joint_limit_rad=deg(35.0),
            gravity_m_s2=9.81,
        )

    @classmethod
    def from_toml(cls, path) -> TailDesign:
        """Load a design from a TOML file (mm, g, deg); see :mod:`serpentail.design_toml`."""
        from .design_toml import load_design

        return load_design(path)

    def to_toml(self, path=None) -> str:
        """Return the design as TOML text, and write it to ``path`` if given."""
        from .design_toml import dump_design

        return dump_design(self, path)

    def replace(self, **changes) -> TailDesign:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def replace_segment(self, index: int, **changes) -> TailDesign:
        """A copy with fields of segment ``index`` (0-based) changed."""
        segs = list(self.segments)
        segs[index] = dataclasses.replace(segs[index], **changes)
        return self.replace(segments=tuple(segs))

    # ----------------------------------------------------------------- derived data
    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def n_subsegments(self) -> int:
        return sum(s.subsegments for s in self.segments)

    @property
    def n_joints(self) -> int:
        return 2 * self.n_subsegments

    @property
    def n_cables(self) -> int:
        return sum(len(s.cable_angles_rad) for s in self.segments)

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
        """Subsegment index range of each segment (0-based, into beta/gamma arrays)."""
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
        r = self.spring_radius_m
        a, b = self.disk_to_joint_m, self.joint_to_disk_m
        dj, dd = self.spring_joint_offset_m, self.spring_disk_offset_m
        sgn = np.array([1.0, -1.0])
        parent = np.zeros((2, 2, 3))
        child = np.zeros((2, 2, 3))
        # beta springs (Table 1, h = 1): disk i-1 -> joint center i, in the x-z plane
        parent[0, :, 0], parent[0, :, 2] = sgn * r, dd - a
        child[0, :, 0], child[0, :, 2] = sgn * r, -dj
        # gamma springs (h = 2): joint center i -> disk i, in the y-z plane; the disk
        # anchor is read as [0, +-r, -d_sp,dsk] from the disk (MODEL_NOTES: mirror reading)
        parent[1, :, 1], parent[1, :, 2] = sgn * r, dj
        child[1, :, 1], child[1, :, 2] = sgn * r, b - dd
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
            spring_parent_anchor_m=parent,
            spring_child_anchor_m=child,
        )

    @property
    def total_mass_kg(self) -> float:
        arr = self.arrays
        return float(arr.joint_center_mass_kg.sum() + arr.disk_mass_kg.sum())


_SCALAR_RULES: Sequence[tuple[str, str, str]] = (
    ("disk_to_joint_m", "m", ">0"),
    ("joint_to_disk_m", "m", ">0"),
    ("hole_radius_m", "m", ">0"),
    ("spring_radius_m", "m", ">0"),
    ("spring_joint_offset_m", "m", ">=0"),
    ("spring_disk_offset_m", "m", ">=0"),
    ("spring_rest_length_m", "m", ">0"),
    ("disk_mass_kg", "kg", ">=0"),
    ("tip_disk_mass_kg", "kg", ">=0"),
    ("joint_center_mass_kg", "kg", ">=0"),
    ("disk_com_offset_m", "m", "finite"),
    ("tip_com_offset_m", "m", "finite"),
    ("gravity_m_s2", "m/s^2", ">=0"),
)
