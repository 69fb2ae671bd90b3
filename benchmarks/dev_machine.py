"""The detailed machine of a developer run: git commit, BLAS libraries, thread variables.

:func:`machine_details` adds to :func:`serpentail.bench.machine.machine_info` what a
developer comparing runs of a checkout needs: the commit and whether the tree is clean
(read-only git calls), numpy's BLAS, every BLAS library loaded and its threads
(threadpoolctl), and the thread variables set.  :func:`machine_lines` prints them.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np

__all__ = ["THREAD_ENV", "machine_details", "machine_lines"]

#: Environment variables that set the threads of BLAS / LAPACK (reported per run).
THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _git(*args: str) -> str | None:
    """Output of a read-only git command in this checkout, or None."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "--no-optional-locks", "-C", str(here), *args],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


def _blas() -> str | None:
    """numpy's BLAS library and version, e.g. ``"scipy-openblas 0.3.31.188.0"``."""
    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    except Exception:  # older numpy, or a build without this information
        return None
    return f"{blas.get('name', 'unknown')} {blas.get('version', '')}".strip()


def _blas_pools() -> list[dict] | None:
    """Every BLAS library loaded in the process and its threads (threadpoolctl): numpy
    and scipy each ship their own OpenBLAS, and the compiled kernels call LAPACK through
    scipy's; ``loaded_by`` is the package folder it comes from.  None when unreadable."""
    try:
        from threadpoolctl import threadpool_info

        info = threadpool_info()
    except Exception:
        return None
    return [
        {
            "loaded_by": os.path.basename(os.path.dirname(str(i.get("filepath", "")))).split(
                ".libs"
            )[0],
            "library": os.path.basename(str(i.get("filepath", ""))),
            "prefix": i.get("prefix"),
            "internal_api": i.get("internal_api"),
            "version": i.get("version"),
            "num_threads": i.get("num_threads"),
        }
        for i in info
        if i.get("user_api") == "blas"
    ]


def machine_details() -> dict:
    """``git_commit``, ``git_dirty``, ``blas``, ``blas_pools`` and ``thread_env``."""
    commit = _git("rev-parse", "--short", "HEAD")
    status = _git("status", "--porcelain")
    return {
        "git_commit": (commit.strip() or None) if commit is not None else None,
        "git_dirty": None if status is None else bool(status.strip()),
        "blas": _blas(),
        "blas_pools": _blas_pools(),
        "thread_env": {k: os.environ[k] for k in THREAD_ENV if k in os.environ},
    }


def machine_lines(report: dict) -> list[str]:
    """The machine block's lines on BLAS, its threads and the busy loops."""
    mach = report["machine"]
    env = mach.get("thread_env")
    threads = (
        ", ".join(f"{k}={v}" for k, v in env.items())
        if env
        else "no thread variable set (" + ", ".join(THREAD_ENV) + ")"
    )
    lines = [f"blas       {mach.get('blas') or 'unknown'}; {threads}"]
    pools = mach.get("blas_pools")
    if pools:
        lines.append(
            "blas pools "
            + ", ".join(
                f"{p['loaded_by']}'s {p['prefix']} {p['version']} ({p['num_threads']} threads)"
                for p in pools
            )
        )
    lines.append(
        f"busy       {(report.get('busy') or {}).get('processes', 0)} busy-loop helper "
        "process(es) during the scaling section (--busy)"
    )
    return lines
