"""The paper's experiments (section 3) as simulation runs, built from scenario files.

Each experiment is a scenario file (:mod:`wbc.scenario`), the same format that
``wbc run`` reads; the shipped ones are ``scenarios/experiments/<robot>/*.toml``
(in the wheel, ``wbc/scenarios/experiments``). :func:`experiment_from` turns a
scenario into an :class:`Experiment` for the MuJoCo plant and refuses, naming
the field, what that plant cannot model. :func:`experiments_for` reads one
robot's files; :data:`EXPERIMENTS` are HOAP-3's. With ``plant="reduced"`` both
check a scenario for the reduced plant instead (:mod:`wbc.sim.reduced`).

With and without the stabilizer the scenario is the same: only the switch
differs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Literal

import numpy as np

from ..robot import Robot, RobotError, load
from ..scenario import EXPERIMENT_ORDER as ORDER
from ..scenario import Disturbances, Scenario, ScenarioError, SensorNoise, experiment_files
from ..scenario import load as load_scenario
from ..scenes import FlatScene, PayloadScene, Scene, SlopeScene, TiltingBoardScene, WithPayload


@dataclass(frozen=True)
class Experiment:
    """One scenario, as the MuJoCo runner takes it.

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
        sensor_noise: Gaussian noise on each force reading the controller gets.
        stabilizer: the scenario's stabilizer (``on``, ``off``, ``paper``), used
            when the command line does not choose one.
        scenario: the scenario file it comes from, if any.
        disturbances: the scenario's disturbances, as the reduced plant takes them
            (the MuJoCo plant's are in ``make_scene`` and ``sensor_noise``).
    """

    name: str
    title: str
    duration: float
    make_scene: Callable[[float], Scene]
    start: Callable[[Any], None]
    params: Mapping[str, object] = field(default_factory=dict)
    amplitude: Callable[[float], float] | None = None
    configure: Callable[[Any], None] | None = None
    sensor_noise: SensorNoise | None = None
    stabilizer: str = "on"
    scenario: Path | None = None
    disturbances: Disturbances = field(default_factory=Disturbances)


def _scene_maker(s: Scenario) -> tuple[Callable[[float], Scene], dict[str, object]]:
    """The scene of ``s`` on the MuJoCo plant, and its parameters for the summary.

    Raises:
        ScenarioError: a disturbance the plant cannot model, naming its field.
    """
    d = s.disturbances
    params: dict[str, object] = {}
    if d.com_offset is not None:
        raise s.error(
            "disturbances.com_offset",
            "the MuJoCo plant cannot move the real CoM off the model's "
            "(use a payload, or wbc run's reduced plant)",
        )
    roll, pitch = d.ground_tilt_deg if d.ground_tilt_deg is not None else (0.0, 0.0)
    base: Callable[[float], Scene] = lambda settle: FlatScene()
    if pitch != 0.0:
        raise s.error(
            "disturbances.ground_tilt_deg",
            f"the MuJoCo plant's tilting board turns about the x axis (a roll) and cannot "
            f"pitch {pitch:g} degrees: give [roll, 0.0]",
        )
    if roll != 0.0:
        if d.slope is not None:
            raise s.error(
                "disturbances.slope",
                "the MuJoCo plant has one ground: a slope or a tilting board, not both",
            )
        ramp = 0.0 if d.tilt_ramp is None else d.tilt_ramp
        if ramp <= 0.0:
            raise s.error(
                "disturbances.tilt_ramp",
                "the MuJoCo plant's board tilts at a finite rate: give tilt_ramp > 0 s",
            )
        delay = 0.0 if d.tilt_start is None else d.tilt_start
        rate, top = abs(roll) / ramp, abs(roll)
        hinge: Literal["left", "right"] = "right" if roll > 0.0 else "left"

        def board(settle: float) -> Scene:
            return TiltingBoardScene(
                rate_deg_s=rate, max_deg=top, start_time=settle + delay, hinge_side=hinge
            )

        base = board
        params.update(tilt_rate_deg_s=rate, tilt_max_deg=top, tilt_delay_s=delay)
    if d.slope is not None:
        slope = d.slope
        base = lambda settle: SlopeScene(start_x=slope.start_x, angle_deg=slope.deg)
        params.update(slope_deg=slope.deg, slope_start_x_m=slope.start_x)
    if d.payload is None:
        return base, params
    p = d.payload
    if p.link is None:
        raise s.error(
            "disturbances.payload.link",
            "the MuJoCo plant welds a payload to a body of the robot: name it with link",
        )
    params.update(payload_kg=p.mass, payload_body=p.link)
    link = p.link

    def loaded(settle: float) -> Scene:
        payload = PayloadScene(mass=p.mass, body=link, offset=p.position)
        scene = base(settle)
        return payload if isinstance(scene, FlatScene) else WithPayload(base=scene, payload=payload)

    return loaded, params


def _sine_amplitude(a0: float, growth: float) -> Callable[[float], float]:
    def amplitude(t: float) -> float:
        return a0 + growth * max(t, 0.0)

    return amplitude


def experiment_from(scenario: Scenario, plant: str = "mujoco") -> Experiment:
    """The :class:`Experiment` that runs ``scenario`` on the MuJoCo plant (or, with
    ``plant="reduced"``, on the reduced plant: :func:`wbc.sim.reduced.check`).

    ``ground_tilt_deg = [roll, 0]`` with ``tilt_start`` and ``tilt_ramp`` is the
    tilting board (``roll / tilt_ramp`` degrees per second up to ``roll``, from the
    settling stance's end plus ``tilt_start``), ``slope`` the slope scene,
    ``payload`` a mass welded to body ``link``, ``sensor_noise`` Gaussian noise on
    each force reading (clipped at 0 N).

    Raises:
        ScenarioError: a field the plant cannot model (on MuJoCo ``com_offset``, a
            pitch of the ground, a payload without ``link``, ...; on the reduced
            plant ``slope``), named.
        ValueError: ``plant`` is neither ``"mujoco"`` nor ``"reduced"``.
    """
    if plant == "reduced":
        from .reduced import check

        make_scene, scene_params = check(scenario)
    elif plant == "mujoco":
        make_scene, scene_params = _scene_maker(scenario)
    else:
        raise ValueError(f"plant must be 'mujoco' or 'reduced', not {plant!r}")
    ref = scenario.reference
    rp = dict(ref.params)
    params: dict[str, object] = {}
    amplitude: Callable[[float], float] | None = None
    if ref.kind == "sine":
        a0, growth, period = rp["amplitude"], rp["growth"], rp["period"]
        params.update(a0=a0, growth_m_s=growth, period_s=period)
        amplitude = _sine_amplitude(a0, growth)

        def start(ctrl: Any) -> None:
            ctrl.set_reference_sine(a0, growth, period)

    elif ref.kind == "walk":

        def start(ctrl: Any) -> None:
            ctrl.set_reference_walk(**rp)

    else:

        def start(ctrl: Any) -> None:
            ctrl.set_reference_stance()

    gains = dict(scenario.gains)
    solver = dict(scenario.solver)
    params.update({f"{k}_gain": v for k, v in gains.items()})
    params.update(solver)
    params.update(scene_params)
    if ref.kind == "walk":
        params.update(rp)
    noise = scenario.disturbances.sensor_noise
    if noise is not None:
        params.update(fsr_noise_n=noise.std_n, fsr_noise_seed=noise.seed)
    configure = None
    if gains or solver:

        def configure(cfg: Any) -> None:
            if gains:
                cfg.gains = gains
            if "feedforward" in solver:
                cfg.feedforward = solver["feedforward"]

    return Experiment(
        name=scenario.name,
        title=scenario.title or scenario.name,
        duration=scenario.duration,
        make_scene=make_scene,
        start=start,
        params=params,
        amplitude=amplitude,
        configure=configure,
        sensor_noise=noise,
        stabilizer=scenario.stabilizer,
        scenario=scenario.file,
        disturbances=scenario.disturbances,
    )


def noise_filter(noise: SensorNoise) -> Callable[[np.ndarray, float], np.ndarray]:
    """An ``fsr_filter`` (:func:`wbc.sim.run_experiment`) adding Gaussian noise of
    ``noise.std_n`` N to each reading, from ``numpy.random.default_rng(noise.seed)``,
    clipped at 0 N."""
    rng = np.random.default_rng(noise.seed)

    def read(fsr: np.ndarray, t: float) -> np.ndarray:
        return np.maximum(fsr + rng.normal(0.0, noise.std_n, size=np.shape(fsr)), 0.0)

    return read


def scenario_robot(scenario: Scenario) -> Robot:
    """The robot a scenario runs on in MuJoCo: its ``robot``, or for ``model`` and
    ``config`` the robot description beside the configuration (``NAME.robot.toml``
    beside ``NAME.toml``) with that model and configuration.

    Raises:
        ScenarioError: no robot description to be found, or a bad one.
    """
    try:
        if scenario.robot is not None:
            return load(scenario.robot)
        beside = scenario.config.with_name(scenario.config.stem + ".robot.toml")
        if not beside.is_file():
            raise scenario.error(
                "config",
                f"the MuJoCo plant needs the robot's description ({beside.name} beside "
                f"{scenario.config.name} has none): name one with robot = ...",
            )
        return load(beside).with_files(urdf=scenario.model, config=scenario.config)
    except RobotError as e:
        raise scenario.error("robot" if scenario.robot else "config", str(e)) from None


def _ordered(names: list[str]) -> list[str]:
    known = [n for n in ORDER if n in names]
    return known + sorted(n for n in names if n not in ORDER)


def experiments_for(robot: Robot, plant: str = "mujoco") -> dict[str, Experiment]:
    """The shipped experiment files of ``robot`` (by its name) as experiments, by name,
    in the paper's order; empty for a robot without files.

    The walking pattern is ``robot``'s ``[sim.walk]`` where a file leaves a walk
    parameter out, so a changed description (``wbc-sim --robot FILE``) walks its
    own pattern.

    On the reduced plant (``plant="reduced"``) the files it cannot run (a slope)
    are left out.

    Raises:
        ScenarioError: a shipped file the MuJoCo plant cannot run.
    """
    files = experiment_files(robot.name)
    out = {}
    for name in _ordered(list(files)):
        scenario = load_scenario(files[name], robot=robot)
        if plant == "reduced" and scenario.disturbances.slope is not None:
            continue
        out[scenario.name] = experiment_from(scenario, plant)
    return out


def _hoap3() -> dict[str, Experiment]:
    try:
        return experiments_for(load("hoap3"))
    except ScenarioError as e:  # pragma: no cover - the shipped files are tested
        raise RuntimeError(f"the shipped experiments do not load: {e}") from None


EXPERIMENTS: dict[str, Experiment] = _hoap3()
"""HOAP-3's experiments by name: the four, in the paper's order, with the
paper-protocol variant of the first, standing and flat walking (the bases of
parameter sweeps)."""
