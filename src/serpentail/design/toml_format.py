"""The layout of a design file: its keys, their units, and exact conversion to SI.

Every numeric key of the file is a :class:`FileKey`: its name, unit and rule in the
file's units, and the ``TailDesign`` / ``Segment`` field it fills.  The reader
(:mod:`~serpentail.design.toml_read`) and the writer (:mod:`~serpentail.design.toml_write`)
both walk these tables, so a key is written in one place.  The file format itself is
documented in :mod:`serpentail.design.files`.

Conversion to SI moves the decimal point of the decimal *as written*
(:func:`to_si`), so ``30.1`` mm is exactly the float ``0.0301`` m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from decimal import Decimal, localcontext

from .vocabulary import REALISTIC_RANGES

__all__ = [
    "CABLES_KEY",
    "FLOAT_DIGITS",
    "PI",
    "REQUIRED",
    "SEGMENT_KEYS",
    "SEGMENT_KEY_ORDER",
    "TABLES",
    "TOP_KEYS",
    "TOP_KEY_ORDER",
    "UNIT_VARIANTS",
    "FileFloat",
    "FileKey",
    "decimal_of",
    "shift",
    "to_si",
]

#: The default of a key that must be present.
REQUIRED = object()


@dataclass(frozen=True)
class FileKey:
    """One numeric key of the file and the TailDesign/Segment field it fills.

    Attributes
    ----------
    key : str
        The key in its table (``"hole_radius_mm"``).
    unit : str
        The file's unit of the key (``"mm"``, ``"g"``, ``"deg"``, ``""``).
    rule : str
        A :func:`~serpentail.design.vocabulary.check_number` rule, in the file's unit.
    attr : str
        The field it fills (``"hole_radius_m"``).
    scale : str
        ``"milli"`` (mm -> m, g -> kg), ``"deg"`` (deg -> rad) or ``"one"``.
    default : object
        :data:`REQUIRED`, or ``None`` for an optional key (the field's default applies).
    integer : bool
        The value must be a whole number.
    comment : str
        Written after the value by the writer.
    """

    key: str
    unit: str
    rule: str
    attr: str
    scale: str
    default: object = REQUIRED
    integer: bool = False
    comment: str = ""

    @property
    def realistic(self) -> tuple[float | None, float | None] | None:
        """The field's realistic range (``REALISTIC_RANGES``) in the file's unit."""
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
    """Round a range bound converted to file units, without float noise (1e-4 m -> 0.1 mm)."""
    return float(f"{x:.12g}")


#: The numeric keys at the top level of the file.
TOP_KEYS = (
    FileKey(
        "gravity_m_s2",
        "m/s^2",
        ">=0",
        "gravity_m_s2",
        "one",
        default=None,
        comment="along -x of the base frame",
    ),
    FileKey("joint_limit_deg", "deg", "(0,90)", "joint_limit_rad", "deg", default=None),
)

#: The keys of each table, in the order the writer writes them.
TABLES: dict[str, tuple[FileKey, ...]] = {
    "geometry": (
        FileKey("disk_to_joint_mm", "mm", ">0", "disk_to_joint_m", "milli"),
        FileKey("joint_to_disk_mm", "mm", ">0", "joint_to_disk_m", "milli"),
        FileKey("hole_radius_mm", "mm", ">0", "hole_radius_m", "milli"),
    ),
    "springs": (
        FileKey("radius_mm", "mm", ">0", "spring_radius_m", "milli"),
        FileKey("joint_offset_mm", "mm", ">=0", "spring_joint_offset_m", "milli"),
        FileKey("disk_offset_mm", "mm", ">=0", "spring_disk_offset_m", "milli"),
        FileKey("rest_length_mm", "mm", ">0", "spring_rest_length_m", "milli"),
    ),
    "masses": (
        FileKey("disk_g", "g", ">=0", "disk_mass_kg", "milli"),
        FileKey("tip_disk_g", "g", ">=0", "tip_disk_mass_kg", "milli"),
        FileKey("joint_center_g", "g", ">=0", "joint_center_mass_kg", "milli"),
        FileKey(
            "disk_com_offset_mm",
            "mm",
            "finite",
            "disk_com_offset_m",
            "milli",
            default=None,
            comment="from the disk center toward the base",
        ),
        FileKey("tip_com_offset_mm", "mm", "finite", "tip_com_offset_m", "milli", default=None),
    ),
}

#: The numeric keys of a ``[[segments]]`` table (``cable_angles_deg`` is an array, read
#: on its own); the writer writes the first three, then the angles, then ``disk_g``.
SEGMENT_KEYS = (
    FileKey("subsegments", "", ">=1", "subsegments", "one", integer=True),
    FileKey("spring_stiffness_N_per_m", "N/m", ">0", "spring_stiffness_N_per_m", "one"),
    FileKey("spring_preload_N", "N", "finite", "spring_preload_N", "one", default=None),
    FileKey("disk_g", "g", ">=0", "disk_mass_kg", "milli", default=None),
)
#: The array of hole angles of a segment [deg].
CABLES_KEY = "cable_angles_deg"
#: Every key of a ``[[segments]]`` table, in the file's order.
SEGMENT_KEY_ORDER = (
    "subsegments",
    "spring_stiffness_N_per_m",
    "spring_preload_N",
    CABLES_KEY,
    "disk_g",
)
#: Every key at the top level, in the file's order.
TOP_KEY_ORDER = ("name", "gravity_m_s2", "joint_limit_deg", *TABLES, "segments", "dynamics")

#: Unit suffixes a user may write instead of the file's own: for a key ending in the file's
#: suffix, ``(suffix written, factor to the file's unit, unit written)``.
UNIT_VARIANTS: dict[str, tuple[tuple[str, float, str], ...]] = {
    "_mm": (("_m", 1e3, "m"), ("_cm", 10.0, "cm")),
    "_g": (("_kg", 1e3, "kg"),),
    "_deg": (("_rad", 180.0 / math.pi, "rad"),),
    "_N_per_m": (("_N_per_mm", 1e3, "N/mm"),),
}

#: pi to 50 digits, for the degree conversion of long decimals.
PI = Decimal("3.14159265358979323846264338327950288419716939937510")
#: A decimal with more significant digits than this converts from degrees in exact
#: arithmetic (correctly rounded); shorter ones, as any typed value, with math.radians.
FLOAT_DIGITS = 17


class FileFloat(float):
    """A float read from a file that remembers the decimal as written (``.decimal``).

    The conversions to SI start from that decimal, so a value means what it says, and
    the writer can write any SI float as a decimal that loads back to it exactly.
    """

    def __new__(cls, text: str) -> FileFloat:
        """Parse ``text`` (a TOML float) and keep its decimal."""
        self = super().__new__(cls, text)
        self.decimal = Decimal(text)
        return self

    def __repr__(self) -> str:
        """Return the repr of the plain float."""
        return float.__repr__(self)


def decimal_of(value: float | int | Decimal) -> Decimal:
    """Return the exact decimal of a file value: as written, else the shortest repr."""
    if isinstance(value, Decimal):
        return value
    written = getattr(value, "decimal", None)
    return written if written is not None else Decimal(repr(value))


def shift(value: float | int | Decimal, exponent: int) -> float:
    """Compute ``value * 10**exponent`` by moving the decimal point of its decimal.

    Exact in decimal, then rounded once: ``30.1`` (mm) gives the float ``0.0301`` (m), the
    same as typing ``0.0301``, whereas ``30.1 / 1000`` gives ``0.030100000000000002``.
    """
    return float(decimal_of(value).scaleb(exponent))


def to_si(value: float | int | Decimal, scale: str) -> float:
    """Convert a value in file units to SI (``scale`` of its :class:`FileKey`).

    Parameters
    ----------
    value : float, int or Decimal
        As written in the file (a :class:`FileFloat` keeps its decimal).
    scale : str
        ``"milli"``, ``"deg"`` or ``"one"``.

    Returns
    -------
    float
        The value in m, kg, rad or unchanged.
    """
    if scale == "milli":
        return shift(value, -3)
    if scale == "deg":
        dec = decimal_of(value)
        if dec.is_finite() and len(dec.as_tuple().digits) > FLOAT_DIGITS:
            with localcontext() as ctx:
                ctx.prec = 40
                return float(dec * PI / 180)
        return math.radians(float(value))
    return float(value)
