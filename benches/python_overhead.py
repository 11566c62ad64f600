"""What a call of ``Controller.step`` from Python costs beyond the Rust step.

Both sides run the same work, in the same conditions, one after the other:
``wbc bench-compare`` times ``Controller::step`` in Rust (HOAP-3, walking
reference, stabilizer on, the next configuration the step's output, the same
varying FSR forces), and this script times the same loop through the
bindings, with float64 arrays in and out. Each figure is the median over
batches of 100 calls, after the first 10 s of the walk and a warm-up; the
two are interleaved ``REPEATS`` times so that both see the same machine load.

    python benches/python_overhead.py [ITERATIONS] [REPEATS]

Needs the ``wbc`` CLI built in release (``cargo build --release -p wbc-cli``).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import wbc
import wbc.robot

ROOT = Path(__file__).resolve().parents[1]
PER_BATCH = 100
"""Calls per timed batch, as in ``wbc bench-compare``."""
DT = 0.001
"""Control period [s]."""


def rust_step_ns(iterations: int) -> float:
    """Median ``Controller::step`` time of ``wbc bench-compare`` [ns]."""
    exe = ROOT / "target" / "release" / "wbc"
    if not exe.exists():
        sys.exit(f"{exe} is missing: run `cargo build --release -p wbc-cli` first")
    out = subprocess.run(
        [str(exe), "bench-compare", "--iterations", str(iterations)],
        check=True,
        capture_output=True,
        text=True,
        cwd=ROOT,
    ).stdout
    return float(json.loads(out)["step_ns"])


def python_step_ns(iterations: int) -> float:
    """Median time of one ``ctrl.step`` call from Python on the same loop [ns]."""
    model = wbc.Model.from_urdf(ROOT / "models" / "hoap3.urdf")
    config = wbc.ControllerConfig.from_toml(ROOT / "models" / "hoap3.toml")
    ctrl = wbc.Controller(model, config)
    ctrl.set_reference_walk()
    ctrl.stabilizer_enabled = True
    q = wbc.robot.load("hoap3").posture(ctrl.joint_names, "rest")
    q = np.clip(q, model.lower_limits, model.upper_limits)
    weight = model.total_mass * 9.81 / 8.0
    phases = np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0, 0.0])
    scale = np.array([0.3, 0.0, 0.2, 0.0, 0.3, 0.0, 0.2, 0.0])

    def forces(k: int) -> np.ndarray:
        return weight * (1.0 + phases * scale * np.sin(k * 0.003))

    walk = round(10.0 / DT)
    # The forces of every call are built before timing: only `step` is timed.
    total = walk + 10_000 + (iterations // PER_BATCH) * PER_BATCH
    table = [forces(k) for k in range(total)]
    k = 0
    for k in range(walk + 10_000):
        q = ctrl.step(q, table[k], k * DT)
    times = []
    k += 1
    for _ in range(max(iterations // PER_BATCH, 1)):
        start = time.perf_counter_ns()
        for i in range(k, k + PER_BATCH):
            q = ctrl.step(q, table[i], i * DT)
        times.append((time.perf_counter_ns() - start) / PER_BATCH)
        k += PER_BATCH
    return statistics.median(times)


def main() -> None:
    """Print both medians and the overhead for each repeat, then their medians."""
    iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 50_000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    rows = []
    for r in range(repeats):
        rust = rust_step_ns(iterations)
        py = python_step_ns(iterations)
        rows.append((rust, py))
        print(f"repeat {r}: Rust {rust:.0f} ns, Python {py:.0f} ns, overhead {py - rust:.0f} ns")
    rust = statistics.median(r for r, _ in rows)
    py = statistics.median(p for _, p in rows)
    over = statistics.median(p - r for r, p in rows)
    print(f"median: Rust {rust:.0f} ns, Python {py:.0f} ns, overhead {over:.0f} ns")


if __name__ == "__main__":
    main()
