"""Compiled (numba) kernels of the numerical core, single configuration, no temporaries.

The numpy modules (:mod:`serpentail.model.kinematics`, :mod:`serpentail.model.cables`,
:mod:`serpentail.model.springs`, :mod:`serpentail.model.gravity`,
:mod:`serpentail.model.loads`) are the batched reference implementations; these kernels
compute the same quantities for one configuration at a time, fast enough for a solver
loop, and are tested against them (tests/test_kernels.py).  Why numba:
docs/performance.md.

Every kernel takes the design as the named tuple :class:`KernelParams` of
:func:`kernel_params` and returns its results as the named tuples of
:mod:`serpentail.kernels.results`.  Kernels are compiled on first use and cached on disk
(``cache=True``), so only the very first call
after installation pays the compilation.
"""

import contextlib
import functools
from pathlib import Path

from .linalg import LAPACK_MIN_SIZE
from .params import KernelParams, kernel_params
from .results import (
    ActiveSetGuess,
    ActiveSetResult,
    CheckResult,
    EnergyEval,
    FinishResult,
    ForceView,
    Frames,
    Loads,
    NewtonResult,
    SweepSteps,
    UniformBend,
    WarmStep,
    WarmSweep,
)

__all__ = [
    "KernelParams",
    "kernel_params",
    "compiled_on_disk",
    "blas_threads_for",
    "ActiveSetGuess",
    "ActiveSetResult",
    "CheckResult",
    "EnergyEval",
    "FinishResult",
    "ForceView",
    "Frames",
    "Loads",
    "NewtonResult",
    "SweepSteps",
    "UniformBend",
    "WarmStep",
    "WarmSweep",
]


@functools.cache
def _blas_controller():
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()  # the BLAS libraries loaded by numpy, scipy and numba


def blas_threads_for(n_joints: int):
    """Return the context in which a solve of ``n_joints`` joints runs.

    BLAS is limited to one thread when the kernels call LAPACK (more than
    :data:`LAPACK_MIN_SIZE` joints); otherwise the context does nothing.

    The matrices are too small for BLAS threads to pay: on a loaded 2-core machine
    OpenBLAS threads made a 2 x 48-subsegment solve 100 times slower
    (docs/performance.md).  The limit is set for the solve only and then restored.
    """
    if n_joints <= LAPACK_MIN_SIZE:
        return contextlib.nullcontext()
    return _one_blas_thread()


@functools.cache
def _blas_libraries() -> tuple:
    """Return the controllers of the loaded BLAS libraries (threadpoolctl), found once."""
    return tuple(lc for lc in _blas_controller().lib_controllers if lc.user_api == "blas")


@contextlib.contextmanager
def _one_blas_thread():
    """Limit every BLAS library to one thread, and restore each one's count after.

    What ``ThreadpoolController.limit(limits=1, user_api="blas")`` does, through the
    libraries' own ``get_num_threads`` / ``set_num_threads``, in a fraction of its time
    (``limit`` looks every library up again on each call; ``serpentail bench`` reports
    the cost per solve under "Scaling").
    """
    libs = _blas_libraries()
    before = [lc.get_num_threads() for lc in libs]
    try:
        for lc, n in zip(libs, before, strict=True):
            if n != 1:
                lc.set_num_threads(1)
        yield
    finally:
        for lc, n in zip(libs, before, strict=True):
            if n != 1:
                lc.set_num_threads(n)


def compiled_on_disk() -> bool | None:
    """Tell whether the kernels' compiled code is cached next to them.

    True if it is, False if not yet, None if unknown (the package directory is
    read-only, so numba caches elsewhere).
    """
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
