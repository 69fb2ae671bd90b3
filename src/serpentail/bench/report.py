"""The tables of a benchmark report, as plain text / markdown, one function per table.

:func:`format_report` joins, in order: :func:`format_header` (the cases and the first
call), :func:`format_methods` (the method table and its notes), :func:`format_startup`,
:func:`format_scaling`, :func:`format_long_sweep`, :func:`format_global_search`,
:func:`format_dynamics`, :func:`format_workspace`, :func:`format_inverse`, :func:`format_agreement`,
:func:`format_failures` and
:func:`format_machine`; each takes the report of
:func:`serpentail.bench.run.run_benchmark` and returns a list of lines.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

from .cases import SCALING_COMMANDS
from .methods import MUJOCO_SKIP_MESSAGE
from .report_tasks import format_dynamics, format_global_search
from .tables import bullet, fmt_ms, fmt_rate, fmt_ratio, fmt_sci, fmt_us, markdown_table
from .workspace import format_workspace

__all__ = [
    "markdown_table",
    "bullet",
    "fmt_ms",
    "fmt_us",
    "fmt_ratio",
    "fmt_rate",
    "fmt_sci",
    "format_header",
    "format_methods",
    "format_startup",
    "format_scaling",
    "format_inverse",
    "format_long_sweep",
    "format_global_search",
    "format_dynamics",
    "format_agreement",
    "format_failures",
    "format_machine",
    "format_report",
]


def format_header(report: dict, title: str | None = None) -> list[str]:
    """Format the title, the cases and the first call.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark`.
    title : str, optional
        The title (default ``"serpentail bench"``, with ``--quick`` when quick).

    Returns
    -------
    list of str
    """
    cfg = report["config"]
    if title is None:
        title = "serpentail bench" + (" --quick" if cfg.get("quick") else "")
    cold = report["methods"]["serpentail_cold"]
    intro = (
        f"Cases: {cold['cases']} steps of the paper's Section 5 studies"
        + ("" if cfg.get("quick") else " (six are the same baseline command, once per study)")
        + f"; serpentail cold: {cold['repeats']} timed repeat(s) per case after one untimed "
        f"first call."
    )
    first = f"First call (compilation / cache load): {report['first_call_ms']:.0f} ms"
    fresh = report.get("fresh_process")
    if fresh:
        if "error" in fresh:
            first += f"; fresh process: failed ({fresh['error']})"
        else:
            first += (
                f"; in a fresh process: import serpentail {fresh['import_ms']:.0f} ms, "
                f"first solve {fresh['first_solve_ms']:.0f} ms"
            )
    return [f"# {title}", "", textwrap.fill(intro + " " + first + ".", width=100), ""]


def _method_notes(report: dict) -> list[str]:
    cfg, methods = report["config"], report["methods"]
    notes = [
        "median/max: over every timed solve (cases x runs); solves/s: timed solves per "
        "second of timed time; ratio: median / serpentail cold median, this run.",
        f"warm rows: the parallel sweep 0 -> {cfg['sweep_to_deg']:g} deg in "
        f"{cfg['sweep_step_deg']:g} deg steps, cases = steps, after an untimed 3-step sweep "
        "and one untimed warm solve (first calls); * sweep(): mean per step (wall time of the "
        "whole call / steps).",
    ]
    if "slsqp_fd" in methods:
        notes.append(
            "SLSQP-FD: scipy SLSQP, 2-point finite-difference gradients, ftol 1e-12, "
            "maxiter 500, from solve_statics' own uniform-bend start; a failure is an SLSQP "
            "failure, an end point violating a command, or a saddle (not a minimum)."
        )
    if "mujoco" in methods:
        notes.append(
            "MuJoCo: serpentail.mujoco.settle to its default tolerance; one untimed settle "
            "per case first (the model is compiled once per design); first settle in the "
            f"process {methods['mujoco']['first_call_ms']:.0f} ms."
        )
    base = report["baseline_case"]
    parts = [f"serpentail cold median {fmt_ms(base['serpentail_cold']['median_ms'])} ms"]
    if "slsqp_fd" in base:
        parts.append(f"SLSQP-FD {fmt_ms(base['slsqp_fd']['median_ms'])} ms")
    if "mujoco" in base:
        parts.append(f"MuJoCo {fmt_ms(base['mujoco']['median_ms'])} ms")
    notes.append(f"paper baseline case (straight tail, TailDesign.paper()): {', '.join(parts)}.")
    return [bullet(n) for n in notes]


def format_methods(report: dict) -> list[str]:
    """Format the method table (times and ratios), the skipped methods and the notes.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark`.

    Returns
    -------
    list of str
    """
    rows = []
    for key, m in report["methods"].items():
        median = fmt_ms(m["median_ms"]) + ("*" if m.get("median_is_mean_per_step") else "")
        ratio = "1 (reference)" if key == "serpentail_cold" else fmt_ratio(m["ratio"])
        rows.append(
            [
                m["method"],
                str(m["cases"]),
                str(m["failures"]),
                str(m["repeats"]),
                median,
                fmt_ms(m["max_ms"]),
                fmt_rate(m["solves_per_s"]),
                ratio,
            ]
        )
    headers = ["method", "cases", "failures", "runs", "median ms", "max ms", "solves/s", "ratio"]
    out = [markdown_table(headers, rows), ""]
    skipped = report.get("skipped", {})
    if "mujoco" in skipped and skipped["mujoco"] != "--no-mujoco":
        out.append(MUJOCO_SKIP_MESSAGE)
    for key, reason in skipped.items():
        if reason.startswith("--"):
            out.append(f"{'SLSQP-FD' if key == 'slsqp_fd' else 'MuJoCo'}: not run ({reason})")
    return out + _method_notes(report) + [""]


def format_startup(report: dict) -> list[str]:
    """Format the start-up table: each command's median in fresh processes and target.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark` (no lines without its
        ``startup`` section).

    Returns
    -------
    list of str
    """
    st = report.get("startup")
    if not st:
        return []
    rows = []
    for key in ("import", "help", "solve"):
        r = st[key]
        median = "failed" if r["median_s"] is None else f"{r['median_s']:.3f}"
        times = ", ".join(f"{t:.3f}" for t in r["times_s"])
        rows.append([r["command"], median, f"{r['target_s']:g}", str(len(r["times_s"])), times])
    first = st.get("first_use")
    if first:  # one run, compiling into an empty numba cache
        wall = f"{first['wall_s']:.1f}" if first["ok"] else "failed"
        rows.append([first["command"], wall, f"{first['target_s']:g}", "1", wall])
    headers = ["command", "median s", "target s", "runs", "every run s"]
    out = ["## Start-up", "", markdown_table(headers, rows, right={1, 2, 3}), ""]
    out.append(bullet(st["note"] + "."))
    if first:
        cpu = "not reported" if first["cpu_s"] is None else f"{first['cpu_s']:.1f} s"
        out.append(bullet(f"first use (nothing compiled yet): wall {wall} s, CPU {cpu}"))
        if first["error"]:
            out.append(bullet(f"{first['command']} failed: {first['error']}"))
    for key in ("import", "help", "solve"):
        if st[key]["error"]:
            out.append(bullet(f"{st[key]['command']} failed: {st[key]['error']}"))
    return out + [""]


def format_long_sweep(report: dict) -> list[str]:
    """Format the long-sweep line: the solves and the CSV output of one long sweep.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark` (no lines without its
        ``long_sweep`` section).

    Returns
    -------
    list of str
    """
    ls = report.get("long_sweep")
    if not ls:
        return []
    rows = [
        [
            str(ls["steps"]),
            f"{ls['solve_s']:.2f}",
            f"{ls['csv_s']:.2f}",
            f"{ls['output_per_solve']:.2f}",
            f"{ls['csv_bytes'] / 1e6:.1f}",
            f"{ls['verified']}",
        ]
    ]
    headers = ["steps", "sweep() s", "CSV s", "CSV / sweep()", "CSV MB", "verified"]
    out = ["## Long sweep", "", markdown_table(headers, rows, right=set(range(6))), ""]
    out.append(
        bullet(
            "sweep() of a spatial uniform-bend command (segment totals beta 0 -> 30 / 30 deg, "
            "gamma 0 -> 10 / -10 deg), then to_csv to a file; the output is meant to cost "
            "no more than the solves"
        )
    )
    return out + [""]


def format_inverse(report: dict) -> list[str]:
    """Format the inverse section: cold tip and COM solves, and a path of 1 mm steps.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark` (no lines without its
        ``inverse`` section).

    Returns
    -------
    list of str
    """
    inv = report.get("inverse")
    if not inv:
        return []
    rows = [
        [
            f"cold {kind}",
            str(c["cases"]),
            f"{c['median_ms']:.2f}",
            f"{c['p90_ms']:.2f}",
            f"{c['solved']}",
            f"{c['reached_cold']}",
            "<= 2 ms median",
        ]
        for kind, c in inv["cold"].items()
    ]
    p = inv["path"]
    rows.append(
        [
            f"path, 1 mm steps ({p['solves_per_s']:.0f} solves/s)",
            str(p["steps"]),
            f"{p['seconds'] / p['steps'] * 1e3:.2f}",
            "",
            f"{p['solved']}",
            f"{p['jumps']} jumps",
            ">= 1000 solves/s",
        ]
    )
    headers = ["inverse solve", "targets", "median ms", "p90 ms", "ok", "reached cold", "target"]
    out = ["## Inverse statics", "", markdown_table(headers, rows, right={1, 2, 3, 4}), ""]
    out.append(
        bullet(
            "solve_inverse on the paper's tail, targets read off forward solves of "
            "seeded uniform-bend commands; each answer verified by solve_statics "
            "and re-solved cold for reached_cold"
        )
    )
    repeats = inv.get("repeats", 1)
    if repeats > 1:
        out.append(
            bullet(
                f"every cold target and the path solved {repeats} times, each one's "
                "least time kept (the run least disturbed by other work)"
            )
        )
    return out + [""]


def _scaling_table(sc: dict) -> str:
    commands = sc.get("commands", list(SCALING_COMMANDS))
    has_bl = any(r["slsqp_fd_ms"] is not None for r in sc["sizes"])
    headers = ["subsegments", "joints", "limit deg", "runs"]
    headers += [f"{c} ms" for c in commands] + ["verified"]
    headers += [f"T1-1 {c} N" for c in commands]
    if has_bl:
        headers += [f"SLSQP-FD {c} ms" for c in commands] + ["SLSQP-FD ok"]
    rows = []
    for r in sc["sizes"]:
        cmd = r["commands"]
        row = [
            f"2 x {r['subsegments_per_segment']}",
            str(r["n_joints"]),
            f"{r['joint_limit_deg']:.3g}",
            str(min(cmd[c]["repeats"] for c in commands)),
        ]
        row += [fmt_ms(cmd[c]["median_ms"]) for c in commands]
        row.append("yes" if r["success"] else "NO")
        row += [
            "-" if cmd[c]["tension_1_1_N"] is None else f"{cmd[c]['tension_1_1_N']:.3f}"
            for c in commands
        ]
        if has_bl:
            ok = r["slsqp_fd_success"]
            row += [fmt_ms(cmd[c]["slsqp_fd_ms"]) for c in commands]
            row.append("-" if ok is None else ("yes" if ok else "NO"))
        rows.append(row)
    return markdown_table(headers, rows)


def _exponent_lines(sc: dict) -> list[str]:
    commands = sc.get("commands", list(SCALING_COMMANDS))

    def p(values: dict) -> str:
        return ", ".join(
            f"{'-' if values.get(c) is None else format(values[c], '.2f')} {c}" for c in commands
        )

    if sc["exponent"] is None:
        return ["time ~ n_joints^p: not enough verified sizes to fit p"]
    out = [
        f"time ~ n_joints^p: p = {p(sc['exponents'])}; {sc['exponent']:.2f} on the "
        f"median of both (least squares on log-log, joints {sc['exponent_fit_on']})"
    ]
    if len(sc["exponent_fit_on"]) > 2:
        last = sc["exponent_fit_on"][-2:]
        out.append(
            f"between the two largest sizes ({last[0]} and {last[1]} joints): "
            f"p = {p(sc['exponents_largest_pair'])}"
        )
    return out


def format_scaling(report: dict, extra_lines: Sequence[str] = ()) -> list[str]:
    """Format the scaling section: the note, the table, the exponents, the BLAS limit.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark`.
    extra_lines : sequence of str
        Lines added at the section's end (e.g. the CPU contention of a developer run).

    Returns
    -------
    list of str
    """
    sc = report["scaling"]
    out = ["## Scaling", "", textwrap.fill(sc["note"] + ".", width=100), ""]
    if sc.get("why"):
        out += [textwrap.fill(sc["why"] + ".", width=100), ""]
    out += [_scaling_table(sc), ""]
    out += _exponent_lines(sc)
    if sc.get("slsqp_fd_note"):
        out.append(sc["slsqp_fd_note"])
    out.append("")
    blas = sc.get("blas_limit")
    if blas:
        limited = sc.get("limited_sizes") or []
        where = (
            "here " + ", ".join(f"2 x {n}" for n in limited) if limited else "none of these sizes"
        )
        out.append(
            textwrap.fill(
                f"BLAS limited to one thread in solves of more than {blas['above_joints']} "
                f"joints ({where}; serpentail.kernels.blas_threads_for, threadpoolctl), "
                f"restored after each: entering and leaving the limit "
                f"{fmt_us(blas['median_us'])} us per solve; BLAS threads per library "
                f"{blas['threads_inside']} inside it, {blas['threads_outside']} outside.",
                width=100,
            )
        )
    out += list(extra_lines)
    return out + [""]


def _agreement_table(agreement: list[dict]) -> str:
    rows = [
        [
            a["comparison"],
            a["on"],
            str(a["compared"]),
            str(len(a["excluded"])),
            fmt_sci(a["max_angle_deg"]),
            fmt_sci(a["max_tension_N"]),
            a["worst_angle_case"] or "-",
            str(len(a["mirror_images"])),
        ]
        for a in agreement
    ]
    headers = ["serpentail", "on", "cases", "excluded", "max |dq| deg", "max |dT| N",
               "worst |dq| at", "mirror"]  # fmt: skip
    return markdown_table(headers, rows, right={2, 3, 4, 5, 7})


def format_agreement(report: dict) -> list[str]:
    """Format the agreement table, its mirror images and the excluded cases.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark`.

    Returns
    -------
    list of str
    """
    agreement = report["agreement"]
    out = ["## Agreement", "", _agreement_table(agreement), ""]
    out.append(
        bullet("cases: where both methods succeeded; excluded: where either failed (below).")
    )
    out.append(
        bullet(
            "mirror: cases where the two equilibria are mirror images (y -> -y: every gamma "
            "negated, the cables at hole angles +-theta swapped; the same energy, both "
            "correct; docs/model.md, 'The statics, as solved'). The max columns compare them "
            "as they are."
        )
    )
    for a in agreement:
        if a["mirror_images"]:
            cases_txt = ", ".join(m["case"] for m in a["mirror_images"])
            out.append(
                bullet(
                    f"'{a['comparison']}' ({a['on'].split(';')[0]}): mirror images at "
                    f"{cases_txt}; up to the mirror, max |dq| = "
                    f"{fmt_sci(a['max_angle_deg_up_to_mirror'])} deg, max |dT| = "
                    f"{fmt_sci(a['max_tension_N_up_to_mirror'])} N"
                )
            )
    for a in agreement:
        for e in a["excluded"]:
            diff = ""
            if e["angle_deg"] is not None:
                dt = fmt_sci(e["tension_N"])
                diff = f" (there |dq| = {e['angle_deg']:.3g} deg, |dT| = {dt} N)"
            out.append(
                bullet(
                    f"excluded from '{a['comparison']}': {e['case']}: failed: "
                    f"{', '.join(e['failed'])}{diff}"
                )
            )
    return out + [""]


def format_failures(report: dict) -> list[str]:
    """Format the failures of every method, and of serpentail in the scaling section.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark`.

    Returns
    -------
    list of str
    """
    out = ["Failures per method:"]
    for m in report["methods"].values():
        if not m["failures"]:
            out.append(f"- {m['method']}: 0 of {m['cases']}")
            continue
        shown = "; ".join(
            f"{f['case']}" + (f" ({f.get('status')}: {f['message']})" if f.get("message") else "")
            for f in m["failed"][:6]
        )
        more = f"; ... {m['failures'] - 6} more" if m["failures"] > 6 else ""
        out.append(bullet(f"{m['method']}: {m['failures']} of {m['cases']}: {shown}{more}"))
    for r in report["scaling"]["sizes"]:
        for e in r["commands"].values():
            if not e["success"]:
                out.append(bullet(f"scaling {e['case']}: serpentail failed: {e['message']}"))
    return out + [""]


def format_machine(report: dict, extra_lines: Sequence[str] = ()) -> list[str]:
    """Format the machine block: platform, CPU, load, Python, versions, wall time.

    Parameters
    ----------
    report : dict
        A report of :func:`~serpentail.bench.run.run_benchmark`.
    extra_lines : sequence of str
        Lines added before the wall time (e.g. a developer run's BLAS libraries).

    Returns
    -------
    list of str
    """
    mach = report["machine"]
    versions = ", ".join(
        f"{k} {mach[k] if mach.get(k) is not None else 'not installed'}"
        for k in ("numpy", "scipy", "numba", "mujoco")
    )
    commit = ""
    if mach.get("git_commit"):
        dirty = ", with uncommitted changes" if mach.get("git_dirty") else ""
        commit = f" (git {mach['git_commit']}{dirty})"
    lines = [
        f"platform   {mach['platform']} ({mach['machine']})",
        f"cpu        {mach['cpu']}, {mach['cores']} cores ({mach['usable_cores']} usable)",
        f"load avg   {mach['load_average']} at start, {mach.get('load_average_end')} at end",
        f"python     {mach['python']}",
        f"serpentail {mach['serpentail']}{commit}",
        f"versions   {versions}",
        *extra_lines,
        f"wall time  {report['wall_s']:.1f} s",
    ]
    return ["## Machine", "", "```", *lines, "```"]


def format_report(report: dict) -> str:
    """Format the tables of a :func:`~serpentail.bench.run.run_benchmark` report.

    Parameters
    ----------
    report : dict
        The report.

    Returns
    -------
    str
        Plain text / markdown, the sections in the order of this module's docstring.
    """
    out = format_header(report) + format_methods(report) + format_startup(report)
    out += format_scaling(report) + format_long_sweep(report) + format_global_search(report)
    out += format_dynamics(report) + format_workspace(report) + format_inverse(report)
    out += format_agreement(report) + format_failures(report)
    out += format_machine(report)
    return "\n".join(out)
