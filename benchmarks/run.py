"""``python benchmarks/run.py [args]`` is ``serpentail bench [args]`` (see README.md here).

Runs from a checkout without installing: when serpentail is not importable, the
checkout's ``src/`` is put on the path first.
"""

from __future__ import annotations

import sys
from pathlib import Path

try:
    from serpentail.cli.app import main
except ImportError:  # a checkout that is not installed
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
    from serpentail.cli.app import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
