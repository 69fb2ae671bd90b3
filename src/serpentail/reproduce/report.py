"""The markdown of ``report.md``: figures, the claims of Sec. 5, the method comparison.

Every function here formats results that :func:`serpentail.reproduce.reproduce` has
computed; nothing is solved.  :func:`violations` says in words which physical condition
a result breaks.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._version import __version__
from ..plotting import step_status
from ..statics.equilibrium import StaticEquilibrium, Tolerances
from ..studies import STUDY_NAMES
from .claims import section5_claims
from .figures import FigureSpec

if TYPE_CHECKING:
    from ..sweep import SweepResult

__all__ = ["command_line", "evaluate_claims", "report_markdown", "violations"]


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
    """Format a table cell: no newlines, pipes escaped."""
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
def evaluate_claims(exact: Mapping, paper: Mapping) -> tuple[tuple, str]:
    """Evaluate the claims of Sec. 5, or give ``()`` and why they are missing.

    Parameters
    ----------
    exact, paper : Mapping[str, SweepResult]
        The sweeps of each study by the exact statics and by the paper's procedure
        (``paper`` empty without the method comparison).

    Returns
    -------
    (tuple of Claim, str)
        The claims of :func:`~serpentail.reproduce.claims.section5_claims` and ``""``,
        or ``()`` and the reason when a study was left out.
    """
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


def command_line(out_dir, studies: Sequence[str], method_comparison: bool) -> str:
    """Write out the ``serpentail reproduce`` command that makes this run (shell-quoted).

    Parameters
    ----------
    out_dir : path-like
    studies : sequence of str
        The studies run, in the paper's order (``--study`` is left out for all of them).
    method_comparison : bool

    Returns
    -------
    str
    """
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


def report_markdown(
    command: str,
    written: list,
    csvs: dict,
    exact: Mapping,
    paper: Mapping,
    claims: tuple,
    note: str,
    titles: Mapping,
) -> str:
    """Write the text of ``report.md``.

    Parameters
    ----------
    command : str
        The command line of the run (:func:`command_line`).
    written : list of (FigureSpec, list of Path)
        Each figure drawn and its PNG, SVG and CSV files.
    csvs : dict
        Per study, the names of its exact and paper-procedure (or None) CSV files.
    exact, paper : Mapping[str, SweepResult]
        The sweeps of each study by both methods (``paper`` empty when not compared).
    claims : tuple of Claim
    note : str
        Why ``claims`` is empty, if it is.
    titles : Mapping[str, str]
        The title of each study.

    Returns
    -------
    str
        Markdown, ending in one newline.
    """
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
