"""mink on the recorded walk: the feet as equality constraints, CoM, waist and posture
weighted, solved by a QP solver through qpsolvers (daqp by default, mink's own).

Set up as mink's documentation does it for a humanoid: the MuJoCo model (compiled
from the reduced URDF with ``MjSpec``, static bodies kept so that every link is a
frame) with a free joint on the waist (the body frame), placed so that the right foot is the world
frame; the right foot held (``FrameTask``) and the left foot relative to it
(``RelativeFrameTask``) passed as ``constraints``; ``ComTask``, the waist's
``FrameTask`` (orientation cost only) and ``PostureTask`` (towards the rest posture)
weighted one level apart; ``ConfigurationLimit`` and ``VelocityLimit`` at 3 rad/s.
A step is what ``mink.solve_ik`` does (``check_limits``, ``build_ik``,
``qpsolvers.solve_problem``) followed by ``integrate_inplace``; the first two are
timed apart as the build and the solve.
"""

from __future__ import annotations

from importlib.metadata import version

import mink
import mujoco
import numpy as np
import qpsolvers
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
    model,
    peer_main,
    reduced_urdf,
)

DEFAULT_SOLVER = "daqp"


def build_model(refs: References) -> mujoco.MjModel:
    """The robot with the held joints fixed and a free joint on the body, as MuJoCo sees it."""
    spec = mujoco.MjSpec.from_file(str(reduced_urdf(refs)))
    spec.compiler.fusestatic = False
    spec.compiler.discardvisual = False
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.body(frames(refs.robot).body).add_freejoint(name="root")
    return spec.compile()


def waist_in_right_foot(refs: References) -> np.ndarray:
    """Placement (4, 4) of the body in the right-foot frame at the walk's start."""
    f = frames(refs.robot)
    return model(refs.robot).frame_placement(refs.q0, f.body, reference=f.right_foot)


class MinkPeer(Peer):
    """mink's differential IK on the reduced robot."""

    name = "mink"

    def __init__(self, refs: References, solver: str = DEFAULT_SOLVER) -> None:
        """Builds the model at the walk's start and sets the tasks and limits up."""
        self.name = f"mink ({solver})"
        self.versions = {
            "mink": version("mink"),
            "mujoco": version("mujoco"),
            "qpsolvers": version("qpsolvers"),
            solver: version(solver if solver != "proxqp" else "proxsuite"),
        }
        self.setup = __doc__.split("\n\n", 1)[1].replace("\n", " ").strip()
        self.solver = solver
        model = build_model(refs)
        self.model = model
        self.refs = refs
        self.index = [refs.joint_names.index(n) for n in refs.controlled]
        self.qpos_adr = [int(model.jnt_qposadr[model.joint(n).id]) for n in refs.controlled]
        qpos = np.zeros(model.nq)
        base = waist_in_right_foot(refs)
        qpos[:3] = base[:3, 3]
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, base[:3, :3].flatten())
        qpos[3:7] = quat
        rest = qpos.copy()
        for i, adr in zip(self.index, self.qpos_adr):
            qpos[adr] = refs.q0[i]
            rest[adr] = refs.rest[i]
        self.configuration = mink.Configuration(model, qpos)

        feet = COSTS["feet"]
        f = frames(refs.robot)
        self.right = mink.FrameTask(f.right_foot, "body", position_cost=feet, orientation_cost=feet)
        self.right.set_target(mink.SE3.from_matrix(np.eye(4)))
        self.left = mink.RelativeFrameTask(
            f.left_foot, "body", f.right_foot, "body", position_cost=feet, orientation_cost=feet
        )
        self.com = mink.ComTask(cost=COSTS["com"])
        self.waist = mink.FrameTask(
            f.body, "body", position_cost=0.0, orientation_cost=COSTS["waist"]
        )
        self.posture = mink.PostureTask(model, cost=COSTS["posture"])
        self.posture.set_target(rest)
        self.tasks = [self.com, self.waist, self.posture]
        self.constraints = [self.right, self.left]
        self.limits = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, {n: MAX_JOINT_VELOCITY for n in refs.controlled}),
        ]
        self.q = refs.q0.copy()

    def step(self, left_in_right: np.ndarray, com: np.ndarray, body: np.ndarray) -> tuple[int, int]:
        """Targets, ``build_ik``, the QP solve and the integration of one period."""
        self.left.set_target(mink.SE3.from_matrix(left_in_right))
        self.com.set_target(com)
        placement = np.eye(4)
        placement[:3, :3] = body
        self.waist.set_target(mink.SE3.from_matrix(placement))
        self.configuration.check_limits(safety_break=False)
        start = clock()
        problem = mink.build_ik(
            self.configuration, self.tasks, DT, limits=self.limits, constraints=self.constraints
        )
        built = clock()
        result = qpsolvers.solve_problem(problem, solver=self.solver)
        solved = clock()
        if not result.found:
            raise mink.NoSolutionFound(self.solver)
        self.configuration.integrate_inplace(result.x / DT, DT)
        return built - start, solved - built

    def joint_positions(self) -> np.ndarray:
        """The controlled joints from mink's configuration, the held ones where they started."""
        qpos = self.configuration.q
        for i, adr in zip(self.index, self.qpos_adr):
            self.q[i] = qpos[adr]
        return self.q


def run(refs: References, solver: str | None = None) -> Result:
    """The whole walk with mink and the QP solver ``solver`` (default daqp)."""
    return drive(MinkPeer(refs, solver or DEFAULT_SOLVER), refs, exposes_split=True)


if __name__ == "__main__":
    peer_main(run, __doc__.splitlines()[0])
