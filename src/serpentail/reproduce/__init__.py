"""Section 5 of the paper, reproduced: figures, CSVs, the claims and their report.

:func:`reproduce` runs every study of the paper's Section 5 with the exact statics and
with the paper's own procedure, and writes the figures, the data behind them and
``report.md``.  The modules, by concern: :mod:`~serpentail.reproduce.run` (the driver),
:mod:`~serpentail.reproduce.figures` (which figures, drawn how),
:mod:`~serpentail.reproduce.csvs` (the numbers behind them),
:mod:`~serpentail.reproduce.report` (the markdown) and
:mod:`~serpentail.reproduce.claims` (the claims of Sec. 5, checked).
"""

from .csvs import configuration_rows, tension_rows
from .figures import FIGURES, FigureSpec
from .report import violations
from .run import ReproduceResult, reproduce

__all__ = [
    "FIGURES",
    "FigureSpec",
    "ReproduceResult",
    "configuration_rows",
    "reproduce",
    "tension_rows",
    "violations",
]
