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

from .params import KernelParams, kernel_params

__all__ = ["KernelParams", "kernel_params"]
