"""Total potential energy of the tail (gravity plus springs) and the Lagrangian Hessian.

This is the energy view of the statics: equilibria are the KKT points of
``min V(q)`` subject to ``L_c(q) <= L_c,cmd`` and ``|q| <= limit`` (MODEL_NOTES).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .design import TailDesign
from .gravity import gravity_energy
from .kernels import kernel_params
from .kernels.energy import evaluate_kernel, lagrangian_hessian_kernel
from .kinematics import forward_kinematics
from .springs import spring_energy

__all__ = ["Evaluation", "evaluate", "potential_energy"]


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


def potential_energy(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """Gravity plus spring potential, ``(...)`` [J], batched over ``q`` ``(..., 2N)``."""
    pose = forward_kinematics(design, q)
    return gravity_energy(design, pose) + spring_energy(design, q)


def evaluate(design: TailDesign, q: np.ndarray, order: int = 2) -> Evaluation:
    """Energy, cable lengths and exact derivatives at one configuration ``q`` (2N,).

    Computed by the compiled kernel :func:`serpentail.kernels.energy.evaluate_kernel`
    (the closed forms of :mod:`serpentail.gravity`, :mod:`serpentail.springs` and
    :mod:`serpentail.cables`, which are the batched numpy references it is tested
    against).  ``hess`` and ``cable_hess_blocks`` are None for ``order`` < 2.
    """
    q = np.ascontiguousarray(q, dtype=float)
    if q.shape != (design.n_joints,):
        raise ValueError(f"q must have {design.n_joints} joint angles, got shape {q.shape}")
    energy, grad, hess, lengths, jac, blocks = evaluate_kernel(q, kernel_params(design), order)
    if order < 2:
        hess = blocks = None
    return Evaluation(float(energy), grad, hess, lengths, jac, blocks)
