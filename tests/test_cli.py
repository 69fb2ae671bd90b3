"""The console script, run as a user runs it (a subprocess), and ``main`` in-process."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import planar_saddle

import serpentail as st
from serpentail.cli.app import main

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


def test_infeasible_command_exit_5(capsys):
    # cables 1-1 and 2-1 sit on opposite sides; shortening both by 60 mm cannot be met
    code = main(["solve", "--lengths-mm", "180", "240", "240", "420", "480", "480", "--json"])
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert code == 5
    assert out["success"] is False
    assert out["error"]["kind"] == "infeasible" and out["error"]["exit_code"] == 5
    details = out["error"]["details"]
    assert {"1-1", "2-1"} <= set(details["cables"])
    assert all(v > 0 for v in details["shortfall_mm"].values())
    # the nearest feasible command only lengthens cables
    commanded = [180, 240, 240, 420, 480, 480]
    nearest = details["nearest_feasible_lengths_mm"]
    assert all(n >= c - 1e-9 for n, c in zip(nearest, commanded, strict=True))
    assert len(captured.err.strip().splitlines()) == 1


def test_design_subcommand_round_trips(capsys, tmp_path):
    assert main(["design"]) == 0
    text = capsys.readouterr().out
    path = tmp_path / "copy.toml"
    path.write_text(text)
    assert st.TailDesign.from_toml(path) == st.TailDesign.paper()


# --------------------------------------------------------------------------- typical mistakes
#: Ten mistakes a new user makes, each with the edit of designs/paper.toml (or None), the
#: extra arguments, the exit code, and what the one-line message must contain to be
#: actionable: the key or argument, the value, the unit, and what is allowed or to do.
#: docs/errors.md lists the same ten with their full messages (checked by test_errors.py).
TYPICAL_MISTAKES = [
    (
        "misspelt-key",
        ("hole_radius_mm = 34.0", "hole_radius_mn = 34.0"),
        [],
        2,
        ["geometry.hole_radius_mn", "did you mean hole_radius_mm?", "allowed keys"],
    ),
    (
        "metres-in-a-mm-key",
        ("hole_radius_mm = 34.0", "hole_radius_mm = 0.034"),
        [],
        2,
        ["geometry.hole_radius_mm = 0.034 mm", "0.1 to 1000 mm", "did you give m?", "= 34 mm"],
    ),
    (
        "mm-value-under-a-metre-key",
        ("disk_to_joint_mm = 40.0", "disk_to_joint_m = 40.0"),
        [],
        2,
        [
            "geometry.disk_to_joint_m",
            "did you mean disk_to_joint_mm?",
            "in mm",
            "write disk_to_joint_mm = 40.0",
        ],
    ),
    (
        "negative-mass",
        ("disk_g = 58.3", "disk_g = -58.3"),
        [],
        2,
        ["masses.disk_g = -58.3 g", "must be >= 0 g", "0 to 10000 g"],
    ),
    (
        "unit-inside-a-string",
        ("hole_radius_mm = 34.0", 'hole_radius_mm = "34 mm"'),
        [],
        2,
        [
            'geometry.hole_radius_mm = "34 mm"',
            "a number in mm",
            "without quotes",
            "hole_radius_mm = 34",
        ],
    ),
    (
        "duplicate-cable-angles",
        ("cable_angles_deg = [0.0, 120.0, 240.0]", "cable_angles_deg = [0.0, 120.0, 360.0]"),
        [],
        2,
        ["segments[1].cable_angles_deg", "cables 1 (0.0 deg) and 3 (360.0 deg)", "same hole"],
    ),
    (
        "joint-limit-of-90-deg",
        ("joint_limit_deg = 35.0", "joint_limit_deg = 90.0"),
        [],
        2,
        ["joint_limit_deg = 90.0 deg", "strictly between 0 and 90 deg"],
    ),
    (
        "wrong-number-of-lengths",
        None,
        ["--lengths-mm", "240", "240", "240"],
        2,
        ["--lengths-mm", "need 6 lengths in mm", "1-1 1-2 1-3 2-1 2-2 2-3", "got 3"],
    ),
    (
        "impossible-command",
        None,
        ["--lengths-mm", "180", "240", "240", "420", "480", "480"],
        5,
        [
            "infeasible command",
            "1-1",
            "2-1",
            "too short 1-1 by",
            "mm",
            "nearest feasible command [mm]:",
        ],
    ),
    (
        "lengths-in-metres",
        None,
        ["--lengths-mm", "0.24", "0.24", "0.24", "0.48", "0.48", "0.48"],
        5,
        [
            "infeasible command",
            "below 1% of the straight-tail lengths",
            "240 mm",
            "check their unit",
        ],
    ),
]


@pytest.mark.parametrize(
    ("edit", "extra", "code", "needles"),
    [m[1:] for m in TYPICAL_MISTAKES],
    ids=[m[0] for m in TYPICAL_MISTAKES],
)
@pytest.mark.parametrize("as_json", [False, True], ids=["text", "json"])
def test_typical_mistake_gets_one_actionable_line(
    edit, extra, code, needles, as_json, tmp_path, capsys
):
    args = ["solve", *extra]
    if edit is not None:
        text = (DESIGNS / "paper.toml").read_text()
        assert text.count(edit[0]) == 1, edit[0]
        path = tmp_path / "my_tail.toml"
        path.write_text(text.replace(edit[0], edit[1]))
        args += ["--design", str(path)]
    if as_json:
        args.append("--json")
    assert main(args) == code
    captured = capsys.readouterr()
    err = captured.err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("serpentail: ") and "Traceback" not in err
    for needle in needles:
        assert needle in err, (needle, err)
    if as_json:
        out = json.loads(captured.out)
        assert out["success"] is False
        assert out["error"]["exit_code"] == code
        assert out["error"]["message"] == err.strip()
    else:
        assert captured.out == ""  # no table that could look like a result


# --------------------------------------------------------------------------- exit codes
def write_design(tmp_path, design: st.TailDesign) -> str:
    path = tmp_path / "tail.toml"
    design.to_toml(path)
    return str(path)


def test_singular_system_exit_6(tmp_path, capsys):
    """Zero gravity and springs of 1e-6 N/m: no stiffness, the equilibrium is not isolated."""
    design = st.TailDesign.paper().replace(gravity_m_s2=0.0)
    for j in range(design.n_segments):
        design = design.replace_segment(j, spring_stiffness_N_per_m=1e-6)
    assert main(["solve", "--design", write_design(tmp_path, design), "--json"]) == 6
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["success"] is False and out["error"]["kind"] == "singular"
    assert out["error"]["details"]["iterations"] > 0
    assert set(out["error"]["details"]["residuals"]) >= {"equilibrium_Nm", "slack_violation_m"}
    assert "not isolated" in captured.err and "try:" in captured.err


def test_unstable_exit_4(monkeypatch, capsys):
    """The planar antagonistic equilibrium is a saddle; started there with no escape
    allowed, exit 4."""
    import serpentail.statics.solver as solver

    real = solver.solve_statics

    def from_the_saddle(d, lengths):
        return real(d, lengths, initial=planar_saddle(d, lengths), max_saddle_escapes=0)

    monkeypatch.setattr(solver, "solve_statics", from_the_saddle)
    code = main(["solve", "--bend-deg", "25", "-25", "0", "0", "--json"])
    captured = capsys.readouterr()
    assert code == 4
    out = json.loads(captured.out)
    assert out["error"]["kind"] == "unstable"
    assert out["error"]["details"]["stability_margin_Nm_per_rad"] < 0
    assert out["result"]["stable"] is False and out["result"]["success"] is False
    assert "only an unstable equilibrium" in captured.err


def test_not_converged_exit_3(monkeypatch, capsys):
    """Tolerances below machine precision cannot be met: exit 3 with the residuals."""
    import serpentail.statics.solver as solver

    real = solver.solve_statics
    tight = st.Tolerances(equilibrium_Nm=1e-30)
    monkeypatch.setattr(solver, "solve_statics", lambda d, L: real(d, L, tolerances=tight))
    assert main(["solve"]) == 3
    captured = capsys.readouterr()
    assert captured.out == ""
    err = captured.err
    assert len(err.strip().splitlines()) == 1
    assert "no verified equilibrium after" in err and "equilibrium residual" in err
    assert "> 1e-30" in err and "try:" in err


def test_internal_error_exit_1_without_traceback(monkeypatch, capsys):
    import serpentail.statics.solver as solver

    def broken(design, lengths):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(solver, "solve_statics", broken)
    assert main(["solve"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "internal error" in err and "--debug" in err and "Traceback" not in err
    with pytest.raises(ZeroDivisionError):
        main(["solve", "--debug"])


def test_debug_shows_the_exception(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text((DESIGNS / "paper.toml").read_text().replace("disk_g = 58.3", "disk_g = -1"))
    proc = run("solve", "--design", str(path), "--debug")
    assert proc.returncode != 0
    assert "Traceback" in proc.stderr and "DesignError" in proc.stderr


def test_bend_beyond_the_joint_limit_says_so(capsys):
    assert main(["solve", "--bend-deg", "40", "40", "0", "0"]) == 5
    err = capsys.readouterr().err
    assert "--bend-deg 40 exceeds the joint limit of 35 deg" in err


def test_exit_codes_are_distinct_per_failure_kind():
    from serpentail.cli.app import EXIT_CODES

    solver_kinds = ["infeasible", "not_converged", "unstable", "singular"]
    codes = [EXIT_CODES[k] for k in solver_kinds]
    assert len(set(codes)) == len(codes)
    assert EXIT_CODES["design"] == EXIT_CODES["command"] == EXIT_CODES["usage"] == 2
    assert EXIT_CODES["internal"] == 1 and 0 not in EXIT_CODES.values()
    assert set(codes).isdisjoint({0, 1, 2})


def test_interrupt_exit_130_without_traceback(monkeypatch, capsys):
    import serpentail.statics.solver as solver

    def interrupted(design, lengths):
        raise KeyboardInterrupt

    monkeypatch.setattr(solver, "solve_statics", interrupted)
    assert main(["solve", "--json"]) == 130
    captured = capsys.readouterr()
    assert captured.err.strip() == "serpentail: interrupted"
    assert json.loads(captured.out)["error"]["kind"] == "interrupted"


def test_first_run_note_while_the_kernels_compile(monkeypatch, capsys):
    """Before the kernels are cached, the CLI says why the first run takes a minute."""
    import serpentail.kernels as kernels
    from serpentail.cli.app import FIRST_RUN_NOTE

    monkeypatch.setattr(kernels, "compiled_on_disk", lambda: False)
    assert main(["solve"]) == 0
    err = capsys.readouterr().err
    assert err.strip() == FIRST_RUN_NOTE
    assert main(["design"]) == 0  # solves nothing, compiles nothing: no note
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(kernels, "compiled_on_disk", lambda: True)
    assert main(["solve"]) == 0
    assert capsys.readouterr().err == ""


# --------------------------------------------------------------------------- fast start
HEAVY = ("numba", "scipy.optimize", "matplotlib", "mujoco", "viser")


def imported_modules(*args: str) -> set[str]:
    """Every module that ``python -X importtime -m serpentail.cli ARGS`` imports."""
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "serpentail.cli", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )
    names = set()
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and line.count("|") == 2:
            names.add(line.rsplit("|", 1)[1].strip())
    assert "serpentail.cli.app" in names, proc.stderr[-2000:]
    return names


@pytest.mark.parametrize("args", [("--help",), ("sweep", "--help"), ("bench", "--help")])
def test_help_imports_nothing_heavy(args):
    """Building the parser loads no solver, plotting or MuJoCo (they load inside ``run``)."""
    names = imported_modules(*args)
    assert [m for m in HEAVY if m in names] == []


def test_solve_does_not_import_matplotlib_or_mujoco():
    names = imported_modules("solve")
    assert "numba" in names  # it did solve
    assert "matplotlib" not in names and "mujoco" not in names


def test_parser_choices_are_the_library_names():
    """The parser's light copies of the study and method names are the library's."""
    from serpentail.cli import _common
    from serpentail.studies import STUDY_NAMES
    from serpentail.sweep import METHODS

    assert _common.STUDY_NAMES == STUDY_NAMES
    assert _common.METHODS == METHODS


def test_every_subcommand_follows_the_protocol():
    from serpentail.cli.app import SUBCOMMANDS, build_parser

    names = [mod.NAME for mod in SUBCOMMANDS]
    assert names == [
        "solve",
        "design",
        "reproduce",
        "sweep",
        "inverse",
        "workspace",
        "export-mjcf",
        "simulate",
        "bench",
        "view",
    ]
    for mod in SUBCOMMANDS:
        assert isinstance(mod.HELP, str) and mod.HELP
        assert callable(mod.add_arguments) and callable(mod.run)
    parser = build_parser()
    for name in names:
        required = {
            "sweep": ["parallel"],
            "workspace": ["--out", "ws"],
            "inverse": ["--tip-mm", "0", "0", "400"],
        }
        args = parser.parse_args([name, *required.get(name, [])])
        assert args.command == name and hasattr(args, "debug")
