"""Records the walk every controller replays: wbc's own references on a kinematic plant.

``wbc.Controller`` walks the robot (HOAP-3 by default, or the Unitree G1) with
``set_reference_walk()`` and the robot description's walk parameters for
:data:`harness.DURATION` seconds, the next configuration being the command. Each
period's references (``ctrl.telemetry()``: the left foot and the CoM relative to the
right foot; the walk keeps the feet flat and the body level, so both orientations are
the identity) and the FSR readings fed to the step are saved to
``results/references-<robot>.npz``. The readings are those of a robot whose ZMP is the
cart-table ZMP of the CoM reference, so that the stabilizer sees a tracked, feasible
walk and leaves it alone.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import wbc
from harness import (
    DT,
    DURATION,
    ROBOTS,
    References,
    controlled_joints,
    frames,
    model,
    references_path,
    rest_posture,
    robot,
    standing_posture,
    walk,
)

GRAVITY = 9.81


def cart_table_zmp(com: list[np.ndarray], left: list[np.ndarray]) -> np.ndarray:
    """ZMP (x, y, right-foot frame) of the CoM samples ``com`` seen as a cart on a table.

    The acceleration is taken, from the last three samples, relative to the support
    foot (the lower one; ``left`` holds the left foot's positions in the right-foot
    frame), which stands still: the right-foot frame itself swings with the right foot.
    """
    support = [p if left[-1][2] < 0.0 else np.zeros(3) for p in left[-3:]]
    c = com[-1] - support[-1]
    if len(com) < 3:
        return (c + support[-1])[:2]
    a, b = com[-3] - support[0], com[-2] - support[1]
    acc = (c - 2.0 * b + a) / DT**2
    return (c + support[-1])[:2] - b[2] / GRAVITY * acc[:2]


class ForceModel:
    """FSR readings (left 0-3, right 0-3) of a robot whose ZMP is at a given point.

    The weight is split between the feet so that their centres of pressure, each at
    the ZMP's x on its own pad line, average to the ZMP; each foot's load is split
    bilinearly between its four pads, which reproduces its centre of pressure.
    """

    def __init__(self, name: str) -> None:
        """Reads the pads' layout and the sensor frames from the robot's configuration.

        Raises:
            ValueError: the pads are not the corners of a rectangle in the order
                front (0, 1), back (2, 3), each pair in increasing y.
        """
        desc = robot(name)
        self.model = model(name)
        self.weight = self.model.total_mass * GRAVITY
        f = frames(name)
        self.right_foot = f.right_foot
        self.feet = [
            (f.left_sensors, np.asarray(desc.feet.left_fsr, dtype=float)),
            (f.right_sensors, np.asarray(desc.feet.right_fsr, dtype=float)),
        ]
        for side, (_, fsr) in zip(("left", "right"), self.feet):
            (x1, y0), (x1b, y1), (x0, y0b), (x0b, y1b) = fsr
            if not (x1 == x1b > x0 == x0b and y1 == y1b > y0 == y0b):
                raise ValueError(f"robot {name!r}: the {side} pads are not laid out as assumed")

    def forces(self, q: np.ndarray, zmp: np.ndarray) -> np.ndarray:
        """The 8 readings [N] at configuration ``q`` for the ZMP ``zmp`` (right-foot frame)."""
        placements = [
            self.model.frame_placement(q, s, reference=self.right_foot) for s, _ in self.feet
        ]
        centres = [fsr.mean(axis=0) for _, fsr in self.feet]
        ys = [(pl @ np.array([c[0], c[1], 0.0, 1.0]))[1] for pl, c in zip(placements, centres)]
        share_left = float(np.clip((zmp[1] - ys[1]) / (ys[0] - ys[1]), 0.0, 1.0))
        out = np.zeros(8)
        for k, ((_, fsr), pl, y, share) in enumerate(
            zip(self.feet, placements, ys, (share_left, 1.0 - share_left))
        ):
            point = np.array([zmp[0], y, 0.0, 1.0])
            local = np.linalg.solve(pl, point)
            x0, x1 = fsr[2][0], fsr[0][0]
            y0, y1 = fsr[0][1], fsr[1][1]
            u = float(np.clip((local[0] - x0) / (x1 - x0), 0.0, 1.0))
            v = float(np.clip((local[1] - y0) / (y1 - y0), 0.0, 1.0))
            f = self.weight * share
            out[4 * k : 4 * k + 4] = [
                f * u * (1 - v),
                f * u * v,
                f * (1 - u) * (1 - v),
                f * (1 - u) * v,
            ]
        return out


SETTLE_TOLERANCE = 1e-9
"""How far [m, and entries of the rotation matrix] the start's left foot may be from
the walk's stance (flat, parallel feet, side by side) before the start is settled."""
SETTLE_STEPS = 5000
"""Most periods the settling may take (5 s)."""


def stance_error(name: str, q: np.ndarray) -> tuple[float, np.ndarray]:
    """How far the left foot at ``q`` is from the walk's stance (the same foot flat and
    parallel to the right one, beside it at the same lateral distance), and that stance's
    placement in the right-foot frame."""
    f = frames(name)
    left = model(name).frame_placement(q, f.left_foot, reference=f.right_foot)
    stance = np.eye(4)
    stance[1, 3] = left[1, 3]
    return float(np.abs(left - stance).max()), stance


def settled_start(name: str, force_model: ForceModel) -> np.ndarray:
    """The start posture, brought onto the walk's stance when it is not on it.

    The peers hold the feet as equality constraints under the 3 rad/s bound: a start
    whose left foot is off the stance (G1's is 4.7 mm ahead, 1.1 mm high and 3.2
    degrees turned) makes their first QP infeasible. wbc (stabilizer off) then holds
    that stance, the CoM where the start has it and the body level on the kinematic
    plant until the feet are within :data:`SETTLE_TOLERANCE` (the body is then within
    0.04 degree of level on G1); every controller starts from there. HOAP-3's start
    posture is already on its stance and is used as it is.

    Raises:
        RuntimeError: the feet did not settle within :data:`SETTLE_STEPS` periods.
    """
    judge, f = model(name), frames(name)
    q = standing_posture(name, judge.joint_names)
    error, stance = stance_error(name, q)
    if error <= SETTLE_TOLERANCE:
        return q
    config = robot(name).controller_config()
    config.stabilizer_enabled = False
    ctrl = wbc.Controller(judge, config)
    ctrl.set_reference_pose(stance, judge.com(q, reference=f.right_foot), np.eye(3))
    forces = np.full(8, force_model.weight / 8)
    for k in range(SETTLE_STEPS):
        q = ctrl.step(q, forces, k * DT)
        error, _ = stance_error(name, q)
        if error <= SETTLE_TOLERANCE:
            return q
    raise RuntimeError(f"robot {name!r}: the feet did not settle ({error:.2e} off)")


def record(name: str = "hoap3", duration: float = DURATION) -> tuple[References, dict[str, float]]:
    """Walks wbc on the kinematic plant and returns its references, with the largest
    stabilizer correction seen (to show that the synthesized readings leave it idle)."""
    ctrl = wbc.Controller(model(name), robot(name).controller_config())
    ctrl.set_reference_walk(**walk(name))
    force_model = ForceModel(name)
    names = model(name).joint_names
    q = settled_start(name, force_model)
    q0 = q.copy()
    steps = round(duration / DT)
    t = np.arange(steps + 1) * DT
    left = np.tile(np.eye(4), (steps + 1, 1, 1))
    com = np.empty((steps + 1, 3))
    forces = np.empty((steps + 1, 8))
    history: list[np.ndarray] = []
    left_history: list[np.ndarray] = []
    correction = 0.0
    for k in range(steps + 1):
        if history:
            forces[k] = force_model.forces(q, cart_table_zmp(history, left_history))
        else:
            forces[k] = np.full(8, force_model.weight / 8)
        q = ctrl.step(q, forces[k], t[k])
        tel = ctrl.telemetry()
        com[k] = tel["com_desired"]
        left[k, :3, 3] = tel["left_foot_desired"]
        history.append(com[k].copy())
        left_history.append(left[k, :3, 3].copy())
        if k > 100:
            correction = max(correction, float(np.linalg.norm(tel["com_correction"])))
    refs = References(
        robot=name,
        t=t,
        left_in_right=left,
        com=com,
        body=np.tile(np.eye(3), (steps + 1, 1, 1)),
        forces=forces,
        q0=q0,
        joint_names=names,
        controlled=controlled_joints(name),
        rest=rest_posture(name, names),
    )
    return refs, {"max_com_correction_mm": 1e3 * correction}


def main() -> None:
    """Command line: ``python record.py [--robot NAME] [--duration S] [--out FILE]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", choices=ROBOTS, default="hoap3")
    parser.add_argument("--duration", type=float, default=DURATION)
    parser.add_argument("--out", type=Path, default=None, help="default: the robot's")
    args = parser.parse_args()
    refs, info = record(args.robot, args.duration)
    out = args.out or references_path(args.robot)
    refs.save(out)
    print(f"recorded {refs.steps} steps of {args.robot} to {out}; {info}")


if __name__ == "__main__":
    main()
