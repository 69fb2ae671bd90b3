"""``solve_inverse_path``: inverse solves along a path of targets, each warm-started.

Every step starts from the previous step's answer (its joint angles, tensions and
stops), so the commands follow the path continuously.  A step whose joint angles move
more than :data:`PATH_JUMP_RAD` from the previous step's is reported as a jump (the
tail changed branch); nothing is hidden.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..fileio import csv_text, write_atomic
from ..progress import Progress
from .result import InverseResult
from .solver import DEFAULT_TOLERANCE_M, solve_inverse

__all__ = ["InversePathResult", "solve_inverse_path", "PATH_JUMP_RAD", "PATH_KINDS"]

#: Consecutive steps whose joint angles differ by more than this (max-norm) [rad] are a
#: jump (about 3 deg; a 1 mm target step moves a joint by ~0.1 deg on the paper's tail).
PATH_JUMP_RAD = 0.05
#: Paths shorter than this show no progress bar.
PROGRESS_MIN_STEPS = 20
#: The path targets :func:`solve_inverse_path` accepts, and the shape of one step.
PATH_KINDS = {"tip_m": (3,), "com_m": (3,), "base_moment_Nm": (3,), "segment_ends_m": None}


@dataclass(frozen=True)
class InversePathResult:
    """Inverse solves along a path, one :class:`InverseResult` per step.

    Attributes
    ----------
    kind : str
        The target keyword (``"tip_m"``, ``"com_m"``, ...).
    targets : ndarray (K, ...)
        The path as given (SI).
    results : tuple of InverseResult (K,)
    jumps : ndarray of int
        Steps whose joint angles moved more than :data:`PATH_JUMP_RAD` from the step before.
    seconds : float
        Wall time of the whole path [s].
    """

    kind: str
    targets: np.ndarray = field(repr=False)
    results: tuple[InverseResult, ...] = field(repr=False)
    jumps: np.ndarray
    seconds: float = 0.0

    def __len__(self) -> int:
        return len(self.results)

    @property
    def commanded_lengths_m(self) -> np.ndarray:
        """(K, C) commands [m]."""
        return np.stack([r.commanded_lengths_m for r in self.results])

    @property
    def q(self) -> np.ndarray:
        """(K, 2N) joint angles of the equilibria [rad]."""
        return np.stack([r.equilibrium.q for r in self.results])

    @property
    def tensions_N(self) -> np.ndarray:
        """(K, C) tensions [N]."""
        return np.stack([r.equilibrium.tensions_N for r in self.results])

    @property
    def error_m(self) -> np.ndarray:
        """(K,) distance of each step from its target [m]."""
        return np.array([r.error_m for r in self.results])

    @property
    def success(self) -> np.ndarray:
        """(K,) bool: the step's target is met, certified and stable."""
        return np.array([r.success for r in self.results])

    @property
    def status(self) -> list[str]:
        """Status of every step."""
        return [r.status for r in self.results]

    def rows(self) -> list[dict]:
        """One flat dict per step (mm, N, deg): what the CSV holds."""
        out = []
        for k, r in enumerate(self.results):
            d = r.equilibrium.design
            row: dict = {"step": k, "status": r.status, "success": bool(r.success)}
            target = np.atleast_2d(r.target_m)
            achieved = np.atleast_2d(r.achieved_m)
            for j, (tp, ap) in enumerate(zip(target, achieved, strict=True)):
                sfx = "" if len(target) == 1 else f"_{j + 1}"
                for ax, tv, av in zip("xyz", tp, ap, strict=True):
                    row[f"target_{ax}{sfx}_mm"] = float(tv * 1e3)
                    row[f"achieved_{ax}{sfx}_mm"] = float(av * 1e3)
            row["error_mm"] = float(r.error_m * 1e3)
            for name, lc, t in zip(
                d.cable_names, r.commanded_lengths_m, r.equilibrium.tensions_N, strict=True
            ):
                row[f"L_{name}_mm"] = float(lc * 1e3)
                row[f"T_{name}_N"] = float(t)
            for name, v in zip(d.joint_names, np.degrees(r.equilibrium.q), strict=True):
                row[f"{name}_deg"] = float(v)
            row["stable"] = bool(r.equilibrium.stable)
            row["reached_cold"] = bool(r.reached_cold)
            row["jump"] = bool(k in set(self.jumps.tolist()))
            out.append(row)
        return out

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """CSV text of :meth:`rows`; written to ``path`` (atomically) when given."""
        text = csv_text(self.rows())
        if path is not None:
            _write(path, text)
        return text

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """JSON: the path's description and every step's full ``to_dict()``."""
        head = {
            "kind": self.kind,
            "steps": len(self.results),
            "seconds": self.seconds,
            "jumps": [int(k) for k in self.jumps],
        }
        steps = ",\n    ".join(json.dumps(r.to_dict()) for r in self.results)
        text = json.dumps(head, indent=2)[: -len("\n}")]
        text += f',\n  "results": [\n    {steps}\n  ]\n}}\n'
        if path is not None:
            _write(path, text)
        return text


def _write(path, text: str) -> None:
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(target, text)


def solve_inverse_path(
    design: TailDesign,
    *,
    initial=None,
    progress: bool | None = None,
    tolerance_m: float = DEFAULT_TOLERANCE_M,
    **kwargs,
) -> InversePathResult:
    """Solve the inverse along a path of targets, each step warm-started from the last.

    Parameters
    ----------
    design : TailDesign
    tip_m, com_m, base_moment_Nm : array_like (K, 3)
        One target per step (give exactly one of them, or ``segment_ends_m``).
    segment_ends_m : array_like (K, n_seg, 3)
    initial : InverseResult, StaticEquilibrium or array_like (2N,), optional
        Warm start of the first step.
    progress : bool or None
        Show a progress bar on stderr (default: only on a terminal, for paths of at least
        :data:`PROGRESS_MIN_STEPS` steps).
    tolerance_m : float
    **kwargs
        ``tip_axis`` (one direction for the whole path), ``tension_min_N``,
        ``tension_max_N``, ``prefer_cold``, ``tolerances``: as for
        :func:`serpentail.solve_inverse`.

    Returns
    -------
    InversePathResult
    """
    kinds = [k for k in PATH_KINDS if kwargs.get(k) is not None]
    if len(kinds) != 1:
        raise CommandError(
            f"give exactly one path of {', '.join(PATH_KINDS)}; got "
            f"{', '.join(kinds) if kinds else 'none'}"
        )
    kind = kinds[0]
    step_shape = PATH_KINDS[kind] or (design.n_segments, 3)
    try:
        path = np.asarray(kwargs.pop(kind), dtype=float)
    except (TypeError, ValueError):
        raise CommandError(f"{kind}: must be numbers, one {step_shape} target per step") from None
    if path.ndim != len(step_shape) + 1 or path.shape[1:] != step_shape or len(path) == 0:
        raise CommandError(
            f"{kind}: need shape (K, {', '.join(map(str, step_shape))}) with K >= 1, "
            f"got shape {path.shape}"
        )
    bar = Progress(len(path), "inverse path", progress, min_total=PROGRESS_MIN_STEPS)
    t0 = time.perf_counter()
    results: list[InverseResult] = []
    previous = initial
    for k, step in enumerate(path):
        res = solve_inverse(
            design, initial=previous, tolerance_m=tolerance_m, **{kind: step}, **kwargs
        )
        results.append(res)
        if res.equilibrium.success:
            previous = res
        bar.update(k + 1)
    q = np.stack([r.equilibrium.q for r in results])
    moved = np.max(np.abs(np.diff(q, axis=0)), axis=1) if len(q) > 1 else np.zeros(0)
    jumps = np.flatnonzero(moved > PATH_JUMP_RAD) + 1
    return InversePathResult(kind, path, tuple(results), jumps, time.perf_counter() - t0)
