"""placo on the recorded walk: the feet as hard tasks, CoM, waist and posture weighted.

Set up as placo's kinematics documentation does it for a humanoid: a floating base
(not masked), here placed so that the right foot is the world frame; the right foot
held where it is and the left foot relative to it as ``"hard"`` tasks (equality
constraints of the QP); the CoM, the waist orientation and the posture (towards the
rest posture) as ``"soft"`` tasks weighted one level apart; joint limits on (the
default), velocity limits on at 3 rad/s with ``solver.dt`` the control period;
``solver.solve(True)`` integrates the step. placo builds and solves in C++ and does
not report the two apart.
"""

from __future__ import annotations

from importlib.metadata import version

import numpy as np
import placo
from harness import (
    COSTS,
    DT,
    MAX_JOINT_VELOCITY,
    Peer,
    References,
    Result,
    drive,
    frames,
    peer_main,
    reduced_urdf,
)


class PlacoPeer(Peer):
    """placo's ``KinematicsSolver`` on the reduced robot."""

    name = "placo"

    def __init__(self, refs: References) -> None:
        """Loads the robot at the walk's start and sets the tasks up."""
        self.versions = {"placo": version("placo"), "pin": version("pin")}
        self.setup = __doc__.split("\n\n", 1)[1].replace("\n", " ").strip()
        self.refs = refs
        urdf = reduced_urdf(refs)
        f = frames(refs.robot)
        self.robot = placo.RobotWrapper(str(urdf), placo.Flags.ignore_collisions)
        self.controlled = refs.controlled
        self.index = [refs.joint_names.index(n) for n in self.controlled]
        for name, i in zip(self.controlled, self.index):
            self.robot.set_joint(name, float(refs.q0[i]))
        # The kinematics of the start posture first: set_T_world_frame reads them.
        self.robot.update_kinematics()
        self.robot.set_T_world_frame(f.right_foot, np.eye(4))
        self.robot.update_kinematics()
        self.robot.set_velocity_limits(MAX_JOINT_VELOCITY)

        solver = placo.KinematicsSolver(self.robot)
        solver.dt = DT
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(True)
        self.right = solver.add_frame_task(f.right_foot, np.eye(4))
        self.right.configure("right_foot", "hard", 1.0, 1.0)
        self.left = solver.add_relative_frame_task(f.right_foot, f.left_foot, refs.left_in_right[0])
        self.left.configure("left_foot", "hard", 1.0, 1.0)
        self.com = solver.add_com_task(refs.com[0])
        self.com.configure("com", "soft", COSTS["com"] ** 2)
        self.waist = solver.add_orientation_task(f.body, refs.body[0])
        self.waist.configure("waist", "soft", COSTS["waist"] ** 2)
        self.posture = solver.add_joints_task()
        self.posture.set_joints(
            {n: float(refs.rest[i]) for n, i in zip(self.controlled, self.index)}
        )
        self.posture.configure("posture", "soft", COSTS["posture"] ** 2)
        self.solver = solver
        self.q = refs.q0.copy()

    def step(self, left_in_right: np.ndarray, com: np.ndarray, body: np.ndarray) -> tuple[int, int]:
        """Targets, one ``solve(True)`` (build, solve, integrate) and the kinematics update."""
        self.left.T_a_b = left_in_right
        self.com.target_world = com
        self.waist.R_world_frame = body
        self.solver.solve(True)
        self.robot.update_kinematics()
        return 0, 0

    def joint_positions(self) -> np.ndarray:
        """The controlled joints from placo's state, the held ones where they started."""
        for name, i in zip(self.controlled, self.index):
            self.q[i] = self.robot.get_joint(name)
        return self.q


def run(refs: References, solver: str | None = None) -> Result:
    """The whole walk with placo (its QP solver is built in: ``solver`` is ignored)."""
    return drive(PlacoPeer(refs), refs, exposes_split=False)


if __name__ == "__main__":
    peer_main(run, __doc__.splitlines()[0])
