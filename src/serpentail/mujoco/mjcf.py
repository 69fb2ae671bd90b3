"""MJCF text of a tail: the exact serpentail model as a MuJoCo XML string.

This module only builds text; it does not import MuJoCo, so :func:`to_mjcf` works
without the optional extra installed.  Every number comes from serpentail's own arrays
(:attr:`TailDesign.arrays`: hole positions, spring anchors, masses, COM offsets), written
with ``repr`` so that MuJoCo parses back the exact same double.

Frames (``docs/model.md``, ``docs/mujoco.md``):

* the MuJoCo world frame *is* serpentail's base frame (x up, z along the straight tail),
  and gravity acts along -x;
* body ``base`` (disk 0, the base plate) is fixed to the world at its origin;
* body ``joint_i`` sits ``disk_to_joint`` along its parent disk's z axis, with hinge
  ``beta_i`` about its local y axis through its origin (the joint center);
* body ``disk_i`` sits ``joint_to_disk`` along ``joint_i``'s z axis, with hinge
  ``gamma_i`` about its local x axis placed at the joint center (``pos="0 0 -b"``), so
  that ``R_dsk,i = R_jnt,i R_x(gamma_i)`` and ``p_dsk,i = p_jnt,i + b R_dsk,i z`` (Eq. 3).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np

from ..design.tail import TailDesign, check_number
from ..errors import CommandError, DesignError
from ..model.cables import check_cable_lengths, straight_cable_lengths

__all__ = [
    "SimulationOptions",
    "BodyInertias",
    "body_inertias",
    "spring_anchor_local_m",
    "spring_rest_lengths_m",
    "to_mjcf",
    "joint_body_name",
    "disk_body_name",
    "hole_site_name",
    "spring_name",
    "cable_tendon_name",
    "MIN_MASS_KG",
    "MIN_INERTIA_KG_M2",
]

#: MuJoCo refuses moving bodies with zero mass or inertia.  A body the design declares
#: massless gets this mass [kg] (its weight, <= 1e-8 N, is far below any tolerance here).
MIN_MASS_KG = 1e-9
#: Smallest principal inertia written for any moving body [kg m^2] (same reason).
MIN_INERTIA_KG_M2 = 1e-12


@dataclass(frozen=True)
class SimulationOptions:
    """Numerical settings written into the model (none of them changes the statics).

    Attributes
    ----------
    timestep_s : float
        Integration step [s].
    joint_damping_Nms_per_rad : float
        Viscous damping of every beta and gamma hinge [N m s/rad].  0 by default: the
        design says nothing about friction in the joints.
    solref : tuple of float
        MuJoCo ``solref`` of the cable limits and the joint stops: ``(timeconst [s],
        dampratio)``.  ``None`` (default) means ``(2 * timestep_s, 1)``, the stiffest
        critically damped setting MuJoCo allows (``refsafe``).  With it, MuJoCo's
        statics match serpentail's, but in fast dynamics cables that snap taut may
        chatter; ``docs/mujoco.md`` suggests softer settings for dynamics.
    solimp : tuple of float
        MuJoCo ``solimp`` ``(dmin, dmax, width, midpoint, power)`` of the same
        constraints.  The default ``(0.9999, 0.9999, 0.001, 0.5, 2)`` is the hardest
        constraint MuJoCo allows, independent of the violation: a taut cable then
        stretches by about ``(1 - 0.9999) * timeconst^2 * w * T`` (``w`` the tendon's
        inverse inertia ``tendon_invweight0``, ``T`` its tension).
    integrator : str
        MuJoCo integrator name; ``"implicitfast"`` treats joint damping implicitly.
    solver_tolerance : float
        Tolerance of MuJoCo's constraint solver (``option/tolerance``).
    armature_kg_m2 : tuple of float, optional
        Extra rotor inertia of every joint, chain order ``[beta_1, gamma_1, ...]``
        [kg m^2].  None (default) adds none: the exported tail has only the inertia of its
        bodies.  :func:`serpentail.mujoco.settle` uses it to slow the light distal joints.
    stop_solref : tuple of float, optional
        ``solref`` of the joint stops alone; None (default): the same as ``solref``.
    joint_friction_Nm : float
        Dry friction of every hinge (MuJoCo ``frictionloss``) [N m]; 0 by default.
    disk_inertia_radius_m : float, optional
        Radius of the thin uniform disks whose inertias the disks get [m]; None (default):
        the hole radius (:func:`body_inertias`).
    """

    timestep_s: float = 1e-3
    joint_damping_Nms_per_rad: float = 0.0
    solref: tuple[float, float] | None = None
    solimp: tuple[float, ...] = (0.9999, 0.9999, 0.001, 0.5, 2.0)
    integrator: str = "implicitfast"
    solver_tolerance: float = 1e-10
    armature_kg_m2: tuple[float, ...] | None = None
    joint_friction_Nm: float = 0.0
    disk_inertia_radius_m: float | None = None
    stop_solref: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        checks = [
            ("timestep_s", self.timestep_s, ">0"),
            ("solver_tolerance", self.solver_tolerance, ">0"),
        ]
        checks.append(("joint_damping_Nms_per_rad", self.joint_damping_Nms_per_rad, ">=0"))
        checks.append(("joint_friction_Nm", self.joint_friction_Nm, ">=0"))
        if self.disk_inertia_radius_m is not None:
            checks.append(("disk_inertia_radius_m", self.disk_inertia_radius_m, ">0"))
        for key, value, rule in checks:
            try:
                check_number(f"SimulationOptions.{key}", value, "", rule)
            except DesignError as exc:
                raise CommandError(str(exc)) from None
        for key in ("solref", "stop_solref"):
            value = getattr(self, key)
            if value is not None and len(value) != 2:
                raise CommandError(f"SimulationOptions.{key} = {value!r}: need 2 numbers")
        if self.armature_kg_m2 is not None:
            arm = np.asarray(self.armature_kg_m2, dtype=float)
            if arm.ndim != 1 or not np.all(np.isfinite(arm)) or np.any(arm < 0):
                raise CommandError(
                    f"SimulationOptions.armature_kg_m2 = {self.armature_kg_m2!r}: need one "
                    f"finite value >= 0 per joint [kg m^2]"
                )
        if not 3 <= len(self.solimp) <= 5:
            raise CommandError(f"SimulationOptions.solimp = {self.solimp!r}: need 3 to 5 numbers")

    @property
    def constraint_solref(self) -> tuple[float, float]:
        """``solref`` actually written: the default is ``(2 * timestep_s, 1)``."""
        if self.solref is None:
            return (2.0 * self.timestep_s, 1.0)
        return (float(self.solref[0]), float(self.solref[1]))

    @property
    def joint_stop_solref(self) -> tuple[float, float]:
        """``solref`` written for the joint stops: ``stop_solref``, else ``constraint_solref``."""
        if self.stop_solref is None:
            return self.constraint_solref
        return (float(self.stop_solref[0]), float(self.stop_solref[1]))


@dataclass(frozen=True)
class BodyInertias:
    """Mass properties written for the tail's moving bodies, chain order ``[joint 1, disk 1, ...]``.

    Attributes
    ----------
    mass_kg : ndarray, shape (2N,)
        As in the design (floored at :data:`MIN_MASS_KG`).
    com_local_m : ndarray, shape (2N, 3)
        COM in the body frame [m]: the joint center for a joint body, ``disk_com_offset``
        toward the base (-z) for a disk.
    diag_inertia_kg_m2 : ndarray, shape (2N, 3)
        Principal inertias about the COM, along the body axes [kg m^2].  The design has no
        inertias; serpentail assumes a thin uniform disk of radius ``hole_radius`` for a
        disk (``m r^2/4, m r^2/4, m r^2/2``) and a solid sphere of radius
        ``spring_radius`` for a joint center (``2 m r^2 / 5``).  Statics do not depend
        on them.
    """

    mass_kg: np.ndarray
    com_local_m: np.ndarray
    diag_inertia_kg_m2: np.ndarray


def body_inertias(design: TailDesign, disk_radius_m: float | None = None) -> BodyInertias:
    """Return the masses, COMs and (assumed) inertias of the bodies (:class:`BodyInertias`).

    ``disk_radius_m`` [m] is the radius of the thin disks (default: the hole radius).
    """
    arr = design.arrays
    n_sub = arr.n_subsegments
    mass = np.empty(2 * n_sub)
    com = np.zeros((2 * n_sub, 3))
    inertia = np.empty((2 * n_sub, 3))
    r_disk = design.hole_radius_m if disk_radius_m is None else disk_radius_m
    r_joint = design.spring_radius_m
    for i in range(n_sub):
        m_j = max(float(arr.joint_center_mass_kg[i]), MIN_MASS_KG)
        m_d = max(float(arr.disk_mass_kg[i]), MIN_MASS_KG)
        mass[2 * i], mass[2 * i + 1] = m_j, m_d
        com[2 * i + 1, 2] = -arr.disk_com_offset_m[i]  # toward the base (docs/model.md)
        inertia[2 * i] = 0.4 * m_j * r_joint**2
        inertia[2 * i + 1] = m_d * r_disk**2 * np.array([0.25, 0.25, 0.5])
    return BodyInertias(mass, com, np.maximum(inertia, MIN_INERTIA_KG_M2))


def spring_anchor_local_m(design: TailDesign) -> tuple[np.ndarray, np.ndarray]:
    """Return the spring anchors in the frames of the bodies they are fixed to (Table 1).

    Read from the design's single source, ``design.arrays.spring_anchor_local_m``.

    Returns
    -------
    parent, child : ndarray, shape (2, 2, 3)
        Indexed ``[joint type h (beta, gamma), spring n, xyz]`` [m].  ``parent`` is in the
        frame of disk ``i-1`` (beta) or joint center ``i`` (gamma), ``child`` in that of
        joint center ``i`` (beta) or disk ``i`` (gamma); each relative to its body origin.
    """
    local = design.arrays.spring_anchor_local_m
    return local[:, 0].copy(), local[:, 1].copy()


def spring_rest_lengths_m(design: TailDesign) -> np.ndarray:
    """MuJoCo ``springlength`` of every subsegment's springs, ``(N,)`` [m].

    MuJoCo's tendon spring force is ``-k (L - L_spring)``, serpentail's spring tension
    ``k (L - L0) + F_pre`` (Eq. 21); they agree for ``L_spring = L0 - F_pre / k``.
    """
    arr = design.arrays
    return design.spring_rest_length_m - arr.sub_preload_N / arr.sub_stiffness_N_per_m


def _num(x: float) -> str:
    """Shortest text that parses back to the same double."""
    x = float(x)
    return "0" if x == 0 else repr(x)


def _vec(v: Sequence[float]) -> str:
    """Space-separated :func:`_num` of every value."""
    return " ".join(_num(x) for x in v)


def joint_body_name(i: int) -> str:
    """Name of the body of joint center ``i`` (1-based)."""
    return f"joint_{i}"


def disk_body_name(i: int) -> str:
    """Name of the body of disk ``i`` (1-based; disk 0 is body ``base``)."""
    return "base" if i == 0 else f"disk_{i}"


def hole_site_name(cable: str, disk: int) -> str:
    """Site of cable ``cable`` (``"j-k"``) in disk ``disk`` (0 = base plate)."""
    return f"hole_{cable}_{disk}"


def spring_name(kind: str, i: int, n: int) -> str:
    """Tendon of spring ``n`` (1, 2) of joint ``kind_i`` (``kind`` = ``"beta"``/``"gamma"``)."""
    return f"spring_{kind}_{i}_{n}"


def cable_tendon_name(cable: str) -> str:
    """Tendon of cable ``cable`` (``"j-k"``)."""
    return f"cable_{cable}"


def to_mjcf(
    design: TailDesign,
    lengths=None,
    *,
    options: SimulationOptions | None = None,
) -> str:
    """Write the tail as a MuJoCo MJCF model (XML text).

    Parameters
    ----------
    design : TailDesign
    lengths : array_like (C,), optional
        Commanded cable lengths [m], cable order ``design.cable_names``; they become the
        upper length limits of the cable tendons.  Default: the straight-tail lengths.
    options : SimulationOptions, optional
        Timestep, joint damping and constraint softness (see :class:`SimulationOptions`).

    Returns
    -------
    str
        MJCF with bodies ``base``, ``joint_i``, ``disk_i``; hinges ``beta_i``,
        ``gamma_i`` (range = the design's joint limit); sites ``hole_<j-k>_<i>`` at every
        hole a cable passes through (``i = 0`` is the base plate) and
        ``spring_<beta|gamma>_<i>_<n>_parent`` / ``_child`` at the spring anchors; spatial
        tendons ``spring_<beta|gamma>_<i>_<n>`` (stiffness, rest length and preload of
        the design) and ``cable_<j-k>`` (unilateral: length limit ``[0, L_cmd]``).

    Examples
    --------
    >>> import serpentail as st
    >>> from serpentail.mujoco import to_mjcf
    >>> xml = to_mjcf(st.TailDesign.paper())
    >>> 'name="beta_3"' in xml and 'name="cable_2-1"' in xml and 'name="disk_6"' in xml
    True
    """
    opt = options or SimulationOptions()
    lcmd = straight_cable_lengths(design) if lengths is None else lengths
    lcmd = check_cable_lengths(design, lcmd)
    spring_len = _checked_spring_lengths(design)
    armature = _checked_armature(design, opt)
    lines = _header_lines(design, opt)
    inert = body_inertias(design, opt.disk_inertia_radius_m)
    lines += ["  <worldbody>"] + _body_lines(design, armature, inert) + ["  </worldbody>"]
    lines += ["  <tendon>"] + _tendon_lines(design, lcmd, spring_len, opt) + ["  </tendon>"]
    lines += ["</mujoco>", ""]
    return "\n".join(lines)


def _checked_spring_lengths(design: TailDesign) -> np.ndarray:
    """Return the spring tendons' rest lengths [m], refusing the one MuJoCo misreads."""
    spring_len = spring_rest_lengths_m(design)
    for i, s in enumerate(spring_len):
        if s == -1.0:  # MuJoCo reads springlength = -1 as "length at qpos0"
            raise DesignError(
                f"subsegment {i + 1}: spring_rest_length - preload / stiffness is exactly "
                f"-1 m, which MuJoCo cannot represent; change the preload slightly"
            )
    return spring_len


def _checked_armature(design: TailDesign, opt: SimulationOptions) -> np.ndarray:
    """Return the joint armature [kg m^2], one per joint in chain order."""
    n_joints = 2 * design.arrays.n_subsegments
    arm = np.zeros(n_joints) if opt.armature_kg_m2 is None else opt.armature_kg_m2
    if len(arm) != n_joints:
        raise CommandError(
            f"SimulationOptions.armature_kg_m2: need {n_joints} values (one per joint), "
            f"got {len(arm)}"
        )
    return arm


def _header_lines(design: TailDesign, opt: SimulationOptions) -> list[str]:
    """Return the model's opening lines: compiler, options and defaults."""
    lim = design.joint_limit_rad
    solref, solimp = _vec(opt.constraint_solref), _vec(opt.solimp)
    friction = f' frictionloss="{_num(opt.joint_friction_Nm)}"' if opt.joint_friction_Nm > 0 else ""
    return [
        f"<mujoco model={quoteattr(design.name or 'serpentail tail')}>",
        "  <!-- generated by serpentail.mujoco.to_mjcf; SI units, world frame = base frame"
        " (x up, z along the straight tail, gravity along -x) -->",
        '  <compiler angle="radian" inertiafromgeom="false" autolimits="false"/>',
        f'  <option timestep="{_num(opt.timestep_s)}" '
        f'gravity="{_vec([-design.gravity_m_s2, 0, 0])}" integrator="{opt.integrator}" '
        f'tolerance="{_num(opt.solver_tolerance)}"/>',
        "  <default>",
        f'    <joint type="hinge" limited="true" range="{_vec([-lim, lim])}" '
        f'damping="{_num(opt.joint_damping_Nms_per_rad)}"{friction} solreflimit="{solref}" '
        f'solimplimit="{solimp}"/>',
        '    <geom contype="0" conaffinity="0" group="1"/>',
        '    <site size="0.001"/>',
        '    <default class="hole"><site rgba="0.9 0.6 0.1 1"/></default>',
        '    <default class="anchor"><site rgba="0.2 0.6 0.9 1"/></default>',
        '    <default class="cable"><tendon width="0.0006" rgba="0.9 0.5 0.1 1"/></default>',
        '    <default class="spring"><tendon width="0.0008" rgba="0.2 0.5 0.9 1"/></default>',
        "  </default>",
    ]


#: The two joints of a subsegment, in chain order, as they appear in names.
_KINDS = ("beta", "gamma")


def _hole_sites(design: TailDesign, disk: int, indent: str) -> list[str]:
    """Return the sites of every hole that a cable passes through on ``disk``."""
    arr = design.arrays
    return [
        f'{indent}<site name="{hole_site_name(cable, disk)}" class="hole" '
        f'pos="{_vec(arr.hole_local_m[c])}"/>'
        for c, cable in enumerate(design.cable_names)
        if disk <= arr.cable_end_disk[c]
    ]


def _spring_sites(h: int, i: int, side: str, anchors: np.ndarray, indent: str) -> list[str]:
    """Return the two anchor sites of subsegment ``i``'s springs of joint kind ``h``."""
    return [
        f'{indent}<site name="{spring_name(_KINDS[h], i, n + 1)}_{side}" class="anchor" '
        f'pos="{_vec(anchors[h, n])}"/>'
        for n in range(2)
    ]


def _inertial(inert: BodyInertias, body: int, indent: str) -> str:
    """Return the inertial element of body ``body`` (chain order)."""
    return (
        f'{indent}<inertial pos="{_vec(inert.com_local_m[body])}" '
        f'mass="{_num(inert.mass_kg[body])}" '
        f'diaginertia="{_vec(inert.diag_inertia_kg_m2[body])}"/>'
    )


def _body_lines(design: TailDesign, arm: np.ndarray, inert: BodyInertias) -> list[str]:
    """Return the body tree: the base plate, then a joint center and a disk per subsegment."""
    parent_anchor, child_anchor = spring_anchor_local_m(design)
    a, b = design.disk_to_joint_m, design.joint_to_disk_m
    r_h, r_sp = design.hole_radius_m, design.spring_radius_m

    def armature(m: int) -> str:
        return f' armature="{_num(arm[m])}"' if arm[m] > 0 else ""

    lines = [
        '    <body name="base">',
        f'      <geom name="base_plate" type="cylinder" size="{_vec([1.15 * r_h, 0.0015])}" '
        'rgba="0.4 0.4 0.4 1"/>',
    ]
    lines += _hole_sites(design, 0, "      ")
    closing = ["    </body>"]
    indent = "      "
    for i in range(1, design.arrays.n_subsegments + 1):
        jb, db = 2 * (i - 1), 2 * (i - 1) + 1
        # the beta springs' first anchors sit on the parent disk (base plate for i = 1)
        lines += _spring_sites(0, i, "parent", parent_anchor, indent)
        lines += [
            f'{indent}<geom type="capsule" fromto="0 0 0 0 0 {_num(a)}" size="{_num(0.1 * r_h)}"'
            ' rgba="0.7 0.7 0.7 1"/>',
            f'{indent}<body name="{joint_body_name(i)}" pos="0 0 {_num(a)}">',
        ]
        ind2 = indent + "  "
        lines += [
            _inertial(inert, jb, ind2),
            f'{ind2}<joint name="beta_{i}" axis="0 1 0" pos="0 0 0"{armature(jb)}/>',
            f'{ind2}<geom type="sphere" size="{_num(r_sp)}" rgba="0.3 0.3 0.3 1"/>',
        ]
        lines += _spring_sites(0, i, "child", child_anchor, ind2)
        lines += _spring_sites(1, i, "parent", parent_anchor, ind2)
        lines.append(f'{ind2}<body name="{disk_body_name(i)}" pos="0 0 {_num(b)}">')
        ind3 = ind2 + "  "
        lines += [
            _inertial(inert, db, ind3),
            f'{ind3}<joint name="gamma_{i}" axis="1 0 0" pos="0 0 {_num(-b)}"{armature(db)}/>',
            f'{ind3}<geom type="cylinder" size="{_vec([1.15 * r_h, 0.0015])}" '
            'rgba="0.8 0.8 0.8 1"/>',
            f'{ind3}<geom type="capsule" fromto="0 0 {_num(-b)} 0 0 0" size="{_num(0.1 * r_h)}"'
            ' rgba="0.7 0.7 0.7 1"/>',
        ]
        lines += _spring_sites(1, i, "child", child_anchor, ind3)
        lines += _hole_sites(design, i, ind3)
        closing = [f"{ind2}</body>", f"{indent}</body>"] + closing
        indent = ind3
    return lines + closing


def _tendon_lines(
    design: TailDesign, lcmd: np.ndarray, spring_len: np.ndarray, opt: SimulationOptions
) -> list[str]:
    """Return the cable tendons (limited to ``[0, L_cmd]``) and the spring tendons."""
    arr = design.arrays
    solref, solimp = _vec(opt.constraint_solref), _vec(opt.solimp)
    lines = []
    for c, cable in enumerate(design.cable_names):
        lines.append(
            f'    <spatial name="{cable_tendon_name(cable)}" class="cable" limited="true" '
            f'range="0 {_num(lcmd[c])}" solreflimit="{solref}" solimplimit="{solimp}">'
        )
        for disk in range(int(arr.cable_end_disk[c]) + 1):
            lines.append(f'      <site site="{hole_site_name(cable, disk)}"/>')
        lines.append("    </spatial>")
    for i in range(1, arr.n_subsegments + 1):
        k = arr.sub_stiffness_N_per_m[i - 1]
        for h in range(2):
            for n in range(1, 3):
                name = spring_name(_KINDS[h], i, n)
                lines += [
                    f'    <spatial name="{name}" class="spring" limited="false" '
                    f'stiffness="{_num(k)}" springlength="{_num(spring_len[i - 1])}">',
                    f'      <site site="{name}_parent"/>',
                    f'      <site site="{name}_child"/>',
                    "    </spatial>",
                ]
    return lines
