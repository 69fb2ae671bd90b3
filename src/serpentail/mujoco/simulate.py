"""Dynamics in MuJoCo: move the cable commands in time and record what the robot feels.

:func:`simulate` starts the tail at rest in the exact static equilibrium of the start
command (:func:`serpentail.solve_statics`), loaded into MuJoCo so that MuJoCo is at rest
there too, then lets MuJoCo step (``mj_step``) while the cable commands (the upper
length limits of the cable tendons) follow a :class:`~serpentail.mujoco.profiles.CommandProfile`.
Every quantity is read from MuJoCo's sensors after each step; serpentail integrates
nothing.  See ``docs/dynamics.md``.

Loading the static start
------------------------
MuJoCo's cable limits are soft: a limit pulls only when it is violated, with a force that
grows with the violation.  At the exact static angles a taut cable is exactly at its
commanded length, so MuJoCo would see no violation and no tension, and the tail would
sag into MuJoCo's own rest state (a settling transient).  Instead every taut cable's
limit is set shorter than the command by the stretch ``s_c`` at which MuJoCo's limit
force at rest (``efc_aref / efc_R``, velocity zero) equals the static tension; likewise
a joint on a stop gets its stop moved by the penetration that carries the static
reaction.  MuJoCo's acceleration at ``t = 0`` is then zero up to the static solution's
own residual.  The offsets stay for the whole run (the command moves the limit by the
commanded amount), so a cable behaves like a slightly elastic cable whose unstretched
length was set to carry its start tension at its commanded length.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError, SolverError
from ..model.cables import check_cable_lengths
from ..progress import Progress
from ..statics.solver import solve_statics
from ._import import require_mujoco
from .free_mount import FreeMount, SensorLayout, dynamics_mjcf, sensor_layout
from .mjcf import SimulationOptions
from .model import TailIndex, tail_index
from .profiles import as_profile
from .trajectory import Trajectory, build_trajectory

__all__ = [
    "PROGRESS_MIN_STEPS",
    "DEFAULT_SETTLE_S",
    "automatic_timestep",
    "dynamics_options",
    "simulate",
]

#: Simulations of at least this many MuJoCo steps show a progress bar on a terminal
#: (about a second of wall time on the paper's tail).
PROGRESS_MIN_STEPS = 20_000
#: Simulated time after a profile's active part, when no duration is given [s]: long
#: enough for the default joint damping to bring the paper's tail close to rest.
DEFAULT_SETTLE_S = 1.0
#: The default time step [s] (and output sample) when the tail's springs allow it.
BASE_STEP_S = 1e-3
#: Largest ``omega_max * dt`` of the automatic time step (:func:`automatic_timestep`).
STEP_OMEGA_LIMIT = 0.35
#: Largest ``damping * dt / joint inertia`` of the automatic time step (explicit damping).
STEP_DAMPING_LIMIT = 0.5
#: Iterations of the start's offset computation (each one MuJoCo ``mj_forward``).
_OFFSET_ITERATIONS = 8


def dynamics_options(design: TailDesign) -> SimulationOptions:
    """Return the default :class:`SimulationOptions` of :func:`simulate` for ``design``.

    From the design's ``[dynamics]`` table (``design.dynamics``) when it has one, else
    from :class:`~serpentail.design.dynamics.DynamicsParameters`'s defaults, with MuJoCo's
    semi-implicit ``Euler`` integrator and explicit joint damping, and the stiffest joint
    stops MuJoCo allows (``solref = (2 dt, 1)``, ``docs/dynamics.md``).
    """
    from ..design.dynamics import DynamicsParameters

    par = design.dynamics or DynamicsParameters()
    d = par.cable_impedance
    tc = par.cable_time_constant_s
    dt = par.timestep_s
    if dt is None:
        dt = automatic_timestep(design, par.joint_damping_Nms_per_rad)
    return SimulationOptions(
        timestep_s=dt,
        joint_damping_Nms_per_rad=par.joint_damping_Nms_per_rad,
        solref=None if tc is None else (tc, 1.0),
        stop_solref=(2.0 * dt, 1.0),  # rigid stops, as in the statics
        solimp=(d, d, 0.001, 0.5, 2.0),
        integrator="Euler",
        joint_friction_Nm=par.joint_friction_Nm,
        disk_inertia_radius_m=par.disk_inertia_radius_m,
    )


def automatic_timestep(design: TailDesign, damping_Nms_per_rad: float = 0.0) -> float:
    """Return the default time step [s]: 1 ms, or 1 ms / n fine enough for the springs.

    ``n`` is the smallest integer with ``(1 ms / n) omega_max <=``
    :data:`STEP_OMEGA_LIMIT`, where ``omega_max`` [rad/s] is the fastest mode of the
    straight tail's springs and gravity (``K v = omega^2 M v``, serpentail's Hessian and
    MuJoCo's mass matrix), and with ``c dt / M_mm <=`` :data:`STEP_DAMPING_LIMIT` for the
    joint damping ``c`` and the lightest joint inertia.  Explicit (symplectic) Euler needs
    ``omega dt < 2``; taut cables stiffen the tail further, hence the margin.  1 ms for the
    paper's tail (``omega_max`` 200 rad/s), 0.25 ms for the 2 x 12 refinement (1385 rad/s).
    """
    from scipy.linalg import eigh

    from ..statics.evaluation import evaluate
    from .model import load_model

    mujoco = require_mujoco()
    model, data = load_model(design)
    idx = tail_index(model, design)
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    mass = full[np.ix_(idx.dof, idx.dof)]
    stiffness = evaluate(design, np.zeros(design.n_joints), order=2).hess
    omega_max = float(np.sqrt(max(np.max(eigh(stiffness, mass, eigvals_only=True)), 0.0)))
    rate = max(omega_max / STEP_OMEGA_LIMIT, damping_Nms_per_rad / np.min(np.diag(mass))
               / STEP_DAMPING_LIMIT)  # fmt: skip
    n = max(1, int(np.ceil(BASE_STEP_S * rate - 1e-9)))
    return BASE_STEP_S / n


@dataclass
class _Sim:
    model: object
    data: object
    index: TailIndex
    layout: SensorLayout
    cable_offset_m: np.ndarray
    stop_offset_rad: np.ndarray
    stop_range_rad: np.ndarray


def _build(design, start_m, options, mount, gravity: bool) -> _Sim:
    mujoco = require_mujoco()
    xml = dynamics_mjcf(design, start_m, options=options, mount=mount)
    model = mujoco.MjModel.from_xml_string(xml)
    if not gravity:
        model.opt.gravity[:] = 0.0
    model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    if options.integrator.lower() == "euler":
        # explicit joint damping: data.qacc is then exactly the acceleration that the
        # integrator applies, so the reported loads obey Newton's law along the path
        model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_EULERDAMP)
    data = mujoco.MjData(model)
    idx = tail_index(model, design)
    layout = sensor_layout(design, mount is not None)
    if model.nsensordata != layout.size:  # pragma: no cover - sensor_layout's bookkeeping
        raise RuntimeError("sensor layout mismatch")
    zeros_c, zeros_j = np.zeros(design.n_cables), np.zeros((design.n_joints, 2))
    stop_range = np.array(model.jnt_range[idx.joint_ids], dtype=float)
    return _Sim(model, data, idx, layout, zeros_c, zeros_j, stop_range)


def _limit_rows(mujoco, data, kind, ids) -> dict[int, int]:
    n = int(data.nefc)
    types, efc_id = np.asarray(data.efc_type[:n]), np.asarray(data.efc_id[:n])
    return {int(efc_id[r]): r for r in range(n) if types[r] == kind and int(efc_id[r]) in ids}


def _load_static_start(sim: _Sim, design: TailDesign, eq) -> None:
    """Put MuJoCo at rest at ``eq`` with the limit offsets of the module docstring.

    Stores the offsets in ``sim.cable_offset_m`` and ``sim.stop_offset_rad``.
    """
    mujoco = require_mujoco()
    model, data, idx = sim.model, sim.data, sim.index
    model.jnt_range[idx.joint_ids] = sim.stop_range_rad
    data.qpos[idx.qpos] = eq.q
    data.qvel[:] = 0.0
    cable_ids = {int(t): c for c, t in enumerate(idx.cable_tendons)}
    joint_ids = {int(j): m for m, j in enumerate(idx.joint_ids)}
    taut = [c for c in range(design.n_cables) if eq.taut[c] and eq.tensions_N[c] > 0]
    stops = [m for m in range(design.n_joints) if eq.stop_sign[m] and eq.stop_reactions_Nm[m] > 0]
    cable_len = np.asarray(eq.commanded_lengths_m, dtype=float)
    s_cable = np.full(design.n_cables, 1e-9)
    s_stop = np.full(design.n_joints, 1e-9)
    jnt_range0 = sim.stop_range_rad
    kinds = mujoco.mjtConstraint
    for _ in range(_OFFSET_ITERATIONS):
        for c in range(design.n_cables):
            off = s_cable[c] if c in taut else 0.0
            model.tendon_range[idx.cable_tendons[c], 1] = cable_len[c] - off
        for m in stops:
            side = 1 if eq.stop_sign[m] > 0 else 0
            shift = -s_stop[m] if side == 1 else s_stop[m]
            model.jnt_range[idx.joint_ids[m], side] = jnt_range0[m, side] + shift
        mujoco.mj_forward(model, data)
        rows_c = _limit_rows(mujoco, data, kinds.mjCNSTR_LIMIT_TENDON, cable_ids)
        rows_j = _limit_rows(mujoco, data, kinds.mjCNSTR_LIMIT_JOINT, joint_ids)
        worst = 0.0
        for targets, rows, ids, s, want in (
            (taut, rows_c, idx.cable_tendons, s_cable, eq.tensions_N),
            (stops, rows_j, idx.joint_ids, s_stop, eq.stop_reactions_Nm),
        ):
            for k in targets:
                r = rows.get(int(ids[k]))
                if r is None:  # not active yet: stretch more
                    s[k] *= 10.0
                    worst = np.inf
                    continue
                f = float(data.efc_aref[r] / data.efc_R[r])  # limit force at rest
                worst = max(worst, abs(f - want[k]) / max(want[k], 1e-12))
                s[k] *= want[k] / f
        if worst < 1e-12:
            break
    sim.cable_offset_m = np.where(np.isin(np.arange(design.n_cables), taut), s_cable, 0.0)
    sim.stop_offset_rad = np.zeros((design.n_joints, 2))  # [lower, upper] stop moved in
    for m in stops:
        sim.stop_offset_rad[m, 1 if eq.stop_sign[m] > 0 else 0] = s_stop[m]
    model.jnt_range[idx.joint_ids] = jnt_range0
    _apply_stops(sim, sim.stop_offset_rad)
    mujoco.mj_forward(model, data)


def _apply_stops(sim: _Sim, offset_rad: np.ndarray) -> None:
    """Move every joint's stops inward by ``offset_rad`` ``(2N, 2)`` [lower, upper] [rad]."""
    ids = sim.index.joint_ids
    sim.model.jnt_range[ids, 0] = sim.stop_range_rad[:, 0] + offset_rad[:, 0]
    sim.model.jnt_range[ids, 1] = sim.stop_range_rad[:, 1] - offset_rad[:, 1]


def _steps(duration_s: float, dt: float, sample_s: float) -> tuple[int, int]:
    every = int(round(sample_s / dt))
    if every < 1 or abs(every * dt - sample_s) > 1e-9 * max(sample_s, dt):
        raise CommandError(
            f"sample = {sample_s * 1e3:g} ms: must be a whole multiple of the time step "
            f"({dt * 1e3:g} ms)"
        )
    return int(round(duration_s / dt)), every


def _run(sim: _Sim, commands: np.ndarray, stops, n_steps: int, every: int, progress):
    """Step MuJoCo ``n_steps`` times; record the sensors of every ``every``-th state.

    ``commands`` ``(n_steps + 1, C)`` are the cable limits [m] before each step, ``stops``
    None or ``(n_steps + 1, 2N, 2)`` the stop offsets [rad] (:func:`_apply_stops`).
    """
    mujoco = require_mujoco()
    model, data = sim.model, sim.data
    n_samples = n_steps // every + 1
    sens = np.empty((n_samples, sim.layout.size))
    energy = np.empty((n_samples, 2))
    changed = np.ones(n_steps + 1, dtype=bool)
    changed[1:] = np.any(commands[1:] != commands[:-1], axis=1)
    if stops is not None:
        moved = np.ones(n_steps + 1, dtype=bool)
        moved[1:] = np.any(stops[1:] != stops[:-1], axis=(1, 2))
        changed |= moved
    cables = sim.index.cable_tendons
    ranges = model.tendon_range
    lay = sim.layout
    loads = slice(lay.force.start, lay.torque.stop)  # force and torque, contiguous
    wrench = np.empty((n_steps + 1, loads.stop - loads.start)) if every > 1 else None
    bar = Progress(n_steps, "simulate", progress, min_total=PROGRESS_MIN_STEPS, unit="steps/s")
    chunk = max(1000, n_steps // 100)
    wall0, cpu0 = time.perf_counter(), time.process_time()
    for k in range(n_steps):
        if changed[k]:
            ranges[cables, 1] = commands[k]
            if stops is not None:
                _apply_stops(sim, stops[k])
        mujoco.mj_step(model, data)  # sensors and energy of the state before the step
        if wrench is not None:
            wrench[k] = data.sensordata[loads]
        if k % every == 0:
            sens[k // every] = data.sensordata
            energy[k // every] = data.energy
        if k % chunk == 0:
            bar.update(k)
    ranges[cables, 1] = commands[n_steps]
    if stops is not None:
        _apply_stops(sim, stops[n_steps])
    mujoco.mj_forward(model, data)
    if n_steps % every == 0:
        sens[-1], energy[-1] = data.sensordata, data.energy
    if wrench is not None:
        wrench[n_steps] = data.sensordata[loads]
        sens[:, loads] = _sample_average(wrench, every)[: n_samples * every : every]
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    bar.update(n_steps)
    bad = int(data.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number)
    if bad or not np.all(np.isfinite(sens)):
        raise SolverError(
            "simulate: MuJoCo's simulation diverged (unstable accelerations); use a smaller "
            "time step ([dynamics] timestep_ms, SimulationOptions.timestep_s)"
        )
    return sens, energy, wall, cpu


def simulate(
    design: TailDesign,
    commands,
    *,
    duration_s: float | None = None,
    sample_s: float = 1e-3,
    options: SimulationOptions | None = None,
    mount: FreeMount | None = None,
    gravity: bool = True,
    progress: bool | None = None,
) -> Trajectory:
    """Simulate the tail in MuJoCo while its cable commands change with time.

    Parameters
    ----------
    design : TailDesign
    commands : CommandProfile, callable, (times_s, lengths_m) or array_like (C,)
        The cable commands [m] against time [s]: a profile from
        :func:`~serpentail.mujoco.profiles.named_profile` (ramp, step, sine), a function
        ``t -> lengths (C,)``, a table ``(times (n,), lengths (n, C))`` (linear in time),
        or one command held fixed.  The tail starts at rest in the static equilibrium of
        the command at ``t = 0``.
    duration_s : float, optional
        Simulated time [s], >= 0.  Default: the profile's active time plus
        :data:`DEFAULT_SETTLE_S`.
    sample_s : float
        Time between two recorded rows [s] (default 1 ms), a multiple of the time step.
    options : SimulationOptions, optional
        Time step, joint damping, cable-limit softness, integrator; default
        :func:`dynamics_options` (the design's ``[dynamics]`` table or its defaults).
    mount : FreeMount, optional
        None (default): the base is fixed to the world.  A :class:`FreeMount`: the base
        sits on a free rigid body (the robot's torso), released at rest at ``t = 0``.
    gravity : bool
        False: no gravity (a maneuver in flight); the start is then the equilibrium
        without gravity.
    progress : bool, optional
        Show a progress bar on stderr (default: on a terminal, for long runs).

    Returns
    -------
    Trajectory
        Samples of angles, tensions, base loads, COM and tip (and the body's attitude for
        a free mount), the start, end and final states, and the assumptions used.

    Raises
    ------
    CommandError
        Bad commands, a negative duration, a sample that is no multiple of the step.
    SolverError
        No static equilibrium at the start command, or a diverged simulation.

    Examples
    --------
    >>> import serpentail as st
    >>> from serpentail.mujoco import named_profile, simulate
    >>> d = st.TailDesign.paper()
    >>> target = st.cable_lengths(d, st.uniform_bend(d, [0, 0], [10, 10]))
    >>> prof = named_profile(d, "ramp", st.straight_cable_lengths(d), target, ramp_s=0.1)
    >>> traj = simulate(d, prof, duration_s=0.2)
    >>> traj.t_s.shape, round(float(traj.t_s[-1]), 3)
    ((201,), 0.2)
    """
    if not gravity:
        design = design.replace(gravity_m_s2=0.0)
    profile = as_profile(design, commands)
    source = (
        "SimulationOptions"
        if options is not None
        else ("design [dynamics] table" if design.dynamics is not None else "defaults")
    )
    opt = options or dynamics_options(design)
    if duration_s is None:
        duration_s = profile.active_s + DEFAULT_SETTLE_S
    duration = _duration(duration_s)
    n_steps, every = _steps(duration, opt.timestep_s, float(sample_s))
    start = solve_statics(design, profile.start_m)
    if not start.success:
        raise SolverError(f"simulate: no static equilibrium at the start command: {start.message}")
    t_steps = opt.timestep_s * np.arange(n_steps + 1)
    lengths = profile.lengths_at(t_steps)
    for row in (lengths[0], lengths[-1]):
        check_cable_lengths(design, row)
    end = solve_statics(design, lengths[-1], initial=start)
    sim = _build(design, profile.start_m, opt, mount, gravity)
    end_cable, end_stop = np.zeros(design.n_cables), np.zeros((design.n_joints, 2))
    if end.success:
        _load_static_start(sim, design, end)
        end_cable, end_stop = sim.cable_offset_m, sim.stop_offset_rad
    _load_static_start(sim, design, start)
    progress_frac = _progress(lengths)
    commands_m = lengths - _along(progress_frac, sim.cable_offset_m, end_cable)
    stops = None
    if np.any(end_stop) or np.any(sim.stop_offset_rad):
        stops = _along(progress_frac, sim.stop_offset_rad, end_stop)
    sens, energy, wall, cpu = _run(sim, commands_m, stops, n_steps, every, progress)
    return build_trajectory(
        design=design,
        profile=profile,
        options=opt,
        mount=mount,
        gravity=gravity,
        sim=sim,
        t_s=t_steps[::every],
        commanded_m=lengths[::every],
        sensors=sens,
        energy=energy,
        start=start,
        end=end,
        wall_s=wall,
        cpu_s=cpu,
        n_steps=n_steps,
        source=source,
    )


def _sample_average(per_step: np.ndarray, every: int) -> np.ndarray:
    """Triangular average of per-step values over ``+-every`` steps, ``(n_steps + 1, k)``.

    With ``n = every`` steps per sample, the second difference of a position sampled
    every ``n`` steps of MuJoCo's semi-implicit Euler is exactly the average of the
    per-step accelerations with weights ``(n - |m|) / n^2``, ``|m| < n``.  Loads reported
    with the same weights therefore obey Newton's law at the sample rate.  The window is
    cut and renormalized at both ends.
    """
    n = every
    kernel = (n - np.abs(np.arange(-n + 1, n))) / n**2
    ones = np.convolve(np.ones(per_step.shape[0]), kernel, mode="same")
    out = np.stack(
        [np.convolve(per_step[:, j], kernel, mode="same") for j in range(per_step.shape[1])],
        axis=1,
    )
    return out / ones[:, None]


def _progress(lengths: np.ndarray) -> np.ndarray:
    """How far each command ``(n, C)`` has come from the first toward the last, ``(n,)``.

    The projection on the difference of the two, clipped to [0, 1] (0 when they are
    equal).
    """
    delta = lengths[-1] - lengths[0]
    norm2 = float(delta @ delta)
    if norm2 == 0.0:
        return np.zeros(lengths.shape[0])
    return np.clip((lengths - lengths[0]) @ delta / norm2, 0.0, 1.0)


def _along(progress: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Offsets interpolated from ``start`` to ``end`` by ``progress``, ``(n, *shape)``."""
    shape = (-1,) + (1,) * start.ndim
    return start + progress.reshape(shape) * (end - start)


def _duration(value) -> float:
    try:
        d = float(value)
    except (TypeError, ValueError):
        raise CommandError(f"duration = {value!r}: must be a number of seconds >= 0") from None
    if not np.isfinite(d) or d < 0:
        raise CommandError(f"duration = {value!r} s: must be a finite number >= 0")
    return d
