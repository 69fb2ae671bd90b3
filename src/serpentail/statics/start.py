"""Where a solve starts.

A warm start from a previous result, given joint angles, or the uniform-bend
configuration that best meets the commands (the paper's own guess).

Internal but stable API of the statics layer (the tests use it): :class:`Start`,
:func:`uniform_bend_start` and :func:`start_from`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..kernels import kernel_params
from ..kernels.guess import uniform_bend_guess_kernel
from .active_set import Candidate
from .equilibrium import StaticEquilibrium

__all__ = ["Start", "start_from", "uniform_bend_start"]


@dataclass(frozen=True)
class Start:
    """A start of the solver's phases.

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad] the phases start from.
    warm : Candidate or None
        The previous result's configuration and active set (taut cables, joints on
        stops) for the warm-start Newton phase; None without a previous result.
    cold : bool
        True for the uniform-bend start of a cold solve (no ``initial``): the solver
        then tries the interior-point method before Newton from the start
        (:func:`serpentail.statics.phases.walk`); a start given as angles, or one off a
        saddle, is tried by Newton first.
    """

    q: np.ndarray
    warm: Candidate | None = None
    cold: bool = False


def uniform_bend_start(design: TailDesign, lcmd: np.ndarray) -> np.ndarray:
    """Return the uniform-bend configuration that best meets the commands.

    The kinematic model of :func:`serpentail.solve_kinematic`, compiled, within the joint
    range; segments with a single cable start straight.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m].

    Returns
    -------
    ndarray (2N,)
        Joint angles [rad].
    """
    arr = design.arrays
    q, _ = uniform_bend_guess_kernel(
        np.ascontiguousarray(lcmd, dtype=float),
        kernel_params(design),
        np.asarray(arr.sub_segment, dtype=np.int64),
        np.asarray(arr.cable_segment, dtype=np.int64),
        design.n_segments,
    )
    return q


def start_from(design: TailDesign, lcmd: np.ndarray, initial) -> Start:
    """Return the start for ``solve_statics(..., initial=initial)``.

    Parameters
    ----------
    design : TailDesign
    lcmd : ndarray (C,)
        Commanded cable lengths [m], already checked.
    initial : StaticEquilibrium or array_like (2N,) or None
        A previous result (its configuration and active set), joint angles [rad], or
        None for :func:`uniform_bend_start`.

    Returns
    -------
    Start

    Raises
    ------
    CommandError
        ``initial`` belongs to a tail of another shape, or is not ``2N`` finite angles.
    """
    if initial is None:
        return Start(uniform_bend_start(design, lcmd), cold=True)
    if isinstance(initial, StaticEquilibrium):
        if initial.design.n_joints != design.n_joints or initial.design.n_cables != design.n_cables:
            raise CommandError("initial: the previous result belongs to a tail of another shape")
        warm = Candidate(initial.q.copy(), initial.taut.copy(), initial.stop_sign.copy(), 0)
        return Start(initial.q.copy(), warm)
    try:  # a copy: the kernels need a writeable array (results hold read-only ones)
        q0 = np.array(initial, dtype=float)
    except (TypeError, ValueError):
        raise CommandError(
            f"initial: need {design.n_joints} joint angles in rad or a previous result, "
            f"got {type(initial).__name__}"
        ) from None
    if q0.shape != (design.n_joints,) or not np.all(np.isfinite(q0)):
        raise CommandError(
            f"initial: need {design.n_joints} finite joint angles in rad, got {q0.shape}"
        )
    return Start(q0)
