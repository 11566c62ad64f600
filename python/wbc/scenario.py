"""Scenario files: one TOML format read by ``wbc run`` (Rust, the reduced plant)
and ``wbc-sim`` (Python, the MuJoCo plant).

This module reads and checks a file as the Rust reader does
(``crates/wbc-cli/src/run/scenario.rs``: the same fields, defaults, ranges and
errors); :func:`wbc.sim.experiments.experiment_from` turns a scenario into a
MuJoCo run and refuses what that plant cannot model. The paper's experiments
are such files, shipped in the package (:func:`experiment_files`). The schema
is in ``docs/scenarios.md``.

>>> import wbc.scenario
>>> s = wbc.scenario.load(wbc.scenario.experiment_files("hoap3")["stability"])
>>> s.name, s.duration, s.reference.kind, s.reference.params["growth"]
('stability', 40.0, 'sine', 0.01)
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python < 3.11
    import tomli as tomllib

__all__ = [
    "EXPERIMENT_ORDER",
    "WALK_DEFAULTS",
    "Disturbances",
    "Payload",
    "Reference",
    "Scenario",
    "ScenarioError",
    "SensorNoise",
    "Slope",
    "experiment_files",
    "load",
    "parse",
]

_WALK_KEYS = (
    "step_length",
    "step_height",
    "period",
    "double_support",
    "start_ramp",
    "com_sway",
    "com_drop",
)


def _walk_defaults() -> Mapping[str, float]:
    """The walk parameters of ``Controller.set_reference_walk``, read from its signature."""
    import inspect

    from ._wbc import Controller

    params = inspect.signature(Controller.set_reference_walk).parameters
    return {k: float(params[k].default) for k in _WALK_KEYS}


WALK_DEFAULTS: Mapping[str, float] = _walk_defaults()
"""The library's walk parameters (``wbc_core::reference::WalkParams::default()``, the
defaults of ``Controller.set_reference_walk``): a walk's parameters when neither
the scenario nor its robot's ``[sim.walk]`` gives them."""

EXPERIMENT_ORDER = (
    "stability",
    "stability-paper",
    "slope",
    "walk-slope",
    "walk-payload",
    "walk",
    "stand",
)
"""The shipped experiments in the paper's order, then standing."""

MAX_NAME = 128
"""Longest scenario name: an output folder's name with room for ``-paper``."""

STABILIZERS = ("on", "off", "paper")
"""Values of a scenario's ``stabilizer`` (besides ``true`` and ``false``)."""

_TOP = (
    "name",
    "title",
    "duration",
    "model",
    "config",
    "robot",
    "stabilizer",
    "reference",
    "gains",
    "solver",
    "disturbances",
)
_GAINS = ("relative_feet_pose", "com", "body_orientation", "joint_limits")
_SOLVER = ("feedforward",)
_DISTURBANCES = (
    "com_offset",
    "payload",
    "ground_tilt_deg",
    "tilt_start",
    "tilt_ramp",
    "sensor_noise",
    "slope",
)
_SINE = ("amplitude", "period", "growth")
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


class ScenarioError(ValueError):
    """A scenario file that cannot be used. ``str()`` is one line,
    ``scenario FILE[:LINE]: field `FIELD`: message``, the form of ``wbc run``.

    Attributes:
        file: the scenario file.
        line: 1-based line of the field, when it has one.
        field: dotted name of the field, when the error is about one.
        message: what is wrong.
    """

    def __init__(self, file: Path, field: str | None, message: str, line: int | None) -> None:
        self.file = file
        self.field = field
        self.message = message
        self.line = line
        place = f":{line}" if line is not None else ""
        named = f": field `{field}`" if field else ""
        super().__init__(f"scenario {file}{place}{named}: {' '.join(message.split())}")


@dataclass(frozen=True)
class Payload:
    """A mass fixed to the robot: ``mass`` [kg] at ``position`` [m] in the frame of
    ``link`` (in the right-foot frame without one)."""

    mass: float
    position: tuple[float, float, float]
    link: str | None = None


@dataclass(frozen=True)
class SensorNoise:
    """Gaussian noise of standard deviation ``std_n`` [N] on each force reading,
    drawn from a generator seeded with ``seed``."""

    std_n: float
    seed: int


@dataclass(frozen=True)
class Slope:
    """A ramp up in the ground along +x, ``deg`` degrees, starting ``start_x`` [m]
    ahead of the robot's feet, then a level plateau."""

    deg: float
    start_x: float


@dataclass(frozen=True)
class Disturbances:
    """The ``[disturbances]`` table; ``None``: not given.

    Attributes:
        com_offset: the real CoM's offset from the model's [m].
        payload: a mass fixed to the robot.
        ground_tilt_deg: ground roll and pitch [deg], reached over ``tilt_ramp``.
        tilt_start: when the tilt starts, from the reference's start [s].
        tilt_ramp: how long the tilt takes to reach ``ground_tilt_deg`` [s].
        sensor_noise: noise on the force readings.
        slope: a ramp in the ground.
    """

    com_offset: tuple[float, float, float] | None = None
    payload: Payload | None = None
    ground_tilt_deg: tuple[float, float] | None = None
    tilt_start: float | None = None
    tilt_ramp: float | None = None
    sensor_noise: SensorNoise | None = None
    slope: Slope | None = None


@dataclass(frozen=True)
class Reference:
    """The ``[reference]`` table: its ``kind`` (``stance``, ``sine``, ``walk``) and
    every parameter of that kind, defaults filled in."""

    kind: str = "stance"
    params: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Scenario:
    """A scenario file, checked, with its paths resolved.

    Attributes:
        name: output folder name.
        title: one line for tables and plots (``None``: not given).
        file: the scenario file.
        duration: how long the reference runs [s].
        model: the URDF (``robot``'s when the file names one).
        config: the controller configuration.
        robot: the robot description, when the file names one.
        stabilizer: ``on``, ``off`` or ``paper``.
        reference: the reference and its parameters.
        gains: task gain overrides by task name.
        solver: solver overrides (``feedforward``).
        disturbances: the disturbances.
        text: the file's text (to cite lines in errors).
    """

    name: str
    title: str | None
    file: Path
    duration: float
    model: Path
    config: Path
    robot: Path | None
    stabilizer: str
    reference: Reference
    gains: Mapping[str, float]
    solver: Mapping[str, bool]
    disturbances: Disturbances
    text: str = field(default="", repr=False, compare=False)

    def error(self, field_: str, message: str) -> ScenarioError:
        """A :class:`ScenarioError` about ``field_`` of this file, at its line."""
        return _error(self.file, self.text, field_, message)


def _error(file: Path, text: str, field_: str | None, message: str) -> ScenarioError:
    from .sim.inputs import toml_field_line

    # The field's own line, else its table's (a key left out).
    line = toml_field_line(text, field_, indexed=True) if field_ else None
    return ScenarioError(file, field_, message, line if line is not None else 1)


class _Checker:
    def __init__(self, file: Path, text: str) -> None:
        self.file = file
        self.text = text

    def fail(self, field_: str | None, message: str) -> ScenarioError:
        return _error(self.file, self.text, field_, message)

    def table(self, doc: Any, name: str, known: tuple[str, ...]) -> dict[str, Any]:
        if not isinstance(doc, dict):
            raise self.fail(name, "must be a table")
        for k in doc:
            if k not in known:
                raise self.fail(
                    f"{name}.{k}" if name else k, f"unknown field (known: {', '.join(known)})"
                )
        return doc

    def number(
        self, doc: Mapping[str, Any], key: str, name: str, ok: Any = None, expected: str = ""
    ) -> float:
        v = doc[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(name, f"{v!r} is not a number")
        x = float(v)
        if not math.isfinite(x) or (ok is not None and not ok(x)):
            raise self.fail(name, f"{x:g} is out of range: {expected}")
        return x

    def numbers(self, doc: Mapping[str, Any], key: str, name: str, n: int) -> tuple[float, ...]:
        v = doc[key]
        if not isinstance(v, list) or len(v) != n:
            raise self.fail(name, f"must be an array of exactly {n} numbers")
        if any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v):
            raise self.fail(name, f"must be an array of exactly {n} numbers")
        return tuple(float(x) for x in v)

    def string(self, doc: Mapping[str, Any], key: str, name: str) -> str:
        v = doc[key]
        if not isinstance(v, str):
            raise self.fail(name, f"{v!r} is not a string")
        return v

    def path(self, doc: Mapping[str, Any], key: str) -> Path:
        p = self.file.parent / self.string(doc, key, key)
        if not p.exists():
            raise self.fail(key, f"cannot read {p}: no such file")
        if not p.is_file():
            raise self.fail(key, f"{p} is not a file")
        return p


def load(file: str | Path, *, robot: Any = None) -> Scenario:
    """Read and check the scenario file ``file``.

    ``robot``, a loaded :class:`wbc.robot.Robot`, runs the scenario on that robot
    instead of the file's (``wbc-sim NAME --robot FILE``): its URDF, configuration
    and ``[sim.walk]``. The file must then name a robot, not a model and config.

    Raises:
        ScenarioError: the file cannot be read, is not TOML, or a field is missing,
            unknown, of the wrong type or out of range; the message names the file,
            the line and the field.
    """
    path = Path(file)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(path, None, f"cannot read the file: {e}", None) from None
    return parse(text, path, robot=robot)


def parse(text: str, file: str | Path, *, robot: Any = None) -> Scenario:
    """Parse and check ``text``, the contents of the scenario file ``file`` (the base
    of its relative paths); ``robot`` as in :func:`load`.

    Raises:
        ScenarioError: as :func:`load`.
    """
    path = Path(file)
    c = _Checker(path, text)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"line (\d+)", str(e))
        raise ScenarioError(path, None, str(e), int(m.group(1)) if m else None) from None
    c.table(doc, "", _TOP)
    for key in ("name", "duration"):
        if key not in doc:
            raise ScenarioError(path, key, f"missing field `{key}`", 1)
    name = c.string(doc, "name", "name")
    if not _NAME.match(name) or name in (".", "..") or len(name) > MAX_NAME:
        raise c.fail(
            "name",
            f"{name!r} cannot name an output folder: use at most {MAX_NAME} letters, "
            "digits, '_', '-' and '.'",
        )
    title = c.string(doc, "title", "title") if "title" in doc else None
    duration = c.number(
        doc, "duration", "duration", lambda x: 0.0 < x <= 86_400.0, "above 0 s, at most one day"
    )
    model, config, description, walk = _robot_or_files(c, doc, robot)
    stabilizer = _stabilizer(c, doc.get("stabilizer", "on"))
    reference = _reference(c, doc.get("reference"), walk)
    gains: dict[str, float] = {}
    if "gains" in doc:
        g = c.table(doc["gains"], "gains", _GAINS)
        for k in g:
            gains[k] = c.number(
                g,
                k,
                f"gains.{k}",
                lambda x: 0.0 <= x <= 1.0,
                "a gain is a share of the error per period, 0 to 1",
            )
    solver: dict[str, bool] = {}
    if "solver" in doc:
        s = c.table(doc["solver"], "solver", _SOLVER)
        if "feedforward" in s:
            if not isinstance(s["feedforward"], bool):
                raise c.fail("solver.feedforward", f"{s['feedforward']!r} is not a bool")
            solver["feedforward"] = s["feedforward"]
    disturbances = _disturbances(c, doc.get("disturbances", {}))
    _check_payload_link(c, model, disturbances.payload)
    return Scenario(
        name=name,
        title=title,
        file=path,
        duration=duration,
        model=model,
        config=config,
        robot=description,
        stabilizer=stabilizer,
        reference=reference,
        gains=gains,
        solver=solver,
        disturbances=disturbances,
        text=text,
    )


def _robot_or_files(
    c: _Checker, doc: Mapping[str, Any], given: Any
) -> tuple[Path, Path, Path | None, dict[str, float]]:
    both = "give either `robot` (a robot description) or `model` and `config`, not both"
    missing = "missing: give `robot` (a robot description), or `model` and `config`"
    if "robot" in doc:
        for key in ("model", "config"):
            if key in doc:
                raise c.fail(key, both)
        from . import robot as robots

        description = c.path(doc, "robot")
        try:
            bot = robots.load(description) if given is None else given
        except robots.RobotError as e:
            raise c.fail("robot", f"robot description: {e}") from None
        description = bot.path
        walk = {**WALK_DEFAULTS}
        for key, value in bot.sim.walk.items():
            if key not in WALK_DEFAULTS:
                raise c.fail(
                    "robot",
                    f"robot description {description}: field `sim.walk.{key}`: unknown "
                    f"(known: {', '.join(WALK_DEFAULTS)})",
                )
            walk[key] = float(value)
        return bot.urdf, bot.config, description, walk
    if given is not None:
        raise c.fail("robot", "this file names a model and a config, not a robot to replace")
    if "model" not in doc:
        raise ScenarioError(c.file, "robot" if "config" not in doc else "model", missing, 1)
    if "config" not in doc:
        raise ScenarioError(c.file, "config", missing, 1)
    return c.path(doc, "model"), c.path(doc, "config"), None, {**WALK_DEFAULTS}


def _stabilizer(c: _Checker, value: Any) -> str:
    if value is True:
        return "on"
    if value is False:
        return "off"
    if isinstance(value, str) and value in STABILIZERS:
        return value
    raise c.fail(
        "stabilizer", f'{value!r} is not a stabilizer: true, false, "on", "off" or "paper"'
    )


def _reference_ranges() -> dict[str, tuple[Any, str]]:
    """Each reference parameter's test and range as the error writes it: the bounds
    of the compiled core (``REFERENCE_BOUNDS``), which ``Controller.set_reference_walk``
    applies too."""
    from ._wbc import REFERENCE_BOUNDS

    def within(lo: float, hi: float, closed: bool) -> Any:
        return lambda x: lo <= x <= hi if closed else lo <= x < hi

    return {
        name: (within(lo, hi, closed), expected)
        for name, (lo, hi, closed, expected) in REFERENCE_BOUNDS.items()
    }


def _reference(c: _Checker, raw: Any, walk: Mapping[str, float]) -> Reference:
    if raw is None:
        return Reference("stance", {})
    r = c.table(raw, "reference", ("kind", *_SINE, *WALK_DEFAULTS))
    if "kind" not in r:
        raise c.fail("reference.kind", "missing field `kind`")
    kind = r["kind"]
    if kind not in ("stance", "sine", "walk"):
        raise c.fail(
            "reference.kind", f"unknown variant {kind!r}, expected `stance`, `sine` or `walk`"
        )
    allowed = {"stance": (), "sine": _SINE, "walk": tuple(WALK_DEFAULTS)}[kind]
    for key in r:
        if key != "kind" and key not in allowed:
            expected = (
                f"its parameters are {', '.join(allowed)}" if allowed else "it takes no parameters"
            )
            raise c.fail(f"reference.{key}", f'not a parameter of kind "{kind}": {expected}')
    ranges = _reference_ranges()
    defaults = {
        "stance": {},
        "sine": {"amplitude": 0.01, "period": 1.5, "growth": 0.0},
        "walk": dict(walk),
    }[kind]
    params = dict(defaults)
    for key in allowed:
        ok, expected = ranges[key]
        if key in r:
            params[key] = c.number(r, key, f"reference.{key}", ok, expected)
        elif key in params and not ok(params[key]):
            # A robot's [sim.walk] default obeys the same bounds (as `wbc run`).
            raise c.fail(
                f"reference.{key}",
                f"{params[key]:g} (the robot description's [sim.walk] default) is out of "
                f"range: {expected}",
            )
    return Reference(kind, params)


def _offset(x: float) -> bool:
    """A CoM offset or payload position entry: finite, at most 1e4 m (the plants' bounds
    on masses, noise and times are the file's too, so that the file is refused, not the
    run)."""
    return math.isfinite(x) and abs(x) <= 1e4


def _disturbances(c: _Checker, raw: Any) -> Disturbances:
    d = c.table(raw, "disturbances", _DISTURBANCES)
    out: dict[str, Any] = {}
    if "com_offset" in d:
        out["com_offset"] = c.numbers(d, "com_offset", "disturbances.com_offset", 3)
        if not all(_offset(x) for x in out["com_offset"]):
            raise c.fail("disturbances.com_offset", "values must be finite, at most 1e4 m")
    if "payload" in d:
        p = c.table(d["payload"], "disturbances.payload", ("mass", "position", "link"))
        for key in ("mass", "position"):
            if key not in p:
                raise c.fail(f"disturbances.payload.{key}", f"missing field `{key}`")
        mass = c.number(
            p,
            "mass",
            "disturbances.payload.mass",
            lambda x: 0.0 < x <= 1e6,
            "above 0 kg, at most 1e6 kg",
        )
        position = c.numbers(p, "position", "disturbances.payload.position", 3)
        if not all(_offset(x) for x in position):
            raise c.fail("disturbances.payload.position", "values must be finite, at most 1e4 m")
        link = c.string(p, "link", "disturbances.payload.link") if "link" in p else None
        out["payload"] = Payload(mass, position, link)  # type: ignore[arg-type]
    if "ground_tilt_deg" in d:
        tilt = c.numbers(d, "ground_tilt_deg", "disturbances.ground_tilt_deg", 2)
        if not all(math.isfinite(a) and abs(a) < 45.0 for a in tilt):
            raise c.fail(
                "disturbances.ground_tilt_deg", "roll and pitch must be finite, below 45 degrees"
            )
        out["ground_tilt_deg"] = tilt
    for key in ("tilt_start", "tilt_ramp"):
        if key in d:
            out[key] = c.number(
                d, key, f"disturbances.{key}", lambda x: 0.0 <= x <= 1e9, "0 to 1e9 s"
            )
    if "sensor_noise" in d:
        n = c.table(d["sensor_noise"], "disturbances.sensor_noise", ("std_n", "seed"))
        for key in ("std_n", "seed"):
            if key not in n:
                raise c.fail(f"disturbances.sensor_noise.{key}", f"missing field `{key}`")
        std = c.number(
            n, "std_n", "disturbances.sensor_noise.std_n", lambda x: 0.0 <= x <= 1e6, "0 to 1e6 N"
        )
        seed = n["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**64:
            raise c.fail(
                "disturbances.sensor_noise.seed", f"{seed!r} is not an integer in [0, 2^64)"
            )
        out["sensor_noise"] = SensorNoise(std, seed)
    if "slope" in d:
        s = c.table(d["slope"], "disturbances.slope", ("deg", "start_x"))
        for key in ("deg", "start_x"):
            if key not in s:
                raise c.fail(f"disturbances.slope.{key}", f"missing field `{key}`")
        deg = c.number(
            s,
            "deg",
            "disturbances.slope.deg",
            lambda x: 0.0 < x < 45.0,
            "above 0, below 45 degrees",
        )
        start_x = c.number(
            s, "start_x", "disturbances.slope.start_x", lambda x: 0.0 <= x <= 10.0, "0 to 10 m"
        )
        out["slope"] = Slope(deg, start_x)
    return Disturbances(**out)


def _check_payload_link(c: _Checker, model: Path, payload: Payload | None) -> None:
    """A payload's link must be a link of the model (its URDF), as ``wbc run`` checks;
    a URDF that cannot be read is left to the model's own error."""
    if payload is None or payload.link is None:
        return
    from . import _wbc

    try:
        frames = _wbc.Model.from_urdf(str(model)).frame_names
    except _wbc.Error:
        return
    if payload.link not in frames:
        raise c.fail("disturbances.payload.link", f"the model {model} has no link '{payload.link}'")


def experiment_files(robot: str) -> dict[str, Path]:
    """The shipped experiment files of the robot named ``robot`` (``hoap3``, ``g1``), by
    scenario file name without ``.toml``; empty if it has none."""
    from importlib import resources

    root = Path(str(resources.files("wbc.scenarios"))) / "experiments" / robot
    if not root.is_dir():
        return {}
    return {p.name[: -len(".toml")]: p for p in sorted(root.glob("*.toml"))}
