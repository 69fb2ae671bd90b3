"""Wall-clock timing of repeated calls, and a failure record for calls that raise.

:func:`time_cases` times a function on every case with :func:`time.perf_counter`;
an exception becomes a :class:`Raised` result (a failure of that case) unless asked to
propagate.  :func:`summarize` turns pooled times into the median, max and throughput of
the report.  Nothing here asserts a time: the numbers are measured, never expected.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .cases import Case

__all__ = ["Raised", "Timings", "call", "time_cases", "summarize", "median_call_us"]


@dataclass(frozen=True)
class Raised:
    """The outcome of a call that raised instead of returning: a failure of its method.

    Attributes
    ----------
    error : str
        ``"TypeName: message"`` of the exception.
    success : bool
        Always False.
    status : str
        Always ``"error"``.
    q, tensions_N : None
        No result.
    """

    error: str
    success: bool = False
    status: str = "error"
    q: None = None
    tensions_N: None = None

    @property
    def message(self) -> str:
        """``"raised TypeName: message"``."""
        return f"raised {self.error}"


def call(fn: Callable, *args, raise_errors: bool = False):
    """Call ``fn(*args)``; a :class:`Raised` instead of an exception (unless ``raise_errors``).

    Parameters
    ----------
    fn : callable
        The function.
    *args
        Its arguments.
    raise_errors : bool
        Let the exception propagate.

    Returns
    -------
    object
        What ``fn`` returned, or a :class:`Raised`.
    """
    try:
        return fn(*args)
    except Exception as exc:
        if raise_errors:
            raise
        return Raised(f"{type(exc).__name__}: {exc}")


@dataclass(frozen=True)
class Timings:
    """Wall times of repeated calls, case by case.

    Attributes
    ----------
    seconds : list of ndarray
        One array per case: the wall time of each timed call [s].
    results : list
        The result of each case's last call.
    """

    seconds: list[np.ndarray]
    results: list

    @property
    def all_seconds(self) -> np.ndarray:
        """Every timed call of every case, pooled [s]."""
        return np.concatenate(self.seconds) if self.seconds else np.zeros(0)


def time_cases(
    fn: Callable[[Case], object],
    cases: Sequence[Case],
    repeats: int,
    *,
    warmup_each: bool = False,
    budget_s: float | None = None,
    progress: Callable[[str], None] | None = None,
    label: str = "",
    raise_errors: bool = False,
) -> Timings:
    """Time ``fn(case)`` for every case with :func:`time.perf_counter`.

    Parameters
    ----------
    fn : callable
        Called as ``fn(case)``; its return value is kept for the last repeat.
    cases : sequence of Case
        The cases, in order.
    repeats : int
        Timed calls per case (``R``).
    warmup_each : bool
        One untimed call of each case before its timed ones (per-design set-up such as a
        model compilation is then left out).
    budget_s : float, optional
        Stop repeating a case once its timed calls have used this long (at least one) [s].
    progress : callable, optional
        Receives a progress line about every 10 s of a long run.
    label : str
        Name of the method in progress lines.
    raise_errors : bool
        Let an exception of ``fn`` propagate; by default it becomes a :class:`Raised`
        result (a failure of that case) and the timing goes on.

    Returns
    -------
    Timings
        ``seconds[i]`` holds the (up to ``repeats``) times of case ``i``.
    """
    seconds: list[np.ndarray] = []
    results: list = []
    last_report = time.perf_counter()
    for i, case in enumerate(cases):
        if warmup_each:
            call(fn, case, raise_errors=raise_errors)
        times = []
        result = None
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = call(fn, case, raise_errors=raise_errors)
            times.append(time.perf_counter() - t0)
            if budget_s is not None and sum(times) >= budget_s:
                break
        seconds.append(np.array(times))
        results.append(result)
        now = time.perf_counter()
        if progress is not None and now - last_report > 10.0 and i + 1 < len(cases):
            progress(f"{label}: {i + 1}/{len(cases)} cases")
            last_report = now
    return Timings(seconds, results)


def summarize(seconds: np.ndarray, reference_ms: float | None = None) -> dict:
    """Median, max and throughput of pooled call times.

    Parameters
    ----------
    seconds : ndarray
        Wall time of every timed call [s].
    reference_ms : float, optional
        The reference median [ms] for ``ratio``.

    Returns
    -------
    dict
        ``solves`` (calls timed), ``median_ms``, ``max_ms``, ``solves_per_s`` (calls per
        second of timed time) and ``ratio`` (median / reference median, or None).
    """
    s = np.asarray(seconds, dtype=float)
    if s.size == 0:
        return {"solves": 0, "median_ms": None, "max_ms": None, "solves_per_s": None, "ratio": None}
    median = float(np.median(s)) * 1e3
    return {
        "solves": int(s.size),
        "median_ms": median,
        "max_ms": float(np.max(s)) * 1e3,
        "solves_per_s": float(s.size / np.sum(s)) if np.sum(s) > 0 else None,
        "ratio": None if not reference_ms else median / reference_ms,
    }


def median_call_us(fn: Callable, args: tuple, calls: int) -> tuple[float, float]:
    """Median and minimum wall time of ``calls`` calls of ``fn(*args)``, after one untimed.

    Parameters
    ----------
    fn : callable
        The function.
    args : tuple
        Its arguments.
    calls : int
        Timed calls.

    Returns
    -------
    median_us, min_us : float
        [us].
    """
    fn(*args)
    times = np.empty(calls)
    clock = time.perf_counter
    for i in range(calls):
        t0 = clock()
        fn(*args)
        times[i] = clock() - t0
    return float(np.median(times)) * 1e6, float(np.min(times)) * 1e6
