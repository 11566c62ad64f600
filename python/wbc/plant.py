"""MuJoCo plant of a robot description: the simulated robot a controller drives.

The model is compiled from the robot's URDF with ``mujoco.MjSpec`` (no second
copy of the kinematics), then edited from its description
(:mod:`wbc.robot`, ``models/<robot>.robot.toml``) and controller
configuration:

* a free joint on the root body (``[sim] root``) and 1 kHz physics
  (``implicitfast`` integrator);
* the frames the configuration declares (``[[frames.extra]]``) as massless
  bodies;
* token masses on the moving links that carry no mass in the URDF
  (``[sim] token_masses``): each is taken from the neighbouring link and
  placed on the joint axis, with the donor's centre of mass and inertia
  corrected, so total mass, whole-body CoM and whole-body inertia at q = 0
  stay those of the URDF;
* a position servo on each hinge, torque-limited to the joint's URDF effort
  (the motor's peak torque), with joint damping and a reflected rotor inertia
  (armature), by the servo groups of ``[[sim.servos]]``;
* under each sole, one small sphere per force sensor at the positions of the
  configuration's ``[feet]``, in its sensor frame, each with a ``touch``
  sensor: the 8 readings are their normal forces. The spheres' lowest points
  lie on the sole plane. Sole plates (``[sim] sole_plates``) are raised by
  ``plate_clearance`` so that only the spheres touch a flat floor; the URDF
  collision geoms of ``[sim] drop_collisions_of`` are removed;
* the robot collides with the world and never with itself.

Readings (contacts, touch sensors, body poses) come from the same MuJoCo
forward pass, made at the start of the last :meth:`Plant.step`; joint
positions and velocities are those after the step. Call
:meth:`Plant.forward` to bring everything to the current state.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np

from ._wbc import FrameClock, MujocoLoop
from .fall import FallDetector, FallEvent, tilt_of
from .foot_events import FootEdgeMonitor
from .robot import PACKAGE_URI as _PACKAGE_URI
from .robot import (
    Robot,
    ServoGains,
    load,
    package_folder,
    quaternion_of_rpy,
    token_mass_split,
)
from .scenes import ROBOT_CONAFFINITY, ROBOT_CONTYPE, FlatScene, Scene

__all__ = [
    "DT",
    "Hoap3Plant",
    "Plant",
    "ServoGains",
    "build_spec",
    "fsr_zmp",
    "geoms_touching_world",
]

Foot = Literal["left", "right"]

DT = 0.001
"""Physics time step [s] (1 kHz, the control period)."""

SIDES = ("L", "R")
"""Prefixes of the force-sensor names, row order of the readings: left, right."""


def fsr_zmp(forces: np.ndarray, positions: np.ndarray) -> np.ndarray | None:
    """Centre of pressure of one sole from its force-sensor readings.

    The controller's own function (``wbc.centre_of_pressure``).

    Args:
        forces: (4,) normal forces [N].
        positions: (4, 2) sensor positions [m].

    Returns:
        (2,) force-weighted mean of the positions, or ``None`` with no load.
    """
    from wbc import centre_of_pressure

    return centre_of_pressure(forces, positions)


def _full_inertia(v: np.ndarray) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = v
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _move_token_mass(
    spec: mujoco.MjSpec, donor: str, receiver: str, mass: float, inertia: float
) -> None:
    """Move ``mass`` from ``donor`` to the origin of ``receiver``.

    The two bodies are parent and child, with parallel frames. The donor's CoM
    and inertia are corrected so the pair has the same mass, CoM and inertia
    about that CoM as before (:func:`wbc.robot.token_mass_split`).
    """
    d, r = spec.body(donor), spec.body(receiver)
    if d is None or r is None:
        raise ValueError(f"token mass: no body named {donor if d is None else receiver!r}")
    if r.parent.name == donor:
        p = np.array(r.pos, dtype=float)
    elif d.parent.name == receiver:
        p = -np.array(d.pos, dtype=float)
    else:
        raise ValueError(f"{donor} and {receiver} are not parent and child")
    full = _full_inertia(np.array(d.fullinertia, dtype=float))
    m2, c2, i2 = token_mass_split(
        donor, float(d.mass), np.array(d.ipos, dtype=float), full, p, mass, inertia
    )
    d.mass, d.ipos = m2, c2
    d.fullinertia = [i2[0, 0], i2[1, 1], i2[2, 2], i2[0, 1], i2[0, 2], i2[1, 2]]
    r.explicitinertial = True
    r.mass, r.ipos = mass, (0.0, 0.0, 0.0)
    r.fullinertia = [math.nan, 0.0, 0.0, 0.0, 0.0, 0.0]
    r.inertia = (inertia,) * 3


def _urdf_spec(urdf_path: Path) -> mujoco.MjSpec:
    """The URDF as an ``MjSpec``; ``package://NAME/`` mesh paths are resolved to the
    folder ``NAME`` above the URDF (the ROS layout of a package)."""
    text = urdf_path.read_text()
    if _PACKAGE_URI.search(text) is None:
        return mujoco.MjSpec.from_file(str(urdf_path))

    def folder(m: re.Match[str]) -> str:
        return f"{package_folder(urdf_path, m.group(1))}/"

    text = _PACKAGE_URI.sub(folder, text)
    # Absolute mesh paths, kept as they are.
    text = re.sub(
        r"(<robot\b[^>]*>)", r'\1<mujoco><compiler strippath="false"/></mujoco>', text, count=1
    )
    return mujoco.MjSpec.from_string(text)


def build_spec(
    robot: Robot,
    scene: Scene,
    servo_gains: Mapping[str, ServoGains] | None = None,
) -> mujoco.MjSpec:
    """Load the robot's URDF into an ``MjSpec`` and turn it into the simulated robot.

    Args:
        robot: the robot description (URDF, configuration, ``[sim]``).
        scene: scene whose :meth:`Scene.build` adds the surroundings.
        servo_gains: per-joint overrides of the description's servo gains, by joint name.
    """
    sim = robot.sim
    spec = _urdf_spec(robot.urdf)
    spec.modelname = robot.name
    spec.compiler.fusestatic = False
    # The URDF parser already kept only the collision geoms; discarding again at
    # compile time would also drop the scenes' materials and textures.
    spec.compiler.discardvisual = False
    # Masses come from the URDF only; fixed frames and contact spheres are massless.
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720

    for i, frame in enumerate(robot.frames.extra):
        parent = spec.body(str(frame["parent"]))
        if parent is None:
            raise ValueError(f"frames.extra[{i}]: no body named {frame['parent']!r}")
        parent.add_body(
            name=str(frame["name"]),
            pos=tuple(float(x) for x in frame.get("xyz", (0.0, 0.0, 0.0))),
            quat=quaternion_of_rpy(frame.get("rpy", (0.0, 0.0, 0.0))),
        )

    for donor, receiver in sim.token_masses:
        _move_token_mass(spec, donor, receiver, sim.token_mass, sim.token_inertia)

    root = spec.body(sim.root)
    if root is None:
        raise ValueError(f"sim.root: no body named {sim.root!r}")
    root.add_freejoint(name="root")

    for name in sim.drop_collisions_of:
        body = spec.body(name)
        if body is None:
            raise ValueError(f"sim.drop_collisions_of: no body named {name!r}")
        for geom in list(body.geoms):
            spec.delete(geom)
    for geom in spec.geoms:
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY
        geom.rgba = (0.72, 0.74, 0.78, 1.0)
        geom.group = 1
    for name in sim.sole_plates:
        sole = spec.geom(name)
        if sole is None:
            raise ValueError(f"URDF has no collision geom named {name}")
        top = float(sole.pos[2] + sole.size[2])
        bottom = float(sole.pos[2] - sole.size[2]) + sim.plate_clearance
        sole.size = (sole.size[0], sole.size[1], 0.5 * (top - bottom))
        sole.pos = (sole.pos[0], sole.pos[1], 0.5 * (top + bottom))
        sole.rgba = (0.25, 0.27, 0.3, 1.0)

    c = sim.contact
    sensors = (robot.frames.left_sensors, robot.frames.right_sensors)
    for prefix, body_name, positions in zip(SIDES, sensors, robot.feet.fsr):
        body = spec.body(body_name)
        if body is None:
            raise ValueError(f"URDF has no frame {body_name}")
        for ch, (x, y) in enumerate(positions):
            name = f"{prefix}_fsr{ch}"
            pos = (float(x), float(y), c.radius)
            body.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=(c.radius, 0.0, 0.0),
                pos=pos,
                contype=ROBOT_CONTYPE,
                conaffinity=ROBOT_CONAFFINITY,
                condim=3,
                friction=c.friction,
                solref=c.solref,
                rgba=(0.9, 0.3, 0.2, 1.0),
                group=1,
            )
            body.add_site(
                name=f"{name}_site",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=(1.6 * c.radius, 0.0, 0.0),
                pos=pos,
                rgba=(0.9, 0.3, 0.2, 0.0),
            )
            spec.add_sensor(
                name=name,
                type=mujoco.mjtSensor.mjSENS_TOUCH,
                objtype=mujoco.mjtObj.mjOBJ_SITE,
                objname=f"{name}_site",
            )

    overrides = dict(servo_gains or {})
    for joint in spec.joints:
        if joint.type != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        gains = overrides.get(joint.name) or robot.servo_gains(joint.name)
        if np.ndim(joint.damping) == 0:  # mujoco < 4: a scalar
            joint.damping = gains.damping
        else:
            joint.damping = [gains.damping, 0.0, 0.0]
        joint.armature = gains.armature
        act = spec.add_actuator(
            name=joint.name,
            target=joint.name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
        )
        act.set_to_position(kp=gains.kp, kv=gains.kv)
        # A continuous joint (range 0..0, unlimited) takes any command.
        if joint.range[0] < joint.range[1]:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = joint.range
        else:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE

    scene.build(spec)
    return spec


class Plant:
    """A simulated robot with position-servoed joints, force sensors and fall detection.

    It satisfies :class:`wbc.plants.PlantProtocol`, with the optional capabilities
    :class:`wbc.plants.FootEdgeEvents` and :class:`wbc.plants.MujocoState`.

    Args:
        robot: the robot description, or the name or path of one (default ``hoap3``).
        scene: the surroundings (default: :class:`FlatScene`).
        q0: initial joint positions in the caller's order (default: the
            robot's rest posture). The robot is placed so that its lowest sole
            sphere touches the scene's ground; the servos start commanded to ``q0``.
        joint_names: the caller's joint order (URDF joint names, all or a
            subset). Default: the model's own order, see
            :attr:`model_joint_names`.
        servo_gains: per-joint overrides of the description's servo gains.
        fall_detector: keyword arguments of :class:`FallDetector`
            (``min_waist_height``, ``max_trunk_tilt``) over the description's.
    """

    def __init__(
        self,
        robot: Robot | str | Path = "hoap3",
        scene: Scene | None = None,
        q0: np.ndarray | None = None,
        joint_names: list[str] | None = None,
        *,
        servo_gains: Mapping[str, ServoGains] | None = None,
        fall_detector: Mapping[str, float] | None = None,
    ) -> None:
        self.robot: Robot = robot if isinstance(robot, Robot) else load(robot)
        self.scene: Scene = scene if scene is not None else FlatScene()
        self.spec = build_spec(self.robot, self.scene, servo_gains)
        self.model: mujoco.MjModel = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.scene.bind(self.model)

        m = self.model
        sim = self.robot.sim
        hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        self._model_joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in hinges]
        self._qadr_all = np.array([m.jnt_qposadr[j] for j in hinges])
        self._vadr_all = np.array([m.jnt_dofadr[j] for j in hinges])
        act_of_joint = {int(m.actuator_trnid[a, 0]): a for a in range(m.nu)}
        self._act_all = np.array([act_of_joint[j] for j in hinges])
        self._root_qadr = int(
            m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "root")]
        )
        self.root_body = sim.root
        """Name of the floating base body (the waist of the fall detector)."""
        self._waist = self._body_id(sim.root)
        sensors = (self.robot.frames.left_sensors, self.robot.frames.right_sensors)
        self._soles = [self._body_id(n) for n in sensors]
        self._fsr_geoms = [[self._geom_id(f"{p}_fsr{ch}") for ch in range(4)] for p in SIDES]
        self._fsr_adr = np.array(
            [
                [
                    m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{p}_fsr{ch}")]
                    for ch in range(4)
                ]
                for p in SIDES
            ]
        )
        # Each foot: the moving link that carries its sensor frame, and everything under it.
        self._foot_geoms = [self._subtree_geoms(self._moving_ancestor(b)) for b in self._soles]
        # A foot on its plate or on an edge is an event (wbc.foot_events), not a fall.
        thresholds = {
            "min_waist_height": sim.min_waist_height,
            "max_trunk_tilt": sim.max_trunk_tilt,
            **dict(fall_detector or {}),
        }
        self.fall_detector = FallDetector(
            m,
            waist_body=sim.root,
            robot_root=sim.root,
            allowed_geoms=[
                *(f"{p}_fsr{ch}" for p in SIDES for ch in range(4)),
                *sim.sole_plates,
            ],
            ground_height=self.scene.ground_height,
            **thresholds,
        )
        self.foot_events = FootEdgeMonitor(
            m,
            sim.sole_plates,
            self.robot.feet.fsr,
            self.fall_detector.is_robot_geom,
            DT,
            self.robot.feet.zmp_min_force,
        )
        self._fall: FallEvent | None = None
        self._force6 = np.zeros(6)
        # Body ids of the right and left foot frames, on the first right_foot_view.
        self._feet: tuple[int, int] | None = None

        self._names: list[str] = []
        self.set_joint_order(joint_names if joint_names is not None else self._model_joints)
        self.reset(q0)

    # ----------------------------------------------------------------- order

    @property
    def model_joint_names(self) -> list[str]:
        """The 26 actuated joints in the MuJoCo model's order."""
        return list(self._model_joints)

    @property
    def joint_names(self) -> list[str]:
        """The caller's joint order used by :meth:`q`, :meth:`set_command`, :meth:`reset`."""
        return list(self._names)

    def set_joint_order(self, names: Sequence[str]) -> None:
        """Set the joint order of every joint-space argument and result.

        Args:
            names: URDF joint names, unique; a subset is allowed (joints left
                out keep their current command).
        """
        index = {n: i for i, n in enumerate(self._model_joints)}
        unknown = [n for n in names if n not in index]
        if unknown:
            raise ValueError(f"unknown joint names: {unknown}")
        if len(set(names)) != len(names):
            raise ValueError("joint names must be unique")
        sel = np.array([index[n] for n in names], dtype=int)
        self._names = list(names)
        self._qadr = self._qadr_all[sel]
        self._vadr = self._vadr_all[sel]
        self._act = self._act_all[sel]
        self._cmd_shape = (len(names),)

    def rest_posture(self) -> np.ndarray:
        """The robot's rest posture in the caller's joint order [rad]."""
        return self.robot.posture(self._names, "rest")

    def start_posture(self) -> np.ndarray:
        """The robot's start posture (that of the runs) in the caller's joint order [rad]."""
        return self.robot.posture(self._names, "start")

    # ----------------------------------------------------------------- state

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    @property
    def dt(self) -> float:
        """The physics step and control period [s] (:data:`DT`)."""
        return DT

    def q(self) -> np.ndarray:
        """Joint positions [rad] in the caller's order."""
        return self.data.qpos[self._qadr].copy()

    def qd(self) -> np.ndarray:
        """Joint velocities [rad/s] in the caller's order."""
        return self.data.qvel[self._vadr].copy()

    def command(self) -> np.ndarray:
        """Current servo targets [rad] in the caller's order."""
        return self.data.ctrl[self._act].copy()

    def set_command(self, q_cmd: np.ndarray) -> None:
        """Set the servo targets [rad], caller's order (clamped to the joint limits)."""
        q_cmd = np.asarray(q_cmd, dtype=float)
        if q_cmd.shape != self._cmd_shape:
            raise ValueError(f"q_cmd must have shape ({len(self._names)},), not {q_cmd.shape}")
        # A finite sum of squares means every entry is finite; only otherwise
        # (an entry not finite, or above 1e154) are the entries tested.
        if not math.isfinite(q_cmd.dot(q_cmd)) and not np.isfinite(q_cmd).all():
            raise ValueError("q_cmd must be finite")
        self.data.ctrl[self._act] = q_cmd

    def reset(self, q0: np.ndarray | None = None) -> None:
        """Restart at time 0 in posture ``q0`` (caller's order; default: rest posture).

        The waist is upright at x = y = 0, lifted so that the lowest FSR sphere
        touches the scene's ground; velocities and external forces are zero,
        the servos are commanded to ``q0`` and the fall latch is cleared.
        """
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._qadr_all] = self.robot.posture(self._model_joints, "rest")
        if q0 is not None:
            q0 = np.asarray(q0, dtype=float)
            if q0.shape != (len(self._names),):
                raise ValueError(f"q0 must have shape ({len(self._names)},), not {q0.shape}")
            d.qpos[self._qadr] = q0
        r = self._root_qadr
        d.qpos[r : r + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
        mujoco.mj_kinematics(m, d)
        spheres = [g for row in self._fsr_geoms for g in row]
        radius = self.robot.sim.contact.radius
        lowest = min(float(d.geom_xpos[g, 2]) - radius for g in spheres)
        d.qpos[r + 2] = self.scene.ground_height - lowest
        d.ctrl[self._act_all] = d.qpos[self._qadr_all]
        self.scene.reset(m, d)
        mujoco.mj_forward(m, d)
        self._fall = None
        self.foot_events.reset()

    def step(self, n: int = 1) -> None:
        """Advance the physics by ``n`` steps of :data:`DT` (scene parts move first)."""
        m, d = self.model, self.data
        for _ in range(n):
            self.scene.update(m, d)
            mujoco.mj_step(m, d)

    def update_foot_events(self) -> None:
        """Feed :attr:`foot_events` the state after the last :meth:`step`."""
        self.foot_events.update(self.data, self.data.sensordata[self._fsr_adr])

    def compiled_loop(
        self,
        ctrl: Any,
        joint_state: str,
        logger: Any = None,
        frames: tuple[FrameClock, str] | None = None,
        trace: bool = True,
    ) -> MujocoLoop:
        """The per-step work of the closed loop on this plant, compiled
        (:class:`wbc._wbc.MujocoLoop`): ``control(t)`` before :meth:`step` does the
        measurement, ``ctrl.step``, :meth:`set_command`, the log and the trace's row;
        ``after_step()`` after it :meth:`update_foot_events` and the fall test.

        Args:
            ctrl: the :class:`wbc.Controller` (of this plant's joint order).
            joint_state: ``"command"``, ``"measured"`` or ``"feedback"``.
            logger: the :class:`wbc.McapLogger`, or ``None``.
            frames: the 3D messages' clock (shared with the log that hands it
                over) and root body.
            trace: whether to keep the trace's rows.
        """
        right, left = self._feet_ids()
        clock = None if frames is None else (frames[0], self._body_id(frames[1]))
        return MujocoLoop(
            self.data,
            ctrl,
            [int(a) for a in self._qadr],
            [int(a) for a in self._act],
            [int(a) for a in self._fsr_adr.reshape(-1)],
            (right, left, self._waist),
            self.foot_events.core,
            self.fall_detector.core,
            self.fall_detector.limits,
            joint_state,
            self.q(),
            logger,
            clock,
            trace,
        )

    def fall_of(self, hit: tuple[int, float, int, int]) -> FallEvent:
        """The fall of a hit of ``MujocoLoop.after_step`` now, latched as :meth:`check_fall`'s."""
        if self._fall is None:
            self._fall = self.fall_detector.event(hit, self.time)
        return self._fall

    def forward(self) -> None:
        """Recompute kinematics, contacts and sensors for the current state."""
        mujoco.mj_forward(self.model, self.data)

    def apply_external_force(
        self,
        body_name: str,
        force: Sequence[float],
        torque: Sequence[float] = (0.0, 0.0, 0.0),
    ) -> None:
        """Apply a world-frame force [N] and torque [N m] at a body's CoM until changed."""
        b = self._body_id(body_name)
        self.data.xfrc_applied[b, :3] = force
        self.data.xfrc_applied[b, 3:] = torque

    def clear_external_forces(self) -> None:
        """Remove every external force."""
        self.data.xfrc_applied[:] = 0.0

    # -------------------------------------------------------------- sensing

    def fsr_forces(self) -> np.ndarray:
        """The 8 FSR normal forces [N], shape (2, 4): row 0 left ch0..3, row 1 right.

        Raw readings: the HOAP-3's 10 N detection threshold is left to the caller.
        """
        # Indexing by an array makes a new array: a copy already.
        return self.data.sensordata[self._fsr_adr]

    def fsr_zmp(self, foot: Foot) -> np.ndarray | None:
        """Centre of pressure of one sole from its FSRs, in its sole frame (x, y) [m]."""
        row = _foot_row(foot)
        return fsr_zmp(self.fsr_forces()[row], self.robot.feet.fsr[row])

    def cop_from_contacts(self, foot: Foot) -> np.ndarray | None:
        """Centre of pressure of one foot from MuJoCo's contact forces.

        Sums the wrenches (``mj_contactForce``) of every contact between the
        foot (ankle-roll link and its fixed frames) and the world, and returns
        the point of the sole plane where their moment has no horizontal
        component, in that foot's SOLE_ANKLE frame, (x, y) [m]; ``None`` with
        no normal load.
        """
        row = _foot_row(foot)
        m, d = self.model, self.data
        sole = self._soles[row]
        p0 = d.xpos[sole]
        rot = d.xmat[sole].reshape(3, 3)
        geoms = self._foot_geoms[row]
        f_tot = np.zeros(3)
        tau = np.zeros(3)
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            if (g1 in geoms) == (g2 in geoms):
                continue
            mujoco.mj_contactForce(m, d, i, self._force6)
            frame = c.frame.reshape(3, 3)  # rows: normal, tangent 1, tangent 2
            f_world = frame.T @ self._force6[:3]  # force on geom2 from geom1
            if g1 in geoms:
                f_world = -f_world
            f = rot.T @ f_world
            p = rot.T @ (c.pos - p0)
            f_tot += f
            tau += np.cross(p, f)
        if f_tot[2] <= 1e-9:
            return None
        return np.array([-tau[1] / f_tot[2], tau[0] / f_tot[2]])

    def frame_pose(self, body_name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation matrix (3, 3) of a body (URDF link or frame)."""
        b = self._body_id(body_name)
        return self.data.xpos[b].copy(), self.data.xmat[b].reshape(3, 3).copy()

    def right_foot_view(self) -> tuple[np.ndarray, np.ndarray]:
        """Whole-body CoM and left-foot origin in the right-foot frame [m], each (3,)."""
        d = self.data
        right, left = self._feet_ids()
        p = d.xpos[right]
        rt = d.xmat[right].reshape(3, 3).T
        return rt @ (d.subtree_com[self._waist] - p), rt @ (d.xpos[left] - p)

    def right_foot_sample(self) -> np.ndarray:
        """What :meth:`right_foot_view` is made of, as one (18,) array: the right foot's
        world position (3) and rotation matrix (9, row-major), the whole-body CoM (3)
        and the left foot's origin (3), all in the world [m].

        :meth:`right_foot_views` turns a stack of them into the views, the same
        numbers as :meth:`right_foot_view` at each: a run keeps one sample a step and
        transforms them once, after the loop.
        """
        d = self.data
        right, left = self._feet_ids()
        return np.concatenate(
            (d.xpos[right], d.xmat[right], d.subtree_com[self._waist], d.xpos[left])
        )

    @staticmethod
    def right_foot_views(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`right_foot_view` of each row of ``samples`` (n, 18) of
        :meth:`right_foot_sample`: the CoM and the left-foot origin, each (n, 3)."""
        s = np.asarray(samples, dtype=float).reshape(-1, 18)
        p = s[:, None, 0:3]
        rt = s[:, 3:12].reshape(-1, 3, 3).transpose(0, 2, 1)
        com = rt @ (s[:, None, 12:15] - p).transpose(0, 2, 1)
        left = rt @ (s[:, None, 15:18] - p).transpose(0, 2, 1)
        return com[:, :, 0], left[:, :, 0]

    def _feet_ids(self) -> tuple[int, int]:
        """Body ids of the right and left foot frames."""
        if self._feet is None:
            frames = self.robot.frames
            self._feet = (self._body_id(frames.right_foot), self._body_id(frames.left_foot))
        return self._feet

    def waist_height(self) -> float:
        """Height of the WAIST origin above the scene's ground height [m]."""
        return float(self.data.xpos[self._waist, 2]) - self.scene.ground_height

    def trunk_tilt(self) -> float:
        """Angle between the WAIST z axis and the vertical [rad]."""
        return tilt_of(self.data.xmat[self._waist].reshape(3, 3))

    def com(self) -> np.ndarray:
        """Whole-body centre of mass in the world [m]."""
        return self.data.subtree_com[self._waist].copy()

    def total_mass(self) -> float:
        """Mass of the robot (and anything welded to it) [kg]."""
        return float(self.model.body_subtreemass[self._waist])

    def check_fall(self) -> FallEvent | None:
        """The first fall seen since the last reset, or ``None`` (latched)."""
        if self._fall is None:
            self._fall = self.fall_detector.check(self.data)
        return self._fall

    # ---------------------------------------------------------------- misc

    def _id(self, kind: mujoco.mjtObj, count: int, what: str, name: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            names = [mujoco.mj_id2name(self.model, kind, k) or "" for k in range(count)]
            close = difflib.get_close_matches(name, names, n=3)
            hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
            raise ValueError(f"no {what} named {name!r}{hint}")
        return i

    def _body_id(self, name: str) -> int:
        cache = self.__dict__.setdefault("_body_ids", {})
        b = cache.get(name)
        if b is None:
            b = cache[name] = self._id(mujoco.mjtObj.mjOBJ_BODY, self.model.nbody, "body", name)
        return b

    def _geom_id(self, name: str) -> int:
        return self._id(mujoco.mjtObj.mjOBJ_GEOM, self.model.ngeom, "geom", name)

    def _moving_ancestor(self, body: int) -> int:
        """The body itself if a joint moves it, else its nearest ancestor that is."""
        m = self.model
        while body > 0 and m.body_jntnum[body] == 0:
            body = int(m.body_parentid[body])
        return body

    def _subtree_geoms(self, body: int) -> frozenset[int]:
        m = self.model
        out = set()
        for g in range(m.ngeom):
            b = int(m.geom_bodyid[g])
            while b > body:
                b = int(m.body_parentid[b])
            if b == body:
                out.add(g)
        return frozenset(out)


class Hoap3Plant(Plant):
    """The simulated HOAP-3 (``models/hoap3.robot.toml``), optionally from another URDF.

    Args:
        urdf_path: the URDF (default: the description's ``models/hoap3.urdf``).
        scene: the surroundings (default: :class:`FlatScene`).
        q0: initial joint positions in the caller's order (default: the rest posture).
        joint_names: the caller's joint order.
        servo_gains: per-joint overrides of the description's servo gains.
        fall_detector: keyword arguments of :class:`FallDetector`.
    """

    def __init__(
        self,
        urdf_path: str | Path | None = None,
        scene: Scene | None = None,
        q0: np.ndarray | None = None,
        joint_names: list[str] | None = None,
        *,
        servo_gains: Mapping[str, ServoGains] | None = None,
        fall_detector: Mapping[str, float] | None = None,
    ) -> None:
        super().__init__(
            load("hoap3").with_files(urdf=urdf_path),
            scene,
            q0,
            joint_names,
            servo_gains=servo_gains,
            fall_detector=fall_detector,
        )


def _foot_row(foot: Foot) -> int:
    if foot == "left":
        return 0
    if foot == "right":
        return 1
    raise ValueError(f"foot must be 'left' or 'right', not {foot!r}")


def geoms_touching_world(plant: Plant) -> Iterable[str]:
    """Names of the robot geoms in contact with the world (for inspection)."""
    m, d = plant.model, plant.data
    out = []
    for i in range(d.ncon):
        c = d.contact[i]
        for g, other in ((c.geom[0], c.geom[1]), (c.geom[1], c.geom[0])):
            if plant.fall_detector.is_robot_geom(int(g)) and not plant.fall_detector.is_robot_geom(
                int(other)
            ):
                out.append(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, int(g)) or str(int(g)))
    return out
