"""Records the walk every controller replays: wbc's own references on a kinematic plant.

``wbc.Controller`` walks HOAP-3 with ``set_reference_walk()`` for
:data:`harness.DURATION` seconds, the next configuration being the command. Each
period's references (``ctrl.telemetry()``: the left foot and the CoM relative to the
right foot; the walk keeps the feet flat and the body level, so both orientations are
the identity) and the FSR readings fed to the step are saved to
``results/references.npz``. The readings are those of a robot whose ZMP is the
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
    REFERENCES,
    RIGHT_FOOT,
    TOML,
    URDF,
    WALK,
    References,
    controlled_joints,
    controller_toml,
    rest_posture,
    standing_posture,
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
    """FSR readings (left 0-3, right 0-3) of HOAP-3 whose ZMP is at a given point.

    The weight is split between the feet so that their centres of pressure, each at
    the ZMP's x on its own pad line, average to the ZMP; each foot's load is split
    bilinearly between its four pads, which reproduces its centre of pressure.
    """

    def __init__(self, model: wbc.Model) -> None:
        """Reads the pads' layout and the sensor frames from ``models/hoap3.toml``."""
        cfg = controller_toml()
        self.model = model
        self.weight = model.total_mass * GRAVITY
        self.feet = [
            (cfg["frames"]["left_sensors"], np.array(cfg["feet"]["left_fsr"])),
            (cfg["frames"]["right_sensors"], np.array(cfg["feet"]["right_fsr"])),
        ]

    def forces(self, q: np.ndarray, zmp: np.ndarray) -> np.ndarray:
        """The 8 readings [N] at configuration ``q`` for the ZMP ``zmp`` (right-foot frame)."""
        placements = [self.model.frame_placement(q, s, reference=RIGHT_FOOT) for s, _ in self.feet]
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


def record(duration: float = DURATION) -> tuple[References, dict[str, float]]:
    """Walks wbc on the kinematic plant and returns its references, with the largest
    stabilizer correction seen (to show that the synthesized readings leave it idle)."""
    model = wbc.Model.from_urdf(URDF)
    ctrl = wbc.Controller(model, wbc.ControllerConfig.from_toml(TOML))
    ctrl.set_reference_walk(**WALK)
    force_model = ForceModel(model)
    names = model.joint_names
    q = standing_posture(names)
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
            forces[k] = np.full(8, model.total_mass * GRAVITY / 8)
        q = ctrl.step(q, forces[k], t[k])
        tel = ctrl.telemetry()
        com[k] = tel["com_desired"]
        left[k, :3, 3] = tel["left_foot_desired"]
        history.append(com[k].copy())
        left_history.append(left[k, :3, 3].copy())
        if k > 100:
            correction = max(correction, float(np.linalg.norm(tel["com_correction"])))
    refs = References(
        t=t,
        left_in_right=left,
        com=com,
        body=np.tile(np.eye(3), (steps + 1, 1, 1)),
        forces=forces,
        q0=q0,
        joint_names=names,
        controlled=controlled_joints(),
        rest=rest_posture(names),
    )
    return refs, {"max_com_correction_mm": 1e3 * correction}


def main() -> None:
    """Command line: ``python record.py [--duration S] [--out FILE]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=DURATION)
    parser.add_argument("--out", type=Path, default=REFERENCES)
    args = parser.parse_args()
    refs, info = record(args.duration)
    refs.save(args.out)
    print(f"recorded {refs.steps} steps to {args.out}; {info}")


if __name__ == "__main__":
    main()
