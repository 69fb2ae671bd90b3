"""``serpentail inverse``: the cable commands that hold the tail at a tip, COM or bend target.

Exit codes (docs/cli.md): 0 when the target is met by a verified, stable equilibrium;
:data:`~serpentail.cli._common.EXIT_UNREACHABLE` when it is unreachable (the JSON or table
is still printed, with the nearest point); 3 when no verified answer was found.  A path
exits with the code of its worst step.
"""

from __future__ import annotations

import argparse
import json

from ..errors import CommandError
from ._common import (
    EXIT_NO_EQUILIBRIUM,
    EXIT_OK,
    EXIT_UNREACHABLE,
    add_design_argument,
    design_from_args,
)

NAME = "inverse"
HELP = "cable commands that hold the tail at a tip, COM or bend target"
DESCRIPTION = (
    "Solve the inverse statics: the cable commands under which the tail holds its tip, "
    "its center of mass or the kinematic model's segment ends (--bend-deg, gravity "
    "compensation) in stable equilibrium, with the least sum of squared tensions "
    "(docs/inverse.md)."
)

#: Exit code of each inverse status.
STATUS_EXIT = {"ok": EXIT_OK, "unreachable": EXIT_UNREACHABLE, "not_converged": EXIT_NO_EQUILIBRIUM}
#: Accepted headers of a --path-csv file, and the target each one names.
PATH_HEADERS = {
    ("tip_x_mm", "tip_y_mm", "tip_z_mm"): "tip_m",
    ("com_x_mm", "com_y_mm", "com_z_mm"): "com_m",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the target (one of four), tension bounds, tolerance and ``--json``."""
    add_design_argument(parser)
    target = parser.add_mutually_exclusive_group(required=True)
    target.add_argument(
        "--tip-mm",
        nargs="+",
        type=float,
        metavar="X",
        help="tip (last disk center) target X Y Z [mm], base frame",
    )
    target.add_argument(
        "--com-mm", nargs="+", type=float, metavar="X", help="tail center-of-mass target X Y Z [mm]"
    )
    target.add_argument(
        "--bend-deg",
        nargs="+",
        type=float,
        metavar="DEG",
        help="segment ends of the uniform-bend model: beta_1..beta_n then "
        "gamma_1..gamma_n [deg] (gravity compensation)",
    )
    target.add_argument(
        "--path-csv",
        metavar="FILE",
        help="a path: CSV with columns tip_x_mm,tip_y_mm,tip_z_mm "
        "(or com_x_mm,com_y_mm,com_z_mm), one target per row",
    )
    parser.add_argument(
        "--tip-axis",
        nargs="+",
        type=float,
        metavar="A",
        help="with --tip-mm: direction of the last disk's z axis A_x A_y A_z",
    )
    parser.add_argument(
        "--min-tension-N",
        type=float,
        default=0.0,
        metavar="T",
        help="every cable carries at least T [N] (default 0)",
    )
    parser.add_argument(
        "--max-tension-N",
        type=float,
        default=None,
        metavar="T",
        help="no cable carries more than T [N] (default: no bound)",
    )
    parser.add_argument(
        "--tolerance-mm",
        type=float,
        default=0.01,
        metavar="MM",
        help="a target is met within this distance [mm] (default 0.01)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON on stdout")


def _three(flag: str, values) -> list[float]:
    if len(values) != 3:
        raise CommandError(f"{flag}: need 3 values X Y Z in mm, got {len(values)}")
    return [v * 1e-3 for v in values]


def _finite(flag: str, value: float, unit: str) -> None:
    import math

    if not math.isfinite(value):
        raise CommandError(f"{flag} = {value!r} {unit}: must be a finite number")


def target_kwargs(design, args) -> dict:
    """Return the ``solve_inverse`` keyword of the target flag (SI), checked at the boundary."""
    if args.tip_axis is not None and args.tip_mm is None:
        raise CommandError("--tip-axis: give it with --tip-mm (a direction at the tip)")
    if args.tip_mm is not None:
        out = {"tip_m": _three("--tip-mm", args.tip_mm)}
        if args.tip_axis is not None:
            if len(args.tip_axis) != 3:
                raise CommandError(
                    f"--tip-axis: need 3 values A_x A_y A_z, got {len(args.tip_axis)}"
                )
            out["tip_axis"] = list(args.tip_axis)
        return out
    if args.com_mm is not None:
        return {"com_m": _three("--com-mm", args.com_mm)}
    n = design.n_segments
    if len(args.bend_deg) != 2 * n:
        raise CommandError(
            f"--bend-deg: need {2 * n} values for {n} segments (beta_1..beta_{n} then "
            f"gamma_1..gamma_{n}, deg), got {len(args.bend_deg)}"
        )
    return {"bend_deg": (args.bend_deg[:n], args.bend_deg[n:])}


def read_path_csv(path: str) -> tuple[str, list[list[float]]]:
    """``(keyword, targets [m])`` of a --path-csv file (header: :data:`PATH_HEADERS`)."""
    import csv

    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise CommandError(f"--path-csv {path}: cannot read ({exc.strerror})") from None
    if not rows:
        raise CommandError(f"--path-csv {path}: empty file, need a header and rows")
    header = tuple(c.strip() for c in rows[0])
    found = [(cols, k) for cols, k in PATH_HEADERS.items() if all(c in header for c in cols)]
    if found:
        cols, kind = found[0]
        idx = [header.index(c) for c in cols]
    else:
        allowed = " or ".join(",".join(c) for c in PATH_HEADERS)
        raise CommandError(
            f"--path-csv {path}: header {','.join(header)!r}; need columns {allowed} [mm]"
        )
    out = []
    for line, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        try:
            out.append([float(row[i]) * 1e-3 for i in idx])
        except (ValueError, IndexError):
            raise CommandError(
                f"--path-csv {path}, line {line}: need 3 numbers in mm in "
                f"columns {', '.join(header[i] for i in idx)}, got {row!r}"
            ) from None
    if not out:
        raise CommandError(f"--path-csv {path}: no target rows after the header")
    return kind, out


def run(args: argparse.Namespace) -> int:
    """Solve the inverse; print the summary (or JSON); exit by the status."""
    from ..inverse import solve_inverse, solve_inverse_path

    design = design_from_args(args)
    _finite("--min-tension-N", args.min_tension_N, "N")
    _finite("--tolerance-mm", args.tolerance_mm, "mm")
    bounds = {"tension_min_N": args.min_tension_N, "tolerance_m": args.tolerance_mm * 1e-3}
    if args.max_tension_N is not None:
        _finite("--max-tension-N", args.max_tension_N, "N")
        bounds["tension_max_N"] = args.max_tension_N
    if args.path_csv is not None:
        kind, targets = read_path_csv(args.path_csv)
        res = solve_inverse_path(design, **{kind: targets}, **bounds)
        print(res.to_json() if args.json else res.to_csv(), end="")
        return max(STATUS_EXIT[s] for s in res.status)
    inv = solve_inverse(design, **target_kwargs(design, args), **bounds)
    if args.json:
        print(json.dumps(inv.to_dict(), indent=2))
    else:
        print(format_summary(inv))
    return STATUS_EXIT[inv.status]


def format_summary(inv) -> str:
    """Human-readable answer: the target, what is reached, the commands and tensions."""
    import numpy as np

    d = inv.equilibrium.design
    pts = np.atleast_2d(inv.achieved_m) * 1e3
    tgt = np.atleast_2d(inv.target_m) * 1e3
    lines = [
        f"{d.name or 'tail'}: inverse {inv.target_kind} target: {inv.status}",
        f"  {inv.message}",
    ]
    if inv.hint:
        lines.append(f"  hint: {inv.hint}")
    lines.append(f"{'point':>5}  {'target [mm]':>30}  {'achieved [mm]':>30}  error [mm]")
    for k, (t, a, e) in enumerate(zip(tgt, pts, inv.point_errors_m, strict=True)):
        ts = ", ".join(f"{v:.3f}" for v in t)
        as_ = ", ".join(f"{v:.3f}" for v in a)
        lines.append(f"{k + 1:>5}  {ts:>30}  {as_:>30}  {e * 1e3:.4g}")
    lines.append(f"{'cable':>5}  {'command [mm]':>12}  {'tension [N]':>11}  state")
    eq = inv.equilibrium
    for n, lc, t, taut in zip(
        d.cable_names, inv.commanded_lengths_m, eq.tensions_N, eq.taut, strict=True
    ):
        lines.append(f"{n:>5}  {lc * 1e3:>12.4f}  {t:>11.4f}  {'taut' if taut else 'slack'}")
    lines.append(f"stable: {eq.stable}   reached by a cold solve: {inv.reached_cold}")
    return "\n".join(lines)
