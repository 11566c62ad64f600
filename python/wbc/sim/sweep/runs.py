"""A sweep's runs: every parameter point, experiment, repetition and stabilizer.

A point's seed comes from the sweep's seed, the experiment, the point's
parameters and the repetition, never from the stabilizer, the executor or
the order of execution: the runs of one comparison share scene and seed, the
stabilizer being the only difference. A run's key hashes everything that
decides its outcome (the robot description and configuration included), so
an interrupted sweep, started again, skips the runs already done.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ... import robot as robots
from ..experiments import experiments_for
from .parameters import PARAMETERS, Value
from .spec import SweepSpec


@dataclass(frozen=True)
class RunSpec:
    """One simulated episode of a sweep (picklable, sent to the workers).

    Attributes:
        index: position in the sweep (the table's order).
        key: hash of everything that decides the outcome.
        experiment: base experiment name.
        stabilizer: ``off``, ``paper`` or ``on``.
        point: index of the parameter point.
        repetition: repetition of the point (0-based).
        seed: seed of the run (FSR noise, numpy's global generator).
        params: the parameters set by the sweep, by name.
        duration: run time after the settling stance [s].
        settle: settling stance [s].
        joint_state: joint positions given to the controller.
    """

    index: int
    key: str
    experiment: str
    stabilizer: str
    point: int
    repetition: int
    seed: int
    params: tuple[tuple[str, Value], ...]
    duration: float
    settle: float
    joint_state: str

    @property
    def param_dict(self) -> dict[str, Value]:
        """The parameters as a dict."""
        return dict(self.params)

    def label(self) -> str:
        """A short description for progress lines."""
        values = " ".join(
            f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in self.params
        )
        return f"{self.experiment} {self.stabilizer} {values}".strip()


def _digest(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()


def model_files(spec: SweepSpec) -> tuple[Path, Path, Path]:
    """The robot description, URDF and controller configuration of a sweep's runs."""
    robot = robots.load(spec.robot)
    return (robot.path, spec.urdf or robot.urdf, spec.config or robot.config)


def points(spec: SweepSpec) -> list[dict[str, Value]]:
    """The sweep's parameter points, in order (grid: last parameter fastest)."""
    if spec.mode == "grid":
        out: list[dict[str, Value]] = [{}]
        for axis in spec.axes:
            out = [{**p, axis.name: v} for p in out for v in axis.values]
        return out
    rng = np.random.default_rng(spec.seed)
    draws: list[dict[str, Value]] = []
    for _ in range(spec.samples):
        p: dict[str, Value] = {}
        for axis in spec.axes:
            kind = PARAMETERS[axis.name].kind
            if axis.low is not None and axis.high is not None:
                if kind is int:
                    p[axis.name] = int(rng.integers(int(axis.low), int(axis.high) + 1))
                else:
                    p[axis.name] = float(rng.uniform(axis.low, axis.high))
            else:
                p[axis.name] = axis.values[int(rng.integers(len(axis.values)))]
        draws.append(p)
    return draws


def expand(spec: SweepSpec) -> list[RunSpec]:
    """Every run of the sweep, comparisons adjacent (stabilizers innermost)."""
    models = _digest([f.read_text() for f in model_files(spec)])
    known = experiments_for(robots.load(spec.robot))
    runs: list[RunSpec] = []
    for experiment in spec.experiments:
        exp = known[experiment]
        duration = exp.duration if spec.duration is None else spec.duration
        for i, point in enumerate(points(spec)):
            params = tuple(sorted(point.items()))
            for rep in range(spec.repetitions):
                seed = int(_digest([spec.seed, experiment, params, rep])[:8], 16) & 0x7FFFFFFF
                for stabilizer in spec.stabilizers:
                    key = _digest(
                        [
                            experiment,
                            stabilizer,
                            params,
                            seed,
                            duration,
                            spec.settle,
                            spec.joint_state,
                            models,
                        ]
                    )[:16]
                    runs.append(
                        RunSpec(
                            index=len(runs),
                            key=key,
                            experiment=experiment,
                            stabilizer=stabilizer,
                            point=i,
                            repetition=rep,
                            seed=seed,
                            params=params,
                            duration=duration,
                            settle=spec.settle,
                            joint_state=spec.joint_state,
                        )
                    )
    return runs
