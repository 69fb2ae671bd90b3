"""Energy, cable lengths and their exact derivatives at one configuration (compiled).

The single-configuration view a Newton step needs: computed by the compiled kernel
:func:`serpentail.kernels.energy.evaluate_kernel`, tested against the batched numpy
references of :mod:`serpentail.model` (gravity, springs, cables).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..kernels import kernel_params
from ..kernels.energy import evaluate_kernel, lagrangian_hessian_kernel

__all__ = ["Evaluation", "evaluate"]


@dataclass(frozen=True)
class Evaluation:
    """Everything a Newton step needs at one configuration (single, unbatched).

    Attributes
    ----------
    energy_J : float
    grad : ndarray (2N,)  [N m/rad]
    hess : ndarray (2N, 2N)  [N m/rad^2]   Hessian of V
    lengths_m : ndarray (C,)
    jac : ndarray (C, 2N)  [m/rad]
    cable_hess_blocks : ndarray (C, N, 2, 2)  [m/rad^2]  per-subsegment Hessian of L_c
    """

    energy_J: float
    grad: np.ndarray
    hess: np.ndarray | None
    lengths_m: np.ndarray
    jac: np.ndarray
    cable_hess_blocks: np.ndarray | None

    def lagrangian_hessian(self, tensions_N: np.ndarray) -> np.ndarray:
        """``d2V/dq2 + sum_c T_c d2L_c/dq2``, shape (2N, 2N)."""
        return lagrangian_hessian_kernel(
            self.hess, self.cable_hess_blocks, np.asarray(tensions_N, dtype=float)
        )


def evaluate(design: TailDesign, q: np.ndarray, order: int = 2) -> Evaluation:
    """Energy, cable lengths and exact derivatives at one configuration ``q`` (2N,).

    Computed by the compiled kernel :func:`serpentail.kernels.energy.evaluate_kernel`
    (the closed forms of :mod:`serpentail.model.gravity`, :mod:`serpentail.model.springs` and
    :mod:`serpentail.model.cables`, which are the batched numpy references it is tested
    against).  ``hess`` and ``cable_hess_blocks`` are None for ``order`` < 2.
    """
    q = np.ascontiguousarray(q, dtype=float)
    if q.shape != (design.n_joints,):
        raise ValueError(f"q must have {design.n_joints} joint angles, got shape {q.shape}")
    ev = evaluate_kernel(q, kernel_params(design), order)
    hess, blocks = (ev.hess, ev.cable_hess_blocks) if order >= 2 else (None, None)
    return Evaluation(float(ev.energy_J), ev.grad, hess, ev.lengths_m, ev.jac, blocks)
