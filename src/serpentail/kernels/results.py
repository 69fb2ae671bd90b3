"""What the compiled kernels return: named tuples, defined once, with shapes and units.

numba compiles :class:`typing.NamedTuple` classes like plain tuples: inside compiled code
a field access is a struct member read, so the kernels pass these between each other at
no cost, and they are cached on disk (``cache=True``) like any other type.  Only a result
handed back to Python pays a little for its class: numba builds it by calling the class,
about 0.5 us per named tuple (numba 0.68, measured on a 2-core machine).  Positional
unpacking keeps working, in the field order below, for callers written against the
earlier plain tuples.

Shapes use ``N`` subsegments, ``2N`` joints (chain order: beta_1, gamma_1, beta_2, ...),
``C`` cables and ``S`` steps of a sweep; SI units.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = [
    "Frames",
    "EnergyEval",
    "Loads",
    "ForceView",
    "CheckResult",
    "FinishResult",
    "NewtonResult",
    "InteriorResult",
    "ActiveSetResult",
    "ActiveSetGuess",
    "UniformBend",
    "SweepSteps",
    "WarmStep",
    "WarmSweep",
]


class Frames(NamedTuple):
    """Every body's frame at one configuration (:func:`.energy.frames_kernel`).

    Attributes
    ----------
    joint2base : ndarray (N, 3, 3)
        Orientation of joint center ``i`` in the base frame (R_jnt,i).
    disk2base : ndarray (N, 3, 3)
        Orientation of disk ``i`` (R_dsk,i).
    joint_center_m : ndarray (N, 3)
        Joint center positions p_jnt,i [m].
    disk_center_m : ndarray (N, 3)
        Disk center positions p_dsk,i [m].
    """

    joint2base: np.ndarray
    disk2base: np.ndarray
    joint_center_m: np.ndarray
    disk_center_m: np.ndarray


class EnergyEval(NamedTuple):
    """Energy, cable lengths and derivatives at one configuration.

    The result of :func:`.energy.evaluate_kernel`; the arrays beyond the requested order
    are zeros.

    Attributes
    ----------
    energy_J : float
        Potential ``V`` (gravity and springs) [J].
    grad : ndarray (2N,)
        ``dV/dq`` [N m/rad] (order >= 1).
    hess : ndarray (2N, 2N)
        ``d2V/dq2`` [N m/rad^2] (order 2).
    lengths_m : ndarray (C,)
        Cable lengths [m].
    jac : ndarray (C, 2N)
        ``dL_c/dq`` [m/rad] (order >= 1).
    cable_hess_blocks : ndarray (C, N, 2, 2)
        ``d2L_c/dq2`` of every subsegment's (beta, gamma) block [m/rad^2] (order 2); the
        cable Hessians are block diagonal.
    """

    energy_J: float
    grad: np.ndarray
    hess: np.ndarray
    lengths_m: np.ndarray
    jac: np.ndarray
    cable_hess_blocks: np.ndarray


class Loads(NamedTuple):
    """The loads on the mount and the pose summary of one configuration.

    :class:`serpentail.StaticEquilibrium` reports them under the same field names.

    In :class:`SweepSteps` every field has a leading step axis ``(S, ...)``.

    Attributes
    ----------
    base_force_N, base_moment_Nm : ndarray (3,)
        Total load of the tail on its mount, about the base origin (through the first
        joint, the first springs and the cable eyelets) [N, N m].
    joint1_force_N, joint1_moment_Nm : ndarray (3,)
        The part carried by the first universal joint (:func:`serpentail.base_wrench`).
    com_m : ndarray (3,)
        Center of mass of the tail [m] (the origin if it is massless).
    tip_position_m : ndarray (3,)
        Center of the last disk [m].
    tip_rotation : ndarray (3, 3)
        Orientation of the last disk in the base frame.
    """

    base_force_N: np.ndarray
    base_moment_Nm: np.ndarray
    joint1_force_N: np.ndarray
    joint1_moment_Nm: np.ndarray
    com_m: np.ndarray
    tip_position_m: np.ndarray
    tip_rotation: np.ndarray


class ForceView(NamedTuple):
    """The tip-to-base force recursion at one configuration (:func:`.loads.loads_kernel`).

    Attributes
    ----------
    moments_Nm : ndarray (2N,)
        Axis component of the internal moment at every joint (Eq. 10) [N m], as
        :func:`serpentail.model.loads.joint_moments`.
    loads : Loads
    """

    moments_Nm: np.ndarray
    loads: Loads


class CheckResult(NamedTuple):
    """The self-check of a candidate equilibrium (:func:`.check.check_kernel`).

    Attributes
    ----------
    residuals : ndarray (6,)
        In the order of :class:`serpentail.statics.equilibrium.Residuals`: equilibrium
        [N m], length error [m], slack violation [m], negative tension [N], negative stop
        reaction [N m], limit violation [rad].
    margin : float
        Smallest eigenvalue of the Lagrangian Hessian on the tangent space of the
        strongly active constraints [N m/rad^2] (``inf`` if that space is {0}).
    direction : ndarray (2N,)
        Its unit eigenvector in joint space (zeros if none).
    loads : Loads
    """

    residuals: np.ndarray
    margin: float
    direction: np.ndarray
    loads: Loads


class FinishResult(NamedTuple):
    """A converged candidate's multipliers and self-check (:func:`.check.finish_kernel`).

    Attributes
    ----------
    energy_J : float
        Potential at the candidate [J].
    lengths_m : ndarray (C,)
        Cable lengths [m].
    tensions_N : ndarray (C,)
        Cable tensions [N] (0 for slack cables).
    reactions_Nm : ndarray (2N,)
        Stop reaction magnitudes [N m] (0 for free joints).
    rule : int
        Tension rule code of :func:`.linalg.multipliers_kernel` (``RULE_*``).
    residuals, margin, direction, loads
        As :class:`CheckResult`.
    """

    energy_J: float
    lengths_m: np.ndarray
    tensions_N: np.ndarray
    reactions_Nm: np.ndarray
    rule: int
    residuals: np.ndarray
    margin: float
    direction: np.ndarray
    loads: Loads


class NewtonResult(NamedTuple):
    """Newton on the KKT equations for one active set (:func:`.newton.newton_kernel`).

    Attributes
    ----------
    q : ndarray (2N,)
        Last iterate [rad].
    t_active : ndarray (n_active,)
        Tensions of the active cables, in cable order [N].
    nit : int
        Iterations spent.
    status : int
        ``NEWTON_CONVERGED`` (0), ``NEWTON_FAILED`` (1) or ``NEWTON_HIT`` (2: a step
        reached the stop of free joint ``joint``, and ``q`` is on that stop).
    joint : int
        That joint, else -1.
    """

    q: np.ndarray
    t_active: np.ndarray
    nit: int
    status: int
    joint: int


class ActiveSetResult(NamedTuple):
    """The primal-dual active-set loop (:func:`.newton.active_set_kernel`).

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad].
    active : ndarray (C,) of bool
        Taut cables.
    stop_sign : ndarray (2N,) of int64
        +1 / -1 for joints on their upper / lower stop, else 0.
    ok : bool
        Whether a point meeting every complementarity condition was found.
    nit : int
        Newton iterations spent.
    """

    q: np.ndarray
    active: np.ndarray
    stop_sign: np.ndarray
    ok: bool
    nit: int


class InteriorResult(NamedTuple):
    """The interior-point method (:func:`.interior.interior_point_kernel`).

    Attributes
    ----------
    q : ndarray (2N,)
        Last iterate [rad], strictly inside the joint range.
    tensions_N : ndarray (C,)
        Cable multipliers at the last iterate [N], all positive.
    active : ndarray (C,) of bool
        Cables read off as taut.
    stop_sign : ndarray (2N,) of int64
        +1 / -1 for joints read off as on their upper / lower stop, else 0.
    status : int
        ``INTERIOR_CONVERGED`` (0) or ``INTERIOR_FAILED`` (1).
    nit : int
        Newton steps spent.
    mu_J : float
        Last barrier parameter [J].
    """

    q: np.ndarray
    tensions_N: np.ndarray
    active: np.ndarray
    stop_sign: np.ndarray
    status: int
    nit: int
    mu_J: float


class ActiveSetGuess(NamedTuple):
    """An active set read off a point (:func:`.newton.guess_active_set_kernel`).

    Attributes
    ----------
    active : ndarray (C,) of bool
        Cables guessed taut.
    stop_sign : ndarray (2N,) of int64
        +1 / -1 for joints guessed on their upper / lower stop, else 0.
    """

    active: np.ndarray
    stop_sign: np.ndarray


class UniformBend(NamedTuple):
    """The uniform-bend start (:func:`.guess.uniform_bend_guess_kernel`).

    Attributes
    ----------
    q : ndarray (2N,)
        Joint angles [rad], clipped to the joint range.
    ok : bool
        False when a segment has fewer than two cables (no uniform bend is defined; its
        angles are then 0).
    """

    q: np.ndarray
    ok: bool


class SweepSteps(NamedTuple):
    """Per-step arrays of a warm sweep (:func:`.sweep.warm_sweep_kernel`), one row per step.

    Attributes
    ----------
    q : ndarray (S, 2N)
        Joint angles [rad].
    taut : ndarray (S, C) of bool
    stop_sign : ndarray (S, 2N) of int64
    tensions_N : ndarray (S, C)
    reactions_Nm : ndarray (S, 2N)
        Stop reaction magnitudes [N m].
    residuals : ndarray (S, 6)
        As :class:`CheckResult`.
    margin : ndarray (S,)
        Stability margin [N m/rad^2].
    energy_J : ndarray (S,)
    lengths_m : ndarray (S, C)
    rule : ndarray (S,) of int64
        Tension rule codes.
    nit : ndarray (S,) of int64
        Newton iterations of each step.
    loads : Loads
        Each field with a leading step axis: ``(S, 3)``, ``tip_rotation`` ``(S, 3, 3)``.
    """

    q: np.ndarray
    taut: np.ndarray
    stop_sign: np.ndarray
    tensions_N: np.ndarray
    reactions_Nm: np.ndarray
    residuals: np.ndarray
    margin: np.ndarray
    energy_J: np.ndarray
    lengths_m: np.ndarray
    rule: np.ndarray
    nit: np.ndarray
    loads: Loads


class WarmSweep(NamedTuple):
    """How far a warm sweep got (:func:`.sweep.warm_sweep_kernel`).

    Attributes
    ----------
    done : int
        Steps solved and verified (the first ``done`` rows of ``steps``).
    steps : SweepSteps
        Rows from ``done`` on are undefined.
    """

    done: int
    steps: SweepSteps


class WarmStep(NamedTuple):
    """One warm solve and its self-check in one call (:func:`.sweep.warm_step_kernel`).

    Attributes
    ----------
    converged : bool
        The active-set loop converged; when False, the fields after ``nit`` are zeros.
    q : ndarray (2N,)
        Joint angles [rad].
    taut : ndarray (C,) of bool
    stop_sign : ndarray (2N,) of int64
    nit : int
        Newton iterations.
    energy_J : float
    lengths_m : ndarray (C,)
    tensions_N : ndarray (C,)
    reactions_Nm : ndarray (2N,)
        Stop reaction magnitudes [N m].
    rule : int
        Tension rule code.
    residuals : ndarray (6,)
        As :class:`CheckResult`.
    margin : float
        Stability margin [N m/rad^2].
    loads_flat : ndarray (27,)
        The fields of :class:`Loads` one after the other: ``base_force_N``,
        ``base_moment_Nm``, ``joint1_force_N``, ``joint1_moment_Nm``, ``com_m``,
        ``tip_position_m`` (3 each) and ``tip_rotation`` (9, row by row); one array to
        return instead of seven (each returned array costs the caller ~0.4 us).
    """

    converged: bool
    q: np.ndarray
    taut: np.ndarray
    stop_sign: np.ndarray
    nit: int
    energy_J: float
    lengths_m: np.ndarray
    tensions_N: np.ndarray
    reactions_Nm: np.ndarray
    rule: int
    residuals: np.ndarray
    margin: float
    loads_flat: np.ndarray
