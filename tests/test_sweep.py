"""Sweeps by continuation: warm starts change nothing, files round-trip, errors are clear.

Both the API (:func:`serpentail.sweep`, :mod:`serpentail.studies`) and the command line
(``serpentail sweep``) are covered.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
from pathlib import Path

import numpy as np
import pytest

import serpentail as st
from serpentail.cli.app import main
from serpentail.studies import bend_study, paper_study

DESIGNS = Path(__file__).parents[1] / "designs"
#: Continuation and cold solves agree to this (joint angles [rad], tensions [N]).
SAME_Q_RAD, SAME_T_N = 1e-7, 1e-6


def mirror_permutation(design: st.TailDesign) -> np.ndarray:
    """Cable index that each cable maps to under the mirror y -> -y (hole angle -> -angle)."""
    angles = np.array([a for s in design.segments for a in s.cable_angles_rad])
    segment = design.arrays.cable_segment
    perm = np.empty(len(angles), dtype=int)
    for c, (a, j) in enumerate(zip(angles, segment, strict=True)):
        same = np.flatnonzero(segment == j)
        gap = np.abs(np.angle(np.exp(1j * (angles[same] + a))))
        perm[c] = same[np.argmin(gap)]
    return perm


def assert_same_equilibrium(a: st.StaticEquilibrium, b: st.StaticEquilibrium) -> None:
    """Equal, or mirror images of each other (gamma -> -gamma, cables mirrored)."""
    ta, tb = a.tensions_N, b.tensions_N
    if np.allclose(a.q, b.q, atol=SAME_Q_RAD, rtol=0):
        np.testing.assert_allclose(ta, tb, atol=SAME_T_N, rtol=0)
        return
    mirrored = a.q.copy()
    mirrored[1::2] *= -1
    np.testing.assert_allclose(mirrored, b.q, atol=SAME_Q_RAD, rtol=0)
    np.testing.assert_allclose(ta[mirror_permutation(a.design)], tb, atol=SAME_T_N, rtol=0)
    assert a.energy_J == pytest.approx(b.energy_J, abs=1e-9)


# ---------------------------------------------------------------------- continuation
@pytest.mark.parametrize("name", st.STUDY_NAMES)
def test_continuation_equals_cold_solves(name):
    study = paper_study(name)
    warm = study.run(continuation=True)
    cold = study.run(continuation=False)
    assert warm.success.all() and cold.success.all()
    assert not cold.warm_started.any()
    assert not warm.warm_started[0]
    for a, b in zip(warm.results, cold.results, strict=True):
        assert_same_equilibrium(a, b)


def test_mirror_permutation_of_the_paper_tail(paper):
    # holes at 0/120/240 deg (segment 1) and 180/300/60 deg (segment 2): 2 <-> 3
    np.testing.assert_array_equal(mirror_permutation(paper), [0, 2, 1, 3, 5, 4])


def test_sweep_matches_single_solves(paper):
    betas = [0.0, 12.0, 24.0]
    cmds = [st.cable_lengths(paper, st.uniform_bend(paper, [b, b], [0, 0])) for b in betas]
    res = st.sweep(paper, cmds, values=betas, parameter_name="beta", parameter_unit="deg")
    for lengths, eq in zip(cmds, res.results, strict=True):
        assert_same_equilibrium(eq, st.solve_statics(paper, lengths))


def test_design_sweep_uses_each_design(paper):
    designs = [paper.replace(tip_disk_mass_kg=paper.tip_disk_mass_kg + m) for m in (0, 0.05)]
    res = st.sweep(designs, st.straight_cable_lengths(paper))
    assert [r.design for r in res.results] == designs
    assert res.tension("1-1")[1] > res.tension("1-1")[0]  # a heavier tip needs more pull


def test_bend_study_kinematic_angles(paper):
    study = bend_study(paper, [[0.0, 0.0], [10.0, -10.0]])
    expected = st.uniform_bend(paper, [[0.0, 0.0], [10.0, -10.0]], [[0.0, 0.0], [0.0, 0.0]])
    np.testing.assert_allclose(study.kinematic_q, expected)
    np.testing.assert_allclose(study.values, [0.0, 10.0])


# ---------------------------------------------------------------------- files
@pytest.fixture(scope="module")
def parallel() -> st.SweepResult:
    return paper_study("parallel").run()


def test_csv_round_trip(parallel, tmp_path):
    path = tmp_path / "parallel.csv"
    text = parallel.to_csv(path)
    assert path.read_text(encoding="utf-8") == text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == len(parallel)
    col = lambda key: np.array([float(r[key]) for r in rows])  # noqa: E731
    np.testing.assert_array_equal(col("beta_kinematic_deg"), parallel.values)
    d = parallel.results[0].design
    for i in range(d.n_subsegments):
        np.testing.assert_array_equal(col(f"beta_{i + 1}_deg"), parallel.beta_deg[:, i])
        np.testing.assert_array_equal(col(f"gamma_{i + 1}_deg"), parallel.gamma_deg[:, i])
    for c, name in enumerate(d.cable_names):
        np.testing.assert_array_equal(col(f"T_{name}_N"), parallel.tensions_N[:, c])
    assert [r["stable"] == "True" for r in rows] == parallel.stable.tolist()
    assert [r["planar"] == "True" for r in rows] == parallel.planar.tolist()
    assert {r["method"] for r in rows} == {"exact"}


def test_json_round_trip(parallel, tmp_path):
    path = tmp_path / "parallel.json"
    text = parallel.to_json(path)
    doc = json.loads(path.read_text(encoding="utf-8"))
    assert doc == json.loads(text)
    assert doc["parameter"] == {"name": "beta_kinematic", "unit": "deg"}
    assert doc["values"] == parallel.values.tolist()
    assert len(doc["steps"]) == len(parallel)
    names = parallel.results[0].design.cable_names
    for step, eq in zip(doc["steps"], parallel.results, strict=True):
        assert step["beta_deg"] == eq.beta_deg.tolist()
        assert [step["tensions_N"][n] for n in names] == eq.tensions_N.tolist()
        assert step["success"] is True


def test_unitless_parameter_column(paper):
    res = st.sweep(paper, st.straight_cable_lengths(paper))
    assert next(iter(res.rows()[0])) == "step"


def test_atomic_write_leaves_no_temporary(parallel, tmp_path):
    parallel.to_csv(tmp_path / "a.csv")
    parallel.to_json(tmp_path / "a.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "a.json"]


# ---------------------------------------------------------------------- errors
def test_api_errors(paper, three_segment):
    lengths = st.straight_cable_lengths(paper)
    with pytest.raises(st.CommandError, match="no steps"):
        st.sweep([], lengths)
    with pytest.raises(st.CommandError, match="lengths_m"):
        st.sweep([paper, paper], np.stack([lengths] * 3))
    with pytest.raises(st.CommandError, match="values"):
        st.sweep(paper, np.stack([lengths] * 2), values=[1.0])
    with pytest.raises(st.CommandError, match="method"):
        st.sweep(paper, lengths, method="magic")
    with pytest.raises(st.CommandError, match="designs"):
        st.sweep([paper, three_segment], lengths)
    with pytest.raises(st.CommandError, match="9-9"):
        st.sweep(paper, lengths).tension("9-9")
    with pytest.raises(st.CommandError, match="nope"):
        paper_study("nope")
    with pytest.raises(st.CommandError, match="two-segment"):
        paper_study("antagonistic", three_segment)


# ---------------------------------------------------------------------- command line
def test_cli_study_table(capsys):
    assert main(["sweep", "parallel"]) == 0
    out = capsys.readouterr().out.splitlines()
    header = next(line for line in out if "T_1-1 [N]" in line)
    assert "stable" in header and "planar" in header
    assert len(out) == 2 + len(paper_study("parallel").values)


def test_cli_study_csv_stdout(capsys):
    assert main(["sweep", "antagonistic", "--csv", "-"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    expected = paper_study("antagonistic").values
    assert len(rows) == len(expected)
    np.testing.assert_array_equal([float(r["beta_1_3_kinematic_deg"]) for r in rows], expected)


def test_cli_bend_sweep_json_matches_direct_solves(paper, capsys):
    args = ["sweep", "--bend-from-deg", "0", "0", "0", "0", "--bend-to-deg", "10", "-10", "0", "0"]
    assert main([*args, "--steps", "3", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["steps"]) == 3
    for step, beta in zip(doc["steps"], (0.0, 5.0, 10.0), strict=True):
        lengths = st.cable_lengths(paper, st.uniform_bend(paper, [beta, -beta], [0.0, 0.0]))
        eq = st.solve_statics(paper, lengths)
        assert [step["tensions_N"][n] for n in paper.cable_names] == pytest.approx(
            eq.tensions_N.tolist(), abs=SAME_T_N
        )


def test_cli_files_and_design(tmp_path, capsys):
    csv_path, json_path = tmp_path / "s.csv", tmp_path / "s.json"
    code = main(
        [
            "sweep",
            "mass-tip",
            "--design",
            str(DESIGNS / "paper.toml"),
            "--csv",
            str(csv_path),
            "--json",
            str(json_path),
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert f"wrote {csv_path}" in out and f"wrote {json_path}" in out
    with csv_path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(json.loads(json_path.read_text(encoding="utf-8"))["steps"])
    default = paper_study("mass-tip").run()
    np.testing.assert_allclose([float(r["T_1-1_N"]) for r in rows], default.tension("1-1"))


def test_cli_paper_method_is_not_verified(capsys):
    """The paper's procedure breaks the unilateral model at the baseline: exit 3."""
    assert main(["sweep", "parallel", "--method", "paper", "--csv", "-"]) == 3
    captured = capsys.readouterr()
    rows = list(csv.DictReader(io.StringIO(captured.out)))
    assert {r["method"] for r in rows} == {"paper"}
    assert len(captured.err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["sweep"], "need a STUDY"),
        (["sweep", "nope"], "nope"),
        (["sweep", "parallel", "--steps", "3"], "not both"),
        (["sweep", "--bend-from-deg", "0", "0", "--bend-to-deg", "1", "1", "0", "0"], "need 4"),
        (["sweep", "--bend-from-deg", "0", "0", "0", "0", "--steps", "3"], "--bend-to-deg"),
        (
            ["sweep", "--bend-from-deg", "0", "0", "0", "0", "--bend-to-deg", "1", "1", "0", "0"],
            "--steps",
        ),
        (
            [
                "sweep",
                "--bend-from-deg",
                "0",
                "0",
                "0",
                "0",
                "--bend-to-deg",
                "1",
                "1",
                "0",
                "0",
                "--steps",
                "1",
            ],
            ">= 2",
        ),
        (["sweep", "parallel", "--csv", "-", "--json", "-"], "only one"),
        (["sweep", "parallel", "--method", "magic"], "magic"),
        (
            [
                "sweep",
                "--bend-from-deg",
                "nan",
                "0",
                "0",
                "0",
                "--bend-to-deg",
                "1",
                "1",
                "0",
                "0",
                "--steps",
                "2",
            ],
            "finite",
        ),
    ],
)
def test_cli_errors(args, fragment, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err
    assert len(err.splitlines()) == 1


def test_cli_bad_design_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("this is not toml = = =\n", encoding="utf-8")
    assert main(["sweep", "parallel", "--design", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert str(bad) in err and "TOML" in err and len(err.splitlines()) == 1


def test_arrays_are_stacked_once_and_read_only(parallel):
    """Reading a column per row must not re-stack it (output linear in the steps)."""
    for name in ("q", "beta_deg", "gamma_deg", "tensions_N", "success", "stable", "planar"):
        first = getattr(parallel, name)
        assert getattr(parallel, name) is first
        assert not first.flags.writeable
    np.testing.assert_array_equal(parallel.q, np.stack([r.q for r in parallel.results]))


def test_rows_hold_each_steps_own_numbers(parallel):
    names = parallel.results[0].design.cable_names
    for row, eq in zip(parallel.rows(), parallel.results, strict=True):
        assert [row[f"T_{n}_N"] for n in names] == eq.tensions_N.tolist()
        assert [row[f"beta_{i + 1}_deg"] for i in range(len(eq.beta_deg))] == eq.beta_deg.tolist()
        assert [row[f"tip_{a}_mm"] for a in "xyz"] == (eq.tip_position_m * 1e3).tolist()
        assert row["energy_J"] == eq.energy_J


def test_json_of_an_empty_sweep_is_valid(parallel):
    empty = dataclasses.replace(parallel, results=(), values=np.array([]))
    doc = json.loads(empty.to_json())
    assert doc["steps"] == [] and doc["values"] == []


@pytest.fixture(scope="module")
def long_sweep():
    d = st.TailDesign.paper()
    return bend_study(d, beta_deg=np.linspace(0.0, 20.0, 40)[:, None] * [1.0, 1.0]).run()


def test_a_long_table_is_elided_to_the_rows_asked_for(long_sweep):
    from serpentail.cli.sweep import ELIDED_TAIL_ROWS, format_sweep_table

    full = format_sweep_table(long_sweep).splitlines()
    assert len(full) == 1 + 40
    short = format_sweep_table(long_sweep, max_rows=12).splitlines()
    assert len(short) == 1 + 12
    assert short[:9] == full[:9]  # the header and the first 8 steps
    assert short[-ELIDED_TAIL_ROWS:] == full[-ELIDED_TAIL_ROWS:]
    assert short[9].split() == ["...", "(29", "steps", "not", "shown;", "--csv", "FILE",
                                "writes", "every", "step)"]  # fmt: skip
    named = format_sweep_table(long_sweep, max_rows=12, full_table="out.csv").splitlines()
    assert named[9].endswith("(29 steps not shown; every step is in out.csv)")
    assert format_sweep_table(long_sweep, max_rows=40) == "\n".join(full)


def test_on_a_terminal_the_table_fits_the_screen(monkeypatch, capsys):
    import shutil
    import sys

    monkeypatch.setattr(sys.stdout, "isatty", lambda: True)
    monkeypatch.setattr(
        shutil, "get_terminal_size", lambda fallback=None: os.terminal_size((100, 24))
    )
    args = ["sweep", "--bend-from-deg", "0", "0", "0", "0", "--bend-to-deg", "20", "20", "0", "0"]
    assert main([*args, "--steps", "60"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 + 20  # title, header, 20 step rows (24 lines less 4)
    assert "(41 steps not shown; --csv FILE writes every step)" in out[18]
