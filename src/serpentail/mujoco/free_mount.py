"""The dynamics model: the exported tail plus its sensors, on a fixed or a free mount.

:func:`dynamics_mjcf` adds to :func:`~serpentail.mujoco.to_mjcf`'s text

* a site ``mount`` at the base origin, on body ``base`` (the base plate);
* for a free mount, a body ``torso`` (a free joint, the given mass and inertia, its COM
  at the base origin, its axes those of the base frame) that carries ``base``: the
  robot's body;
* MuJoCo sensors, read as one block (``data.sensordata``) after every step, in the order
  of :class:`SensorLayout`.

The force and torque sensors at ``mount`` give the wrench that the parent (world or
torso) applies to the subtree of ``base``, in the base frame, the torque about the base
origin; the tail's load on its mount is minus that (``docs/dynamics.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from .mjcf import SimulationOptions, _num, _vec, disk_body_name, joint_body_name, to_mjcf

__all__ = ["FreeMount", "SensorLayout", "dynamics_mjcf", "sensor_layout", "rpy_from_quat"]


@dataclass(frozen=True)
class FreeMount:
    """The robot's body for a free mount: a rigid body carrying the tail's base.

    Its center of mass is at the base origin and its principal axes are the base frame's
    (x up, z along the straight tail).  The defaults are a 3 kg box of 100 mm (x) by
    150 mm (y) by 300 mm (z), a torso of a small legged robot: ``I = m (b^2 + c^2) / 12``.

    Attributes
    ----------
    mass_kg : float
        Mass of the body [kg], > 0.
    inertia_kg_m2 : tuple of float
        Principal moments of inertia about its COM, along base x, y, z [kg m^2], > 0.
    """

    mass_kg: float = 3.0
    inertia_kg_m2: tuple[float, float, float] = (0.028125, 0.025, 0.008125)

    def __post_init__(self) -> None:
        m = self.mass_kg
        if not (isinstance(m, (int, float)) and np.isfinite(m) and m > 0):
            raise CommandError(f"body mass = {m!r} kg: must be a finite number > 0")
        inertia = np.asarray(self.inertia_kg_m2, dtype=float)
        if inertia.shape != (3,) or not np.all(np.isfinite(inertia)) or np.any(inertia <= 0):
            raise CommandError(
                f"body inertia = {self.inertia_kg_m2!r} kg m^2: need 3 finite principal "
                f"moments > 0 (about base x, y, z)"
            )
        ixx, iyy, izz = inertia
        if ixx + iyy < izz or iyy + izz < ixx or ixx + izz < iyy:
            raise CommandError(
                f"body inertia = {self.inertia_kg_m2!r} kg m^2: violates the triangle "
                f"inequality (each moment must be <= the sum of the other two)"
            )

    def to_dict(self) -> dict:
        """JSON-ready record (kg, kg m^2)."""
        return {"body_mass_kg": float(self.mass_kg), "body_inertia_kgm2": list(self.inertia_kg_m2)}


@dataclass(frozen=True)
class SensorLayout:
    """Where each quantity sits in ``data.sensordata`` (slices), in SI units.

    ``q`` joint angles (2N) [rad]; ``tension`` cable-limit forces (C) [N]; ``force`` and
    ``torque`` at ``mount`` (3 each, parent on base subtree, base frame) [N], [N m];
    ``com`` the tail's COM (world) [m]; ``tip`` the last disk's center (base frame) [m];
    ``qvel`` joint speeds (2N) [rad/s].  Free mount only (else None): ``base_pos`` and
    ``base_quat`` the base frame in the world; ``gyro`` the body's angular velocity
    (base frame) [rad/s]; ``angmom`` the angular momentum of everything about the
    system's COM (world) [kg m^2/s].
    """

    q: slice
    tension: slice
    force: slice
    torque: slice
    com: slice
    tip: slice
    qvel: slice
    base_pos: slice | None
    base_quat: slice | None
    gyro: slice | None
    angmom: slice | None
    size: int


def _sensor_lines(design: TailDesign, free: bool) -> list[str]:
    tip = disk_body_name(design.n_subsegments)
    lines = ["  <sensor>"]
    lines += [f'    <jointpos joint="{n}"/>' for n in design.joint_names]
    lines += [f'    <tendonlimitfrc tendon="cable_{c}"/>' for c in design.cable_names]
    lines += ['    <force site="mount"/>', '    <torque site="mount"/>']
    lines.append(f'    <subtreecom body="{joint_body_name(1)}"/>')
    lines.append(f'    <framepos objtype="xbody" objname="{tip}" reftype="xbody" refname="base"/>')
    lines += [f'    <jointvel joint="{n}"/>' for n in design.joint_names]
    if free:
        lines += [
            '    <framepos objtype="xbody" objname="base"/>',
            '    <framequat objtype="xbody" objname="base"/>',
            '    <gyro site="mount"/>',
            '    <subtreeangmom body="torso"/>',
        ]
    return lines + ["  </sensor>"]


def sensor_layout(design: TailDesign, free: bool) -> SensorLayout:
    """Return the :class:`SensorLayout` of :func:`dynamics_mjcf`'s sensors."""
    sizes = [("q", design.n_joints), ("tension", design.n_cables), ("force", 3)]
    sizes += [("torque", 3), ("com", 3), ("tip", 3), ("qvel", design.n_joints)]
    if free:
        sizes += [("base_pos", 3), ("base_quat", 4), ("gyro", 3), ("angmom", 3)]
    slices, start = {}, 0
    for name, n in sizes:
        slices[name] = slice(start, start + n)
        start += n
    for name in ("base_pos", "base_quat", "gyro", "angmom"):
        slices.setdefault(name, None)
    return SensorLayout(**slices, size=start)


def dynamics_mjcf(
    design: TailDesign,
    lengths_m,
    *,
    options: SimulationOptions | None = None,
    mount: FreeMount | None = None,
) -> str:
    """Return the MJCF of the tail with its sensors, on a fixed (None) or free mount."""
    xml = to_mjcf(design, lengths_m, options=options)
    base_open = '  <worldbody>\n    <body name="base">\n'
    base_close = "    </body>\n  </worldbody>\n"
    if base_open not in xml or base_close not in xml:  # pragma: no cover - to_mjcf's layout
        raise RuntimeError("to_mjcf's body tree has changed; update dynamics_mjcf")
    site = '      <site name="mount" pos="0 0 0"/>\n'
    if mount is None:
        xml = xml.replace(base_open, base_open + site)
    else:
        torso = (
            '  <worldbody>\n    <body name="torso" pos="0 0 0">\n'
            '      <freejoint name="torso"/>\n'
            f'      <inertial pos="0 0 0" mass="{_num(mount.mass_kg)}" '
            f'diaginertia="{_vec(mount.inertia_kg_m2)}"/>\n'
            '    <body name="base">\n'
        )
        xml = xml.replace(base_open, torso + site)
        xml = xml.replace(base_close, "    </body>\n" + base_close)
    sensors = "\n".join(_sensor_lines(design, mount is not None)) + "\n"
    return xml.replace("</mujoco>\n", sensors + "</mujoco>\n")


def rpy_from_quat(quat) -> np.ndarray:
    """Roll, pitch and yaw [rad] of unit quaternions ``(w, x, y, z)``, shape ``(n, 4)``.

    The body's orientation is ``R = R_x(yaw) R_y(pitch) R_z(roll)`` in the base frame at
    the start (x up, so yaw turns about the vertical; z along the tail, so roll turns
    about the tail's axis).  Returns ``(n, 3)`` ordered ``(roll, pitch, yaw)``.
    """
    w, x, y, z = np.asarray(quat, dtype=float).T
    # R = Rx(a) Ry(b) Rz(c): R[0,2] = sin b, R[1,2] = -sin a cos b, R[2,2] = cos a cos b,
    # R[0,1] = -cos b sin c, R[0,0] = cos b cos c
    r02 = 2 * (x * z + w * y)
    r12 = 2 * (y * z - w * x)
    r22 = 1 - 2 * (x * x + y * y)
    r01 = 2 * (x * y - w * z)
    r00 = 1 - 2 * (y * y + z * z)
    yaw = np.arctan2(-r12, r22)
    pitch = np.arcsin(np.clip(r02, -1.0, 1.0))
    roll = np.arctan2(-r01, r00)
    return np.stack([roll, pitch, yaw], axis=1)


def rotation_from_quat(quat) -> np.ndarray:
    """Rotation matrices ``(n, 3, 3)`` of unit quaternions ``(w, x, y, z)`` ``(n, 4)``."""
    w, x, y, z = np.asarray(quat, dtype=float).T
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=1,
    )
