"""Shared pieces of the peer benchmark: the robot, the recorded references, the task
weights, the timing statistics and the one evaluator every controller is judged by.

Every controller (wbc, placo, mink, pink) drives the same HOAP-3 on a kinematic
plant (the next measured configuration is the command) through the same recorded
walk. The tracking errors are computed here, for all of them, with ``wbc.Model``
from the configurations each one produced, in the right-foot frame.
"""

from __future__ import annotations

import json
import math
import platform
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import wbc

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib
from wbc.hoap3 import REST_POSTURE, STANDING_POSTURE

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
URDF = REPO / "models" / "hoap3.urdf"
TOML = REPO / "models" / "hoap3.toml"

DT = 0.001
"""Control period [s]: one step per period for every controller."""
MAX_JOINT_VELOCITY = 3.0
"""Bound on every controlled joint's speed [rad/s], for every controller."""
DURATION = 10.0
"""Length of the recorded walk [s]."""

RIGHT_FOOT, LEFT_FOOT, BODY = "R_FOOT", "L_FOOT", "WAIST"

COSTS = {"feet": 100.0, "com": 10.0, "waist": 1.0, "posture": 0.01}
"""Weights that imitate the strict priorities where a peer has only weighted tasks,
one decade per level, as costs on the task error (mink and pink: the error is
multiplied by the cost, so a level weighs a hundred times the next one in the QP
objective; placo's weights multiply the squared error and get the squares). The
feet are hard equality constraints in every peer (each has such a level); the
costs of ``feet`` are used only where that is refused."""

WALK = {"step_length": 0.03}
"""``Controller.set_reference_walk`` parameters of the recorded walk (the rest default)."""

REFERENCES = HERE / "results" / "references.npz"
"""Where ``record.py`` writes the walk that every controller replays."""


def controller_toml() -> dict[str, Any]:
    """``models/hoap3.toml``, parsed."""
    with open(TOML, "rb") as f:
        return tomllib.load(f)


def controlled_joints() -> list[str]:
    """The joints ``models/hoap3.toml`` controls; the others are held where they start."""
    return [str(n) for n in controller_toml()["joints"]["controlled"]]


def reduced_urdf(held: list[str], out_dir: Path | None = None) -> Path:
    """Writes ``models/hoap3.urdf`` with the ``held`` joints turned into fixed joints.

    The peers get the robot as wbc sees it: only the controlled joints move. The held
    joints (neck and wrists) start at 0 in the standing posture or carry no mass, so
    fixing them at 0 changes neither the CoM nor any frame a task uses.
    """
    for name in held:
        if abs(STANDING_POSTURE.get(name, 0.0)) > 0 and not name.endswith("_WR_joint"):
            raise ValueError(f"{name} does not start at 0 and carries mass")
    tree = ET.parse(URDF)
    for joint in tree.getroot().findall("joint"):
        if joint.get("name") in held:
            joint.set("type", "fixed")
            for tag in ("axis", "limit", "dynamics", "safety_controller"):
                for child in joint.findall(tag):
                    joint.remove(child)
    directory = Path(out_dir) if out_dir is not None else Path(tempfile.mkdtemp(prefix="hoap3-"))
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / "hoap3_reduced.urdf"
    tree.write(path)
    return path


@dataclass
class References:
    """The recorded walk, right-foot frame, one sample per period ``t[k] = k * DT``.

    The target of the step taken at ``t[k]`` is sample ``k + 1``: the pose the step
    should reach (wbc gets the same through its feedforward).
    """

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
    def load(path: Path = REFERENCES) -> References:
        """Reads references written by :meth:`save`."""
        with np.load(path) as f:
            return References(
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
        """The first ``steps`` steps of the walk (``steps + 1`` samples)."""
        n = min(steps, self.steps) + 1
        return References(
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


def standing_posture(joint_names: list[str]) -> np.ndarray:
    """The start configuration (parallel feet, the simulated runs' start) in model order."""
    return np.array([STANDING_POSTURE.get(n, 0.0) for n in joint_names])


def rest_posture(joint_names: list[str]) -> np.ndarray:
    """The rest posture (the posture task's target, wbc's comfort posture) in model order."""
    return np.array([REST_POSTURE.get(n, 0.0) for n in joint_names])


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
    the posture's distance to the rest posture, the worst joint-limit violation and
    the fastest controlled joint.
    """
    model = wbc.Model.from_urdf(URDF)
    assert model.joint_names == refs.joint_names
    n = q.shape[0]
    feet_pos = np.empty(n)
    feet_rot = np.empty(n)
    com = np.empty(n)
    waist = np.empty(n)
    for k in range(n):
        target = k + 1
        lf = model.frame_placement(q[k], LEFT_FOOT, reference=RIGHT_FOOT)
        feet_pos[k] = np.linalg.norm(lf[:3, 3] - refs.left_in_right[target, :3, 3])
        feet_rot[k] = rotation_angle(refs.left_in_right[target, :3, :3].T @ lf[:3, :3])
        com[k] = np.linalg.norm(model.com(q[k], reference=RIGHT_FOOT) - refs.com[target])
        body = model.frame_placement(q[k], BODY, reference=RIGHT_FOOT)[:3, :3]
        waist[k] = rotation_angle(refs.body[target].T @ body)
    idx = [refs.joint_names.index(j) for j in refs.controlled]
    posture = q[:, idx] - refs.rest[idx]
    lo, hi = model.lower_limits, model.upper_limits
    violation = np.maximum(lo - q, q - hi).max()
    previous = np.vstack([refs.q0, q[:-1]])
    speed = np.abs(q - previous)[:, idx].max() / DT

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
        "waist_orientation_rms_deg": math.degrees(rms(waist)),
        "limit_violation_rad": max(0.0, float(violation)),
        "max_joint_speed": float(speed),
    }


@dataclass
class Result:
    """One controller's run: who, how it was set up, its times and its errors."""

    name: str
    versions: dict[str, str]
    setup: str
    steps: int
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
        timing=timing.summary(),
        errors=evaluate(refs, q),
    )


def held_joints(refs: References) -> list[str]:
    """Joints of the model that no controller moves (neck, wrists)."""
    return [n for n in refs.joint_names if n not in refs.controlled]


def peer_main(make: Any, description: str) -> None:
    """Command line of a peer script: ``--steps N --refs FILE --out DIR [--solver S]``."""
    import argparse

    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--steps", type=int, default=None, help="steps to run (default: all)")
    parser.add_argument("--refs", type=Path, default=REFERENCES)
    parser.add_argument("--out", type=Path, default=HERE / "results")
    parser.add_argument("--solver", default=None, help="QP solver, where the peer has a choice")
    args = parser.parse_args()
    refs = References.load(args.refs)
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
