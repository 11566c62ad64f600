"""Shared pieces of the peer benchmark: the robot, the recorded references, the task
weights, the timing statistics and the one evaluator every controller is judged by.

Every controller (wbc, placo, mink, pink) drives the same robot (HOAP-3 or the
Unitree G1, from its description ``models/<name>.robot.toml``) on a kinematic
plant (the next measured configuration is the command) through the same recorded
walk. The tracking errors are computed here, for all of them, with ``wbc.Model``
from the configurations each one produced, in the right-foot frame.
"""

from __future__ import annotations

import functools
import json
import math
import platform
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import wbc
import wbc.robot

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

ROBOTS = ("hoap3", "g1")
"""The robots the benchmark runs on, by the names ``wbc.robot.load`` knows."""

DT = 0.001
"""Control period [s]: one step per period for every controller."""
MAX_JOINT_VELOCITY = 3.0
"""Bound on every controlled joint's speed [rad/s], for every controller."""
DURATION = 10.0
"""Length of the recorded walk [s]."""
START = 0.5
"""The walk's start [s]: the walk's first CoM sample is a few millimetres from the
start's CoM (4.9 mm on HOAP-3, 15 mm on G1), which each controller closes at its own
gain. The evaluator gives the CoM's RMS and the fastest joint after it as well."""

COSTS = {"feet": 100.0, "com": 10.0, "waist": 1.0, "posture": 0.01}
"""Weights that imitate the strict priorities where a peer has only weighted tasks,
one decade per level, as costs on the task error (mink and pink: the error is
multiplied by the cost, so a level weighs a hundred times the next one in the QP
objective; placo's weights multiply the squared error and get the squares). The
feet are hard equality constraints in every peer (each has such a level); the
costs of ``feet`` are used only where that is refused."""


def references_path(robot_name: str) -> Path:
    """Where ``record.py`` writes the walk of ``robot_name`` that every controller replays."""
    return HERE / "results" / f"references-{robot_name}.npz"


@functools.cache
def robot(name: str) -> wbc.robot.Robot:
    """The robot description (``models/<name>.robot.toml``): URDF, configuration,
    frames, postures and walk."""
    return wbc.robot.load(name)


@functools.cache
def model(name: str) -> wbc.Model:
    """The controller's model of ``name``: its URDF with the configuration's extra frames."""
    return robot(name).model()


def frames(name: str) -> wbc.robot.Frames:
    """The configuration's frames of ``name``: the feet, the sensors, the body."""
    return robot(name).frames


def walk(name: str) -> dict[str, float]:
    """``Controller.set_reference_walk`` parameters of the recorded walk: the robot
    description's own walk (``[sim.walk]``), the rest the defaults."""
    return dict(robot(name).sim.walk)


def controller_toml(name: str) -> dict[str, Any]:
    """The controller configuration of ``name``, parsed."""
    with open(robot(name).config, "rb") as f:
        return tomllib.load(f)


def controlled_joints(name: str) -> list[str]:
    """The joints the configuration controls; the others are held where they start."""
    return [str(n) for n in controller_toml(name)["joints"]["controlled"]]


def _rotation(rpy: np.ndarray) -> np.ndarray:
    """URDF's ``rpy``: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _rpy(r: np.ndarray) -> np.ndarray:
    """The ``rpy`` of the rotation ``r`` (the inverse of :func:`_rotation`).

    Yaw first, then pitch and roll from ``r`` turned back by it: at pitch = +-pi/2
    (gimbal lock) roll and yaw are one angle, and this split keeps it whole where
    ``atan2(r21, r22)`` would read rounding noise.
    """
    yaw = math.atan2(r[1, 0], r[0, 0])
    cy, sy = math.cos(yaw), math.sin(yaw)
    pitch = math.atan2(-r[2, 0], cy * r[0, 0] + sy * r[1, 0])
    roll = math.atan2(sy * r[0, 2] - cy * r[1, 2], cy * r[1, 1] - sy * r[0, 1])
    return np.array([roll, pitch, yaw])


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


def _numbers(text: str | None, default: str) -> np.ndarray:
    return np.array([float(x) for x in (text or default).split()])


def _freeze(joint: ET.Element, value: float) -> None:
    """Turns ``joint`` into a fixed joint at ``value``: its motion folded into its origin."""
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    xyz = _numbers(origin.get("xyz"), "0 0 0")
    rot = _rotation(_numbers(origin.get("rpy"), "0 0 0"))
    axis_element = joint.find("axis")
    axis = _numbers(None if axis_element is None else axis_element.get("xyz"), "1 0 0")
    axis = axis / np.linalg.norm(axis)
    kind = joint.get("type")
    if kind in ("revolute", "continuous"):
        rot = rot @ _axis_rotation(axis, value)
    elif kind == "prismatic":
        xyz = xyz + rot @ (axis * value)
    elif value != 0.0:
        raise ValueError(f"joint {joint.get('name')!r} of type {kind!r} cannot be held at {value}")
    origin.set("xyz", " ".join(repr(float(x)) for x in xyz))
    origin.set("rpy", " ".join(repr(float(x)) for x in _rpy(rot)))
    joint.set("type", "fixed")
    for tag in ("axis", "limit", "dynamics", "safety_controller", "mimic", "calibration"):
        for child in joint.findall(tag):
            joint.remove(child)


def reduced_urdf(refs: References, out_dir: Path = HERE / "results") -> Path:
    """Writes the robot's URDF as the peers get it: the held joints fixed where they
    start, the configuration's extra frames added as massless links, no geometry.

    The peers get the robot as wbc sees it: only the controlled joints move, and the
    frames the tasks read exist (G1's soles are declared in its configuration, not
    in its URDF). A held joint's start angle is folded into its fixed origin, so
    neither the CoM nor any frame moves. Visuals and collisions go (no peer needs
    them for the kinematics, and MuJoCo would need the meshes' files); every
    inertia is the URDF's own.
    """
    desc = robot(refs.robot)
    start = dict(zip(refs.joint_names, refs.q0))
    held = set(held_joints(refs))
    tree = ET.parse(desc.urdf)
    root = tree.getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for child in link.findall(tag):
                link.remove(child)
    for joint in root.findall("joint"):
        name = joint.get("name")
        if name in held:
            _freeze(joint, float(start[name]))
    links = {link.get("name") for link in root.findall("link")}
    for extra in desc.frames.extra:
        # One the URDF has already is the same frame (wbc refuses it otherwise).
        if extra["name"] in links:
            continue
        ET.SubElement(root, "link", name=str(extra["name"]))
        joint = ET.SubElement(root, "joint", name=f"{extra['name']}_frame", type="fixed")
        ET.SubElement(joint, "parent", link=str(extra["parent"]))
        ET.SubElement(joint, "child", link=str(extra["name"]))
        xyz, rpy = extra.get("xyz", [0, 0, 0]), extra.get("rpy", [0, 0, 0])
        ET.SubElement(
            joint,
            "origin",
            xyz=" ".join(repr(float(x)) for x in xyz),
            rpy=" ".join(repr(float(x)) for x in rpy),
        )
    children = {c.get("link") for c in root.iter("child")}
    roots = [link.get("name") for link in root.findall("link") if link.get("name") not in children]
    body = desc.frames.body
    if roots != [body]:
        raise ValueError(
            f"robot {refs.robot!r}: the peers' floating base is the body frame {body!r}, "
            f"but the URDF's root link is {roots}"
        )
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{refs.robot}_reduced.urdf"
    tree.write(path)
    return path


@dataclass
class References:
    """The recorded walk of ``robot``, right-foot frame, one sample per period
    ``t[k] = k * DT``.

    The target of the step taken at ``t[k]`` is sample ``k + 1``: the pose the step
    should reach (wbc gets the same through its feedforward).
    """

    robot: str
    t: np.ndarray
    left_in_right: np.ndarray
    com: np.ndarray
    body: np.ndarray
    forces: np.ndarray
    q0: np.ndarray
    joint_names: list[str]
    controlled: list[str]
    rest: np.ndarray

    @property
    def steps(self) -> int:
        """Number of control steps the walk holds (one fewer than its samples)."""
        return len(self.t) - 1

    def save(self, path: Path) -> None:
        """Writes the references to ``path`` (``.npz``)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(
            path,
            robot=np.array(self.robot),
            t=self.t,
            left_in_right=self.left_in_right,
            com=self.com,
            body=self.body,
            forces=self.forces,
            q0=self.q0,
            joint_names=np.array(self.joint_names),
            controlled=np.array(self.controlled),
            rest=self.rest,
        )

    @staticmethod
    def load(path: Path) -> References:
        """Reads references written by :meth:`save`.

        Raises:
            FileNotFoundError: no file at ``path``.
            ValueError: the file is not a walk written by :meth:`save` (or an older one).
        """
        with np.load(path) as f:
            missing = [k for k in ("robot", "t", "forces", "q0") if k not in f.files]
            if missing:
                raise ValueError(
                    f"{path} is not a walk recorded by record.py (no {', '.join(missing)}):"
                    " record it again (python record.py --robot NAME)"
                )
            return References(
                robot=str(f["robot"]),
                t=f["t"],
                left_in_right=f["left_in_right"],
                com=f["com"],
                body=f["body"],
                forces=f["forces"],
                q0=f["q0"],
                joint_names=[str(n) for n in f["joint_names"]],
                controlled=[str(n) for n in f["controlled"]],
                rest=f["rest"],
            )

    def truncated(self, steps: int) -> References:
        """The first ``steps`` steps of the walk (``steps + 1`` samples).

        Raises:
            ValueError: ``steps`` is below 1.
        """
        if steps < 1:
            raise ValueError(f"a run takes at least one step, not {steps}")
        n = min(steps, self.steps) + 1
        return References(
            robot=self.robot,
            t=self.t[:n],
            left_in_right=self.left_in_right[:n],
            com=self.com[:n],
            body=self.body[:n],
            forces=self.forces[:n],
            q0=self.q0,
            joint_names=self.joint_names,
            controlled=self.controlled,
            rest=self.rest,
        )


def standing_posture(name: str, joint_names: list[str]) -> np.ndarray:
    """The robot's start posture (the simulated runs' start) in model order."""
    return robot(name).posture(joint_names, "start")


def rest_posture(name: str, joint_names: list[str]) -> np.ndarray:
    """The robot's rest posture (the posture task's target) in model order."""
    return robot(name).posture(joint_names, "rest")


def rotation_angle(r: np.ndarray) -> float:
    """Angle [rad] of the rotation matrix ``r``."""
    return math.acos(max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0)))


@dataclass
class Timing:
    """Per-step times [us] of one run, with the build and solve parts where known."""

    step: np.ndarray
    build: np.ndarray | None = None
    solve: np.ndarray | None = None

    def summary(self) -> dict[str, float | None]:
        """Median and p99 of the step, and the median shares of build and solve."""
        med = float(np.median(self.step))
        out: dict[str, float | None] = {
            "median_us": med,
            "p99_us": float(np.percentile(self.step, 99)),
            "mean_us": float(np.mean(self.step)),
            "build_us": None,
            "solve_us": None,
            "build_share": None,
            "solve_share": None,
        }
        if self.build is not None and self.solve is not None:
            out["build_us"] = float(np.median(self.build))
            out["solve_us"] = float(np.median(self.solve))
            out["build_share"] = float(np.median(self.build / self.step))
            out["solve_share"] = float(np.median(self.solve / self.step))
        return out


def evaluate(refs: References, q: np.ndarray) -> dict[str, float]:
    """Tracking errors of a run, the same for every controller.

    ``q``: the configurations after each step, shape ``(steps, nq)`` in
    ``refs.joint_names`` order; row ``k`` is compared with reference sample
    ``k + 1``. Returns the final errors (end of the walk), their RMS over the walk,
    the CoM's RMS after :data:`START`, the posture's distance to the rest posture,
    the worst joint-limit violation and the fastest controlled joint (over the walk
    and after :data:`START`).
    """
    judge = model(refs.robot)
    assert judge.joint_names == refs.joint_names
    f = frames(refs.robot)
    n = q.shape[0]
    feet_pos = np.empty(n)
    feet_rot = np.empty(n)
    com = np.empty(n)
    waist = np.empty(n)
    for k in range(n):
        target = k + 1
        lf = judge.frame_placement(q[k], f.left_foot, reference=f.right_foot)
        feet_pos[k] = np.linalg.norm(lf[:3, 3] - refs.left_in_right[target, :3, 3])
        feet_rot[k] = rotation_angle(refs.left_in_right[target, :3, :3].T @ lf[:3, :3])
        com[k] = np.linalg.norm(judge.com(q[k], reference=f.right_foot) - refs.com[target])
        body = judge.frame_placement(q[k], f.body, reference=f.right_foot)[:3, :3]
        waist[k] = rotation_angle(refs.body[target].T @ body)
    idx = [refs.joint_names.index(j) for j in refs.controlled]
    posture = q[:, idx] - refs.rest[idx]
    lo, hi = judge.lower_limits, judge.upper_limits
    violation = np.maximum(lo - q, q - hi).max()
    previous = np.vstack([refs.q0, q[:-1]])
    speeds = np.abs(q - previous)[:, idx].max(axis=1) / DT
    after = round(START / DT)

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.mean(x**2)))

    return {
        "feet_position_mm": 1e3 * float(feet_pos[-1]),
        "feet_orientation_deg": math.degrees(float(feet_rot[-1])),
        "com_mm": 1e3 * float(com[-1]),
        "waist_orientation_deg": math.degrees(float(waist[-1])),
        "posture_rms_deg": math.degrees(rms(posture[-1])),
        "feet_position_rms_mm": 1e3 * rms(feet_pos),
        "com_rms_mm": 1e3 * rms(com),
        "com_rms_after_start_mm": 1e3 * rms(com[after:]) if n > after else math.nan,
        "waist_orientation_rms_deg": math.degrees(rms(waist)),
        "limit_violation_rad": max(0.0, float(violation)),
        "max_joint_speed": float(speeds.max()),
        "max_joint_speed_after_start": float(speeds[after:].max()) if n > after else math.nan,
    }


@dataclass
class Result:
    """One controller's run: who, how it was set up, its times and its errors."""

    name: str
    versions: dict[str, str]
    setup: str
    steps: int
    robot: str
    timing: dict[str, float | None]
    errors: dict[str, float]
    extra: dict[str, Any] = field(default_factory=dict)

    def write(self, out_dir: Path) -> Path:
        """Writes ``<out_dir>/<name>.json``."""
        out_dir.mkdir(parents=True, exist_ok=True)
        slug = "".join(c if c.isalnum() else "-" for c in self.name).strip("-")
        path = out_dir / f"{slug.replace('--', '-')}.json"
        path.write_text(json.dumps(asdict(self), indent=2) + "\n")
        return path


def machine() -> dict[str, str]:
    """The machine and interpreter the numbers come from."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "python": platform.python_version(),
        "system": f"{platform.system()} {platform.release()}",
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
    }


def clock() -> int:
    """Monotonic time [ns] used to time every step."""
    return time.perf_counter_ns()


class Peer:
    """A controller under test, stepped once per period towards the next sample.

    Subclasses set :attr:`name`, :attr:`setup` and :attr:`versions` and implement
    :meth:`step` (everything one control period does: targets, kinematics, QP
    build and solve, integration) and :meth:`joint_positions`.
    """

    name = "peer"
    setup = ""
    versions: dict[str, str]

    def step(self, left_in_right: np.ndarray, com: np.ndarray, body: np.ndarray) -> tuple[int, int]:
        """One period towards these targets (right-foot frame); returns the nanoseconds
        spent building and solving the QP (0, 0 when the peer does not expose them)."""
        raise NotImplementedError

    def joint_positions(self) -> np.ndarray:
        """The configuration after the last step, every joint of ``wbc.Model`` in its order."""
        raise NotImplementedError


def drive(peer: Peer, refs: References, exposes_split: bool) -> Result:
    """Steps ``peer`` through the whole walk, timing each step, and evaluates it."""
    n = refs.steps
    q = np.empty((n, len(refs.joint_names)))
    total = np.empty(n)
    build = np.empty(n)
    solve = np.empty(n)
    for k in range(n):
        j = k + 1
        start = clock()
        b, s = peer.step(refs.left_in_right[j], refs.com[j], refs.body[j])
        total[k] = (clock() - start) * 1e-3
        build[k], solve[k] = b * 1e-3, s * 1e-3
        q[k] = peer.joint_positions()
    timing = Timing(total, build if exposes_split else None, solve if exposes_split else None)
    return Result(
        name=peer.name,
        versions=peer.versions,
        setup=peer.setup,
        steps=n,
        robot=refs.robot,
        timing=timing.summary(),
        errors=evaluate(refs, q),
    )


def held_joints(refs: References) -> list[str]:
    """Joints of the model that no controller moves (neck, wrists)."""
    return [n for n in refs.joint_names if n not in refs.controlled]


def positive(text: str) -> int:
    """An argument that is a whole number of at least 1."""
    import argparse

    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {value}")
    return value


def peer_main(make: Any, description: str) -> None:
    """Command line of a peer script:
    ``--robot NAME --steps N --refs FILE --out DIR [--solver S]``."""
    import argparse

    parser = argparse.ArgumentParser(description=description)
    parser.add_argument(
        "--robot", choices=ROBOTS, default=None, help="robot (default: the walk's, or hoap3)"
    )
    parser.add_argument("--steps", type=positive, default=None, help="steps to run (default: all)")
    parser.add_argument(
        "--refs", type=Path, default=None, help="recorded walk (default: the robot's)"
    )
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--solver", default=None, help="QP solver, where the peer has a choice")
    args = parser.parse_args()
    path = args.refs or references_path(args.robot or "hoap3")
    if not path.is_file():
        parser.error(f"no recorded walk at {path}: record one with python record.py --robot NAME")
    try:
        refs = References.load(path)
    except ValueError as e:
        parser.error(str(e))
    if args.robot is not None and args.robot != refs.robot:
        parser.error(f"{args.refs} holds a walk of {refs.robot!r}, not of {args.robot!r}")
    if args.steps is not None:
        refs = refs.truncated(args.steps)
    result = make(refs, args.solver)
    path = result.write(args.out)
    t = result.timing
    print(
        f"{result.name}: median {t['median_us']:.1f} us, p99 {t['p99_us']:.1f} us, "
        f"CoM {result.errors['com_mm']:.3f} mm, feet {result.errors['feet_position_mm']:.3f} mm"
        f" -> {path}"
    )
