"""Robot descriptions: one ``models/<robot>.robot.toml`` per robot (no heavy imports).

A description names the robot's URDF (a file beside it, or a file inside an
installed Python package) and its controller configuration, and holds what
the code would otherwise write per robot: the rest and start postures, the
servo groups and gains of the simulated plant, the force-sensor spheres, the
fall thresholds and the default walking pattern of the walking runs. The
force-sensor layout, the sole size and the frames are read from the
controller configuration (``[frames]``, ``[feet]``), the one place they are
written.

>>> import wbc.robot
>>> hoap3 = wbc.robot.load("hoap3")
>>> hoap3.urdf.name, len(hoap3.rest), hoap3.sim.root
('hoap3.urdf', 26, 'WAIST')
>>> hoap3.frames.right_foot, hoap3.feet.left_fsr.shape
('R_FOOT', (4, 2))

The rest posture is the configuration's comfort posture (``[joints.comfort]``)
completed by ``[postures.rest]``; the start posture is the rest posture
changed by ``[postures.start]``.
"""

from __future__ import annotations

import difflib
import fnmatch
import inspect
import math
import re
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python < 3.11
    import tomli as tomllib

__all__ = [
    "ContactSpheres",
    "Feet",
    "Frames",
    "Robot",
    "RobotError",
    "ServoGains",
    "ServoGroup",
    "SimDescription",
    "load",
    "names",
    "path_of",
]

SUFFIX = ".robot.toml"
"""File name ending of a robot description."""

POSTURE_TOLERANCE = 1e-6
"""How far past a joint's limit a posture value may lie [rad or m] (a limit written
with six digits, 1.570796, and the value with more, 1.5707963), as
``wbc_core::robot::POSTURE_TOLERANCE``."""


class RobotError(ValueError):
    """A robot description that cannot be used; ``str()`` is one line naming the file,
    the line and the field (``robot PATH:LINE: field `KEY`: ...``; the line where
    the file can be read and sets the field or its table)."""

    def __init__(self, message: str) -> None:
        super().__init__(_at_line(message))


_LOCATED = re.compile(r"^(?P<kind>robot|config) (?P<path>.+?): field `(?P<field>[^`]+)`: ")


def _at_line(message: str) -> str:
    """``message`` with the line of its field after its file's path, when found."""
    from .sim.inputs import toml_field_line

    m = _LOCATED.match(message)
    if m is None:
        return message
    try:
        text = Path(m["path"]).read_text()
    except (OSError, UnicodeDecodeError):
        return message
    line = toml_field_line(text, m["field"], indexed=True)
    if line is None:
        return message
    return f"{m['kind']} {m['path']}:{line}: {message[m.end('path') + 2 :]}"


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


@dataclass(frozen=True)
class ServoGroup:
    """Joints that share servo gains, by name patterns (``fnmatch``)."""

    name: str
    joints: tuple[str, ...]
    gains: ServoGains


@dataclass(frozen=True)
class ContactSpheres:
    """The force-sensor spheres under the soles.

    Attributes:
        radius: sphere radius [m]; the lowest point of each is on the sole plane.
        solref: contact time constant [s] and damping ratio.
        friction: sliding, torsional and rolling friction.
    """

    radius: float = 0.005
    solref: tuple[float, float] = (0.005, 1.0)
    friction: tuple[float, float, float] = (1.0, 0.005, 0.0001)


@dataclass(frozen=True)
class Frames:
    """The controller configuration's ``[frames]``: names of model frames."""

    right_foot: str
    left_foot: str
    right_sensors: str
    left_sensors: str
    body: str
    extra: tuple[Mapping[str, Any], ...] = ()


@dataclass(frozen=True)
class Feet:
    """The controller configuration's ``[feet]``: the soles and the force sensors.

    Attributes:
        sole_length: sole rectangle, x extent [m].
        sole_width: sole rectangle, y extent [m].
        left_fsr: (4, 2) sensor positions in the left sensor frame [m].
        right_fsr: (4, 2) sensor positions in the right sensor frame [m].
        zmp_min_force: load from which the robot's own ZMP measurement counts a
            foot [N] (``feet.zmp_min_force``; 10 when absent, as in the core).
    """

    sole_length: float
    sole_width: float
    left_fsr: np.ndarray
    right_fsr: np.ndarray
    zmp_min_force: float = 10.0

    @property
    def fsr(self) -> np.ndarray:
        """(2, 4, 2) sensor positions, row 0 the left sole, row 1 the right."""
        return np.stack([self.left_fsr, self.right_fsr])


@dataclass(frozen=True)
class SimDescription:
    """The ``[sim]`` table: what the MuJoCo plant needs beyond the URDF.

    Attributes:
        root: body of the floating base (free joint, fall detector, camera).
        min_waist_height: fall when the root is lower than this above the ground [m].
        max_trunk_tilt: fall when the root's z axis tilts more than this [rad].
        servos: servo groups, first match wins.
        contact: the force-sensor spheres.
        sole_plates: collision geoms of the soles (left, right), raised by
            ``plate_clearance``; their contact is a foot-edge event.
        plate_clearance: height of the plates above the sole plane [m].
        drop_collisions_of: bodies whose URDF collision geoms are removed (the
            force-sensor spheres are then the foot's contact).
        token_masses: (donor, receiver) links: the receiver, massless in the
            URDF, takes ``token_mass`` from the donor.
        token_mass: mass moved to each receiver [kg].
        token_inertia: principal inertia of each token mass [kg m^2].
        walk: keyword arguments of ``Controller.set_reference_walk``: the walk
            parameters a scenario leaves out (:mod:`wbc.scenario`).
    """

    root: str
    min_waist_height: float
    max_trunk_tilt: float
    servos: tuple[ServoGroup, ...]
    contact: ContactSpheres = field(default_factory=ContactSpheres)
    sole_plates: tuple[str, ...] = ()
    plate_clearance: float = 0.0
    drop_collisions_of: tuple[str, ...] = ()
    token_masses: tuple[tuple[str, str], ...] = ()
    token_mass: float = 0.0
    token_inertia: float = 0.0
    walk: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Robot:
    """A loaded robot description.

    Attributes:
        name: the robot's name.
        path: the description file.
        urdf: the URDF file (resolved).
        config: the controller configuration file.
        rest: rest posture by joint name [rad].
        start: start posture of the runs by joint name [rad].
        frames: the configuration's frames.
        feet: the configuration's soles and sensors.
        sim: the simulated plant's data.
    """

    name: str
    path: Path
    urdf: Path
    config: Path
    rest: Mapping[str, float]
    start: Mapping[str, float]
    frames: Frames
    feet: Feet
    sim: SimDescription
    rest_over: Mapping[str, float] = field(default_factory=dict, repr=False)
    start_over: Mapping[str, float] = field(default_factory=dict, repr=False)

    def servo_gains(self, joint: str) -> ServoGains:
        """The gains of the first servo group whose patterns match ``joint``.

        Raises:
            RobotError: no group matches.
        """
        for group in self.sim.servos:
            if any(fnmatch.fnmatchcase(joint, p) for p in group.joints):
                return group.gains
        raise RobotError(f"robot {self.path}: field `sim.servos`: no group matches joint {joint!r}")

    def posture(self, names: Sequence[str], which: str = "start") -> np.ndarray:
        """The ``"rest"`` or ``"start"`` posture in the order ``names`` (0 for unnamed joints)."""
        table = {"rest": self.rest, "start": self.start}[which]
        return np.array([float(table.get(n, 0.0)) for n in names])

    def with_files(self, urdf: str | Path | None = None, config: str | Path | None = None) -> Robot:
        """This robot with another URDF or controller configuration (for tests and sweeps)."""
        robot = self
        if urdf is not None:
            robot = replace(robot, urdf=Path(urdf))
        if config is not None:
            robot = _with_config(robot, Path(config))
        return robot

    def model(self) -> Any:
        """The controller's model: the URDF with the configuration's extra frames."""
        import wbc

        return wbc.Model.from_urdf(str(self.urdf)).with_frames(self.controller_config())

    def check(self, model: Any) -> None:
        """Check the description's names against ``model`` (a ``wbc.Model`` with the
        configuration's frames): bodies of ``[sim]``, posture joints, servo groups.

        Raises:
            RobotError: naming the file and the field.
        """
        frames, joints = set(model.frame_names), set(model.joint_names)
        where = f"robot {self.path}: field"
        named = [("sim.root", self.sim.root)]
        named += [("sim.drop_collisions_of", b) for b in self.sim.drop_collisions_of]
        named += [("sim.token_masses", b) for pair in self.sim.token_masses for b in pair]
        for key, body in named:
            if body not in frames:
                raise RobotError(f"{where} `{key}`: the model has no link {body!r}")
        bounds = dict(zip(model.joint_names, zip(model.lower_limits, model.upper_limits)))
        for key, table in (("postures.rest", self.rest_over), ("postures.start", self.start_over)):
            for joint, value in table.items():
                if joint not in joints:
                    raise RobotError(f"{where} `{key}.{joint}`: the model has no such joint")
                # A value in degrees, or of another joint, would otherwise run.
                lo, hi = bounds[joint]
                if not lo - POSTURE_TOLERANCE <= value <= hi + POSTURE_TOLERANCE:
                    raise RobotError(
                        f"{where} `{key}.{joint}`: {value:.10g} is outside the joint's limits "
                        f"[{lo:.10g}, {hi:.10g}] (rad, or m for a prismatic joint)"
                    )
        for joint in model.joint_names:
            self.servo_gains(joint)
        self._check_urdf(where)
        if self.sim.walk:
            self._check_walk(model, where)
        # The plant resolves package:// mesh paths from the URDF's folders; one that
        # cannot be resolved would otherwise fail the run, not the description.
        for name in sorted(set(PACKAGE_URI.findall(self.urdf.read_text()))):
            try:
                package_folder(self.urdf, name)
            except ValueError as e:
                raise RobotError(
                    f"{where} `urdf`: {e} (a copied URDF: make its mesh paths absolute "
                    f"or relative to it)"
                ) from None

    def _check_urdf(self, where: str) -> None:
        """``[sim]``'s sole plates and token masses against the URDF, which the MuJoCo
        plant edits, so that the file is refused, not the plant."""
        facts = _UrdfFacts.read(self.urdf)
        if facts is None:
            return
        for name in self.sim.sole_plates:
            if name not in facts.collisions:
                near = difflib.get_close_matches(name, sorted(facts.collisions), 1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise RobotError(
                    f"{where} `sim.sole_plates`: the URDF {self.urdf} has no collision geom "
                    f"named {name!r}{hint}"
                )
        for donor, receiver in self.sim.token_masses:
            if donor not in facts.inertials:
                continue  # a frame of the configuration's, massless
            if (donor, receiver) in facts.origins:
                offset = facts.origins[(donor, receiver)]
            elif (receiver, donor) in facts.origins:
                offset = -facts.origins[(receiver, donor)]
            else:
                raise RobotError(
                    f"{where} `sim.token_masses`: {donor!r} and {receiver!r} are not parent "
                    f"and child in the URDF {self.urdf}"
                )
            total, com, inertia = facts.inertials[donor]
            try:
                token_mass_split(
                    donor, total, com, inertia, offset, self.sim.token_mass, self.sim.token_inertia
                )
            except ValueError as e:
                key = "sim.token_inertia" if "inertia must" in str(e) else "sim.token_mass"
                raise RobotError(f"{where} `{key}`: {e}") from None

    def _check_walk(self, model: Any, where: str) -> None:
        """``[sim.walk]`` against the walk's own rules (the controller's, so that the
        file is refused, not the run)."""
        import wbc

        ctrl = wbc.Controller(model, self.controller_config())
        try:
            ctrl.set_reference_walk(**self.sim.walk)
        except TypeError as e:
            params = inspect.signature(ctrl.set_reference_walk).parameters
            known = [k for k in params if k != "from_stance"]
            unknown = sorted(set(self.sim.walk) - set(known))
            if not unknown:  # a known key of the wrong kind (com_offset = 1.0)
                raise RobotError(f"{where} `sim.walk`: {' '.join(str(e).split())}") from None
            raise RobotError(
                f"{where} `sim.walk.{unknown[0]}`: unknown key (known: {', '.join(known)})"
            ) from None
        except wbc.ConfigError as e:
            m = re.match(r"config field 'reference\.([^']+)': (.*)", str(e))
            key, reason = (m[1], m[2]) if m else ("", str(e))
            raise RobotError(f"{where} `sim.walk.{key}`: {reason}") from None

    def controller_config(self) -> Any:
        """The controller configuration (``wbc.ControllerConfig``)."""
        import wbc

        return wbc.ControllerConfig.from_toml(str(self.config))


def token_mass_split(
    donor: str,
    total: float,
    com: np.ndarray,
    inertia: np.ndarray,
    offset: np.ndarray,
    mass: float,
    token_inertia: float,
) -> tuple[float, np.ndarray, np.ndarray]:
    """The donor link's mass, CoM and inertia (about that CoM, 3 x 3) after it gives
    ``mass`` [kg] with ``token_inertia`` [kg m^2] to a point at ``offset`` (the
    receiver's origin in the donor's frame), so that the pair keeps the donor's
    mass, CoM and inertia; ``total``, ``com`` and ``inertia`` are the donor's.

    Raises:
        ValueError: the token mass is not positive and below the donor's mass, or
            leaves the donor without a positive-definite inertia.
    """
    if not 0.0 < mass < total:
        raise ValueError(
            f"{mass:g} kg must be above 0 and below the mass of the donor {donor!r} ({total:g} kg)"
        )
    if not token_inertia > 0.0:
        raise ValueError(f"the token inertia must be above 0, got {token_inertia:g} kg m^2")
    rest = total - mass
    com2 = (total * com - mass * offset) / rest
    i2 = (
        inertia
        - rest * _point_inertia(com2 - com)
        - mass * _point_inertia(offset - com)
        - token_inertia * np.eye(3)
    )
    if np.min(np.linalg.eigvalsh(i2)) <= 0.0:
        raise ValueError(
            f"{mass:g} kg with {token_inertia:g} kg m^2 leaves the donor {donor!r} "
            f"without a valid inertia"
        )
    return rest, com2, i2


def _point_inertia(d: np.ndarray) -> np.ndarray:
    """Inertia of a unit point mass at ``d`` about the origin: |d|^2 E - d d^T."""
    return float(d @ d) * np.eye(3) - np.outer(d, d)


def quaternion_of_rpy(rpy: Sequence[float]) -> tuple[float, float, float, float]:
    """(w, x, y, z) of URDF's roll-pitch-yaw (about fixed x, then y, then z)."""
    r, p, y = (0.5 * float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def _rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """The rotation matrix of URDF's roll-pitch-yaw, from its quaternion."""
    w, x, y, z = quaternion_of_rpy(rpy)
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )


@dataclass(frozen=True)
class _UrdfFacts:
    """What the plant takes from a URDF besides the model: collision geom names,
    each link's inertial (mass, CoM, inertia about the CoM in the link frame) and
    each joint's (parent, child) origin."""

    collisions: frozenset[str]
    inertials: Mapping[str, tuple[float, np.ndarray, np.ndarray]]
    origins: Mapping[tuple[str, str], np.ndarray]

    @staticmethod
    def read(urdf: Path) -> _UrdfFacts | None:
        """The facts of ``urdf``; ``None`` when it cannot be read (its model
        reports that)."""
        import xml.etree.ElementTree as ET

        def floats(text: str | None, n: int) -> np.ndarray:
            values = [float(x) for x in (text or "").split()] or [0.0] * n
            return np.array(values[:n] + [0.0] * (n - len(values)))

        try:
            root = ET.fromstring(urdf.read_text())
        except (OSError, UnicodeDecodeError, ET.ParseError):
            return None
        collisions = frozenset(c.get("name", "") for c in root.iter("collision") if c.get("name"))
        inertials: dict[str, tuple[float, np.ndarray, np.ndarray]] = {}
        origins: dict[tuple[str, str], np.ndarray] = {}
        try:
            for link in root.iter("link"):
                inertial = link.find("inertial")
                if inertial is None:
                    continue
                mass = inertial.find("mass")
                origin = inertial.find("origin")
                tensor = inertial.find("inertia")
                com = floats(origin.get("xyz") if origin is not None else None, 3)
                rpy = floats(origin.get("rpy") if origin is not None else None, 3)
                k = {
                    key: float(tensor.get(key, "0")) if tensor is not None else 0.0
                    for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
                }
                full = np.array(
                    [
                        [k["ixx"], k["ixy"], k["ixz"]],
                        [k["ixy"], k["iyy"], k["iyz"]],
                        [k["ixz"], k["iyz"], k["izz"]],
                    ]
                )
                rot = _rpy_matrix(rpy)
                total = float(mass.get("value", "0")) if mass is not None else 0.0
                inertials[link.get("name", "")] = (total, com, rot @ full @ rot.T)
            for joint in root.iter("joint"):
                parent, child = joint.find("parent"), joint.find("child")
                if parent is None or child is None:
                    continue
                origin = joint.find("origin")
                xyz = floats(origin.get("xyz") if origin is not None else None, 3)
                origins[(parent.get("link", ""), child.get("link", ""))] = xyz
        except ValueError:
            return None
        return _UrdfFacts(collisions, inertials, origins)


PACKAGE_URI = re.compile(r"package://([^/\"']+)/")
"""A URDF's ``package://NAME/`` prefix; group 1 is ``NAME``."""


def package_folder(urdf_path: Path, name: str) -> Path:
    """The folder of ``package://NAME/`` for the URDF at ``urdf_path``: the folder
    ``NAME`` above it (the ROS layout of a package).

    Raises:
        ValueError: no folder of that name above the URDF.
    """
    for parent in urdf_path.resolve().parents:
        if parent.name == name:
            return parent
    raise ValueError(f"{urdf_path}: no folder {name!r} above it for package://{name}/")


def _models_dir() -> Path:
    from . import models

    return Path(str(models.path(f"hoap3{SUFFIX}").parent))


def names() -> list[str]:
    """Robots shipped with the package, by name (``hoap3``, ``g1``, ...)."""
    return sorted(p.name[: -len(SUFFIX)] for p in _models_dir().glob(f"*{SUFFIX}"))


def path_of(robot: str | Path) -> Path:
    """The description file of a shipped robot name, or ``robot`` itself if it is a path.

    Raises:
        RobotError: no such robot or file.
    """
    text = str(robot)
    if text.endswith(".toml") or "/" in text:
        p = Path(text)
        if not p.is_file():
            raise RobotError(f"robot {p}: no such file")
        return p
    p = _models_dir() / f"{text}{SUFFIX}"
    if not p.is_file():
        raise RobotError(f"unknown robot {text!r}; known: {', '.join(names())}")
    return p


def load(robot: str | Path = "hoap3") -> Robot:
    """Load a robot description by name (``"hoap3"``, ``"g1"``) or path.

    Raises:
        RobotError: the file, its URDF or its configuration is missing or bad; the
            message is one line naming the file and the field.
    """
    path = path_of(robot)
    try:
        doc = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as e:
        raise RobotError(f"robot {path}: cannot read: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise RobotError(f"robot {path}: {' '.join(str(e).split())}") from None
    r = _Reader(path, doc)
    name = r.string("name")
    config = path.parent / r.string("config")
    urdf = _urdf(r, path)
    postures = r.table("postures", {})
    for key in postures:
        if key not in ("rest", "start"):
            raise RobotError(f"robot {path}: field `postures.{key}`: unknown (rest, start)")
    rest_over = r.posture("postures.rest")
    start_over = r.posture("postures.start")
    sim = _sim(r)
    r.done(("name", "urdf", "config", "postures", "sim"))
    robot_ = Robot(
        name=name,
        path=path,
        urdf=urdf,
        config=config,
        rest={},
        start={},
        frames=Frames("", "", "", "", ""),
        feet=Feet(0.0, 0.0, np.zeros((4, 2)), np.zeros((4, 2))),
        sim=sim,
        rest_over=rest_over,
        start_over=start_over,
    )
    return _with_config(robot_, config)


def _with_config(robot: Robot, config: Path) -> Robot:
    """``robot`` with its frames, feet and postures read from ``config``."""
    if not config.is_file():
        raise RobotError(f"robot {robot.path}: field `config`: no such file {config}")
    try:
        doc = tomllib.loads(config.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise RobotError(f"config {config}: {' '.join(str(e).split())}") from None
    c = _Reader(config, doc, kind="config")
    fr = c.table("frames")
    frames = Frames(
        **{k: c.string(f"frames.{k}") for k in ("right_foot", "left_foot", "right_sensors")},
        left_sensors=c.string("frames.left_sensors"),
        body=c.string("frames.body"),
        extra=tuple(fr.get("extra", ())),
    )
    feet = Feet(
        sole_length=c.number("feet.sole_length"),
        sole_width=c.number("feet.sole_width"),
        left_fsr=c.matrix("feet.left_fsr", (4, 2)),
        right_fsr=c.matrix("feet.right_fsr", (4, 2)),
        zmp_min_force=c.number("feet.zmp_min_force", 10.0, minimum=0.0),
    )
    comfort = {str(k): float(v) for k, v in doc.get("joints", {}).get("comfort", {}).items()}
    rest = {**comfort, **robot.rest_over}
    start = {**rest, **robot.start_over}
    return replace(robot, config=config, frames=frames, feet=feet, rest=rest, start=start)


def _urdf(r: _Reader, path: Path) -> Path:
    value = r.doc.get("urdf")
    if isinstance(value, str):
        urdf = path.parent / value
    elif isinstance(value, dict):
        package = r.string("urdf.package")
        inner = r.string("urdf.path")
        urdf = package_file(package, inner, f"robot {path}: field `urdf`")
    else:
        raise RobotError(
            f"robot {path}: field `urdf`: a path, or {{ package = ..., path = ... }}, is required"
        )
    if not urdf.is_file():
        raise RobotError(f"robot {path}: field `urdf`: no such file {urdf}")
    return urdf


def package_file(package: str, inner: str, where: str) -> Path:
    """A data file of an installed Python distribution (``pip install <package>``): the
    one of its files whose path ends with ``inner`` (wheels such as
    ``example-robot-data`` ship their data under a prefix folder).

    Raises:
        RobotError: the distribution is not installed, or has no such file.
    """
    from importlib import metadata

    try:
        dist = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        raise RobotError(
            f"{where}: the Python package {package!r} is not installed (pip install {package})"
        ) from None
    tail = "/" + inner.strip("/")
    for f in dist.files or ():
        name = "/" + str(f).replace("\\", "/")
        if name.endswith(tail):
            return Path(str(dist.locate_file(f))).resolve()
    raise RobotError(f"{where}: the package {package!r} has no file {inner!r}")


def _sim(r: _Reader) -> SimDescription:
    servos = []
    raw = r.doc.get("sim", {}).get("servos", [])
    if not isinstance(raw, list) or not raw:
        raise RobotError(f"robot {r.path}: field `sim.servos`: at least one [[sim.servos]] group")
    for i, _ in enumerate(raw):
        key = f"sim.servos[{i}]"
        g = r.at(key, raw[i])
        servos.append(
            ServoGroup(
                name=g.string("name"),
                joints=tuple(g.strings("joints")),
                gains=ServoGains(
                    kp=g.number("kp", minimum=0.0),
                    kv=g.number("kv", minimum=0.0),
                    damping=g.number("damping", minimum=0.0),
                    armature=g.number("armature", minimum=0.0),
                ),
            )
        )
        g.done(("name", "joints", "kp", "kv", "damping", "armature"))
    s = r.at("sim", r.table("sim"))
    contact = s.at("contact", s.table("contact", {}))
    defaults = ContactSpheres()
    sphere = ContactSpheres(
        radius=contact.number("radius", defaults.radius, minimum=0.0, strict=True),
        solref=tuple(contact.numbers("solref", 2, defaults.solref)),  # type: ignore[arg-type]
        friction=tuple(contact.numbers("friction", 3, defaults.friction)),  # type: ignore[arg-type]
    )
    contact.done(("radius", "solref", "friction"))
    walk = s.table("walk", {})
    for k in walk:
        s.number(f"walk.{k}")
    tokens = s.doc.get("token_masses", [])
    if not all(isinstance(t, list) and len(t) == 2 for t in tokens):
        raise RobotError(f"robot {r.path}: field `sim.token_masses`: [donor, receiver] pairs")
    desc = SimDescription(
        root=s.string("root"),
        min_waist_height=s.number("min_waist_height", minimum=0.0),
        max_trunk_tilt=math.radians(s.number("max_trunk_tilt_deg", minimum=0.0, strict=True)),
        servos=tuple(servos),
        contact=sphere,
        sole_plates=tuple(s.strings("sole_plates", [])),
        plate_clearance=s.number("plate_clearance", 0.0, minimum=0.0),
        drop_collisions_of=tuple(s.strings("drop_collisions_of", [])),
        token_masses=tuple((str(a), str(b)) for a, b in tokens),
        token_mass=s.number("token_mass", 0.0, minimum=0.0),
        token_inertia=s.number("token_inertia", 0.0, minimum=0.0),
        walk={k: float(v) for k, v in walk.items()},
    )
    if len(desc.sole_plates) not in (0, 2):
        raise RobotError(f"robot {r.path}: field `sim.sole_plates`: two geoms, left and right")
    s.done(
        (
            "root",
            "min_waist_height",
            "max_trunk_tilt_deg",
            "servos",
            "contact",
            "sole_plates",
            "plate_clearance",
            "drop_collisions_of",
            "token_masses",
            "token_mass",
            "token_inertia",
            "walk",
        )
    )
    return desc


_MISSING = object()


class _Reader:
    """Typed access to a TOML table with one-line errors naming the file and the field."""

    def __init__(self, path: Path, doc: Any, prefix: str = "", kind: str = "robot") -> None:
        self.path = path
        self.doc = doc if isinstance(doc, dict) else {}
        self.prefix = prefix
        self.kind = kind
        if not isinstance(doc, dict):
            self._fail("", "must be a table")

    def _fail(self, key: str, message: str) -> None:
        field_ = ".".join(p for p in (self.prefix, key) if p)
        raise RobotError(f"{self.kind} {self.path}: field `{field_}`: {message}")

    def at(self, key: str, doc: Any) -> _Reader:
        full = ".".join(p for p in (self.prefix, key) if p)
        return _Reader(self.path, doc, full, self.kind)

    def _get(self, dotted: str, default: Any = _MISSING) -> Any:
        node: Any = self.doc
        for part in dotted.split("."):
            if not isinstance(node, dict) or part not in node:
                if default is _MISSING:
                    # A misspelling (one letter off or swapped), not a sibling:
                    # left_foot is not right_foot misspelt.
                    near = difflib.get_close_matches(
                        part, list(node) if isinstance(node, dict) else [], 1, cutoff=0.85
                    )
                    also = f" (the table has `{near[0]}`: misspelt?)" if near else ""
                    self._fail(dotted, f"is required{also}")
                return default
            node = node[part]
        return node

    def string(self, key: str) -> str:
        v = self._get(key)
        if not isinstance(v, str) or not v:
            self._fail(key, "must be a non-empty string")
        return str(v)

    def strings(self, key: str, default: Any = _MISSING) -> list[str]:
        v = self._get(key, default)
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            self._fail(key, "must be a list of strings")
        return [str(x) for x in v]

    def number(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        minimum: float | None = None,
        strict: bool = False,
    ) -> float:
        v = self._get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self._fail(key, "must be a finite number")
        x = float(v)
        if minimum is not None and (x < minimum or (strict and x == minimum)):
            self._fail(key, f"must be {'>' if strict else '>='} {minimum:g}")
        return x

    def numbers(self, key: str, n: int, default: Any = _MISSING) -> list[float]:
        v = self._get(key, default)
        v = list(v) if isinstance(v, (list, tuple)) else v
        if not isinstance(v, list) or len(v) != n:
            self._fail(key, f"must be a list of {n} numbers")
        return [self.at(key, {"v": x}).number("v") for x in v]

    def matrix(self, key: str, shape: tuple[int, int]) -> np.ndarray:
        v = self._get(key)
        try:
            a = np.array(v, dtype=float)
        except (TypeError, ValueError):
            a = np.zeros(0)
        if a.shape != shape or not np.all(np.isfinite(a)):
            self._fail(key, f"must be {shape[0]} x {shape[1]} finite numbers")
        return a

    def table(self, key: str, default: Any = _MISSING) -> dict[str, Any]:
        v = self._get(key, default)
        if not isinstance(v, dict):
            self._fail(key, "must be a table")
        return dict(v)

    def posture(self, key: str) -> dict[str, float]:
        table = self.table(key, {})
        return {str(k): self.number(f"{key}.{k}") for k in table}

    def done(self, known: Sequence[str]) -> None:
        """Refuse the keys of this table outside ``known``."""
        for k in self.doc:
            if k not in known:
                self._fail(k, f"unknown key (known: {', '.join(known)})")
