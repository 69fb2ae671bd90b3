"""The general suite: cold and warm solves on seeded random designs and on long paper tails.

``serpentail bench --suite general`` (docs/performance.md, "General designs").  Its
workload:

* :func:`random_case`: a seeded random design over the ranges of the issue that asked
  for the suite (1-4 segments, 1-8 subsegments and 2-5 cables per segment, spring
  stiffness 500-30 000 N/m log-uniform, preload 0-10 N, joint limits 15-60 deg, the
  paper's subsegment geometry and masses, the hole radius reduced where the limit needs
  it to clear the next disk), commanded by a uniform bend of every segment up to the
  limit or by the straight lengths moved by -8 ... +4 mm cable by cable;
* :func:`paper_long_cases`: the paper's tail (80 mm subsegments, Table 3) with 2 x 10,
  2 x 20 and 2 x 40 subsegments, at the straight lengths ("unbent") and bent by the
  scaling's recipe (:data:`serpentail.bench.cases.SCALING_SEGMENT_BEND_DEG`: segment
  totals beta +30 / -30 deg, gamma +15 / +9 deg, spread evenly over the joints).

Every case is solved cold (timed, its route read off the message); the warm chain is 20
steps of 0.05 mm per cable towards the straight lengths, each solved from the step
before.  Where a cold solve fails, an independent multi-start (:data:`MULTI_STARTS`
solves from seeded random configurations within the joint limits) decides whether a
stable equilibrium exists, so that the count of failures where one exists is honest.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from ..design.paper import PAPER_FIELDS
from ..design.segment import Segment
from ..design.tail import TailDesign
from ..model.cables import cable_lengths, straight_cable_lengths
from ..model.kinematic_model import uniform_bend
from ..statics.solver import solve_statics
from .cases import SCALING_SEGMENT_BEND_DEG, Case
from .machine import load_average, machine_info

__all__ = [
    "GENERAL_SEED",
    "JOINT_BINS",
    "MULTI_STARTS",
    "PAPER_LONG_SUBSEGMENTS",
    "general_cases",
    "joint_band",
    "multi_start_exists",
    "paper_long_cases",
    "random_case",
    "route_of",
    "run_general",
]

#: Seed of the random designs.
GENERAL_SEED = 20261215
#: Random designs in a full run, and in ``--quick``.
FULL_CASES, QUICK_CASES = 120, 24
#: Subsegments per segment of the paper's long tails.
PAPER_LONG_SUBSEGMENTS = (10, 20, 40)
#: Random starts of the independent existence check.
MULTI_STARTS = 12
#: Joint-count bins of the table (upper ends, inclusive).
JOINT_BINS = (12, 24, 40, 64)
#: Warm chain: steps, and the step of every cable towards its straight length [m].
CHAIN_STEPS, CHAIN_STEP_M = 20, 0.05e-3


def random_case(rng: np.random.Generator, index: int = 0) -> Case:
    """Draw one random design and command (see the module).

    Parameters
    ----------
    rng : numpy.random.Generator
    index : int
        Number in the case's name.

    Returns
    -------
    Case
        Named ``"random <index> (<joints> joints, bend|straight)"``.
    """
    n_seg = int(rng.integers(1, 5))
    limit_deg = float(rng.uniform(15.0, 60.0))
    lim = math.radians(limit_deg)
    fields = dict(PAPER_FIELDS)
    a, b = fields["disk_to_joint_m"], fields["joint_to_disk_m"]
    phi = math.acos(math.cos(lim) ** 2)
    r_max = (min(a + b * math.cos(phi), b + a * math.cos(phi)) - 1e-3) / math.sin(phi)
    fields["hole_radius_m"] = min(fields["hole_radius_m"], 0.9 * r_max)
    fields["spring_radius_m"] = min(fields["spring_radius_m"], 0.5 * fields["hole_radius_m"])
    fields["joint_limit_rad"] = lim
    fields["name"] = f"random {index}"
    segments = []
    for _ in range(n_seg):
        n_cab = int(rng.integers(2, 6))
        offset = rng.uniform(0.0, 2.0 * math.pi)
        slots = np.sort(rng.choice(36, n_cab, replace=False))
        angles = tuple(offset + math.radians(10.0 * s + rng.uniform(0.0, 5.0)) for s in slots)
        stiffness = math.exp(rng.uniform(math.log(500.0), math.log(30000.0)))
        segments.append(
            Segment(int(rng.integers(1, 9)), angles, stiffness, float(rng.uniform(0.0, 10.0)))
        )
    design = TailDesign(segments=tuple(segments), **fields)
    if rng.random() < 0.5:
        beta = rng.uniform(-limit_deg, limit_deg, n_seg)
        gamma = rng.uniform(-limit_deg, limit_deg, n_seg)
        lengths, kind = cable_lengths(design, uniform_bend(design, beta, gamma)), "bend"
    else:
        shift = rng.uniform(-8.0, 4.0, design.n_cables) * 1e-3
        lengths, kind = straight_cable_lengths(design) + shift, "straight"
    return Case(f"random {index} ({design.n_joints} joints, {kind})", design, lengths)


def paper_long_cases() -> list[Case]:
    """Build the paper's tail at 2 x 10, 2 x 20, 2 x 40 subsegments, unbent and bent.

    Returns
    -------
    list of Case
        Named ``"paper 2 x <n> unbent"`` and ``"paper 2 x <n> bent"``.
    """
    out = []
    paper = TailDesign.paper()
    for n in PAPER_LONG_SUBSEGMENTS:
        design = paper
        for j in range(paper.n_segments):
            design = design.replace_segment(j, subsegments=n)
        design = design.replace(name=f"paper, 2 x {n} subsegments of 80 mm")
        (b1, b2), (g1, g2) = SCALING_SEGMENT_BEND_DEG
        bent = cable_lengths(design, uniform_bend(design, [b1 / n, b2 / n], [g1 / n, g2 / n]))
        out.append(Case(f"paper 2 x {n} unbent", design, straight_cable_lengths(design)))
        out.append(Case(f"paper 2 x {n} bent", design, bent))
    return out


def general_cases(n_random: int, seed: int = GENERAL_SEED) -> list[Case]:
    """``n_random`` seeded random cases, then :func:`paper_long_cases`.

    Parameters
    ----------
    n_random : int
    seed : int

    Returns
    -------
    list of Case
    """
    rng = np.random.default_rng(seed)
    return [random_case(rng, k) for k in range(n_random)] + paper_long_cases()


def joint_band(joints: int) -> str:
    """Return the :data:`JOINT_BINS` band of a joint count, as the table names it ("13-24")."""
    lo = 1
    for hi in JOINT_BINS:
        if joints <= hi:
            return f"{lo}-{hi}"
        lo = hi + 1
    return f">{JOINT_BINS[-1]}"


def route_of(message: str) -> str:
    """Return the phase that found a result, read off its message (``"continuation"``, ...)."""
    if not message.startswith("converged ("):
        return "none"
    return message[len("converged (") :].split(",")[0].rstrip(")")


def multi_start_exists(case: Case, starts: int = MULTI_STARTS, seed: int = 0) -> bool:
    """Tell whether solves from random configurations within the limits find a stable one.

    Parameters
    ----------
    case : Case
    starts : int
    seed : int

    Returns
    -------
    bool
    """
    rng = np.random.default_rng(seed)
    lim = case.design.joint_limit_rad
    for _ in range(starts):
        q0 = rng.uniform(-lim, lim, case.design.n_joints)
        eq = solve_statics(case.design, case.lengths_m, initial=q0)
        if eq.success and eq.stable:
            return True
    return False


def _solve_case(case: Case) -> dict:
    """Solve one case cold and along its warm chain; the numbers of the report."""
    t0 = time.perf_counter()
    eq = solve_statics(case.design, case.lengths_m)
    cold_ms = (time.perf_counter() - t0) * 1e3
    entry = {
        "case": case.name,
        "joints": case.design.n_joints,
        "paper": case.name.startswith("paper"),
        "cold_ms": cold_ms,
        "success": bool(eq.success and eq.stable),
        "status": eq.status,
        "route": route_of(eq.message),
        "snap_through": "snap-through" in eq.message,
        "stable_exists": None,
        "warm_per_s": None,
    }
    if not entry["success"]:
        entry["stable_exists"] = eq.status != "infeasible" and multi_start_exists(case)
        return entry
    step = np.sign(straight_cable_lengths(case.design) - case.lengths_m) * CHAIN_STEP_M
    prev, ok = eq, True
    t0 = time.perf_counter()
    for k in range(1, CHAIN_STEPS + 1):
        prev = solve_statics(case.design, case.lengths_m + k * step, initial=prev)
        ok = ok and prev.success
    entry["warm_per_s"] = CHAIN_STEPS / (time.perf_counter() - t0) if ok else None
    return entry


def _summary(rows: list[dict]) -> dict:
    """Return the counts and percentiles of the cold solves, by joint bin and in all."""
    bins, low = [], 0
    for high in JOINT_BINS:
        sel = [r for r in rows if not r["paper"] and low < r["joints"] <= high]
        bins.append({"joints": f"{low + 1}-{high}", **_stats(sel)})
        low = high
    random_rows = [r for r in rows if not r["paper"]]
    return {"bins": bins, "all_random": _stats(random_rows), "all": _stats(rows)}


#: The routes of the fast path and the globalised methods (not the scipy descents).
FAST_ROUTES = ("interior point", "Newton from the start", "continuation")


def _stats(sel: list[dict]) -> dict:
    """Count, successes, routes and percentiles of a selection of rows.

    The times are those of the solves; a command that no configuration within the joint
    limits meets (status ``"infeasible"``) has no equilibrium to solve for, and its
    verdict's time is counted apart (``infeasible``, ``infeasible_max_ms``).
    """
    solves = [r for r in sel if r["status"] != "infeasible"]
    verdicts = [r["cold_ms"] for r in sel if r["status"] == "infeasible"]
    ms = np.array([r["cold_ms"] for r in solves], dtype=float)
    warm = [r["warm_per_s"] for r in sel if r["warm_per_s"]]
    solved = [r for r in sel if r["success"]]
    return {
        "cases": len(sel),
        "success": len(solved),
        "infeasible": len(verdicts),
        "infeasible_max_ms": float(max(verdicts)) if verdicts else math.nan,
        "fast_or_continuation": sum(r["route"] in FAST_ROUTES for r in solved),
        "slsqp_or_later": sum(r["route"] not in FAST_ROUTES for r in solved),
        "failed_where_stable_exists": sum(bool(r["stable_exists"]) for r in sel),
        "median_ms": float(np.median(ms)) if len(ms) else math.nan,
        "p99_ms": float(np.percentile(ms, 99)) if len(ms) else math.nan,
        "max_ms": float(np.max(ms)) if len(ms) else math.nan,
        "warm_median_per_s": float(np.median(warm)) if warm else math.nan,
    }


def run_general(quick: bool = False, log: Callable[[str], None] | None = None) -> dict:
    """Run the general suite; returns its report (JSON-ready ``dict``).

    Parameters
    ----------
    quick : bool
        :data:`QUICK_CASES` random designs instead of :data:`FULL_CASES`.
    log : callable, optional
        Receives progress lines.

    Returns
    -------
    dict
        ``suite`` (``"general"``), ``machine``, ``seed``, ``cases`` (one entry per case),
        ``summary`` and ``wall_s``.
    """
    log = log or (lambda line: None)
    t_start = time.perf_counter()
    report: dict = {"suite": "general", "machine": machine_info(), "seed": GENERAL_SEED}
    cases = general_cases(QUICK_CASES if quick else FULL_CASES)
    solve_statics(cases[0].design, cases[0].lengths_m)  # compile before timing
    rows = []
    for k, case in enumerate(cases):
        rows.append(_solve_case(case))
        if (k + 1) % 10 == 0 or k + 1 == len(cases):
            log(f"bench: general suite, {k + 1} of {len(cases)} cases")
    report["cases"] = rows
    report["summary"] = _summary(rows)
    report["machine"]["load_average_end"] = load_average()
    report["wall_s"] = time.perf_counter() - t_start
    return report


#: The suite's targets (issue 12), printed next to the measurements.
TARGETS = (
    "success wherever a stable equilibrium exists",
    "fast path or continuation for >= 95 % of cases",
    "cold solve up to 64 joints: median <= 1 ms, 99th percentile <= 10 ms",
    "paper geometry 2 x 40: <= 20 ms, bent or not",
    "warm-started solves along the same chains: >= 10 000 per second",
)


def format_general(report: dict) -> str:
    """Format the general suite's report: the table by joints, the long tails, the machine.

    Parameters
    ----------
    report : dict
        A report of :func:`run_general`.

    Returns
    -------
    str
    """
    from .report import fmt_ms, format_machine, markdown_table

    summary = report["summary"]
    headers = ["joints", "cases", "ok", "infeasible", "fast", "later",
               "failed, stable exists", "median", "p99", "max", "warm /s"]  # fmt: skip

    def row(label, s):
        return [
            label,
            str(s["cases"]),
            str(s["success"]),
            str(s["infeasible"]),
            str(s["fast_or_continuation"]),
            str(s["slsqp_or_later"]),
            str(s["failed_where_stable_exists"]),
            fmt_ms(s["median_ms"]),
            fmt_ms(s["p99_ms"]),
            fmt_ms(s["max_ms"]),
            f"{s['warm_median_per_s']:,.0f}" if math.isfinite(s["warm_median_per_s"]) else "-",
        ]

    rows = [row(b["joints"], b) for b in summary["bins"]]
    rows.append(row("all random", summary["all_random"]))
    paper = [r for r in report["cases"] if r["paper"]]
    long_rows = [
        [r["case"], str(r["joints"]), r["status"], r["route"], fmt_ms(r["cold_ms"]),
         f"{r['warm_per_s']:,.0f}" if r["warm_per_s"] else "-"]
        for r in paper
    ]  # fmt: skip
    out = [
        "# serpentail bench --suite general",
        "",
        f"Seeded random designs (seed {report['seed']}) and the paper's long tails, "
        "cold solves; warm: a 20-step chain from each answer (solves per second).",
        "",
        "## Random designs, by number of joints",
        "",
        markdown_table(headers, rows),
        "",
        "ok: a stable equilibrium, certified.  infeasible: commands that no configuration "
        "within the joint limits meets (nothing to solve; their verdicts took up to "
        f"{fmt_ms(summary['all_random']['infeasible_max_ms'])} ms and are not in the times).  "
        f"fast: found by {', '.join(FAST_ROUTES)}; later: by the scipy descents.  "
        "Times in ms, of the cold solves.",
        "",
        "## The paper's geometry, long tails",
        "",
        markdown_table(["case", "joints", "status", "route", "cold", "warm /s"], long_rows),
        "",
        "## Targets",
        "",
        *[f"- {t}" for t in TARGETS],
        "",
    ]
    return "\n".join(out + format_machine(report))
