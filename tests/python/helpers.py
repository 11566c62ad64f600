"""What several test files share: running installed commands, and a standing run."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from wbc.scenes import FlatScene
from wbc.sim import Experiment

BIN = Path(sys.executable).parent
"""Where the installed console scripts are."""

STAND = Experiment(
    name="standing",
    title="standing on flat ground",
    duration=1.0,
    make_scene=lambda settle: FlatScene(),
    start=lambda ctrl: ctrl.set_reference_stance(),
)
"""HOAP-3 holding its stance on flat ground: the shortest closed-loop run."""


def run(
    args: list[str], cwd: Path, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess:
    """``args`` run in ``cwd`` (offscreen rendering by EGL unless set), output captured."""
    env = {**os.environ, **(env or {})} if env is not None else dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    return subprocess.run(
        args, check=False, cwd=cwd, env=env, capture_output=True, text=True, timeout=300
    )
