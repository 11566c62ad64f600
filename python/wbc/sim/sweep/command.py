"""``wbc-sim sweep SWEEP.toml``: run a sweep and write its table, summary and plots.

Examples::

    wbc-sim sweep sweeps/smoke.toml --jobs 2
    wbc-sim sweep sweeps/push-stand.toml --executor ray --address auto
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .executors import EXECUTORS, Outcome, run_local, run_ray
from .plots import plot_sweep
from .progress import SweepProgress
from .results import summarize, write_summary, write_table
from .runs import RunSpec, expand
from .spec import SweepFileError, parse_sweep
from .store import ResultStore
from .worker import LOG_CHOICES, WorkerOptions


@dataclass
class SweepReport:
    """What :func:`run_sweep` did.

    Attributes:
        rows: the table's rows, in the sweep's order (runs without a result left out).
        executed: keys of the runs simulated by this call (skipped ones excluded).
        errors: run key -> error, for the runs that failed twice.
        files: the files written.
        wall_s: wall time of the call [s].
    """

    rows: list[dict[str, Any]]
    executed: list[str]
    errors: dict[str, str]
    files: dict[str, Path] = field(default_factory=dict)
    wall_s: float = 0.0


def run_sweep(
    sweep_file: str | Path,
    out: str | Path,
    *,
    executor: str = "local",
    jobs: int | None = 1,
    address: str | None = None,
    logs: str = "failures",
    progress: bool = True,
    plots: bool = True,
    on_outcome: Callable[[Outcome], None] | None = None,
    crash_once: Sequence[str] = (),
) -> SweepReport:
    """Run every run of a sweep file not already in ``out``, then write the results.

    Args:
        sweep_file: the sweep (TOML, see :mod:`wbc.sim.sweep.spec`).
        out: the sweep's directory: ``results.jsonl`` (resumable record),
            ``results.csv``/``.parquet``, ``summary.*``, plots, ``logs/``.
        executor: ``local`` (processes) or ``ray``.
        jobs: worker processes (local; ``None`` is 1) or CPUs of a local Ray
            instance (``None``: all).
        address: Ray cluster to join (``ray`` only).
        logs: MCAP logs kept: ``failures``, ``all`` or ``none``.
        progress: print a line per finished run.
        plots: write the survival plots.
        on_outcome: called after each run is recorded (raising
            ``KeyboardInterrupt`` there stops the sweep as Ctrl-C would).
        crash_once: keys of runs whose first attempt kills its worker (tests).

    Raises:
        SweepFileError: a bad sweep file.
        KeyboardInterrupt: interrupted; the runs finished so far are recorded.
    """
    t0 = time.monotonic()
    spec = parse_sweep(sweep_file)
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {EXECUTORS}, not {executor!r}")
    if logs not in LOG_CHOICES:
        raise ValueError(f"logs must be one of {LOG_CHOICES}, not {logs!r}")
    directory = Path(out)
    store = ResultStore(directory)
    runs = expand(spec)
    done = store.done()
    todo = [r for r in runs if r.key not in done]
    options = WorkerOptions(
        robot=spec.robot,
        urdf=None if spec.urdf is None else spec.urdf.read_text(),
        config=None if spec.config is None else spec.config.read_text(),
        logs=logs,
        crash_once=tuple(crash_once),
        crash_dir=str(directory.resolve() / "crash-markers"),
    )
    bar = SweepProgress(len(runs), len(runs) - len(todo), enabled=progress)
    if progress:
        print(
            f"sweep {spec.name}: {len(runs)} runs, {len(runs) - len(todo)} already done, "
            f"{len(todo)} to run ({executor})",
            file=sys.stderr,
        )
    executed: list[str] = []
    errors: dict[str, str] = {}

    def record(o: Outcome) -> None:
        result = o.result or {}
        store.add(
            o.run.key,
            row=result.get("row"),
            error=o.error,
            attempts=o.attempts,
            log=result.get("log"),
        )
        executed.append(o.run.key)
        if o.error is not None:
            errors[o.run.key] = o.error
        row = result.get("row")
        bar.update(o.run.label(), None if row is None else row["fell"], o.error)
        if on_outcome is not None:
            on_outcome(o)

    if todo:
        if executor == "local":
            run_local(todo, options, record, jobs=1 if jobs is None else jobs)
        else:
            run_ray(todo, options, record, address=address, jobs=jobs)
    report = finish(spec.varied, runs, store, directory, plots=plots)
    report.executed, report.errors = executed, errors
    report.wall_s = time.monotonic() - t0
    return report


def finish(
    varied: Sequence[str],
    runs: Sequence[RunSpec],
    store: ResultStore,
    directory: Path,
    *,
    plots: bool = True,
) -> SweepReport:
    """Write the table, the summary and the plots of the runs recorded in ``store``."""
    rows = []
    for run in runs:
        rec = store.records.get(run.key)
        if rec is not None and rec["status"] == "ok":
            rows.append({**rec["row"], "run": run.index})
    files = write_table(rows, directory)
    summary = summarize(rows)
    missing = len(runs) - len(rows)
    files.update(write_summary(summary, directory, {"runs": len(runs), "missing": missing}))
    if plots:
        files.update(plot_sweep(rows, varied, directory))
    return SweepReport(rows, [], {}, files)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``wbc-sim sweep``."""
    p = argparse.ArgumentParser(
        prog="wbc-sim sweep",
        description="Run a parameter sweep of simulated runs (a robustness map) and write "
        "OUT/results.{parquet,csv}, summary.{md,csv,json}, survival plots and the MCAP "
        "logs of the runs that fell. Started again, it skips the runs already done.",
    )
    p.add_argument("sweep_file", type=Path, help="sweep TOML (see sweeps/)")
    p.add_argument(
        "--out", type=Path, default=None, help="output directory (default: sweeps-out/<name>)"
    )
    p.add_argument("--executor", choices=EXECUTORS, default="local")
    p.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="worker processes (local, default 1) or CPUs of a local Ray instance (default all)",
    )
    p.add_argument("--address", default=None, help="Ray cluster to join (e.g. auto, ray://h:10001)")
    p.add_argument("--logs", choices=LOG_CHOICES, default="failures", help="MCAP logs to keep")
    p.add_argument("--no-plots", action="store_true", help="table and summary only")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wbc-sim sweep``; returns the exit status."""
    args = build_parser().parse_args(argv)
    os.environ.setdefault("MUJOCO_GL", "egl")
    if args.address and args.executor != "ray":
        print("wbc-sim sweep: --address needs --executor ray", file=sys.stderr)
        return 2
    out = args.out
    try:
        out = args.out or Path("sweeps-out") / parse_sweep(args.sweep_file).name
        jobs = args.jobs if args.jobs is not None else (1 if args.executor == "local" else None)
        report = run_sweep(
            args.sweep_file,
            out,
            executor=args.executor,
            jobs=jobs,
            address=args.address,
            logs=args.logs,
            progress=not args.quiet,
            plots=not args.no_plots,
        )
    except SweepFileError as e:
        print(f"wbc-sim sweep: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"wbc-sim sweep: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:
        print(f"wbc-sim sweep: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"interrupted: finished runs are in {out}/results.jsonl; run again to resume",
            file=sys.stderr,
        )
        return 130
    for s in summarize(report.rows):
        push = s["largest_push_survived"]
        print(
            f"{s['experiment']:>12} {s['stabilizer']:>5}: survival {s['survival']:.0%} "
            f"({s['runs'] - s['falls']}/{s['runs']})"
            + (f", largest push survived {push:.2f} N s" if push is not None else "")
        )
    for kind, path in report.files.items():
        print(f"  {kind:18s} {path}")
    if report.errors:
        print(f"wbc-sim sweep: {len(report.errors)} runs failed twice", file=sys.stderr)
        return 1
    return 0
