"""Foxglove's 3D channels in a run's MCAP log: the robot, its CoM, ZMPs and footprints.

:class:`FoxgloveLog` wraps the run's :class:`wbc.McapLogger`: each ``log`` call
writes wbc's JSON channels as before and, at :attr:`FoxgloveLog.rate`, adds

* ``/tf`` (``foxglove.FrameTransforms``): the plant's WAIST in ``world`` and every
  URDF joint's transform, parent link to child link, at the measured joint
  positions, so that the 3D panel's URDF layer draws the robot where it is;
* ``/scene`` (``foxglove.SceneUpdate``) in the ``R_FOOT`` frame, where the
  controller works: the CoM (actual and desired), the measured and desired ZMP,
  both footprints (green when in contact) and the support polygon.

``/tf`` also places the configuration's extra frames (G1's soles, where its
``/scene`` is drawn) on their parent links. The URDF is attached to the file and
published once on ``/robot_description`` (``std_msgs/String`` in JSON, what the
URDF layer reads from a topic). A URDF with mesh visuals (G1's) is published
without them, and the meshes go once, embedded, on ``/robot_meshes``
(``foxglove.SceneUpdate``, :mod:`wbc.sim.meshes`), so that the log shows them
anywhere. Schemas and encodings are the Foxglove SDK's (``foxglove-sdk``, protobuf).
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._wbc import FrameClock

TF_TOPIC = "/tf"
SCENE_TOPIC = "/scene"
MESHES_TOPIC = "/robot_meshes"
ROBOT_DESCRIPTION_TOPIC = "/robot_description"
MARGIN_KEYS = (
    "mx",
    "my",
    "mx_min",
    "my_min",
    "support_margin",
    "support_margin_min",
    "mx_min_robot",
    "my_min_robot",
)
"""The fields of ``/margins``, as the controller's telemetry names them."""
WORLD = "world"
"""The plant's world frame: z up, the ground at the scene's height."""
RATE = 30.0
"""3D messages per simulated second."""

_STRING_SCHEMA = json.dumps(
    {"type": "object", "properties": {"data": {"type": "string"}}, "required": ["data"]}
).encode()


def urdf_joints(urdf_text: str) -> list[tuple[str, str]]:
    """``(parent link, child link)`` of every joint of a URDF, in file order."""
    root = ET.fromstring(urdf_text)
    joints = []
    for joint in root.iter("joint"):
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            joints.append((parent.attrib["link"], child.attrib["link"]))
    return joints


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull of 2D ``points`` (n, 2), counter-clockwise (Andrew's monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts).reshape(-1, 2)

    def half(seq: Sequence[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0:
                    break
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))


def sole_corners(placement: np.ndarray, length: float, width: float) -> np.ndarray:
    """The four corners (4, 3) of a sole rectangle centred on a frame of 4x4 ``placement``."""
    hx, hy = length / 2, width / 2
    # Scalar sums in a fixed order, not a matrix product whose rounding depends
    # on the machine's BLAS: the log's Rust writer gives the same bits anywhere.
    r = [[float(v) for v in placement[j, :3]] for j in range(3)]
    p = [float(v) for v in placement[:3, 3]]
    local = ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))
    return np.array([[a * r[j][0] + b * r[j][1] + p[j] for j in range(3)] for a, b in local])


def _quaternion(r: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix."""
    import mujoco

    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r, dtype=float).reshape(9))
    return float(q[1]), float(q[2]), float(q[3]), float(q[0])


class FoxgloveLog:
    """A run's MCAP log with Foxglove's 3D channels; see the module documentation.

    Args:
        logger: the run's :class:`wbc.McapLogger`.
        model: the controller's :class:`wbc.Model` (joint order of the plant).
        plant: the :class:`wbc.plant.Hoap3Plant`.
        urdf: the robot description the model and the plant were built from.
        sole: sole length and width [m] (``feet.sole_length``, ``feet.sole_width``).
        frames: the right-foot, left-foot and body frames of the configuration.
        rate: 3D messages per simulated second.
        live: a :class:`wbc.sim.live.LiveServer` to publish the same messages to.
        extra_frames: (parent link, frame) of the configuration's extra frames, for
            ``/tf`` (one the URDF has already is left to it).
    """

    def __init__(
        self,
        logger: Any,
        model: Any,
        plant: Any,
        urdf: str | Path,
        sole: tuple[float, float],
        frames: tuple[str, str, str] = ("R_FOOT", "L_FOOT", "WAIST"),
        rate: float = RATE,
        live: Any = None,
        extra_frames: Sequence[tuple[str, str]] = (),
    ) -> None:
        import foxglove.messages as fm

        from .meshes import mesh_scene, mesh_visuals, without_meshes

        self.logger = logger
        self.model = model
        self.plant = plant
        self.sole = sole
        self.right, self.left, self.root = frames
        self.clock = FrameClock(rate)
        """When the 3D messages are due (shared with a compiled loop that writes them)."""
        self.live = live
        self._fm = fm
        text = Path(urdf).read_text()
        problems: list[str] = []
        visuals = mesh_visuals(urdf, problems)
        scene = None
        if visuals:
            start = fm.Timestamp(*divmod(int(logger.start_time_ns), 10**9))
            try:
                scene = mesh_scene(visuals, start).encode()
            except OSError as e:
                problems.append(f"{urdf}: a mesh file could not be read: {e}")
                visuals = []
        for problem in problems:
            print(f"notice: a mesh left out of the log's 3D view: {problem}", file=sys.stderr)
        self._description = {"data": without_meshes(text, visuals) if visuals else text}
        self.joints = urdf_joints(text)
        links = {child for _, child in self.joints}
        self.joints += [(p, f) for p, f in extra_frames if f not in links]
        self._tf = self._channel(TF_TOPIC, fm.FrameTransforms)
        self._scene = self._channel(SCENE_TOPIC, fm.SceneUpdate)
        robot = logger.add_channel(
            ROBOT_DESCRIPTION_TOPIC, "std_msgs/String", "jsonschema", _STRING_SCHEMA, "json"
        )
        logger.attach(Path(urdf).name, "application/xml", text.encode())
        logger.write(robot, 0.0, json.dumps(self._description).encode())
        if scene is not None:
            logger.write(self._channel(MESHES_TOPIC, fm.SceneUpdate), 0.0, scene)
        self._meshes = scene if live is not None else None
        """The encoded ``/robot_meshes`` message for the live view (``None``: no live
        view, or no mesh)."""
        self._published = False
        """Whether the live view had this run's first 3D messages."""
        # Without a live view the messages are built by the log's writer thread
        # (wbc.McapLogger.add_3d: the same bytes); the live view needs them here.
        self._compiled = live is None and hasattr(logger, "add_3d")
        if self._compiled:
            logger.add_3d(model, self.joints, frames, sole, self._tf, self._scene, world=WORLD)

    def _channel(self, topic: str, message: Any) -> int:
        schema = message.get_schema()
        return int(
            self.logger.add_channel(topic, schema.name, schema.encoding, schema.data, "protobuf")
        )

    @property
    def closed(self) -> bool:
        """Whether the log is closed."""
        return bool(self.logger.closed)

    def log(self, ctrl: Any, t: float) -> None:
        """wbc's channels for the last step of ``ctrl``, then the 3D ones if due."""
        self.logger.log(ctrl, t)
        if not self.clock.due(t):
            return
        q = self.plant.q()
        if self._compiled:
            p, r = self.plant.frame_pose(self.root)
            self.logger.log_frames(ctrl, t, q, p, r)
            return
        ns = self.logger.start_time_ns + round(t * 1e9)
        stamp = self._fm.Timestamp(*divmod(ns, 10**9))
        tel = ctrl.telemetry()
        tf = self._transforms(q, stamp)
        scene = self._scene_update(q, tel, stamp)
        self.logger.write(self._tf, t, tf.encode())
        self.logger.write(self._scene, t, scene.encode())
        if self.live is not None:
            self._publish(t, ns, tf, scene, tel)

    @property
    def rate(self) -> float:
        """3D messages per simulated second."""
        return float(self.clock.rate)

    def compiled_parts(self) -> tuple[Any, tuple[FrameClock, str]] | None:
        """The :class:`wbc.McapLogger`, the 3D messages' clock and the root body,
        for a compiled loop (``wbc._wbc.MujocoLoop``) to write them as :meth:`log`
        does, on the same clock; ``None`` when they are built here (a live view)."""
        if not self._compiled:
            return None
        return self.logger, (self.clock, self.root)

    def _publish(self, t: float, ns: int, tf: Any, scene: Any, tel: Any) -> None:
        live = self.live
        live.send(TF_TOPIC, tf.get_schema(), tf.encode(), ns)
        live.send(SCENE_TOPIC, scene.get_schema(), scene.encode(), ns)
        # The robot at the run's first frame, and again for a client that subscribes.
        first, self._published = not self._published, True
        if live.subscribed(ROBOT_DESCRIPTION_TOPIC) or first:
            live.send_json(ROBOT_DESCRIPTION_TOPIC, self._description, ns)
        if self._meshes is not None and (live.subscribed(MESHES_TOPIC) or first):
            live.send(MESHES_TOPIC, scene.get_schema(), self._meshes, ns)

        def xyz(v: Any) -> dict[str, float | None]:
            return {k: _finite(x) for k, x in zip("xyz", v)}

        desired = self._desired_zmp(tel)
        zmp_desired = xyz(desired[:2]) if desired is not None else {"x": None, "y": None}
        left, right = tel["zmp_measured"]
        live.send_json(
            "/com", {"t": t, "desired": xyz(tel["com_desired"]), "actual": xyz(tel["com"])}, ns
        )
        live.send_json(
            "/zmp",
            {
                "t": t,
                "desired": zmp_desired,
                "measured": xyz(tel["zmp"]),
                "left": xyz(left),
                "right": xyz(right),
            },
            ns,
        )
        margins = {k: _finite(tel[k]) for k in MARGIN_KEYS}
        live.send_json("/margins", {"t": t, **margins}, ns)

    def close(self) -> None:
        """Finish the file."""
        self.logger.close()

    def _transform(self, parent: str, child: str, p: np.ndarray, r: np.ndarray, stamp: Any) -> Any:
        fm = self._fm
        x, y, z, w = _quaternion(r)
        return fm.FrameTransform(
            timestamp=stamp,
            parent_frame_id=parent,
            child_frame_id=child,
            translation=fm.Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2])),
            rotation=fm.Quaternion(x=x, y=y, z=z, w=w),
        )

    def _transforms(self, q: np.ndarray, stamp: Any) -> Any:
        p, r = self.plant.frame_pose(self.root)
        transforms = [self._transform(WORLD, self.root, p, r, stamp)]
        for parent, child in self.joints:
            m = self.model.frame_placement(q, child, reference=parent)
            transforms.append(self._transform(parent, child, m[:3, 3], m[:3, :3], stamp))
        return self._fm.FrameTransforms(transforms=transforms)

    def _scene_update(self, q: np.ndarray, tel: Any, stamp: Any) -> Any:
        fm = self._fm

        def color(r: float, g: float, b: float, a: float = 1.0) -> Any:
            return fm.Color(r=r, g=g, b=b, a=a)

        def sphere(p: Sequence[float], size: float, c: Any) -> Any:
            pos = fm.Vector3(x=float(p[0]), y=float(p[1]), z=float(p[2]))
            d = fm.Vector3(x=size, y=size, z=size)
            return fm.SpherePrimitive(pose=fm.Pose(position=pos), size=d, color=c)

        def loop(points: np.ndarray, c: Any, thickness: float) -> Any:
            pts = [fm.Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in points]
            return fm.LinePrimitive(
                type=fm.LinePrimitiveLineType.LineLoop,
                thickness=thickness,
                scale_invariant=True,
                points=pts,
                color=c,
            )

        length, width = self.sole
        right = sole_corners(np.eye(4), length, width)
        left = sole_corners(
            self.model.frame_placement(q, self.left, reference=self.right), length, width
        )
        contact = [bool(c) for c in tel["in_contact"]]  # [left, right]
        on, off = color(0.1, 0.8, 0.2), color(0.6, 0.6, 0.6)
        lines = [
            loop(left, on if contact[0] else off, 2.0),
            loop(right, on if contact[1] else off, 2.0),
        ]
        touching = [c for c, down in ((left, contact[0]), (right, contact[1])) if down]
        if touching:
            hull = convex_hull(np.vstack(touching)[:, :2])
            lines.append(loop(np.c_[hull, np.zeros(len(hull))], color(0.2, 0.4, 1.0), 3.0))
        zmp = np.r_[np.asarray(tel["zmp"], dtype=float), 0.0]
        desired = self._desired_zmp(tel)
        spheres = [
            sphere(tel["com"], 0.02, color(1.0, 0.5, 0.0)),
            sphere(tel["com_desired"], 0.012, color(1.0, 0.5, 0.0, 0.4)),
            sphere([tel["com"][0], tel["com"][1], 0.0], 0.008, color(1.0, 0.5, 0.0, 0.6)),
        ]
        if np.isfinite(zmp).all():
            spheres.append(sphere(zmp, 0.01, color(0.9, 0.1, 0.1)))
        if desired is not None:
            spheres.append(sphere(desired, 0.01, color(0.9, 0.1, 0.1, 0.4)))
        entity = fm.SceneEntity(
            timestamp=stamp,
            frame_id=self.right,
            id="balance",
            frame_locked=True,
            spheres=spheres,
            lines=lines,
        )
        return fm.SceneUpdate(entities=[entity])

    @staticmethod
    def _desired_zmp(tel: Any) -> np.ndarray | None:
        """The desired ZMP of the whole robot: each foot's weighted by its normal force.

        Written out in scalars, in the compiled writer's order: a matrix product
        may fuse a multiply with an add and round differently in the last bit.
        """
        f0, f1 = (float(f) for f in tel["normal_force"])
        total = f0 + f1
        if total <= 0:
            return None
        (x0, y0), (x1, y1) = tel["zmp_desired"]
        return np.array([(f0 * x0 + f1 * x1) / total, (f0 * y0 + f1 * y1) / total, 0.0])


def _finite(x: Any) -> float | None:
    """``x`` as a float, ``None`` when not finite (JSON has no NaN), as in the log."""
    x = float(x)
    return x if np.isfinite(x) else None


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib
    with path.open("rb") as f:
        return tomllib.load(f)


def open_log(
    logger: Any, model: Any, plant: Any, urdf: str | Path, config: str | Path, live: Any = None
) -> Any:
    """``logger`` with Foxglove's 3D channels (:class:`FoxgloveLog`), or as it is, with a
    notice, when the Foxglove SDK is not installed.

    Args:
        logger: the run's :class:`wbc.McapLogger`.
        model: the controller's model.
        plant: the plant.
        urdf: the robot description.
        config: the controller configuration (TOML) the run uses: soles and frames.
        live: a :class:`wbc.sim.live.LiveServer` to publish the 3D messages to.
    """
    import importlib.util
    import sys

    if importlib.util.find_spec("foxglove") is None:
        print(
            "notice: no 3D channels in the log (the Foxglove SDK is not installed: "
            "pip install 'wbc[sim]' on Python 3.10 or later)",
            file=sys.stderr,
        )
        return logger
    cfg = _read_toml(Path(config))
    feet, frames = cfg["feet"], cfg["frames"]
    return FoxgloveLog(
        logger,
        model,
        plant,
        urdf,
        (float(feet["sole_length"]), float(feet["sole_width"])),
        (frames["right_foot"], frames["left_foot"], frames["body"]),
        live=live,
        extra_frames=[(str(f["parent"]), str(f["name"])) for f in frames.get("extra", [])],
    )
