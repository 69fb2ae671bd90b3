"""Write a design file: SI values back to the file's units, as the shortest exact decimals.

The writer takes the fields of a design by name (:func:`design_toml`), so it needs
nothing from :mod:`~serpentail.design.tail`; ``TailDesign.to_toml`` calls it.  The layout
is that of ``designs/paper.toml`` (:mod:`serpentail.design.files`); what it writes loads
back to an equal design.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from decimal import Decimal, localcontext
from pathlib import Path

from ..errors import DesignError
from ..fileio import write_atomic
from .toml_format import (
    CABLES_KEY,
    FLOAT_DIGITS,
    PI,
    SEGMENT_KEYS,
    TABLES,
    TOP_KEYS,
    FileKey,
    shift,
    to_si,
)
from .toml_text import show, toml_string

__all__ = ["design_toml"]

#: The column of the comments after a value.
_COMMENT_COLUMN = 29


def _file_value(si: float, scale: str) -> float | Decimal:
    """Return the file-unit value for ``si``: the shortest decimal that converts back exactly.

    Converting SI back to mm or deg adds float noise (``math.degrees(math.radians(120))``
    is ``119.99999999999999``), so the shortest decimal (up to 17 significant digits) that
    maps back to the same SI value is used.  Some floats are no float's image (about one in
    eight for either conversion); for them a longer decimal is written, which converts back
    exactly in decimal arithmetic.  So a dumped file always loads back to an equal design.
    """
    si = float(si)
    if scale == "one" or not math.isfinite(si):
        return si
    x = shift(si, 3) if scale == "milli" else math.degrees(si)
    if not math.isfinite(x):
        return x
    for digits in range(1, FLOAT_DIGITS + 1):
        candidate = float(f"{x:.{digits}g}")
        if to_si(candidate, scale) == si:
            return candidate
    if scale == "milli":
        return Decimal(repr(si)).scaleb(3)
    for digits in (25, 30, 35):
        with localcontext() as ctx:
            ctx.prec = digits
            candidate = +(Decimal(repr(si)) * 180 / PI)
        if to_si(candidate, scale) == si:
            return candidate
    return x  # pragma: no cover - 25 digits always suffice away from exact ties


def _fmt_number(value: float | int | Decimal, integer: bool = False) -> str:
    """Write a number as TOML."""
    if integer:
        return str(int(value))
    if isinstance(value, Decimal):  # a long decimal: plain notation, valid TOML
        text = format(value, "f")
        return text if "." in text else text + ".0"
    return repr(float(value))  # repr of a float is valid TOML (1e-05, inf, nan, -0.0)


def _line(key: str, value: str, comment: str = "") -> str:
    """Write one ``key = value`` line, with the comment at its column."""
    text = f"{key} = {value}"
    if comment:
        text += " " * max(_COMMENT_COLUMN - len(text), 2) + f"# {comment}"
    return text


def _key_line(spec: FileKey, si_value: object) -> str:
    """Write the line of one numeric key from its SI value."""
    if spec.integer:
        value = _fmt_number(si_value, integer=True)
    else:
        value = _fmt_number(_file_value(si_value, spec.scale))
    return _line(spec.key, value, spec.comment)


def _dynamics_lines(dynamics) -> list[str]:
    """Write the optional ``[dynamics]`` table (only the keys that are set)."""
    if dynamics is None:
        return []
    from .dynamics import DYNAMICS_KEYS

    lines = ["", "[dynamics]"]
    for k in DYNAMICS_KEYS:
        si = getattr(dynamics, k.attr)
        if si is None:
            continue
        value = _fmt_number(_file_value(si, "milli" if k.factor == 1e-3 else "one"))
        lines.append(_line(k.key, value, k.comment))
    return lines


def design_toml(fields: Mapping[str, object], path: str | os.PathLike | None = None) -> str:
    """Write a design as TOML text in mm, g and degrees.

    Parameters
    ----------
    fields : mapping of str to object
        Every field of a ``TailDesign`` by name, in SI; ``segments`` a sequence of
        :class:`~serpentail.design.segment.Segment`.
    path : str or os.PathLike, optional
        If given, the text is also written there, atomically: to a temporary file in the
        same directory which then replaces ``path``, so a failed write never leaves a
        partial file.  A symbolic link at ``path`` is followed.

    Returns
    -------
    str
        The TOML text.

    Raises
    ------
    DesignError
        If the name holds characters TOML cannot store (lone surrogates).
    OSError
        If the file cannot be written (nothing is left behind).
    """
    name = fields["name"]
    if any(0xD800 <= ord(c) <= 0xDFFF for c in name):
        raise DesignError(
            f"name = {show(name)}: contains a lone surrogate, which a TOML (UTF-8) "
            f"file cannot store"
        )
    lines = [f"name = {toml_string(name)}"]
    lines += [_key_line(spec, fields[spec.attr]) for spec in TOP_KEYS]
    for table_name, specs in TABLES.items():
        lines += ["", f"[{table_name}]"]
        lines += [_key_line(spec, fields[spec.attr]) for spec in specs]
    for seg in fields["segments"]:
        lines += ["", "[[segments]]"]
        for spec in SEGMENT_KEYS[:3]:
            lines.append(_key_line(spec, getattr(seg, spec.attr)))
        angles = ", ".join(_fmt_number(_file_value(a, "deg")) for a in seg.cable_angles_rad)
        lines.append(_line(CABLES_KEY, f"[{angles}]"))
        if seg.disk_mass_kg is not None:
            lines.append(_key_line(SEGMENT_KEYS[3], seg.disk_mass_kg))
    lines += _dynamics_lines(fields.get("dynamics"))
    text = "\n".join(lines) + "\n"
    if path is not None:
        write_atomic(Path(os.path.realpath(os.fspath(path))), text.encode("utf-8"))
    return text
