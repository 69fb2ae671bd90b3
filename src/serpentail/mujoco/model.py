"""The exported tail as a live MuJoCo model: loading, indexing, commands and loads.

Everything here needs MuJoCo (imported lazily); the XML itself comes from
:func:`serpentail.mujoco.to_mjcf`.  Vectors are in serpentail's order: joints
``[beta_1, gamma_1, ...]`` and cables ``design.cable_names``, SI units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..model.cables import check_cable_lengths
from ._import import require_mujoco
from .mjcf import (
    SimulationOptions,
    cable_tendon_name,
    disk_body_name,
    joint_body_name,
    spring_name,
    to_mjcf,
)

__all__ = [
    "TailIndex",
    "ConstraintForces",
    "load_model",
    "tail_index",
    "set_cable_lengths",
    "tendon_jacobian",
    "constraint_forces",
    "base_wrench",
    "balance_residual",
]


@dataclass(frozen=True)
class TailIndex:
    """Where serpentail's joints, cables, springs and bodies live in a MuJoCo model.

    Attributes
    ----------
    qpos, dof : ndarray (2N,) of int
        ``qpos`` and ``qvel`` addresses of ``beta_1, gamma_1, ...`` (chain order).
    joint_ids : ndarray (2N,) of int
        MuJoCo joint ids, chain order.
    cable_tendons : ndarray (C,) of int
        Tendon id of every cable, in ``design.cable_names`` order.
    spring_tendons : ndarray (N, 2, 2) of int
        Tendon id of spring ``[subsegment i, joint type (beta, gamma), spring n]``.
    joint_bodies, disk_bodies : ndarray (N,) of int
        Body ids of joint centers 1..N and disks 1..N.
    base_body : int
        Body id of the base plate (fixed to the world).
    """

    qpos: np.ndarray
    dof: np.ndarray
    joint_ids: np.ndarray
    cable_tendons: np.ndarray
    spring_tendons: np.ndarray
    joint_bodies: np.ndarray
    disk_bodies: np.ndarray
    base_body: int


def _id(mujoco, model, kind, name: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        raise CommandError(f"the MuJoCo model has no {kind.name[6:].lower()} named {name!r}")
    return int(i)


def tail_index(model, design: TailDesign) -> TailIndex:
    """Look up serpentail's names in ``model`` (a model built by :func:`load_model`)."""
    mujoco = require_mujoco()
    obj = mujoco.mjtObj
    joints = np.array([_id(mujoco, model, obj.mjOBJ_JOINT, n) for n in design.joint_names])
    cables = [
        _id(mujoco, model, obj.mjOBJ_TENDON, cable_tendon_name(c)) for c in design.cable_names
    ]
    n_sub = design.n_subsegments
    springs = np.array(
        [
            [
                [_id(mujoco, model, obj.mjOBJ_TENDON, spring_name(kind, i, n)) for n in (1, 2)]
                for kind in ("beta", "gamma")
            ]
            for i in range(1, n_sub + 1)
        ],
        dtype=int,
    ).reshape(n_sub, 2, 2)
    body = obj.mjOBJ_BODY
    return TailIndex(
        qpos=np.asarray(model.jnt_qposadr[joints], dtype=int),
        dof=np.asarray(model.jnt_dofadr[joints], dtype=int),
        joint_ids=joints,
        cable_tendons=np.array(cables, dtype=int),
        spring_tendons=springs,
        joint_bodies=np.array(
            [_id(mujoco, model, body, joint_body_name(i)) for i in range(1, n_sub + 1)]
        ),
        disk_bodies=np.array(
            [_id(mujoco, model, body, disk_body_name(i)) for i in range(1, n_sub + 1)]
        ),
        base_body=_id(mujoco, model, body, disk_body_name(0)),
    )


def load_model(design: TailDesign, lengths=None, *, options: SimulationOptions | None = None):
    """Compile the tail into a MuJoCo model.

    Parameters
    ----------
    design : TailDesign
    lengths : array_like (C,), optional
        Commanded cable lengths [m] (default: straight tail).
    options : SimulationOptions, optional

    Returns
    -------
    model : mujoco.MjModel
    data : mujoco.MjData
        At ``q = 0`` (the straight tail), kinematics computed.
    """
    mujoco = require_mujoco()
    model = mujoco.MjModel.from_xml_string(to_mjcf(design, lengths, options=options))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def set_cable_lengths(model, design: TailDesign, lengths_m, index: TailIndex | None = None):
    """Command the cables: set the upper length limit of every cable tendon [m].

    This is how a cable command changes during a simulation: call it (or write
    ``model.tendon_range[cable_id, 1]``) before each ``mj_step``.

    Parameters
    ----------
    model : mujoco.MjModel
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded cable lengths [m], ``design.cable_names`` order.
    index : TailIndex, optional
        From :func:`tail_index`, to skip the name look-up in a loop.
    """
    lengths = check_cable_lengths(design, lengths_m)
    idx = index or tail_index(model, design)
    model.tendon_range[idx.cable_tendons, 1] = lengths


def tendon_jacobian(model, data) -> np.ndarray:
    """Dense tendon Jacobian ``dL/dqvel``, shape ``(ntendon, nv)`` [m/rad].

    MuJoCo 3 stores ``data.ten_J`` dense; MuJoCo 4 stores it sparse (values in
    ``data.ten_J``, structure in ``model.ten_J_rownnz / rowadr / colind``).
    """
    nten, nv = model.ntendon, model.nv
    values = np.asarray(data.ten_J)
    if not hasattr(model, "ten_J_rownnz"):
        return values.reshape(nten, nv).copy()
    out = np.zeros((nten, nv))
    for t in range(nten):
        adr, nnz = int(model.ten_J_rowadr[t]), int(model.ten_J_rownnz[t])
        out[t, model.ten_J_colind[adr : adr + nnz]] = values[adr : adr + nnz]
    return out


@dataclass(frozen=True)
class ConstraintForces:
    """Cable tensions and stop reactions read from MuJoCo's constraint forces.

    Attributes
    ----------
    tensions_N : ndarray (C,)
        Force of each cable's length-limit constraint (``efc_force``, >= 0) [N].
    taut : ndarray (C,) of bool
        Cables whose length limit is active.
    stop_sign : ndarray (2N,) of int
        +1 / -1 for joints whose upper / lower limit is active, else 0.
    stop_reactions_Nm : ndarray (2N,)
        Force of each active joint-limit constraint (>= 0: it pushes back into range) [N m].
    """

    tensions_N: np.ndarray
    taut: np.ndarray
    stop_sign: np.ndarray
    stop_reactions_Nm: np.ndarray


def constraint_forces(model, data, design: TailDesign, index: TailIndex | None = None):
    """Read tensions and stop reactions from ``data.efc_*`` (after ``mj_forward``/``mj_step``).

    For an upper length limit MuJoCo's constraint row is ``-dL/dq`` and its force
    ``f >= 0``, so the generalized force ``-J^T f`` is that of a cable pulling with
    tension ``f`` (serpentail: ``-J^T T``).  Likewise a joint-limit row pushes the joint
    back into range with moment ``f``, serpentail's ``stop_reactions_Nm``.

    Returns
    -------
    ConstraintForces
    """
    mujoco = require_mujoco()
    idx = index or tail_index(model, design)
    kinds = mujoco.mjtConstraint
    n_efc = int(data.nefc)
    types = np.asarray(data.efc_type[:n_efc])
    ids = np.asarray(data.efc_id[:n_efc])
    force = np.asarray(data.efc_force[:n_efc])
    tensions = np.zeros(design.n_cables)
    taut = np.zeros(design.n_cables, dtype=bool)
    stop_sign = np.zeros(design.n_joints, dtype=int)
    reactions = np.zeros(design.n_joints)
    cable_of = {int(t): c for c, t in enumerate(idx.cable_tendons)}
    joint_of = {int(j): m for m, j in enumerate(idx.joint_ids)}
    for row in range(n_efc):
        if types[row] == kinds.mjCNSTR_LIMIT_TENDON and int(ids[row]) in cable_of:
            c = cable_of[int(ids[row])]
            upper = data.ten_length[ids[row]] > np.mean(model.tendon_range[ids[row]])
            if upper:  # the lower limit (length 0) cannot be reached
                tensions[c] += force[row]
                taut[c] = True
        elif types[row] == kinds.mjCNSTR_LIMIT_JOINT and int(ids[row]) in joint_of:
            m = joint_of[int(ids[row])]
            stop_sign[m] = 1 if data.qpos[idx.qpos[m]] > 0 else -1
            reactions[m] += force[row]
    return ConstraintForces(tensions, taut, stop_sign, reactions)


def base_wrench(model, data, design: TailDesign, index: TailIndex | None = None):
    """Force and moment that the tail exerts on its mount, about the base origin.

    The mount is body ``base`` (the base plate with the actuators, fixed to the world).
    MuJoCo's Newton-Euler pass (``mj_rnePostConstraint``) gives the wrench that the world
    applies to the subtree of ``base`` (``cfrc_int``): the rate of change of the tail's
    momentum minus its weight.  Springs, cables, joint damping and stops are internal to
    that subtree, so this holds whether MuJoCo reports tendon forces as body forces
    (MuJoCo 4) or only in joint space (MuJoCo 3).  With a massless base plate the tail's
    load on the mount is minus that wrench.  Call after ``mj_forward`` or ``mj_step``.
    Same meaning as ``StaticEquilibrium.base_force_N`` / ``base_moment_Nm``, and valid in
    motion too.

    Returns
    -------
    force_N, moment_Nm : ndarray (3,)
        In the base (world) frame; the moment is about the base origin.
    """
    mujoco = require_mujoco()
    idx = index or tail_index(model, design)
    mujoco.mj_rnePostConstraint(model, data)
    body = idx.base_body
    wrench = np.asarray(data.cfrc_int[body])  # [torque, force] at the subtree COM of the root
    point = np.asarray(data.subtree_com[model.body_rootid[body]])
    force = wrench[3:]
    moment = wrench[:3] + np.cross(point, force)  # moved to the base origin
    return -force, -moment


def balance_residual(
    model,
    data,
    design: TailDesign,
    q,
    tensions_N,
    stop_sign,
    stop_reactions_Nm,
    index: TailIndex | None = None,
) -> np.ndarray:
    """MuJoCo's generalized-force balance at a static state given by someone else.

    Puts the model at rest at ``q`` and returns, per joint (chain order),
    ``qfrc_passive - qfrc_bias - J_ten^T T - stop_sign * reaction`` [N m]: the springs
    (passive), gravity (bias at zero velocity), the cables pulling with ``tensions_N``
    through MuJoCo's own tendon Jacobian, and the stops.  Zero at an equilibrium of the
    MuJoCo model; it does not use MuJoCo's constraint solver.

    Parameters
    ----------
    model, data : MuJoCo model and data (``data`` is overwritten)
    design : TailDesign
    q : array_like (2N,)  [rad]
    tensions_N : array_like (C,)  [N]
    stop_sign : array_like (2N,) of int
    stop_reactions_Nm : array_like (2N,)  [N m]

    Returns
    -------
    ndarray (2N,)  [N m]
    """
    mujoco = require_mujoco()
    idx = index or tail_index(model, design)
    data.qpos[:] = model.qpos0
    data.qpos[idx.qpos] = np.asarray(q, dtype=float)
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    jac = tendon_jacobian(model, data)[idx.cable_tendons][:, idx.dof]  # (C, 2N)
    passive = np.asarray(data.qfrc_passive)[idx.dof]
    bias = np.asarray(data.qfrc_bias)[idx.dof]
    cables = jac.T @ np.asarray(tensions_N, dtype=float)
    stops = np.asarray(stop_sign) * np.asarray(stop_reactions_Nm, dtype=float)
    return passive - bias - cables - stops
