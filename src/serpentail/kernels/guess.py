"""Compiled uniform-bend start: the kinematic model of Sec. 4.1, segment by segment.

The same problem as :func:`serpentail.model.kinematic_model.solve_kinematic` with every cable of
a segment used in least squares: segment ``j`` bends by one ``(beta_j, gamma_j)`` in every
subsegment, the segments before it are already solved and those after it are straight.
A damped Gauss-Newton iteration (two unknowns) solves each segment.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .energy import GRADIENT, _cables
from .results import UniformBend

__all__ = ["uniform_bend_guess_kernel"]


@njit(cache=True)
def uniform_bend_guess_kernel(lcmd, params, sub_segment, cable_segment, n_segments):
    """Find the joint angles ``(2N,)`` [rad] of the uniform bend that best meets ``lcmd``.

    Parameters
    ----------
    lcmd : ndarray (C,)
        Commanded lengths [m].
    params : KernelParams
    sub_segment : ndarray (N,) of int64
        Segment of every subsegment (0-based).
    cable_segment : ndarray (C,) of int64
        Segment of every cable (0-based).
    n_segments : int

    Returns
    -------
    UniformBend
    """
    n = sub_segment.shape[0]
    n_c = lcmd.shape[0]
    lim = params.joint_limit_rad
    q = np.zeros(2 * n)
    lengths = np.empty(n_c)
    jac = np.empty((n_c, 2 * n))
    blocks = np.empty((0, 0, 2, 2))
    ok = True
    for j in range(n_segments):
        n_used = 0
        for c in range(n_c):
            if cable_segment[c] == j:
                n_used += 1
        if n_used < 2:
            ok = False
            continue
        x0, x1 = 0.0, 0.0
        best = (0.0, 0.0, np.inf, 0.0, 0.0, 0.0, 0.0, 0.0)
        damping = 1e-6
        for _ in range(100):
            for i in range(n):
                if sub_segment[i] == j:
                    q[2 * i], q[2 * i + 1] = x0, x1
            lengths[:] = 0.0
            jac[:, :] = 0.0
            _cables(q, params, lengths, jac, blocks, GRADIENT)
            a00 = a01 = a11 = b0 = b1 = 0.0
            cost = 0.0
            for c in range(n_c):
                if cable_segment[c] != j:
                    continue
                r = lengths[c] - lcmd[c]
                g0 = g1 = 0.0
                for i in range(n):
                    if sub_segment[i] == j:
                        g0 += jac[c, 2 * i]
                        g1 += jac[c, 2 * i + 1]
                a00 += g0 * g0
                a01 += g0 * g1
                a11 += g1 * g1
                b0 -= g0 * r
                b1 -= g1 * r
                cost += r * r
            if cost < best[2]:  # accept the step (Levenberg-Marquardt)
                best = (x0, x1, cost, a00, a01, a11, b0, b1)
                damping = max(damping * 0.3, 1e-12)
            else:  # reject it: back to the best point, more damping
                damping *= 10.0
            if best[2] < 1e-26 or damping > 1e8:
                break
            x0, x1, _, a00, a01, a11, b0, b1 = best
            d = damping * max(a00, a11, 1e-30)
            det = (a00 + d) * (a11 + d) - a01 * a01
            if det <= 0.0:
                break
            s0 = ((a11 + d) * b0 - a01 * b1) / det
            s1 = ((a00 + d) * b1 - a01 * b0) / det
            if abs(s0) + abs(s1) < 1e-15:
                break
            x0 += s0
            x1 += s1
        for i in range(n):
            if sub_segment[i] == j:
                q[2 * i], q[2 * i + 1] = best[0], best[1]
    for k in range(2 * n):
        q[k] = min(max(q[k], -lim), lim)
    return UniformBend(q, ok)
