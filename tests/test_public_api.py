"""The public API: the same 39 names as before the layout change, loaded on first use."""

from __future__ import annotations

import subprocess
import sys

import pytest

import serpentail as st

#: ``serpentail.__all__`` before the layout change (983bce6): the contract with users.
PUBLIC_NAMES = [
    "CommandError", "ConvergenceError", "DesignError", "Infeasibility",
    "InfeasibleCommandError", "KinematicSolution", "Residuals", "STUDY_NAMES", "Segment",
    "SerpentailError", "SingularSystemError", "SolverError", "StaticEquilibrium", "Study",
    "SweepResult", "TailDesign", "TailPose", "Tolerances", "UnstableEquilibriumError",
    "base_wrench", "cable_jacobian", "cable_lengths", "check_cable_lengths",
    "check_feasibility", "forward_kinematics", "join_angles", "joint_moments",
    "paper_study", "potential_energy", "require_success", "run_study", "solve_kinematic",
    "solve_statics", "solve_statics_paper", "split_angles", "straight_cable_lengths",
    "sweep", "uniform_bend", "uniform_bend_rad",
]  # fmt: skip
#: Names added since, each with the feature that brought it.
ADDED_NAMES = [
    "InversePathResult", "InverseResult", "solve_inverse", "solve_inverse_path",  # inverse
    "WorkspaceResult", "workspace",  # workspace
]  # fmt: skip


def _run(code: str) -> str:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip()


def test_the_same_39_names():
    assert len(PUBLIC_NAMES) == 39
    assert sorted(st.__all__) == sorted(PUBLIC_NAMES + ADDED_NAMES)


def test_every_name_resolves_and_is_listed_by_dir():
    for name in PUBLIC_NAMES + ADDED_NAMES:
        assert getattr(st, name) is not None
    assert set(PUBLIC_NAMES + ADDED_NAMES) <= set(dir(st))


def test_star_import_gives_every_name():
    out = _run("from serpentail import *; print(sorted(k for k in dir() if not k.startswith('_')))")
    assert out == str(sorted(PUBLIC_NAMES + ADDED_NAMES))


def test_import_loads_no_numerical_stack():
    out = _run(
        "import sys, serpentail; "
        "print(sorted(m for m in ('numba', 'scipy', 'matplotlib', 'mujoco') if m in sys.modules))"
    )
    assert out == "[]"


def test_sweep_is_the_function_whatever_was_imported_first():
    """``serpentail.sweep`` is a module and a function; the package keeps the function."""
    out = _run(
        "import serpentail.studies, serpentail.plotting\n"
        "import serpentail as st\n"
        "from serpentail.sweep import SweepResult\n"
        "print(callable(st.sweep), st.sweep.__name__, st.SweepResult is SweepResult)"
    )
    assert out == "True sweep True"


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_name"):
        st.no_such_name  # noqa: B018


def test_version_comes_from_the_package_metadata():
    from importlib.metadata import version

    assert st.__version__ == version("serpentail")
