"""``serpentail solve``: the static equilibrium of one command, as a table or JSON.

Without a command the cables are commanded to their straight-tail lengths.  Exit codes
are those of docs/cli.md: 0 for a verified, stable equilibrium; otherwise the code of the
failure's kind (:data:`serpentail.cli._common.EXIT_CODES`).
"""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING

from ..errors import InfeasibleCommandError
from ._common import (
    EXIT_OK,
    add_command_arguments,
    add_design_argument,
    design_from_args,
    lengths_from_args,
)

if TYPE_CHECKING:
    from ..design.tail import TailDesign
    from ..statics.equilibrium import StaticEquilibrium

NAME = "solve"
HELP = "static equilibrium for commanded cable lengths"
DESCRIPTION = (
    "Solve the exact statics (unilateral cables, joint stops, stability) of a tail. "
    "Without a command the cables are commanded to their straight-tail lengths."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """``--design``, ``--bend-deg`` / ``--lengths-mm``, ``--search``, ``--json``, ``--debug``."""
    add_design_argument(parser)
    add_command_arguments(parser)
    parser.add_argument(
        "--search",
        choices=("local", "global"),
        default="local",
        help="local (default): the equilibrium the cold start leads to; global: the "
        "lowest-energy stable equilibrium over many starts, and the others found",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")


def run(args: argparse.Namespace) -> int:
    """Solve the commanded statics; print the table (or the JSON object).

    Raises
    ------
    SerpentailError
        Bad input, or no verified, stable equilibrium (:func:`serpentail.require_success`).
    """
    from ..statics.solver import require_success, solve_statics

    design = design_from_args(args)
    lengths = lengths_from_args(design, args)
    if args.search == "global":
        eq = solve_statics(design, lengths, search="global")
    else:
        eq = solve_statics(design, lengths)
    try:
        require_success(eq)
    except InfeasibleCommandError as exc:
        _add_bend_hint(exc, design, args)
        raise
    if args.json:
        print(json.dumps(eq.to_dict(), indent=2))
    else:
        print(format_table(eq))
    return EXIT_OK


def _add_bend_hint(exc: InfeasibleCommandError, design: TailDesign, args) -> None:
    """Point at a ``--bend-deg`` angle beyond the joint limit, the likely cause."""
    if args.bend_deg is None:
        return
    import numpy as np

    limit = float(np.degrees(design.joint_limit_rad))
    beyond = [v for v in args.bend_deg if abs(v) > limit]
    if beyond:
        hint = (
            f"--bend-deg {beyond[0]:g} exceeds the joint limit of {limit:.4g} deg "
            f"(joint_limit_deg): every joint of that segment would have to bend that far"
        )
        exc.args = (f"{exc.message}; {hint}",)
        exc.hint = f"{hint}; {exc.hint}"


def format_table(eq: StaticEquilibrium) -> str:
    """Human-readable report of an equilibrium: joints, cables, base loads, residuals.

    Parameters
    ----------
    eq : StaticEquilibrium

    Returns
    -------
    str
        Angles [deg], stop reactions [N m], cable lengths [mm] and tensions [N], the
        base force [N] and moment [N m], the COM and tip [mm], and the residuals; after a
        global search, one line per other equilibrium found.  Values below
        :data:`serpentail.statics.equilibrium.PRINT_ZERO_TOL` (SI units) print as 0, so
        that round-off does not change the text between machines.
    """
    import numpy as np

    from ..statics.equilibrium import PRINT_ZERO_TOL, printed

    d = eq.design
    margin = "inf" if not np.isfinite(eq.stability_margin) else f"{eq.stability_margin:.4g}"
    state = "stable" if eq.stable else "UNSTABLE"
    lines = [
        f"{d.name or 'tail'}: {'equilibrium' if eq.success else 'NO VERIFIED EQUILIBRIUM'}"
        f" ({state}, stability margin {margin} N m/rad^2)",
        "",
        f"{'joint':>5}  {'beta [deg]':>11}  {'gamma [deg]':>11}  stop reaction [N m]",
    ]
    for i, (b, g) in enumerate(zip(eq.beta_deg, eq.gamma_deg, strict=True)):
        stops = []
        for h, name in ((0, "beta"), (1, "gamma")):
            m = 2 * i + h
            if eq.stop_sign[m]:
                stops.append(f"{name} {printed(eq.stop_reactions_Nm[m]):.4g}")
        b, g = round(float(b), 4) + 0.0, round(float(g), 4) + 0.0  # no "-0.0000"
        lines.append(f"{i + 1:>5}  {b:>11.4f}  {g:>11.4f}  {', '.join(stops)}".rstrip())
    lines += [
        "",
        f"{'cable':>5}  {'commanded [mm]':>14}  {'path [mm]':>10}  {'tension [N]':>11}  state",
    ]
    for n, lc, path, t, taut in zip(
        d.cable_names,
        eq.commanded_lengths_m,
        eq.cable_lengths_m,
        eq.tensions_N,
        eq.taut,
        strict=True,
    ):
        lines.append(
            f"{n:>5}  {lc * 1e3:>14.4f}  {path * 1e3:>10.4f}  {round(float(t), 4) + 0.0:>11.4f}  "
            f"{'taut' if taut else 'slack'}"
        )
    vec = lambda v, s=1.0: "[" + ", ".join(f"{printed(x) * s:.4g}" for x in v) + "]"  # noqa: E731
    res = lambda v: f"{v:.2g}" if v >= PRINT_ZERO_TOL else f"< {PRINT_ZERO_TOL:.0e}"  # noqa: E731
    r = eq.residuals
    lines += [
        "",
        f"base force [N] (tail on mount): {vec(eq.base_force_N)}",
        f"base moment [N m] about base origin: {vec(eq.base_moment_Nm)}",
        f"tail COM [mm]: {vec(eq.com_m, 1e3)}   tip [mm]: {vec(eq.tip_position_m, 1e3)}",
        f"residuals: equilibrium {res(r.equilibrium_Nm)} N m, taut length "
        f"{res(r.length_error_m)} m, slack violation {res(r.slack_violation_m)} m",
        f"status: {eq.message}",
    ]
    if eq.search == "global":
        lines += ["", *_other_equilibria_lines(eq)]
    return "\n".join(lines)


def _other_equilibria_lines(eq: StaticEquilibrium) -> list[str]:
    """One line per other stable equilibrium of a global search (energy, angles, taut)."""
    from ..statics.equilibrium import printed

    if not eq.other_equilibria:
        return ["global search: no other stable equilibrium found"]
    n = len(eq.other_equilibria)
    lines = [f"global search: {n} other stable equilibri{'um' if n == 1 else 'a'} (energy order)"]
    for k, other in enumerate(eq.other_equilibria, 1):
        angles = " ".join(
            f"{round(float(v), 2) + 0.0:g}" for v in (*other.beta_deg, *other.gamma_deg)
        )
        taut = " ".join(n for n, t in zip(eq.design.cable_names, other.taut, strict=True) if t)
        lines.append(
            f"  {k}: energy {other.energy_J:.6g} J ({printed(other.energy_J - eq.energy_J):+.3g} J "
            f"vs returned), "
            f"beta then gamma [deg]: {angles}; taut: {taut or 'none'}"
        )
    return lines
