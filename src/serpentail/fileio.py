"""Files: atomic writes and CSV text, shared by every writer of the package."""

from __future__ import annotations

import csv
import errno
import io
import os
import secrets
from pathlib import Path

__all__ = ["write_atomic", "csv_text"]


def write_atomic(target: str | os.PathLike, data: bytes | str) -> None:
    """Write ``data`` to ``target`` via a temporary sibling file and :func:`os.replace`.

    Readers see the old file or the new one, never a half-written one; on any error the
    temporary file is removed and ``target`` is untouched.  Text is written as UTF-8.
    The folder must exist.
    """
    target = Path(target)
    if isinstance(data, str):
        data = data.encode("utf-8")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = target.with_name(f".{target.name}.{secrets.token_hex(6)}.tmp")
        try:
            fd = os.open(tmp, flags, 0o666)  # the umask applies, as for an ordinary file
        except FileExistsError:
            continue
        break
    else:  # pragma: no cover - 100 collisions of 48 random bits
        raise FileExistsError(errno.EEXIST, "cannot create a temporary file", str(target))
    try:
        try:
            if target.exists():
                os.chmod(tmp, target.stat().st_mode & 0o7777)
        except OSError:
            pass
        with os.fdopen(fd, "wb") as fh:
            fd = -1
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        if fd >= 0:
            os.close(fd)
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def csv_text(rows: list[dict]) -> str:
    """CSV text of ``rows`` (one dict per row, the first row's keys as the header).

    As :class:`csv.DictWriter` writes it (a missing key is an empty cell, a key not in
    the header is an error), with the rows turned into lists directly, which is about
    a third faster for the long rows of a sweep.
    """
    fields = list(rows[0])
    field_set = set(fields)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(fields)
    for row in rows:
        if row.keys() != field_set:
            extra = row.keys() - field_set
            if extra:
                raise ValueError(f"dict contains fields not in fieldnames: {sorted(extra)}")
            writer.writerow([row.get(k, "") for k in fields])
        else:
            writer.writerow([row[k] for k in fields])
    return buf.getvalue()
