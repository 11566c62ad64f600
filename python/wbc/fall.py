"""Fall detection for the MuJoCo plant.

A fall is declared when the first of these holds:

* the state is not finite (the simulation diverged);
* the waist origin is lower than ``min_waist_height`` above the scene's ground;
* the trunk (the WAIST body's z axis) is tilted more than ``max_trunk_tilt``
  from the vertical;
* a robot geom other than the allowed ones (the 8 sole contact spheres, the plates)
  touches a world geom.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import mujoco
import numpy as np

from ._wbc import FallCore


@dataclass(frozen=True)
class FallEvent:
    """A detected fall: simulated time [s] and a human-readable cause."""

    time: float
    cause: str


def tilt_of(rotation: np.ndarray) -> float:
    """Angle [rad] between the z axis of a rotation matrix and the world z axis."""
    return math.acos(min(1.0, max(-1.0, float(rotation[2, 2]))))


class FallDetector:
    """Checks one MuJoCo state for a fall.

    Args:
        model: the compiled model.
        waist_body: name of the body whose origin height and z-axis tilt are
            checked.
        robot_root: name of the root body of the robot; every geom in its
            subtree is a robot geom, every other geom is the world.
        allowed_geoms: names of robot geoms allowed to touch the world.
        ground_height: height of the ground the waist height is measured from.
        min_waist_height: fall when the waist is lower than this [m].
        max_trunk_tilt: fall when the waist z axis tilts more than this [rad].
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        waist_body: str,
        robot_root: str,
        min_waist_height: float,
        max_trunk_tilt: float,
        allowed_geoms: Iterable[str] = (),
        ground_height: float = 0.0,
    ) -> None:
        self.model = model
        self.ground_height = ground_height
        self.min_waist_height = min_waist_height
        self.max_trunk_tilt = max_trunk_tilt
        self._waist = _id(model, mujoco.mjtObj.mjOBJ_BODY, waist_body)
        root = _id(model, mujoco.mjtObj.mjOBJ_BODY, robot_root)
        # Plain lists: the per-step test reads a handful of contacts, where
        # numpy's per-call cost outweighs its speed.
        self._robot: list[bool] = []
        for g in range(model.ngeom):
            b = int(model.geom_bodyid[g])
            while b > 0 and b != root:
                b = int(model.body_parentid[b])
            self._robot.append(b == root)
        self._allowed = [False] * model.ngeom
        for name in allowed_geoms:
            self._allowed[_id(model, mujoco.mjtObj.mjOBJ_GEOM, name)] = True
        # The per-step test, in Rust on MuJoCo's arrays.
        self._core = FallCore(self._waist, self._robot, self._allowed)

    def is_robot_geom(self, geom_id: int) -> bool:
        """Whether a geom belongs to the robot."""
        return self._robot[geom_id]

    def forbidden_contact(self, data: mujoco.MjData) -> tuple[int, int] | None:
        """First active contact (robot geom, world geom) not allowed, or ``None``."""
        contact = data.contact  # the ncon active contacts
        return self._core.forbidden_contact(contact.geom, contact.dist)

    def check(self, data: mujoco.MjData) -> FallEvent | None:
        """Return a :class:`FallEvent` if ``data`` shows a fall, else ``None``.

        In order: a non-finite state (the sum of squares of qpos and qvel not
        finite, and nor their sum), the waist lower than ``min_waist_height``
        above ``ground_height``, the trunk tilted more than ``max_trunk_tilt``,
        a forbidden contact.
        """
        contact = data.contact  # the ncon active contacts
        hit = self._core.check(
            data.qpos,
            data.qvel,
            data.xpos,
            data.xmat,
            contact.geom,
            contact.dist,
            *self.limits,
        )
        return None if hit is None else self.event(hit, float(data.time))

    @property
    def core(self) -> FallCore:
        """The compiled per-step test (for :class:`wbc._wbc.MujocoLoop`)."""
        return self._core

    @property
    def limits(self) -> tuple[float, float, float]:
        """Ground height, minimum waist height and maximum trunk tilt, as the test takes them."""
        return (self.ground_height, self.min_waist_height, self.max_trunk_tilt)

    def event(self, hit: tuple[int, float, int, int], time: float) -> FallEvent:
        """The :class:`FallEvent` at ``time`` [s] of a hit of ``FallCore.check``."""
        kind, value, robot, world = hit
        if kind == 0:
            return FallEvent(time, "simulation diverged (non-finite state)")
        if kind == 1:
            return FallEvent(
                time,
                f"waist height {value:.3f} m below {self.min_waist_height:.3f} m",
            )
        if kind == 2:
            return FallEvent(
                time,
                f"trunk tilt {math.degrees(value):.1f} deg above "
                f"{math.degrees(self.max_trunk_tilt):.1f} deg",
            )
        return FallEvent(
            time,
            f"contact of {self._geom_label(robot)} with {self._geom_label(world)}",
        )

    def _geom_label(self, geom_id: int) -> str:
        name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, geom_id)
        body = mujoco.mj_id2name(
            self.model, mujoco.mjtObj.mjOBJ_BODY, int(self.model.geom_bodyid[geom_id])
        )
        return f"geom {name or geom_id} (body {body or 'world'})"


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(model, kind, name)
    if i < 0:
        raise ValueError(f"no {kind.name.removeprefix('mjOBJ_').lower()} named {name!r}")
    return i
