"""Start-up times: how long a user waits for ``import serpentail`` and the command line.

:func:`time_startup` runs each of :data:`STARTUP_COMMANDS` in fresh processes and reports
the median wall time of the runs next to its target (printed, never asserted):
``python -c "import serpentail"``, ``serpentail --help`` and ``serpentail solve --json``
(the paper's tail, straight; its kernels compiled and cached on disk by then).  The
command line is the ``serpentail`` console script next to :data:`sys.executable` when it
exists (what users run), else ``python -m serpentail.cli``.  :func:`fresh_process` times
the import and the first solve inside one new interpreter.  :func:`time_first_use` times
the very first ``serpentail solve`` after installing: numba compiles the kernels it needs,
here into an empty temporary ``NUMBA_CACHE_DIR`` (wall and CPU time of that process).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

__all__ = [
    "STARTUP_COMMANDS",
    "serpentail_command",
    "startup_env",
    "time_command",
    "time_startup",
    "fresh_process",
    "time_first_use",
    "FIRST_USE_TARGET_S",
]

#: ``(key, label, arguments after the interpreter or the command, target [s])``; the
#: import is run by the interpreter, the others by the command line.
STARTUP_COMMANDS = (
    ("import", 'python -c "import serpentail"', ("-c", "import serpentail"), 0.4),
    ("help", "serpentail --help", ("--help",), 0.3),
    ("solve", "serpentail solve --json", ("solve", "--json"), 0.5),
)
#: Longest a start-up command may take before it counts as failed [s] (a first run that
#: compiles the kernels takes about a minute).
STARTUP_TIMEOUT_S = 600.0
#: Target of the first ``serpentail solve`` after installing, compilation included [s]
#: (issue 12: a goal, printed, never asserted).
FIRST_USE_TARGET_S = 15.0


def serpentail_command() -> tuple[list[str], str]:
    """Find the command line to measure: the console script when it exists.

    Returns
    -------
    argv : list of str
        ``[<dir of sys.executable>/serpentail]``, or ``[sys.executable, "-m",
        "serpentail.cli"]`` when there is no such script.
    via : str
        ``"console script"`` or ``"python -m serpentail.cli"``.
    """
    name = "serpentail.exe" if os.name == "nt" else "serpentail"
    script = Path(sys.executable).parent / name
    if script.is_file() and os.access(script, os.X_OK):
        return [str(script)], "console script"
    return [sys.executable, "-m", "serpentail.cli"], "python -m serpentail.cli"


def startup_env() -> dict[str, str]:
    """Build the measured processes' environment: this one, this serpentail first.

    Returns
    -------
    dict
        :data:`os.environ` with the folder holding the running ``serpentail`` package put
        first on ``PYTHONPATH``, so that the new processes import the same package.
    """
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def time_command(argv: list[str], runs: int, env: dict[str, str] | None = None) -> dict:
    """Wall time of ``runs`` runs of ``argv``, each a fresh process, output captured.

    Parameters
    ----------
    argv : list of str
        The command.
    runs : int
        How often to run it.
    env : dict, optional
        Its environment (default :func:`startup_env`).

    Returns
    -------
    dict
        ``times_s`` (every run's wall time, from start to exit) [s], ``median_s`` (of the
        successful runs; None when none succeeded) [s], ``ok`` (every run exited with 0)
        and ``error`` (None, or the last line of a failed run's stderr).
    """
    env = startup_env() if env is None else env
    times, good, error = [], [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(
                argv,
                stdin=subprocess.DEVNULL,
                capture_output=True,
                text=True,
                timeout=STARTUP_TIMEOUT_S,
                env=env,
            )
        except (OSError, subprocess.SubprocessError) as exc:
            times.append(time.perf_counter() - t0)
            error = f"{type(exc).__name__}: {exc}"
            continue
        times.append(time.perf_counter() - t0)
        if proc.returncode == 0:
            good.append(times[-1])
        else:
            lines = proc.stderr.strip().splitlines()
            error = f"exit {proc.returncode}: {lines[-1] if lines else '(no message)'}"
    return {
        "times_s": times,
        "median_s": statistics.median(good) if good else None,
        "ok": error is None,
        "error": error,
    }


def _children_cpu_s() -> float | None:
    """CPU time (user + system) of the waited-for child processes so far [s], if known."""
    try:
        import resource
    except ImportError:  # not on Windows
        return None
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def time_first_use(cli: list[str] | None = None, env: dict[str, str] | None = None) -> dict:
    """Time ``serpentail solve`` with nothing compiled yet: the first use after installing.

    One fresh process of the paper's baseline solve with ``NUMBA_CACHE_DIR`` pointing to a
    new empty folder, so that numba compiles every kernel the solve needs, whatever is
    cached elsewhere (numba then neither reads nor writes the caches next to the sources).
    The folder is deleted afterwards.

    Parameters
    ----------
    cli : list of str, optional
        The command line (default :func:`serpentail_command`).
    env : dict, optional
        The environment (default :func:`startup_env`); ``NUMBA_CACHE_DIR`` is replaced.

    Returns
    -------
    dict
        ``command`` (the label), ``target_s`` (:data:`FIRST_USE_TARGET_S`), ``wall_s``
        (start to exit) [s], ``cpu_s`` (the process's user plus system time; None where
        the platform does not report it) [s], ``ok`` and ``error`` (as
        :func:`time_command`).
    """
    cli = serpentail_command()[0] if cli is None else cli
    env = dict(startup_env() if env is None else env)
    with tempfile.TemporaryDirectory(prefix="serpentail-numba-cache-") as cache:
        env["NUMBA_CACHE_DIR"] = cache
        cpu0 = _children_cpu_s()
        row = time_command(cli + ["solve", "--json"], 1, env)
        cpu1 = _children_cpu_s()
    return {
        "command": "serpentail solve --json, NUMBA_CACHE_DIR an empty folder",
        "target_s": FIRST_USE_TARGET_S,
        "wall_s": row["times_s"][0],
        "cpu_s": None if cpu0 is None or cpu1 is None else cpu1 - cpu0,
        "ok": row["ok"],
        "error": row["error"],
    }


def time_startup(
    runs: int = 5, log: Callable[[str], None] | None = None, first_use: bool = False
) -> dict:
    """Start-up times of :data:`STARTUP_COMMANDS`, each in ``runs`` fresh processes.

    One untimed ``serpentail solve --json`` runs first, so that the kernels' on-disk
    cache is filled and the files are in the operating system's cache.

    Parameters
    ----------
    runs : int
        Fresh processes per command (the median is reported).
    log : callable, optional
        Receives one progress line per command.
    first_use : bool, optional
        Also time the first solve with an empty numba cache (:func:`time_first_use`,
        about a minute of compilation on a 2-core machine).

    Returns
    -------
    dict
        ``runs``, ``via`` (how the command line was run: :func:`serpentail_command`),
        ``note``, and per key of :data:`STARTUP_COMMANDS` (``import``, ``help``,
        ``solve``): ``command`` (the label), ``target_s`` and the keys of
        :func:`time_command`; with ``first_use``, ``first_use``: the dict of
        :func:`time_first_use`.
    """
    log = log or (lambda line: None)
    cli, via = serpentail_command()
    env = startup_env()
    first = None
    if first_use:
        first = time_first_use(cli, env)
        cpu = "" if first["cpu_s"] is None else f", {first['cpu_s']:.1f} s CPU"
        log(f"  first use: {first['wall_s']:.1f} s{cpu} (target {FIRST_USE_TARGET_S:g} s)")
    time_command(cli + ["solve", "--json"], 1, env)  # untimed: caches filled
    out: dict = {
        "runs": runs,
        "via": via,
        "note": (
            f"wall time of a fresh process from start to exit, median of {runs}; the command "
            f"line run as the {via}; the kernels compiled and cached; targets are goals, "
            "not checks"
        ),
    }
    for key, label, args, target in STARTUP_COMMANDS:
        argv = [sys.executable, *args] if key == "import" else cli + list(args)
        row = {"command": label, "target_s": target}
        row.update(time_command(argv, runs, env))
        median = "failed" if row["median_s"] is None else f"{row['median_s']:.3f} s"
        log(f"  {label}: {median} (target {target:g} s)")
        out[key] = row
    if first is not None:
        out["first_use"] = first
    return out


def fresh_process() -> dict:
    """Time ``import serpentail`` and its first solve inside a new interpreter.

    Returns
    -------
    dict
        ``import_ms`` and ``first_solve_ms`` (the paper's tail, straight) [ms], or
        ``error`` when the process failed.
    """
    code = (
        "import time; t0 = time.perf_counter(); import serpentail as st; "
        "t1 = time.perf_counter(); d = st.TailDesign.paper(); "
        "st.solve_statics(d, st.straight_cable_lengths(d)); t2 = time.perf_counter(); "
        "print(t1 - t0, t2 - t1)"
    )
    try:
        out = subprocess.run(
            [sys.executable, "-W", "ignore", "-c", code],
            stdin=subprocess.DEVNULL,
            capture_output=True,
            text=True,
            timeout=STARTUP_TIMEOUT_S,
            env=startup_env(),
        )
        t_import, t_solve = (float(v) for v in out.stdout.split())
    except (OSError, subprocess.SubprocessError, ValueError) as exc:
        return {"error": f"{type(exc).__name__}: {exc}"}
    return {"import_ms": t_import * 1e3, "first_solve_ms": t_solve * 1e3}
