"""The tail as data: segments, derived arrays, validation and TOML files.

:class:`TailDesign` and :class:`Segment` are frozen dataclasses holding every
parameter in SI units; ``TailDesign.from_toml`` and ``TailDesign.to_toml`` read and
write the human-facing files (mm, g, deg in the key names).
"""

from .tail import Segment, TailDesign

__all__ = ["Segment", "TailDesign"]
