"""CPU contention for ``python benchmarks/run.py --busy N``: busy-loop helper processes.

:class:`BusyLoops` starts N helper interpreters that spin for the duration of a ``with``
block (the benchmark's scaling section) and stops them afterwards, also on Ctrl-C;
:func:`busy_line` is the scaling section's line on the contention it caused.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time

from serpentail.bench.machine import load_average
from serpentail.errors import CommandError

__all__ = ["MAX_BUSY", "BUSY_LOOP", "BusyLoops", "check_busy", "busy_line"]

#: Most busy-loop helper processes ``--busy`` starts.
MAX_BUSY = 64
#: The busy-loop helper of :class:`BusyLoops`: says it is running, then spins; it checks
#: every few milliseconds that the process that started it is still its parent and exits
#: by itself when it is not (so no helper keeps a core busy after a killed benchmark).
BUSY_LOOP = (
    "import os, sys\n"
    "parent = os.getppid()\n"
    "sys.stdout.write('spinning\\n')\n"
    "sys.stdout.flush()\n"
    "while os.getppid() == parent:\n"
    "    for _ in range(100000):\n"
    "        pass\n"
)


def check_busy(n) -> int:
    """``n`` as a number of helpers, or a :class:`CommandError` naming ``--busy``."""
    if not isinstance(n, int) or isinstance(n, bool) or not 0 <= n <= MAX_BUSY:
        raise CommandError(f"--busy = {n!r}: need an integer from 0 to {MAX_BUSY}")
    return n


def _cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of a running process [s] (Linux ``/proc``), or None."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError, AttributeError):
        return None


class BusyLoops:
    """``n`` busy-loop helper processes for the duration of a ``with`` block.

    Each helper is a new interpreter running :data:`BUSY_LOOP`; entering the block
    returns once every helper is spinning.  Leaving it (normally, on an exception or on
    :class:`KeyboardInterrupt`) stops them: ``terminate()``, then ``kill()`` after
    ``timeout_s``, and reaps every one, so none is left behind.  A helper whose parent is
    killed outright exits by itself within milliseconds.  ``n = 0`` starts nothing.

    After the block, :meth:`summary` tells how much CPU each helper used (Linux: from
    ``/proc``), which shows that the contention was real.
    """

    def __init__(self, n: int, timeout_s: float = 5.0):
        self.n = check_busy(n)
        self.timeout_s = timeout_s
        self.procs: list[subprocess.Popen] = []
        self._t0 = self._t1 = None
        self._cpu0: list[float | None] = []
        self._cpu: list[float | None] = []
        self._load: list = [None, None]

    @property
    def pids(self) -> list[int]:
        return [p.pid for p in self.procs]

    def __enter__(self) -> BusyLoops:
        try:
            for _ in range(self.n):
                self.procs.append(
                    subprocess.Popen(
                        [sys.executable, "-S", "-c", BUSY_LOOP],
                        stdin=subprocess.DEVNULL,
                        stdout=subprocess.PIPE,
                        stderr=subprocess.DEVNULL,
                        text=True,
                    )
                )
            for proc in self.procs:
                if proc.stdout.readline().strip() != "spinning":
                    raise RuntimeError(f"busy-loop helper {proc.pid} did not start")
        except BaseException:
            self.stop()
            raise
        self._cpu0 = [_cpu_seconds(p.pid) for p in self.procs]
        self._load[0] = load_average()
        self._t0 = time.perf_counter()
        return self

    def __exit__(self, *exc) -> bool:
        self.stop()
        return False

    def stop(self) -> None:
        """Stop and reap every helper (idempotent); record their CPU time first."""
        if self._t0 is not None and self._t1 is None:
            self._t1 = time.perf_counter()
            now = [_cpu_seconds(p.pid) for p in self.procs]
            self._cpu = [
                None if (a is None or b is None) else b - a
                for a, b in zip(self._cpu0, now, strict=True)
            ]
            self._load[1] = load_average()
        for proc in self.procs:
            if proc.poll() is None:
                with contextlib.suppress(OSError):
                    proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(timeout=self.timeout_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            if proc.stdout is not None:
                proc.stdout.close()

    def summary(self) -> dict:
        """``processes``, ``pids``, ``wall_s`` of the block, each helper's ``cpu_s`` and
        ``core_share`` (CPU time / wall time; None where unknown), the load average at the
        block's start and end."""
        wall = None if self._t0 is None or self._t1 is None else self._t1 - self._t0
        shares = [None if (c is None or not wall) else c / wall for c in self._cpu]
        return {
            "processes": self.n,
            "pids": self.pids,
            "during": "scaling",
            "wall_s": wall,
            "cpu_s": list(self._cpu),
            "core_share": shares,
            "load_average_start": self._load[0],
            "load_average_end": self._load[1],
        }


def busy_line(busy: dict) -> str:
    """The scaling section's line on CPU contention (``--busy``)."""
    n = busy.get("processes", 0)
    if not n:
        return "CPU contention: none added (--busy 0); see the load averages in the machine block."
    shares = busy.get("core_share") or []
    used = ", ".join("?" if x is None else f"{x:.2f}" for x in shares)
    load = ""
    if busy.get("load_average_start") is not None and busy.get("load_average_end") is not None:
        load = (
            f"; 1-min load average {busy['load_average_start'][0]} at the section's start, "
            f"{busy['load_average_end'][0]} at its end (it lags behind a short section)"
        )
    wall = "" if busy.get("wall_s") is None else f" for {busy['wall_s']:.1f} s"
    return (
        f"CPU contention (--busy {n}): {n} busy-loop helper process(es) ran during this "
        f"section only{wall}, using this share of a core each: {used}{load}."
    )
