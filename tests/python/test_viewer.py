"""``wbc.sim.viewer``: the viewer hook's redraws, pacing and closing, with a stand-in window.

MuJoCo's passive viewer needs a display, which the test machines lack; the stand-in
records what the hook asks of the window, and the runs are real.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from helpers import STAND
from wbc.sim import run_experiment
from wbc.sim.viewer import Viewer, ViewerError


class Window:
    """Stands in for ``mujoco.viewer.Handle``; closes itself after ``open_for`` syncs."""

    def __init__(self, open_for: int | None = None) -> None:
        self.open_for = open_for
        self.synced_at: list[float] = []
        self.model: Any = None
        self.closed = False

    def launch(self, model: Any, data: Any) -> Window:
        self.model, self.data = model, data
        return self

    def is_running(self) -> bool:
        return not self.closed and (self.open_for is None or len(self.synced_at) < self.open_for)

    def sync(self) -> None:
        self.synced_at.append(float(self.data.time))

    def close(self) -> None:
        self.closed = True


def test_redraws_at_the_frame_rate(tmp_path: Path) -> None:
    window = Window()
    viewer = Viewer(fps=20.0, realtime=False, launch=window.launch)
    r = run_experiment(
        STAND, True, tmp_path, duration=0.3, settle=0.2, video=False, progress=False, hook=viewer
    )
    viewer.close()
    assert not r.summary["fell"] and r.summary["steps"] == 500
    assert window.model is not None and window.closed
    # 0.5 s at 20 frames per simulated second: the first step (1 ms), then k * 50 ms.
    assert viewer.frames == len(window.synced_at) == 11
    assert window.synced_at[0] == pytest.approx(0.001)
    np.testing.assert_allclose(window.synced_at[1:], 0.05 * np.arange(1, 11), atol=1e-9)


def test_keeps_real_time(tmp_path: Path) -> None:
    viewer = Viewer(fps=50.0, realtime=True, launch=Window().launch)
    start = time.perf_counter()
    run_experiment(
        STAND, True, tmp_path, duration=0.4, settle=0.2, video=False, progress=False, hook=viewer
    )
    # The plant alone runs faster than real time; the viewer holds it to the wall clock.
    assert time.perf_counter() - start >= 0.58


def test_closing_the_window_stops_the_run(tmp_path: Path) -> None:
    window = Window(open_for=3)
    viewer = Viewer(fps=10.0, realtime=False, launch=window.launch)
    with pytest.raises(KeyboardInterrupt):
        run_experiment(
            STAND,
            True,
            tmp_path,
            duration=2.0,
            settle=0.2,
            video=False,
            progress=False,
            hook=viewer,
        )
    summary = (tmp_path / "standing-on" / "summary.json").read_text()
    assert '"interrupted": true' in summary
    # Three frames (1 ms, 0.1 s, 0.2 s): the run stops at the next step.
    assert window.synced_at == pytest.approx([0.001, 0.1, 0.2], abs=1e-9)
    assert '"steps": 201' in summary


def test_a_window_that_cannot_open_is_a_viewer_error(tmp_path: Path) -> None:
    def no_display(model: Any, data: Any) -> Any:
        raise RuntimeError("could not initialize GLFW")

    viewer = Viewer(launch=no_display)
    with pytest.raises(ViewerError, match="the viewer did not open: RuntimeError: could not"):
        run_experiment(
            STAND,
            True,
            tmp_path,
            duration=0.2,
            settle=0.1,
            video=False,
            progress=False,
            hook=viewer,
        )


def test_wbc_sim_viewer_without_a_display_exits_4(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    r = subprocess.run(
        [str(Path(sys.executable).with_name("wbc-sim")), "stability", "--viewer"],
        check=False,
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 4
    assert r.stderr == (
        "wbc-sim: --viewer needs a display (DISPLAY or WAYLAND_DISPLAY is not set)\n"
    )
    assert not (tmp_path / "wbc-sim-out").exists()
