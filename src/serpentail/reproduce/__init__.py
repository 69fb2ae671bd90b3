"""Section 5 of the paper, reproduced: figures, CSVs, the claims and their report.

:func:`reproduce` runs every study of the paper's Section 5 with the exact statics and
with the paper's own procedure, and writes the figures, the data behind them and
``report.md``.
"""

from .report import (
    FIGURES,
    FigureSpec,
    ReproduceResult,
    configuration_rows,
    reproduce,
    tension_rows,
    violations,
)

__all__ = [
    "FIGURES",
    "FigureSpec",
    "ReproduceResult",
    "configuration_rows",
    "reproduce",
    "tension_rows",
    "violations",
]
