"""The one run loop of ``wbc-sim``: the controller and any plant of the protocol.

Each period the controller steps on the plant's measurement, the plant takes
the command and advances, and the loop stops at the first fall, at a step the
controller refuses or when interrupted. It works on
:class:`wbc.plants.PlantProtocol` alone; the optional capabilities
(:class:`wbc.plants.FootEdgeEvents`) are used when the plant has them.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..plants import FallReport, FootEdgeEvents, PlantProtocol
from .compiled_loop import compiled_kernel, compiled_period


@dataclass
class StepInfo:
    """What a step hook sees, after the plant stepped.

    Attributes:
        step: steps done so far (1 after the first).
        t: simulated time [s].
        plant: the plant (:class:`wbc.plants.PlantProtocol`: the MuJoCo
            :class:`wbc.plant.Plant` or :class:`wbc.ReducedPlant`).
        controller: the controller.
        telemetry: the controller's telemetry of this step.
    """

    step: int
    t: float
    plant: PlantProtocol
    controller: Any
    telemetry: Mapping[str, Any]


StepHook = Callable[[StepInfo], None]


@dataclass
class LoopState:
    """Where a loop is, and how it ended.

    Attributes:
        steps: periods the plant advanced.
        fall: the plant's fall, if it fell.
        error: why the controller refused a step, if it did.
        interrupted: a ``KeyboardInterrupt`` (Ctrl-C, or from a hook) stopped it.
        ref_start: time the experiment's reference started [s].
        stance: the controller's stance, from its first step.
        telemetry: the controller's telemetry of its last accepted step.
        render: wall time spent on video frames [s].
    """

    steps: int = 0
    fall: FallReport | None = None
    error: str | None = None
    interrupted: bool = False
    ref_start: float | None = None
    stance: Mapping[str, Any] | None = None
    telemetry: Mapping[str, Any] = field(default_factory=dict)
    render: float = 0.0


@dataclass
class LoopParts:
    """What a loop drives and feeds besides the plant and the controller.

    Attributes:
        start: sets the experiment's reference, at the end of the settling stance.
        refused: the controller's exception class for a refused step.
        joint_state: ``"command"``, ``"measured"`` or ``"feedback"`` (see
            :func:`wbc.sim.run_experiment`).
        fsr_filter: maps the readings at t to what the controller gets.
        logger: the MCAP log (``log(ctrl, t)``), or ``None``.
        trace: keeps the plotted fields (``append(telemetry, plant)``, or
            ``append_from(ctrl, plant)`` when it has it and the controller has
            ``trace_row``: then no telemetry dict is built a step).
        recorder: the video (``capture()``), or ``None``.
        hook: called after every step, or ``None``.
        progress: told the plant's time every 100 steps.
    """

    start: Callable[[Any], None]
    refused: type[Exception]
    joint_state: str = "command"
    fsr_filter: Callable[[np.ndarray, float], np.ndarray] | None = None
    logger: Any = None
    trace: Any = None
    recorder: Any = None
    hook: StepHook | None = None
    progress: Callable[[float], None] = lambda t: None


@dataclass
class Period:
    """The per-period work of a run, around the plant's ``step()``.

    Attributes:
        control: ``control(t)`` takes the measurement, steps the controller
            (raising the controller's refusal), hands the plant the command and
            feeds the log and the trace.
        after: ``after(steps)``, after the plant stepped: the monitors and the
            hook; returns the fall, if the plant fell.
        finish: ``finish(stepped)``, once the loop ended (however it did):
            completes the trace and the end state.
    """

    control: Callable[[float], None]
    after: Callable[[int], FallReport | None]
    finish: Callable[[bool], None]


def closed_loop(
    plant: PlantProtocol,
    ctrl: Any,
    parts: LoopParts,
    n_steps: int,
    n_settle: int,
    state: LoopState,
) -> LoopState:
    """Run up to ``n_steps`` periods, the reference starting at period ``n_settle``.

    A plant with compiled per-step work runs it (:mod:`wbc.sim.compiled_loop`)
    when the run allows, with the same results. ``state`` is updated as the loop goes, so that an interrupted loop leaves it
    as far as it got; a ``KeyboardInterrupt`` sets ``state.interrupted`` and ends
    the loop. Returns ``state``.
    """
    kernel = compiled_kernel(plant, ctrl, parts)
    if kernel is not None:
        period = compiled_period(plant, kernel, ctrl, parts, state)
    else:
        period = _python_period(plant, ctrl, parts, state)
    p = parts
    control, after, plant_step = period.control, period.after, plant.step
    recorder, refused = p.recorder, p.refused
    stepped = False
    try:
        for i in range(n_steps):
            if i == n_settle:
                p.start(ctrl)
            t = plant.time
            try:
                control(t)
            except refused as e:
                state.error = f"controller refused the step: {e}"
                break
            stepped = True
            if i == n_settle:
                state.ref_start = t
            if state.stance is None:
                state.stance = ctrl.stance
            plant_step()
            state.steps += 1
            if recorder is not None:
                r0 = time.perf_counter()
                recorder.capture()
                state.render += time.perf_counter() - r0
            state.fall = fall = after(state.steps)
            if state.steps % 100 == 0:
                p.progress(plant.time)
            if fall is not None:
                break
    except KeyboardInterrupt:
        state.interrupted = True
    finally:
        period.finish(stepped)
    return state


def _python_period(plant: PlantProtocol, ctrl: Any, parts: LoopParts, state: LoopState) -> Period:
    """The period in Python, for any plant of the protocol and any controller."""
    events = plant.update_foot_events if isinstance(plant, FootEdgeEvents) else None
    p = parts
    # What the period calls, looked up once.
    command, feedback = p.joint_state == "command", p.joint_state == "feedback"
    fsr_filter, logger, trace, hook = p.fsr_filter, p.logger, p.trace, p.hook
    step, telemetry = ctrl.step, ctrl.telemetry
    fsr_forces, set_command = plant.fsr_forces, plant.set_command
    check_fall, q = plant.check_fall, plant.q
    asarray = np.asarray
    # The trace's rows written by the controller into the trace's array, and
    # the telemetry dict only for a hook (or a trace without rows): the end
    # state's is then the controller's telemetry of its last accepted step,
    # taken once at the end (the same dict; after an interrupt, that of the
    # last step the controller accepted).
    append_from = getattr(trace, "append_from", None) if hasattr(ctrl, "trace_row") else None
    accepted = getattr(ctrl, "accepted_telemetry", None)
    every_step = hook is not None or (trace is not None and append_from is None) or accepted is None
    q_cmd = q()
    tel: Mapping[str, Any] = {}

    def control(t: float) -> None:
        nonlocal q_cmd, tel
        q_in = q_cmd if command else q()
        fsr = fsr_forces()
        if fsr_filter is not None:
            fsr = fsr_filter(fsr, t)
        if feedback:
            cmd = step(q_cmd, fsr, t, measured=q())
        else:
            cmd = step(q_in, fsr, t)
        # A new array each step (the bindings return one): no copy needed.
        q_cmd = asarray(cmd, dtype=float)
        set_command(q_cmd)
        if logger is not None:
            logger.log(ctrl, t)
        if every_step:
            state.telemetry = tel = telemetry()
        if append_from is not None:
            append_from(ctrl, plant)
        elif trace is not None:
            trace.append(tel, plant)

    def after(steps: int) -> FallReport | None:
        if events is not None:
            events()
        if hook is not None:
            hook(StepInfo(steps, plant.time, plant, ctrl, tel))
        return check_fall()

    def finish(stepped: bool) -> None:
        if stepped and not every_step and accepted is not None:
            last = accepted()
            if last is not None:
                state.telemetry = last

    return Period(control, after, finish)
