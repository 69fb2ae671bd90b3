"""The words every design check shares: fields, units, allowed ranges and messages.

This module is the bottom of :mod:`serpentail.design`: it imports nothing from the
package but :mod:`serpentail.errors`, and everything that validates a value uses it, the
dataclasses (:mod:`~serpentail.design.segment`, :mod:`~serpentail.design.tail`) in SI
and the file reader (:mod:`~serpentail.design.toml_read`) in the file's units.  It holds

* the named thresholds (:data:`MIN_CLEARANCE_M`, :data:`MAX_SUBSEGMENTS`, ...) and the
  defaults of the optional fields;
* the field table: the rule and unit of every scalar field of ``TailDesign``
  (:data:`TAIL_FIELD_RULES`) and the realistic range of every numeric field
  (:data:`REALISTIC_RANGES`);
* the checking helpers, whose messages name the key, the value as written, its unit and
  what is allowed (:func:`check_number`, :func:`allowed_text`, ...).

The numerical thresholds are listed in docs/model.md, "Numerical thresholds".
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from ..errors import DesignError

__all__ = [
    "DUPLICATE_ANGLE_TOL_RAD",
    "ANCHOR_GAP_TOL_M",
    "MIN_CLEARANCE_M",
    "MAX_SUBSEGMENTS",
    "MAX_CABLES_PER_SEGMENT",
    "DEFAULT_JOINT_LIMIT_RAD",
    "DEFAULT_GRAVITY_M_S2",
    "REALISTIC_RANGES",
    "TAIL_FIELD_RULES",
    "allowed_text",
    "check_number",
    "check_field",
    "check_field_names",
    "check_joint_limit_rad",
    "close_name",
    "duplicate_angle",
    "shown",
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

#: Default symmetric limit of every beta and gamma joint [rad] (35 deg).
DEFAULT_JOINT_LIMIT_RAD = math.radians(35.0)
#: Default gravitational acceleration [m/s^2].
DEFAULT_GRAVITY_M_S2 = 9.81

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

#: The scalar fields of ``TailDesign`` checked one by one, as ``(field, SI unit, rule)``;
#: the rule is one of :func:`check_number`'s.  ``joint_limit_rad`` has its own check
#: (:func:`check_joint_limit_rad`), the cross-field rules are in
#: :func:`serpentail.design.geometry.check_geometry`.
TAIL_FIELD_RULES: Sequence[tuple[str, str, str]] = (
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


def shown(value: object) -> str:
    """Return a value as the user wrote it (numpy scalars without their type name)."""
    if isinstance(value, np.integer):
        return repr(int(value))
    if isinstance(value, np.floating):
        return repr(float(value))
    return repr(value)


def _num(x: float) -> str:
    """Return a range bound in short notation: ``0.1``, ``1000``, ``1e9``."""
    text = f"{x:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def allowed_text(rule: str, realistic: tuple[float | None, float | None] | None, unit: str):
    """Describe everything a field allows, in words: its rule and its realistic range.

    Parameters
    ----------
    rule : str
        A :func:`check_number` rule.
    realistic : (low, high) or None
        The realistic range in ``unit`` (``None``: unbounded on that side).
    unit : str
        The unit of the field ("" for a pure number).

    Returns
    -------
    str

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

    Returns
    -------
    float or int
        The value, as ``int`` when ``integer`` is set.

    Raises
    ------
    DesignError
        With one line naming key, value, unit and what is allowed.
    """
    unit_txt = f" {unit}" if unit else ""
    text_value = shown(value)
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        kind = "an integer" if integer else "a number"
        raise DesignError(
            f"{key} = {text_value}: must be {kind}{' in ' + unit if unit else ''}, "
            f"got {type(value).__name__}"
        )
    if integer and not float(value).is_integer():
        raise DesignError(f"{key} = {text_value}: must be a whole number")
    try:
        x = float(value)
    except OverflowError:
        raise DesignError(f"{key} = {text_value}{unit_txt}: too large") from None
    if not math.isfinite(x):
        raise DesignError(f"{key} = {text_value}{unit_txt}: must be a finite number")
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
            f"{key} = {text_value}{unit_txt}: {text}{unit_txt if rule != '>=1' else ''}{whole}"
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
                        f"{text_value} {other} = {y:.6g}{unit_txt}"
                    )
                    break
            raise DesignError(
                f"{key} = {text_value}{unit_txt}: outside the realistic range "
                f"{allowed_text(rule, realistic, unit)}{hint}"
            )
    return int(x) if integer else x


def check_field(key: str, value: object, unit: str, rule: str, field_name: str, **kw) -> float:
    """Apply :func:`check_number` to an SI field, with its realistic range and unit slips.

    Parameters
    ----------
    key : str
        Name shown in the message.
    value : object
        The value as given.
    unit, rule : str
        The field's SI unit and its :func:`check_number` rule.
    field_name : str
        The field whose :data:`REALISTIC_RANGES` entry applies.
    **kw
        Passed on to :func:`check_number` (``integer``).

    Returns
    -------
    float or int
    """
    return check_number(
        key,
        value,
        unit,
        rule,
        realistic=REALISTIC_RANGES[field_name],
        slips=_SI_SLIPS.get(unit, ()),
        **kw,
    )


def close_name(name: object, allowed: Iterable[str]) -> str:
    """Suggest the closest allowed name: ``" (did you mean x?)"``, or ``""``."""
    lowered = {a.lower(): a for a in allowed}
    close = difflib.get_close_matches(str(name).lower(), list(lowered), n=1)
    return f" (did you mean {lowered[close[0]]}?)" if close else ""


def check_field_names(owner: str, cls: type, changes: Mapping[str, object]) -> None:
    """Reject unknown field names of dataclass ``cls``, suggesting the closest field.

    Raises
    ------
    DesignError
        Naming the unknown field, the suggestion and every field of ``owner``.
    """
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    for name in changes:
        if name not in names:
            raise DesignError(
                f"{owner} has no field {name!r}{close_name(name, names)}; fields are in SI "
                f"units (m, kg, N, rad): " + ", ".join(names)
            )


def check_joint_limit_rad(value: object) -> None:
    """Check ``joint_limit_rad`` in (0, pi/2), with a hint when it looks like degrees.

    Raises
    ------
    DesignError
        Naming the value in rad and in deg and the allowed interval.
    """
    x = check_number("joint_limit_rad", value, "rad", "finite")
    if not 0.0 < x < math.pi / 2:
        hint = ""
        if 0.0 < x < 90.0:
            hint = (
                f"; did you give deg? joint_limit_rad is in rad: {shown(value)} deg = "
                f"{math.radians(x):.6g} rad"
            )
        raise DesignError(
            f"joint_limit_rad = {shown(value)} rad ({math.degrees(x):.4g} deg): must lie "
            f"strictly between 0 and {math.pi / 2:.6g} rad (0 and 90 deg){hint}"
        )


def duplicate_angle(angles: Sequence[float], turn: float, tol: float) -> tuple[int, int]:
    """Find the first pair ``(m, k)``, ``m < k``, of angles equal modulo ``turn`` within ``tol``.

    ``(-1, -1)`` when every angle is distinct.  Sorting makes it ``O(n log n)``.

    Parameters
    ----------
    angles : sequence of float
        The angles (any unit).
    turn : float
        One full turn in that unit (``2 pi`` or ``360``).
    tol : float
        Two angles closer than this (in that unit) are equal.

    Returns
    -------
    (int, int)
        0-based indices, the pair with the smallest ``k`` (then ``m``).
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
