"""Lazy import of the optional MuJoCo package, with an install hint when it is missing."""

from __future__ import annotations

import importlib

from ..errors import SerpentailError

__all__ = ["MujocoNotInstalledError", "require_mujoco"]

INSTALL_HINT = "pip install 'serpentail[mujoco]'"


class MujocoNotInstalledError(SerpentailError, ImportError):
    """MuJoCo is needed for this function but is not installed."""


def require_mujoco():
    """Return the ``mujoco`` module; raise :class:`MujocoNotInstalledError` if it is missing."""
    try:
        return importlib.import_module("mujoco")
    except ImportError as exc:
        raise MujocoNotInstalledError(
            f"this needs MuJoCo, which is not installed ({exc}); install it with: {INSTALL_HINT}"
        ) from None
