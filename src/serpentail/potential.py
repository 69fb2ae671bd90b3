"""Total potential energy of the tail (gravity plus springs) and the Lagrangian Hessian.

This is the energy view of the statics: equilibria are the KKT points of
``min V(q)`` subject to ``L_c(q) <= L_c,cmd`` and ``|q| <= limit`` (MODEL_NOTES).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cables import cable_pieces
from .design import TailDesign
from .gravity import gravity_energy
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
        blocks = np.einsum("c,cnij->nij", tensions_N, self.cable_hess_blocks)
        out = self.hess.copy()
        n = blocks.shape[0]
        for i in range(n):
            out[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] += blocks[i]
        return out


def potential_energy(design: TailDesign, q: np.ndarray) -> np.ndarray:
    """Gravity plus spring potential, ``(...)`` [J], batched over ``q`` ``(..., 2N)``."""
    pose = forward_kinematics(design, q)
    return gravity_energy(design, pose) + spring_energy(design, q)


def evaluate(design: TailDesign, q: np.ndarray, order: int = 2) -> Evaluation:
    """Energy, cable lengths and exact derivatives at one configuration ``q`` (2N,)."""
    q = np.asarray(q, dtype=float)
    pose = forward_kinematics(design, q)
    order_g = gravity_energy(design, pose, order=order)
    order_s = spring_energy(design, q, order=order)
    pieces = cable_pieces(design, q, order=order)
    energy = float(order_g[0] + order_s[0])
    grad = order_g[1] + order_s[1]
    hess = order_g[2] + np.diag(order_s[2]) if order >= 2 else None
    lengths = pieces.length_m.sum(axis=-1)
    jac = pieces.grad_m.reshape(pieces.grad_m.shape[0], -1)
    return Evaluation(energy, grad, hess, lengths, jac, pieces.hess_m)
