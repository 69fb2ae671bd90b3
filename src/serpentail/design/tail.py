"""Tail designs: frozen, validated parameter sets in SI units.

A tail is an ordered sequence of :class:`Segment` objects sharing one geometry, one mass
model, one joint limit and one gravity.  Subsegment ``i`` (1-based, base to tip) holds the
universal joint ``(beta_i, gamma_i)`` and ends at disk ``i``; disk 0 is the base plate of
the actuation module.  Every cable of segment ``j`` terminates at that segment's last disk.

Inside the package everything is SI (m, kg, N, rad).  The TOML file (see
:mod:`serpentail.design.files`) uses mm, g and degrees, with the unit in every key.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import DesignError

__all__ = [
    "Segment",
    "TailDesign",
    "TailArrays",
    "FieldLabels",
    "check_number",
    "check_geometry",
    "allowed_text",
    "REALISTIC_RANGES",
]

#: Two cable angles closer than this (rad) are treated as the same hole.
DUPLICATE_ANGLE_TOL_RAD = 1e-9
#: Spring anchors whose straight-tail distance is below this (m) coincide: the spring
#: direction would be undefined.
ANCHOR_GAP_TOL_M = 1e-6
#: Smallest spring length, and smallest gap between neighbouring disks at the cable holes,
#: anywhere in the joint range [m].  Below it the tail cannot be built, and the derivatives
#: of spring and cable lengths (which divide by those lengths) blow up.
MIN_CLEARANCE_M = 1e-4
#: Most subsegments in one tail: the solver's dense linear algebra grows with the cube of
#: the number of joints (200 subsegments are 400 joints).
MAX_SUBSEGMENTS = 200
#: Most cables in one segment (one hole every 10 degrees).
MAX_CABLES_PER_SEGMENT = 36

#: Realistic range of each numeric field, in SI, as ``(low, high)`` (``None``: unbounded).
#: The hard rule (``> 0``, ``>= 0``, ...) is checked first; a value that passes it but lies
#: outside this range is almost always a unit slip (mm typed into a metre field, g into
#: kg, degrees into radians), so it is rejected with a hint instead of being solved.
#: Lengths: 0.1 mm to 1 m; offsets: up to 1 m either way; masses: up to 10 kg per body;
#: stiffness: up to 1e9 N/m; gravity: up to 100 m/s^2 (about 10 g); hole angles: within
#: two turns either way.
REALISTIC_RANGES: dict[str, tuple[float | None, float | None]] = {
    "disk_to_joint_m": (1e-4, 1.0),
    "joint_to_disk_m": (1e-4, 1.0),
    "hole_radius_m": (1e-4, 1.0),
    "spring_radius_m": (1e-4, 1.0),
    "spring_joint_offset_m": (None, 1.0),
    "spring_disk_offset_m": (None, 1.0),
    "spring_rest_length_m": (1e-4, 1.0),
    "disk_mass_kg": (None, 10.0),
    "tip_disk_mass_kg": (None, 10.0),
    "joint_center_mass_kg": (None, 10.0),
    "disk_com_offset_m": (-1.0, 1.0),
    "tip_com_offset_m": (-1.0, 1.0),
    "gravity_m_s2": (None, 100.0),
    "subsegments": (None, float(MAX_SUBSEGMENTS)),
    "spring_stiffness_N_per_m": (None, 1e9),
    "spring_preload_N": (None, None),
    "cable_angles_rad": (-4 * math.pi, 4 * math.pi),
}

#: Unit slips worth a hint, per SI unit: ``(unit the user may have meant, factor)`` such
#: that a value ``x`` in that unit is ``x * factor`` in the field's unit.
_SI_SLIPS: dict[str, tuple[tuple[str, float], ...]] = {
    "m": (("mm", 1e-3),),
    "kg": (("g", 1e-3),),
    "rad": (("deg", math.pi / 180.0),),
}

_RULE_TEXT = {
    "finite": "any finite value",
    ">0": "> 0",
    ">=0": ">= 0",
    ">=1": ">= 1",
    "(0,90)": "strictly between 0 and 90",
}


def _shown(value: object) -> str:
    """A value as the user wrote it (numpy scalars without their type name)."""
    if isinstance(value, np.integer):
        return repr(int(value))
    if isinstance(value, np.floating):
        return repr(float(value))
    return repr(value)


def _num(x: float) -> str:
    """A range bound in short notation: ``0.1``, ``1000``, ``1e9``."""
    text = f"{x:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def allowed_text(rule: str, realistic: tuple[float | None, float | None] | None, unit: str):
    """Everything a field allows, in words: its rule and its realistic range.

    Examples
    --------
    >>> allowed_text(">0", (0.1, 1000.0), "mm")
    '0.1 to 1000 mm'
    >>> allowed_text(">0", (None, 1e9), "N/m")
    '> 0 and <= 1e9 N/m'
    """
    unit_txt = f" {unit}" if unit else ""
    low, high = realistic if realistic is not None else (None, None)
    if rule == ">=0" and low is None:
        low = 0.0
    if rule == ">=1" and low is None:
        low = 1.0
    if low is not None and high is not None:
        return f"{_num(low)} to {_num(high)}{unit_txt}"
    if high is not None:
        lead = "" if rule == "finite" else f"{_RULE_TEXT[rule]} and "
        return f"{lead}<= {_num(high)}{unit_txt}"
    if low is not None:
        return f">= {_num(low)}{unit_txt}"
    return f"{_RULE_TEXT[rule]}{unit_txt if rule != 'finite' else ''}"


def check_number(
    key: str,
    value: object,
    unit: str,
    rule: str,
    *,
    integer: bool = False,
    realistic: tuple[float | None, float | None] | None = None,
    slips: tuple[tuple[str, float], ...] = (),
) -> float:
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
    realistic : (low, high), optional
        Closed realistic range in ``unit`` (``None``: unbounded on that side), checked
        after ``rule``.
    slips : sequence of (str, float)
        Units the user may have typed by mistake, with the factor that converts a value in
        that unit to ``unit``; the message suggests the first that lands in range.

    Raises
    ------
    DesignError
        With one line naming key, value, unit and what is allowed.
    """
    unit_txt = f" {unit}" if unit else ""
    shown = _shown(value)
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        kind = "an integer" if integer else "a number"
        raise DesignError(
            f"{key} = {shown}: must be {kind}{' in ' + unit if unit else ''}, "
            f"got {type(value).__name__}"
        )
    if integer and not float(value).is_integer():
        raise DesignError(f"{key} = {shown}: must be a whole number")
    try:
        x = float(value)
    except OverflowError:
        raise DesignError(f"{key} = {shown}{unit_txt}: too large") from None
    if not math.isfinite(x):
        raise DesignError(f"{key} = {shown}{unit_txt}: must be a finite number")
    allowed = {
        "finite": (True, "any finite value"),
        ">0": (x > 0, "must be > 0"),
        ">=0": (x >= 0, "must be >= 0"),
        ">=1": (x >= 1, "must be >= 1"),
        "(0,90)": (0 < x < 90, "must lie strictly between 0 and 90"),
    }
    ok, text = allowed[rule]
    whole = f" (allowed: {allowed_text(rule, realistic, unit)})" if realistic else ""
    if not ok:
        raise DesignError(
            f"{key} = {shown}{unit_txt}: {text}{unit_txt if rule != '>=1' else ''}{whole}"
        )
    if realistic is not None:
        low, high = realistic
        if (low is not None and x < low) or (high is not None and x > high):
            hint = ""
            for other, factor in slips:
                y = x * factor
                if (low is None or y >= low) and (high is None or y <= high):
                    hint = (
                        f"; did you give {other}? {key} is in {unit}: "
                        f"{shown} {other} = {y:.6g}{unit_txt}"
                    )
                    break
            raise DesignError(
                f"{key} = {shown}{unit_txt}: outside the realistic range "
                f"{allowed_text(rule, realistic, unit)}{hint}"
            )
    return int(x) if integer else x


def _check_field(key: str, value: object, unit: str, rule: str, field_name: str, **kw) -> float:
    """:func:`check_number` for an SI field, with its realistic range and unit slips."""
    return check_number(
        key,
        value,
        unit,
        rule,
        realistic=REALISTIC_RANGES[field_name],
        slips=_SI_SLIPS.get(unit, ()),
        **kw,
    )


def _close_name(name: str, allowed) -> str:
    """A " (did you mean x?)" suggestion for a misspelt name, or ""."""
    lowered = {a.lower(): a for a in allowed}
    close = difflib.get_close_matches(str(name).lower(), list(lowered), n=1)
    return f" (did you mean {lowered[close[0]]}?)" if close else ""


@dataclass(frozen=True)
class FieldLabels:
    """How :func:`check_geometry` names fields in messages.

    Attributes
    ----------
    key : callable
        SI field name (``"hole_radius_m"``) -> the name the user knows
        (``"geometry.hole_radius_mm"`` in a file).
    shown : callable
        SI field name -> its value as the user wrote it, in ``length_unit``.
    length_unit : str
        ``"m"`` (the API) or ``"mm"`` (a design file).
    length_scale : float
        Factor from m to ``length_unit``.
    """

    key: Callable[[str], str]
    shown: Callable[[str], str]
    length_unit: str = "m"
    length_scale: float = 1.0


def _max_tilt_rad(limit_rad: float) -> float:
    """Largest tilt of a disk relative to its neighbour within the joint range [rad].

    The disk normal after ``R_y(beta) R_x(gamma)`` has ``z`` component ``cos(beta)
    cos(gamma)``, smallest with both joints at the limit.
    """
    return math.acos(math.cos(limit_rad) ** 2)


def _spring_min_length(u: np.ndarray, v: np.ndarray, axis: np.ndarray, limit: float):
    """Shortest distance between anchor ``u`` and anchor ``v`` rotated about ``axis`` by an
    angle in ``[-limit, limit]`` (both relative to the joint center) [m], and that angle.

    ``|u - R v|^2 = |u|^2 + |v|^2 - 2 (c + p cos t + q sin t)`` with ``c = (u.e)(v.e)``,
    ``p = u.v - c`` and ``q = u.(e x v)``: shortest where ``p cos t + q sin t`` is largest.
    """
    c = float(u @ axis) * float(v @ axis)
    p = float(u @ v) - c
    q = float(u @ np.cross(axis, v))
    t_best = math.atan2(q, p)
    candidates = [-limit, limit] + ([t_best] if abs(t_best) <= limit else [])
    best = max(candidates, key=lambda t: p * math.cos(t) + q * math.sin(t))
    l2 = float(u @ u + v @ v) - 2 * (c + p * math.cos(best) + q * math.sin(best))
    return math.sqrt(max(l2, 0.0)), best


def check_geometry(values: Mapping[str, float], labels: FieldLabels) -> None:
    """Cross-field rules of a design's geometry (SI values, keyed by TailDesign field).

    * ``spring_radius_m < hole_radius_m``;
    * the spring anchors neither coincide nor cross: ``spring_disk_offset_m +
      spring_joint_offset_m`` is less than both link lengths;
    * no spring gets shorter than :data:`MIN_CLEARANCE_M` anywhere in the joint range;
    * neighbouring disks keep :data:`MIN_CLEARANCE_M` between them at the cable holes
      with both joints at their limit (the tilt ``phi`` with ``cos phi = cos^2 limit``):
      ``min(a + b cos phi, b + a cos phi) - r_h sin phi``.

    A spring rest length longer than its anchor distance somewhere in the range is *not*
    an error: the model's springs are linear for all lengths and push below their rest
    length (docs/model.md).

    Raises
    ------
    DesignError
        Naming the keys involved (through ``labels``), their values and what is allowed.
    """
    key, shown = labels.key, labels.shown
    unit, scale = labels.length_unit, labels.length_scale

    def length(x: float) -> str:
        return f"{x * scale:.4g} {unit}"

    r_h, r_sp = values["hole_radius_m"], values["spring_radius_m"]
    a, b = values["disk_to_joint_m"], values["joint_to_disk_m"]
    dj, dd = values["spring_joint_offset_m"], values["spring_disk_offset_m"]
    lim = values["joint_limit_rad"]
    lim_text = f"{key('joint_limit_rad')} = {math.degrees(lim):.4g} deg"
    if r_sp >= r_h:
        raise DesignError(
            f"{key('spring_radius_m')} = {shown('spring_radius_m')} {unit}: must be smaller "
            f"than {key('hole_radius_m')} = {shown('hole_radius_m')} {unit}"
        )
    offsets = dd + dj
    offsets_key = f"{key('spring_disk_offset_m')} + {key('spring_joint_offset_m')}"
    for field_name, label in (("disk_to_joint_m", "beta"), ("joint_to_disk_m", "gamma")):
        link = values[field_name]
        gap = link - offsets
        if abs(gap) < ANCHOR_GAP_TOL_M:
            raise DesignError(
                f"{offsets_key} = {length(offsets)} equals {key(field_name)} = "
                f"{shown(field_name)} {unit}: the {label} spring anchors coincide (zero spring "
                f"length); the sum must be less than the link length"
            )
        if gap < 0:
            raise DesignError(
                f"{offsets_key} = {length(offsets)} exceeds {key(field_name)} = "
                f"{shown(field_name)} {unit}: the {label} spring anchors cross (the disk anchor "
                f"would sit beyond the joint-center anchor); the sum must be less than the "
                f"link length"
            )
    # the anchors of build_arrays: beta springs about y, gamma springs about x
    for label, axis, u, v in (
        ("beta", np.array([0.0, 1.0, 0.0]), [r_sp, 0.0, dd - a], [r_sp, 0.0, -dj]),
        ("gamma", np.array([1.0, 0.0, 0.0]), [0.0, r_sp, dj], [0.0, r_sp, b - dd]),
    ):
        for sign in (1.0, -1.0):
            uu, vv = np.array(u), np.array(v)
            uu[:2] *= sign
            vv[:2] *= sign
            shortest, at = _spring_min_length(uu, vv, axis, lim)
            if shortest < MIN_CLEARANCE_M:
                raise DesignError(
                    f"{key('spring_radius_m')} = {shown('spring_radius_m')} {unit} with "
                    f"{offsets_key} = {length(offsets)}: a {label} spring would shrink to "
                    f"{length(shortest)} at {label} = {math.degrees(at):.3g} deg, within "
                    f"{lim_text}; the springs must stay longer than {length(MIN_CLEARANCE_M)} "
                    f"(move the anchors apart along the axis)"
                )
    phi = _max_tilt_rad(lim)
    room = min(a + b * math.cos(phi), b + a * math.cos(phi))
    clearance = room - r_h * math.sin(phi)
    if clearance < MIN_CLEARANCE_M:
        r_max = (room - MIN_CLEARANCE_M) / math.sin(phi)
        raise DesignError(
            f"{key('hole_radius_m')} = {shown('hole_radius_m')} {unit}: with both joints at "
            f"{lim_text}, neighbouring disks would meet at the cable holes; with these link "
            f"lengths the hole radius must be below {length(r_max)}, or the joint limit "
            f"smaller"
        )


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
        if len(angles) > MAX_CABLES_PER_SEGMENT:
            raise DesignError(
                f"Segment.cable_angles_rad: {len(angles)} cables, at most "
                f"{MAX_CABLES_PER_SEGMENT} per segment are allowed"
            )
        for k, a in enumerate(angles):
            check_number(f"Segment.cable_angles_rad[{k + 1}]", a, "rad", "finite")
        object.__setattr__(self, "cable_angles_rad", tuple(float(a) for a in angles))
        self.validate("Segment")

    def validate(self, where: str) -> None:
        """Check the values; ``where`` prefixes the field names in messages."""
        _check_field(
            f"{where}.subsegments", self.subsegments, "", ">=1", "subsegments", integer=True
        )
        _check_field(
            f"{where}.spring_stiffness_N_per_m",
            self.spring_stiffness_N_per_m,
            "N/m",
            ">0",
            "spring_stiffness_N_per_m",
        )
        _check_field(
            f"{where}.spring_preload_N", self.spring_preload_N, "N", "finite", "spring_preload_N"
        )
        if self.disk_mass_kg is not None:
            _check_field(f"{where}.disk_mass_kg", self.disk_mass_kg, "kg", ">=0", "disk_mass_kg")
        angles = self.cable_angles_rad
        if len(angles) == 0:
            raise DesignError(f"{where}.cable_angles_rad = []: a segment needs at least one cable")
        if len(angles) > MAX_CABLES_PER_SEGMENT:
            raise DesignError(
                f"{where}.cable_angles_rad: {len(angles)} cables, at most "
                f"{MAX_CABLES_PER_SEGMENT} per segment are allowed"
            )
        for k, a in enumerate(angles):
            _check_field(
                f"{where}.cable_angles_rad[{k + 1}]", a, "rad", "finite", "cable_angles_rad"
            )
        m, k = duplicate_angle(angles, 2 * math.pi, DUPLICATE_ANGLE_TOL_RAD)
        if k >= 0:
            raise DesignError(
                f"{where}.cable_angles_rad: cables {m + 1} and {k + 1} share the angle "
                f"{math.degrees(angles[k]):g} deg; each cable needs its own hole"
            )


def duplicate_angle(angles: Sequence[float], turn: float, tol: float) -> tuple[int, int]:
    """The first pair ``(m, k)``, ``m < k``, of angles equal modulo ``turn`` within ``tol``.

    ``(-1, -1)`` when every angle is distinct.  Sorting makes it ``O(n log n)``.
    """
    wrapped = np.mod(np.asarray(angles, dtype=float), turn)
    order = np.argsort(wrapped, kind="stable")
    pairs = []
    for i in range(len(order)):
        nxt = order[(i + 1) % len(order)]
        if nxt == order[i]:
            continue
        d = abs(wrapped[nxt] - wrapped[order[i]])
        if min(d, turn - d) < tol:
            pairs.append(tuple(sorted((int(order[i]), int(nxt)))))
    if not pairs:
        return -1, -1
    return min(pairs, key=lambda mk: (mk[1], mk[0]))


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
        if self.n_subsegments > MAX_SUBSEGMENTS:
            raise DesignError(
                f"segments: {self.n_subsegments} subsegments in all, at most "
                f"{MAX_SUBSEGMENTS} are allowed"
            )
        for key, unit, rule in _SCALAR_RULES:
            _check_field(key, getattr(self, key), unit, rule, key)
        _check_joint_limit_rad(self.joint_limit_rad)
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        check_geometry(
            values, FieldLabels(key=lambda name: name, shown=lambda name: _shown(values[name]))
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
        """Load a design from a TOML file (mm, g, deg); see :mod:`serpentail.design.files`."""
        from .files import load_design

        return load_design(path)

    def to_toml(self, path=None) -> str:
        """Return the design as TOML text, and write it to ``path`` if given."""
        from .files import dump_design

        return dump_design(self, path)

    def replace(self, **changes) -> TailDesign:
        """A copy with some fields changed (validated again).

        Raises
        ------
        DesignError
            For a field that does not exist (with a "did you mean" suggestion) or an
            invalid value.
        """
        _check_field_names("TailDesign", TailDesign, changes)
        return dataclasses.replace(self, **changes)

    def replace_segment(self, index: int, **changes) -> TailDesign:
        """A copy with fields of segment ``index`` (0-based) changed."""
        if not isinstance(index, (int, np.integer)) or not -self.n_segments <= index < (
            self.n_segments
        ):
            raise DesignError(
                f"replace_segment: index = {index!r} must be a segment index 0..."
                f"{self.n_segments - 1} (0-based)"
            )
        _check_field_names("Segment", Segment, changes)
        segs = list(self.segments)
        segs[index] = dataclasses.replace(segs[index], **changes)
        return self.replace(segments=tuple(segs))

    # ----------------------------------------------------------------- derived data
    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def n_subsegments(self) -> int:
        if "n_subsegments" not in self._cache:
            self._cache["n_subsegments"] = sum(s.subsegments for s in self.segments)
        return self._cache["n_subsegments"]

    @property
    def n_joints(self) -> int:
        return 2 * self.n_subsegments

    @property
    def n_cables(self) -> int:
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


def _check_field_names(owner: str, cls: type, changes: Mapping[str, object]) -> None:
    """Reject unknown field names, suggesting the closest field (and its SI unit)."""
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    for name in changes:
        if name not in names:
            raise DesignError(
                f"{owner} has no field {name!r}{_close_name(name, names)}; fields are in SI "
                f"units (m, kg, N, rad): " + ", ".join(names)
            )


def _check_joint_limit_rad(value: object) -> None:
    """``joint_limit_rad`` in (0, pi/2), with a hint when it looks like degrees."""
    x = check_number("joint_limit_rad", value, "rad", "finite")
    if not 0.0 < x < math.pi / 2:
        hint = ""
        if 0.0 < x < 90.0:
            hint = (
                f"; did you give deg? joint_limit_rad is in rad: {_shown(value)} deg = "
                f"{math.radians(x):.6g} rad"
            )
        raise DesignError(
            f"joint_limit_rad = {_shown(value)} rad ({math.degrees(x):.4g} deg): must lie "
            f"strictly between 0 and {math.pi / 2:.6g} rad (0 and 90 deg){hint}"
        )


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
