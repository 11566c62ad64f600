"""MuJoCo plant of the HOAP-3: the simulated robot a controller drives.

The model is compiled from ``models/hoap3.urdf`` with ``mujoco.MjSpec`` (no
second copy of the kinematics), then edited:

* a free joint on WAIST and 1 kHz physics (``implicitfast`` integrator);
* token masses (:data:`TOKEN_MASS`) on the three moving links that carry no
  mass in the URDF (H_TILT, R_WR, L_WR). Each is taken from the neighbouring
  link (H_ROLL, R_EB, L_EB) and placed on the joint axis, with the donor's
  centre of mass and inertia corrected, so total mass, whole-body CoM and
  whole-body inertia at q = 0 stay those of the URDF;
* a position servo on each of the 26 joints, torque-limited to the joint's
  URDF effort (the motor's peak torque), with joint damping and a reflected
  rotor inertia (armature), see :data:`SERVO_GAINS`;
* under each sole, four small spheres at the FSR positions of the HOAP-3 foot,
  each with a ``touch`` sensor: the 8 FSR readings are their normal forces.
  The spheres' lowest points lie on the sole plane, so at q = 0 the waist
  stands 0.305 m above the ground. The sole plate is raised by
  :data:`SOLE_CLEARANCE` so that only the spheres touch a flat floor;
* the robot collides with the world and never with itself.

Readings (contacts, touch sensors, body poses) come from the same MuJoCo
forward pass, made at the start of the last :meth:`Hoap3Plant.step`; joint
positions and velocities are those after the step. Call
:meth:`Hoap3Plant.forward` to bring everything to the current state.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import mujoco
import numpy as np

from .fall import FallDetector, FallEvent, tilt_of
from .foot_events import FootEdgeMonitor
from .hoap3 import REST_POSTURE
from .scenes import ROBOT_CONAFFINITY, ROBOT_CONTYPE, FlatScene, Scene

if TYPE_CHECKING:
    from typing_extensions import Self

Foot = Literal["left", "right"]

DT = 0.001
"""Physics time step [s] (1 kHz, the HOAP-3 control period)."""

FSR_POSITIONS = np.array(
    [
        # left sole, ch0..ch3: right front, left front, right back, left back
        [[0.0555, -0.0185], [0.0555, 0.0285], [-0.0275, -0.0185], [-0.0275, 0.0285]],
        # right sole, ch0..ch3
        [[0.0555, -0.0285], [0.0555, 0.0185], [-0.0275, -0.0285], [-0.0275, 0.0185]],
    ]
)
"""FSR positions (x forward, y left) [m] in L_SOLE_ANKLE / R_SOLE_ANKLE, shape (2, 4, 2).

Row 0 is the left sole, row 1 the right sole; channels 0..3 are Fujitsu's
right front, left front, right back, left back.
"""

PLATE_GEOMS = ("L_SOLE_geom", "R_SOLE_geom")
"""Sole plate geoms (left, right): allowed to touch the ground, counted as foot-edge events."""
SOLE_BODIES = ("L_SOLE_ANKLE", "R_SOLE_ANKLE")
"""Sole frames (ankle axis projected on the sole), same row order as the FSRs."""

FSR_RADIUS = 0.005
"""Radius of each FSR contact sphere [m]."""
FSR_SOLREF = (0.005, 1.0)
"""Contact time constant and damping ratio of the FSR spheres."""
FSR_FRICTION = (1.0, 0.005, 0.0001)
"""Sliding, torsional, rolling friction of the FSR spheres."""
SOLE_CLEARANCE = 0.002
"""Height of the sole plate's bottom above the sole plane in the simulation [m]."""
TOKEN_MASS = 0.005
"""Mass moved onto each massless moving link [kg]."""
TOKEN_INERTIA = 2.0e-6
"""Principal inertia of each token mass [kg m^2]."""


@dataclass(frozen=True)
class ServoGains:
    """Joint servo and drive parameters.

    Attributes:
        kp: position gain [N m / rad].
        kv: velocity gain of the servo [N m s / rad].
        damping: passive joint damping (gear friction) [N m s / rad].
        armature: reflected rotor inertia [kg m^2].
    """

    kp: float
    kv: float
    damping: float
    armature: float


SERVO_GAINS: dict[str, ServoGains] = {
    # DC motors of the legs and the waist (TYPE-2 and TYPE-3, 3 and 4.5 N m peak);
    # stiff like HOAP-3's geared servos, so a landing foot tracks its command (150 fell at 3.9 s).
    "leg": ServoGains(kp=500.0, kv=10.0, damping=0.05, armature=0.003),
    # DC motors of the four arm joints (TYPE-2, 3 N m peak).
    "arm": ServoGains(kp=40.0, kv=0.4, damping=0.02, armature=0.002),
    # RC servos of the neck (1.12 N m peak).
    "neck": ServoGains(kp=5.0, kv=0.05, damping=0.005, armature=0.0005),
    # RC servos of the hand torsion (0.36 N m peak).
    "wrist": ServoGains(kp=1.0, kv=0.01, damping=0.002, armature=0.0002),
}
"""Servo parameters by joint group (see :func:`joint_group`).

The HOAP-3 position loop runs on each joint board at 1 kHz; its gains are in
board units and no gear ratio or rotor inertia is published, so these values
are chosen for the simulation: stiff enough that, standing open-loop in the
rest posture, gravity sags no joint by more than 0.6 degree (legs under 0.5),
damped for the links they move, and torque-limited to the URDF effort (the
motor's peak torque).
"""


def joint_group(name: str) -> str:
    """Servo group of a HOAP-3 joint: ``leg``, ``arm``, ``neck`` or ``wrist``."""
    if name.startswith(("CHEST_H_PAN", "H_PAN_", "H_TILT_")):
        return "neck"
    if "_WR_" in name:
        return "wrist"
    arm = ("CHEST_R_", "CHEST_L_", "R_SFE", "L_SFE", "R_SAA", "L_SAA", "R_SHR", "L_SHR")
    if name.startswith(arm):
        return "arm"
    return "leg"


def fsr_zmp(forces: np.ndarray, positions: np.ndarray) -> np.ndarray | None:
    """Centre of pressure of one sole from its FSR readings.

    Args:
        forces: (4,) normal forces [N].
        positions: (4, 2) sensor positions [m].

    Returns:
        (2,) force-weighted mean of the positions, or ``None`` with no load.
    """
    total = float(np.sum(forces))
    if total <= 1e-9:
        return None
    return (forces @ positions) / total


def _skew_inertia(d: np.ndarray) -> np.ndarray:
    """Inertia of a unit point mass at ``d`` about the origin: |d|^2 E - d d^T."""
    return float(d @ d) * np.eye(3) - np.outer(d, d)


def _full_inertia(v: np.ndarray) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = v
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _move_token_mass(spec: mujoco.MjSpec, donor: str, receiver: str) -> None:
    """Move :data:`TOKEN_MASS` from ``donor`` to the origin of ``receiver``.

    The two bodies are parent and child, with parallel frames (true of every
    link of the HOAP-3 URDF). The donor's CoM and inertia are corrected so the
    pair has the same mass, CoM and inertia about that CoM as before.
    """
    d, r = spec.body(donor), spec.body(receiver)
    if r.parent.name == donor:
        p = np.array(r.pos, dtype=float)
    elif d.parent.name == receiver:
        p = -np.array(d.pos, dtype=float)
    else:
        raise ValueError(f"{donor} and {receiver} are not parent and child")
    mass, c = float(d.mass), np.array(d.ipos, dtype=float)
    inertia = _full_inertia(np.array(d.fullinertia, dtype=float))
    m, it = TOKEN_MASS, TOKEN_INERTIA * np.eye(3)
    m2 = mass - m
    c2 = (mass * c - m * p) / m2
    i2 = inertia - m2 * _skew_inertia(c2 - c) - m * _skew_inertia(p - c) - it
    if np.min(np.linalg.eigvalsh(i2)) <= 0.0:
        raise ValueError(f"token mass leaves {donor} without a valid inertia")
    d.mass, d.ipos = m2, c2
    d.fullinertia = [i2[0, 0], i2[1, 1], i2[2, 2], i2[0, 1], i2[0, 2], i2[1, 2]]
    r.explicitinertial = True
    r.mass, r.ipos = m, (0.0, 0.0, 0.0)
    r.fullinertia = [math.nan, 0.0, 0.0, 0.0, 0.0, 0.0]
    r.inertia = (TOKEN_INERTIA,) * 3


def build_spec(
    urdf_path: str | Path,
    scene: Scene,
    servo_gains: Mapping[str, ServoGains] | None = None,
) -> mujoco.MjSpec:
    """Load the URDF into an ``MjSpec`` and turn it into the simulated robot.

    Args:
        urdf_path: path of ``hoap3.urdf``.
        scene: scene whose :meth:`Scene.build` adds the surroundings.
        servo_gains: per-joint overrides of :data:`SERVO_GAINS`, by joint name.
    """
    spec = mujoco.MjSpec.from_file(str(urdf_path))
    spec.modelname = "hoap3"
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

    for donor, receiver in (("H_ROLL", "H_TILT"), ("R_EB", "R_WR"), ("L_EB", "L_WR")):
        _move_token_mass(spec, donor, receiver)

    waist = spec.body("WAIST")
    waist.add_freejoint(name="root")

    for geom in spec.geoms:
        geom.contype = ROBOT_CONTYPE
        geom.conaffinity = ROBOT_CONAFFINITY
        geom.rgba = (0.72, 0.74, 0.78, 1.0)
        geom.group = 1
    for side in ("R", "L"):
        sole = spec.geom(f"{side}_SOLE_geom")
        if sole is None:
            raise ValueError(f"URDF has no collision geom named {side}_SOLE_geom")
        top = float(sole.pos[2] + sole.size[2])
        bottom = float(sole.pos[2] - sole.size[2]) + SOLE_CLEARANCE
        sole.size = (sole.size[0], sole.size[1], 0.5 * (top - bottom))
        sole.pos = (sole.pos[0], sole.pos[1], 0.5 * (top + bottom))
        sole.rgba = (0.25, 0.27, 0.3, 1.0)

    for row, body_name in enumerate(SOLE_BODIES):
        body = spec.body(body_name)
        if body is None:
            raise ValueError(f"URDF has no frame {body_name}")
        prefix = "L" if row == 0 else "R"
        for ch, (x, y) in enumerate(FSR_POSITIONS[row]):
            name = f"{prefix}_fsr{ch}"
            pos = (float(x), float(y), FSR_RADIUS)
            body.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=(FSR_RADIUS, 0.0, 0.0),
                pos=pos,
                contype=ROBOT_CONTYPE,
                conaffinity=ROBOT_CONAFFINITY,
                condim=3,
                friction=FSR_FRICTION,
                solref=FSR_SOLREF,
                rgba=(0.9, 0.3, 0.2, 1.0),
                group=1,
            )
            body.add_site(
                name=f"{name}_site",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=(1.6 * FSR_RADIUS, 0.0, 0.0),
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
        gains = overrides.get(joint.name, SERVO_GAINS[joint_group(joint.name)])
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
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = joint.range

    scene.build(spec)
    return spec


class Hoap3Plant:
    """The simulated HOAP-3 with position-servoed joints, FSRs and fall detection.

    Args:
        urdf_path: path of ``models/hoap3.urdf``.
        scene: the surroundings (default: :class:`FlatScene`).
        q0: initial joint positions in the caller's order (default: the
            rest posture, :data:`REST_POSTURE`; q = 0 is outside the URDF's
            knee limit, which starts at 5 degrees). The robot is placed so that its
            lowest sole sphere touches the scene's ground; the servos start
            commanded to ``q0``.
        joint_names: the caller's joint order (URDF joint names, all or a
            subset). Default: the model's own order, see
            :attr:`model_joint_names`.
        servo_gains: per-joint overrides of :data:`SERVO_GAINS`.
        fall_detector: keyword arguments of :class:`FallDetector`
            (``min_waist_height``, ``max_trunk_tilt``).
    """

    def __init__(
        self,
        urdf_path: str | Path,
        scene: Scene | None = None,
        q0: np.ndarray | None = None,
        joint_names: list[str] | None = None,
        *,
        servo_gains: Mapping[str, ServoGains] | None = None,
        fall_detector: Mapping[str, float] | None = None,
    ) -> None:
        self.scene: Scene = scene if scene is not None else FlatScene()
        self.spec = build_spec(urdf_path, self.scene, servo_gains)
        self.model: mujoco.MjModel = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.scene.bind(self.model)

        m = self.model
        hinges = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        self._model_joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in hinges]
        self._qadr_all = np.array([m.jnt_qposadr[j] for j in hinges])
        self._vadr_all = np.array([m.jnt_dofadr[j] for j in hinges])
        act_of_joint = {int(m.actuator_trnid[a, 0]): a for a in range(m.nu)}
        self._act_all = np.array([act_of_joint[j] for j in hinges])
        self._root_qadr = int(
            m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "root")]
        )
        self._waist = self._body_id("WAIST")
        self._soles = [self._body_id(n) for n in SOLE_BODIES]
        self._fsr_geoms = [[self._geom_id(f"{p}_fsr{ch}") for ch in range(4)] for p in ("L", "R")]
        self._fsr_adr = np.array(
            [
                [
                    m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, f"{p}_fsr{ch}")]
                    for ch in range(4)
                ]
                for p in ("L", "R")
            ]
        )
        self._foot_geoms = [self._subtree_geoms(self._body_id(n)) for n in ("L_AAA", "R_AAA")]
        # A foot on its plate or on an edge is an event (wbc.foot_events), not a fall.
        self.fall_detector = FallDetector(
            m,
            allowed_geoms=[*(f"{p}_fsr{ch}" for p in ("L", "R") for ch in range(4)), *PLATE_GEOMS],
            ground_height=self.scene.ground_height,
            **dict(fall_detector or {}),
        )
        self.foot_events = FootEdgeMonitor(
            m, PLATE_GEOMS, FSR_POSITIONS, self.fall_detector.is_robot_geom, DT
        )
        self._fall: FallEvent | None = None
        self._force6 = np.zeros(6)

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

    def rest_posture(self) -> np.ndarray:
        """The HOAP-3 rest posture in the caller's joint order [rad]."""
        return np.array([REST_POSTURE[n] for n in self._names])

    # ----------------------------------------------------------------- state

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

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
        if q_cmd.shape != (len(self._names),):
            raise ValueError(f"q_cmd must have shape ({len(self._names)},), not {q_cmd.shape}")
        if not np.all(np.isfinite(q_cmd)):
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
        d.qpos[self._qadr_all] = [REST_POSTURE[n] for n in self._model_joints]
        if q0 is not None:
            q0 = np.asarray(q0, dtype=float)
            if q0.shape != (len(self._names),):
                raise ValueError(f"q0 must have shape ({len(self._names)},), not {q0.shape}")
            d.qpos[self._qadr] = q0
        r = self._root_qadr
        d.qpos[r : r + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
        mujoco.mj_kinematics(m, d)
        spheres = [g for row in self._fsr_geoms for g in row]
        lowest = min(float(d.geom_xpos[g, 2]) - FSR_RADIUS for g in spheres)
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
        return self.data.sensordata[self._fsr_adr].copy()

    def fsr_zmp(self, foot: Foot) -> np.ndarray | None:
        """Centre of pressure of one sole from its FSRs, in its sole frame (x, y) [m]."""
        row = _foot_row(foot)
        return fsr_zmp(self.fsr_forces()[row], FSR_POSITIONS[row])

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

    def _body_id(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if i < 0:
            raise ValueError(f"no body named {name!r}")
        return i

    def _geom_id(self, name: str) -> int:
        i = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, name)
        if i < 0:
            raise ValueError(f"no geom named {name!r}")
        return i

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


def _foot_row(foot: Foot) -> int:
    if foot == "left":
        return 0
    if foot == "right":
        return 1
    raise ValueError(f"foot must be 'left' or 'right', not {foot!r}")


class Recorder:
    """Offscreen video of a plant: renders every ``1 / fps`` s of simulated time.

    Call :meth:`capture` after each :meth:`Hoap3Plant.step`; it renders only
    when a frame is due. :meth:`close` writes the file: MP4 through
    imageio-ffmpeg, or a GIF next to it when no MP4 writer is available.
    Rendering needs an OpenGL backend without a display: set
    ``MUJOCO_GL=egl`` (or ``osmesa``) before importing mujoco.

    Args:
        plant: the plant to film.
        path: output file (``.mp4``).
        fps: frames per second of simulated time.
        width: image width [px].
        height: image height [px].
        track: body the camera follows (``None``: fixed free camera).
        distance: camera distance [m].
        azimuth: camera azimuth [deg].
        elevation: camera elevation [deg].
    """

    def __init__(
        self,
        plant: Hoap3Plant,
        path: str | Path,
        fps: float = 30.0,
        width: int = 640,
        height: int = 480,
        track: str | None = "WAIST",
        distance: float = 1.1,
        azimuth: float = 150.0,
        elevation: float = -15.0,
    ) -> None:
        self.plant = plant
        self.path = Path(path)
        self.fps = fps
        self.frames: list[np.ndarray] = []
        self._renderer = mujoco.Renderer(plant.model, height=height, width=width)
        self._camera = mujoco.MjvCamera()
        mujoco.mjv_defaultFreeCamera(plant.model, self._camera)
        self._camera.distance = distance
        self._camera.azimuth = azimuth
        self._camera.elevation = elevation
        if track is not None:
            self._camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            self._camera.trackbodyid = plant._body_id(track)
        self._camera.lookat[:] = plant.frame_pose("WAIST")[0]
        self._next = plant.time

    def capture(self) -> None:
        """Render a frame if one is due at the plant's current time."""
        if self.plant.time + 0.5 * DT < self._next:
            return
        self._renderer.update_scene(self.plant.data, camera=self._camera)
        self.frames.append(self._renderer.render().copy())
        self._next += 1.0 / self.fps

    def close(self) -> Path:
        """Write the video and free the renderer; returns the file written."""
        import imageio.v2 as imageio

        self._renderer.close()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            imageio.mimwrite(self.path, self.frames, fps=self.fps, macro_block_size=1)
            return self.path
        except (ImportError, ValueError, RuntimeError, OSError):
            gif = self.path.with_suffix(".gif")
            imageio.mimwrite(gif, self.frames, duration=1.0 / self.fps, loop=0)
            return gif

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def render_video(
    plant: Hoap3Plant,
    path: str | Path,
    duration: float,
    controller: object | None = None,
    fps: float = 30.0,
    stop_on_fall: bool = True,
    **recorder_args: object,
) -> tuple[Path, FallEvent | None]:
    """Run the plant for ``duration`` seconds and film it.

    Args:
        plant: the plant, already reset.
        path: output ``.mp4`` path.
        duration: simulated time [s].
        controller: optional callable ``controller(plant)`` called before each
            step (it reads the plant and calls :meth:`Hoap3Plant.set_command`).
        fps: frames per second.
        stop_on_fall: stop at the first fall.
        recorder_args: further :class:`Recorder` arguments.

    Returns:
        The file written and the fall, if any.
    """
    rec = Recorder(plant, path, fps=fps, **recorder_args)  # type: ignore[arg-type]
    fall = None
    n = round(duration / DT)
    for _ in range(n):
        if callable(controller):
            controller(plant)
        plant.step()
        rec.capture()
        fall = plant.check_fall()
        if fall is not None and stop_on_fall:
            break
    return rec.close(), fall


def geoms_touching_world(plant: Hoap3Plant) -> Iterable[str]:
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
