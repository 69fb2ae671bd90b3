"""The machine a benchmark ran on, in short: numbers without it are meaningless.

:func:`machine_info` reports the platform, the CPU model and cores, the load average and
the versions of Python and of the numerical stack (read from the installed packages'
metadata, without importing them).  The detailed introspection of a developer's checkout
(git commit, BLAS libraries and their threads) is in ``benchmarks/`` of the repository.
"""

from __future__ import annotations

import os
import platform
from importlib import metadata

import numpy as np

from .._version import __version__

__all__ = ["machine_info", "cpu_model", "load_average", "package_version"]


def cpu_model() -> str:
    """Read the CPU's model name (``/proc/cpuinfo``; elsewhere :func:`platform.processor`).

    Returns
    -------
    str
        E.g. ``"AMD EPYC"``; ``"unknown"`` when nothing tells.
    """
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def load_average() -> list[float] | None:
    """Read the 1-, 5- and 15-minute load averages, rounded, or None where unknown.

    Returns
    -------
    list of float or None
    """
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def package_version(name: str) -> str | None:
    """Read the installed version of a distribution from its metadata (no import).

    Parameters
    ----------
    name : str
        The distribution, e.g. ``"numba"``.

    Returns
    -------
    str or None
        None when it is not installed.
    """
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def machine_info() -> dict:
    """Describe the machine: platform, CPU, cores, load, Python and the numerical stack.

    Returns
    -------
    dict
        ``platform``, ``machine``, ``cpu``, ``cores``, ``usable_cores``,
        ``load_average``, ``python``, ``serpentail``, ``numpy``, ``scipy``, ``numba`` and
        ``mujoco`` (None when not installed).
    """
    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "load_average": load_average(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "serpentail": __version__,
        "numpy": np.__version__,
        "scipy": package_version("scipy"),
        "numba": package_version("numba"),
        "mujoco": package_version("mujoco"),
    }
