"""The parameters a sweep can vary, and how each one changes a run.

Every parameter is honest about what the plant does with it:

* ``push_impulse`` [N s], ``push_direction`` [deg, 0 forward (+x), 90 left
  (+y)], ``push_time`` [s after the settling stance], ``push_duration`` [s]:
  a horizontal force of ``impulse / duration`` on the centre of mass of the
  robot's root body (``sim.root`` of its description: HOAP-3's WAIST) for
  ``duration`` (a whole number of 1 ms steps);
* ``slope_deg`` [deg]: the angle of the slope of ``walk-slope`` or the final
  tilt of the board of ``slope`` (other scenes have no slope);
* ``payload_kg`` [kg] and ``payload_hand`` (``right`` / ``left``): a cube
  welded to that hand, in any scene (``walk-payload``'s own payload replaced);
* ``fsr_noise`` [N] (Gaussian, per channel and step), ``fsr_bias`` [N] (every
  channel), ``fsr_dropout`` (a dead channel, ``L0``..``L3``, ``R0``..``R3``,
  or ``none``), ``sensor_delay_ms`` [ms]: what the controller reads of the 8
  FSRs (readings stay >= 0); fall and foot-edge detection keep the truth;
* ``servo_stiffness``: the position gain of every servo times this factor
  (damping kept);
* ``friction``: the sliding friction coefficient of every contact.

Left out, because the plant has no honest model of them: joint encoder noise
(the controller runs on its own command by default), motor heating, backlash,
and a push on another body than the root.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Callable, Union

import numpy as np

from ..experiments import Experiment

Value = Union[float, int, str]

FSR_CHANNELS = tuple(f"{side}{ch}" for side in "LR" for ch in range(4))
"""FSR channel names: left sole ch0..3, right sole ch0..3 (rows of ``fsr_forces``)."""
SLOPED = ("walk-slope", "slope")
"""Experiments whose scene has a slope angle."""


@dataclass(frozen=True)
class Parameter:
    """One variable of a sweep.

    Attributes:
        name: the key in a sweep file and the table's column.
        kind: ``float``, ``int`` or ``str``.
        unit: unit, for plots and tables.
        default: the value a run has when the sweep does not set it (neutral).
        low: smallest allowed value (numbers), inclusive.
        choices: allowed values (strings).
        experiments: experiments it applies to (``None``: every one).
    """

    name: str
    kind: type
    unit: str
    default: Value
    low: float | None = None
    choices: tuple[str, ...] | None = None
    experiments: tuple[str, ...] | None = None

    def check(self, value: Any) -> str | None:
        """Why ``value`` is not allowed, or ``None``."""
        if self.kind is str:
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                return f"must be one of {list(self.choices or ())}, got {value!r}"
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"must be a number, got {value!r}"
        if self.kind is int and not float(value).is_integer():
            return f"must be a whole number, got {value!r}"
        if not math.isfinite(float(value)):
            return f"must be finite, got {value!r}"
        if self.low is not None and value < self.low:
            return f"must be >= {self.low:g}, got {value!r}"
        return None

    def convert(self, value: Any) -> Value:
        """``value`` (already checked) as this parameter's kind."""
        return self.kind(value)  # type: ignore[no-any-return]


PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter("push_impulse", float, "N s", 0.0, low=0.0),
        Parameter("push_direction", float, "deg", 0.0),
        Parameter("push_time", float, "s", 1.0, low=0.0),
        Parameter("push_duration", float, "s", 0.1, low=0.001),
        Parameter("slope_deg", float, "deg", 0.0, experiments=SLOPED),
        Parameter("payload_kg", float, "kg", 0.0, low=0.0),
        Parameter("payload_hand", str, "", "right", choices=("right", "left")),
        Parameter("fsr_noise", float, "N", 0.0, low=0.0),
        Parameter("fsr_bias", float, "N", 0.0),
        Parameter("fsr_dropout", str, "", "none", choices=("none", *FSR_CHANNELS)),
        Parameter("sensor_delay_ms", int, "ms", 0, low=0),
        Parameter("servo_stiffness", float, "", 1.0, low=1e-3),
        Parameter("friction", float, "", 1.0, low=1e-3),
    )
}
"""Every parameter a sweep can vary, by name."""


@dataclass
class Perturbation:
    """What a run's parameters change, as :func:`wbc.sim.run_experiment` arguments."""

    experiment: Experiment
    hook: Callable[[Any], None] | None
    plant_setup: Callable[[Any], None] | None
    fsr_filter: Callable[[np.ndarray, float], np.ndarray] | None


def _scene_maker(exp: Experiment, p: Mapping[str, Value]) -> Callable[[float], Any]:
    from ...scenes import PayloadScene, SlopeScene, TiltingBoardScene, WithPayload

    slope = p.get("slope_deg")
    mass = float(p.get("payload_kg", 0.0))
    hand = "L_HAND" if p.get("payload_hand", "right") == "left" else "R_HAND"
    payload_set = "payload_kg" in p or "payload_hand" in p

    def make(settle: float) -> Any:
        scene = exp.make_scene(settle)
        if slope is not None and isinstance(scene, SlopeScene):
            scene = dataclasses.replace(scene, angle_deg=float(slope))
        elif slope is not None and isinstance(scene, TiltingBoardScene):
            scene = dataclasses.replace(scene, max_deg=float(slope))
        if not payload_set:
            return scene
        if isinstance(scene, PayloadScene):
            if "payload_kg" not in p:
                mass_here = scene.mass
            else:
                mass_here = mass
            if mass_here <= 0.0:
                from ...scenes import FlatScene

                return FlatScene()
            return dataclasses.replace(scene, mass=mass_here, body=hand)
        if mass <= 0.0:
            return scene
        return WithPayload(base=scene, payload=PayloadScene(mass=mass, body=hand))

    return make


def _push_hook(p: Mapping[str, Value], start: float) -> Callable[[Any], None] | None:
    from ...plant import DT

    impulse = float(p.get("push_impulse", 0.0))
    if impulse <= 0.0:
        return None
    duration = float(p.get("push_duration", PARAMETERS["push_duration"].default))
    n = max(1, round(duration / DT))
    force = impulse / (n * DT)
    a = math.radians(float(p.get("push_direction", 0.0)))
    f = (force * math.cos(a), force * math.sin(a), 0.0)
    # The hook runs after step k (time k DT); a force set then acts during step k + 1.
    first = round((start + float(p.get("push_time", PARAMETERS["push_time"].default))) / DT)

    def hook(info: Any) -> None:
        if info.step == first:
            info.plant.apply_external_force(info.plant.robot.sim.root, f)
        elif info.step == first + n:
            info.plant.clear_external_forces()

    return hook


def _plant_setup(p: Mapping[str, Value]) -> Callable[[Any], None] | None:
    stiffness = float(p.get("servo_stiffness", 1.0))
    friction = p.get("friction")
    if stiffness == 1.0 and friction is None:
        return None

    def setup(plant: Any) -> None:
        m = plant.model
        if stiffness != 1.0:
            # Position servos: force = kp (ctrl - q) - kv qd, gainprm[0] = kp, biasprm[1] = -kp.
            m.actuator_gainprm[:, 0] *= stiffness
            m.actuator_biasprm[:, 1] *= stiffness
        if friction is not None:
            # A contact takes the larger coefficient of its two geoms: set every geom.
            m.geom_friction[:, 0] = float(friction)

    return setup


def _fsr_filter(
    p: Mapping[str, Value], seed: int
) -> Callable[[np.ndarray, float], np.ndarray] | None:
    noise = float(p.get("fsr_noise", 0.0))
    bias = float(p.get("fsr_bias", 0.0))
    dropout = str(p.get("fsr_dropout", "none"))
    delay = int(p.get("sensor_delay_ms", 0))
    if noise == 0.0 and bias == 0.0 and dropout == "none" and delay == 0:
        return None
    rng = np.random.default_rng(seed)
    dead = FSR_CHANNELS.index(dropout) if dropout != "none" else None
    line: deque[np.ndarray] = deque(maxlen=delay + 1)

    def read(fsr: np.ndarray, t: float) -> np.ndarray:
        line.append(np.array(fsr, dtype=float))
        out = line[0].copy()  # the reading of max(0, k - delay) steps ago
        if bias != 0.0:
            out += bias
        if noise > 0.0:
            out += rng.normal(0.0, noise, size=out.shape)
        if dead is not None:
            out.reshape(-1)[dead] = 0.0
        return np.maximum(out, 0.0)

    return read


def applicable(name: str, experiment: str) -> bool:
    """Whether parameter ``name`` means something for ``experiment``."""
    exps = PARAMETERS[name].experiments
    return exps is None or experiment in exps


def perturbation(
    exp: Experiment, params: Mapping[str, Value], seed: int, settle: float
) -> Perturbation:
    """The changes a run with ``params`` makes to ``exp`` (``seed`` drives the FSR noise)."""
    unknown = sorted(set(params) - set(PARAMETERS))
    if unknown:
        raise ValueError(f"unknown sweep parameters: {unknown}")
    changed = dataclasses.replace(exp, make_scene=_scene_maker(exp, params))
    return Perturbation(
        experiment=changed,
        hook=_push_hook(params, settle),
        plant_setup=_plant_setup(params),
        fsr_filter=_fsr_filter(params, seed),
    )
