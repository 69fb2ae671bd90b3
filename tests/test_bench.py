"""``serpentail bench``: quick smoke runs as subprocesses, the exponent fit, the MuJoCo skip.

The installed command (``serpentail bench --quick``) and the developer's
``python benchmarks/run.py --quick --profile`` each run once per module.  Nothing here
asserts a wall-clock time: only that the runs complete, report what they measured, and
that the methods agree where they should.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from serpentail.bench import agreement as agree
from serpentail.bench import cases as bench_cases
from serpentail.bench import run as bench_run
from serpentail.bench.baseline import solve_slsqp_fd
from serpentail.bench.methods import MUJOCO_SKIP_MESSAGE, mujoco_missing
from serpentail.bench.run import BenchConfig
from serpentail.bench.scaling import fit_exponent
from serpentail.bench.timing import time_cases
from serpentail.cli.app import main
from serpentail.errors import CommandError

ROOT = Path(__file__).resolve().parents[1]
BENCHMARKS = ROOT / "benchmarks"


def _dev_module(name: str):
    """A module of ``benchmarks/`` (not a package; its folder goes on ``sys.path``)."""
    if str(BENCHMARKS) not in sys.path:
        sys.path.insert(0, str(BENCHMARKS))
    spec = importlib.util.spec_from_file_location(f"_bench_dev_{name}", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "sub" / "bench.json"
    proc = subprocess.run(
        [sys.executable, "-m", "serpentail.cli", "bench", "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return proc, json.loads(out.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def dev_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench_dev") / "dev.json"
    argv = [sys.executable, "benchmarks/run.py", "--quick", "--profile", "--no-mujoco",
            "--json", str(out)]  # fmt: skip
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc, json.loads(out.read_text(encoding="utf-8"))


def test_quick_run_prints_every_table(quick_report):
    proc, _ = quick_report
    for text in ("| method", "serpentail cold", "SLSQP-FD", "## Start-up", "## Scaling",
                 "n_joints^p", "## Agreement", "## Machine", "ratio", "Why refine", "| bent ms",
                 "| straight ms", "BLAS limited to one thread", "serpentail --help",
                 "serpentail solve --json", 'python -c "import serpentail"'):  # fmt: skip
        assert text in proc.stdout
    for text in ("## Profile", "## Compiled kernels", "CPU contention", "blas pools"):
        assert text not in proc.stdout  # developer sections: benchmarks/run.py
    assert "bench:" in proc.stderr  # progress lines go to stderr


def test_quick_json_has_every_section(quick_report):
    _, rep = quick_report
    for key in ("config", "machine", "first_call_ms", "fresh_process", "startup", "methods",
                "baseline_case", "scaling", "long_sweep", "agreement", "skipped",
                "wall_s"):  # fmt: skip
        assert key in rep
    for key in ("busy", "profile", "kernel_breakdown"):
        assert key not in rep
    assert rep["config"]["quick"] is True
    blas = rep["scaling"]["blas_limit"]
    assert blas["n_joints"] == 24 and not blas["limited"]  # 2 x 6: below LAPACK_MIN_SIZE
    assert blas["threads_inside"] == blas["threads_outside"] and blas["median_us"] > 0
    assert rep["scaling"]["limited_sizes"] == []
    methods = rep["methods"]
    for key in ("serpentail_cold", "serpentail_warm_sweep", "serpentail_warm_loop", "slsqp_fd"):
        m = methods[key]
        assert m["failures"] == 0, m["failed"]
        assert m["median_ms"] > 0 and m["solves_per_s"] > 0
    assert methods["serpentail_cold"]["cases"] == 3
    assert methods["serpentail_cold"]["ratio"] == 1.0
    assert methods["slsqp_fd"]["ratio"] > 0
    assert methods["serpentail_warm_sweep"]["cases"] == 21  # 0 -> 2 deg in 0.1 deg steps
    for case in methods["serpentail_cold"]["per_case"]:
        assert len(case["times_ms"]) == 1 and case["success"]
    sizes = rep["scaling"]["sizes"]
    assert [s["subsegments_per_segment"] for s in sizes] == [3, 6]
    assert math.isfinite(rep["scaling"]["exponent"])
    for command in ("bent", "straight"):
        assert math.isfinite(rep["scaling"]["exponents"][command])
    for s in sizes:
        assert s["tail_length_mm"] == pytest.approx(480.0)  # the same tail, refined
        assert s["joint_limit_deg"] == pytest.approx(35.0 * 3 / s["subsegments_per_segment"])
        assert set(s["commands"]) == {"bent", "straight"}
        for entry in s["commands"].values():
            assert entry["success"], entry["message"]
            assert entry["slsqp_fd_success"] and entry["slsqp_fd_ms"] > 0  # the two smallest
    assert sizes[0]["commands"]["straight"]["tension_1_1_N"] == pytest.approx(14.37, abs=0.01)
    fd = _row(rep, "cold vs SLSQP-FD", "scaling")
    assert fd["compared"] == 4 and fd["max_angle_deg"] < 0.05
    for key in ("platform", "cpu", "cores", "python", "numpy", "scipy", "numba"):
        assert rep["machine"][key]


def test_quick_long_sweep_section(quick_report):
    proc, rep = quick_report
    ls = rep["long_sweep"]
    assert ls["steps"] == 2000 and ls["verified"] == 2000  # --quick: 2000 steps, all verified
    assert ls["solve_s"] > 0 and ls["csv_s"] > 0 and ls["csv_bytes"] > 0
    assert ls["output_per_solve"] == pytest.approx(ls["csv_s"] / ls["solve_s"])
    assert "## Long sweep" in proc.stdout


def test_quick_global_search_section(quick_report):
    proc, rep = quick_report
    gs = rep["global_search"]
    assert [c["command"] for c in gs["cases"]] == ["straight", "antagonistic 25"]
    for c in gs["cases"]:
        assert c["success"] and c["cold_ms"] > 0 and c["global_ms"] > 0
        assert c["energy_below_cold_J"] >= -1e-9  # never above the cold default
    assert gs["cases"][1]["equilibria"] == 2  # the mirror pair
    assert "## Global search" in proc.stdout


def test_quick_workspace_section(quick_report):
    proc, rep = quick_report
    ws = rep["workspace"]
    assert ws["samples"] == 256 and ws["held"] + sum(ws["rejected"].values()) == 256
    assert ws["held"] > 200  # the paper's tail holds nearly every sampled command
    assert ws["solve_s"] > 0 and ws["write_s"] > 0 and ws["target_s"] == 30.0
    assert ws["total_s"] == pytest.approx(ws["solve_s"] + ws["write_s"])
    assert "## Workspace" in proc.stdout


def test_quick_startup_section(quick_report):
    _, rep = quick_report
    st = rep["startup"]
    assert st["runs"] == 2  # --quick
    targets = {"import": 0.4, "help": 0.3, "solve": 0.5}  # the targets, printed, not checked
    for key, target in targets.items():
        row = st[key]
        assert row["ok"], row["error"]
        assert row["target_s"] == target
        assert len(row["times_s"]) == 2
        assert all(math.isfinite(t) and t > 0 for t in row["times_s"])
        assert math.isfinite(row["median_s"]) and row["median_s"] > 0
    assert st["help"]["command"] == "serpentail --help"
    fresh = rep["fresh_process"]
    assert fresh["import_ms"] > 0 and fresh["first_solve_ms"] > 0


def _row(rep, comparison, on_prefix):
    rows = [a for a in rep["agreement"] if a["comparison"] == comparison]
    rows = [a for a in rows if a["on"].startswith(on_prefix)]
    assert len(rows) == 1, rep["agreement"]
    return rows[0]


def test_quick_agreement_is_finite_and_small(quick_report):
    _, rep = quick_report
    for label in ("cold vs warm sweep()", "cold vs warm loop"):
        a = _row(rep, label, "the sweep")
        assert a["compared"] == 3 and not a["excluded"]  # 0, 1 and 2 deg
        assert a["max_angle_deg"] <= 1e-4
        assert a["max_tension_N"] <= 1e-4
    # the mirror image of an equilibrium is an equally correct answer (docs/model.md)
    fd = _row(rep, "cold vs SLSQP-FD", "Section 5")
    assert fd["compared"] >= 1
    assert math.isfinite(fd["max_angle_deg"]) and fd["max_angle_deg_up_to_mirror"] < 0.05
    assert math.isfinite(fd["max_tension_N"]) and fd["max_tension_N_up_to_mirror"] < 0.01
    if "mujoco" in rep["methods"]:
        mj = _row(rep, "cold vs MuJoCo", "Section 5")
        assert "docs/mujoco.md" in mj["on"]
        assert math.isfinite(mj["max_angle_deg"]) and mj["max_angle_deg_up_to_mirror"] < 0.05
    else:
        assert "mujoco" in rep["skipped"]


def test_dev_run_prints_the_developer_sections(dev_report):
    proc, rep = dev_report
    for text in ("# python benchmarks/run.py --quick --profile", "## Start-up", "## Scaling",
                 "## Agreement", "## Profile", "## Compiled kernels", "Python share",
                 "CPU contention: none added (--busy 0)", "blas pools",
                 "## Machine"):  # fmt: skip
        assert text in proc.stdout
    for key in ("startup", "methods", "scaling", "agreement", "busy", "profile",
                "kernel_breakdown"):  # fmt: skip
        assert key in rep
    assert rep["config"]["busy"] == 0 and rep["config"]["profile"] is True
    assert rep["busy"]["processes"] == 0 and not rep["busy"]["pids"]
    for key in ("git_commit", "git_dirty", "blas", "blas_pools", "thread_env"):
        assert key in rep["machine"]


def test_dev_profile_times_every_kernel(dev_report):
    _, rep = dev_report
    kb = rep["kernel_breakdown"]
    names = {r["kernel"] for r in kb["kernels"]}
    for name in ("evaluate_kernel", "loads_kernel", "check_kernel", "finish_kernel",
                 "multipliers_kernel",
                 "null_space_kernel", "reduced_hessian_margin_kernel",
                 "uniform_bend_guess_kernel", "newton_kernel", "active_set_kernel",
                 "warm_sweep_kernel"):  # fmt: skip
        assert any(n.endswith("." + name) for n in names), name
    assert all(r["median_us"] > 0 and r["min_us"] <= r["median_us"] for r in kb["kernels"])
    for label in ("cold", "warm"):
        share = kb["python_share"][label]
        assert 0 < share["kernel_us"] and 0 <= share["python_share"] <= 1
    # seen through cProfile: a cold solve's Newton method, a warm solve's one-call step
    assert kb["python_share"]["cold"]["calls"]["newton.active_set_kernel"] >= 1
    assert kb["python_share"]["warm"]["calls"]["sweep.warm_step_kernel"] >= 1
    assert "cProfile of" in rep["profile"]


@pytest.mark.parametrize("option", [["--profile"], ["--busy", "2"], ["--busy"]])
def test_developer_options_of_the_installed_command_are_one_usage_line(capsys, option):
    assert main(["bench", *option]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "python benchmarks/run.py" in err[0] and option[0] in err[0]
    assert "Traceback" not in err[0]


def test_help_does_not_import_the_bench():
    code = (
        "import sys, contextlib, io\n"
        "from serpentail.cli.app import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        "    main(['--help'])\n"
        "print(sorted(m for m in sys.modules if m.startswith('serpentail.bench')))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0, 2.5, -0.5])
def test_fit_exponent_recovers_a_power_law(p):
    n = np.array([12, 24, 48, 96, 192], dtype=float)
    assert fit_exponent(n, 3.7e-4 * n**p) == pytest.approx(p, abs=1e-12)


def test_fit_exponent_least_squares_and_errors():
    rng = np.random.default_rng(7)
    n = np.geomspace(10, 1000, 9)
    noisy = 2e-5 * n**1.5 * np.exp(rng.normal(0.0, 0.01, n.size))
    assert fit_exponent(n, noisy) == pytest.approx(1.5, abs=0.05)
    with pytest.raises(ValueError):
        fit_exponent([12], [1.0])
    with pytest.raises(ValueError):
        fit_exponent([12, 12], [1.0, 2.0])
    with pytest.raises(ValueError):
        fit_exponent([12, 24], [1.0, 0.0])


def test_agreement_excludes_failures():
    class R:
        def __init__(self, q, t, ok):
            self.q, self.tensions_N, self.success = np.array(q), np.array(t), ok

    a = [R([0.0, 0.0], [1.0], True), R([0.0, 0.1], [2.0], True)]
    b = [R([np.radians(1e-3), 0.0], [1.5], True), R([0.0, 0.0], [0.0], False)]
    out = agree.agreement(a, b, ["x", "y"], ("A", "B"))
    assert out["compared"] == 1
    assert out["max_angle_deg"] == pytest.approx(1e-3)
    assert out["max_tension_N"] == pytest.approx(0.5)
    assert out["excluded"][0]["case"] == "y" and out["excluded"][0]["failed"] == ["B"]


def test_mirror_cables(paper, three_segment):
    perm = agree.mirror_cables(paper)  # holes at 0/120/240 and 180/300/60 deg
    assert perm.tolist() == [0, 2, 1, 3, 5, 4]
    assert agree.mirror_cables(three_segment) is None  # irregular hole angles


def test_agreement_recognises_mirror_images(paper):
    class R:
        def __init__(self, q, t):
            self.q, self.tensions_N, self.success = np.array(q), np.array(t), True

    q = np.radians(np.arange(1.0, 13.0))
    t = np.array([10.0, 1.0, 0.0, 2.0, 0.5, 0.0])
    mirrored = q.copy()
    mirrored[1::2] *= -1
    out = agree.agreement(
        [R(q, t)], [R(mirrored, t[[0, 2, 1, 3, 5, 4]])], ["m"], ("A", "B"), [paper]
    )
    assert out["max_angle_deg"] == pytest.approx(24.0)
    assert [m["case"] for m in out["mirror_images"]] == ["m"]
    assert out["max_angle_deg_up_to_mirror"] == pytest.approx(0.0, abs=1e-12)
    assert out["max_tension_N_up_to_mirror"] == pytest.approx(0.0, abs=1e-12)


def test_slsqp_fd_baseline_matches_the_paper_case():
    case = bench_cases.baseline_case()
    res = solve_slsqp_fd(case.design, case.lengths_m)
    assert res.success, res.message
    assert res.tensions_N[0] == pytest.approx(14.37, abs=0.01)  # the README's baseline


def test_mujoco_missing_is_skipped_with_one_line(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # `import mujoco` now fails
    assert mujoco_missing() is not None
    tiny = BenchConfig.quick_config(
        baseline=False, scaling_subsegments=(3,), sweep_to_deg=0.2, fresh_process=False,
        startup=False,
    )  # fmt: skip
    monkeypatch.setattr(bench_run.BenchConfig, "quick_config", classmethod(lambda cls, **kw: tiny))
    out = tmp_path / "b.json"
    code = main(["bench", "--quick", "--json", str(out)])
    assert code == 0
    stdout = capsys.readouterr().out
    assert stdout.count(MUJOCO_SKIP_MESSAGE) == 1
    rep = json.loads(out.read_text(encoding="utf-8"))
    assert "mujoco" not in rep["methods"] and "mujoco" in rep["skipped"]
    assert "startup" not in rep and "## Start-up" not in stdout
    assert all(a["comparison"] != "cold vs MuJoCo" for a in rep["agreement"])


def test_bad_repeats_is_a_one_line_input_error(capsys):
    assert main(["bench", "--repeats", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--repeats" in err[0]
    with pytest.raises(CommandError):
        BenchConfig(startup_runs=0)


@pytest.mark.parametrize("busy", ["-1", "65"])
def test_bad_busy_is_a_one_line_input_error(capsys, busy):
    dev = _dev_module("run")
    assert dev.main(["--busy", busy]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--busy" in err[0]
    with pytest.raises(CommandError):
        dev.BusyLoops(int(busy))


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_busy_run_records_n_and_leaves_no_helper(monkeypatch, capsys, tmp_path):
    dev = _dev_module("run")
    tiny = BenchConfig.quick_config(
        scaling_subsegments=(3,), sweep_to_deg=0.2, fresh_process=False, startup=False
    )
    monkeypatch.setattr(
        bench_run.BenchConfig, "quick_config", classmethod(lambda cls, **kw: replace(tiny, **kw))
    )
    out = tmp_path / "busy.json"
    argv = ["--quick", "--no-mujoco", "--no-baseline", "--busy", "1", "--json", str(out)]
    assert dev.main(argv) == 0
    stdout = capsys.readouterr().out
    assert "# python benchmarks/run.py --quick --busy 1" in stdout
    assert "CPU contention (--busy 1): 1 busy-loop helper" in stdout
    rep = json.loads(out.read_text(encoding="utf-8"))
    assert rep["config"]["busy"] == 1 and rep["scaling"]["busy"] == 1
    busy = rep["busy"]
    assert busy["processes"] == 1 and busy["during"] == "scaling" and len(busy["pids"]) == 1
    assert busy["wall_s"] > 0
    assert all(_gone(pid) for pid in busy["pids"])  # stopped and reaped


def test_busy_loops_spin_and_stop_on_keyboard_interrupt():
    BusyLoops = _dev_module("dev_contention").BusyLoops
    with pytest.raises(KeyboardInterrupt):
        with BusyLoops(2) as busy:
            assert len(busy.pids) == 2 and all(p.poll() is None for p in busy.procs)
            raise KeyboardInterrupt
    assert all(p.poll() is not None for p in busy.procs)
    assert all(_gone(pid) for pid in busy.pids)
    assert busy.summary()["processes"] == 2
    with BusyLoops(0) as none:  # starts nothing
        assert none.procs == []
    assert none.summary()["processes"] == 0


def test_time_cases_counts_an_exception_as_a_failure():
    case = bench_cases.baseline_case()

    def broken(_case):
        raise RuntimeError("kernel missing")

    t = time_cases(broken, [case], 2)
    assert len(t.seconds[0]) == 2
    res = t.results[0]
    assert not res.success and res.status == "error" and "kernel missing" in res.message
    with pytest.raises(RuntimeError):
        time_cases(broken, [case], 1, raise_errors=True)


def test_scaling_design_refines_the_paper_tail(paper):
    assert bench_cases.scaling_design(3) == paper.replace(name=bench_cases.scaling_design(3).name)
    d = bench_cases.scaling_design(12)
    f = 3 / 12
    assert [s.subsegments for s in d.segments] == [12, 12]
    assert 24 * (d.disk_to_joint_m + d.joint_to_disk_m) == pytest.approx(0.48)
    assert d.joint_limit_rad == pytest.approx(paper.joint_limit_rad * f)
    assert d.hole_radius_m == paper.hole_radius_m and d.spring_radius_m == paper.spring_radius_m
    for seg, ref in zip(d.segments, paper.segments, strict=True):
        assert seg.spring_stiffness_N_per_m == pytest.approx(ref.spring_stiffness_N_per_m / f)
    # every mass times f: the joint centers keep their total; the disks nearly (23 whole
    # disks and the lighter tip disk instead of 5 and the tip disk: +1.6 % here)
    assert d.arrays.joint_center_mass_kg.sum() == pytest.approx(6 * paper.joint_center_mass_kg)
    assert d.arrays.disk_mass_kg.sum() == pytest.approx(
        f * (23 * paper.disk_mass_kg + paper.tip_disk_mass_kg)
    )
    bent, straight = bench_cases.scaling_cases(12)
    assert bent.design is straight.design and bent.name == "2 x 12 bent"
    with pytest.raises(CommandError):
        bench_cases.scaling_case(3, "sideways")
