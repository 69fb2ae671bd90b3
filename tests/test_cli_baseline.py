"""``serpentail solve --json`` on the paper's baseline, key by key, against a stored run.

``tests/data/solve_paper_baseline_before_layout.json`` is the output of
``serpentail solve --json`` at commit 983bce6, before the package was split into layers.
The layout change must not change the answer: the same keys, in the same order, the same
strings and flags, and the same numbers.  Numbers are compared to 1e-9 (absolute, in
the printed units): quantities that are zero by symmetry come out as +-1e-17 depending on
the CPU's round-off, and nothing physical is that small.  Two keys say how the solver
got there, not what it found, and are left out: ``message`` (the phase that found it;
since the interior-point method, ``"converged (interior point)"``) and ``iterations``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

STORED = Path(__file__).parent / "data" / "solve_paper_baseline_before_layout.json"
#: Keys that describe the route to the answer, not the answer.
ROUTE_KEYS = ("message", "iterations")
#: Absolute tolerance on every number (deg, N, mm, J, N m, N m/rad).
ATOL = 1e-9


def _compare(path: str, stored, now) -> list[str]:
    """Return every difference between two JSON values, as ``path: stored != now``."""
    if isinstance(stored, dict):
        if not isinstance(now, dict) or list(stored) != list(now):
            return [f"{path}: keys {list(stored)} != {list(now) if isinstance(now, dict) else now}"]
        return [d for k in stored for d in _compare(f"{path}.{k}", stored[k], now[k])]
    if isinstance(stored, list):
        if not isinstance(now, list) or len(stored) != len(now):
            return [f"{path}: {stored} != {now}"]
        return [
            d
            for i, (a, b) in enumerate(zip(stored, now, strict=True))
            for d in _compare(f"{path}[{i}]", a, b)
        ]
    if isinstance(stored, bool) or isinstance(stored, str) or stored is None:
        return [] if stored == now else [f"{path}: {stored!r} != {now!r}"]
    if isinstance(now, bool) or not isinstance(now, int | float):
        return [f"{path}: {stored!r} != {now!r}"]
    return [] if now == pytest.approx(stored, abs=ATOL, rel=0) else [f"{path}: {stored} != {now}"]


def test_solve_json_of_the_paper_baseline_is_unchanged():
    proc = subprocess.run(
        [sys.executable, "-m", "serpentail.cli", "solve", "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    stored = json.loads(STORED.read_text(encoding="utf-8"))
    now = json.loads(proc.stdout)
    assert now["message"] == "converged (interior point)"
    for key in ROUTE_KEYS:
        stored[key] = now[key]
    assert _compare("$", stored, now) == []


def test_the_comparison_sees_a_changed_number_and_a_missing_key():
    stored = json.loads(STORED.read_text(encoding="utf-8"))
    changed = json.loads(STORED.read_text(encoding="utf-8"))
    changed["tensions_N"]["1-1"] += 1e-6
    del changed["energy_J"]
    assert len(_compare("$", stored, changed)) == 1
    changed = json.loads(STORED.read_text(encoding="utf-8"))
    changed["tensions_N"]["1-1"] += 1e-6
    (difference,) = _compare("$", stored, changed)
    assert difference.startswith("$.tensions_N.1-1: ")
    changed["tensions_N"]["1-1"] = stored["tensions_N"]["1-1"] + 0.5 * ATOL
    assert _compare("$", stored, changed) == []
