"""The small quadratic program of one inverse step: least tensions that meet a linear target.

``min 1/2 |x|^2  s.t.  A x = b,  lo <= x <= hi``, with ``x`` the cable tensions (C,) [N].
When no ``x`` within the bounds meets ``A x = b`` (the target is out of reach in this
linearisation), the answer is the least-squares one, ``min |A x - b|`` within the bounds,
and among those the smallest ``|x|``.  An active-set method on the bounds: the free
tensions are the minimum-norm (least-squares) solution given the fixed ones; a bound is
added when it is crossed and released when its multiplier has the wrong sign.
"""

from __future__ import annotations

import numpy as np

__all__ = ["least_tensions"]

#: Relative residual below which ``A x = b`` counts as met by the free tensions.
CONSISTENT_RTOL = 1e-10


def least_tensions(
    a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Solve the step's program (module docstring).

    Parameters
    ----------
    a : ndarray (m, C)
    b : ndarray (m,)
    lo, hi : ndarray (C,)
        Bounds (``hi`` may be ``inf``).

    Returns
    -------
    x : ndarray (C,)
        Tensions within the bounds.
    at_bound : ndarray (C,) of int
        -1 at ``lo``, +1 at ``hi``, 0 free.
    """
    n = a.shape[1]
    fixed = np.zeros(n, dtype=np.int64)
    x = np.clip(np.zeros(n), lo, hi)
    scale = max(float(np.linalg.norm(b)), 1e-300)
    for _ in range(4 * n + 4):
        free = fixed == 0
        x = np.where(fixed < 0, lo, np.where(fixed > 0, hi, x))
        rhs = b - a[:, ~free] @ x[~free]
        if free.any():
            x[free] = np.linalg.lstsq(a[:, free], rhs, rcond=None)[0]
        over_lo, over_hi = free & (x < lo), free & (x > hi)
        if over_lo.any() or over_hi.any():
            fixed[over_lo], fixed[over_hi] = -1, 1
            continue
        if not (~free).any():
            break
        resid = a @ x - b
        if np.linalg.norm(resid) <= CONSISTENT_RTOL * scale:  # min |x| s.t. A x = b
            nu = np.linalg.lstsq(a[:, free].T, x[free], rcond=None)[0] if free.any() else 0
            grad = x - a.T @ nu
        else:  # min |A x - b|
            grad = a.T @ resid
        release = ((fixed < 0) & (grad < 0)) | ((fixed > 0) & (grad > 0))
        if not release.any():
            break
        worst = np.flatnonzero(release)[np.argmax(np.abs(grad[release]))]
        fixed[worst] = 0
    return np.clip(x, lo, hi), fixed
