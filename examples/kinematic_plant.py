"""The controller on a kinematic plant: the robot goes exactly where it is commanded.

The loop every integration has: read joints and force sensors, ``step``, send the
command. Here the "robot" applies the command perfectly and the feet carry half
the weight each (fixed readings, so the stabilizer is off), so the run shows the
kinematic controller alone: HOAP-3 settles into the
stance for 1 s (the CoM moves to the centre of the feet), then sways its CoM
along a sine of 1 cm for 2 s at 1 kHz, and the script prints how closely the
CoM followed the sway.

Run: ``python examples/kinematic_plant.py`` (needs only ``pip install .``
from a checkout, no extra).
"""

from __future__ import annotations

import numpy as np
import wbc
import wbc.models
from wbc.hoap3 import STANDING_POSTURE

G = 9.81


SETTLE = 1.0
"""Stance before the sway [s]."""


def main(duration: float = 3.0) -> float:
    """Run the loop for ``duration`` seconds; return the largest CoM error of the sway [m]."""
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    config = wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml"))
    # The readings below stay put while the CoM sways, which a real robot's would
    # not: the stabilizer would rightly act on them, so it is off here.
    config.stabilizer_enabled = False
    ctrl = wbc.Controller(model, config)
    q = np.array([STANDING_POSTURE[name] for name in model.joint_names])
    # Both soles flat and loaded evenly: each FSR carries an eighth of the weight.
    forces = np.full((2, 4), model.total_mass * G / 8)

    worst = 0.0
    steps = round(duration / config.dt)
    sway = round(SETTLE / config.dt)
    for i in range(steps):
        if i == sway:  # the first step captured the stance; now sway about it.
            ctrl.set_reference_sine(a0=0.01, growth=0.0, period=1.5)
        q = ctrl.step(q, forces, i * config.dt)  # the kinematic plant: q follows the command
        tel = ctrl.telemetry()
        if i >= sway:
            worst = max(worst, float(np.linalg.norm(tel["com"] - tel["com_desired"])))
    print(f"{steps} steps of {config.dt * 1e3:g} ms, a 1 cm CoM sine after {SETTLE:g} s of stance")
    print(f"largest CoM tracking error during the sway: {worst * 1e3:.3f} mm")
    return worst


if __name__ == "__main__":
    main()
