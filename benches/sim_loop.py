"""Where the time of the MuJoCo closed loop (``wbc-sim``, no video) goes, part by part.

Two kinds of runs of one experiment, each with and without the MCAP log:

* **plain**: :func:`wbc.sim.run_experiment` as ``wbc-sim --no-video`` runs it
  (no plots, no progress bar); its real-time factor is the summary's (closed
  loop only: plant, controller, monitors, trace, log, and the log's close);
* **timed**: the same run, with every part of the loop timed by
  ``time.perf_counter`` around its call. The loop ``wbc-sim`` runs on the MuJoCo
  plant is the compiled one (:mod:`wbc.sim.compiled_loop`): its parts are
  ``control`` (``MujocoLoop.control``: measurement, ``Controller.step``, the
  command, the log's copy of the step, the trace's row), ``mj_step`` and
  ``monitors`` (``MujocoLoop.after_step``: foot-edge and fall tests). With
  ``--python-loop`` the loop is the Python one
  (:func:`wbc.sim.closed_loop.closed_loop` without the compiled path), whose
  parts are the plant's, the controller's, the trace's and the log's methods.
  The wrappers cost a little (about 0.2 us a call), so a timed run is slower
  than a plain one; ``rest`` is what the timed run's mean step spends outside
  the timed parts (the loop itself, the progress, the wrappers, and the log's
  close, which waits for the log's writer thread to finish the file).

The log's JSON encoding, compression and writing happen on the log's own
thread (``wbc.McapLogger``), beside the loop: on a machine whose other core
is busy, the loop waits for it when its queue is full.

The plain and timed runs are interleaved ``--repeats`` times; the figures are
medians over the repeats of each run's per-step median and mean [us].

    python benches/sim_loop.py [EXPERIMENT] [--duration S] [--repeats N] [--python-loop]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from wbc.sim import closed_loop as loop_module
from wbc.sim import runner
from wbc.sim.closed_loop import LoopParts, LoopState

COMPILED_PARTS: tuple[tuple[str, str, str], ...] = (
    ("kernel", "control", "control"),
    ("plant", "step", "mj_step"),
    ("kernel", "after_step", "monitors"),
)
"""(object, method, label) of the compiled loop's timed parts, in loop order."""

PYTHON_PARTS: tuple[tuple[str, str, str], ...] = (
    ("plant", "fsr_forces", "force readings"),
    ("ctrl", "step", "Controller.step"),
    ("plant", "set_command", "set_command"),
    ("logger", "log", "log"),
    ("ctrl", "telemetry", "telemetry()"),
    ("trace", "append", "trace"),
    ("plant", "step", "mj_step"),
    ("plant", "update_foot_events", "foot-edge monitor"),
    ("plant", "check_fall", "fall check"),
)
"""(object, method, label) of every timed part of the Python loop, in loop order;
a part the run's objects lack is left out. The trace is filled by ``append`` (of the telemetry
dict) or, when it has it, by ``append_from`` (the controller writes the row
itself: the trace's time then includes it, and ``telemetry()`` is called once,
at the end, untimed)."""


class _Timed:
    """A proxy of ``inner`` whose ``methods`` record their call times in ``sink``."""

    def __init__(self, inner: Any, methods: dict[str, str], sink: dict[str, list[float]]) -> None:
        self._inner = inner
        for name, label in methods.items():
            if hasattr(inner, name):
                setattr(self, name, _timer(getattr(inner, name), sink.setdefault(label, [])))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


def _timer(f: Callable[..., Any], out: list[float]) -> Callable[..., Any]:
    clock = time.perf_counter

    def timed(*args: Any, **kwargs: Any) -> Any:
        t0 = clock()
        try:
            return f(*args, **kwargs)
        finally:
            out.append(clock() - t0)

    return timed


def _wrap_plant(plant: Any, sink: dict[str, list[float]], parts: tuple[Any, ...]) -> None:
    """Time the plant's parts in place (the loop checks the plant's capabilities by
    type, so the plant stays itself)."""
    for obj, name, label in parts:
        if obj == "plant" and hasattr(plant, name):
            setattr(plant, name, _timer(getattr(plant, name), sink.setdefault(label, [])))


class _TimedKernel:
    """The compiled loop's per-step work with ``control`` and ``after_step`` timed."""

    def __init__(self, inner: Any, sink: dict[str, list[float]]) -> None:
        self._inner = inner
        for _, name, label in COMPILED_PARTS[::2]:
            setattr(self, name, _timer(getattr(inner, name), sink.setdefault(label, [])))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


class _TimedLogger:
    """The run's log, timed, handed the controller behind its proxy."""

    def __init__(self, inner: Any, out: list[float]) -> None:
        self._inner = inner
        self._out = out

    def log(self, ctrl: Any, t: float) -> None:
        real = ctrl._inner if isinstance(ctrl, _Timed) else ctrl
        t0 = time.perf_counter()
        self._inner.log(real, t)
        self._out.append(time.perf_counter() - t0)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


def _timed_loop(sink: dict[str, list[float]], python_loop: bool) -> Callable[..., LoopState]:
    """``closed_loop`` with its parts wrapped, recording into ``sink``."""
    original = runner.closed_loop
    kernel_of = loop_module.compiled_kernel

    def loop(
        plant: Any, ctrl: Any, parts: LoopParts, n_steps: int, n_settle: int, state: LoopState
    ) -> LoopState:
        if not python_loop:
            _wrap_plant(plant, sink, COMPILED_PARTS)

            def timed_kernel(*args: Any) -> Any:
                kernel = kernel_of(*args)
                return None if kernel is None else _TimedKernel(kernel, sink)

            loop_module.compiled_kernel = timed_kernel
            try:
                t0 = time.perf_counter()
                out = original(plant, ctrl, parts, n_steps, n_settle, state)
                sink["_wall"] = [time.perf_counter() - t0]
            finally:
                loop_module.compiled_kernel = kernel_of
            return out
        _wrap_plant(plant, sink, PYTHON_PARTS)
        methods = {name: label for obj, name, label in PYTHON_PARTS if obj == "ctrl"}
        timed_ctrl = _Timed(ctrl, methods, sink)
        if parts.trace is not None:
            trace = parts.trace
            timed_trace = _Timed(trace, {"append": "trace"}, sink)
            if hasattr(trace, "append_from"):
                # Handed the controller itself, not its proxy (whose attribute
                # look-ups would be timed as the trace's).
                fill = trace.append_from
                timed_trace.append_from = _timer(  # type: ignore[attr-defined]
                    lambda _ctrl, p: fill(ctrl, p), sink.setdefault("trace", [])
                )
            parts.trace = timed_trace
        if parts.logger is not None:
            parts.logger = _TimedLogger(parts.logger, sink.setdefault("log", []))
        t0 = time.perf_counter()
        out = original(plant, timed_ctrl, parts, n_steps, n_settle, state)
        sink["_wall"] = [time.perf_counter() - t0]
        return out

    return loop


def _run(
    experiment: str, duration: float, log: bool, timed: bool, out: Path, python_loop: bool
) -> dict[str, Any]:
    """One run; returns its summary, with the timed parts under ``"_parts"``."""
    sink: dict[str, list[float]] = {}
    original, kernel_of = runner.closed_loop, loop_module.compiled_kernel
    if timed:
        runner.closed_loop = _timed_loop(sink, python_loop)
    if python_loop:
        loop_module.compiled_kernel = lambda *a: None
    try:
        result = runner.run_experiment(
            experiment,
            "on",
            out,
            duration=duration,
            video=False,
            plots=False,
            progress=False,
            log="always" if log else "never",
        )
    finally:
        runner.closed_loop, loop_module.compiled_kernel = original, kernel_of
    summary = dict(result.summary)
    summary["_parts"] = sink
    return summary


def _us(values: list[float]) -> tuple[float, float]:
    a = np.asarray(values) * 1e6
    return float(np.median(a)), float(a.mean())


def main() -> None:
    """Run the probe and print its table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("experiment", nargs="?", default="walk")
    ap.add_argument("--duration", type=float, default=10.0, help="run time after settling [s]")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--python-loop", action="store_true", help="the Python loop, not the compiled one"
    )
    args = ap.parse_args()

    labels = [label for _, _, label in (PYTHON_PARTS if args.python_loop else COMPILED_PARTS)]
    results: dict[bool, dict[str, list[Any]]] = {
        log: {"rtf": [], "step": [], "parts": []} for log in (False, True)
    }
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            for log in (False, True):
                run = (args.experiment, args.duration, log)
                plain = _run(*run, False, Path(tmp) / f"p{r}{log}", args.python_loop)
                timed = _run(*run, True, Path(tmp) / f"t{r}{log}", args.python_loop)
                steps = int(plain["steps"])
                res = results[log]
                res["rtf"].append(float(plain["real_time_factor"]))
                res["step"].append(float(plain["wall_time_s"]) / steps * 1e6)
                parts = {k: _us(v) for k, v in timed["_parts"].items() if k in labels and v}
                wall = timed["_parts"]["_wall"][0] / int(timed["steps"]) * 1e6
                parts["rest"] = (wall - sum(parts[k][1] for k in labels if k in parts),) * 2
                res["parts"].append(parts)

    print(
        f"{args.experiment}, {args.duration:g} s after settling, stabilizer on, "
        f"{args.repeats} repeats (medians over them), "
        f"{'Python' if args.python_loop else 'compiled'} loop"
    )
    for log in (False, True):
        res = results[log]
        step = statistics.median(res["step"])
        print(
            f"\n{'with' if log else 'without'} the MCAP log: real-time factor "
            f"{statistics.median(res['rtf']):.2f}, {step:.1f} us per step (plain run, mean)"
        )
        print(f"  {'part':<20}{'median us':>10}{'mean us':>10}")
        for label in labels:
            got = [p[label] for p in res["parts"] if label in p]
            if not got:
                continue
            med = statistics.median(g[0] for g in got)
            mean = statistics.median(g[1] for g in got)
            print(f"  {label:<20}{med:>10.1f}{mean:>10.1f}")
        rest = statistics.median(p["rest"][1] for p in res["parts"])
        print(f"  {'rest':<20}{'':>10}{rest:>10.1f}")


if __name__ == "__main__":
    main()
