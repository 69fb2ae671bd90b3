"""``serpentail export-mjcf``: write a tail as a MuJoCo MJCF model.

The cable commands (``--bend-deg`` / ``--lengths-mm``, default: straight tail) become the
upper length limits of the cable tendons.  Writing the XML needs no MuJoCo.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..errors import CommandError
from ..fileio import write_atomic
from ._common import (
    EXIT_OK,
    add_command_arguments,
    add_design_argument,
    design_from_args,
    lengths_from_args,
)

NAME = "export-mjcf"
HELP = "write the tail as a MuJoCo MJCF model (cable commands become tendon length limits)"


def add_arguments(parser) -> None:
    """Arguments of ``serpentail export-mjcf``."""
    add_design_argument(parser)
    add_command_arguments(parser)
    parser.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        default="tail.xml",
        help="MJCF file to write (default: tail.xml)",
    )
    parser.add_argument(
        "--damping",
        type=float,
        default=0.0,
        metavar="NMS_PER_RAD",
        help="viscous damping of every joint [N m s/rad] (default: 0)",
    )
    parser.add_argument(
        "--timestep-ms",
        type=float,
        default=1.0,
        metavar="MS",
        help="simulation time step [ms] (default: 1)",
    )


def run(args) -> int:
    """Build the MJCF of the chosen design and command and write it to ``--output``."""
    from ..mujoco.mjcf import SimulationOptions, to_mjcf

    for flag, value, rule in (
        ("--timestep-ms", args.timestep_ms, ">0"),
        ("--damping", args.damping, ">=0"),
    ):
        if not (math.isfinite(value) and (value > 0 if rule == ">0" else value >= 0)):
            raise CommandError(f"{flag} {value:g}: must be {rule[0]} {rule[1:]}")
    design = design_from_args(args)
    lengths = lengths_from_args(design, args)
    options = SimulationOptions(
        timestep_s=args.timestep_ms * 1e-3, joint_damping_Nms_per_rad=args.damping
    )
    xml = to_mjcf(design, lengths, options=options)
    path = Path(args.output)
    if path.is_dir():
        raise CommandError(f"--output {args.output}: is a directory, need a file name")
    if not path.parent.exists():
        raise CommandError(f"--output {args.output}: directory {path.parent} does not exist")
    try:
        write_atomic(path, xml)
    except OSError as exc:
        raise CommandError(f"--output {args.output}: cannot write ({exc.strerror})") from None
    lengths_mm = ", ".join(
        f"{n} {v * 1e3:.3f}" for n, v in zip(design.cable_names, lengths, strict=True)
    )
    print(
        f"wrote {path}: MuJoCo model of '{design.name or 'tail'}' "
        f"({design.n_joints} joints, {design.n_cables} cables; cable limits [mm]: {lengths_mm})"
    )
    return EXIT_OK
