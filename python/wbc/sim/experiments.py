"""The paper's four experiments (section 3) as simulation scenarios.

Each :class:`Experiment` names a scene, how long it runs after the settling
stance, and the reference it hands the controller once settled. With and
without the stabilizer the scenario is the same: only the switch differs.
The walking pattern and the payload are the robot's (``[sim.walk]`` and
``[sim.payload]`` of its description): :func:`experiments_for` builds the
experiments of one robot, :data:`EXPERIMENTS` are HOAP-3's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Callable

from ..robot import Robot, load
from ..scenes import FlatScene, PayloadScene, Scene, SlopeScene, TiltingBoardScene

SINE_GROWTH = 0.01
"""Growth of the CoM sine amplitude in experiment 1 [m/s]."""
SINE_PERIOD = 1.5
"""Period of the CoM sine in experiment 1 [s] (the paper's value)."""

TILT_RATE_DEG_S = 1.0
"""Tilt rate of the board in experiment 2 [deg/s]."""
TILT_MAX_DEG = 12.0
"""Final tilt of the board in experiment 2 [deg]."""
TILT_DELAY = 1.0
"""Time between the end of the settling stance and the start of the tilt [s]."""


@dataclass(frozen=True)
class Experiment:
    """One scenario.

    Attributes:
        name: command-line name (``stability``, ``slope``, ...).
        title: one-line description for tables and plots.
        duration: default run time after the settling stance [s].
        make_scene: builds the scene, given the settling time [s].
        start: sets the experiment's reference on the controller (called once,
            when the settling stance ends).
        params: the scenario's parameters, copied into the summary.
        amplitude: for the growing sine, the commanded CoM amplitude [m] as a
            function of the time since the reference started [s].
        configure: changes the protocol makes to the controller configuration,
            the same with and without the stabilizer (``None``: the file's).
    """

    name: str
    title: str
    duration: float
    make_scene: Callable[[float], Scene]
    start: Callable[[Any], None]
    params: Mapping[str, object] = field(default_factory=dict)
    amplitude: Callable[[float], float] | None = None
    configure: Callable[[Any], None] | None = None


PAPER_COM_GAIN = 0.0005
"""CoM task gain of the paper-protocol stability run (a 2 s time constant at 1 kHz)."""


def _paper_protocol(cfg: Any) -> None:
    """The paper's experiment 1 as its numbers suggest: a slow CoM task, no feedforward."""
    cfg.gains = {"com": PAPER_COM_GAIN}
    cfg.feedforward = False


def _start_sine(ctrl: Any) -> None:
    ctrl.set_reference_sine(0.0, SINE_GROWTH, SINE_PERIOD)


def _start_stance(ctrl: Any) -> None:
    ctrl.set_reference_stance()


def _flat(settle: float) -> Scene:
    return FlatScene()


def _board(settle: float) -> Scene:
    return TiltingBoardScene(
        rate_deg_s=TILT_RATE_DEG_S, max_deg=TILT_MAX_DEG, start_time=settle + TILT_DELAY
    )


def _slope(settle: float) -> Scene:
    return SlopeScene()


def _sine_amplitude(t: float) -> float:
    return SINE_GROWTH * max(t, 0.0)


def experiments_for(robot: Robot) -> dict[str, Experiment]:
    """The experiments with ``robot``'s walking pattern and payload, by name.

    The walking experiments need ``[sim.walk]``; the payload experiment needs
    ``[sim.payload]`` (``body``, ``mass``); without them they are left out.
    """
    walk = dict(robot.sim.walk)
    payload = dict(robot.sim.payload)

    def start_walk(ctrl: Any) -> None:
        ctrl.set_reference_walk(**walk)

    def payload_scene(settle: float) -> Scene:
        return PayloadScene(mass=float(payload["mass"]), body=str(payload["body"]))

    experiments = (
        Experiment(
            name="stability",
            title="Exp. 1: CoM sine of growing amplitude, feet fixed, until the fall",
            duration=40.0,
            make_scene=_flat,
            start=_start_sine,
            params={"a0": 0.0, "growth_m_s": SINE_GROWTH, "period_s": SINE_PERIOD},
            amplitude=_sine_amplitude,
        ),
        Experiment(
            name="stability-paper",
            title="Exp. 1, paper protocol: slow CoM task (gain 0.0005), no feedforward",
            duration=40.0,
            make_scene=_flat,
            start=_start_sine,
            params={
                "a0": 0.0,
                "growth_m_s": SINE_GROWTH,
                "period_s": SINE_PERIOD,
                "com_gain": PAPER_COM_GAIN,
                "feedforward": False,
            },
            amplitude=_sine_amplitude,
            configure=_paper_protocol,
        ),
        Experiment(
            name="slope",
            title="Exp. 2: standing on a board tilting slowly to 12 degrees",
            duration=TILT_DELAY + TILT_MAX_DEG / TILT_RATE_DEG_S + 3.0,
            make_scene=_board,
            start=_start_stance,
            params={
                "tilt_rate_deg_s": TILT_RATE_DEG_S,
                "tilt_max_deg": TILT_MAX_DEG,
                "tilt_delay_s": TILT_DELAY,
            },
        ),
        Experiment(
            name="walk-slope",
            title="Exp. 3: walking onto a 5 degree slope",
            # The feet reach the slope 18 s after the walk starts: 22 s on it.
            duration=40.0,
            make_scene=_slope,
            start=start_walk,
            params={"slope_deg": 5.0, "slope_start_x_m": 0.30, **walk},
        ),
        Experiment(
            name="walk-payload",
            title=f"Exp. 4: walking with {payload.get('mass', 0.0):g} kg on the right hand",
            duration=20.0,
            make_scene=payload_scene,
            start=start_walk,
            params={
                "payload_kg": payload.get("mass"),
                "payload_body": payload.get("body"),
                **walk,
            },
        ),
        Experiment(
            name="stand",
            title="Standing on flat ground for 10 s",
            duration=10.0,
            make_scene=_flat,
            start=_start_stance,
        ),
        Experiment(
            name="walk",
            title="Walking on flat ground for 60 s",
            duration=60.0,
            make_scene=_flat,
            start=start_walk,
            params=dict(walk),
        ),
    )
    needs = {"walk-slope": walk, "walk-payload": payload, "walk": walk}
    return {e.name: e for e in experiments if needs.get(e.name, True)}


EXPERIMENTS: dict[str, Experiment] = experiments_for(load("hoap3"))
"""HOAP-3's experiments by name: the four, in the paper's order, with the
paper-protocol variant of the first, standing and flat walking (the bases of
parameter sweeps)."""
