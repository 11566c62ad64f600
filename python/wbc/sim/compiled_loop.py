"""The closed loop's fast path: a plant's compiled per-step work.

A plant with ``compiled_loop`` (the MuJoCo :class:`wbc.plant.Plant`) hands the
loop a :class:`wbc._wbc.MujocoLoop`, and each period is then three calls:
``control(t)`` (measurement, ``Controller.step``, command, log, trace row),
the plant's ``step()`` and ``after_step()`` (foot-edge and fall monitors).
:func:`compiled_loop` runs it when nothing of the period needs Python (no
hook, no FSR filter, a :class:`wbc.Controller`, a :class:`wbc.McapLogger` or
a Foxglove log that hands its 3D messages over, a trace with ``extend_rows``);
otherwise :func:`wbc.sim.closed_loop.closed_loop` runs its own loop, with the
same results.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from .._wbc import Controller, McapLogger

if TYPE_CHECKING:
    from ..plants import PlantProtocol
    from .closed_loop import LoopParts, LoopState


def compiled_kernel(plant: PlantProtocol, ctrl: Any, parts: LoopParts) -> Any:
    """The plant's compiled per-step work for this run, or ``None`` when it has none
    or the run needs a part of the period in Python."""
    make = getattr(plant, "compiled_loop", None)
    if make is None or parts.hook is not None or parts.fsr_filter is not None:
        return None
    if not isinstance(ctrl, Controller):
        return None
    trace = parts.trace
    if trace is not None and not hasattr(trace, "extend_rows"):
        return None
    logger, frames = parts.logger, None
    if logger is not None and not isinstance(logger, McapLogger):
        handed = getattr(logger, "compiled_parts", None)
        got = handed() if callable(handed) else None
        if got is None:
            return None
        logger, frames = got
        if not isinstance(logger, McapLogger):
            return None
    return make(ctrl, parts.joint_state, logger, frames, trace is not None)


def compiled_loop(
    plant: Any,
    kernel: Any,
    ctrl: Any,
    parts: LoopParts,
    n_steps: int,
    n_settle: int,
    state: LoopState,
) -> LoopState:
    """:func:`wbc.sim.closed_loop.closed_loop` with ``kernel`` of
    :func:`compiled_kernel` doing the period's work."""
    p = parts
    control, after_step, plant_step = kernel.control, kernel.after_step, plant.step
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
            hit = after_step()
            state.fall = fall = None if hit is None else plant.fall_of(hit)
            if state.steps % 100 == 0:
                p.progress(plant.time)
            if fall is not None:
                break
    except KeyboardInterrupt:
        state.interrupted = True
    finally:
        if p.trace is not None:
            p.trace.extend_rows(kernel.rows(), kernel.samples(), plant)
        if kernel.next_frame is not None and hasattr(p.logger, "set_next_frame"):
            p.logger.set_next_frame(kernel.next_frame)
    if stepped:
        last = ctrl.accepted_telemetry()
        if last is not None:
            state.telemetry = last
    return state
