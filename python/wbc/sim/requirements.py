"""The ``[sim]`` extra's packages, checked before a run starts.

``pip install wbc`` installs the controller alone; the simulation needs MuJoCo,
matplotlib for the plots and imageio (with its ffmpeg) for the videos. Checking
them up front means a missing one is one line naming the install command, not a
traceback after minutes of simulation.
"""

from __future__ import annotations

import importlib.util

INSTALL_COMMAND = "pip install 'wbc[sim]'"
"""How to install the simulation dependencies."""

REQUIRED = {"mujoco": "mujoco", "matplotlib": "matplotlib"}
"""Modules every run needs, by import name: distribution name."""
VIDEO = {"imageio": "imageio", "imageio_ffmpeg": "imageio-ffmpeg"}
"""Modules the videos need, by import name: distribution name."""


def missing(video: bool = True) -> list[str]:
    """Distribution names of the simulation dependencies that cannot be imported.

    Args:
        video: also check the video encoder's packages.
    """
    wanted = {**REQUIRED, **(VIDEO if video else {})}
    return [dist for module, dist in wanted.items() if not _importable(module)]


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def missing_message(names: list[str]) -> str:
    """The one-line error for the missing distributions ``names``."""
    return (
        f"the simulation needs {', '.join(names)}, which {'is' if len(names) == 1 else 'are'} "
        f"not installed; install them with: {INSTALL_COMMAND}"
    )
