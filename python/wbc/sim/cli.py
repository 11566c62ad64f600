"""``wbc-sim``: run the paper's experiments in simulation.

Examples::

    wbc-sim stability --stabilizer on --out runs
    wbc-sim all --out runs --no-video
    wbc-sim sweep sweeps/smoke.toml --jobs 2   # see wbc.sim.sweep
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

EXPERIMENT_NAMES = ("stability", "stability-paper", "slope", "walk-slope", "walk-payload", "walk")


def build_parser() -> argparse.ArgumentParser:
    """The command-line parser."""
    p = argparse.ArgumentParser(
        prog="wbc-sim",
        description=(
            "Run the four experiments of Galdeano et al. (IJHR 2021) on the simulated "
            "HOAP-3: plant and controller at 1 kHz, from the rest posture with parallel "
            "flat feet, after a settling stance. Each run writes summary.json, plots, an MCAP log and a "
            "video into OUT/<experiment>-<on|off>/."
        ),
    )
    p.add_argument(
        "experiment",
        choices=(*EXPERIMENT_NAMES, "all"),
        help="stability (exp. 1), stability-paper (exp. 1 with the paper's slow CoM task), "
        "slope (exp. 2), walk-slope (exp. 3), walk-payload (exp. 4), walk (flat, 60 s), "
        "or all of them with every stabilizer (plus comparison.md/csv)",
    )
    p.add_argument(
        "--stabilizer",
        choices=("on", "off", "paper", "both", "all"),
        default=None,
        help="on: the project's stabilizer; paper: the printed law; off; both: on and off; "
        "all: off, paper and on (default: on for one experiment, all for 'all')",
    )
    p.add_argument("--out", type=Path, default=Path("wbc-sim-out"), help="output directory")
    p.add_argument(
        "--duration",
        type=float,
        default=None,
        help="run time after the settling stance [s] (default: the experiment's)",
    )
    p.add_argument("--no-video", action="store_true", help="do not render a video")
    p.add_argument("--seed", type=int, default=0, help="random seed (recorded in the summary)")
    p.add_argument(
        "--settle", type=float, default=1.0, help="stance time before the experiment [s]"
    )
    p.add_argument(
        "--urdf", type=Path, default=None, help="robot URDF (default: models/hoap3.urdf)"
    )
    p.add_argument(
        "--config", type=Path, default=None, help="controller TOML (default: models/hoap3.toml)"
    )
    p.add_argument(
        "--joint-state",
        choices=("command", "measured"),
        default="command",
        help="joint positions given to the controller: its previous command (default) or "
        "the plant's measured ones",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _print_run(result: Any) -> None:
    s = result.summary
    state = (
        "interrupted"
        if s["interrupted"]
        else (f"FELL at {s['fall_time']:.3f} s ({s['fall_cause']})" if s["fell"] else "stayed up")
    )
    extra = ""
    if s.get("com_amplitude_at_fall") is not None:
        extra += f", commanded amplitude at fall {100 * s['com_amplitude_at_fall']:.1f} cm"
    if s.get("realized_com_amplitude_at_fall") is not None:
        extra += f" (realized {100 * s['realized_com_amplitude_at_fall']:.1f} cm)"
    events = s.get("foot_edge_events")
    if events:
        extra += f", foot-edge events {events['total']}"
    if s.get("max_com_excursion") is not None:
        extra += f", max CoM x excursion {100 * s['max_com_excursion']:.1f} cm"
    if s.get("mx_min") is not None and s.get("my_min") is not None:
        extra += f", Mx_min {100 * s['mx_min']:.2f} cm, My_min {100 * s['my_min']:.2f} cm"
    rtf = s.get("real_time_factor")
    print(f"{result.directory.name}: {state}{extra}, RTF {rtf:.2f}" if rtf else state)
    for kind, path in result.files.items():
        print(f"  {kind:10s} {path}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``wbc-sim``; returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["sweep"]:
        from .sweep.command import main as sweep_main

        return sweep_main(argv[1:])
    args = build_parser().parse_args(argv)
    os.environ.setdefault("MUJOCO_GL", "egl")
    from .runner import DEFAULT_CONFIG, DEFAULT_URDF, run_experiment
    from .table import write_comparison

    urdf = args.urdf or DEFAULT_URDF
    config = args.config or DEFAULT_CONFIG
    for path, flag in ((urdf, "--urdf"), (config, "--config")):
        if not Path(path).is_file():
            print(
                f"wbc-sim: {path} not found; run from the wbc repository root "
                f"(models/ holds hoap3.urdf and hoap3.toml) or pass {flag}",
                file=sys.stderr,
            )
            return 2
    names = list(EXPERIMENT_NAMES) if args.experiment == "all" else [args.experiment]
    switch = args.stabilizer or ("all" if args.experiment == "all" else "on")
    settings = {
        "on": ["on"],
        "off": ["off"],
        "paper": ["paper"],
        "both": ["off", "on"],
        "all": ["off", "paper", "on"],
    }[switch]
    summaries = []
    try:
        for name in names:
            for on in settings:
                result = run_experiment(
                    name,
                    on,
                    args.out,
                    duration=args.duration,
                    video=not args.no_video,
                    seed=args.seed,
                    settle=args.settle,
                    progress=not args.quiet,
                    urdf=urdf,
                    config=config,
                    joint_state=args.joint_state,
                )
                summaries.append(result.summary)
                _print_run(result)
    except KeyboardInterrupt:
        print(
            "interrupted: the current run's summary.json and log.mcap are written", file=sys.stderr
        )
        if summaries:
            write_comparison(summaries, args.out)
        return 130
    except RuntimeError as e:
        print(f"wbc-sim: {e}", file=sys.stderr)
        return 2
    if len(summaries) > 1:
        for path in write_comparison(summaries, args.out):
            print(f"comparison: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
