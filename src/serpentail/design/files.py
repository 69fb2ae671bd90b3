"""Read and write tail designs as TOML files (mm, g, deg).

A design file describes one :class:`~serpentail.design.tail.TailDesign`.  Inside the package
everything is SI; the file uses the units a designer measures in, and every key carries its
unit.  :func:`load_design` reads a file, checks every value in the units of the file and
converts to SI; :func:`dump_design` writes a design back in the same layout.

File format
-----------
The layout of ``designs/paper.toml``::

    name = "Rone & Ben-Tzvi two-segment tail"
    gravity_m_s2 = 9.81          # along -x of the base frame
    joint_limit_deg = 35.0

    [geometry]
    disk_to_joint_mm = 40.0
    joint_to_disk_mm = 40.0
    hole_radius_mm = 34.0

    [springs]
    radius_mm = 5.94
    joint_offset_mm = 5.77
    disk_offset_mm = 4.77
    rest_length_mm = 25.4

    [masses]
    disk_g = 58.3
    tip_disk_g = 44.35
    joint_center_g = 10.91
    disk_com_offset_mm = 0.0     # from the disk center toward the base
    tip_com_offset_mm = 8.45

    [[segments]]                 # one table per segment, base to tip
    subsegments = 3
    spring_stiffness_N_per_m = 7500.0
    spring_preload_N = 0.0
    cable_angles_deg = [0.0, 120.0, 240.0]
    disk_g = 60.0                # optional: this segment's disks

Keys, units and rules (``*`` marks an optional key; its default follows the rule):

========================================  =====  =======================  ========================
key                                       unit   rule, default            TailDesign / Segment
========================================  =====  =======================  ========================
``name`` *                                --     string, ``""``           ``name``
``gravity_m_s2`` *                        m/s^2  0 to 100, ``9.81``       ``gravity_m_s2``
``joint_limit_deg`` *                     deg    in (0, 90), ``35``       ``joint_limit_rad``
``geometry.disk_to_joint_mm``             mm     0.1 to 1000              ``disk_to_joint_m``
``geometry.joint_to_disk_mm``             mm     0.1 to 1000              ``joint_to_disk_m``
``geometry.hole_radius_mm``               mm     0.1 to 1000, see below   ``hole_radius_m``
``springs.radius_mm``                     mm     0.1 to 1000, < hole      ``spring_radius_m``
``springs.joint_offset_mm``               mm     0 to 1000                ``spring_joint_offset_m``
``springs.disk_offset_mm``                mm     0 to 1000                ``spring_disk_offset_m``
``springs.rest_length_mm``                mm     0.1 to 1000              ``spring_rest_length_m``
``masses.disk_g``                         g      0 to 10000               ``disk_mass_kg``
``masses.tip_disk_g``                     g      0 to 10000               ``tip_disk_mass_kg``
``masses.joint_center_g``                 g      0 to 10000               ``joint_center_mass_kg``
``masses.disk_com_offset_mm`` *           mm     -1000 to 1000, ``0``     ``disk_com_offset_m``
``masses.tip_com_offset_mm`` *            mm     -1000 to 1000, ``0``     ``tip_com_offset_m``
``segments[j].subsegments``               --     integer, 1 to 200        ``subsegments``
``segments[j].spring_stiffness_N_per_m``  N/m    > 0 and <= 1e9           (same name)
``segments[j].spring_preload_N`` *        N      finite, ``0``            ``spring_preload_N``
``segments[j].cable_angles_deg``          deg    see below                ``cable_angles_rad``
``segments[j].disk_g`` *                  g      0 to 10000, the tail's   ``disk_mass_kg`` or None
========================================  =====  =======================  ========================

* ``segments`` must be an array of tables (one ``[[segments]]`` per segment, base to tip)
  with at least one entry.
* An optional ``[dynamics]`` table holds what only dynamics need
  (:class:`~serpentail.design.dynamics.DynamicsParameters`, ``docs/dynamics.md``), every key
  optional: ``timestep_ms`` (> 0; default automatic), ``joint_damping_Nms_per_rad`` (>= 0,
  default 0.005), ``joint_friction_Nm`` (>= 0, default 0), ``cable_time_constant_ms``
  (> 0, default two time steps), ``cable_impedance`` (in (0, 1), default 0.9999),
  ``disk_inertia_radius_mm`` (> 0, default the hole radius).
* ``cable_angles_deg`` is a non-empty array of at most 36 numbers from -720 to 720; two
  cables of a segment may not share a hole, i.e. no two angles may be equal modulo 360 deg.
* The tail has at most 200 subsegments in all.
* The geometry must be buildable (:func:`serpentail.design.geometry.check_geometry`): the spring
  anchors may not coincide or cross (``springs.disk_offset_mm + springs.joint_offset_mm``
  must be less than both link lengths of ``[geometry]``), no spring may get shorter than
  0.1 mm within the joint range, and neighbouring disks must clear each other by 0.1 mm at
  the cable holes with both joints at ``joint_limit_deg``.
* The optional top-level defaults (9.81 m/s^2 and 35 deg) are those of
  :class:`~serpentail.design.tail.TailDesign`; a missing key takes the dataclass default.
* Integers and floats are both accepted for numbers (``40`` and ``40.0``);
  ``subsegments`` must be a whole number (``3`` or ``3.0``).  Booleans, strings, dates,
  arrays and tables are rejected where a number is expected.
* Unknown keys are errors (with a "did you mean" suggestion), so a misspelt key never
  silently falls back to a default.

Conversion to SI: lengths ``x 1e-3`` (mm -> m), masses ``x 1e-3`` (g -> kg), angles with
:func:`math.radians`.  The factor 1e-3 is applied to the decimal as written, as an exact
decimal shift before a single rounding, so ``hole_radius_mm = 30.1`` loads as exactly the
float ``0.0301`` (plain float arithmetic would give ``0.030100000000000002``).
:func:`dump_design` writes the shortest decimals that load back to the same floats; for
the few floats that no short decimal reaches, it writes a longer one (more than 17
significant digits, converted in exact decimal arithmetic, angles too), so
``load_design(dump_design(d)) == d`` for every design.

Realistic ranges (``REALISTIC_RANGES`` in :mod:`serpentail.design.vocabulary`): a value that passes
its rule but lies outside them (a length over 1000 mm or under 0.1 mm, a mass over
10 kg, ...) is almost always a unit slip and is rejected, with the converted value when
that fits (``geometry.hole_radius_mm = 0.034 mm: ... did you give m? ... = 34 mm``).  A
key written with another unit (``disk_to_joint_m``, ``disk_kg``, ``..._N_per_mm``) is
unknown, and its message gives the key and value to write instead.

Error messages
--------------
Every problem raises :class:`~serpentail.errors.DesignError` with a one-line message.
Messages about a value name its key path, the value as written, its unit and what is
allowed, e.g. ``segments[2].spring_stiffness_N_per_m = 0.0 N/m: must be > 0 N/m``.
Segment and cable numbers in key paths are 1-based (``segments[1]`` is the segment at the
base, ``segments[1].cable_angles_deg[2]`` its second cable), matching the cable names
``"1-2"`` of :attr:`~serpentail.design.tail.TailDesign.cable_names`.  Whatever the bytes of the
file, :func:`load_design` raises nothing but ``DesignError`` (an argument that is not a path
at all raises ``TypeError``).

Modules
-------
This module is the public face of the format, above
:class:`~serpentail.design.tail.TailDesign`.  The work is done below the dataclass, in
:mod:`~serpentail.design.toml_format` (the keys and their exact conversion to SI),
:mod:`~serpentail.design.toml_read` and :mod:`~serpentail.design.toml_write`, which deal
in the dataclass's keyword arguments and so need nothing from it; ``TailDesign.from_toml``
and ``TailDesign.to_toml`` call them directly (see :mod:`serpentail.design.tail`).
"""

from __future__ import annotations

import os

from .tail import TailDesign
from .toml_read import only_design_errors, parse_design

__all__ = ["load_design", "loads_design", "dump_design"]


def load_design(path: str | os.PathLike) -> TailDesign:
    """Read a design from a TOML file in mm, g and degrees.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file (UTF-8, an optional byte-order mark is ignored).

    Returns
    -------
    TailDesign
        The design, in SI units.

    Raises
    ------
    DesignError
        For any problem with the file: missing, unreadable, a directory, not UTF-8, not
        TOML, unknown or missing keys, wrong types, values out of range.  The message is one
        line and names the key path, the value as written, its unit and what is allowed.
    TypeError
        If ``path`` is not a path at all.
    """
    return TailDesign.from_toml(path)


def loads_design(data: bytes | str, source: str = "<string>") -> TailDesign:
    """Parse a design from TOML text or bytes; ``source`` names it in messages.

    Raises only :class:`~serpentail.errors.DesignError` (see :func:`load_design`).
    """
    with only_design_errors(source):
        return TailDesign(**parse_design(data, source))


def dump_design(design: TailDesign, path: str | os.PathLike | None = None) -> str:
    """Write a design as TOML text in mm, g and degrees (the layout of ``designs/paper.toml``).

    Parameters
    ----------
    design : TailDesign
        The design to write.
    path : str or os.PathLike, optional
        If given, the text is also written there, atomically: to a temporary file in the
        same directory which then replaces ``path``, so a failed write never leaves a
        partial file.  A symbolic link at ``path`` is followed.

    Returns
    -------
    str
        The TOML text; :func:`load_design` reads it back to an equal design.

    Raises
    ------
    TypeError
        If ``design`` is not a TailDesign.
    DesignError
        If the name holds characters TOML cannot store (lone surrogates).
    OSError
        If the file cannot be written (nothing is left behind).
    """
    if not isinstance(design, TailDesign):
        raise TypeError(f"dump_design expects a TailDesign, got {type(design).__name__}")
    return design.to_toml(path)
