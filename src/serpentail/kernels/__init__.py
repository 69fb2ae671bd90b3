"""Compiled (numba) kernels of the numerical core, single configuration, no temporaries.

The numpy modules (:mod:`serpentail.kinematics`, :mod:`serpentail.cables`,
:mod:`serpentail.springs`, :mod:`serpentail.gravity`, :mod:`serpentail.loads`) are the
batched reference implementations; these kernels compute the same quantities for one
configuration at a time, fast enough for a solver loop, and are tested against them
(tests/test_kernels.py).  Why numba: docs/performance.md.

Every kernel takes the design as the flat tuple of :func:`kernel_params`.  Kernels are
compiled on first use and cached on disk (``cache=True``), so only the very first call
after installation pays the compilation.
"""

from pathlib import Path

from .params import KernelParams, kernel_params

__all__ = ["KernelParams", "kernel_params", "compiled_on_disk"]


def compiled_on_disk() -> bool | None:
    """Whether the kernels' compiled code is cached next to them (True), not yet (False),
    or unknown (None: the package directory is read-only, so numba caches elsewhere)."""
    cache = Path(__file__).parent / "__pycache__"
    if any(cache.glob("newton.active_set_kernel-*.nbi")):
        return True
    try:
        cache.mkdir(exist_ok=True)
        probe = cache / ".serpentail-write-probe"
        probe.touch()
        probe.unlink()
    except OSError:
        return None
    return False
