"""Cable commands that change with time: ramp, step, sine, a Python function or a table.

A :class:`CommandProfile` turns times [s] into commanded cable lengths [m], shape
``(n_times, C)`` in ``design.cable_names`` order.  The named profiles move from a start
command ``L0`` to a target command ``L1``, linearly in length:

* ``ramp``: ``L0 + (L1 - L0) min(t / R, 1)``, linear over ``R`` seconds, then held;
* ``step``: ``L1`` from ``t = 0`` on (the start state is the equilibrium of ``L0``);
* ``sine``: ``L0 + (L1 - L0) (1 - cos(2 pi t / P)) / 2`` for ``N`` cycles of period
  ``P``, then held at ``L0``: it leaves the start at zero speed, reaches the target at
  half a period, and is back at the start after every period.

:func:`callable_profile` wraps any function ``t -> lengths`` and :func:`table_profile`
interpolates a table of times and lengths linearly (held before the first time and after
the last).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..design.tail import TailDesign
from ..errors import CommandError
from ..model.cables import check_cable_lengths

__all__ = [
    "PROFILES",
    "CommandProfile",
    "named_profile",
    "callable_profile",
    "table_profile",
    "as_profile",
]

#: The named profiles of :func:`named_profile` and ``serpentail simulate --profile``.
PROFILES = ("ramp", "step", "sine")


@dataclass(frozen=True)
class CommandProfile:
    """Commanded cable lengths as a function of time.

    Attributes
    ----------
    kind : str
        ``"ramp"``, ``"step"``, ``"sine"``, ``"callable"`` or ``"table"``.
    start_m : ndarray (C,)
        Command at ``t = 0`` [m]; the simulation starts at rest in its equilibrium.
    end_m : ndarray (C,)
        Command at the end of the active part [m] (held afterwards), or at the last time
        of a table.  For a sine it is the target (reached at half periods).
    active_s : float
        Time [s] after which the command no longer changes (0 for a step; for a callable,
        0 since nothing is known).
    parameters : dict
        The profile's parameters in SI (``ramp_s``, ``period_s``, ``cycles``), for the
        result's record.
    function : callable
        ``t (n,) [s] -> lengths (n, C) [m]``.
    """

    kind: str
    start_m: np.ndarray
    end_m: np.ndarray
    active_s: float
    parameters: dict
    function: Callable[[np.ndarray], np.ndarray]

    def lengths_at(self, t_s) -> np.ndarray:
        """Return the commanded lengths [m] at times ``t_s`` [s], shape ``(n, C)``."""
        t = np.atleast_1d(np.asarray(t_s, dtype=float))
        out = np.asarray(self.function(t), dtype=float)
        if out.shape != (t.size, self.start_m.size) or not np.all(np.isfinite(out)):
            raise CommandError(
                f"{self.kind} profile: the commanded lengths must be finite, one row of "
                f"{self.start_m.size} lengths [m] per time; got shape {out.shape}"
            )
        return out

    def to_dict(self) -> dict:
        """JSON-ready record: kind, parameters, start and end command [mm]."""
        return {
            "kind": self.kind,
            **{k: float(v) for k, v in self.parameters.items()},
            "start_lengths_mm": [float(v * 1e3) for v in self.start_m],
            "end_lengths_mm": [float(v * 1e3) for v in self.end_m],
        }


def _positive(name: str, value, unit: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise CommandError(f"{name} = {value!r}: must be a number > 0 {unit}") from None
    if not (np.isfinite(x) and x > 0):
        raise CommandError(f"{name} = {value!r} {unit}: must be a finite number > 0")
    return x


def named_profile(
    design: TailDesign,
    kind: str,
    start_m,
    target_m,
    *,
    ramp_s: float = 1.0,
    period_s: float = 1.0,
    cycles: float = 1.0,
) -> CommandProfile:
    """Build a ramp, step or sine from ``start_m`` to ``target_m`` (module docstring).

    Parameters
    ----------
    design : TailDesign
    kind : {"ramp", "step", "sine"}
    start_m, target_m : array_like (C,)
        Start and target commands [m].
    ramp_s : float
        Duration of the ramp [s] (``ramp``), > 0.
    period_s : float
        Period of the sine [s] (``sine``), > 0.
    cycles : float
        Number of sine periods (``sine``), > 0.

    Returns
    -------
    CommandProfile
    """
    if kind not in PROFILES:
        raise CommandError(f"profile {kind!r}: unknown; choose one of {', '.join(PROFILES)}")
    l0 = check_cable_lengths(design, start_m)
    l1 = check_cable_lengths(design, target_m)
    delta = l1 - l0
    if kind == "ramp":
        r = _positive("ramp_s", ramp_s, "s")

        def ramp(t):
            return l0 + np.clip(t / r, 0.0, 1.0)[:, None] * delta

        return CommandProfile("ramp", l0, l1, r, {"ramp_s": r}, ramp)
    if kind == "step":

        def step(t):
            return np.broadcast_to(l1, (t.size, l1.size)).copy()

        return CommandProfile("step", l0, l1, 0.0, {}, step)
    p = _positive("period_s", period_s, "s")
    n = _positive("cycles", cycles, "")
    end = n * p

    def sine(t):
        s = 0.5 * (1.0 - np.cos(2.0 * np.pi * np.clip(t, 0.0, end) / p))
        return l0 + s[:, None] * delta

    return CommandProfile("sine", l0, l1, end, {"period_s": p, "cycles": n}, sine)


def callable_profile(design: TailDesign, function: Callable[[float], object]) -> CommandProfile:
    """Wrap a function ``t [s] -> lengths (C,) [m]``, called once per MuJoCo step.

    The start command is ``function(0.0)``; the function is checked there.
    """
    n_cables = design.n_cables

    def batched(t):
        rows = [np.asarray(function(float(x)), dtype=float).reshape(-1) for x in t]
        if any(r.size != n_cables for r in rows):
            raise CommandError(
                f"callable profile: must return {n_cables} lengths [m] (cable order "
                f"{', '.join(design.cable_names)})"
            )
        return np.array(rows).reshape(t.size, n_cables)

    l0 = check_cable_lengths(design, batched(np.zeros(1))[0])
    return CommandProfile("callable", l0, l0, 0.0, {}, batched)


def table_profile(design: TailDesign, times_s, lengths_m) -> CommandProfile:
    """Interpolate a table of commands linearly in time (held outside the table).

    Parameters
    ----------
    design : TailDesign
    times_s : array_like (n,)
        Strictly increasing times [s], the first one >= 0.
    lengths_m : array_like (n, C)
        Commanded lengths at those times [m].
    """
    t_tab = np.asarray(times_s, dtype=float).reshape(-1)
    l_tab = np.asarray(lengths_m, dtype=float)
    if l_tab.shape != (t_tab.size, design.n_cables) or t_tab.size == 0:
        raise CommandError(
            f"table profile: need one row of {design.n_cables} lengths [m] per time; got "
            f"{t_tab.size} times and lengths of shape {l_tab.shape}"
        )
    if not np.all(np.isfinite(t_tab)) or t_tab[0] < 0 or np.any(np.diff(t_tab) <= 0):
        raise CommandError(
            "table profile: the times [s] must be finite, >= 0 and strictly increasing"
        )
    for row in l_tab:
        check_cable_lengths(design, row)

    def table(t):
        return np.stack([np.interp(t, t_tab, l_tab[:, c]) for c in range(design.n_cables)], axis=1)

    return CommandProfile("table", l_tab[0], l_tab[-1], float(t_tab[-1]), {}, table)


def as_profile(design: TailDesign, commands) -> CommandProfile:
    """Return ``commands`` as a :class:`CommandProfile`.

    ``commands`` is a profile, a callable ``t -> lengths``, a pair ``(times_s,
    lengths_m)`` (a table) or one command ``(C,)`` held from ``t = 0`` (a step from
    itself: the tail stays at rest).
    """
    if isinstance(commands, CommandProfile):
        return commands
    if callable(commands):
        return callable_profile(design, commands)
    if isinstance(commands, tuple) and len(commands) == 2:
        return table_profile(design, commands[0], commands[1])
    lengths = check_cable_lengths(design, commands)
    return named_profile(design, "step", lengths, lengths)
