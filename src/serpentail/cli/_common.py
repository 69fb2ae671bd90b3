"""What every subcommand shares: exit codes (docs/cli.md, "Exit codes")."""

from __future__ import annotations

__all__ = [
    "EXIT_CODES",
    "EXIT_INFEASIBLE",
    "EXIT_INPUT",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_NO_EQUILIBRIUM",
    "EXIT_OK",
    "EXIT_SINGULAR",
    "EXIT_UNSTABLE",
]

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT, EXIT_NO_EQUILIBRIUM, EXIT_UNSTABLE = 0, 1, 2, 3, 4
EXIT_INFEASIBLE, EXIT_SINGULAR, EXIT_INTERRUPTED = 5, 6, 130

#: Exit code of every error kind (``SerpentailError.kind``, plus ``usage`` and ``internal``).
EXIT_CODES: dict[str, int] = {
    "usage": EXIT_INPUT,
    "design": EXIT_INPUT,
    "command": EXIT_INPUT,
    "infeasible": EXIT_INFEASIBLE,
    "solver": EXIT_NO_EQUILIBRIUM,
    "not_converged": EXIT_NO_EQUILIBRIUM,
    "unstable": EXIT_UNSTABLE,
    "singular": EXIT_SINGULAR,
    "internal": EXIT_INTERNAL,
    "interrupted": EXIT_INTERRUPTED,
}
