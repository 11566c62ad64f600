"""One closed-loop run: the MuJoCo plant and the controller, both at 1 kHz.

A run starts from the plant's rest posture, holds the captured stance for a
settling time, then hands the controller the experiment's reference. It stops
at the first fall or at the end, and leaves in its directory a
``summary.json``, three PNG plots, an MCAP log (every step) and, if rendering
works, a short video. An interrupted run (Ctrl-C, or a hook raising
``KeyboardInterrupt``) still writes the summary and closes the log.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import robot as robots
from ..plants import FootEdgeEvents, MujocoState, PlantProtocol
from .closed_loop import (
    LoopParts,
    LoopState,
    StepHook,
    StepInfo,  # noqa: F401 - re-exported: the hooks' argument
    closed_loop,
)
from .experiments import Experiment, experiments_for, noise_filter
from .foxglove_log import open_log
from .progress import Progress
from .trace import Trace

DEFAULT_ROBOT = "hoap3"
"""The robot of every run unless told otherwise (``models/hoap3.robot.toml``)."""
SETTLE = 1.0
"""Default settling stance before the experiment's reference starts [s]."""
JOINT_STATES = ("command", "measured", "feedback")
"""Sources of the joint positions handed to the controller, see :func:`run_experiment`."""
PLANTS = ("mujoco", "reduced")
"""The plants a run can drive: the MuJoCo plant (:class:`wbc.plant.Plant`) or the
reduced cart-table plant of ``wbc run`` (:class:`wbc.ReducedPlant`, :mod:`wbc.sim.reduced`)."""
LOG_POLICIES = ("always", "failure", "never")
"""When a run keeps its MCAP log, see :func:`run_experiment`."""
VIDEO_FPS = 30.0
"""Video frames per simulated second (real time when played)."""
VIDEO_SIZE = (640, 480)
"""Video size [px]."""


def core() -> Any:
    """The compiled controller bindings (``wbc`` with Controller, McapLogger, ...).

    Raises:
        RuntimeError: the installed ``wbc`` has no controller bindings.
    """
    import wbc

    names = ("Model", "ControllerConfig", "Controller", "McapLogger")
    missing = [n for n in names if not hasattr(wbc, n) and not hasattr(wbc._wbc, n)]
    if missing:
        raise RuntimeError(
            f"the installed wbc ({wbc.__file__}) lacks {', '.join(missing)}: "
            "rebuild and reinstall the Python package with the controller bindings"
        )

    class _Core:
        def __getattr__(self, name: str) -> Any:
            return getattr(wbc, name) if hasattr(wbc, name) else getattr(wbc._wbc, name)

    return _Core()


@dataclass
class RunResult:
    """The outcome of one run: its summary and the files it wrote."""

    summary: dict[str, Any]
    directory: Path
    files: dict[str, Path] = field(default_factory=dict)


STABILIZERS: dict[str, str | None] = {"off": None, "paper": "paper", "on": "default"}
"""Stabilizer choices of a run and the configuration's variant each uses: ``off``;
``paper``, the printed law (``[stabilizer_variants.paper]``); ``on``, the project's
(``[stabilizer]``)."""


def stabilizer_choice(stabilizer: bool | str) -> str:
    """``on``, ``off`` or ``paper`` from a switch or a name; raises ``ValueError`` otherwise."""
    if isinstance(stabilizer, bool):
        return "on" if stabilizer else "off"
    if stabilizer not in STABILIZERS:
        raise ValueError(f"stabilizer must be one of {tuple(STABILIZERS)}, not {stabilizer!r}")
    return stabilizer


def run_dir_name(experiment: str, stabilizer: bool | str) -> str:
    """``<experiment>-on``, ``<experiment>-paper`` or ``<experiment>-off``."""
    return f"{experiment}-{stabilizer_choice(stabilizer)}"


def _open_video(plant: PlantProtocol, path: Path) -> Any:
    """A :class:`wbc.video.Recorder`, or ``None`` with a notice if rendering is unavailable
    (or the plant has no MuJoCo state to render)."""
    if not isinstance(plant, MujocoState):
        print("notice: no video (the reduced plant has no scene to render)", file=sys.stderr)
        return None
    from ..video import Recorder

    try:
        return Recorder(plant, path, fps=VIDEO_FPS, width=VIDEO_SIZE[0], height=VIDEO_SIZE[1])
    except Exception as e:  # noqa: BLE001 - any GL failure means no video, not no run
        print(
            f"notice: no video ({type(e).__name__}: {e}); "
            f"MUJOCO_GL={os.environ.get('MUJOCO_GL', '')!r}",
            file=sys.stderr,
        )
        return None


def _make_plant(
    kind: str,
    bot: robots.Robot,
    exp: Experiment,
    settle: float,
    model: Any,
    cfg: Any,
    plant_setup: Callable[[Any], None] | None,
) -> PlantProtocol:
    """The run's plant at its start posture, in the joint order of ``model``."""
    joint_names = list(model.joint_names)
    if kind == "reduced":
        from .reduced import build

        return build(model, cfg, bot.posture(joint_names, "start"), exp.disturbances)
    from ..plant import Plant

    plant = Plant(bot, exp.make_scene(settle))
    if plant_setup is not None:
        plant_setup(plant)
    plant.set_joint_order(joint_names)
    plant.reset(plant.start_posture())
    return plant


def _open_logger(
    w: Any,
    path: Path,
    joint_names: list[str],
    model: Any,
    plant: PlantProtocol,
    bot: robots.Robot,
    live: Any,
) -> Any:
    """The run's MCAP log, with Foxglove's 3D channels on a plant with a MuJoCo state."""
    logger = w.McapLogger(str(path), joint_names)
    if isinstance(plant, MujocoState):
        return open_log(logger, model, plant, bot.urdf, bot.config, live=live)
    return logger


@contextmanager
def _wall_clock() -> Iterator[list[float]]:
    box = [time.perf_counter(), 0.0]
    try:
        yield box
    finally:
        box[1] = time.perf_counter() - box[0]


def run_experiment(
    experiment: str | Experiment,
    stabilizer: bool | str,
    out: str | Path,
    *,
    duration: float | None = None,
    video: bool = True,
    seed: int = 0,
    settle: float = SETTLE,
    progress: bool = True,
    hook: StepHook | None = None,
    robot: str | Path | robots.Robot = DEFAULT_ROBOT,
    urdf: str | Path | None = None,
    config: str | Path | None = None,
    joint_state: str = "command",
    plots: bool = True,
    log: str = "always",
    plant_setup: Callable[[Any], None] | None = None,
    fsr_filter: Callable[[np.ndarray, float], np.ndarray] | None = None,
    live: Any = None,
    plant: str = "mujoco",
) -> RunResult:
    """Run one experiment with the stabilizer on or off.

    Args:
        experiment: an :class:`Experiment` or its name among the robot's experiments
            (:func:`wbc.sim.experiments.experiments_for`).
        stabilizer: ``"off"``, ``"paper"`` (the printed law) or ``"on"`` (the
            project's), or a bool for on/off: the only difference between runs.
        out: output root; the run writes into ``out/<experiment>-<on|off>/``.
        duration: run time after the settling stance [s] (default: the experiment's).
        video: film the run (skipped with a notice when rendering is unavailable).
        seed: seed of numpy's global generator, recorded in the summary (a
            scenario's ``sensor_noise`` draws from its own seeded generator).
        settle: stance time before the experiment's reference starts [s].
        progress: show a progress bar.
        hook: called after every step; raising ``KeyboardInterrupt`` from it
            interrupts the run as Ctrl-C would.
        robot: the robot: a name of :func:`wbc.robot.names`, a description file,
            or a loaded :class:`wbc.robot.Robot` (URDF, configuration, postures,
            plant data, walking pattern).
        urdf: another URDF than the robot's (plant and controller).
        config: another controller configuration (TOML) than the robot's.
        joint_state: the joint positions the controller is given each step:
            ``"command"``, its own previous command (starting from the plant's
            measured rest posture; the loop then closes through the FSRs), or
            ``"measured"``, the plant's joint positions.
        plots: write the PNG plots.
        log: the MCAP log: ``"always"`` kept, ``"failure"`` kept only if the
            run fell or was refused, ``"never"`` not written.
        plant_setup: called once with the built :class:`wbc.plant.Plant`
            before it is reset (edits of its compiled model: gains, friction).
        fsr_filter: maps the plant's FSR readings (2, 4) [N] at time t [s] to
            what the controller is given (noise, bias, a dead channel, delay);
            fall and foot-edge detection keep the true readings. An experiment's
            own ``sensor_noise`` is added first, then this filter applied.
        live: a :class:`wbc.sim.live.LiveServer` that also gets the log's 3D
            messages while the run goes on.
        plant: ``"mujoco"`` (:class:`wbc.plant.Plant`) or ``"reduced"``, the
            reduced cart-table plant of ``wbc run`` (:mod:`wbc.sim.reduced`),
            set up as ``wbc run`` sets it up: its start posture settled, no
            settling time (``settle`` is not used), the scenario's disturbances
            on the plant. It has no video, no foot-edge events and no 3D
            channels in the log; ``plant_setup`` is refused.

    Returns:
        The summary and the files written.

    Raises:
        KeyboardInterrupt: after the summary and the log are written, if interrupted.
        ValueError: an unknown experiment, ``joint_state``, ``log`` or ``plant``, or
            ``plant_setup`` on the reduced plant.
    """
    if plant not in PLANTS:
        raise ValueError(f"plant must be one of {PLANTS}, not {plant!r}")
    if plant == "reduced" and plant_setup is not None:
        raise ValueError("plant_setup edits the MuJoCo model; the reduced plant has none")
    if joint_state not in JOINT_STATES:
        raise ValueError(f"joint_state must be one of {JOINT_STATES}, not {joint_state!r}")
    if log not in LOG_POLICIES:
        raise ValueError(f"log must be one of {LOG_POLICIES}, not {log!r}")
    bot = robot if isinstance(robot, robots.Robot) else robots.load(robot)
    bot = bot.with_files(urdf=urdf, config=config)
    if isinstance(experiment, str):
        known = experiments_for(bot, plant)
        if experiment not in known:
            raise ValueError(
                f"robot {bot.name} has no experiment {experiment!r} on the {plant} plant "
                f"(it runs {', '.join(known)})"
            )
        exp = known[experiment]
    else:
        exp = experiment
    choice = stabilizer_choice(stabilizer)
    if plant == "reduced":
        settle = 0.0  # its start posture is settled, as wbc run's
    elif exp.sensor_noise is not None:
        noisy = noise_filter(exp.sensor_noise)
        outer = fsr_filter
        fsr_filter = noisy if outer is None else (lambda f, t: outer(noisy(f, t), t))
    w = core()
    run_time = exp.duration if duration is None else float(duration)
    total = settle + run_time
    directory = Path(out) / run_dir_name(exp.name, choice)
    directory.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    np.random.seed(seed)

    cfg = w.ControllerConfig.from_toml(str(bot.config))
    model = w.Model.from_urdf(str(bot.urdf)).with_frames(cfg)
    variant = STABILIZERS[choice]
    if variant is not None:
        cfg.use_stabilizer_variant(variant)
    if exp.configure is not None:
        exp.configure(cfg)
    # Switched in the configuration, so that "off" is off from the first step
    # (switching a built controller fades the stabilizer's output out over time).
    cfg.stabilizer_enabled = variant is not None
    if plant == "reduced":
        cfg = w.ReducedPlant.served(cfg)
    ctrl = w.Controller(model, cfg)
    ctrl.stabilizer_enabled = variant is not None
    ctrl.set_reference_stance()
    joint_names = list(model.joint_names)
    the_plant = _make_plant(plant, bot, exp, settle, model, cfg, plant_setup)

    mcap_path = directory / "log.mcap"
    logger = None
    if log != "never":
        logger = _open_logger(w, mcap_path, joint_names, model, the_plant, bot, live)
        files["mcap"] = mcap_path
    recorder = _open_video(the_plant, directory / "video.mp4") if video else None

    trace = Trace()
    bar = Progress(total, run_dir_name(exp.name, choice), enabled=progress)
    n_steps = round(total / the_plant.dt)
    n_settle = round(settle / the_plant.dt)
    parts = LoopParts(
        start=exp.start,
        refused=w.StepError,
        joint_state=joint_state,
        fsr_filter=fsr_filter,
        logger=logger,
        trace=trace,
        recorder=recorder,
        hook=hook,
        progress=bar.update,
    )
    state = LoopState()
    with _wall_clock() as clock:
        try:
            closed_loop(the_plant, ctrl, parts, n_steps, n_settle, state)
        finally:
            if logger is not None:
                logger.close()
            bar.update(the_plant.time)
            bar.close()
    wall = clock[1]

    sim_time = the_plant.time
    arrays = trace.arrays()
    summary = _summarize(
        exp,
        choice,
        arrays,
        state,
        sim_time=sim_time,
        settle=settle,
        wall=wall,
        seed=seed,
    )
    summary["joint_state"] = joint_state
    summary["plant"] = plant
    summary["foot_edge_events"] = (
        the_plant.foot_events.counts.as_dict() if isinstance(the_plant, FootEdgeEvents) else None
    )
    files["summary"] = directory / "summary.json"
    files["summary"].write_text(json.dumps(summary, indent=2) + "\n")

    if log == "failure" and not summary["fell"] and summary["fall_cause"] is None:
        mcap_path.unlink(missing_ok=True)
        files.pop("mcap", None)
    if plots and len(trace) > 0:
        from .plots import plot_run
        from .zmp_plot import plot_zmp

        sole = (bot.feet.sole_length, bot.feet.sole_width)
        files.update(plot_run(arrays, directory, summary, sole))
        files.update(plot_zmp(arrays, directory, summary, sole))
    if recorder is not None:
        try:
            files["video"] = recorder.close()
        except Exception as e:  # noqa: BLE001 - a failed encoder must not lose the run
            print(f"notice: video not written ({type(e).__name__}: {e})", file=sys.stderr)
    if state.interrupted:
        raise KeyboardInterrupt
    return RunResult(summary, directory, files)


def _finite_or_none(x: float | None) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _realized_amplitude(
    exp: Experiment, a: Mapping[str, np.ndarray], base: np.ndarray, ref_start: float, end: float
) -> float | None:
    """CoM x excursion of the plant at the last commanded sine peak completed before ``end``.

    Peaks of ``A(t) sin(2 pi t / T)`` are at ``(k / 2 + 1 / 4) T``; the excursion
    is the largest ``|c_x - c_x(stance)|`` within a quarter period of that peak.
    """
    period = exp.params.get("period_s")
    if exp.amplitude is None or not isinstance(period, (int, float)):
        return None
    t = a["t"] - ref_start
    k = math.floor(2.0 * (end - ref_start) / period - 1.0)
    if k < 0:
        return None
    peak = (0.5 * k + 0.25) * period
    sel = np.abs(t - peak) <= 0.25 * period
    if not np.any(sel):
        return None
    return float(np.max(np.abs(a["com_plant"][sel, 0] - base[0])))


def _summarize(
    exp: Experiment,
    stabilizer: str,
    a: Mapping[str, np.ndarray],
    loop: LoopState,
    *,
    sim_time: float,
    settle: float,
    wall: float,
    seed: int,
) -> dict[str, Any]:
    """The run's summary (JSON-ready)."""
    last, stance, fall, ref_start = loop.telemetry, loop.stance, loop.fall, loop.ref_start
    error, interrupted, render, steps = loop.error, loop.interrupted, loop.render, loop.steps
    fell = fall is not None
    fall_time = float(fall.time) if fell else None
    cause = str(fall.cause) if fell else error
    amp = None
    realized = None
    if exp.amplitude is not None and fell and ref_start is not None:
        amp = exp.amplitude(fall_time - ref_start)
    max_exc = None
    max_xy: list[float] | None = None
    if stance is not None and len(a["t"]) > 0 and ref_start is not None:
        base = np.asarray(stance["com"], dtype=float)[:2]
        sel = a["t"] >= ref_start
        if np.any(sel):
            d = np.abs(a["com_plant"][sel, :2] - base)
            max_exc = float(d[:, 0].max())
            max_xy = [float(d[:, 0].max()), float(d[:, 1].max())]
            if fall_time is not None:
                realized = _realized_amplitude(exp, a, base, ref_start, fall_time)
    track = None
    if len(a["t"]) > 0:
        err = a["com_plant"][:, :2] - a["com_desired"][:, :2]
        track = float(np.max(np.linalg.norm(err, axis=1)))
    return {
        "experiment": exp.name,
        "title": exp.title,
        "stabilizer": stabilizer != "off",
        "stabilizer_variant": stabilizer,
        "fell": fell,
        "fall_time": fall_time,
        "fall_cause": cause,
        "interrupted": interrupted,
        "com_amplitude_at_fall": amp,
        "realized_com_amplitude_at_fall": realized,
        "max_com_excursion": max_exc,
        "max_com_offset_xy": max_xy,
        "max_com_tracking_error": track,
        "mx_min": _finite_or_none(last.get("mx_min")),
        "my_min": _finite_or_none(last.get("my_min")),
        "mx_min_robot": _finite_or_none(last.get("mx_min_robot")),
        "my_min_robot": _finite_or_none(last.get("my_min_robot")),
        "support_margin_min": _finite_or_none(last.get("support_margin_min")),
        "settle": settle,
        "reference_start": ref_start,
        "duration": sim_time,
        "wall_time_s": wall,
        "render_time_s": render,
        # Closed loop only (plant, controller, log, telemetry): video frames excluded.
        "real_time_factor": sim_time / (wall - render) if wall > render else None,
        "steps": steps,
        "seed": seed,
        "params": dict(exp.params),
        "units": "m, s (CoM, ZMP and margins in the right-foot frame)",
    }
