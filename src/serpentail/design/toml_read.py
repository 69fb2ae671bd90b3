"""Read a design file: check every value in the file's units, convert to SI.

The reader turns a file into the keyword arguments of
:class:`~serpentail.design.tail.TailDesign` (:func:`parse_design`); it never imports the
``TailDesign`` class, which builds itself from them (``TailDesign.from_toml``), so the
imports run one way: ``vocabulary <- geometry, segment <- toml_read <- tail <- files``.
Every problem raises :class:`~serpentail.errors.DesignError` with a one-line message
naming the key path, the value as written, its unit and what is allowed (the file format
and its rules: :mod:`serpentail.design.files`).
"""

from __future__ import annotations

import contextlib
import errno
import math
import os
import sys
import tomllib
from collections.abc import Iterator, Mapping

from ..errors import DesignError
from .geometry import FieldLabels, check_geometry
from .segment import Segment
from .toml_format import (
    CABLES_KEY,
    REQUIRED,
    SEGMENT_KEY_ORDER,
    SEGMENT_KEYS,
    TABLES,
    TOP_KEY_ORDER,
    TOP_KEYS,
    UNIT_VARIANTS,
    FileFloat,
    FileKey,
    to_si,
)
from .toml_text import one_line, show, show_key, show_path, type_name, unit_text
from .vocabulary import (
    DEFAULT_JOINT_LIMIT_RAD,
    DUPLICATE_ANGLE_TOL_RAD,
    MAX_CABLES_PER_SEGMENT,
    allowed_text,
    check_number,
    close_name,
    duplicate_angle,
)

__all__ = ["only_design_errors", "parse_design", "read_design_file"]

_DUPLICATE_ANGLE_TOL_DEG = math.degrees(DUPLICATE_ANGLE_TOL_RAD)


# --------------------------------------------------------------------------- checks
def _check_keys(
    table: Mapping,
    allowed: tuple[str, ...],
    where: str,
    label: str,
    specs: tuple[FileKey, ...] = (),
) -> None:
    """Reject keys of ``table`` not in ``allowed`` (``where``: key prefix, ``label``: place).

    A key that differs from an allowed one only in its unit (``disk_to_joint_m`` for
    ``disk_to_joint_mm``) gets the value converted, or the hint that it already looks like
    the file's unit.
    """
    for key in table:
        if key in allowed:
            continue
        hint = _unit_variant_hint(str(key), table[key], specs) or close_name(str(key), allowed)
        raise DesignError(
            f"unknown key {where}{show_key(str(key))}{hint}; allowed keys {label}: "
            + ", ".join(allowed)
        )


def _unit_variant_hint(key: str, value: object, specs: tuple[FileKey, ...]) -> str:
    """Return " (did you mean x_mm? ...)" for ``x_m`` and the like, or ""."""
    for spec in specs:
        for suffix, variants in UNIT_VARIANTS.items():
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
                    return f"{head}: write {spec.key} = {x * factor:.6g} for {show(value)} {unit})"
                if fits(x):
                    return (
                        f"{head}: {show(value)} {unit} = {x * factor:.6g} {spec.unit} is outside "
                        f"the realistic range {allowed_text(spec.rule, spec.realistic, spec.unit)}"
                        f", so write {spec.key} = {show(value)} if you meant {show(value)} "
                        f"{spec.unit})"
                    )
                return head + ")"
    return ""


def _number(path: str, value: object, spec: FileKey) -> float | int:
    """Check one number in file units with :func:`~.vocabulary.check_number`."""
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
            f"{path} = {show(value)}: must be {kind}{' in ' + spec.unit if spec.unit else ''}"
            f" ({allowed}), got {type_name(value)}{quoted}"
        )
    if isinstance(value, int) and abs(value) > sys.float_info.max:  # float() would overflow
        raise DesignError(
            f"{path} = {show(value)}{unit_text(spec.unit)}: too large to be a finite "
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


def _missing(path: str, spec: FileKey) -> DesignError:
    """Return the error for a missing required key."""
    kind = "an integer" if spec.integer else "a number"
    unit = f" in {spec.unit}" if spec.unit else ""
    return DesignError(
        f"missing required key {path}: {kind}{unit} "
        f"({allowed_text(spec.rule, spec.realistic, spec.unit)}) is needed"
    )


# --------------------------------------------------------------------------- tables
def _read_keys(table: Mapping, specs: tuple[FileKey, ...], prefix: str, out: dict) -> dict:
    """Check the numeric keys ``specs`` of ``table``; store SI values in ``out`` by field.

    Returns the file-unit values by key (missing optional keys are left out).
    """
    raw = {}
    for spec in specs:
        path = f"{prefix}{spec.key}"
        if spec.key not in table:
            if spec.default is REQUIRED:
                raise _missing(path, spec)
            continue
        x = _number(path, table[spec.key], spec)
        raw[spec.key] = table[spec.key]  # as written, for messages
        out[spec.attr] = x if spec.integer else to_si(table[spec.key], spec.scale)
    return raw


def _table(doc: Mapping, name: str) -> Mapping:
    """Return the table ``[name]`` of the document, which must exist and be a table."""
    keys = ", ".join(s.key for s in TABLES[name])
    if name not in doc:
        raise DesignError(f"missing required table [{name}] (keys: {keys})")
    value = doc[name]
    if not isinstance(value, Mapping):
        raise DesignError(
            f"{name} = {show(value)}: must be a table [{name}] (keys: {keys}), "
            f"got {type_name(value)}"
        )
    return value


def _cable_angles(value: object, path: str) -> tuple[float, ...]:
    """Check a segment's ``cable_angles_deg`` array; return the angles in rad."""
    if not isinstance(value, list):
        raise DesignError(
            f"{path} = {show(value)}: must be an array of numbers in deg, e.g. "
            f"[0.0, 120.0, 240.0], got {type_name(value)}"
        )
    if not value:
        raise DesignError(f"{path} = []: a segment needs at least one cable (angles in deg)")
    if len(value) > MAX_CABLES_PER_SEGMENT:
        raise DesignError(
            f"{path}: {len(value)} cables, at most {MAX_CABLES_PER_SEGMENT} per segment are allowed"
        )
    spec = FileKey(CABLES_KEY, "deg", "finite", "cable_angles_rad", "deg")
    angles = [float(_number(f"{path}[{k + 1}]", a, spec)) for k, a in enumerate(value)]
    radians = tuple(to_si(a, "deg") for a in value)
    m, k = duplicate_angle(angles, 360.0, _DUPLICATE_ANGLE_TOL_DEG)
    if k >= 0:
        raise DesignError(
            f"{path}: cables {m + 1} ({show(value[m])} deg) and {k + 1} "
            f"({show(value[k])} deg) are the same hole modulo 360 deg; "
            f"each cable needs its own hole"
        )
    return radians


def _segments(doc: Mapping) -> list[Segment]:
    """Check the ``[[segments]]`` array of tables and build each segment in turn."""
    if "segments" not in doc:
        raise DesignError(
            "missing required array of tables [[segments]]: add one [[segments]] table "
            "per segment, base to tip"
        )
    value = doc["segments"]
    if isinstance(value, Mapping):
        raise DesignError(
            f"segments = {show(value)}: must be an array of tables, got a table; "
            f"write [[segments]] (double brackets) for each segment"
        )
    if not isinstance(value, list):
        raise DesignError(
            f"segments = {show(value)}: must be an array of tables [[segments]], "
            f"got {type_name(value)}"
        )
    if not value:
        raise DesignError("segments = []: a tail needs at least one segment ([[segments]])")
    out = []
    for j, seg in enumerate(value):
        where = f"segments[{j + 1}]"
        if not isinstance(seg, Mapping):
            raise DesignError(
                f"{where} = {show(seg)}: must be a table ([[segments]]), got {type_name(seg)}"
            )
        _check_keys(seg, SEGMENT_KEY_ORDER, f"{where}.", "in [[segments]]", SEGMENT_KEYS)
        fields: dict = {}
        _read_keys(seg, SEGMENT_KEYS, f"{where}.", fields)
        if CABLES_KEY not in seg:
            raise DesignError(
                f"missing required key {where}.{CABLES_KEY}: a non-empty array of numbers in deg"
            )
        fields["cable_angles_rad"] = _cable_angles(seg[CABLES_KEY], f"{where}.{CABLES_KEY}")
        out.append(Segment(**fields))
    return out


def _cross_checks(raw: dict, fields: dict) -> None:
    """Check the cross-field rules of TailDesign, with file key names and values as written."""
    keys = {"joint_limit_rad": "joint_limit_deg"}
    shown = {"joint_limit_rad": show(raw[""].get("joint_limit_deg", "35 (default)"))}
    for table_name, specs in TABLES.items():
        for spec in specs:
            keys[spec.attr] = f"{table_name}.{spec.key}"
            if spec.key in raw[table_name]:
                shown[spec.attr] = show(raw[table_name][spec.key])
    values = dict(fields)
    values.setdefault("joint_limit_rad", DEFAULT_JOINT_LIMIT_RAD)
    check_geometry(
        values,
        FieldLabels(
            key=keys.__getitem__, shown=shown.__getitem__, length_unit="mm", length_scale=1e3
        ),
    )


def _fields_from_doc(doc: Mapping) -> dict:
    """Validate a parsed document (file units); return the TailDesign arguments in SI."""
    _check_keys(doc, TOP_KEY_ORDER, "", "at the top level", TOP_KEYS)
    fields: dict = {}
    if "name" in doc:
        name = doc["name"]
        if not isinstance(name, str):
            raise DesignError(f"name = {show(name)}: must be a string, got {type_name(name)}")
        fields["name"] = name
    raw = {"": _read_keys(doc, TOP_KEYS, "", fields)}
    for table_name, specs in TABLES.items():
        table = _table(doc, table_name)
        _check_keys(
            table, tuple(s.key for s in specs), f"{table_name}.", f"in [{table_name}]", specs
        )
        raw[table_name] = _read_keys(table, specs, f"{table_name}.", fields)
    segments = _segments(doc)
    _cross_checks(raw, fields)
    fields["segments"] = tuple(segments)
    if "dynamics" in doc:
        fields["dynamics"] = _dynamics(doc["dynamics"])
    return fields


def _dynamics(table: object):
    """Read the optional ``[dynamics]`` table (units in every key) into SI parameters."""
    from .dynamics import DYNAMICS_KEYS, DynamicsParameters

    if not isinstance(table, Mapping):
        raise DesignError(f"dynamics = {show(table)}: must be a table [dynamics]")
    allowed = tuple(k.key for k in DYNAMICS_KEYS)
    for key in table:
        if key not in allowed:
            raise DesignError(
                f"unknown key dynamics.{show_key(str(key))}{close_name(str(key), allowed)}; "
                f"allowed keys in [dynamics]: " + ", ".join(allowed)
            )
    values = {}
    for k in DYNAMICS_KEYS:
        if k.key not in table:
            continue
        value = table[k.key]
        path = f"dynamics.{k.key}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise DesignError(
                f"{path} = {show(value)}: must be a number{' in ' + k.unit if k.unit else ''}"
                f", got {type_name(value)}"
            )
        rule = "finite" if k.rule == "(0,1)" else k.rule
        check_number(path, value, k.unit, rule)
        if k.rule == "(0,1)" and not 0 < value < 1:
            raise DesignError(f"{path} = {show(value)}: must lie strictly between 0 and 1")
        values[k.attr] = to_si(value, "milli" if k.factor == 1e-3 else "one")
    return DynamicsParameters(**values)


# --------------------------------------------------------------------------- entry points
def read_design_file(path: str | os.PathLike) -> tuple[bytes, str]:
    """Read the bytes of a design file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    data : bytes
        The file's content.
    source : str
        The path as messages show it (quoted and escaped if not printable).

    Raises
    ------
    DesignError
        If the file is missing, a directory or unreadable.
    TypeError
        If ``path`` is not a path at all.
    """
    fs_path = os.fspath(path)  # TypeError for non-paths
    source = show_path(os.fsdecode(fs_path))
    try:
        if os.path.isdir(fs_path):
            raise IsADirectoryError(errno.EISDIR, "is a directory", fs_path)
        with open(fs_path, "rb") as fh:
            return fh.read(), source
    except FileNotFoundError:
        raise DesignError(f"design file {source} not found") from None
    except IsADirectoryError:
        raise DesignError(f"design file {source} is a directory, not a TOML file") from None
    except PermissionError:
        raise DesignError(f"design file {source} cannot be read: permission denied") from None
    except (OSError, ValueError) as exc:  # ValueError: e.g. an embedded NUL in the path
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise DesignError(f"design file {source} cannot be read: {one_line(reason)}") from None


def parse_design(data: bytes | str, source: str = "<string>") -> dict:
    """Parse and check a design from TOML text or bytes.

    Parameters
    ----------
    data : bytes or str
        The file's content (UTF-8; an optional byte-order mark is ignored).
    source : str
        Names the file in messages.

    Returns
    -------
    dict
        The keyword arguments of ``TailDesign`` in SI, ``segments`` a tuple of
        :class:`~serpentail.design.segment.Segment`; optional keys that are missing are
        left out (the dataclass defaults apply).

    Raises
    ------
    DesignError
        For any problem with the text: not UTF-8, not TOML, unknown or missing keys,
        wrong types, values out of range.  Other exceptions are possible only from a bug;
        :func:`only_design_errors` turns them into ``DesignError`` too.
    """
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
        doc = tomllib.loads(text, parse_float=FileFloat)
    except tomllib.TOMLDecodeError as exc:
        hint = ""
        if "('segments',) twice" in str(exc):
            hint = "; write [[segments]] (double brackets) for each segment"
        raise DesignError(f"{source}: not valid TOML: {one_line(str(exc))}{hint}") from None
    except RecursionError:
        raise DesignError(f"{source}: not valid TOML: values nested too deeply") from None
    except ValueError:  # int() refuses integers of more than sys.get_int_max_str_digits()
        raise DesignError(f"{source}: not valid TOML: an integer has too many digits") from None
    except Exception as exc:  # defensive: any other failure of the parser
        raise DesignError(
            f"{source}: not valid TOML: {one_line(str(exc)) or type(exc).__name__}"
        ) from None
    return _fields_from_doc(doc)


@contextlib.contextmanager
def only_design_errors(source: str) -> Iterator[None]:
    """Let nothing but ``DesignError`` out of loading a design (defensive).

    Parameters
    ----------
    source : str
        Names the file in the message.

    Raises
    ------
    DesignError
        Unchanged, or in place of any other exception, naming it.
    """
    try:
        yield
    except DesignError:
        raise
    except Exception as exc:
        raise DesignError(
            f"{source}: cannot interpret the design ({type(exc).__name__}: {one_line(str(exc))})"
        ) from exc
