"""wbc on the recorded walk: ``wbc.Controller.step`` from Python, the strict four-level
stack with the ZMP stabilizer, as the robot's configuration (``models/hoap3.toml``,
``models/g1.toml``) sets it up.

The controller generates the walk itself (``set_reference_walk()``, the references
were recorded from it) and each step is checked against the recorded sample; it gets
the recorded FSR readings (a ZMP at the reference's cart-table ZMP). Its stack:
relative feet pose > CoM (with the ZMP stabilizer) > body orientation > joint limits
and posture towards the rest posture, each level in the null space of those above,
with the 3 rad/s speed bound and the joint limits enforced by locking joints; one
``step`` returns the next joint positions. The build and the solve are not timed
apart from Python (the criterion benches time the hierarchy alone).
"""

from __future__ import annotations

import numpy as np
import wbc
from harness import DT, Peer, References, Result, drive, model, peer_main, robot, walk


class WbcPeer(Peer):
    """``wbc.Controller`` on the robot's full model."""

    def __init__(self, refs: References, stabilizer: bool = True) -> None:
        """The robot's controller, walking, stabilizer on or off."""
        self.name = "wbc" if stabilizer else "wbc (stabilizer off)"
        self.versions = {"wbc": wbc.__version__}
        self.setup = __doc__.split("\n\n", 1)[1].replace("\n", " ").strip()
        config = robot(refs.robot).controller_config()
        config.stabilizer_enabled = stabilizer
        self.ctrl = wbc.Controller(model(refs.robot), config)
        self.ctrl.set_reference_walk(**walk(refs.robot))
        self.refs = refs
        self.q = refs.q0.copy()
        self.k = 0

    def _check(self, k: int) -> None:
        """The step taken at sample ``k`` used the recorded references of sample ``k``."""
        tel = self.ctrl.telemetry()
        np.testing.assert_allclose(tel["com_desired"], self.refs.com[k], atol=1e-12)
        np.testing.assert_allclose(
            tel["left_foot_desired"], self.refs.left_in_right[k, :3, 3], atol=1e-12
        )

    def step(self, left_in_right: np.ndarray, com: np.ndarray, body: np.ndarray) -> tuple[int, int]:
        """One ``Controller.step`` (the controller samples the same walk itself)."""
        self.q = self.ctrl.step(self.q, self.refs.forces[self.k], self.k * DT)
        self.k += 1
        return 0, 0

    def joint_positions(self) -> np.ndarray:
        """The command, checked against the recorded references (outside the timing)."""
        self._check(self.k - 1)
        return self.q


def run(refs: References, solver: str | None = None) -> Result:
    """The whole walk with wbc; ``solver="stabilizer-off"`` switches the stabilizer off.

    Raises:
        ValueError: ``solver`` is something else (wbc has no QP solver to choose).
    """
    if solver not in (None, "stabilizer-off"):
        raise ValueError(f"wbc takes --solver stabilizer-off or none, not {solver!r}")
    return drive(WbcPeer(refs, stabilizer=solver != "stabilizer-off"), refs, exposes_split=False)


if __name__ == "__main__":
    peer_main(run, __doc__.splitlines()[0])
