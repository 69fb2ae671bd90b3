"""The console script, run as a user runs it (a subprocess), and ``main`` in-process."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import serpentail as st
from serpentail.cli import main

DESIGNS = Path(__file__).parents[1] / "designs"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "serpentail.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_entry_point_baseline_json():
    proc = run("solve", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    for key in (
        "beta_deg",
        "gamma_deg",
        "tensions_N",
        "cable_lengths_mm",
        "commanded_lengths_mm",
        "taut",
        "at_limit",
        "stable",
        "success",
    ):
        assert key in out
    assert out["success"] and out["stable"]
    assert out["tensions_N"]["1-1"] == pytest.approx(14.36, abs=0.05)
    assert out["tensions_N"]["2-2"] == pytest.approx(1.89, abs=0.02)
    assert sorted(out["taut"]) == ["1-1", "2-2", "2-3"]
    assert out["commanded_lengths_mm"]["1-1"] == pytest.approx(240.0, abs=1e-9)
    assert len(out["beta_deg"]) == 6 and len(out["gamma_deg"]) == 6


def test_installed_console_script_runs():
    """The console script declared in pyproject.toml exists and works."""
    exe = Path(sys.executable).parent / "serpentail"
    if not exe.exists():
        pytest.skip("package not installed as a console script in this environment")
    proc = subprocess.run([str(exe), "solve"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "1-1" in proc.stdout and "taut" in proc.stdout


def test_bend_deg_matches_api(capsys):
    design = st.TailDesign.paper()
    assert main(["solve", "--bend-deg", "20", "20", "0", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    lengths = st.cable_lengths(design, st.uniform_bend(design, [20, 20], [0, 0]))
    eq = st.solve_statics(design, lengths)
    assert out["beta_deg"] == pytest.approx(eq.beta_deg.tolist(), abs=1e-9)
    assert out["commanded_lengths_mm"]["2-1"] == pytest.approx(lengths[3] * 1e3, abs=1e-9)
    # joints on a stop are reported by name, with a non-negative reaction moment
    names = [design.joint_names[m] for m in np.flatnonzero(eq.at_limit)]
    assert sorted(out["at_limit"]) == sorted(names)
    assert all(v >= 0 for v in out["at_limit"].values())


def test_lengths_mm_and_design_file(capsys):
    code = main(
        [
            "solve",
            "--design",
            str(DESIGNS / "paper.toml"),
            "--lengths-mm",
            "240",
            "240",
            "240",
            "480",
            "480",
            "480",
            "--json",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["tensions_N"]["1-1"] == pytest.approx(14.36, abs=0.05)


def test_table_output(capsys):
    assert main(["solve"]) == 0
    text = capsys.readouterr().out
    assert "tension [N]" in text and "beta [deg]" in text and "stable" in text


@pytest.mark.parametrize(
    "args, needle",
    [
        (["solve", "--bend-deg", "1", "2", "3"], "--bend-deg"),
        (["solve", "--lengths-mm", "240", "240"], "--lengths-mm"),
        (["solve", "--lengths-mm", "240", "x"], "invalid float"),
        (["solve", "--lengths-mm", "240", "240", "240", "480", "480", "-1"], "2-3"),
        (["solve", "--design", "/nonexistent/tail.toml"], "not found"),
        (["solve", "--bogus"], "unrecognized"),
    ],
)
def test_bad_input_one_line_exit_2(args, needle, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert needle in err
    assert "Traceback" not in err


def test_bad_input_json_error_object(capsys):
    assert main(["solve", "--bend-deg", "1", "--json"]) == 2
    out = json.loads(capsys.readouterr().out)
    assert out["success"] is False and out["error"]["kind"] == "command"


def test_bad_design_file_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    text = (DESIGNS / "paper.toml").read_text().replace("disk_g = 58.3", "disk_g = -58.3")
    path.write_text(text)
    proc = run("solve", "--design", str(path))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "masses.disk_g" in proc.stderr and "-58.3" in proc.stderr


def test_infeasible_command_exit_3(capsys):
    # cables 1-1 and 2-1 sit on opposite sides; shortening both by 60 mm cannot be met
    code = main(["solve", "--lengths-mm", "180", "240", "240", "420", "480", "480", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 3
    assert out["success"] is False


def test_design_subcommand_round_trips(capsys, tmp_path):
    assert main(["design"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "copy.toml"
    path.write_text(text)
    assert st.TailDesign.from_toml(path) == st.TailDesign.paper()
