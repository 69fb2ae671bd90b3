"""``serpentail simulate``: dynamics in MuJoCo, the loads the moving tail puts on the robot.

The tail starts at rest in the exact static equilibrium of the start command (the
straight lengths, or ``--from-bend-deg`` / ``--from-lengths-mm``) and moves toward the
target command (``--bend-deg`` / ``--lengths-mm``) along a ramp, a step or a sine.  One
row every ``--sample-ms`` goes to ``--csv``; ``--json`` prints the final state, the
peaks and the checks; ``--plot`` draws the motion.  Needs ``pip install
'serpentail[mujoco]'`` (docs/dynamics.md).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from ..errors import CommandError
from ._common import EXIT_OK, add_command_arguments, add_design_argument, design_from_args

NAME = "simulate"
HELP = "simulate the tail in MuJoCo while its cable commands move (loads on the robot)"


def add_arguments(parser) -> None:
    """Arguments of ``serpentail simulate``."""
    add_design_argument(parser)
    add_command_arguments(parser)
    start = parser.add_mutually_exclusive_group()
    start.add_argument(
        "--from-bend-deg", nargs="+", type=float, metavar="DEG",
        help="start command as a uniform bend, beta_1..beta_n gamma_1..gamma_n [deg] "
        "(default: the straight lengths)",
    )  # fmt: skip
    start.add_argument(
        "--from-lengths-mm", nargs="+", type=float, metavar="MM",
        help="start command as cable lengths [mm]",
    )  # fmt: skip
    parser.add_argument(
        "--profile", default="ramp", metavar="NAME",
        help="ramp (linear over --ramp-s, then held), step, or sine (between start and "
        "target, --period-s, --cycles); default ramp",
    )  # fmt: skip
    parser.add_argument("--ramp-s", type=float, default=1.0, metavar="S", help="ramp time [s]")
    parser.add_argument("--period-s", type=float, default=1.0, metavar="S", help="sine period [s]")
    parser.add_argument("--cycles", type=float, default=1.0, metavar="N", help="sine cycles")
    parser.add_argument(
        "--duration-s", type=float, default=None, metavar="S",
        help="simulated time [s] (default: the profile's active time + 1 s)",
    )  # fmt: skip
    parser.add_argument(
        "--sample-ms", type=float, default=1.0, metavar="MS",
        help="time between two output rows [ms] (default 1)",
    )  # fmt: skip
    parser.add_argument("--mount", choices=("fixed", "free"), default="fixed", help="the base")
    parser.add_argument(
        "--body-mass-kg", type=float, default=None, metavar="M",
        help="free mount: mass of the robot's body [kg] (default 3)",
    )  # fmt: skip
    parser.add_argument(
        "--body-inertia-kgm2", nargs=3, type=float, default=None, metavar=("IXX", "IYY", "IZZ"),
        help="free mount: principal inertias about the body's COM (base origin) along base "
        "x, y, z [kg m^2] (default 0.028125 0.025 0.008125)",
    )  # fmt: skip
    parser.add_argument("--no-gravity", action="store_true", help="no gravity (in flight)")
    parser.add_argument("--csv", metavar="FILE", help="write the samples as CSV ('-': stdout)")
    parser.add_argument(
        "--columns", nargs="+", metavar="NAME", help="CSV columns to write (default: all)"
    )
    parser.add_argument("--plot", metavar="FILE.png", help="draw the motion to this image")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--no-progress", action="store_true", help="never show a progress bar")


def _check_args(args) -> None:
    from ..mujoco.profiles import PROFILES

    if args.profile not in PROFILES:
        raise CommandError(
            f"--profile {args.profile}: unknown profile; choose one of {', '.join(PROFILES)}"
        )
    checks = [("--ramp-s", args.ramp_s, "s"), ("--period-s", args.period_s, "s")]
    checks += [("--cycles", args.cycles, ""), ("--sample-ms", args.sample_ms, "ms")]
    for flag, value, unit in checks:
        if not (math.isfinite(value) and value > 0):
            raise CommandError(f"{flag} {value:g}: must be a finite number > 0 {unit}".rstrip())
    if args.duration_s is not None and not (
        math.isfinite(args.duration_s) and args.duration_s >= 0
    ):
        raise CommandError(f"--duration-s {args.duration_s:g}: must be a finite number >= 0 s")
    if args.mount == "fixed" and (args.body_mass_kg is not None or args.body_inertia_kgm2):
        raise CommandError("--body-mass-kg / --body-inertia-kgm2 need --mount free")


def _commands(design, args):
    from ._common import lengths_from_args

    target = lengths_from_args(design, args)
    start_ns = argparse.Namespace(bend_deg=args.from_bend_deg, lengths_mm=args.from_lengths_mm)
    try:
        start = lengths_from_args(design, start_ns)
    except CommandError as exc:
        raise CommandError(str(exc).replace("--bend-deg", "--from-bend-deg").replace(
            "--lengths-mm", "--from-lengths-mm")) from None  # fmt: skip
    return start, target


def _mount(args):
    from ..mujoco.free_mount import FreeMount

    if args.mount == "fixed":
        return None
    kw = {}
    if args.body_mass_kg is not None:
        kw["mass_kg"] = args.body_mass_kg
    if args.body_inertia_kgm2 is not None:
        kw["inertia_kg_m2"] = tuple(args.body_inertia_kgm2)
    return FreeMount(**kw)


def run(args) -> int:
    """Simulate, then write the CSV, the plot and the summary."""
    _check_args(args)
    from ..mujoco.profiles import named_profile
    from ..mujoco.simulate import simulate
    from ..mujoco.trajectory import check_columns, csv_columns

    design = design_from_args(args)
    mount = _mount(args)
    if args.columns is not None:
        names = csv_columns(design, mount is not None)
        extra = [f"L_cmd_{n}_mm" for n in design.cable_names]
        check_columns(args.columns, names + extra + ["energy_potential_J", "energy_kinetic_J"])
        if args.csv is None:
            raise CommandError("--columns: needs --csv FILE")
    start, target = _commands(design, args)
    profile = named_profile(
        design, args.profile, start, target,
        ramp_s=args.ramp_s, period_s=args.period_s, cycles=args.cycles,
    )  # fmt: skip
    traj = simulate(
        design, profile, duration_s=args.duration_s, sample_s=args.sample_ms * 1e-3,
        mount=mount, gravity=not args.no_gravity,
        progress=False if args.no_progress else None,
    )  # fmt: skip
    if args.csv is not None:
        text = traj.to_csv(None if args.csv == "-" else args.csv, columns=args.columns)
        if args.csv == "-":
            sys.stdout.write(text)
    if args.plot is not None:
        from ..mujoco.plot import plot_trajectory

        plot_trajectory(traj, args.plot)
    if args.json:
        print(json.dumps(traj.to_dict(), indent=2))
    elif args.csv != "-":
        print(_summary(traj))
    return EXIT_OK


def _summary(traj) -> str:
    peaks = traj.peaks()
    f = peaks["peak_base_force_N"]
    m = peaks["peak_base_moment_Nm"]

    def fmt(d, unit):
        return ", ".join(
            f"{ax} {v['value']:+.3f} {unit} at {v['t_s']:.3f} s" for ax, v in d.items()
        )

    lines = [
        f"simulated {traj.duration_s:g} s in {traj.n_steps} MuJoCo steps "
        f"({traj.realtime_factor:.0f}x real time), {traj.t_s.size} samples",
        f"peak base force: {fmt(f, 'N')}",
        f"peak base moment: {fmt(m, 'N m')}",
        f"static base moment at start / end [N m]: {traj.start.base_moment_Nm.round(4)} / "
        f"{traj.end.base_moment_Nm.round(4)}",
        f"settled at the end: {'yes' if traj.settled else 'no'}",
    ]
    if traj.body_rpy_rad is not None:
        rpy = traj.to_dict()["body_rotation_deg"]
        lines.append(
            "body rotation at the end [deg]: "
            + ", ".join(f"{k} {v:+.3f}" for k, v in rpy.items())
            + f" (angular momentum drift {traj.angular_momentum_drift():.1e})"
        )
    return "\n".join(lines)
