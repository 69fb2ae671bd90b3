"""``python -m serpentail.cli``: the same as the ``serpentail`` command."""

import sys

from .app import main

sys.exit(main())
