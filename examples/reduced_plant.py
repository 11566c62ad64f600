"""The controller on ``wbc run``'s reduced plant, through the plant protocol.

:class:`wbc.ReducedPlant` is the cart-table plant of ``wbc run`` (ideal servos,
rigid flat feet, the force readings from the ZMP of the kinematic CoM). It has
the operations of the MuJoCo plant (:class:`wbc.plants.PlantProtocol`), so the
loop below would drive either. HOAP-3 starts from ``wbc run``'s settled stance,
walks 6 s with the stabilizer and a 0.5 kg load in its right hand, and the
script prints the fall (none) and the controller's smallest margins.

Run: ``python examples/reduced_plant.py`` (needs only ``pip install .`` from a checkout, no extra).
"""

from __future__ import annotations

import wbc
import wbc.models
from wbc.hoap3 import STANDING_POSTURE
from wbc.plants import PlantProtocol


def walk(plant: PlantProtocol, ctrl: wbc.Controller, duration: float) -> int:
    """Step ``ctrl`` on ``plant`` for ``duration`` seconds or to a fall; the steps done."""
    steps = 0
    while plant.time < duration - 0.5 * plant.dt and plant.check_fall() is None:
        cmd = ctrl.step(plant.q(), plant.fsr_forces(), plant.time)
        plant.set_command(cmd)
        plant.step()
        steps += 1
    return steps


def main(duration: float = 6.0) -> None:
    """Walk for ``duration`` seconds on the reduced plant and print the outcome."""
    model = wbc.Model.from_urdf(wbc.models.path("hoap3.urdf"))
    # As the plant serves it: rigid soles, so no force difference control.
    config = wbc.ReducedPlant.served(wbc.ControllerConfig.from_toml(wbc.models.path("hoap3.toml")))
    start = [STANDING_POSTURE[name] for name in model.joint_names]
    q0 = wbc.ReducedPlant.settled_posture(model, config, start)
    plant = wbc.ReducedPlant(model, config, q0, payload_mass=0.5, payload_link="R_HAND")
    assert isinstance(plant, PlantProtocol)
    ctrl = wbc.Controller(model, config)
    ctrl.set_reference_walk()
    steps = walk(plant, ctrl, duration)
    fall = plant.check_fall()
    tel = ctrl.telemetry()
    outcome = f"fell at {fall.time:.3f} s: {fall.cause}" if fall is not None else "no fall"
    print(f"{steps} steps, {outcome}")
    print(f"smallest margins: Mx {tel['mx_min'] * 1e3:.1f} mm, My {tel['my_min'] * 1e3:.1f} mm")


if __name__ == "__main__":
    main()
