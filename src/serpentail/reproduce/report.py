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

import math
import os
import shlex
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from .._version import __version__
from ..errors import CommandError
from ..fileio import csv_text
from ..plotting import (
    figure_configurations,
    figure_family,
    figure_tension,
    save_figure,
    side_view,
    step_status,
)
from ..statics.equilibrium import StaticEquilibrium, Tolerances
from ..studies import STUDY_NAMES, paper_study
from ..sweep import SweepResult, write_text_atomic

__all__ = [
    "ReproduceResult",
    "reproduce",
    "FIGURES",
    "FigureSpec",
    "configuration_rows",
    "tension_rows",
    "violations",
]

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


# ---------------------------------------------------------------------- CSV rows
def _edge_columns(edges_mm: np.ndarray | None) -> dict:
    out = {}
    for end, label in enumerate("ab"):
        for axis, name in enumerate("xyz"):
            out[f"disk_edge_{label}_{name}_mm"] = "" if edges_mm is None else edges_mm[end, axis]
    return out


def configuration_rows(study: str, result: SweepResult) -> list[dict]:
    """Plotted points of every step of a sweep: one row per body per configuration.

    Parameters
    ----------
    study : str
        Study name written in every row.
    result : SweepResult

    Returns
    -------
    list of dict
        Keys ``study, parameter, value, unit, configuration, body, index, x_mm, y_mm,
        z_mm`` and the ends of a disk's line ``disk_edge_{a,b}_{x,y,z}_mm`` (empty for
        joint centers).  Bodies run in chain order: ``base_plate`` (index 0),
        ``joint_center`` 1, ``disk`` 1, ...; ``configuration`` is ``kinematic`` (the
        uniform-bend model) or ``static`` (the exact statics).
    """
    rows = []
    for k, eq in enumerate(result.results):
        configs = [("static", eq.q)]
        if result.kinematic_q is not None:
            configs.insert(0, ("kinematic", result.kinematic_q[k]))
        for config, q in configs:
            view = side_view(eq.design, q)
            head = {
                "study": study,
                "parameter": result.parameter_name,
                "value": float(result.values[k]),
                "unit": result.parameter_unit,
                "configuration": config,
            }
            bodies = [("base_plate", 0, view.disk_center_m[0], view.disk_edge_m[0])]
            for i in range(view.joint_center_m.shape[0]):
                bodies.append(("joint_center", i + 1, view.joint_center_m[i], None))
                bodies.append(("disk", i + 1, view.disk_center_m[i + 1], view.disk_edge_m[i + 1]))
            for body, index, point, edges in bodies:
                row = dict(head, body=body, index=index)
                row.update({f"{a}_mm": float(v * 1e3) for a, v in zip("xyz", point, strict=True)})
                row.update(_edge_columns(None if edges is None else edges * 1e3))
                rows.append(row)
    return rows


def _value_column(result: SweepResult) -> str:
    unit = result.parameter_unit
    return f"{result.parameter_name}_{unit}" if unit else result.parameter_name


def tension_rows(
    exact: SweepResult, paper: SweepResult | None, cables: Sequence[str]
) -> list[dict]:
    """Plotted numbers of a tension figure: one row per step, both methods."""
    rows = []
    for k in range(len(exact)):
        row = {_value_column(exact): float(exact.values[k])}
        for name in cables:
            row[f"exact_T_{name}_N"] = float(exact.tension(name)[k])
        row["exact_success"] = bool(exact.success[k])
        row["exact_stable"] = bool(exact.stable[k])
        row["exact_planar"] = bool(exact.planar[k])
        row["exact_max_abs_gamma_deg"] = float(np.max(np.abs(exact.gamma_deg[k])))
        if paper is not None:
            for name in cables:
                row[f"paper_T_{name}_N"] = float(paper.tension(name)[k])
            row["paper_is_equilibrium"] = bool(paper.success[k])
            row["paper_max_abs_gamma_deg"] = float(np.max(np.abs(paper.gamma_deg[k])))
        rows.append(row)
    return rows


# ---------------------------------------------------------------------- figures
@dataclass(frozen=True)
class FigureSpec:
    """One figure of the paper: its file stem, the studies it needs, how to draw it.

    ``build(exact, paper)`` returns the figure and the rows of its CSV; ``needs`` lists
    the studies of which at least one must have been run (all, when ``need_all``).
    """

    stem: str
    number: int
    caption: str
    needs: tuple[str, ...]
    build: Callable[[Mapping, Mapping], tuple]
    need_all: bool = True

    def available(self, exact: Mapping) -> bool:
        present = [n in exact for n in self.needs]
        return all(present) if self.need_all else any(present)


def _configurations(study: str, caption: str):
    def build(exact, paper):
        fig = figure_configurations(exact[study], caption)
        return fig, configuration_rows(study, exact[study])

    return build


def _tensions(study: str, cables: tuple[str, ...], caption: str):
    def build(exact, paper):
        fig = figure_tension(exact[study], paper.get(study), cables=cables, title=caption)
        return fig, tension_rows(exact[study], paper.get(study), cables)

    return build


def _family(studies: tuple[str, ...], titles: tuple[str, ...], caption: str):
    def build(exact, paper):
        present = [(n, t) for n, t in zip(studies, titles, strict=True) if n in exact]
        fig = figure_family(
            [exact[n] for n, _ in present], [t for _, t in present], suptitle=caption
        )
        rows = [row for n, _ in present for row in configuration_rows(n, exact[n])]
        return fig, rows

    return build


_CAPTIONS = {
    3: "Fig. 3: parallel bending, kinematic (dashed) and static (solid) configurations",
    4: "Fig. 4: cable 1-1 tension for parallel bending",
    5: "Fig. 5: antagonistic bending, kinematic (dashed) and static (solid) configurations",
    6: "Fig. 6: segment-2 cable tensions for antagonistic bending",
    7: "Fig. 7: zero-displacement configurations for varied spring stiffness",
    8: "Fig. 8: zero-displacement configurations for added mass",
}

#: The paper's figures of Section 5, in order.
FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig3_parallel_configurations",
        3,
        _CAPTIONS[3],
        ("parallel",),
        _configurations("parallel", _CAPTIONS[3]),
    ),
    FigureSpec(
        "fig4_parallel_tension_1-1",
        4,
        _CAPTIONS[4],
        ("parallel",),
        _tensions("parallel", ("1-1",), _CAPTIONS[4]),
    ),
    FigureSpec(
        "fig5_antagonistic_configurations",
        5,
        _CAPTIONS[5],
        ("antagonistic",),
        _configurations("antagonistic", _CAPTIONS[5]),
    ),
    FigureSpec(
        "fig6_antagonistic_segment2_tensions",
        6,
        _CAPTIONS[6],
        ("antagonistic",),
        _tensions("antagonistic", ("2-1", "2-2", "2-3"), _CAPTIONS[6]),
    ),
    FigureSpec(
        "fig7_stiffness",
        7,
        _CAPTIONS[7],
        ("stiffness-1", "stiffness-2"),
        _family(
            ("stiffness-1", "stiffness-2"),
            ("(a) segment-1 springs, 4500-16500 N/m", "(b) segment-2 springs, 1000-7000 N/m"),
            _CAPTIONS[7],
        ),
        need_all=False,
    ),
    FigureSpec(
        "fig8_mass",
        8,
        _CAPTIONS[8],
        ("mass-distributed", "mass-tip"),
        _family(
            ("mass-distributed", "mass-tip"),
            ("(a) 0-20 g added to every disk", "(b) 0-100 g added at the tip"),
            _CAPTIONS[8],
        ),
        need_all=False,
    ),
)


# ---------------------------------------------------------------------- physics text
def violations(eq: StaticEquilibrium, tolerances: Tolerances | None = None) -> str:
    """Which physical conditions a result breaks, in words (``""`` when none).

    Names the cable or the joint: a tensioned cable that is not at its commanded length,
    a slack cable stretched past it, a stop that would have to pull, unbalanced joint
    moments, a joint past its stop, and an unstable equilibrium.
    """
    tol = tolerances or Tolerances()
    d = eq.design
    parts = []
    if eq.message.startswith("root solve did not converge"):
        parts.append("the root solve did not converge")
    excess = eq.cable_lengths_m - eq.commanded_lengths_m
    for c, name in enumerate(d.cable_names):
        t, dl_mm = eq.tensions_N[c], excess[c] * 1e3
        if t > tol.multiplier and abs(excess[c]) > tol.length_m:
            where = f"{-dl_mm:.3g} mm slack" if dl_mm < 0 else f"{dl_mm:.3g} mm too long"
            parts.append(f"T_{name} = {t:.3g} N on a cable {where}")
        elif t <= tol.multiplier and excess[c] > tol.length_m:
            parts.append(f"cable {name} stretched {dl_mm:.3g} mm past its command")
    for m, joint in enumerate(d.joint_names):
        if eq.stop_sign[m] and eq.stop_reactions_Nm[m] < -tol.multiplier:
            parts.append(
                f"the {joint} stop would have to pull ({-eq.stop_reactions_Nm[m]:.3f} N m)"
            )
    r = eq.residuals
    if r.equilibrium_Nm > tol.equilibrium_Nm and not parts:
        parts.append(f"joint moments unbalanced by {r.equilibrium_Nm:.2g} N m")
    if r.limit_violation_rad > tol.limit_rad:
        parts.append(f"a joint {math.degrees(r.limit_violation_rad):.2g}° past its stop")
    if not eq.stable:
        parts.append(f"unstable (margin {eq.stability_margin:.2g} N m/rad²)")
    if not parts and not eq.success:
        parts.append(eq.message.rsplit(": ", 1)[-1])
    return "; ".join(parts)


def _md(text: str) -> str:
    """A table cell: no newlines, pipes escaped."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _table(header: Sequence[str], rows: Sequence[Sequence]) -> list[str]:
    lines = ["| " + " | ".join(_md(h) for h in header) + " |"]
    lines.append("|" + "|".join("---" for _ in header) + "|")
    lines += ["| " + " | ".join(_md(c) for c in row) + " |" for row in rows]
    return lines


_PARAMETER_TEXT = {
    "beta_kinematic": "kinematic β (every joint)",
    "beta_1_3_kinematic": "kinematic β₁₋₃ (β₄₋₆ = −β₁₋₃)",
    "k_segment_1": "segment-1 spring stiffness",
    "k_segment_2": "segment-2 spring stiffness",
    "added_mass_per_disk": "mass added to every disk",
    "added_tip_mass": "mass added to the tip disk",
}


def _parameter_text(result: SweepResult, value: float | None = None) -> str:
    """``"name [unit]"`` for a table header, or ``"name = value unit"`` inline."""
    name = _PARAMETER_TEXT.get(result.parameter_name, result.parameter_name.replace("_", " "))
    unit = result.parameter_unit
    if value is None:
        return f"{name} [{unit}]" if unit else name
    return f"{name} = {value:g} {unit}".rstrip()


# ---------------------------------------------------------------------- report
def _claims(exact: Mapping, paper: Mapping) -> tuple[tuple, str]:
    """The claims of Sec. 5, or ``()`` and why they are missing."""
    from .claims import section5_claims

    missing = [n for n in STUDY_NAMES if n not in exact]
    try:
        return tuple(section5_claims(exact, paper or None)), ""
    except KeyError:
        if not missing:
            raise
        return (), f"the claims need every study; this run left out {', '.join(missing)}"


def _claims_section(claims: tuple, note: str) -> list[str]:
    lines = ["## Claims of Section 5", ""]
    if not claims:
        return lines + [f"Not evaluated: {note}.", ""]
    lines += [
        "Each claim as the paper states it, the paper's printed value, ours from this run,",
        "and the physical reason for the verdict.",
        "",
    ]
    rows = [(c.where, c.claim, c.paper, c.ours, f"**{c.verdict}**", c.reason) for c in claims]
    lines += _table(("where", "claim", "paper", "ours", "verdict", "physical reason"), rows)
    return lines + [""]


def _comparison_section(exact: Mapping, paper: Mapping, titles: Mapping) -> list[str]:
    lines = ["## Exact statics vs the paper's procedure (Sec. 4.2)", ""]
    if not paper:
        return lines + ["Not run (method comparison switched off).", ""]
    lines += [
        "The paper's procedure enforces two cable lengths per segment and fixes a joint",
        "that reaches its stop for good.  Its solution is checked like any other: a",
        "physical equilibrium needs every tensioned cable at its commanded length, no",
        "cable stretched past it, and no stop that pulls.  Δq is the largest difference",
        "of any joint angle between the two solutions.",
        "",
        "**Why they differ.**  In the paper's procedure two things are chosen",
        "independently: the pair of cables whose lengths are enforced, and (through",
        "φ_j) the pair of cables that carry tension.  Under gravity the exact",
        "equilibrium of a segment usually has a single taut cable (1-1 at the",
        "baseline; 1-2 and 1-3 are slack by several mm).  No choice of two enforced",
        "lengths represents that: the second enforced cable is pulled to its length,",
        "which twists the tail out of plane, and the root solve then balances the",
        "joints with tension on a cable whose length is not enforced and whose path is",
        "shorter than its command, i.e. a slack cable that pulls.  A segment with no",
        "taut cable at all (segment 2 at antagonistic 15-20°) cannot be represented",
        "either, and a joint fixed by DOF reduction is never released even when its",
        "stop would have to pull.  When the enforced pairs are the cables that are in",
        "fact taut, the two methods agree to 1e-8 rad and 1e-7 N",
        "(`tests/test_paper_method.py`).",
        "",
    ]
    for name, ex in exact.items():
        pa = paper.get(name)
        if pa is None:
            continue
        cable = ex.results[0].design.cable_names[0]
        lines += [f"### {name}: {titles[name]}", ""]
        rows = []
        for k in range(len(ex)):
            dq = np.degrees(np.max(np.abs(ex.results[k].q - pa.results[k].q)))
            ok = bool(pa.success[k])
            rows.append(
                (
                    f"{ex.values[k]:g}",
                    f"{ex.tension(cable)[k]:.3f}",
                    f"{pa.tension(cable)[k]:.3f}",
                    f"{dq:.2f}",
                    f"{np.max(np.abs(pa.gamma_deg[k])):.2f}",
                    "yes" if ok else "no",
                    violations(pa.results[k]) if not ok else "",
                )
            )
        header = (
            _parameter_text(ex),
            f"T_{cable} exact [N]",
            f"T_{cable} paper [N]",
            "max |Δq| [deg]",
            "paper max |γ| [deg]",
            "paper: physical equilibrium?",
            "why not",
        )
        lines += _table(header, rows) + [""]
    return lines


def _stability_section(exact: Mapping, paper: Mapping) -> list[str]:
    lines = ["## Stability", ""]
    marked = []
    for name, ex in exact.items():
        for k in range(len(ex)):
            status = step_status(ex, k)
            if status is None:
                continue
            eq = ex.results[k]
            margin = eq.stability_margin
            margin_text = "no free direction" if not np.isfinite(margin) else f"{margin:.3g}"
            state = "stable" if eq.stable else "UNSTABLE"
            marked.append(
                f"- **{name}**, {_parameter_text(ex, ex.values[k])}: {status[0]}; "
                f"{state} (reduced-Hessian margin {margin_text} N m/rad²), "
                f"energy {eq.energy_J:.5f} J" + ("" if eq.success else f"; {violations(eq)}")
            )
    n_steps = sum(len(r) for r in exact.values())
    if marked:
        lines += [
            "Exact-method steps that are unstable, non-planar or failed (also marked in the "
            f"figures); the other {n_steps - len(marked)} of {n_steps} steps are verified, "
            "stable, planar equilibria.",
            "",
            *marked,
        ]
    else:
        lines.append(f"All {n_steps} exact-method steps are verified, stable, planar equilibria.")
    if paper:
        n_p = sum(len(r) for r in paper.values())
        ok = sum(int(r.success.sum()) for r in paper.values())
        planar = sum(int(r.planar.sum()) for r in paper.values())
        lines += [
            "",
            f"The paper's procedure: {ok} of {n_p} solutions are physical equilibria; "
            f"{planar} of {n_p} are planar.",
        ]
    return lines + [""]


def _command(out_dir, studies: Sequence[str], method_comparison: bool) -> str:
    words = ["serpentail", "reproduce", "--out", str(out_dir)]
    if tuple(studies) != STUDY_NAMES:
        for s in studies:
            words += ["--study", s]
    if not method_comparison:
        words.append("--no-paper-method")
    return shlex.join(words)


def _figures_section(written: list[tuple[FigureSpec, list[Path]]], csvs: dict) -> list[str]:
    lines = ["## Figures", ""]
    for spec, paths in written:
        png, svg, data = (p.name for p in paths)
        studies = [s for s in spec.needs if s in csvs]
        per_step = ", ".join(f"[{csvs[s][0]}]({csvs[s][0]})" for s in studies)
        paper_csv = ", ".join(f"[{csvs[s][1]}]({csvs[s][1]})" for s in studies if csvs[s][1])
        lines += [
            f"### {spec.caption}",
            "",
            f"![{spec.caption}]({png})",
            "",
            f"Vector: [{svg}]({svg}).  Plotted numbers: [{data}]({data}).  Per step "
            f"(angles, tensions, checks): {per_step}"
            + (f"; paper procedure: {paper_csv}." if paper_csv else "."),
            "",
        ]
    return lines


def _report(
    command: str,
    written: list,
    csvs: dict,
    exact: Mapping,
    paper: Mapping,
    claims: tuple,
    note: str,
    titles: Mapping,
) -> str:
    design = next(iter(exact.values())).results[0].design
    lines = [
        "# Reproduction of Rone & Ben-Tzvi, *Static Modeling of a Multi-Segment Serpentine "
        "Robotic Tail*, Section 5",
        "",
        f"Produced by `{command}` with serpentail {__version__}, for the tail "
        f'"{design.name}".  Every number below was computed in that run, except the '
        "paper's printed values in the claims table.",
        "",
        "*Exact statics*: unilateral cables (taut or slack by complementarity), one-way "
        "joint stops and a stability check (see `docs/model.md`).  *Paper procedure*: the "
        "square root solve of Sec. 4.2 with DOF reduction.",
        "",
    ]
    lines += _figures_section(written, csvs)
    lines += _claims_section(claims, note)
    lines += _comparison_section(exact, paper, titles)
    lines += _stability_section(exact, paper)
    return "\n".join(lines).rstrip() + "\n"


# ---------------------------------------------------------------------- driver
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
    claims, note = _claims(exact, paper)
    command = _command(out_dir, names, method_comparison)
    report = out / "report.md"
    text = _report(command, written, csvs, exact, paper, claims, note, titles)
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
