"""A scenario on the reduced plant (:class:`wbc.ReducedPlant`) from ``wbc-sim``.

``wbc-sim --plant reduced`` runs an experiment through the same loop as on
MuJoCo (:func:`wbc.sim.run_experiment`) with the plant ``wbc run`` uses, set up
as ``wbc run`` sets it up, so that both give the same figures for the same file:
the configuration as the plant serves it (:meth:`wbc.ReducedPlant.served`), the
robot's start posture settled by 1000 periods of the stance, no settling time in
the loop, and the scenario's disturbances (``com_offset``, ``payload``,
``ground_tilt_deg`` as a ZMP bias, ``sensor_noise`` from the plant's own seeded
generator). The reduced plant has a flat ground: a ``slope`` is refused.
"""

from __future__ import annotations

from typing import Any, Callable

from ..scenario import Disturbances, Scenario
from ..scenes import FlatScene, Scene


def check(scenario: Scenario) -> tuple[Callable[[float], Scene], dict[str, object]]:
    """The scene maker and summary parameters of ``scenario`` on the reduced plant.

    The scene is a flat one, unused by the plant; the parameters are the
    disturbances as given.

    Raises:
        ScenarioError: a ``slope``, which the reduced plant's flat ground cannot model.
    """
    d = scenario.disturbances
    if d.slope is not None:
        raise scenario.error(
            "disturbances.slope",
            "the reduced plant has a flat ground and cannot model a slope; "
            "run this scenario on the MuJoCo plant (--plant mujoco)",
        )
    params: dict[str, object] = {}
    if d.com_offset is not None:
        params["com_offset_m"] = list(d.com_offset)
    if d.payload is not None:
        params.update(payload_kg=d.payload.mass, payload_body=d.payload.link)
    if d.ground_tilt_deg is not None:
        params.update(
            ground_tilt_deg=list(d.ground_tilt_deg),
            tilt_start_s=d.tilt_start or 0.0,
            tilt_ramp_s=d.tilt_ramp or 0.0,
        )
    return lambda settle: FlatScene(), params


def build(model: Any, cfg: Any, start: Any, disturbances: Disturbances) -> Any:
    """The reduced plant of a run: ``start`` (joint positions in the model's order)
    settled by the stance with ``cfg`` as ``wbc run`` settles it, and the
    scenario's ``disturbances``.

    Args:
        model: the controller's :class:`wbc.Model`.
        cfg: the run's :class:`wbc.ControllerConfig`, as the plant serves it.
        start: the robot's start posture [rad].
        disturbances: the scenario's ``[disturbances]``.

    Raises:
        wbc.ConfigError: a payload link the model does not have, named.
    """
    import wbc

    q0 = wbc.ReducedPlant.settled_posture(model, cfg, start)
    d = disturbances
    kwargs: dict[str, Any] = {}
    if d.com_offset is not None:
        kwargs["com_offset"] = d.com_offset
    if d.payload is not None:
        kwargs.update(
            payload_mass=d.payload.mass,
            payload_position=d.payload.position,
            payload_link=d.payload.link,
        )
    if d.ground_tilt_deg is not None:
        kwargs.update(
            ground_tilt_deg=d.ground_tilt_deg,
            tilt_start=d.tilt_start or 0.0,
            tilt_ramp=d.tilt_ramp or 0.0,
        )
    if d.sensor_noise is not None:
        kwargs.update(noise_std=d.sensor_noise.std_n, noise_seed=d.sensor_noise.seed)
    return wbc.ReducedPlant(model, cfg, q0, **kwargs)
