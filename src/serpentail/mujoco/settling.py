"""Static equilibrium found by MuJoCo: simulate the exported tail with damping until it rests.

This is an independent check of :func:`serpentail.solve_statics`: the springs, gravity and
cable routing are evaluated by MuJoCo (spatial tendons through sites, its own Newton-Euler
dynamics), the cables are MuJoCo's unilateral tendon limits and the stops its joint
limits.  Only the *result* goes through serpentail's self-check
(:func:`serpentail.statics.verification.verify`), so that it carries the same fields as an exact
solve.

The settling model
------------------
An equilibrium does not depend on inertia or damping, so :func:`settle` is free to choose
them for fast, chatter-free settling (see ``docs/mujoco.md``):

* **Heavy rotors.**  Every joint gets an armature (rotor inertia) proportional to its
  spring stiffness, ``a_m = kappa * K_m``, where ``K_m`` is MuJoCo's spring stiffness of
  joint ``m`` in the straight tail and ``kappa`` makes every armature at least
  ``SettleOptions.armature_ratio`` times the largest joint inertia of the bodies.  The
  dynamics are then nearly mass-matrix-free: every mode has a similar frequency, and the
  light distal bodies can no longer bounce off the stiff cable limits (which otherwise
  end in a chattering limit cycle).
* **Damping.**  Joint damping ``c_m = 2 zeta (a_m + M_mm) / T0`` with ``T0 = sqrt(kappa)``
  (the time unit of the settling model) and ``zeta = SettleOptions.damping_ratio``.
* **Time step** ``SettleOptions.step_fraction * T0``; the cable and stop constraints use
  ``solref = (2 dt, 1)`` and ``solimp = (0.9999, 0.9999, ...)``, the hardest MuJoCo allows.

What remains of MuJoCo's soft constraints is a stretch of each taut cable (and a
penetration of each stop) of about ``(1 - d) (2 dt)^2 w f`` (``d = 0.9999``, ``w`` the
constraint's inverse inertia at the reference pose, ``f`` its force): well below a
micrometre for the paper's tail, and it shrinks in proportion to ``1 - d``.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..model.cables import check_cable_lengths
from ..statics.equilibrium import StaticEquilibrium, Tolerances
from ..statics.evaluation import evaluate
from ..statics.symmetry import canonical_configuration, oriented_direction, start_picks_no_side
from ..statics.verification import verify
from ._import import require_mujoco
from .mjcf import SimulationOptions, to_mjcf
from .model import TailIndex, constraint_forces, set_cable_lengths, tail_index, tendon_jacobian

__all__ = ["SettleOptions", "MUJOCO_TOLERANCES", "settle", "settling_options"]

#: Acceptance thresholds of a MuJoCo result.  Looser than :class:`Tolerances` where
#: MuJoCo's soft constraints demand it: a taut cable may be stretched (and a stop
#: penetrated) by the soft-constraint compliance, and "at rest" means the inertial and
#: damping torques are below ``SettleOptions.rest_tolerance_Nm``.
MUJOCO_TOLERANCES = Tolerances(
    equilibrium_Nm=1e-6,  # 10 x the default rest tolerance
    length_m=1e-6,  # soft-constraint stretch of a taut cable (~2e-8 m on the paper's tail)
    multiplier=1e-8,  # MuJoCo's limit forces are >= 0 by construction
    limit_rad=1e-5,  # soft-constraint penetration of a stop (~1e-7 rad)
    strong_multiplier=1e-6,
    stability=1e-9,
)

#: Size of the nudge off a saddle (along negative curvature) before settling again [rad].
SADDLE_NUDGE_RAD = 0.01
#: A settle restarted at the mirror image of its equilibrium (the mirror rule) must rest
#: within this of that image (max-norm) [rad]; MuJoCo's soft constraints move a resting
#: state by ~1e-7 rad.
MIRROR_RESETTLE_TOL_RAD = 1e-5


@dataclass(frozen=True)
class SettleOptions:
    """Numerical settings of :func:`settle` (none of them changes the equilibrium).

    Attributes
    ----------
    armature_ratio : float
        Every joint's added rotor inertia is at least this times the largest joint
        inertia of the tail's bodies (straight tail).
    damping_ratio : float
        Damping ratio ``zeta`` of a joint of the settling model alone.  Below 1 because
        the coupled modes are softer than a single joint.
    step_fraction : float
        Time step as a fraction of the settling model's time unit ``T0``.  The soft
        constraints' stretch grows with the square of it.
    constraint_impedance : float
        ``solimp`` ``dmin = dmax`` of the cable limits and stops (MuJoCo allows at most
        0.9999).  The stretch is proportional to ``1 - constraint_impedance``.
    rest_tolerance_Nm : float
        At rest: every joint's inertial torque ``|M qacc|`` and damping torque
        ``|c qvel|`` are below this [N m].
    max_steps : int
        Give up (``success = False``) after this many MuJoCo steps per settling run.
    check_every : int
        Steps between two rest checks.
    """

    armature_ratio: float = 10.0
    damping_ratio: float = 0.6
    step_fraction: float = 0.025
    constraint_impedance: float = 0.9999
    rest_tolerance_Nm: float = 1e-7
    max_steps: int = 20000
    check_every: int = 10

    def __post_init__(self) -> None:
        positive = ("armature_ratio", "damping_ratio", "step_fraction", "rest_tolerance_Nm")
        for key in positive:
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise CommandError(f"SettleOptions.{key} = {value!r}: must be a number > 0")
        if not 0 < self.constraint_impedance < 1:
            raise CommandError(
                f"SettleOptions.constraint_impedance = {self.constraint_impedance!r}: must lie "
                f"in (0, 1) (MuJoCo clamps it to at most 0.9999)"
            )
        for key in ("max_steps", "check_every"):
            value = getattr(self, key)
            if not (isinstance(value, int) and value >= 1):
                raise CommandError(f"SettleOptions.{key} = {value!r}: must be an integer >= 1")


@dataclass(frozen=True)
class _SettlingModel:
    model: object
    data: object
    index: TailIndex
    time_unit_s: float


def _reference_inertia_and_stiffness(design: TailDesign):
    """Return the straight tail's joint inertias and spring stiffnesses, computed by MuJoCo.

    Joint inertias ``M_mm`` [kg m^2] and spring stiffnesses ``K_m`` [N m/rad], both from
    the exported model.
    """
    mujoco = require_mujoco()
    model = mujoco.MjModel.from_xml_string(to_mjcf(design))
    data = mujoco.MjData(model)
    idx = tail_index(model, design)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    inertia = np.diag(full)[idx.dof]
    springs = idx.spring_tendons.reshape(-1)
    jac = tendon_jacobian(model, data)[springs][:, idx.dof]  # dL/dq of every spring
    stiffness = model.tendon_stiffness[springs] @ jac**2  # K_m = sum_t k_t (dL_t/dq_m)^2
    return inertia, stiffness


def settling_options(design: TailDesign, options: SettleOptions | None = None):
    """Build the settling model of :func:`settle`: its simulation options and joint damping.

    Armature ``a_m = kappa K_m`` with ``kappa = armature_ratio * max(M_mm) / min(K_m)``
    [s^2]; time unit ``T0 = sqrt(kappa)`` [s]; time step ``step_fraction * T0``; joint
    damping ``2 damping_ratio (a_m + M_mm) / T0``; ``solref = (2 dt, 1)`` and
    ``solimp = (d, d, 0.001, 0.5, 2)`` with ``d = constraint_impedance``.

    Returns
    -------
    options : SimulationOptions
    damping_Nms_per_rad : ndarray (2N,)
        Joint damping, chain order.
    time_unit_s : float
        ``T0`` [s].
    """
    opt = options or SettleOptions()
    inertia, stiffness = _reference_inertia_and_stiffness(design)
    kappa = opt.armature_ratio * float(np.max(inertia)) / float(np.min(stiffness))
    armature = kappa * stiffness
    t0 = float(np.sqrt(kappa))
    dt = opt.step_fraction * t0
    d = opt.constraint_impedance
    sim = SimulationOptions(
        timestep_s=dt,
        solref=(2.0 * dt, 1.0),
        solimp=(d, d, 0.001, 0.5, 2.0),
        armature_kg_m2=tuple(float(a) for a in armature),
    )
    damping = 2.0 * opt.damping_ratio * (armature + inertia) / t0
    return sim, damping, t0


@functools.lru_cache(maxsize=16)
def _template(design: TailDesign, opt: SettleOptions):
    """Compiled settling model of a design (cached; every settle works on a copy)."""
    mujoco = require_mujoco()
    sim, damping, t0 = settling_options(design, opt)
    model = mujoco.MjModel.from_xml_string(to_mjcf(design, options=sim))
    idx = tail_index(model, design)
    model.dof_damping[idx.dof] = damping
    return model, idx, t0


def _build(design: TailDesign, lcmd: np.ndarray, opt: SettleOptions) -> _SettlingModel:
    mujoco = require_mujoco()
    template, idx, t0 = _template(design, opt)
    model = copy.copy(template)  # a deep copy: commands never leak between calls
    set_cable_lengths(model, design, lcmd, idx)
    return _SettlingModel(model, mujoco.MjData(model), idx, t0)


def _run_to_rest(sm: _SettlingModel, q0: np.ndarray, opt: SettleOptions) -> tuple[int, bool]:
    """Simulate from rest at ``q0``; returns (steps taken, came to rest)."""
    mujoco = require_mujoco()
    model, data, idx = sm.model, sm.data, sm.index
    mujoco.mj_resetData(model, data)
    data.qpos[idx.qpos] = q0
    mujoco.mj_forward(model, data)
    inertial = np.zeros(model.nv)
    damping = model.dof_damping
    steps = 0
    while steps < opt.max_steps:
        n = min(opt.check_every, opt.max_steps - steps)
        mujoco.mj_step(model, data, nstep=n)
        steps += n
        mujoco.mj_mulM(model, data, inertial, data.qacc)
        worst = max(np.max(np.abs(inertial)), np.max(np.abs(damping * data.qvel)))
        if not np.isfinite(worst):
            return steps, False
        if worst <= opt.rest_tolerance_Nm:
            return steps, True
    return steps, False


def _start(design: TailDesign, initial) -> np.ndarray:
    lim = design.joint_limit_rad
    if initial is None:  # the straight tail, released at rest
        return np.zeros(design.n_joints)
    if isinstance(initial, StaticEquilibrium):
        if initial.design.n_joints != design.n_joints:
            raise CommandError("initial: the previous result belongs to a tail of another shape")
        q0 = initial.q
    else:
        q0 = np.asarray(initial, dtype=float)
        if q0.shape != (design.n_joints,) or not np.all(np.isfinite(q0)):
            raise CommandError(
                f"initial: need {design.n_joints} finite joint angles in rad, got {q0.shape}"
            )
    return np.clip(np.asarray(q0, dtype=float), -lim, lim)


def _result(design, lcmd, sm: _SettlingModel, tol, steps, rested, total_steps):
    mujoco = require_mujoco()
    model, data, idx = sm.model, sm.data, sm.index
    mujoco.mj_forward(model, data)  # constraint forces at the final state
    forces = constraint_forces(model, data, design, idx)
    q = np.array(data.qpos[idx.qpos], dtype=float)
    ev = evaluate(design, q, order=2)
    note = (
        f"settled by MuJoCo in {total_steps} steps ({data.time / sm.time_unit_s:.3g} time "
        f"units of the settling model)"
    )
    result, direction = verify(
        design,
        lcmd,
        q,
        ev,
        forces.tensions_N,
        forces.taut,
        forces.stop_sign,
        forces.stop_reactions_Nm,
        tol,
        nit=total_steps,
        note=note,
        method="mujoco",
    )
    if not rested:
        message = f"MuJoCo did not come to rest within {steps} steps"
        if not result.success:
            message += f"; {result.message}"
        result = _failed(result, message, "not_converged")
    return result, direction


def _mirror_ruled(design, lcmd, sm: _SettlingModel, opt, tol, result):
    """Return the mirror image of ``result`` if the rule keeps it and MuJoCo rests there."""
    q_rule, flipped = canonical_configuration(design, lcmd, result.q)
    if not flipped:
        return result
    steps, rested = _run_to_rest(sm, q_rule, opt)
    image, _ = _result(design, lcmd, sm, tol, steps, rested, result.nit + steps)
    close = np.max(np.abs(image.q - q_rule)) <= MIRROR_RESETTLE_TOL_RAD
    if rested and image.success and image.stable == result.stable and close:
        return image
    return result


def _failed(result: StaticEquilibrium, message: str, status: str) -> StaticEquilibrium:
    changes = {"success": False, "message": message}
    if "status" in {f.name for f in dataclasses.fields(result)}:
        changes["status"] = status  # "ok" exactly when success
    return dataclasses.replace(result, **changes)


def settle(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    options: SettleOptions | None = None,
    tolerances: Tolerances | None = None,
    require_stable: bool = True,
    max_saddle_escapes: int = 4,
) -> StaticEquilibrium:
    """Find a static equilibrium with MuJoCo: simulate the damped tail until it is at rest.

    Parameters
    ----------
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded cable lengths [m], ``design.cable_names`` order (MuJoCo tendon limits).
    initial : StaticEquilibrium or array_like (2N,), optional
        Start at rest from these joint angles [rad] (clipped to the joint range).  By
        default the straight tail is released at rest.
    options : SettleOptions, optional
        The settling model (armature, damping, time step, rest test).
    tolerances : Tolerances, optional
        Acceptance thresholds of the self-check; default :data:`MUJOCO_TOLERANCES`.
    require_stable : bool
        If True (default) and MuJoCo comes to rest at a saddle (possible when the start is
        exactly symmetric), nudge it by :data:`SADDLE_NUDGE_RAD` along the direction of
        negative curvature and settle again, at most ``max_saddle_escapes`` times.  The
        nudge's sign is the mirror rule's
        (:func:`serpentail.statics.symmetry.oriented_direction`); and when the command
        is mirror-symmetric and the start is its own mirror image (the default straight
        start), an equilibrium on the side the rule does not keep is settled once more
        from its mirror image (docs/model.md, "Mirror-symmetric answers").
    max_saddle_escapes : int

    Returns
    -------
    StaticEquilibrium
        ``method = "mujoco"``.  Angles from MuJoCo's final state; tensions and stop
        reactions from MuJoCo's tendon- and joint-limit constraint forces; the taut set and
        the stops from the active limit constraints; ``nit`` the number of MuJoCo steps.
        The residuals are serpentail's own check of that state (force recursion,
        complementarity, stability), so ``success`` means that MuJoCo's equilibrium is
        also one of serpentail's model, within ``tolerances``.

    Raises
    ------
    MujocoNotInstalledError
        If MuJoCo is not installed (``pip install 'serpentail[mujoco]'``).

    Examples
    --------
    >>> import serpentail as st
    >>> from serpentail.mujoco import settle
    >>> d = st.TailDesign.paper()
    >>> eq = settle(d, st.straight_cable_lengths(d))
    >>> eq.success, eq.method, round(float(eq.tensions_N[0]), 2)
    (True, 'mujoco', 14.37)
    """
    opt = options or SettleOptions()
    tol = tolerances or MUJOCO_TOLERANCES
    lcmd = check_cable_lengths(design, lengths_m)
    q0 = _start(design, initial)
    sm = _build(design, lcmd, opt)
    total = 0
    result = None
    for _ in range(max_saddle_escapes + 1):
        steps, rested = _run_to_rest(sm, q0, opt)
        total += steps
        result, direction = _result(design, lcmd, sm, tol, steps, rested, total)
        if not (rested and result.success and require_stable and not result.stable):
            break
        step = SADDLE_NUDGE_RAD * oriented_direction(design, lcmd, result.q, direction)
        q0 = np.clip(result.q + step, -design.joint_limit_rad, design.joint_limit_rad)
    if result.success and start_picks_no_side(design, lcmd, _start(design, initial)):
        result = _mirror_ruled(design, lcmd, sm, opt, tol, result)
    if require_stable and result.success and not result.stable:
        message = f"MuJoCo rests at an unstable equilibrium ({result.message})"
        result = _failed(result, message, "unstable")
    return result
