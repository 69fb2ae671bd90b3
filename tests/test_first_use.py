"""The first use: what a solve compiles, and the bench row that times it.

Compile times are measured by ``serpentail bench`` (its start-up section), never asserted
here; these tests check what makes them short and the measurement's setup.
"""

from __future__ import annotations

import json
import subprocess
import sys

from serpentail.bench.startup import FIRST_USE_TARGET_S, startup_env, time_first_use

#: Solves the paper's tail straight, bent and through a short sweep, then prints the
#: number of compiled signatures of every kernel called from Python.
PROBE = r"""
import json
import serpentail as st
from serpentail.kernels import check, guess, interior, newton, sweep
d = st.TailDesign.paper()
eq = st.solve_statics(d, st.straight_cable_lengths(d))
bent = st.cable_lengths(d, st.uniform_bend(d, [20.0, 20.0], [0.0, 0.0]))
st.solve_statics(d, bent)
st.solve_statics(d, bent, initial=eq)
steps = [st.cable_lengths(d, st.uniform_bend(d, [b, b], [0.0, 0.0])) for b in (0.0, 5.0, 10.0)]
st.sweep(d, steps, progress=False)
kernels = {
    "uniform_bend_guess_kernel": guess.uniform_bend_guess_kernel,
    "interior_point_kernel": interior.interior_point_kernel,
    "active_set_kernel": newton.active_set_kernel,
    "finish_kernel": check.finish_kernel,
    "warm_sweep_kernel": sweep.warm_sweep_kernel,
    "warm_step_kernel": sweep.warm_step_kernel,
}
print(json.dumps({k: [str(s) for s in f.signatures] for k, f in kernels.items()}))
"""

#: The same solves, then every compiled kernel of serpentail.kernels with its number of
#: signatures.
PROBE_ALL = r"""
import importlib, json, pkgutil
import serpentail as st
import serpentail.kernels as K
d = st.TailDesign.paper()
eq = st.solve_statics(d, st.straight_cable_lengths(d))
bent = st.cable_lengths(d, st.uniform_bend(d, [20.0, 20.0], [0.0, 0.0]))
st.solve_statics(d, bent, initial=eq)
counts = {}
for m in pkgutil.iter_modules(K.__path__):
    mod = importlib.import_module("serpentail.kernels." + m.name)
    for key, v in vars(mod).items():
        if hasattr(v, "overloads") and v.__module__ == mod.__name__:
            counts[m.name + "." + key] = len(v.signatures)
print(json.dumps(counts))
"""


def test_every_solve_kernel_has_one_specialisation():
    # the Python callers pass the same dtypes and contiguity on every path (cold, warm,
    # sweep), so numba compiles (or loads) each kernel once
    proc = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", PROBE],
        capture_output=True,
        text=True,
        timeout=1200,
        env=startup_env(),
    )
    assert proc.returncode == 0, proc.stderr
    sigs = json.loads(proc.stdout.strip().splitlines()[-1])
    for name, found in sigs.items():
        assert len(found) == 1, (name, found)


def test_no_kernel_compiles_twice(tmp_path):
    # a literal integer argument (``n_seen = 0``) once made numba compile
    # active_set_decision a second time, with its whole call tree; an empty cache of its
    # own, because kernels loaded from the cache list no signatures for their callees
    env = dict(startup_env(), NUMBA_CACHE_DIR=str(tmp_path))
    proc = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", PROBE_ALL],
        capture_output=True,
        text=True,
        timeout=1800,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    counts = json.loads(proc.stdout.strip().splitlines()[-1])
    assert {k: n for k, n in counts.items() if n > 1} == {}
    assert counts["newton.active_set_decision"] == 1


def test_first_use_row_starts_from_an_empty_cache():
    # the command sees an existing, empty NUMBA_CACHE_DIR of its own
    code = (
        "import os, sys; d = os.environ['NUMBA_CACHE_DIR']; "
        "sys.exit(0 if os.path.isdir(d) and not os.listdir(d) else 3)"
    )
    row = time_first_use([sys.executable, "-c", code])
    assert row["ok"], row["error"]
    assert row["target_s"] == FIRST_USE_TARGET_S
    assert row["wall_s"] > 0
    assert row["cpu_s"] is None or row["cpu_s"] >= 0
    assert "NUMBA_CACHE_DIR" in row["command"]


def test_first_use_row_reports_a_failure():
    row = time_first_use([sys.executable, "-c", "import sys; sys.exit(2)"])
    assert not row["ok"] and row["error"].startswith("exit 2")
