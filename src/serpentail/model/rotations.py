"""Elementary rotations, batched over leading axes (radians)."""

from __future__ import annotations

import numpy as np


def rot_y(angle: np.ndarray) -> np.ndarray:
    """Rotation about y by ``angle`` [rad]; shape ``(..., 3, 3)`` (Eq. 1, corrected)."""
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(np.shape(angle) + (3, 3))


def rot_x(angle: np.ndarray) -> np.ndarray:
    """Rotation about x by ``angle`` [rad]; shape ``(..., 3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(np.shape(angle) + (3, 3))


def rot_y_derivatives(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``R_y``, ``dR_y/dangle`` and ``d2R_y/dangle2``, each ``(..., 3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    shape = np.shape(angle) + (3, 3)
    r = np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(shape)
    d1 = np.stack([-s, z, c, z, z, z, -c, z, -s], axis=-1).reshape(shape)
    d2 = np.stack([-c, z, -s, z, z, z, s, z, -c], axis=-1).reshape(shape)
    return r, d1, d2


def rot_x_derivatives(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``R_x``, ``dR_x/dangle`` and ``d2R_x/dangle2``, each ``(..., 3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    shape = np.shape(angle) + (3, 3)
    r = np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(shape)
    d1 = np.stack([z, z, z, z, -s, -c, z, c, -s], axis=-1).reshape(shape)
    d2 = np.stack([z, z, z, z, -c, s, z, -s, -c], axis=-1).reshape(shape)
    return r, d1, d2
