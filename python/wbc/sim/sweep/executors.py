"""Where a sweep's runs execute: worker processes on this machine, or Ray tasks.

Both executors call :func:`wbc.sim.sweep.worker.simulate` on each run and
hand every outcome to a callback as it arrives (in completion order; the
table is sorted afterwards). A run whose worker dies or raises is tried once
more; a second failure is reported as the run's error.
"""

from __future__ import annotations

import multiprocessing as mp
import traceback
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from typing import Any, Callable

from .runs import RunSpec
from .worker import WorkerOptions, simulate

MAX_ATTEMPTS = 2
"""Attempts of a run: the first and one retry."""
EXECUTORS = ("local", "ray")


@dataclass
class Outcome:
    """A finished run: its result (``{"row", "log"}``) or its error, and its attempts.

    ``attempts`` is ``None`` when the executor does not tell (Ray retries by itself).
    """

    run: RunSpec
    result: dict[str, Any] | None
    error: str | None
    attempts: int | None


OnOutcome = Callable[[Outcome], None]


def _serve(conn: Connection, options: WorkerOptions) -> None:
    """Worker process: run what the pipe brings until it brings ``None``."""
    while True:
        run = conn.recv()
        if run is None:
            return
        try:
            conn.send(("ok", simulate(run, options)))
        except Exception:  # noqa: BLE001 - reported to the parent, which retries
            conn.send(("error", traceback.format_exc(limit=4)))


class _Worker:
    def __init__(self, ctx: Any, options: WorkerOptions) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_serve, args=(child, options), daemon=True)
        self.process.start()
        child.close()
        self.run: RunSpec | None = None

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.process.join(timeout=2.0)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(timeout=2.0)
        self.conn.close()


def run_local(
    runs: Sequence[RunSpec], options: WorkerOptions, on_outcome: OnOutcome, jobs: int = 1
) -> None:
    """Run on ``jobs`` worker processes of this machine (spawned, one run at a time each).

    A worker that dies takes only its own run down: that run is tried again on
    a fresh worker, once.
    """
    ctx = mp.get_context("spawn")
    pending: deque[RunSpec] = deque(runs)
    attempts: dict[str, int] = {}
    workers = [_Worker(ctx, options) for _ in range(max(1, min(jobs, len(runs))))]

    def failed(w: _Worker, why: str) -> None:
        run = w.run
        assert run is not None
        w.run = None
        if attempts[run.key] < MAX_ATTEMPTS:
            pending.appendleft(run)
        else:
            on_outcome(Outcome(run, None, why, attempts[run.key]))

    try:
        while pending or any(w.run is not None for w in workers):
            for w in workers:
                if w.run is None and pending:
                    w.run = pending.popleft()
                    attempts[w.run.key] = attempts.get(w.run.key, 0) + 1
                    w.conn.send(w.run)
            busy = [w for w in workers if w.run is not None]
            ready = set(wait([w.conn for w in busy] + [w.process.sentinel for w in busy]))
            for i, w in enumerate(workers):
                if w.run is None or (w.conn not in ready and w.process.sentinel not in ready):
                    continue
                try:
                    status, payload = w.conn.recv()
                except (EOFError, OSError):
                    w.process.join()
                    code = w.process.exitcode
                    failed(w, f"worker process died (exit status {code})")
                    w.stop()
                    workers[i] = _Worker(ctx, options)
                    continue
                run = w.run
                if status == "ok":
                    w.run = None
                    on_outcome(Outcome(run, payload, None, attempts[run.key]))
                else:
                    failed(w, payload)
    finally:
        for w in workers:
            if w.run is not None:
                w.process.terminate()
            w.stop()


def run_ray(
    runs: Sequence[RunSpec],
    options: WorkerOptions,
    on_outcome: OnOutcome,
    address: str | None = None,
    jobs: int | None = None,
) -> None:
    """Run as Ray tasks, one CPU each, retried once by Ray on a worker's death or error.

    Joins the cluster at ``address`` (``auto``, ``ray://host:10001``, ...), or an
    instance already initialized in this process, or starts a local one with
    ``jobs`` CPUs (default: all).
    """
    try:
        import ray
    except ImportError:
        raise RuntimeError(
            "the ray executor needs Ray: pip install 'wbc[cluster]' (or --executor local)"
        ) from None
    if not ray.is_initialized():
        if address:
            ray.init(address=address)
        else:
            ray.init(num_cpus=jobs)
    task = ray.remote(num_cpus=1, max_retries=MAX_ATTEMPTS - 1, retry_exceptions=True)(simulate)
    shared = ray.put(options)
    refs = {task.remote(run, shared): run for run in runs}
    try:
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1)
            for ref in done:
                run = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayError as e:
                    on_outcome(Outcome(run, None, f"{type(e).__name__}: {e}", None))
                    continue
                on_outcome(Outcome(run, result, None, None))
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)
