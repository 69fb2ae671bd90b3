"""The ``serpentail`` command line: one module per subcommand.

:func:`main` is the console-script entry point.  The subcommand modules import only
:mod:`serpentail.cli._common` (exit codes, argument helpers) and the library, never
this package back.
"""

from .app import main

__all__ = ["main"]
