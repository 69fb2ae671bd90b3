"""Exception types: one per kind of problem, so calling code can tell them apart.

::

    SerpentailError                  every error serpentail raises on purpose
    ├── DesignError                  the tail description is invalid
    ├── CommandError                 a cable command or joint configuration is malformed
    │   └── InfeasibleCommandError   no configuration within the joint limits meets it
    └── SolverError                  a solve produced no verified answer
        ├── ConvergenceError         no point passed the self-check
        ├── SingularSystemError      non-finite numbers, or a neutral (not isolated) point
        └── UnstableEquilibriumError only an unstable equilibrium, a stable one was asked for

Each class has a ``kind`` (the ``status`` of a failed
:class:`~serpentail.statics.equilibrium.StaticEquilibrium`, and the ``error.kind`` of the CLI's
JSON error object) and each instance carries the facts behind its one-line message:
``hint`` (what the user can try), and for solver failures the ``residuals``, the
``iterations`` and the unverified ``result``.  ``docs/errors.md`` lists every error with
its exit code and an example message.

``DesignError`` and ``CommandError`` are also ``ValueError`` and ``SolverError`` is also a
``RuntimeError``, so code that catches the built-in types keeps working.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "SerpentailError",
    "DesignError",
    "CommandError",
    "InfeasibleCommandError",
    "SolverError",
    "ConvergenceError",
    "SingularSystemError",
    "UnstableEquilibriumError",
    "ERROR_KINDS",
]


class SerpentailError(Exception):
    """Base class of every error that serpentail raises on purpose.

    Parameters
    ----------
    message : str
        One line: what is wrong, with the key or argument, the value, its unit and what is
        allowed.
    hint : str, optional
        What the user can try (already part of ``message`` when it matters).
    """

    #: Machine-readable kind of the error (``error.kind`` in the CLI's JSON).
    kind = "error"

    def __init__(self, message: str = "", *, hint: str = "") -> None:
        super().__init__(message)
        self.hint = hint

    @property
    def message(self) -> str:
        """The one-line message (``str(error)``)."""
        return str(self.args[0]) if self.args else ""

    def details(self) -> dict[str, Any]:
        """Return the facts of the error as JSON-ready values (the ``error`` object)."""
        """Facts behind the message, JSON-ready (units in the key names)."""
        return {}

    def to_dict(self) -> dict[str, Any]:
        """``{"kind", "message", "hint", "details"}``, as the CLI prints it with ``--json``."""
        return {
            "kind": self.kind,
            "message": self.message,
            "hint": self.hint,
            "details": self.details(),
        }


class DesignError(SerpentailError, ValueError):
    """An invalid tail design: the message names the key, the value, its unit and the rule."""

    kind = "design"


class CommandError(SerpentailError, ValueError):
    """A malformed command: wrong number of cable lengths, non-finite values, and so on."""

    kind = "command"


class _SolveFacts:
    """The facts of a solve behind an error: residuals, iterations and the result."""

    def _keep_facts(self, residuals, iterations, result) -> None:
        self.residuals = dict(residuals) if residuals is not None else None
        self.iterations = iterations
        self.result = result

    def _facts(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if self.residuals is not None:
            out["residuals"] = self.residuals
        if self.iterations is not None:
            out["iterations"] = int(self.iterations)
        return out


class SolverError(_SolveFacts, SerpentailError, RuntimeError):
    """A solve that could not produce an answer that passes its own checks.

    Parameters
    ----------
    message : str
    hint : str, optional
    residuals : dict, optional
        The self-check of the last point (:meth:`Residuals.to_dict`, SI units).
    iterations : int, optional
        Iterations spent (descent plus Newton).
    result : StaticEquilibrium, optional
        The unverified (or unstable) result itself, for inspection.
    """

    kind = "solver"

    def __init__(
        self,
        message: str = "",
        *,
        hint: str = "",
        residuals: dict[str, float] | None = None,
        iterations: int | None = None,
        result: Any = None,
    ) -> None:
        super().__init__(message, hint=hint)
        self._keep_facts(residuals, iterations, result)

    def details(self) -> dict[str, Any]:
        """Return the facts of the error as JSON-ready values (the ``error`` object)."""
        return self._facts()


class ConvergenceError(SolverError):
    """No point passed the self-check within the iteration limits."""

    kind = "not_converged"


class SingularSystemError(SolverError):
    """The equations were singular.

    Non-finite numbers, or an equilibrium that is not isolated (zero curvature along a
    free direction).
    """

    kind = "singular"


class UnstableEquilibriumError(SolverError):
    """Only an unstable equilibrium was found while a stable one was asked for.

    Parameters
    ----------
    stability_margin : float, optional
        Smallest reduced-Hessian eigenvalue of that equilibrium [N m/rad^2].
    """

    kind = "unstable"

    def __init__(self, message: str = "", *, stability_margin: float | None = None, **kw):
        super().__init__(message, **kw)
        self.stability_margin = stability_margin

    def details(self) -> dict[str, Any]:
        """Return the facts of the error as JSON-ready values (the ``error`` object)."""
        out = super().details()
        if self.stability_margin is not None:
            out["stability_margin_Nm_per_rad"] = float(self.stability_margin)
        return out


class InfeasibleCommandError(_SolveFacts, CommandError):
    """Commanded lengths that no configuration within the joint limits can meet.

    Parameters
    ----------
    message : str
    cables : tuple of str
        Names (``"j-k"``) of the cables that fall short.
    shortfall_mm : tuple of float
        For each of them, how much longer than commanded its path stays in the
        least-violation configuration [mm].
    nearest_feasible_lengths_m : ndarray (C,) or None
        The nearest command that can be met (every cable, cable order) [m], or None.
    hint, residuals, iterations, result
        As for :class:`SolverError`.
    """

    kind = "infeasible"

    def __init__(
        self,
        message: str = "",
        *,
        cables: tuple[str, ...] = (),
        shortfall_mm: tuple[float, ...] = (),
        nearest_feasible_lengths_m: Any = None,
        hint: str = "",
        residuals: dict[str, float] | None = None,
        iterations: int | None = None,
        result: Any = None,
    ) -> None:
        super().__init__(message, hint=hint)
        self.cables = tuple(cables)
        self.shortfall_mm = tuple(float(s) for s in shortfall_mm)
        self.nearest_feasible_lengths_m = nearest_feasible_lengths_m
        self._keep_facts(residuals, iterations, result)

    def details(self) -> dict[str, Any]:
        """Return the facts of the error as JSON-ready values (the ``error`` object)."""
        nearest = self.nearest_feasible_lengths_m
        out: dict[str, Any] = {
            "cables": list(self.cables),
            "shortfall_mm": dict(zip(self.cables, self.shortfall_mm, strict=True)),
            "nearest_feasible_lengths_mm": None
            if nearest is None
            else [round(float(v) * 1e3, 6) for v in nearest],
        }
        return out | self._facts()


#: Every ``kind``, mapped to its class (the ``status`` values of a failed solve are among them).
ERROR_KINDS: dict[str, type[SerpentailError]] = {
    cls.kind: cls
    for cls in (
        DesignError,
        CommandError,
        InfeasibleCommandError,
        SolverError,
        ConvergenceError,
        SingularSystemError,
        UnstableEquilibriumError,
    )
}
