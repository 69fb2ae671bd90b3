"""The tail as data: segments, derived arrays, validation and TOML files.

:class:`TailDesign` and :class:`Segment` are frozen dataclasses holding every
parameter in SI units; ``TailDesign.from_toml`` and ``TailDesign.to_toml`` read and
write the human-facing files (mm, g, deg in the key names).

The modules, lowest first (each imports only those before it; the order is explained in
:mod:`serpentail.design.tail`): ``vocabulary`` (fields, units, ranges, thresholds,
messages), ``geometry`` (the Table 1 spring anchors, the cross-field rules), ``segment``,
``paper`` (Table 3), ``toml_text``, ``toml_format``, ``toml_read``, ``toml_write``,
``tail`` (:class:`TailDesign`) and ``files`` (``load_design``, ``dump_design`` and the
file format's documentation).
"""

from .tail import Segment, TailDesign

__all__ = ["Segment", "TailDesign"]
