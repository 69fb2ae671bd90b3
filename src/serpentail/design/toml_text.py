"""TOML values as text, for the messages of the reader and the lines of the writer.

A message about a value quotes it the way a TOML file writes it (``true``, ``"40 mm"``,
``[1, 2]``), shortened to one line, so the user can find it in the file.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Mapping

__all__ = ["one_line", "show", "show_key", "show_path", "toml_string", "type_name", "unit_text"]

#: About the most characters a value takes in a message.
_MAX_SHOWN = 80


def type_name(value: object) -> str:
    """Return the TOML name of a parsed value's type (``"an integer"``, ``"a table"``)."""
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
    """Escape one character for a TOML basic string."""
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


def toml_string(text: str) -> str:
    """Write ``text`` as a TOML basic string on one line (non-printable characters escaped)."""
    return '"' + "".join(_escape_char(c) for c in text) + '"'


def show_key(key: str) -> str:
    """Write a key as TOML would: bare if possible, else a quoted string."""
    if key and all(c.isascii() and (c.isalnum() or c in "_-") for c in key):
        return key
    return toml_string(key)


def show(value: object, limit: int = _MAX_SHOWN) -> str:
    """Write a parsed value back as (one line of) TOML, shortened to about ``limit``."""
    text = _show_inner(value, limit, 0)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _show_inner(value: object, limit: int, depth: int) -> str:
    """Write ``value`` as TOML text, arrays and tables cut after about ``limit``."""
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
        return toml_string(value[: limit + 1])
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
            part = f"{show_key(str(k))} = {_show_inner(item, limit, depth + 1)}"
            parts.append(part)
            size += len(part) + 2
            if size > limit:
                parts.append("...")
                break
        return "{" + ", ".join(parts) + "}"
    return toml_string(repr(value))


def show_path(path: str) -> str:
    """Write a file path for a message: as is when printable, else quoted and escaped."""
    return path if path.isprintable() else toml_string(path)


def one_line(text: str) -> str:
    """Collapse any line breaks (e.g. in a message from tomllib) to spaces."""
    return " ".join(text.splitlines())


def unit_text(unit: str) -> str:
    """Return ``" <unit>"``, or ``""`` for a pure number."""
    return f" {unit}" if unit else ""
