"""Scenes for the MuJoCo plant: what surrounds the HOAP-3 model.

Each scene is a small dataclass. :meth:`Scene.build` edits the ``mujoco.MjSpec``
of the plant before it is compiled (floor, light, obstacles, extra bodies),
:meth:`Scene.bind` is called once with the compiled model, and
:meth:`Scene.update` is called before every physics step (moving parts).

The four scenes follow the paper's experiments:

* :class:`FlatScene`: a flat floor.
* :class:`TiltingBoardScene`: a board under both feet that tilts slowly about
  one of its side edges (the edge is parallel to x, so the slope is lateral).
* :class:`SlopeScene`: flat floor, then a 5 degree upward slope starting ahead
  of the robot, then a level plateau.
* :class:`PayloadScene`: flat floor and a 0.5 kg mass welded to the right hand.

:class:`WithPayload` adds a payload to any other scene (parameter sweeps).

Collision bits: every geom a scene adds to the world uses :data:`WORLD_CONTYPE`
and :data:`WORLD_CONAFFINITY`; the robot's geoms use the complementary pair,
so the robot collides with the world, never with itself, and world geoms never
collide with each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

WORLD_CONTYPE = 1
"""``contype`` of world geoms."""
WORLD_CONAFFINITY = 2
"""``conaffinity`` of world geoms."""
ROBOT_CONTYPE = 2
"""``contype`` of robot geoms."""
ROBOT_CONAFFINITY = 1
"""``conaffinity`` of robot geoms."""

_FLOOR_RGBA = (1.0, 1.0, 1.0, 1.0)
_OBSTACLE_RGBA = (0.75, 0.6, 0.4, 1.0)


def add_world_geom(body: mujoco.MjsBody, **kwargs: object) -> mujoco.MjsGeom:
    """Add a geom that belongs to the world side of the contact bits."""
    geom = body.add_geom(**kwargs)
    geom.contype = WORLD_CONTYPE
    geom.conaffinity = WORLD_CONAFFINITY
    return geom


def add_floor(spec: mujoco.MjSpec, size: float = 20.0) -> mujoco.MjsGeom:
    """Add a checkered floor plane at z = 0, a light and a skybox."""
    if spec.texture("wbc_grid") is None:
        spec.add_texture(
            name="wbc_grid",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            rgb1=(0.78, 0.8, 0.82),
            rgb2=(0.6, 0.63, 0.66),
            width=256,
            height=256,
        )
        spec.add_material(name="wbc_floor", texrepeat=(40.0, 40.0), reflectance=0.02)
        spec.visual.headlight.ambient = (0.35, 0.35, 0.35)
        spec.visual.headlight.diffuse = (0.5, 0.5, 0.5)
        spec.material("wbc_floor").textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "wbc_grid"
        spec.add_texture(
            name="wbc_sky",
            type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
            rgb1=(0.85, 0.9, 0.95),
            rgb2=(0.35, 0.45, 0.55),
            width=64,
            height=64,
        )
    spec.worldbody.add_light(
        name="wbc_sun", pos=(0.5, -0.5, 2.5), dir=(-0.2, 0.2, -1.0), castshadow=True
    )
    return add_world_geom(
        spec.worldbody,
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=(size, size, 0.05),
        material="wbc_floor",
        rgba=_FLOOR_RGBA,
    )


@dataclass
class Scene:
    """Base scene: a flat floor at z = 0.

    Attributes:
        name: short identifier of the scene.
        ground_height: height of the surface under the feet at the start; the
            plant places the robot so that its lowest sole sphere touches it.
    """

    name: str = "flat"
    ground_height: float = 0.0

    def build(self, spec: mujoco.MjSpec) -> None:
        """Edit the plant's spec before compilation (adds the floor)."""
        add_floor(spec)

    def bind(self, model: mujoco.MjModel) -> None:
        """Look up ids in the compiled model (called once after compilation)."""

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Put the moving parts of the scene back to their start state."""
        self.update(model, data)

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Advance moving parts of the scene to ``data.time`` (before each step)."""


@dataclass
class FlatScene(Scene):
    """A flat floor at z = 0."""

    name: str = "flat"


@dataclass
class TiltingBoardScene(Scene):
    """A rigid board under both feet that tilts slowly about one side edge.

    The board lies on the floor, centred under the robot. Its hinge edge is the
    bottom edge on the ``hinge_side`` side (parallel to x), so the board's top
    becomes a lateral slope: the opposite side rises. The tilt is held at zero
    for ``start_time`` seconds, then grows at ``rate_deg_s`` up to
    ``max_deg``. The board is a mocap body: its motion is prescribed, it is
    not pushed by the robot.

    Attributes:
        length: board size along x [m].
        width: board size along y [m].
        thickness: board thickness [m]; the top starts at this height.
        hinge_side: ``"right"`` (hinge at y = -width/2, left side rises) or
            ``"left"`` (hinge at y = +width/2, right side rises).
        rate_deg_s: tilt rate [deg/s].
        max_deg: final tilt [deg].
        start_time: time before the tilt starts [s].
    """

    name: str = "tilting_board"
    length: float = 0.40
    width: float = 0.36
    thickness: float = 0.01
    hinge_side: Literal["left", "right"] = "right"
    rate_deg_s: float = 1.0
    max_deg: float = 12.0
    start_time: float = 1.0
    _mocap_id: int = field(default=-1, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.hinge_side not in ("left", "right"):
            raise ValueError(f"hinge_side must be 'left' or 'right', not {self.hinge_side!r}")
        self.ground_height = self.thickness

    @property
    def _edge_y(self) -> float:
        return -0.5 * self.width if self.hinge_side == "right" else 0.5 * self.width

    def build(self, spec: mujoco.MjSpec) -> None:
        """Add the floor and the mocap board (frame on the hinge line)."""
        add_floor(spec)
        board = spec.worldbody.add_body(name="board", pos=(0.0, self._edge_y, 0.0), mocap=True)
        add_world_geom(
            board,
            name="board",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=(0.5 * self.length, 0.5 * self.width, 0.5 * self.thickness),
            pos=(0.0, -self._edge_y, 0.5 * self.thickness),
            rgba=_OBSTACLE_RGBA,
        )

    def bind(self, model: mujoco.MjModel) -> None:
        """Find the board's mocap index."""
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "board")
        self._mocap_id = int(model.body_mocapid[body])

    def angle(self, t: float) -> float:
        """Tilt of the board's top at time ``t`` [rad], >= 0 (the far side is up)."""
        deg = min(max(self.rate_deg_s * (t - self.start_time), 0.0), self.max_deg)
        return math.radians(deg)

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Set the board's orientation for ``data.time``."""
        a = self.angle(data.time)
        # Hinge on the right: rotating about +x lifts the left (+y) side.
        s = a if self.hinge_side == "right" else -a
        data.mocap_quat[self._mocap_id] = (math.cos(0.5 * s), math.sin(0.5 * s), 0.0, 0.0)


@dataclass
class SlopeScene(Scene):
    """Flat floor, then an upward slope along +x, then a level plateau.

    Attributes:
        start_x: x where the slope starts (ahead of the robot) [m].
        angle_deg: slope angle [deg].
        length: length of the inclined surface [m].
        width: width of the slope along y [m].
        plateau_length: length of the level part after the slope [m].
    """

    name: str = "slope"
    start_x: float = 0.30
    angle_deg: float = 5.0
    length: float = 1.0
    width: float = 1.0
    plateau_length: float = 1.0

    def build(self, spec: mujoco.MjSpec) -> None:
        """Add the floor, the inclined box and the plateau box."""
        add_floor(spec)
        a = math.radians(self.angle_deg)
        t = 0.05  # box thickness; its lower part is under the floor
        # Rotation about y by -a makes +x rise; the top face passes through
        # (start_x, 0, 0) with its back edge there.
        ca, sa = math.cos(a), math.sin(a)
        half = np.array([0.5 * self.length, 0.0, -0.5 * t])
        centre = np.array([self.start_x, 0.0, 0.0]) + np.array(
            [ca * half[0] - sa * half[2], 0.0, sa * half[0] + ca * half[2]]
        )
        add_world_geom(
            spec.worldbody,
            name="slope",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=(0.5 * self.length, 0.5 * self.width, 0.5 * t),
            pos=tuple(centre),
            quat=(math.cos(-0.5 * a), 0.0, math.sin(-0.5 * a), 0.0),
            rgba=_OBSTACLE_RGBA,
        )
        top_x = self.start_x + self.length * ca
        top_z = self.length * sa
        add_world_geom(
            spec.worldbody,
            name="plateau",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=(0.5 * self.plateau_length, 0.5 * self.width, 0.5 * top_z),
            pos=(top_x + 0.5 * self.plateau_length, 0.0, 0.5 * top_z),
            rgba=_OBSTACLE_RGBA,
        )

    def surface_height(self, x: float) -> float:
        """Height of the walking surface at ``x`` [m] (y inside the slope's width)."""
        a = math.radians(self.angle_deg)
        run = self.length * math.cos(a)
        if x <= self.start_x:
            return 0.0
        if x <= self.start_x + run:
            return (x - self.start_x) * math.tan(a)
        if x <= self.start_x + run + self.plateau_length:
            return self.length * math.sin(a)
        return 0.0


@dataclass
class PayloadScene(Scene):
    """Flat floor and a mass welded to a body of the robot (default: right hand).

    The payload is a cube whose centre sits at ``offset`` in the frame of
    ``body`` (R_HAND's origin is 0.1028 m past the elbow, on the forearm line).
    It is part of the robot: its contact with the world counts as a fall.

    Attributes:
        mass: payload mass [kg].
        body: robot body the payload is welded to.
        offset: payload centre in that body's frame [m].
        half_size: half edge of the cube [m].
    """

    name: str = "payload"
    mass: float = 0.5
    body: str = "R_HAND"
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    half_size: float = 0.02

    def build(self, spec: mujoco.MjSpec) -> None:
        """Add the floor and the payload body under ``body``."""
        add_floor(spec)
        self.add_to(spec)

    def add_to(self, spec: mujoco.MjSpec) -> None:
        """Add the payload body under ``body`` (and nothing else)."""
        parent = spec.body(self.body)
        if parent is None:
            raise ValueError(f"payload: no body named {self.body!r} in the model")
        payload = parent.add_body(name="payload", pos=self.offset)
        payload.explicitinertial = True
        payload.mass = self.mass
        i = self.mass * (2.0 * self.half_size) ** 2 / 6.0
        payload.inertia = (i, i, i)
        geom = payload.add_geom(
            name="payload",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=(self.half_size,) * 3,
            rgba=(0.8, 0.25, 0.2, 1.0),
        )
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY


@dataclass
class WithPayload(Scene):
    """Another scene with a payload welded to the robot (a slope and a load, say).

    Attributes:
        base: the surroundings (built, bound and moved as on their own).
        payload: the payload; only its body is added, not its floor.
    """

    name: str = "with_payload"
    base: Scene = field(default_factory=FlatScene)
    payload: PayloadScene = field(default_factory=PayloadScene)

    def __post_init__(self) -> None:
        self.name = f"{self.base.name}+payload"
        self.ground_height = self.base.ground_height

    def build(self, spec: mujoco.MjSpec) -> None:
        """Build the base scene, then add the payload body."""
        self.base.build(spec)
        self.payload.add_to(spec)

    def bind(self, model: mujoco.MjModel) -> None:
        """Bind the base scene."""
        self.base.bind(model)

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Reset the base scene."""
        self.base.reset(model, data)

    def update(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Move the base scene's parts."""
        self.base.update(model, data)


SCENES: dict[str, type[Scene]] = {
    "flat": FlatScene,
    "tilting_board": TiltingBoardScene,
    "slope": SlopeScene,
    "payload": PayloadScene,
}
"""Scene classes by name."""


def make_scene(name: str, **params: object) -> Scene:
    """Build a scene by name (``flat``, ``tilting_board``, ``slope``, ``payload``)."""
    try:
        cls = SCENES[name]
    except KeyError:
        raise ValueError(f"unknown scene {name!r}; known: {sorted(SCENES)}") from None
    return cls(**params)  # type: ignore[arg-type]
