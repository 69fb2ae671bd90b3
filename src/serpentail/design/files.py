"""Read and write tail designs as TOML files (mm, g, deg).

A design file describes one :class:`~serpentail.design.tail.TailDesign`.  Inside the package
everything is SI; the file uses the units a designer measures in, and every key carries its
unit.  :func:`load_design` reads a file, checks every value in the units of the file and
converts to SI; :func:`dump_design` writes a design back in the same layout.

File format
-----------
The layout of ``designs/paper.toml``::

    name = "Rone & Ben-Tzvi two-segment tail"
    gravity_m_s2 = 9.81          # along -x of the base frame
    joint_limit_deg = 35.0

    [geometry]
    disk_to_joint_mm = 40.0
    joint_to_disk_mm = 40.0
    hole_radius_mm = 34.0

    [springs]
    radius_mm = 5.94
    joint_offset_mm = 5.77
    disk_offset_mm = 4.77
    rest_length_mm = 25.4

    [masses]
    disk_g = 58.3
    tip_disk_g = 44.35
    joint_center_g = 10.91
    disk_com_offset_mm = 0.0     # from the disk center toward the base
    tip_com_offset_mm = 8.45

    [[segments]]                 # one table per segment, base to tip
    subsegments = 3
    spring_stiffness_N_per_m = 7500.0
    spring_preload_N = 0.0
    cable_angles_deg = [0.0, 120.0, 240.0]
    disk_g = 60.0                # optional: this segment's disks

Keys, units and rules (``*`` marks an optional key; its default follows the rule):

========================================  =====  =======================  ========================
key                                       unit   rule, default            TailDesign / Segment
========================================  =====  =======================  ========================
``name`` *                                --     string, ``""``           ``name``
``gravity_m_s2`` *                        m/s^2  0 to 100, ``9.81``       ``gravity_m_s2``
``joint_limit_deg`` *                     deg    in (0, 90), ``35``       ``joint_limit_rad``
``geometry.disk_to_joint_mm``             mm     0.1 to 1000              ``disk_to_joint_m``
``geometry.joint_to_disk_mm``             mm     0.1 to 1000              ``joint_to_disk_m``
``geometry.hole_radius_mm``               mm     0.1 to 1000, see below   ``hole_radius_m``
``springs.radius_mm``                     mm     0.1 to 1000, < hole      ``spring_radius_m``
``springs.joint_offset_mm``               mm     0 to 1000                ``spring_joint_offset_m``
``springs.disk_offset_mm``                mm     0 to 1000                ``spring_disk_offset_m``
``springs.rest_length_mm``                mm     0.1 to 1000              ``spring_rest_length_m``
``masses.disk_g``                         g      0 to 10000               ``disk_mass_kg``
``masses.tip_disk_g``                     g      0 to 10000               ``tip_disk_mass_kg``
``masses.joint_center_g``                 g      0 to 10000               ``joint_center_mass_kg``
``masses.disk_com_offset_mm`` *           mm     -1000 to 1000, ``0``     ``disk_com_offset_m``
``masses.tip_com_offset_mm`` *            mm     -1000 to 1000, ``0``     ``tip_com_offset_m``
``segments[j].subsegments``               --     integer, 1 to 200        ``subsegments``
``segments[j].spring_stiffness_N_per_m``  N/m    > 0 and <= 1e9           (same name)
``segments[j].spring_preload_N`` *        N      finite, ``0``            ``spring_preload_N``
``segments[j].cable_angles_deg``          deg    see below                ``cable_angles_rad``
``segments[j].disk_g`` *                  g      0 to 10000, the tail's   ``disk_mass_kg`` or None
========================================  =====  =======================  ========================

* ``segments`` must be an array of tables (one ``[[segments]]`` per segment, base to tip)
  with at least one entry.
* ``cable_angles_deg`` is a non-empty array of at most 36 numbers from -720 to 720; two
  cables of a segment may not share a hole, i.e. no two angles may be equal modulo 360 deg.
* The tail has at most 200 subsegments in all.
* The geometry must be buildable (:func:`serpentail.design.tail.check_geometry`): the spring
  anchors may not coincide or cross (``springs.disk_offset_mm + springs.joint_offset_mm``
  must be less than both link lengths of ``[geometry]``), no spring may get shorter than
  0.1 mm within the joint range, and neighbouring disks must clear each other by 0.1 mm at
  the cable holes with both joints at ``joint_limit_deg``.
* The optional top-level defaults (9.81 m/s^2 and 35 deg) are those of
  :class:`~serpentail.design.tail.TailDesign`; a missing key takes the dataclass default.
* Integers and floats are both accepted for numbers (``40`` and ``40.0``);
  ``subsegments`` must be a whole number (``3`` or ``3.0``).  Booleans, strings, dates,
  arrays and tables are rejected where a number is expected.
* Unknown keys are errors (with a "did you mean" suggestion), so a misspelt key never
  silently falls back to a default.

Conversion to SI: lengths ``x 1e-3`` (mm -> m), masses ``x 1e-3`` (g -> kg), angles with
:func:`math.radians`.  The factor 1e-3 is applied to the decimal as written, as an exact
decimal shift before a single rounding, so ``hole_radius_mm = 30.1`` loads as exactly the
float ``0.0301`` (plain float arithmetic would give ``0.030100000000000002``).
:func:`dump_design` writes the shortest decimals that load back to the same floats; for
the few floats that no short decimal reaches, it writes a longer one (more than 17
significant digits, converted in exact decimal arithmetic, angles too), so
``load_design(dump_design(d)) == d`` for every design.

Realistic ranges (``REALISTIC_RANGES`` in :mod:`serpentail.design.tail`): a value that passes
its rule but lies outside them (a length over 1000 mm or under 0.1 mm, a mass over
10 kg, ...) is almost always a unit slip and is rejected, with the converted value when
that fits (``geometry.hole_radius_mm = 0.034 mm: ... did you give m? ... = 34 mm``).  A
key written with another unit (``disk_to_joint_m``, ``disk_kg``, ``..._N_per_mm``) is
unknown, and its message gives the key and value to write instead.

Error messages
--------------
Every problem raises :class:`~serpentail.errors.DesignError` with a one-line message.
Messages about a value name its key path, the value as written, its unit and what is
allowed, e.g. ``segments[2].spring_stiffness_N_per_m = 0.0 N/m: must be > 0 N/m``.
Segment and cable numbers in key paths are 1-based (``segments[1]`` is the segment at the
base, ``segments[1].cable_angles_deg[2]`` its second cable), matching the cable names
``"1-2"`` of :attr:`~serpentail.design.tail.TailDesign.cable_names`.  Whatever the bytes of the
file, :func:`load_design` raises nothing but ``DesignError`` (an argument that is not a path
at all raises ``TypeError``).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import difflib
import errno
import math
import os
import sys
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from decimal import Decimal, localcontext
from pathlib import Path

from ..errors import DesignError
from ..fileio import write_atomic
from .tail import (
    DUPLICATE_ANGLE_TOL_RAD,
    MAX_CABLES_PER_SEGMENT,
    REALISTIC_RANGES,
    FieldLabels,
    Segment,
    TailDesign,
    allowed_text,
    check_geometry,
    check_number,
    duplicate_angle,
)

__all__ = ["load_design", "loads_design", "dump_design"]

_REQUIRED = object()

_DUPLICATE_ANGLE_TOL_DEG = math.degrees(DUPLICATE_ANGLE_TOL_RAD)
_MAX_SHOWN = 80
_DEFAULT_LIMIT_RAD = next(
    f.default for f in dataclasses.fields(TailDesign) if f.name == "joint_limit_rad"
)
_COMMENT_COLUMN = 29


@dataclass(frozen=True)
class _Key:
    """One numeric key of the file and the TailDesign/Segment field it fills."""

    key: str
    unit: str
    rule: str  # a check_number rule
    attr: str
    scale: str  # "milli" (mm -> m, g -> kg), "deg" (deg -> rad) or "one"
    default: object = _REQUIRED
    integer: bool = False
    comment: str = ""

    @property
    def realistic(self) -> tuple[float | None, float | None] | None:
        """The field's realistic range (design.REALISTIC_RANGES) in the file's unit."""
        si = REALISTIC_RANGES.get(self.attr)
        if si is None:
            return None
        factor = {"milli": 1e3, "deg": 180.0 / math.pi, "one": 1.0}[self.scale]
        return tuple(None if x is None else _round_bound(x * factor) for x in si)

    @property
    def slips(self) -> tuple[tuple[str, float], ...]:
        """Units a user may type by mistake for this key (m for mm)."""
        return (("m", 1e3),) if self.unit == "mm" else ()


def _round_bound(x: float) -> float:
    """A range bound converted to file units, without float noise (1e-4 m -> 0.1 mm)."""
    return float(f"{x:.12g}")


_TOP_KEYS = (
    _Key(
        "gravity_m_s2",
        "m/s^2",
        ">=0",
        "gravity_m_s2",
        "one",
        default=None,
        comment="along -x of the base frame",
    ),
    _Key("joint_limit_deg", "deg", "(0,90)", "joint_limit_rad", "deg", default=None),
)

_TABLES: dict[str, tuple[_Key, ...]] = {
    "geometry": (
        _Key("disk_to_joint_mm", "mm", ">0", "disk_to_joint_m", "milli"),
        _Key("joint_to_disk_mm", "mm", ">0", "joint_to_disk_m", "milli"),
        _Key("hole_radius_mm", "mm", ">0", "hole_radius_m", "milli"),
    ),
    "springs": (
        _Key("radius_mm", "mm", ">0", "spring_radius_m", "milli"),
        _Key("joint_offset_mm", "mm", ">=0", "spring_joint_offset_m", "milli"),
        _Key("disk_offset_mm", "mm", ">=0", "spring_disk_offset_m", "milli"),
        _Key("rest_length_mm", "mm", ">0", "spring_rest_length_m", "milli"),
    ),
    "masses": (
        _Key("disk_g", "g", ">=0", "disk_mass_kg", "milli"),
        _Key("tip_disk_g", "g", ">=0", "tip_disk_mass_kg", "milli"),
        _Key("joint_center_g", "g", ">=0", "joint_center_mass_kg", "milli"),
        _Key(
            "disk_com_offset_mm",
            "mm",
            "finite",
            "disk_com_offset_m",
            "milli",
            default=None,
            comment="from the disk center toward the base",
        ),
        _Key("tip_com_offset_mm", "mm", "finite", "tip_com_offset_m", "milli", default=None),
    ),
}

_SEGMENT_KEYS = (
    _Key("subsegments", "", ">=1", "subsegments", "one", integer=True),
    _Key("spring_stiffness_N_per_m", "N/m", ">0", "spring_stiffness_N_per_m", "one"),
    _Key("spring_preload_N", "N", "finite", "spring_preload_N", "one", default=None),
    # cable_angles_deg is handled separately (an array)
    _Key("disk_g", "g", ">=0", "disk_mass_kg", "milli", default=None),
)
_CABLES_KEY = "cable_angles_deg"
_SEGMENT_KEY_ORDER = (
    "subsegments",
    "spring_stiffness_N_per_m",
    "spring_preload_N",
    _CABLES_KEY,
    "disk_g",
)
_TOP_KEY_ORDER = ("name", "gravity_m_s2", "joint_limit_deg", *_TABLES, "segments")

#: Unit suffixes a user may write instead of the file's own: for a key ending in the file's
#: suffix, ``(suffix written, factor to the file's unit, unit written)``.
_UNIT_VARIANTS: dict[str, tuple[tuple[str, float, str], ...]] = {
    "_mm": (("_m", 1e3, "m"), ("_cm", 10.0, "cm")),
    "_g": (("_kg", 1e3, "kg"),),
    "_deg": (("_rad", 180.0 / math.pi, "rad"),),
    "_N_per_m": (("_N_per_mm", 1e3, "N/mm"),),
}


# --------------------------------------------------------------------------- messages
def _type_name(value: object) -> str:
    """The TOML name of a parsed value's type."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a float"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, _dt.datetime):
        return "a date-time"
    if isinstance(value, _dt.date):
        return "a date"
    if isinstance(value, _dt.time):
        return "a time"
    return type(value).__name__


def _escape_char(c: str) -> str:
    if c == '"':
        return '\\"'
    if c == "\\":
        return "\\\\"
    if c.isprintable():
        return c
    short = {"\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}
    if c in short:
        return short[c]
    code = ord(c)
    return f"\\u{code:04X}" if code <= 0xFFFF else f"\\U{code:08X}"


def _toml_string(text: str) -> str:
    """``text`` as a TOML basic string on one line (non-printable characters escaped)."""
    return '"' + "".join(_escape_char(c) for c in text) + '"'


def _show_key(key: str) -> str:
    """A key as TOML would write it: bare if possible, else a quoted string."""
    if key and all(c.isascii() and (c.isalnum() or c in "_-") for c in key):
        return key
    return _toml_string(key)


def _show(value: object, limit: int = _MAX_SHOWN) -> str:
    """A parsed value written back as (one line of) TOML, shortened to about ``limit``."""
    text = _show_inner(value, limit, 0)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _show_inner(value: object, limit: int, depth: int) -> str:
    if depth > 20:
        return "..."
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        digits = str(value)
        return digits if len(digits) <= 40 else f"{digits[:20]}... ({len(digits)} digits)"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value[: limit + 1])
    if isinstance(value, (_dt.date, _dt.time)):
        return value.isoformat()
    if isinstance(value, list):
        parts, size = [], 0
        for item in value:
            part = _show_inner(item, limit, depth + 1)
            parts.append(part)
            size += len(part) + 2
            if size > limit:
                parts.append("...")
                break
        return "[" + ", ".join(parts) + "]"
    if isinstance(value, Mapping):
        parts, size = [], 0
        for k, item in value.items():
            part = f"{_show_key(str(k))} = {_show_inner(item, limit, depth + 1)}"
            parts.append(part)
            size += len(part) + 2
            if size > limit:
                parts.append("...")
                break
        return "{" + ", ".join(parts) + "}"
    return _toml_string(repr(value))


def _show_path(path: str) -> str:
    """A file path for a message: as is when printable, else quoted and escaped."""
    return path if path.isprintable() else _toml_string(path)


def _one_line(text: str) -> str:
    """Collapse any line breaks (e.g. in a message from tomllib) to spaces."""
    return " ".join(text.splitlines())


def _unit_text(unit: str) -> str:
    return f" {unit}" if unit else ""


# --------------------------------------------------------------------------- checks
def _check_keys(
    table: Mapping,
    allowed: tuple[str, ...],
    where: str,
    label: str,
    specs: tuple[_Key, ...] = (),
) -> None:
    """Reject keys of ``table`` not in ``allowed`` (``where``: key prefix, ``label``: place).

    A key that differs from an allowed one only in its unit (``disk_to_joint_m`` for
    ``disk_to_joint_mm``) gets the value converted, or the hint that it already looks like
    the file's unit.
    """
    for key in table:
        if key in allowed:
            continue
        hint = _unit_variant_hint(str(key), table[key], specs) or _close_name(str(key), allowed)
        raise DesignError(
            f"unknown key {where}{_show_key(str(key))}{hint}; allowed keys {label}: "
            + ", ".join(allowed)
        )


def _close_name(key: str, allowed: tuple[str, ...]) -> str:
    lowered = {a.lower(): a for a in allowed}
    close = difflib.get_close_matches(key.lower(), list(lowered), n=1)
    return f" (did you mean {lowered[close[0]]}?)" if close else ""


def _unit_variant_hint(key: str, value: object, specs: tuple[_Key, ...]) -> str:
    """ " (did you mean x_mm? ...)" for ``x_m`` and the like, or ""."""
    for spec in specs:
        for suffix, variants in _UNIT_VARIANTS.items():
            if not spec.key.endswith(suffix):
                continue
            base = spec.key[: -len(suffix)]
            for written, factor, unit in variants:
                if key != base + written:
                    continue
                head = f" (did you mean {spec.key}? this file gives it in {spec.unit}"
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    return head + ")"
                x = float(value)
                low, high = spec.realistic or (None, None)

                def fits(y: float, low=low, high=high) -> bool:
                    return (
                        math.isfinite(y)
                        and (low is None or y >= low)
                        and (high is None or y <= high)
                    )

                if fits(x * factor):
                    return f"{head}: write {spec.key} = {x * factor:.6g} for {_show(value)} {unit})"
                if fits(x):
                    return (
                        f"{head}: {_show(value)} {unit} = {x * factor:.6g} {spec.unit} is outside "
                        f"the realistic range {allowed_text(spec.rule, spec.realistic, spec.unit)}"
                        f", so write {spec.key} = {_show(value)} if you meant {_show(value)} "
                        f"{spec.unit})"
                    )
                return head + ")"
    return ""


def _number(path: str, value: object, spec: _Key) -> float | int:
    """Check one number in file units with :func:`~serpentail.design.tail.check_number`."""
    allowed = allowed_text(spec.rule, spec.realistic, spec.unit)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        kind = "an integer" if spec.integer else "a number"
        quoted = ""
        if isinstance(value, str):
            try:
                float(value.split()[0] if value.split() else "")
                quoted = f"; write it without quotes (and without a unit), e.g. {spec.key} = "
                quoted += value.split()[0]
            except ValueError:
                pass
        raise DesignError(
            f"{path} = {_show(value)}: must be {kind}{' in ' + spec.unit if spec.unit else ''}"
            f" ({allowed}), got {_type_name(value)}{quoted}"
        )
    if isinstance(value, int) and abs(value) > sys.float_info.max:  # float() would overflow
        raise DesignError(
            f"{path} = {_show(value)}{_unit_text(spec.unit)}: too large to be a finite "
            f"number (allowed: {allowed})"
        )
    return check_number(
        path,
        value,
        spec.unit,
        spec.rule,
        integer=spec.integer,
        realistic=spec.realistic,
        slips=spec.slips,
    )


def _missing(path: str, spec: _Key) -> DesignError:
    kind = "an integer" if spec.integer else "a number"
    unit = f" in {spec.unit}" if spec.unit else ""
    return DesignError(
        f"missing required key {path}: {kind}{unit} "
        f"({allowed_text(spec.rule, spec.realistic, spec.unit)}) is needed"
    )


class _FileFloat(float):
    """A float read from a file that remembers the decimal as written (``.decimal``).

    The conversions to SI start from that decimal, so a value means what it says, and
    :func:`dump_design` can write any SI float as a decimal that loads back to it exactly.
    """

    def __new__(cls, text: str) -> _FileFloat:
        self = super().__new__(cls, text)
        self.decimal = Decimal(text)
        return self

    def __repr__(self) -> str:
        return float.__repr__(self)


def _decimal(value: float | int | Decimal) -> Decimal:
    """The exact decimal of a file value: as written, else the shortest repr."""
    if isinstance(value, Decimal):
        return value
    written = getattr(value, "decimal", None)
    return written if written is not None else Decimal(repr(value))


def _shift(value: float | int | Decimal, exponent: int) -> float:
    """``value * 10**exponent`` by moving the decimal point of its decimal.

    Exact in decimal, then rounded once: ``30.1`` (mm) gives the float ``0.0301`` (m), the
    same as typing ``0.0301``, whereas ``30.1 / 1000`` gives ``0.030100000000000002``.
    """
    return float(_decimal(value).scaleb(exponent))


#: pi to 50 digits, for the degree conversion of long decimals.
_PI = Decimal("3.14159265358979323846264338327950288419716939937510")
#: A decimal with more significant digits than this converts from degrees in exact
#: arithmetic (correctly rounded); shorter ones, as any typed value, with math.radians.
_FLOAT_DIGITS = 17


def _to_si(value: float | int | Decimal, scale: str) -> float:
    if scale == "milli":
        return _shift(value, -3)
    if scale == "deg":
        dec = _decimal(value)
        if dec.is_finite() and len(dec.as_tuple().digits) > _FLOAT_DIGITS:
            with localcontext() as ctx:
                ctx.prec = 40
                return float(dec * _PI / 180)
        return math.radians(float(value))
    return float(value)


def _read_keys(table: Mapping, specs: tuple[_Key, ...], prefix: str, out: dict) -> dict:
    """Check the numeric keys ``specs`` of ``table``; store SI values in ``out`` by field.

    Returns the file-unit values by key (missing optional keys are left out).
    """
    raw = {}
    for spec in specs:
        path = f"{prefix}{spec.key}"
        if spec.key not in table:
            if spec.default is _REQUIRED:
                raise _missing(path, spec)
            continue
        x = _number(path, table[spec.key], spec)
        raw[spec.key] = table[spec.key]  # as written, for messages
        out[spec.attr] = x if spec.integer else _to_si(table[spec.key], spec.scale)
    return raw


def _table(doc: Mapping, name: str) -> Mapping:
    keys = ", ".join(s.key for s in _TABLES[name])
    if name not in doc:
        raise DesignError(f"missing required table [{name}] (keys: {keys})")
    value = doc[name]
    if not isinstance(value, Mapping):
        raise DesignError(
            f"{name} = {_show(value)}: must be a table [{name}] (keys: {keys}), "
            f"got {_type_name(value)}"
        )
    return value


def _cable_angles(value: object, path: str) -> tuple[float, ...]:
    if not isinstance(value, list):
        raise DesignError(
            f"{path} = {_show(value)}: must be an array of numbers in deg, e.g. "
            f"[0.0, 120.0, 240.0], got {_type_name(value)}"
        )
    if not value:
        raise DesignError(f"{path} = []: a segment needs at least one cable (angles in deg)")
    if len(value) > MAX_CABLES_PER_SEGMENT:
        raise DesignError(
            f"{path}: {len(value)} cables, at most {MAX_CABLES_PER_SEGMENT} per segment are allowed"
        )
    spec = _Key(_CABLES_KEY, "deg", "finite", "cable_angles_rad", "deg")
    angles = [float(_number(f"{path}[{k + 1}]", a, spec)) for k, a in enumerate(value)]
    radians = tuple(_to_si(a, "deg") for a in value)
    m, k = duplicate_angle(angles, 360.0, _DUPLICATE_ANGLE_TOL_DEG)
    if k >= 0:
        raise DesignError(
            f"{path}: cables {m + 1} ({_show(value[m])} deg) and {k + 1} "
            f"({_show(value[k])} deg) are the same hole modulo 360 deg; "
            f"each cable needs its own hole"
        )
    return radians


def _segments(doc: Mapping) -> list[Segment]:
    if "segments" not in doc:
        raise DesignError(
            "missing required array of tables [[segments]]: add one [[segments]] table "
            "per segment, base to tip"
        )
    value = doc["segments"]
    if isinstance(value, Mapping):
        raise DesignError(
            f"segments = {_show(value)}: must be an array of tables, got a table; "
            f"write [[segments]] (double brackets) for each segment"
        )
    if not isinstance(value, list):
        raise DesignError(
            f"segments = {_show(value)}: must be an array of tables [[segments]], "
            f"got {_type_name(value)}"
        )
    if not value:
        raise DesignError("segments = []: a tail needs at least one segment ([[segments]])")
    out = []
    for j, seg in enumerate(value):
        where = f"segments[{j + 1}]"
        if not isinstance(seg, Mapping):
            raise DesignError(
                f"{where} = {_show(seg)}: must be a table ([[segments]]), got {_type_name(seg)}"
            )
        _check_keys(seg, _SEGMENT_KEY_ORDER, f"{where}.", "in [[segments]]", _SEGMENT_KEYS)
        fields: dict = {}
        _read_keys(seg, _SEGMENT_KEYS, f"{where}.", fields)
        if _CABLES_KEY not in seg:
            raise DesignError(
                f"missing required key {where}.{_CABLES_KEY}: a non-empty array of numbers in deg"
            )
        fields["cable_angles_rad"] = _cable_angles(seg[_CABLES_KEY], f"{where}.{_CABLES_KEY}")
        out.append(Segment(**fields))
    return out


def _cross_checks(raw: dict, fields: dict) -> None:
    """The cross-field rules of TailDesign, with file key names and values as written."""
    keys = {"joint_limit_rad": "joint_limit_deg"}
    shown = {"joint_limit_rad": _show(raw[""].get("joint_limit_deg", "35 (default)"))}
    for table_name, specs in _TABLES.items():
        for spec in specs:
            keys[spec.attr] = f"{table_name}.{spec.key}"
            if spec.key in raw[table_name]:
                shown[spec.attr] = _show(raw[table_name][spec.key])
    values = dict(fields)
    values.setdefault("joint_limit_rad", _DEFAULT_LIMIT_RAD)
    check_geometry(
        values,
        FieldLabels(
            key=keys.__getitem__, shown=shown.__getitem__, length_unit="mm", length_scale=1e3
        ),
    )


def _design_from_doc(doc: Mapping) -> TailDesign:
    """Validate a parsed document (file units) and build the design."""
    _check_keys(doc, _TOP_KEY_ORDER, "", "at the top level", _TOP_KEYS)
    fields: dict = {}
    if "name" in doc:
        name = doc["name"]
        if not isinstance(name, str):
            raise DesignError(f"name = {_show(name)}: must be a string, got {_type_name(name)}")
        fields["name"] = name
    raw = {"": _read_keys(doc, _TOP_KEYS, "", fields)}
    for table_name, specs in _TABLES.items():
        table = _table(doc, table_name)
        _check_keys(
            table, tuple(s.key for s in specs), f"{table_name}.", f"in [{table_name}]", specs
        )
        raw[table_name] = _read_keys(table, specs, f"{table_name}.", fields)
    segments = _segments(doc)
    _cross_checks(raw, fields)
    return TailDesign(segments=tuple(segments), **fields)


# --------------------------------------------------------------------------- loading
def load_design(path: str | os.PathLike) -> TailDesign:
    """Read a design from a TOML file in mm, g and degrees.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file (UTF-8, an optional byte-order mark is ignored).

    Returns
    -------
    TailDesign
        The design, in SI units.

    Raises
    ------
    DesignError
        For any problem with the file: missing, unreadable, a directory, not UTF-8, not
        TOML, unknown or missing keys, wrong types, values out of range.  The message is one
        line and names the key path, the value as written, its unit and what is allowed.
    TypeError
        If ``path`` is not a path at all.
    """
    fs_path = os.fspath(path)  # TypeError for non-paths
    shown = _show_path(os.fsdecode(fs_path))
    try:
        if os.path.isdir(fs_path):
            raise IsADirectoryError(errno.EISDIR, "is a directory", fs_path)
        with open(fs_path, "rb") as fh:
            data = fh.read()
    except FileNotFoundError:
        raise DesignError(f"design file {shown} not found") from None
    except IsADirectoryError:
        raise DesignError(f"design file {shown} is a directory, not a TOML file") from None
    except PermissionError:
        raise DesignError(f"design file {shown} cannot be read: permission denied") from None
    except (OSError, ValueError) as exc:  # ValueError: e.g. an embedded NUL in the path
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise DesignError(f"design file {shown} cannot be read: {_one_line(reason)}") from None
    return loads_design(data, source=shown)


def loads_design(data: bytes | str, source: str = "<string>") -> TailDesign:
    """Parse a design from TOML text or bytes; ``source`` names it in messages.

    Raises only :class:`~serpentail.errors.DesignError` (see :func:`load_design`).
    """
    try:
        if isinstance(data, (bytes, bytearray, memoryview)):
            try:
                text = bytes(data).decode("utf-8")
            except UnicodeDecodeError as exc:
                raise DesignError(
                    f"{source}: not valid UTF-8 (byte {exc.start}: {exc.reason}); "
                    f"save the file as UTF-8"
                ) from None
        elif isinstance(data, str):
            text = data
        else:
            raise DesignError(f"{source}: expected TOML text or bytes, got {type(data).__name__}")
        if text.startswith("\ufeff"):
            text = text[1:]
        try:
            doc = tomllib.loads(text, parse_float=_FileFloat)
        except tomllib.TOMLDecodeError as exc:
            hint = ""
            if "('segments',) twice" in str(exc):
                hint = "; write [[segments]] (double brackets) for each segment"
            raise DesignError(f"{source}: not valid TOML: {_one_line(str(exc))}{hint}") from None
        except RecursionError:
            raise DesignError(f"{source}: not valid TOML: values nested too deeply") from None
        except ValueError:  # int() refuses integers of more than sys.get_int_max_str_digits()
            raise DesignError(f"{source}: not valid TOML: an integer has too many digits") from None
        except Exception as exc:  # e.g. ValueError for integers with too many digits
            raise DesignError(
                f"{source}: not valid TOML: {_one_line(str(exc)) or type(exc).__name__}"
            ) from None
        return _design_from_doc(doc)
    except DesignError:
        raise
    except Exception as exc:  # defensive: the loader raises nothing but DesignError
        raise DesignError(
            f"{source}: cannot interpret the design ({type(exc).__name__}: {_one_line(str(exc))})"
        ) from exc


# --------------------------------------------------------------------------- dumping
def _file_value(si: float, scale: str) -> float | Decimal:
    """The file-unit value for ``si``: the shortest decimal that converts back exactly.

    Converting SI back to mm or deg adds float noise (``math.degrees(math.radians(120))``
    is ``119.99999999999999``), so the shortest decimal (up to 17 significant digits) that
    maps back to the same SI value is used.  Some floats are no float's image (about one in
    eight for either conversion); for them a longer decimal is written, which converts back
    exactly in decimal arithmetic.  So a dumped file always loads back to an equal design.
    """
    si = float(si)
    if scale == "one" or not math.isfinite(si):
        return si
    x = _shift(si, 3) if scale == "milli" else math.degrees(si)
    if not math.isfinite(x):
        return x
    for digits in range(1, _FLOAT_DIGITS + 1):
        candidate = float(f"{x:.{digits}g}")
        if _to_si(candidate, scale) == si:
            return candidate
    if scale == "milli":
        return Decimal(repr(si)).scaleb(3)
    for digits in (25, 30, 35):
        with localcontext() as ctx:
            ctx.prec = digits
            candidate = +(Decimal(repr(si)) * 180 / _PI)
        if _to_si(candidate, scale) == si:
            return candidate
    return x  # pragma: no cover - 25 digits always suffice away from exact ties


def _fmt_number(value: float | int | Decimal, integer: bool = False) -> str:
    if integer:
        return str(int(value))
    if isinstance(value, Decimal):  # a long decimal: plain notation, valid TOML
        text = format(value, "f")
        return text if "." in text else text + ".0"
    return repr(float(value))  # repr of a float is valid TOML (1e-05, inf, nan, -0.0)


def _line(key: str, value: str, comment: str = "") -> str:
    text = f"{key} = {value}"
    if comment:
        text += " " * max(_COMMENT_COLUMN - len(text), 2) + f"# {comment}"
    return text


def _key_line(spec: _Key, si_value: object) -> str:
    if spec.integer:
        value = _fmt_number(si_value, integer=True)
    else:
        value = _fmt_number(_file_value(si_value, spec.scale))
    return _line(spec.key, value, spec.comment)


def dump_design(design: TailDesign, path: str | os.PathLike | None = None) -> str:
    """Write a design as TOML text in mm, g and degrees (the layout of ``designs/paper.toml``).

    Parameters
    ----------
    design : TailDesign
        The design to write.
    path : str or os.PathLike, optional
        If given, the text is also written there, atomically: to a temporary file in the
        same directory which then replaces ``path``, so a failed write never leaves a
        partial file.  A symbolic link at ``path`` is followed.

    Returns
    -------
    str
        The TOML text; :func:`load_design` reads it back to an equal design.

    Raises
    ------
    TypeError
        If ``design`` is not a TailDesign.
    DesignError
        If the name holds characters TOML cannot store (lone surrogates).
    OSError
        If the file cannot be written (nothing is left behind).
    """
    if not isinstance(design, TailDesign):
        raise TypeError(f"dump_design expects a TailDesign, got {type(design).__name__}")
    if any(0xD800 <= ord(c) <= 0xDFFF for c in design.name):
        raise DesignError(
            f"name = {_show(design.name)}: contains a lone surrogate, which a TOML (UTF-8) "
            f"file cannot store"
        )
    lines = [f"name = {_toml_string(design.name)}"]
    lines += [_key_line(spec, getattr(design, spec.attr)) for spec in _TOP_KEYS]
    for table_name, specs in _TABLES.items():
        lines += ["", f"[{table_name}]"]
        lines += [_key_line(spec, getattr(design, spec.attr)) for spec in specs]
    for seg in design.segments:
        lines += ["", "[[segments]]"]
        for spec in _SEGMENT_KEYS[:3]:
            lines.append(_key_line(spec, getattr(seg, spec.attr)))
        angles = ", ".join(_fmt_number(_file_value(a, "deg")) for a in seg.cable_angles_rad)
        lines.append(_line(_CABLES_KEY, f"[{angles}]"))
        if seg.disk_mass_kg is not None:
            lines.append(_key_line(_SEGMENT_KEYS[3], seg.disk_mass_kg))
    text = "\n".join(lines) + "\n"
    if path is not None:
        write_atomic(Path(os.path.realpath(os.fspath(path))), text.encode("utf-8"))
    return text
