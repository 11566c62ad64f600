"""The closed loop's fast path: a plant's compiled per-step work.

A plant with ``compiled_loop`` (the MuJoCo :class:`wbc.plant.Plant`) hands the
loop a :class:`wbc._wbc.MujocoLoop`, and each period is then three calls:
``control(t)`` (measurement, ``Controller.step``, command, log, trace row),
the plant's ``step()`` and ``after_step()`` (foot-edge and fall monitors).
:func:`wbc.sim.closed_loop.closed_loop` takes it as its period
(:func:`compiled_period`) when nothing of the period needs Python (no hook, no
FSR filter, a :class:`wbc.Controller`, a :class:`wbc.McapLogger` or a Foxglove
log that hands its 3D messages over, a trace with ``extend_rows``); otherwise
it runs the period in Python, with the same results.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .._wbc import Controller, McapLogger

if TYPE_CHECKING:
    from ..plants import PlantProtocol
    from .closed_loop import LoopParts, LoopState, Period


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


def compiled_period(
    plant: Any, kernel: Any, ctrl: Any, parts: LoopParts, state: LoopState
) -> Period:
    """The period of :func:`wbc.sim.closed_loop.closed_loop` done by ``kernel`` of
    :func:`compiled_kernel`: ``control(t)`` before the plant steps, the monitors'
    ``after_step()`` after, the trace's rows handed over at the end."""
    from .closed_loop import Period

    after_step, fall_of = kernel.after_step, plant.fall_of

    def after(steps: int) -> Any:
        hit = after_step()
        return None if hit is None else fall_of(hit)

    def finish(stepped: bool) -> None:
        if parts.trace is not None:
            parts.trace.extend_rows(kernel.rows(), kernel.samples(), plant)
        if stepped:
            last = ctrl.accepted_telemetry()
            if last is not None:
                state.telemetry = last

    return Period(kernel.control, after, finish)
