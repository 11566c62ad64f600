"""Watching a run in MuJoCo's passive viewer (``wbc-sim ... --viewer``).

:class:`Viewer` is a step hook for :func:`wbc.sim.run_experiment`: it opens
``mujoco.viewer.launch_passive`` on the plant at the first step, redraws it at
:attr:`Viewer.fps` and holds the run to real time. Closing the window stops the
run as Ctrl-C would (the summary and the log are still written).
"""

from __future__ import annotations

import os
import sys
import time
from typing import Any, Callable

from .._wbc import FrameClock
from .closed_loop import StepInfo

Launch = Callable[[Any, Any], Any]
"""``launch(model, data)`` returning a handle with ``sync()``, ``is_running()``,
``close()`` and ``lock()``: ``mujoco.viewer.launch_passive`` or a stand-in."""


class ViewerError(RuntimeError):
    """The viewer cannot open (no display, no GLFW)."""


def display_problem() -> str | None:
    """Why no window can open here, or ``None`` when one may."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return "--viewer needs a display (DISPLAY or WAYLAND_DISPLAY is not set)"
    return None


class Viewer:
    """A step hook drawing the plant in MuJoCo's passive viewer, in real time.

    Args:
        fps: redraws per simulated second.
        realtime: sleep so that simulated time does not run ahead of the wall clock.
        launch: the function opening the viewer (default
            ``mujoco.viewer.launch_passive``).
    """

    def __init__(self, fps: float = 60.0, realtime: bool = True, launch: Launch | None = None):
        if not fps > 0:
            raise ValueError(f"fps must be positive, not {fps}")
        self.fps = fps
        self.realtime = realtime
        self._launch = launch
        self._handle: Any = None
        self._start: tuple[float, float] = (0.0, 0.0)
        self._clock = FrameClock(fps)
        self.frames = 0
        """Redraws so far."""

    def __call__(self, info: StepInfo) -> None:
        """Redraw if a frame is due; raise ``KeyboardInterrupt`` once the window is closed."""
        if self._handle is None:
            self._open(info)
        if not self._handle.is_running():
            raise KeyboardInterrupt
        if not self._clock.due(info.t):  # frames at k / fps, no drift
            return
        self._handle.sync()
        self.frames += 1
        if self.realtime:
            wall0, sim0 = self._start
            ahead = (info.t - sim0) - (time.perf_counter() - wall0)
            if ahead > 0:
                time.sleep(ahead)

    def _open(self, info: StepInfo) -> None:
        launch = self._launch
        if launch is None:
            try:
                import mujoco.viewer
            except ImportError as e:
                raise ViewerError(f"MuJoCo's viewer is unavailable: {e}") from None
            launch = mujoco.viewer.launch_passive
        try:
            self._handle = launch(info.plant.model, info.plant.data)
        except Exception as e:  # noqa: BLE001 - GLFW reports a missing display in many ways
            raise ViewerError(f"the viewer did not open: {type(e).__name__}: {e}") from None
        self._start = (time.perf_counter(), info.t)

    def close(self) -> None:
        """Close the window, if it opened."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None
