"""Offscreen video of a plant, written to disk frame by frame while it runs.

Each frame goes to the encoder as soon as it is rendered, so a long run holds
no frames in memory and a run cut short still leaves the video up to its last
frame. MP4 (H.264 through imageio-ffmpeg) when an encoder is available, else
an animated GIF beside it. Rendering needs an OpenGL backend without a
display: set ``MUJOCO_GL=egl`` (or ``osmesa``) before importing mujoco.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import mujoco

from .fall import FallEvent
from .plant import DT, Plant

if TYPE_CHECKING:
    from typing_extensions import Self

__all__ = ["Recorder", "render_video"]


def _open_writer(path: Path, fps: float) -> tuple[Any, Path]:
    """An imageio writer for ``path`` (MP4), or for a GIF beside it without an MP4 encoder."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        return imageio.get_writer(path, fps=fps, macro_block_size=1), path
    except (ImportError, ValueError, RuntimeError, OSError):
        gif = path.with_suffix(".gif")
        return imageio.get_writer(gif, mode="I", duration=1.0 / fps, loop=0), gif


def camera_distance(root_height: float) -> float:
    """The default camera distance [m] for a robot whose root body is ``root_height``
    above the ground: 1.1 m (HOAP-3, whose waist is 0.26 m high), or, for a taller
    robot, 3 times the root's height, which fits the robot whole in the frame's
    height (MuJoCo's 45 degree field of view, the camera on the root)."""
    return max(1.1, 3.0 * root_height)


class Recorder:
    """Films a plant: renders every ``1 / fps`` s of simulated time, streaming to ``path``.

    Call :meth:`capture` after each :meth:`Plant.step`; it renders only when a
    frame is due. :meth:`close` finishes the file.

    Args:
        plant: the plant to film.
        path: output file (``.mp4``).
        fps: frames per second of simulated time.
        width: image width [px].
        height: image height [px].
        track: body the camera follows (default: the robot's root body; ``""``: a
            fixed free camera).
        distance: camera distance [m] (default: 1.1, or 3 times the root body's
            height at the start when that is more, so a tall robot fits whole in
            the frame).
        azimuth: camera azimuth [deg].
        elevation: camera elevation [deg].
    """

    def __init__(
        self,
        plant: Plant,
        path: str | Path,
        fps: float = 30.0,
        width: int = 640,
        height: int = 480,
        track: str | None = None,
        distance: float | None = None,
        azimuth: float = 150.0,
        elevation: float = -15.0,
    ) -> None:
        if not (fps > 0 and width > 0 and height > 0):
            raise ValueError(f"fps, width and height must be > 0, got {fps}, {width}, {height}")
        self.plant = plant
        self.fps = fps
        self.frames_written = 0
        self._renderer = mujoco.Renderer(plant.model, height=height, width=width)
        self._camera = mujoco.MjvCamera()
        mujoco.mjv_defaultFreeCamera(plant.model, self._camera)
        root = plant.frame_pose(plant.root_body)[0]
        self._camera.distance = distance if distance is not None else camera_distance(root[2])
        self._camera.azimuth = azimuth
        self._camera.elevation = elevation
        track = plant.root_body if track is None else track
        if track:
            self._camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            self._camera.trackbodyid = plant._body_id(track)
        self._camera.lookat[:] = root
        self._next = plant.time
        try:
            self._writer, self.path = _open_writer(Path(path), fps)
        except Exception:
            self._renderer.close()
            raise
        self._closed = False

    def capture(self) -> None:
        """Render and write a frame if one is due at the plant's current time."""
        if self._closed or self.plant.time + 0.5 * DT < self._next:
            return
        self._renderer.update_scene(self.plant.data, camera=self._camera)
        self._writer.append_data(self._renderer.render())
        self.frames_written += 1
        self._next += 1.0 / self.fps

    def close(self) -> Path:
        """Finish the file and free the renderer (once); returns the file written."""
        if not self._closed:
            self._closed = True
            self._renderer.close()
            self._writer.close()
        return self.path

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def render_video(
    plant: Plant,
    path: str | Path,
    duration: float,
    controller: object | None = None,
    fps: float = 30.0,
    stop_on_fall: bool = True,
    **recorder_args: Any,
) -> tuple[Path, FallEvent | None]:
    """Run the plant for ``duration`` seconds and film it.

    Args:
        plant: the plant, already reset.
        path: output ``.mp4`` path.
        duration: simulated time [s].
        controller: optional callable ``controller(plant)`` called before each
            step (it reads the plant and calls :meth:`Plant.set_command`).
        fps: frames per second.
        stop_on_fall: stop at the first fall.
        recorder_args: further :class:`Recorder` arguments.

    Returns:
        The file written and the fall, if any.
    """
    fall = None
    with Recorder(plant, path, fps=fps, **recorder_args) as rec:
        for _ in range(round(duration / DT)):
            if callable(controller):
                controller(plant)
            plant.step()
            rec.capture()
            fall = plant.check_fall()
            if fall is not None and stop_on_fall:
                break
    return rec.path, fall
