"""Reproduce the paper's Section 5: every figure, every plotted number, and a report.

:func:`reproduce` solves each study of :mod:`serpentail.studies` twice, with the exact
statics and with the paper's own procedure (Sec. 4.2), and writes into one folder:

==========================================  =============================================
file                                        content
==========================================  =============================================
``fig3_parallel_configurations.{png,svg}``  Fig. 3: parallel bending, kinematic vs static
``fig4_parallel_tension_1-1.{png,svg}``     Fig. 4: T_1-1, exact and paper procedure
``fig5_antagonistic_configurations.*``      Fig. 5: antagonistic bending
``fig6_antagonistic_segment2_tensions.*``   Fig. 6: T_2-1, T_2-2, T_2-3
``fig7_stiffness.*``                        Fig. 7: segment-1 and segment-2 stiffness
``fig8_mass.*``                             Fig. 8: mass on every disk, mass at the tip
``<figure>.csv``                            every number the figure plots
``<study>_exact.csv``, ``<study>_paper.csv``  per step: angles, tensions, checks
``report.md``                               figures, claims of Sec. 5, method comparison
==========================================  =============================================

Configuration CSVs have one row per body (base plate, joint center i, disk i, in chain
order) per configuration (``kinematic`` or ``static``) per step, with the coordinates in
mm of the point and of the two ends of the line that stands for a disk.  Every file is
written atomically, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..errors import CommandError
from ..fileio import csv_text
from ..plotting import save_figure
from ..studies import STUDY_NAMES, paper_study
from ..sweep import SweepResult, write_text_atomic
from .figures import FIGURES
from .report import command_line, evaluate_claims, report_markdown

__all__ = ["PNG_DPI", "ReproduceResult", "reproduce"]

#: Resolution of the PNG figures [dots per inch].
PNG_DPI = 150


@dataclass(frozen=True)
class ReproduceResult:
    """What :func:`reproduce` wrote and computed.

    Attributes
    ----------
    out_dir : Path
    report : Path
        ``out_dir / "report.md"``.
    files : tuple of Path
        Every file written, the report last.
    exact, paper : Mapping[str, SweepResult]
        Each study's sweep by the exact statics and by the paper's procedure (Sec. 4.2;
        empty without ``method_comparison``), keyed by study name.
    claims : tuple
        The ``Claim`` objects of :func:`serpentail.reproduce.claims.section5_claims` shown in
        the report (empty when they could not be evaluated).
    seconds : float
        Wall time of the whole run [s].
    """

    out_dir: Path
    report: Path
    files: tuple[Path, ...]
    exact: Mapping[str, SweepResult] = field(repr=False)
    paper: Mapping[str, SweepResult] = field(repr=False)
    claims: tuple = field(default=(), repr=False)
    seconds: float = 0.0

    @property
    def all_exact_succeeded(self) -> bool:
        """Every step of every study has a verified (and stable) exact equilibrium."""
        return all(bool(r.success.all()) for r in self.exact.values())

    def failed_steps(self) -> list[tuple[str, float]]:
        """(study, value) of every exact step without a verified equilibrium."""
        return [
            (name, float(r.values[k]))
            for name, r in self.exact.items()
            for k in np.flatnonzero(~r.success)
        ]


def _study_list(studies: Sequence[str] | str) -> list[str]:
    names = [studies] if isinstance(studies, str) else list(studies)
    unknown = [n for n in names if n not in STUDY_NAMES]
    if unknown:
        raise CommandError(f"study {unknown[0]!r}: must be one of {', '.join(STUDY_NAMES)}")
    if not names:
        raise CommandError("studies: need at least one study")
    return [n for n in STUDY_NAMES if n in names]  # paper order, no duplicates


def reproduce(
    out_dir: str | os.PathLike = "results/paper",
    *,
    studies: Sequence[str] = STUDY_NAMES,
    method_comparison: bool = True,
) -> ReproduceResult:
    """Solve the paper's Section 5 studies and write figures, CSVs and ``report.md``.

    Parameters
    ----------
    out_dir : path-like
        Folder to write into (created if needed); e.g. ``docs/figures`` for the files
        that the README shows.
    studies : sequence of str
        Names from :data:`serpentail.studies.STUDY_NAMES` (default: all).  A figure is
        drawn when its studies were run (Fig. 7 and 8 with whichever panels are there).
    method_comparison : bool
        Also solve every study by the paper's procedure (Sec. 4.2): the dashed series of
        the tension figures and the comparison tables of the report.

    Returns
    -------
    ReproduceResult

    Raises
    ------
    CommandError
        An unknown study name.
    """
    t0 = time.perf_counter()
    names = _study_list(studies)
    out = Path(out_dir)
    built = {n: paper_study(n) for n in names}
    exact = {n: s.run("exact") for n, s in built.items()}
    paper = {n: s.run("paper") for n, s in built.items()} if method_comparison else {}
    titles = {n: s.title for n, s in built.items()}
    files: list[Path] = []
    csvs: dict[str, tuple[str, str | None]] = {}
    for n in names:
        exact[n].to_csv(out / f"{n}_exact.csv")
        files.append(out / f"{n}_exact.csv")
        paper_name = None
        if n in paper:
            paper_name = f"{n}_paper.csv"
            paper[n].to_csv(out / paper_name)
            files.append(out / paper_name)
        csvs[n] = (f"{n}_exact.csv", paper_name)
    written = []
    for spec in FIGURES:
        if not spec.available(exact):
            continue
        fig, rows = spec.build(exact, paper)
        paths = save_figure(fig, out / spec.stem, formats=("png", "svg"), dpi=PNG_DPI)
        data = out / f"{spec.stem}.csv"
        write_text_atomic(data, csv_text(rows))
        paths.append(data)
        written.append((spec, paths))
        files += paths
    claims, note = evaluate_claims(exact, paper)
    command = command_line(out_dir, names, method_comparison)
    report = out / "report.md"
    text = report_markdown(command, written, csvs, exact, paper, claims, note, titles)
    write_text_atomic(report, text)
    files.append(report)
    return ReproduceResult(
        out_dir=out,
        report=report,
        files=tuple(files),
        exact=MappingProxyType(exact),
        paper=MappingProxyType(paper),
        claims=claims,
        seconds=time.perf_counter() - t0,
    )
