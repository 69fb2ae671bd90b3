"""Exception types: one per kind of problem, so calling code can tell them apart.

``SerpentailError`` is the common base.  ``DesignError`` means the tail description is
invalid, ``CommandError`` that a cable command or joint configuration is malformed, and
``SolverError`` that a solve could not produce a verified answer.
"""

from __future__ import annotations


class SerpentailError(Exception):
    """Base class of every error that serpentail raises on purpose."""


class DesignError(SerpentailError, ValueError):
    """An invalid tail design: the message names the key, the value, its unit and the rule."""


class CommandError(SerpentailError, ValueError):
    """A malformed command: wrong number of cable lengths, non-finite values, and so on."""


class SolverError(SerpentailError, RuntimeError):
    """A solve that could not produce an answer that passes its own checks."""
