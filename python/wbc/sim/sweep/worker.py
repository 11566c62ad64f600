"""One run of a sweep, on whichever worker: the MuJoCo episode and its table row.

The worker loads the sweep's robot (a shipped robot by its name, so that a
cluster's nodes need ``wbc`` installed but no shared filesystem; a description
file by its path, which every node must then read), writes the URDF and
configuration it is sent, if any, into a temporary directory, runs
:func:`wbc.sim.run_experiment` there without video or plots, and returns the
row (and the MCAP log's bytes when it is kept).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .parameters import PARAMETERS
from .runs import RunSpec

LOG_CHOICES = ("failures", "all", "none")
"""Which runs keep their MCAP log."""
TIMING_COLUMNS = ("rtf", "wall_s")
"""Columns measuring the machine, not the run: they differ between identical runs."""
CRASH_EXIT = 70
"""Exit status of a worker killed on purpose (:attr:`WorkerOptions.crash_once`)."""


@dataclass(frozen=True)
class WorkerOptions:
    """What every run of a sweep shares.

    Attributes:
        robot: the robot: a shipped robot's name, or its description file.
        urdf: text of the URDF that replaces the robot's, if any.
        config: text of the controller configuration that replaces the robot's, if any.
        logs: ``failures`` (keep the MCAP log of runs that fell), ``all`` or ``none``.
        crash_once: keys of runs whose first attempt kills its worker process
            (a test of the retries); the marker files go to ``crash_dir``.
        crash_dir: directory of the crash markers.
    """

    robot: str
    urdf: str | None = None
    config: str | None = None
    logs: str = "failures"
    crash_once: tuple[str, ...] = ()
    crash_dir: str = ""


def _row(run: RunSpec, robot: str, summary: dict[str, Any]) -> dict[str, Any]:
    events = summary.get("foot_edge_events") or {}
    return {
        "run": run.index,
        "key": run.key,
        "robot": robot,
        "experiment": run.experiment,
        "stabilizer": run.stabilizer,
        "point": run.point,
        "repetition": run.repetition,
        "seed": run.seed,
        **run.param_dict,
        "fell": bool(summary["fell"]),
        "fall_time": summary["fall_time"],
        "cause": summary["fall_cause"],
        "foot_edge_events": int(events.get("total", 0)),
        "mx_min": summary["mx_min"],
        "my_min": summary["my_min"],
        "support_margin_min": summary.get("support_margin_min"),
        "sim_time": summary["duration"],
        "rtf": summary["real_time_factor"],
        "wall_s": summary["wall_time_s"],
    }


def _maybe_crash(run: RunSpec, options: WorkerOptions) -> None:
    if run.key not in options.crash_once:
        return
    marker = Path(options.crash_dir) / f"crashed-{run.key}"
    if marker.exists():
        return
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.touch()
    os._exit(CRASH_EXIT)


def _written(path: Path, text: str | None) -> Path | None:
    """``path`` holding ``text``, or ``None`` without a text."""
    if text is None:
        return None
    path.write_text(text)
    return path


def simulate(run: RunSpec, options: WorkerOptions) -> dict[str, Any]:
    """Run one episode of a sweep.

    Returns:
        ``{"row": table row, "log": MCAP bytes or None}``.
    """
    _maybe_crash(run, options)
    os.environ.setdefault("MUJOCO_GL", "egl")
    from ... import robot as robots
    from ..experiments import experiments_for
    from ..runner import run_experiment
    from .parameters import perturbation

    unknown = set(run.param_dict) - set(PARAMETERS)
    if unknown:
        raise ValueError(f"unknown parameters {sorted(unknown)}")
    robot = robots.load(options.robot)
    experiment = experiments_for(robot)[run.experiment]
    p = perturbation(experiment, run.param_dict, run.seed, run.settle)
    with tempfile.TemporaryDirectory(prefix="wbc-sweep-") as tmp:
        urdf = _written(Path(tmp) / "robot.urdf", options.urdf)
        config = _written(Path(tmp) / "controller.toml", options.config)
        result = run_experiment(
            p.experiment,
            run.stabilizer,
            Path(tmp) / "out",
            duration=run.duration,
            settle=run.settle,
            seed=run.seed,
            video=False,
            progress=False,
            plots=False,
            log={"failures": "failure", "all": "always", "none": "never"}[options.logs],
            hook=p.hook,
            plant_setup=p.plant_setup,
            fsr_filter=p.fsr_filter,
            robot=robot,
            urdf=urdf,
            config=config,
            joint_state=run.joint_state,
        )
        mcap = result.files.get("mcap")
        log = mcap.read_bytes() if mcap is not None and mcap.exists() else None
    return {"row": _row(run, robot.name, result.summary), "log": log}
