"""Two Python threads stepping two controllers against one thread stepping one:
the GIL is released during ``step``, so on two free cores the pair does about
twice the steps per second. Two processes (no shared GIL at all) give the
machine's own ratio, the most threads can reach.

    python benches/gil_two_threads.py [STEPS] [REPEATS]
"""

from __future__ import annotations

import multiprocessing
import statistics
import sys
import threading
import time
from pathlib import Path

import numpy as np
import wbc

ROOT = Path(__file__).resolve().parents[1]
FORCES = np.full(8, 10.8)


def controller() -> tuple[wbc.Controller, np.ndarray]:
    model = wbc.Model.from_urdf(ROOT / "models" / "hoap3.urdf")
    config = wbc.ControllerConfig.from_toml(ROOT / "models" / "hoap3.toml")
    q = 0.5 * (model.lower_limits + model.upper_limits)
    return wbc.Controller(model, config), q


def steps(ctrl: wbc.Controller, q: np.ndarray, n: int) -> None:
    for k in range(n):
        q = ctrl.step(q, FORCES, k * 1e-3)


def timed(n: int, threads: int) -> float:
    """Wall time of `threads` threads each running `n` steps on its own controller."""
    jobs = [controller() for _ in range(threads)]
    workers = [threading.Thread(target=steps, args=(c, q, n)) for c, q in jobs]
    start = time.perf_counter()
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    return time.perf_counter() - start


def timed_processes(n: int, processes: int) -> float:
    """Wall time of `processes` processes each running `n` steps (start-up excluded)."""
    ready = multiprocessing.Barrier(processes + 1)

    def child() -> None:
        ctrl, q = controller()
        ready.wait()
        steps(ctrl, q, n)

    pool = [multiprocessing.Process(target=child) for _ in range(processes)]
    for p in pool:
        p.start()
    ready.wait()
    start = time.perf_counter()
    for p in pool:
        p.join()
    return time.perf_counter() - start


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 5000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    timed(200, 2)  # warm-up
    one = statistics.median(timed(n, 1) for _ in range(repeats))
    two = statistics.median(timed(n, 2) for _ in range(repeats))
    one_p = statistics.median(timed_processes(n, 1) for _ in range(repeats))
    two_p = statistics.median(timed_processes(n, 2) for _ in range(repeats))
    print(f"{n} steps, median of {repeats}")
    print(f"one thread:     {one:.3f} s ({n / one:,.0f} steps/s)")
    print(f"two threads:    {two:.3f} s ({2 * n / two:,.0f} steps/s)")
    print(f"one process:    {one_p:.3f} s; two processes: {two_p:.3f} s")
    print(f"throughput ratio, two threads over one:     {2 * one / two:.2f}")
    print(f"throughput ratio, two processes over one:   {2 * one_p / two_p:.2f} (the machine's)")


if __name__ == "__main__":
    multiprocessing.set_start_method("fork")
    main()
