"""The result of :func:`serpentail.mujoco.simulate`: samples, states, peaks, CSV and JSON.

Every array comes from MuJoCo's sensors (``free_mount.SensorLayout``), in SI units and
serpentail's order (joints ``[beta_1, gamma_1, ...]``, cables ``design.cable_names``);
CSV and JSON use degrees, mm, N and N m, with the unit in every name.
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..statics.equilibrium import StaticEquilibrium
from ..statics.evaluation import evaluate
from ..statics.verification import verify
from .free_mount import FreeMount, rotation_from_quat, rpy_from_quat
from .mjcf import SimulationOptions
from .model import constraint_forces
from .profiles import CommandProfile
from .settling import MUJOCO_TOLERANCES

__all__ = [
    "SETTLED_SPEED_RAD_S",
    "SETTLED_ACCEL_RAD_S2",
    "Trajectory",
    "build_trajectory",
    "csv_columns",
]

#: At rest at the end: every joint's speed below this [rad/s] (0.06 deg/s) ...
SETTLED_SPEED_RAD_S = 1e-3
#: ... and every joint's acceleration below this [rad/s^2]: a mode of 5 Hz then swings
#: by less than 1e-4 rad (0.006 deg).
SETTLED_ACCEL_RAD_S2 = 0.1
_AXES = "xyz"


@dataclass(frozen=True)
class Trajectory:
    """A simulated motion of the tail (:func:`serpentail.mujoco.simulate`).

    Attributes
    ----------
    design : TailDesign
    profile : CommandProfile
    t_s : ndarray (n,)
        Sample times [s], from 0.
    q_rad : ndarray (n, 2N)
        Joint angles [rad], chain order.
    tensions_N : ndarray (n, C)
        Cable tensions: the forces of MuJoCo's cable-limit constraints [N].
    commanded_m : ndarray (n, C)
        Commanded cable lengths [m].
    base_force_N, base_moment_Nm : ndarray (n, 3)
        Force and moment of the tail on its mount, in the base frame, the moment about the
        base origin (the same meaning as ``StaticEquilibrium.base_force_N``).  With
        several time steps per sample, averaged over the steps around the sample as a
        second difference of the sampled COM sees them (``docs/dynamics.md``).
    com_m, tip_m : ndarray (n, 3)
        The tail's center of mass and the last disk's center, in the base frame [m].
    energy_J : ndarray (n, 2)
        MuJoCo's potential (gravity and springs) and kinetic energy [J]
        (``mjENBL_ENERGY``; the elastic energy of the soft cable limits is not in it).
    body_rpy_rad, body_omega_rad_s, angular_momentum : ndarray (n, 3) or None
        Free mount only: the body's roll, pitch, yaw [rad] (``free_mount.rpy_from_quat``),
        its angular velocity in the base frame [rad/s], and the angular momentum of body
        and tail about their common COM, world frame [kg m^2/s].
    start, end : StaticEquilibrium
        ``solve_statics`` at the first and at the last command.
    final : StaticEquilibrium
        MuJoCo's final state, checked by serpentail as a static equilibrium
        (``method = "mujoco"``, :data:`~serpentail.mujoco.MUJOCO_TOLERANCES`); its
        ``success`` says whether it is one.
    settled : bool
        At rest at the end (:data:`SETTLED_SPEED_RAD_S`, :data:`SETTLED_ACCEL_RAD_S2`).
    n_steps : int
        MuJoCo steps taken.
    wall_time_s, cpu_time_s : float
        Time spent stepping [s].
    assumptions : dict
        The physical and numerical parameters used, and where they came from.
    """

    design: TailDesign
    profile: CommandProfile
    options: SimulationOptions
    mount: FreeMount | None
    t_s: np.ndarray
    q_rad: np.ndarray
    tensions_N: np.ndarray
    commanded_m: np.ndarray
    base_force_N: np.ndarray
    base_moment_Nm: np.ndarray
    com_m: np.ndarray
    tip_m: np.ndarray
    energy_J: np.ndarray
    body_rpy_rad: np.ndarray | None
    body_omega_rad_s: np.ndarray | None
    angular_momentum: np.ndarray | None
    start: StaticEquilibrium
    end: StaticEquilibrium
    final: StaticEquilibrium
    settled: bool
    n_steps: int
    wall_time_s: float
    cpu_time_s: float
    assumptions: dict = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        """Simulated time [s]."""
        return float(self.n_steps * self.options.timestep_s)

    @property
    def realtime_factor(self) -> float:
        """Simulated time over the wall time spent stepping (> 1: faster than real time)."""
        return self.duration_s / max(self.wall_time_s, 1e-12)

    @property
    def beta_deg(self) -> np.ndarray:
        """Beta angles [deg], ``(n, N)``."""
        return np.degrees(self.q_rad[:, 0::2])

    @property
    def gamma_deg(self) -> np.ndarray:
        """Gamma angles [deg], ``(n, N)``."""
        return np.degrees(self.q_rad[:, 1::2])

    def columns(self) -> dict[str, np.ndarray]:
        """Every column that :meth:`to_csv` can write, name -> ``(n,)`` (CSV units)."""
        cols = {"t_s": self.t_s}
        for m, name in enumerate(self.design.joint_names):
            cols[f"{name}_deg"] = np.degrees(self.q_rad[:, m])
        for c, name in enumerate(self.design.cable_names):
            cols[f"T_{name}_N"] = self.tensions_N[:, c]
        for a, ax in enumerate(_AXES):
            cols[f"base_force_{ax}_N"] = self.base_force_N[:, a]
        for a, ax in enumerate(_AXES):
            cols[f"base_moment_{ax}_Nm"] = self.base_moment_Nm[:, a]
        for key, arr in (("com", self.com_m), ("tip", self.tip_m)):
            for a, ax in enumerate(_AXES):
                cols[f"{key}_{ax}_mm"] = arr[:, a] * 1e3
        if self.body_rpy_rad is not None:
            for a, name in enumerate(("roll", "pitch", "yaw")):
                cols[f"{name}_deg"] = np.degrees(self.body_rpy_rad[:, a])
            for a, ax in enumerate(_AXES):
                cols[f"omega_{ax}_deg_s"] = np.degrees(self.body_omega_rad_s[:, a])
        return cols

    def extra_columns(self) -> dict[str, np.ndarray]:
        """Columns written only on request: commanded lengths [mm] and energies [J]."""
        cols = {}
        for c, name in enumerate(self.design.cable_names):
            cols[f"L_cmd_{name}_mm"] = self.commanded_m[:, c] * 1e3
        cols["energy_potential_J"] = self.energy_J[:, 0]
        cols["energy_kinetic_J"] = self.energy_J[:, 1]
        return cols

    def to_csv(self, path=None, columns=None) -> str:
        """Return the samples as CSV text (one row per sample), and write it to ``path``.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Written atomically.
        columns : sequence of str, optional
            Names to write, in this order (default: :meth:`columns`, in its order); any
            of :meth:`columns` and :meth:`extra_columns`.
        """
        from ..fileio import write_atomic

        every = {**self.columns(), **self.extra_columns()}
        names = list(self.columns()) if columns is None else list(columns)
        check_columns(names, every)
        table = np.column_stack([every[n] for n in names])
        buf = io.StringIO()
        buf.write(",".join(names) + "\n")
        np.savetxt(buf, table, delimiter=",", fmt="%.10g")
        text = buf.getvalue()
        if path is not None:
            write_atomic(path, text)
        return text

    def peaks(self) -> dict:
        """Largest absolute base force and moment per axis, signed, with their times."""
        out = {}
        for key, arr in (
            ("peak_base_force_N", self.base_force_N),
            ("peak_base_moment_Nm", self.base_moment_Nm),
        ):
            out[key] = {}
            for a, ax in enumerate(_AXES):
                k = int(np.argmax(np.abs(arr[:, a])))
                out[key][ax] = {"value": float(arr[k, a]), "t_s": float(self.t_s[k])}
        return out

    def to_dict(self) -> dict:
        """JSON-ready summary: what ``serpentail simulate --json`` prints.

        The final state with the keys of ``solve --json`` (its ``base_force_N`` and
        ``base_moment_Nm`` are MuJoCo's at the final time), then the peaks, ``settled``,
        ``realtime_factor``, the static loads at the start and end commands, the energy,
        and for a free mount ``body_rotation_deg`` and the angular momentum check.
        """
        out = self.final.to_dict()
        out["base_force_N"] = [float(v) for v in self.base_force_N[-1]]
        out["base_moment_Nm"] = [float(v) for v in self.base_moment_Nm[-1]]
        out["static_equilibrium"] = bool(self.final.success)
        out.update(self.peaks())
        out["settled"] = bool(self.settled)
        out["realtime_factor"] = float(self.realtime_factor)
        out["duration_s"] = self.duration_s
        out["samples"] = int(self.t_s.size)
        out["steps"] = int(self.n_steps)
        out["wall_time_s"] = float(self.wall_time_s)
        out["cpu_time_s"] = float(self.cpu_time_s)
        for key, eq in (("static_start", self.start), ("static_end", self.end)):
            out[key] = {
                "success": bool(eq.success),
                "beta_deg": [float(v) for v in eq.beta_deg],
                "gamma_deg": [float(v) for v in eq.gamma_deg],
                "tensions_N": dict(
                    zip(eq.design.cable_names, map(float, eq.tensions_N), strict=True)
                ),
                "base_force_N": [float(v) for v in eq.base_force_N],
                "base_moment_Nm": [float(v) for v in eq.base_moment_Nm],
            }
        out["energy_J"] = {
            "start": float(np.sum(self.energy_J[0])),
            "end": float(np.sum(self.energy_J[-1])),
        }
        if self.body_rpy_rad is not None:
            rpy = np.degrees(self.body_rpy_rad)
            out["body_rotation_deg"] = {
                n: float(rpy[-1, a]) for a, n in enumerate(("roll", "pitch", "yaw"))
            }
            k = np.argmax(np.abs(rpy), axis=0)
            out["peak_body_rotation_deg"] = {
                n: {"value": float(rpy[k[a], a]), "t_s": float(self.t_s[k[a]])}
                for a, n in enumerate(("roll", "pitch", "yaw"))
            }
            out["angular_momentum_drift"] = float(self.angular_momentum_drift())
        out["profile"] = self.profile.to_dict()
        out["assumptions"] = self.assumptions
        return out

    def angular_momentum_drift(self) -> float:
        """Free mount: ``max |L(t) - L(0)|`` over the largest ``|L|`` of the body alone.

        The body's own angular momentum ``I omega`` (the part the tail's swing trades
        with it) sets the scale; 0 when the body does not turn.
        """
        if self.angular_momentum is None:
            return 0.0
        change = np.max(np.linalg.norm(self.angular_momentum - self.angular_momentum[0], axis=1))
        inertia = np.asarray(self.mount.inertia_kg_m2)
        scale = np.max(np.linalg.norm(self.body_omega_rad_s * inertia, axis=1))
        return float(change / scale) if scale > 0 else 0.0


def check_columns(names, available) -> None:
    """Refuse unknown or repeated CSV column names with one line naming them."""
    unknown = [n for n in names if n not in available]
    if unknown:
        raise CommandError(f"unknown column {unknown[0]!r}; available: {', '.join(available)}")
    if len(set(names)) != len(names) or not names:
        raise CommandError("columns: give each column once, at least one")


def csv_columns(design: TailDesign, free: bool) -> list[str]:
    """Return the default CSV header of a simulation of ``design`` (free mount or not)."""
    names = ["t_s"] + [f"{n}_deg" for n in design.joint_names]
    names += [f"T_{n}_N" for n in design.cable_names]
    names += [f"base_force_{a}_N" for a in _AXES] + [f"base_moment_{a}_Nm" for a in _AXES]
    names += [f"com_{a}_mm" for a in _AXES] + [f"tip_{a}_mm" for a in _AXES]
    if free:
        names += ["roll_deg", "pitch_deg", "yaw_deg"]
        names += [f"omega_{a}_deg_s" for a in _AXES]
    return names


def _final_state(design, sim, command_m, n_steps) -> tuple[StaticEquilibrium, bool]:
    mujoco_model, data, idx = sim.model, sim.data, sim.index
    forces = constraint_forces(mujoco_model, data, design, idx)
    q = np.array(data.qpos[idx.qpos], dtype=float)
    ev = evaluate(design, q, order=2)
    final, _ = verify(
        design,
        command_m,
        q,
        ev,
        forces.tensions_N,
        forces.taut,
        forces.stop_sign,
        forces.stop_reactions_Nm,
        MUJOCO_TOLERANCES,
        nit=n_steps,
        note=f"MuJoCo's state after {n_steps} steps",
        method="mujoco",
    )
    speed = np.max(np.abs(data.qvel[idx.dof])) if idx.dof.size else 0.0
    accel = np.max(np.abs(data.qacc[idx.dof])) if idx.dof.size else 0.0
    settled = bool(speed < SETTLED_SPEED_RAD_S and accel < SETTLED_ACCEL_RAD_S2)
    return final, settled


def build_trajectory(
    *,
    design,
    profile,
    options,
    mount,
    gravity,
    sim,
    t_s,
    commanded_m,
    sensors,
    energy,
    start,
    end,
    wall_s,
    cpu_s,
    n_steps,
    source="defaults",
) -> Trajectory:
    """Assemble a :class:`Trajectory` from the recorded sensors (``simulate``'s last step)."""
    lay = sim.layout
    force = -sensors[:, lay.force]  # the sensor is the parent's wrench on the tail
    moment = -sensors[:, lay.torque]
    com = sensors[:, lay.com]
    rpy = omega = angmom = None
    if mount is not None:
        rot = rotation_from_quat(sensors[:, lay.base_quat])  # base to world
        com = np.einsum("nji,nj->ni", rot, com - sensors[:, lay.base_pos])
        rpy = rpy_from_quat(sensors[:, lay.base_quat])
        omega = sensors[:, lay.gyro]
        angmom = sensors[:, lay.angmom]
    final, settled = _final_state(design, sim, commanded_m[-1], n_steps)
    return Trajectory(
        design=design,
        profile=profile,
        options=options,
        mount=mount,
        t_s=np.asarray(t_s, dtype=float),
        q_rad=sensors[:, lay.q].copy(),
        tensions_N=sensors[:, lay.tension].copy(),
        commanded_m=np.asarray(commanded_m, dtype=float),
        base_force_N=force,
        base_moment_Nm=moment,
        com_m=com,
        tip_m=sensors[:, lay.tip].copy(),
        energy_J=energy,
        body_rpy_rad=rpy,
        body_omega_rad_s=omega,
        angular_momentum=angmom,
        start=start,
        end=end,
        final=final,
        settled=settled,
        n_steps=int(n_steps),
        wall_time_s=float(wall_s),
        cpu_time_s=float(cpu_s),
        assumptions=assumptions(design, options, mount, gravity, sim, source),
    )


def assumptions(
    design, options: SimulationOptions, mount, gravity: bool, sim, source: str = "defaults"
) -> dict:
    """Return the parameters a simulation assumed, with their units and where they came from."""
    r_disk = options.disk_inertia_radius_m or design.hole_radius_m
    tc, damp = options.constraint_solref
    return {
        "source": source,
        "timestep_ms": options.timestep_s * 1e3,
        "integrator": options.integrator,
        "joint_damping_Nms_per_rad": options.joint_damping_Nms_per_rad,
        "joint_friction_Nm": options.joint_friction_Nm,
        "cable_time_constant_ms": tc * 1e3,
        "cable_damping_ratio": damp,
        "cable_impedance": list(options.solimp),
        "stop_time_constant_ms": options.joint_stop_solref[0] * 1e3,
        "inertias": (
            f"disks: thin uniform disks of radius {r_disk * 1e3:g} mm; joint centers: solid "
            f"spheres of radius {design.spring_radius_m * 1e3:g} mm (the paper gives none)"
        ),
        "mount": "fixed" if mount is None else {"kind": "free", **mount.to_dict()},
        "gravity_m_s2": float(design.gravity_m_s2) if gravity else 0.0,
        "start": (
            "at rest in solve_statics' equilibrium of the start command; taut cable limits "
            "shortened by the MuJoCo stretch that carries the static tension"
        ),
        "cable_offset_mm": {
            n: float(s * 1e3) for n, s in zip(design.cable_names, sim.cable_offset_m, strict=True)
        },
    }
