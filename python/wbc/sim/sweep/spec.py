"""Sweep files: the TOML that names a base scenario, its parameters and stabilizers.

Example::

    [sweep]
    robot = "g1"                       # a shipped robot (default hoap3) or a
                                       # description file, relative to this one
    experiments = ["stand", "walk"]   # or experiment = "stand": the robot's
    stabilizers = ["off", "on"]        # any of off, paper, on
    mode = "grid"                      # or "random", with samples = N
    repetitions = 1
    seed = 0
    duration = 4.0                     # after the settling stance [s]
    settle = 1.0

    [parameters]
    push_impulse = [0.0, 2.0, 4.0]                 # a grid axis (random: a choice)
    push_direction = {min = 0, max = 315, num = 8} # grid: evenly spaced, both ends
    push_time = 1.0                                # fixed
    # random mode: name = {min = a, max = b} draws uniformly (whole numbers for ints)

A bad file raises :class:`SweepFileError`, whose message names the file, the
line and the field.
"""

from __future__ import annotations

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

from ... import robot as robots
from ..experiments import experiments_for
from ..inputs import toml_field_line
from ..runner import DEFAULT_ROBOT, STABILIZERS
from .parameters import PARAMETERS, Value, applicable

MODES = ("grid", "random")
SWEEP_KEYS = (
    "experiment",
    "experiments",
    "stabilizers",
    "mode",
    "samples",
    "repetitions",
    "seed",
    "duration",
    "settle",
    "joint_state",
    "robot",
    "urdf",
    "config",
    "name",
)


class SweepFileError(ValueError):
    """A bad sweep file: ``str()`` is ``FILE:LINE: FIELD: what is wrong``."""

    def __init__(self, path: Path, line: int, field: str, message: str) -> None:
        self.path, self.line, self.field, self.message = path, line, field, message
        super().__init__(f"{path}:{line}: {field}: {message}")


@dataclass(frozen=True)
class Axis:
    """How one parameter varies: fixed ``values`` (grid: each, random: a choice) or a range."""

    name: str
    values: tuple[Value, ...] = ()
    low: float | None = None
    high: float | None = None


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file."""

    path: Path
    name: str
    experiments: tuple[str, ...]
    stabilizers: tuple[str, ...]
    mode: str
    samples: int
    repetitions: int
    seed: int
    duration: float | None
    settle: float
    joint_state: str
    urdf: Path | None
    config: Path | None
    robot: str = DEFAULT_ROBOT
    axes: tuple[Axis, ...] = field(default_factory=tuple)

    @property
    def varied(self) -> tuple[str, ...]:
        """Parameters taking more than one value."""
        return tuple(a.name for a in self.axes if a.low is not None or len(a.values) > 1)


class _Reader:
    """Typed access to the parsed TOML, raising :class:`SweepFileError` with the line."""

    def __init__(self, path: Path, text: str) -> None:
        self.path = path
        self.text = text

    def fail(self, name: str, message: str) -> SweepFileError:
        # The key's line, else its table's header, else the file's first line.
        line = toml_field_line(self.text, name, indexed=True) or 1
        return SweepFileError(self.path, line, name, message)

    def number(
        self, table: Mapping[str, Any], key: str, default: Any, *, kind: type, low: float
    ) -> Any:
        name = f"sweep.{key}"
        v = table.get(key, default)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(name, f"must be a number, got {v!r}")
        if kind is int and not float(v).is_integer():
            raise self.fail(name, f"must be a whole number, got {v!r}")
        if v < low:
            raise self.fail(name, f"must be >= {low:g}, got {v!r}")
        return kind(v)

    def names(self, table: Mapping[str, Any], key: str, known: tuple[str, ...]) -> tuple[str, ...]:
        v = table[key]
        items = [v] if isinstance(v, str) else v
        if not isinstance(items, list) or not items:
            raise self.fail(f"sweep.{key}", f"must be a name or a non-empty list of {known}")
        for x in items:
            if x not in known:
                raise self.fail(f"sweep.{key}", f"{x!r} is not one of {list(known)}")
        if len(set(items)) != len(items):
            raise self.fail(f"sweep.{key}", f"repeated names in {items}")
        return tuple(items)

    def axis(self, name: str, raw: Any, mode: str) -> Axis:
        field_name = f"parameters.{name}"
        param = PARAMETERS.get(name)
        if param is None:
            raise self.fail(field_name, f"unknown parameter; known: {', '.join(PARAMETERS)}")

        def value(v: Any) -> Value:
            why = param.check(v)
            if why is not None:
                raise self.fail(field_name, why)
            return param.convert(v)

        if isinstance(raw, dict):
            extra = set(raw) - {"min", "max", "num"}
            if extra or "min" not in raw or "max" not in raw or param.kind is str:
                raise self.fail(
                    field_name, "a range is {min = a, max = b} (grid: and num = n), for numbers"
                )
            low, high = float(value(raw["min"])), float(value(raw["max"]))
            if high < low:
                raise self.fail(field_name, f"max {high:g} is below min {low:g}")
            if mode == "random":
                if "num" in raw:
                    raise self.fail(field_name, "num is for grid sweeps; random draws samples")
                return Axis(name, low=low, high=high)
            num = raw.get("num")
            if isinstance(num, bool) or not isinstance(num, int) or num < 2:
                raise self.fail(field_name, "a grid range needs num = n, a whole number >= 2")
            grid = [low + (high - low) * i / (num - 1) for i in range(num)]
            return Axis(name, values=tuple(value(round(g, 12)) for g in grid))
        if isinstance(raw, list):
            if not raw:
                raise self.fail(field_name, "an empty list of values")
            values = tuple(value(v) for v in raw)
            if len(set(values)) != len(values):
                raise self.fail(field_name, f"repeated values in {list(values)}")
            return Axis(name, values=values)
        return Axis(name, values=(value(raw),))


def _robot(r: _Reader, sweep: dict[str, Any], path: Path) -> str:
    """The sweep's robot: a shipped name as it is, a description file as an absolute path."""
    value = sweep.get("robot", DEFAULT_ROBOT)
    if not isinstance(value, str) or not value:
        raise r.fail("sweep.robot", f"must be a robot name or a description file, got {value!r}")
    is_file = value.endswith(".toml") or "/" in value
    robot = str((path.parent / value).resolve()) if is_file else value
    try:
        robots.load(robot)
    except robots.RobotError as e:
        raise r.fail("sweep.robot", str(e)) from None
    return robot


def parse_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file.

    Raises:
        SweepFileError: the file is not valid TOML or a field is wrong or unknown.
        OSError: the file cannot be read.
    """
    path = Path(path)
    text = path.read_text()
    r = _Reader(path, text)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"line (\d+)", str(e))
        line = int(m.group(1)) if m else max(1, len(text.splitlines()))  # "end of document"
        raise SweepFileError(path, line, "toml", str(e)) from None
    for key in doc:
        if key not in ("sweep", "parameters"):
            raise r.fail(key, "unknown table; a sweep file has [sweep] and [parameters]")
    sweep = doc.get("sweep")
    if not isinstance(sweep, dict):
        raise r.fail("sweep", "missing [sweep] table")
    for key in sweep:
        if key not in SWEEP_KEYS:
            raise r.fail(f"sweep.{key}", f"unknown field; known: {', '.join(SWEEP_KEYS)}")
    if ("experiment" in sweep) == ("experiments" in sweep):
        raise r.fail("sweep", "give exactly one of experiment = NAME or experiments = [NAMES]")
    exp_key = "experiment" if "experiment" in sweep else "experiments"
    robot = _robot(r, sweep, path)
    experiments = r.names(sweep, exp_key, tuple(experiments_for(robots.load(robot))))
    stabilizers = (
        r.names(sweep, "stabilizers", tuple(STABILIZERS))
        if "stabilizers" in sweep
        else (
            "off",
            "on",
        )
    )
    mode = sweep.get("mode", "grid")
    if mode not in MODES:
        raise r.fail("sweep.mode", f"must be one of {list(MODES)}, got {mode!r}")
    samples = r.number(sweep, "samples", None, kind=int, low=1)
    if mode == "random" and samples is None:
        raise r.fail("sweep.mode", "a random sweep needs samples = N")
    if mode == "grid" and samples is not None:
        raise r.fail("sweep.samples", "samples is for random sweeps")
    joint_state = sweep.get("joint_state", "command")
    if joint_state not in ("command", "measured"):
        raise r.fail("sweep.joint_state", f"must be command or measured, got {joint_state!r}")
    files: dict[str, Path | None] = {}
    for key in ("urdf", "config"):
        v = sweep.get(key)
        if v is not None and not isinstance(v, str):
            raise r.fail(f"sweep.{key}", f"must be a path, got {v!r}")
        p = None if v is None else (path.parent / v).resolve()
        if p is not None and not p.is_file():
            raise r.fail(f"sweep.{key}", f"{p} not found")
        files[key] = p
    params = doc.get("parameters", {})
    if not isinstance(params, dict):
        raise r.fail("parameters", "must be a table")
    axes = tuple(r.axis(name, raw, mode) for name, raw in params.items())
    for a in axes:
        for exp in experiments:
            if not applicable(a.name, exp):
                raise r.fail(
                    f"parameters.{a.name}",
                    f"does not apply to {exp!r} (only to {list(PARAMETERS[a.name].experiments or ())})",
                )
    name = sweep.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.\-]+", name):
        raise r.fail("sweep.name", f"must be a plain name, got {name!r}")
    return SweepSpec(
        path=path,
        name=name,
        experiments=experiments,
        stabilizers=stabilizers,
        mode=mode,
        samples=samples or 0,
        repetitions=r.number(sweep, "repetitions", 1, kind=int, low=1),
        seed=r.number(sweep, "seed", 0, kind=int, low=0),
        duration=r.number(sweep, "duration", None, kind=float, low=0.001),
        settle=r.number(sweep, "settle", 1.0, kind=float, low=0.0),
        joint_state=joint_state,
        urdf=files["urdf"],
        config=files["config"],
        robot=robot,
        axes=axes,
    )
