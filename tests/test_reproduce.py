"""``reproduce``: the paper's Section 5 figures, CSVs and report, read back from disk.

Numbers are checked from the written CSV files (parsed with :mod:`csv`), against the
values the paper prints; nothing computed by serpentail is typed in here.
"""

from __future__ import annotations

import csv
import dataclasses
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from serpentail import CommandError, TailDesign
from serpentail.cli.app import main
from serpentail.reproduce import FIGURES, reproduce
from serpentail.studies import STUDY_NAMES, paper_study

FIGURE_STEMS = (
    "fig3_parallel_configurations",
    "fig4_parallel_tension_1-1",
    "fig5_antagonistic_configurations",
    "fig6_antagonistic_segment2_tensions",
    "fig7_stiffness",
    "fig8_mass",
)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_csv(path: Path) -> list[dict]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def column(rows: list[dict], name: str) -> np.ndarray:
    return np.array([float(r[name]) for r in rows])


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """One full run into a temporary folder (every study, both methods)."""
    out = tmp_path_factory.mktemp("paper")
    return reproduce(out), out


# ---------------------------------------------------------------------- files
def test_every_figure_has_png_svg_and_csv(full):
    res, out = full
    assert {spec.stem for spec in FIGURES} == set(FIGURE_STEMS)
    for stem in FIGURE_STEMS:
        png, svg, data = (out / f"{stem}.{ext}" for ext in ("png", "svg", "csv"))
        assert png.stat().st_size > 10_000, png
        assert png.read_bytes()[:8] == PNG_SIGNATURE
        assert ET.parse(svg).getroot().tag.endswith("svg")
        assert len(read_csv(data)) > 0
        assert {png, svg, data} <= set(res.files)


def test_result_lists_every_file_and_no_temporaries(full):
    res, out = full
    assert res.report == out / "report.md" and res.files[-1] == res.report
    assert all(p.is_file() and p.stat().st_size > 0 for p in res.files)
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in res.files)
    assert res.all_exact_succeeded and res.failed_steps() == []
    assert set(res.exact) == set(res.paper) == set(STUDY_NAMES)


def test_per_step_csvs_for_both_methods(full):
    _, out = full
    for name in STUDY_NAMES:
        n_steps = len(paper_study(name).values)
        for method in ("exact", "paper"):
            rows = read_csv(out / f"{name}_{method}.csv")
            assert len(rows) == n_steps
            assert {r["method"] for r in rows} == {method}
            assert "T_1-1_N" in rows[0] and "beta_6_deg" in rows[0]


# ---------------------------------------------------------------------- the paper's numbers
def test_baseline_tensions_from_csv(full):
    """Sec. 5.1: T_1-1 = 14.36 N, T_2-2 = T_2-3 = 1.89 N (printed to 2 decimals)."""
    _, out = full
    rows = read_csv(out / "parallel_exact.csv")
    base = next(r for r in rows if float(r["beta_kinematic_deg"]) == 0.0)
    assert float(base["T_1-1_N"]) == pytest.approx(14.36, abs=0.01)
    assert float(base["T_2-2_N"]) == pytest.approx(1.89, abs=0.005)
    assert float(base["T_2-3_N"]) == pytest.approx(1.89, abs=0.005)
    assert base["success"] == "True" and base["stable"] == "True"


def test_fig4_trend_from_csv(full):
    """Fig. 4: T_1-1 rises up to kinematic beta = 15 deg, then falls to 30 deg."""
    _, out = full
    rows = read_csv(out / "fig4_parallel_tension_1-1.csv")
    beta = column(rows, "beta_kinematic_deg")
    t11 = column(rows, "exact_T_1-1_N")
    np.testing.assert_array_equal(beta, np.arange(0.0, 31.0, 5.0))
    rising, falling = beta <= 15.0, beta >= 15.0
    assert np.all(np.diff(t11[rising]) > 0)
    assert np.all(np.diff(t11[falling]) < 0)
    assert beta[np.argmax(t11)] == 15.0
    assert "paper_T_1-1_N" in rows[0] and "paper_is_equilibrium" in rows[0]


def test_fig6_segment2_cables_go_slack_between_10_and_15_deg(full):
    """Fig. 6: cables 2-2 and 2-3 drop to zero between 10 and 15 deg."""
    _, out = full
    rows = read_csv(out / "fig6_antagonistic_segment2_tensions.csv")
    beta = column(rows, "beta_1_3_kinematic_deg")
    t22, t23 = column(rows, "exact_T_2-2_N"), column(rows, "exact_T_2-3_N")
    assert t22[beta == 0.0][0] == pytest.approx(1.89, abs=0.005)
    assert t22[beta == 10.0][0] > 0 and t23[beta == 10.0][0] > 0
    assert t22[beta == 15.0][0] == 0.0 and t23[beta == 15.0][0] == 0.0


def test_tension_csv_matches_per_step_csv(full):
    _, out = full
    fig = read_csv(out / "fig6_antagonistic_segment2_tensions.csv")
    for method in ("exact", "paper"):
        steps = read_csv(out / f"antagonistic_{method}.csv")
        for name in ("2-1", "2-2", "2-3"):
            np.testing.assert_array_equal(
                column(fig, f"{method}_T_{name}_N"), column(steps, f"T_{name}_N")
            )


# ---------------------------------------------------------------------- configurations
def test_configuration_csv_geometry(full):
    """One row per body and configuration; the straight kinematic tail is analytic."""
    _, out = full
    design = TailDesign.paper()
    n = design.n_subsegments
    rows = read_csv(out / "fig3_parallel_configurations.csv")
    n_steps = len(paper_study("parallel").values)
    assert len(rows) == n_steps * 2 * (2 * n + 1)
    straight = [r for r in rows if r["configuration"] == "kinematic" and float(r["value"]) == 0]
    assert [r["body"] for r in straight[:3]] == ["base_plate", "joint_center", "disk"]
    z = column(straight, "z_mm")
    pitch_mm = (design.disk_to_joint_m + design.joint_to_disk_m) * 1e3
    half = np.arange(2 * n + 1) * pitch_mm / 2  # base, joint 1, disk 1, ...
    np.testing.assert_allclose(z, half, atol=1e-9)
    np.testing.assert_allclose(column(straight, "x_mm"), 0.0, atol=1e-9)
    disks = [r for r in straight if r["body"] != "joint_center"]
    span = column(disks, "disk_edge_a_x_mm") - column(disks, "disk_edge_b_x_mm")
    np.testing.assert_allclose(np.abs(span), 2 * design.hole_radius_m * 1e3, atol=1e-9)


def test_configuration_csv_tip_matches_step_csv(full):
    """The plotted static tip is the tip that the per-step CSV reports."""
    _, out = full
    for stem, study in (
        ("fig3_parallel_configurations", "parallel"),
        ("fig5_antagonistic_configurations", "antagonistic"),
        ("fig8_mass", "mass-tip"),
    ):
        rows = read_csv(out / f"{stem}.csv")
        steps = read_csv(out / f"{study}_exact.csv")
        n = TailDesign.paper().n_subsegments
        tips = [
            r
            for r in rows
            if r["study"] == study
            and r["configuration"] == "static"
            and r["body"] == "disk"
            and int(r["index"]) == n
        ]
        for axis in "xyz":
            np.testing.assert_allclose(
                column(tips, f"{axis}_mm"), column(steps, f"tip_{axis}_mm"), atol=1e-9
            )


def test_family_csvs_hold_both_panels(full):
    _, out = full
    for stem, studies in (
        ("fig7_stiffness", {"stiffness-1", "stiffness-2"}),
        ("fig8_mass", {"mass-distributed", "mass-tip"}),
    ):
        assert {r["study"] for r in read_csv(out / f"{stem}.csv")} == studies


# ---------------------------------------------------------------------- report
def test_report_embeds_every_figure_and_the_tables(full):
    res, out = full
    text = res.report.read_text(encoding="utf-8")
    for stem in FIGURE_STEMS:
        assert re.search(rf"!\[[^\]]*\]\({re.escape(stem)}\.png\)", text), stem
    assert f"serpentail reproduce --out {out}" in text
    import serpentail

    assert serpentail.__version__ in text
    assert "| claim | paper | ours | verdict | physical reason |" in text
    assert "## Exact statics vs the paper's procedure (Sec. 4.2)" in text
    assert "## Stability" in text
    for name in STUDY_NAMES:
        assert f"### {name}:" in text


def test_report_claims_table_has_one_row_per_claim(full):
    res, _ = full
    assert len(res.claims) > 0
    text = res.report.read_text(encoding="utf-8")
    lines = text.splitlines()
    start = lines.index("| where | claim | paper | ours | verdict | physical reason |")
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append(line)
    assert len(rows) == len(res.claims)
    for row, claim in zip(rows, res.claims, strict=True):
        assert claim.verdict in ("holds", "differs")
        assert f"**{claim.verdict}**" in row


def test_report_stability_lists_every_marked_step(full):
    res, _ = full
    text = res.report.read_text(encoding="utf-8")
    section = text.split("## Stability", 1)[1]
    for name, r in res.exact.items():
        for k in np.flatnonzero(~(r.stable & r.planar & r.success)):
            assert f"**{name}**" in section and f"= {r.values[k]:g}" in section


def test_report_baseline_tension_matches_csv(full):
    """The comparison table quotes the exact T_1-1 of the CSV, to 3 decimals."""
    res, out = full
    base = read_csv(out / "parallel_exact.csv")[0]
    assert f"| 0 | {float(base['T_1-1_N']):.3f} |" in res.report.read_text(encoding="utf-8")


# ---------------------------------------------------------------------- options
def test_reduced_run_without_paper_method(tmp_path):
    res = reproduce(tmp_path / "p", studies=["parallel"], method_comparison=False)
    names = {p.name for p in res.files}
    assert "fig3_parallel_configurations.png" in names
    assert "fig4_parallel_tension_1-1.svg" in names
    assert not any(n.startswith(("fig5", "fig6", "fig7", "fig8")) for n in names)
    assert "parallel_paper.csv" not in names and res.paper == {}
    text = res.report.read_text(encoding="utf-8")
    assert "--study parallel" in text and "--no-paper-method" in text
    assert "Not run" in text
    assert "paper_T_1-1_N" not in read_csv(tmp_path / "p" / "fig4_parallel_tension_1-1.csv")[0]


def test_family_figure_with_one_panel(tmp_path):
    res = reproduce(tmp_path, studies=["mass-tip"], method_comparison=False)
    assert (tmp_path / "fig8_mass.png").stat().st_size > 0
    assert {r["study"] for r in read_csv(tmp_path / "fig8_mass.csv")} == {"mass-tip"}
    assert res.all_exact_succeeded


def test_unknown_study_is_a_command_error(tmp_path):
    with pytest.raises(CommandError, match="nope"):
        reproduce(tmp_path, studies=["parallel", "nope"])
    assert not any(tmp_path.iterdir())


# ---------------------------------------------------------------------- command line
def test_cli_reproduce(tmp_path, capsys):
    out = tmp_path / "cli"
    code = main(["reproduce", "--out", str(out), "--study", "parallel", "--no-paper-method"])
    assert code == 0
    printed = capsys.readouterr().out
    assert f"report: {out / 'report.md'}" in printed
    assert (out / "fig4_parallel_tension_1-1.png").stat().st_size > 0
    assert str(out / "fig4_parallel_tension_1-1.png") in printed


def test_cli_reproduce_bad_study(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--study", "bogus"]) == 2
    assert "bogus" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_cli_reproduce_exit_3_when_an_exact_step_fails(tmp_path, capsys, monkeypatch):
    """Everything is written, but a failed exact step gives exit 3 and one stderr line."""
    import serpentail.reproduce.run as rep

    real = rep.reproduce

    def with_a_failure(*args, **kwargs):
        res = real(*args, **kwargs)
        sweep = res.exact["parallel"]
        broken = list(sweep.results)
        broken[2] = dataclasses.replace(broken[2], success=False, message="forced failure")
        exact = dict(res.exact, parallel=dataclasses.replace(sweep, results=tuple(broken)))
        return dataclasses.replace(res, exact=exact)

    monkeypatch.setattr(rep, "reproduce", with_a_failure)
    out = tmp_path / "fail"
    code = main(["reproduce", "--out", str(out), "--study", "parallel", "--no-paper-method"])
    assert code == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "parallel 10" in err[0]
    assert (out / "report.md").is_file()


# ---------------------------------------------------------------------- plotting helpers
def test_panel_titles_per_sweep():
    """One angle when every segment has it (Fig. 3), one per segment otherwise (Fig. 5)."""
    from serpentail.plotting import step_label

    par, ant = paper_study("parallel").run(), paper_study("antagonistic").run()
    assert step_label(par, 0) == r"$\beta$ = 0°"
    assert step_label(par, 2) == r"$\beta$ = 10°"
    assert step_label(ant, 0) == r"$\beta_{1-3}$ = 0°, $\beta_{4-6}$ = 0°"
    assert step_label(ant, 2) == r"$\beta_{1-3}$ = 10°, $\beta_{4-6}$ = −10°"
    assert step_label(paper_study("mass-tip").run(), 1) == "25 g"


def test_step_status_marks_non_planar_steps():
    from serpentail.plotting import step_status

    ant = paper_study("antagonistic").run()
    for k in range(len(ant)):
        status = step_status(ant, k)
        if ant.planar[k] and ant.stable[k] and ant.success[k]:
            assert status is None
        else:
            assert status is not None and status[1] in ("warning", "error")
            if not ant.planar[k]:
                assert "non-planar" in status[0]


def test_draw_side_view_styles_and_save(tmp_path):
    from matplotlib.figure import Figure

    from serpentail.plotting import draw_side_view, save_figure

    design = TailDesign.paper()
    fig = Figure()
    ax = fig.subplots()
    q = np.zeros(design.n_joints)
    kin = draw_side_view(ax, design, q, style="kinematic", label="kinematic")
    static = draw_side_view(ax, design, q, linestyle=":", show_base=False)
    assert len(kin) == len(static) + 2  # the base plate and its block
    assert kin[2].get_linestyle() == "--" and static[0].get_linestyle() == ":"
    assert kin[2].get_label() == "kinematic"
    with pytest.raises(ValueError, match="style"):
        draw_side_view(ax, design, q, style="fancy")
    written = save_figure(fig, tmp_path / "one", formats=("png", "svg"))
    assert [p.name for p in written] == ["one.png", "one.svg"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one.png", "one.svg"]


def _section(text: str, heading: str) -> str:
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start : end if end >= 0 else None]


def test_committed_report_is_what_the_command_writes(full):
    """docs/figures (linked from the README) is not stale: its tables match a fresh run."""
    _, out = full
    committed = (Path(__file__).parents[1] / "docs" / "figures" / "report.md").read_text(
        encoding="utf-8"
    )
    fresh = (out / "report.md").read_text(encoding="utf-8")
    for heading in ("## Claims of Section 5", "## Exact statics vs the paper", "## Stability"):
        assert _section(committed, heading) == _section(fresh, heading), (
            f"docs/figures/report.md is stale ({heading}): rerun "
            "`serpentail reproduce --out docs/figures`"
        )


def test_importing_plotting_does_not_load_matplotlib():
    """matplotlib loads when a figure is drawn, not when the package is imported."""
    import subprocess
    import sys

    code = "import sys, serpentail.plotting; print('matplotlib' in sys.modules)"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "False"
