"""pink on the recorded walk: the feet as equality constraints, CoM, waist and posture
weighted, solved by a QP solver through qpsolvers (daqp by default).

Set up as pink's documentation does it for a humanoid: the Pinocchio model of the
reduced URDF with a free flyer, placed so that the right foot is the world frame; the
right foot held (``FrameTask``) and the left foot relative to it
(``RelativeFrameTask``) passed as ``constraints``; ``ComTask``, the waist's
``FrameTask`` (orientation cost only) and ``PostureTask`` (towards the rest posture)
weighted one level apart; ``ConfigurationLimit`` and ``VelocityLimit`` at 3 rad/s on
the joints. A step is what ``pink.solve_ik`` does (``check_limits``, ``build_ik``,
``qpsolvers.solve_problem``) followed by ``integrate_inplace``; the first two are
timed apart as the build and the solve.
"""

from __future__ import annotations

from importlib.metadata import version

import numpy as np
import pink
import pinocchio as pin
import qpsolvers
from bench_mink import waist_in_right_foot
from harness import (
    COSTS,
    DT,
    MAX_JOINT_VELOCITY,
    Peer,
    References,
    Result,
    clock,
    drive,
    frames,
    peer_main,
    reduced_urdf,
)
from pink.limits import ConfigurationLimit, VelocityLimit
from pink.tasks import ComTask, FrameTask, PostureTask, RelativeFrameTask

DEFAULT_SOLVER = "daqp"


class PinkPeer(Peer):
    """pink's differential IK on the reduced robot."""

    def __init__(self, refs: References, solver: str = DEFAULT_SOLVER) -> None:
        """Builds the model at the walk's start and sets the tasks and limits up."""
        self.name = f"pink ({solver})"
        self.versions = {
            "pin-pink": version("pin-pink"),
            "pin": version("pin"),
            "qpsolvers": version("qpsolvers"),
            solver: version(solver if solver != "proxqp" else "proxsuite"),
        }
        self.setup = __doc__.split("\n\n", 1)[1].replace("\n", " ").strip()
        self.solver = solver
        urdf = reduced_urdf(refs)
        model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        data = model.createData()
        self.index = [refs.joint_names.index(n) for n in refs.controlled]
        self.idx_q = [model.joints[model.getJointId(n)].idx_q for n in refs.controlled]
        q = pin.neutral(model)
        base = waist_in_right_foot(refs)
        q[:7] = pin.SE3ToXYZQUAT(pin.SE3(base[:3, :3], base[:3, 3]))
        rest = q.copy()
        for i, a in zip(self.index, self.idx_q):
            q[a] = refs.q0[i]
            rest[a] = refs.rest[i]
        self.configuration = pink.Configuration(model, data, q)

        feet = COSTS["feet"]
        f = frames(refs.robot)
        self.right = FrameTask(f.right_foot, position_cost=feet, orientation_cost=feet)
        self.right.set_target(pin.SE3.Identity())
        self.left = RelativeFrameTask(
            f.left_foot, f.right_foot, position_cost=feet, orientation_cost=feet
        )
        self.com = ComTask(cost=COSTS["com"])
        self.waist = FrameTask(f.body, position_cost=0.0, orientation_cost=COSTS["waist"])
        self.posture = PostureTask(cost=COSTS["posture"])
        self.posture.set_target(rest)
        self.tasks = [self.com, self.waist, self.posture]
        self.constraints = [self.right, self.left]
        velocity = np.zeros(model.nv)
        for n in refs.controlled:
            velocity[model.joints[model.getJointId(n)].idx_v] = MAX_JOINT_VELOCITY
        self.limits = [ConfigurationLimit(model), VelocityLimit(model, velocity)]
        self.q = refs.q0.copy()

    def step(self, left_in_right: np.ndarray, com: np.ndarray, body: np.ndarray) -> tuple[int, int]:
        """Targets, ``build_ik``, the QP solve and the integration of one period."""
        self.left.set_target(pin.SE3(left_in_right[:3, :3], left_in_right[:3, 3]))
        self.com.set_target(com)
        self.waist.set_target(pin.SE3(body, np.zeros(3)))
        self.configuration.check_limits(safety_break=False)
        start = clock()
        problem = pink.build_ik(
            self.configuration, self.tasks, DT, limits=self.limits, constraints=self.constraints
        )
        built = clock()
        result = qpsolvers.solve_problem(problem, solver=self.solver)
        solved = clock()
        if not result.found:
            raise pink.exceptions.NoSolutionFound(problem, result)
        self.configuration.integrate_inplace(result.x / DT, DT)
        return built - start, solved - built

    def joint_positions(self) -> np.ndarray:
        """The controlled joints from pink's configuration, the held ones where they started."""
        q = self.configuration.q
        for i, a in zip(self.index, self.idx_q):
            self.q[i] = q[a]
        return self.q


def run(refs: References, solver: str | None = None) -> Result:
    """The whole walk with pink and the QP solver ``solver`` (default daqp)."""
    return drive(PinkPeer(refs, solver or DEFAULT_SOLVER), refs, exposes_split=True)


if __name__ == "__main__":
    peer_main(run, __doc__.splitlines()[0])
